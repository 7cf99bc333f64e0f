// ironkit bench: times normals + WiLD (and RSD) on one scan, the fast path and, with
// --reference, the PCL way of the authors' code, in the same run; prints the ratio, the
// differences and the peak memory.
#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "io/scan_io.h"
#include "perception/neighbors_clouds.h"
#include "perception/normals.h"
#include "perception/rsd.h"
#include "perception/wild.h"

namespace ironkit::cli {
namespace {

// Peak resident memory so far, MiB: VmHWM from /proc/self/status, else getrusage.
double PeakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

struct DiffStats {
  std::size_t compared = 0;
  std::size_t nan_mismatch = 0;  // defined in one, NaN in the other
  double max = 0.0;
  std::size_t max_at = 0;      // input index of the largest |difference|
  double p999 = 0.0;           // 99.9th percentile of |difference|
  double max_enough = 0.0;     // max over points with >= min_neighbors neighbours
  std::size_t over_1e4 = 0;    // points with |difference| > 1e-4
  nlohmann::json Json() const {
    return {{"compared", compared}, {"nan_mismatch", nan_mismatch}, {"max", max},
            {"max_at_vertex", max_at}, {"p99_9", p999},        {"max_enough_neighbors", max_enough},
            {"over_1e-4", over_1e4}};
  }
};

// |a - b| per point (for vectors: the largest component), NaN patterns compared.
template <class Value, class Diff, class Enough>
DiffStats Compare(const std::vector<Value>& a, const std::vector<Value>& b, Diff diff,
                  Enough enough) {
  DiffStats s;
  std::vector<double> d;
  d.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double v = diff(a[i], b[i]);
    if (std::isnan(v)) {
      // Both undefined is agreement; one undefined is a mismatch.
      if (!std::isnan(diff(a[i], a[i])) || !std::isnan(diff(b[i], b[i]))) ++s.nan_mismatch;
      continue;
    }
    d.push_back(v);
    if (v > s.max) {
      s.max = v;
      s.max_at = i;
    }
    if (v > 1e-4) ++s.over_1e4;
    if (enough(i)) s.max_enough = std::max(s.max_enough, v);
  }
  s.compared = d.size();
  if (!d.empty()) {
    const auto k = static_cast<std::size_t>(std::floor(0.999 * static_cast<double>(d.size() - 1)));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    s.p999 = d[k];
  }
  return s;
}

Vec3f ParseVec3(const std::string& text, const std::string& what) {
  std::stringstream ss(text);
  Vec3f v;
  char comma = 0;
  if (!(ss >> v.x() >> comma >> v.y() >> comma >> v.z()) || !v.allFinite()) {
    throw Error(what + " '" + text + "' is invalid: expected three numbers x,y,z");
  }
  return v;
}

}  // namespace

