// Small analytic scenes for unit tests: exact geometry, known answers.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "core/scan.h"

namespace ironkit::testing {

struct RidgeSpec {
  double x0 = -0.10, x1 = 0.10;  // ridge runs along board x from x0 to x1 at y = y
  double y = 0.0;
  double height = 0.015;         // m (peak)
  double sigma = 0.008;          // m, Gaussian cross-section
};

// Floor at z = -0.8, a board top 1.0 x 0.4 m at z = 0 (grey), a garment 0.5 x 0.3 m on it
// (colour `garment_rgb`, 3 mm thick) with optional ridges; grid sampling `spacing`, noise
// `noise` (m, Gaussian on z), all in a frame with +z up. Label property "label" marks points
// whose ridge height exceeds half of its peak.
inline Scan MakeBoardScene(const std::vector<RidgeSpec>& ridges, double spacing = 0.002, double noise = 0.0,
                           Rgb garment_rgb = {200, 30, 30}, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Vec3f> pts;
  std::vector<Rgb> cols;
  std::vector<double> labels;
  // Floor (sparser).
  for (double x = -0.8; x <= 0.8; x += 4 * spacing)
    for (double y = -0.6; y <= 0.6; y += 4 * spacing) {
      pts.emplace_back(x, y, -0.8);
      cols.push_back({90, 80, 70});
      labels.push_back(0);
    }
  for (double x = -0.5; x <= 0.5; x += spacing)
    for (double y = -0.2; y <= 0.2; y += spacing) {
      const bool on_garment = std::abs(x) <= 0.25 && std::abs(y) <= 0.15;
      double z = on_garment ? 0.003 : 0.0;
      bool label = false;
      if (on_garment)
        for (const RidgeSpec& r : ridges) {
          const double along = x < r.x0 ? r.x0 - x : (x > r.x1 ? x - r.x1 : 0.0);
          const double d2 = (y - r.y) * (y - r.y) + along * along;
          const double h = r.height * std::exp(-d2 / (2 * r.sigma * r.sigma));
          z += h;
          if (h > 0.5 * r.height) label = true;
        }
      z += noise * n01(rng);
      pts.emplace_back(x, y, z);
      cols.push_back(on_garment ? garment_rgb : Rgb{170, 170, 175});
      labels.push_back(label ? 1 : 0);
    }
  Scan scan = MakeScan(std::move(pts), std::move(cols));
  scan.vertex_properties["label"] = labels;
  return scan;
}

// Points on a cylinder of radius R (axis along x), upper half, spacing s.
inline std::vector<Vec3f> MakeCylinder(double radius, double length, double spacing) {
  std::vector<Vec3f> pts;
  const double dtheta = spacing / radius;
  for (double x = -length / 2; x <= length / 2; x += spacing)
    for (double t = 0.15; t <= M_PI - 0.15; t += dtheta)
      pts.emplace_back(x, radius * std::cos(t), radius * std::sin(t));
  return pts;
}

}  // namespace ironkit::testing
