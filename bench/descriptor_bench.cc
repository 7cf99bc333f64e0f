// Microbenchmarks of the descriptor kernels and their neighbour search (perception/
// neighbors.h) on wavy sheets at the two densities of issue 6: the dense scene (~6000
// neighbours within 3 cm) and a KinectFusion-like scan (~620). Arguments: cells per radius
// (0 = automatic); clouds 0 dense, 1 KinectFusion-like, 2 the same tilted 45 degrees. Used to
// tune the automatic choice in neighbors.cc.
//   ironkit_descriptor_bench --benchmark_filter=Wild
#include <benchmark/benchmark.h>

#include "perception/neighbors.h"
#include "perception/neighbors_clouds.h"
#include "perception/normals.h"
#include "perception/wild.h"

namespace ironkit {
namespace {

// 250k points at the 1M-point scene's density; 130k at the KinectFusion scan's density.
const std::vector<Vec3f>& Dense() {
  static const std::vector<Vec3f> points = [] {
    WavySheetOptions o;
    o.points = 250000;
    o.area_m2 = 0.47 / 4;
    return MakeWavySheet(o);
  }();
  return points;
}
const std::vector<Vec3f>& Sparse() {
  static const std::vector<Vec3f> points = [] {
    WavySheetOptions o;
    o.points = 130000;
    o.area_m2 = 0.59;
    return MakeWavySheet(o);
  }();
  return points;
}
// The KinectFusion-like density, tilted 45 degrees as a scan in the camera frame.
const std::vector<Vec3f>& SparseTilted() {
  static const std::vector<Vec3f> points = [] {
    WavySheetOptions o;
    o.points = 130000;
    o.area_m2 = 0.59;
    o.tilt_deg = 45;
    return MakeWavySheet(o);
  }();
  return points;
}
const std::vector<Vec3f>& Cloud(int which) {
  return which == 0 ? Dense() : which == 1 ? Sparse() : SparseTilted();
}

void BM_GridBuild(benchmark::State& state) {
  const auto& points = Cloud(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    BallGrid grid(points, 0.03, static_cast<int>(state.range(1)));
    benchmark::DoNotOptimize(grid.num_cells());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_GridBuild)->ArgsProduct({{0, 1}, {0, 8}})->Unit(benchmark::kMillisecond);

void BM_Normals(benchmark::State& state) {
  const auto& points = Cloud(static_cast<int>(state.range(0)));
  NormalOptions o;
  o.threads = 1;
  o.cells_per_radius = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(EstimateNormals(points, o).normals.data());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_Normals)
    ->ArgsProduct({{0, 1, 2}, {0, 2, 4, 6, 8}})
    ->Unit(benchmark::kMillisecond);

void BM_Wild(benchmark::State& state) {
  const auto& points = Cloud(static_cast<int>(state.range(0)));
  NormalOptions no;
  const auto normals = EstimateNormals(points, no).normals;
  WildOptions o;
  o.threads = 1;
  o.cells_per_radius = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(ComputeWild(points, normals, o).data());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_Wild)->ArgsProduct({{0, 1, 2}, {0, 2, 4, 6, 8}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ironkit

BENCHMARK_MAIN();
