// Dense benchmark scenes: points sampled directly on the visible surfaces (board top, garment
// top and its drooping edges), jittered grid, about N points.
#include <cmath>

#include "core/check.h"
#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {

void DenseOptions::Check() const {
  IRONKIT_CHECK_OPTION(points >= 1000 && points <= 100000000, "DenseOptions.points", points,
                       "in [1000, 1e8]");
  IRONKIT_CHECK_OPTION(noise_sigma >= 0 && noise_sigma < 0.01, "DenseOptions.noise_sigma",
                       noise_sigma, "in [0, 0.01) m");
  labels.Check();
}

Scan SampleDenseScene(const Scene& scene, const DenseOptions& options) {
  options.Check();
  const GarmentGrid& g = scene.garment;
  const Board& b = scene.board;
  // Area to cover: the board top plus the garment's hanging part (layout area).
  std::size_t top_cells = 0, drape_cells = 0;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const Vec2d p = g.CellCentre(ix, iy);
      if (b.Contains(p)) ++top_cells;
      else if (g.mask[g.Index(ix, iy)]) ++drape_cells;
    }
  const double area = (top_cells + drape_cells) * g.cell * g.cell;
  const double step = std::sqrt(area / static_cast<double>(options.points));
  internal::Rng rng(internal::MixSeed(scene.seed, static_cast<std::uint64_t>(scene.index),
                                      options.seed + 0xDE45Eull));
  const LabelGrid labels = ComputeLabelGrid(scene, options.labels);
  const Eigen::Isometry3d scan_from_board = scene.BoardFromScan().inverse();
  const Vec2d lo = g.origin, hi = g.CellCentre(g.nx - 1, g.ny - 1);
  const long nx = static_cast<long>((hi.x() - lo.x()) / step), ny = static_cast<long>((hi.y() - lo.y()) / step);
  std::vector<Vec3f> points;
  std::vector<Rgb> colors;
  std::vector<double> label, garment;
  points.reserve(options.points + options.points / 8);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const double jx = rng.Uniform(), jy = rng.Uniform(), nz = rng.Normal(), shade = rng.Uniform();
      const Vec2d p = lo + step * Vec2d(i + jx, j + jy);
      int cx, cy;
      const bool in_mask = g.CellOf(p, &cx, &cy) && g.mask[g.Index(cx, cy)];
      const bool on_top = b.Contains(p);
      if (!on_top && !in_mask) continue;
      Vec3d q = in_mask ? DrapePoint(scene, p, 0.0) : Vec3d(p.x(), p.y(), 0.0);
      q.z() += options.noise_sigma * nz;
      points.push_back((scan_from_board * q).cast<float>());
      const Rgb base = in_mask ? scene.garment_color : b.cover_color;
      colors.push_back(internal::Shade(base, Vec3d::UnitZ(), 0.06 * (shade - 0.5)));
      garment.push_back(in_mask ? 1.0 : 0.0);
      label.push_back(in_mask && on_top ? labels.label[g.Index(cx, cy)] : 0.0);
    }
  Scan scan = MakeScan(std::move(points), std::move(colors));
  scan.vertex_properties["label"] = std::move(label);
  scan.vertex_properties["garment"] = std::move(garment);
  return scan;
}

}  // namespace ironkit::synth