int RunBench(int argc, char** argv) {
  CLI::App app{
      "Time surface normals + WiLD (paper eq. 4) on one scan: the fast exact path (grid ball sums)\n"
      "and, with --reference, the PCL way of the authors' code (NormalEstimationOMP + KdTree, then a\n"
      "kd-tree radiusSearch per point) in the same run. Prints per-stage seconds, the speed ratio,\n"
      "the max and 99.9th percentile of |fast - PCL| and the peak memory (VmHWM).\n"
      "Without SCAN, --dense N makes a wavy sheet of N points at the density of the issue's dense\n"
      "scene (1M points on 0.47 m^2, ~6000 neighbours within 3 cm). Exit: 0 ok, 1 error, 2 usage.",
      "ironkit bench"};
  std::string scan_path, viewpoint_text = "0,0,1000", simd = "auto";
  std::size_t dense = 0;
  double density = 1e6 / 0.47;  // points per m^2 of the sheet's footprint
  std::string save_path;
  int threads = 0, min_neighbors = 20, repeat = 1;
  bool reference = false, rsd = false, json = false, progress = false;
  NormalOptions normal_options;
  WildOptions wild_options;
  app.add_option("SCAN", scan_path, "input scan (.ply, .pcd); all its points are used");
  // Bounded: the sheet and its neighbour grid are allocated from this count (an unbounded one
  // was a bare std::bad_alloc); 1e7 is ten times the dense scene.
  app.add_option("--dense", dense, "no SCAN: generate a wavy sheet of this many points (at most 1e7)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{10000000}));
  app.add_option("--density", density,
                 "with --dense: sheet points per m^2 of footprint (default 2.13e6, the dense scene; "
                 "2.2e5 is KinectFusion-like: ~620 neighbours in 3 cm)")
      ->check(CLI::Range(1e3, 1e8));
  app.add_option("--save", save_path, "write the points benchmarked to this PLY (e.g. for other libraries)");
  app.add_option("--threads", threads, "worker threads for every stage (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--reference", reference, "also run the PCL way and compare (slow: minutes on 1M points)");
  app.add_flag("--rsd", rsd, "also time RSD (radius 0.03, plane radius 0.1, 5 bins) on the fast normals: ironkit's and pcl::RSDEstimation's, compared");
  app.add_flag("--json", json, "print one JSON object instead of text");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  app.add_option("--normal-radius", normal_options.radius, "m, normal estimation radius (paper: 0.02)");
  app.add_option("--wild-radius", wild_options.radius, "m, WiLD radius (paper: 0.03)");
  app.add_option("--viewpoint", viewpoint_text,
                 "x,y,z the normals are oriented toward, in the scan frame (default 0,0,1000)");
  app.add_option("--cells-per-radius", normal_options.cells_per_radius,
                 "grid cells per radius of the fast path (default 0 = from the density; speed only)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--simd", simd,
                 "kernel variant of the fast path: auto (the widest the CPU has), sse2, avx2, avx512 (speed only)");
  app.add_option("--repeat", repeat,
                 "run the fast path this many times and report the fastest (default 1; the PCL way runs once)")
      ->check(CLI::PositiveNumber);
  app.add_option("--min-neighbors", min_neighbors,
                 "neighbours a point needs in both its normal ball and its WiLD ball to count as 'enough' in max_enough (default 20)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParseError(app, e);
  }
  if (scan_path.empty() == (dense == 0)) {
    std::fprintf(stderr, "ironkit bench: give either SCAN or --dense N (see --help)\n");
    return 2;
  }
  if (threads > 0) SetDefaultThreads(threads);
  if (progress) log::SetProgress(true);
  normal_options.viewpoint = ParseVec3(viewpoint_text, "--viewpoint");
  normal_options.threads = wild_options.threads = threads;
  wild_options.cells_per_radius = normal_options.cells_per_radius;
  normal_options.simd = wild_options.simd = ResolveSimd(ParseSimd(simd));
  normal_options.Check();
  wild_options.Check();

  nlohmann::json out;
  Timer timer;
  std::vector<Vec3f> points;
  if (!scan_path.empty()) {
    Scan scan = ReadScan(scan_path);
    points = std::move(scan.points);
    out["scan"] = scan_path;
  } else {
    WavySheetOptions sheet;
    sheet.points = dense;
    sheet.area_m2 = static_cast<double>(dense) / density;
    points = MakeWavySheet(sheet);
    out["scan"] = "dense wavy sheet (generated)";
  }
  if (!save_path.empty()) {
    PlyMesh mesh;
    mesh.points = points;
    WritePly(save_path, mesh);
  }
  out["points"] = points.size();
  out["threads"] = ResolveThreads(threads);
  out["simd"] = SimdName(normal_options.simd);
  out["load_s"] = timer.Seconds();
  log::Progress("[bench] " + std::to_string(points.size()) + " points loaded in " +
                std::to_string(timer.Seconds()) + " s");

  NormalsResult normals;
  std::vector<int> counts;
  std::vector<float> wild;
  double normals_s = 1e300, wild_s = 1e300;
  for (int run = 0; run < repeat; ++run) {
    timer.Reset();
    normals = EstimateNormals(points, normal_options);
    normals_s = std::min(normals_s, timer.Seconds());
    log::Progress("[bench] normals " + std::to_string(timer.Seconds()) + " s");
    timer.Reset();
    wild = ComputeWild(points, normals.normals, wild_options, &counts);
    wild_s = std::min(wild_s, timer.Seconds());
    log::Progress("[bench] WiLD " + std::to_string(timer.Seconds()) + " s");
  }
  double mean_k = 0;
  std::size_t defined = 0;
  for (int k : counts) {
    if (k > 0) {
      mean_k += k;
      ++defined;
    }
  }
  mean_k = defined ? mean_k / static_cast<double>(defined) : 0.0;
  out["fast"] = {{"normals_s", normals_s}, {"wild_s", wild_s}, {"total_s", normals_s + wild_s},
                 {"runs", repeat}};
  out["mean_wild_neighbors"] = mean_k;
  double mean_normal_k = 0;
  for (int k : normals.neighbors) mean_normal_k += k;
  out["mean_normal_neighbors"] = points.empty() ? 0.0 : mean_normal_k / static_cast<double>(points.size());
  out["normal_radius"] = normal_options.radius;
  out["wild_radius"] = wild_options.radius;
  out["wild_defined"] = defined;
  out["peak_memory_fast_mib"] = PeakMemoryMiB();

  if (rsd) {
    // ironkit's RSD (fastest of --repeat runs) against pcl::RSDEstimation (once), on the same
    // fast normals, the same radii and bins.
    RsdOptions rsd_options;
    rsd_options.threads = threads;
    rsd_options.simd = normal_options.simd;
    RsdResult fast_radii;
    double rsd_fast_s = 1e300;
    for (int run = 0; run < repeat; ++run) {
      timer.Reset();
      fast_radii = ComputeRsdFast(points, normals.normals, rsd_options);
      rsd_fast_s = std::min(rsd_fast_s, timer.Seconds());
      log::Progress("[bench] RSD (fast) " + std::to_string(timer.Seconds()) + " s");
    }
    timer.Reset();
    const RsdResult pcl_radii = ComputeRsdPcl(points, normals.normals, rsd_options);
    const double rsd_pcl_s = timer.Seconds();
    log::Progress("[bench] RSD (PCL) " + std::to_string(rsd_pcl_s) + " s");
    std::size_t rsd_defined = 0;
    for (float r : fast_radii.r_min) rsd_defined += std::isnan(r) ? 0 : 1;
    const auto abs_diff = [](float a, float b) { return std::abs(double(a) - double(b)); };
    const auto all = [](std::size_t) { return true; };
    const DiffStats r_min_diff = Compare(fast_radii.r_min, pcl_radii.r_min, abs_diff, all);
    const DiffStats r_max_diff = Compare(fast_radii.r_max, pcl_radii.r_max, abs_diff, all);
    out["rsd_fast_s"] = rsd_fast_s;
    out["rsd_pcl_s"] = rsd_pcl_s;
    out["rsd_ratio"] = rsd_pcl_s / rsd_fast_s;
    out["rsd_diff_p999"] = r_min_diff.p999;
    out["rsd_diff"] = {{"r_min", r_min_diff.Json()}, {"r_max", r_max_diff.Json()}};
    out["rsd_defined"] = rsd_defined;
  }

  if (reference) {
    timer.Reset();
    const NormalsResult pcl_normals = EstimateNormalsPcl(points, normal_options);
    const double pcl_normals_s = timer.Seconds();
    log::Progress("[bench] normals (PCL way) " + std::to_string(pcl_normals_s) + " s");
    timer.Reset();
    const std::vector<float> pcl_wild = ComputeWildPcl(points, pcl_normals.normals, wild_options);
    const double pcl_wild_s = timer.Seconds();
    log::Progress("[bench] WiLD (PCL way) " + std::to_string(pcl_wild_s) + " s");
    out["pcl"] = {{"normals_s", pcl_normals_s},
                  {"wild_s", pcl_wild_s},
                  {"total_s", pcl_normals_s + pcl_wild_s}};
    out["ratio"] = {{"normals", pcl_normals_s / normals_s},
                    {"wild", pcl_wild_s / wild_s},
                    {"normals_plus_wild", (pcl_normals_s + pcl_wild_s) / (normals_s + wild_s)}};
    // Enough support for both balls: a normal from a handful of points (the sparse floor)
    // is where float summation order shows, in the normal and in its own WiLD value.
    const auto enough = [&](std::size_t i) {
      return counts[i] >= min_neighbors && normals.neighbors[i] >= min_neighbors;
    };
    out["diff"] = {
        {"normal_component",
         Compare(normals.normals, pcl_normals.normals,
                 [](const Vec3f& a, const Vec3f& b) {
                   return static_cast<double>((a - b).cwiseAbs().maxCoeff());
                 },
                 enough)
             .Json()},
        {"curvature", Compare(normals.curvature, pcl_normals.curvature,
                              [](float a, float b) { return std::abs(double(a) - double(b)); },
                              enough)
                          .Json()},
        {"wild", Compare(wild, pcl_wild,
                         [](float a, float b) { return std::abs(double(a) - double(b)); }, enough)
                     .Json()}};
    out["min_neighbors"] = min_neighbors;
  }
  out["peak_memory_mib"] = PeakMemoryMiB();

  if (json) {
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu points, %d threads, %s kernels, mean WiLD neighbours %.0f\n",
              out["scan"].get<std::string>().c_str(), points.size(), ResolveThreads(threads),
              SimdName(normal_options.simd), mean_k);
  std::printf("  fast:     normals %8.3f s   WiLD %8.3f s   total %8.3f s\n", normals_s, wild_s,
              normals_s + wild_s);
  if (reference) {
    const auto& p = out["pcl"];
    const auto& r = out["ratio"];
    std::printf("  PCL way:  normals %8.3f s   WiLD %8.3f s   total %8.3f s\n",
                p["normals_s"].get<double>(), p["wild_s"].get<double>(), p["total_s"].get<double>());
    std::printf("  ratio:    normals %8.1fx   WiLD %8.1fx   normals + WiLD %.1fx\n",
                r["normals"].get<double>(), r["wild"].get<double>(),
                r["normals_plus_wild"].get<double>());
    for (const char* key : {"normal_component", "curvature", "wild"}) {
      const auto& d = out["diff"][key];
      std::printf("  |diff| %-16s max %.3g (vertex %zu)  p99.9 %.3g  max(k>=%d) %.3g  >1e-4: %zu  NaN mismatch: %zu  (%zu compared)\n",
                  key, d["max"].get<double>(), d["max_at_vertex"].get<std::size_t>(), d["p99_9"].get<double>(), min_neighbors,
                  d["max_enough_neighbors"].get<double>(), d["over_1e-4"].get<std::size_t>(),
                  d["nan_mismatch"].get<std::size_t>(), d["compared"].get<std::size_t>());
    }
  }
  if (rsd) {
    std::printf("  RSD:      fast %8.3f s   PCL %8.3f s   ratio %.1fx\n",
                out["rsd_fast_s"].get<double>(), out["rsd_pcl_s"].get<double>(),
                out["rsd_ratio"].get<double>());
    for (const char* key : {"r_min", "r_max"}) {
      const auto& d = out["rsd_diff"][key];
      std::printf("  |diff| RSD %-12s max %.3g (vertex %zu)  p99.9 %.3g  >1e-4: %zu  NaN mismatch: %zu  (%zu compared)\n",
                  key, d["max"].get<double>(), d["max_at_vertex"].get<std::size_t>(),
                  d["p99_9"].get<double>(), d["over_1e-4"].get<std::size_t>(),
                  d["nan_mismatch"].get<std::size_t>(), d["compared"].get<std::size_t>());
    }
  }
  std::printf("  peak memory (VmHWM): %.0f MiB after the fast path, %.0f MiB at the end\n",
              out["peak_memory_fast_mib"].get<double>(), out["peak_memory_mib"].get<double>());
  return 0;
}

}  // namespace ironkit::cli
