// Small clouds with known geometry shared by the descriptor tests (normals, WiLD, RSD).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "core/scan.h"
#include "perception/neighbors.h"

namespace ironkit::testing {

// Square lattice on the plane z = z0, spacing `step`, n x n points.
inline std::vector<Vec3f> Plane(int n, double step, double z0 = 0.8) {
  std::vector<Vec3f> points;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      points.emplace_back(static_cast<float>(i * step - 0.1), static_cast<float>(j * step + 0.05),
                          static_cast<float>(z0));
  return points;
}

// Cylinder of radius R about the y axis (axis at x = 0, z = z_axis), sampled uniformly in
// area on a (theta, y) lattice with arc step ~ `step`, theta in [-half_angle, half_angle]
// measured from +z (the top), y in [0, length].
inline std::vector<Vec3f> Cylinder(double R, double length, double step, double half_angle,
                                   double z_axis = 0.7) {
  std::vector<Vec3f> points;
  const int nt = static_cast<int>(std::round(2 * half_angle * R / step));
  const int ny = static_cast<int>(std::round(length / step));
  for (int a = 0; a <= nt; ++a) {
    const double theta = -half_angle + 2 * half_angle * a / nt;
    for (int b = 0; b <= ny; ++b) {
      points.emplace_back(static_cast<float>(R * std::sin(theta)), static_cast<float>(b * step),
                          static_cast<float>(z_axis + R * std::cos(theta)));
    }
  }
  return points;
}

// Random points on a smooth random-looking surface with small noise.
inline std::vector<Vec3f> RandomSurface(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 0.2);
  std::normal_distribution<double> noise(0.0, 0.0003);
  std::vector<Vec3f> points;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    const double z = 0.01 * std::sin(40 * x) * std::cos(25 * y) + 0.004 * std::sin(90 * x + 60 * y) +
                     noise(rng);
    points.emplace_back(static_cast<float>(x + 0.4), static_cast<float>(y - 0.3),
                        static_cast<float>(z + 1.1));
  }
  return points;
}

// Sparse random points in a 10 cm cube: few neighbours, many undefined normals, and no
// surface (normals there are ill-conditioned: use for neighbourhoods, not for values).
inline std::vector<Vec3f> SparseCube(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  std::vector<Vec3f> points;
  for (int i = 0; i < n; ++i)
    points.emplace_back(static_cast<float>(u(rng) - 0.5), static_cast<float>(u(rng)),
                        static_cast<float>(u(rng) + 0.6));
  return points;
}

// A sparse noisy sample of a curved floor (like the far floor of a KinectFusion scan):
// ~15 points per ball of 2 cm, 1 mm noise; some balls hold fewer than 3 points.
inline std::vector<Vec3f> SparseSurface(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 0.25);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::vector<Vec3f> points;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    points.emplace_back(static_cast<float>(x - 1.0), static_cast<float>(y + 0.5),
                        static_cast<float>(0.3 * x * x + 0.05 * y + 1.3 + noise(rng)));
  }
  return points;
}

// Roof: two half planes meeting at the ridge x = 0 at 90 degrees (z = 0.8 - |x|).
inline std::vector<Vec3f> Roof(double half_width, double length, double step) {
  std::vector<Vec3f> points;
  const int nx = static_cast<int>(std::round(half_width / step));
  const int ny = static_cast<int>(std::round(length / step));
  for (int a = -nx; a <= nx; ++a) {
    const double x = a * step / std::sqrt(2.0);  // arc step along each face
    for (int b = 0; b <= ny; ++b)
      points.emplace_back(static_cast<float>(x), static_cast<float>(b * step),
                          static_cast<float>(0.8 - std::abs(x)));
  }
  return points;
}

// Ball sizes (the point included) per input point, from the grid's exact balls.
inline std::vector<int> BallSizes(const std::vector<Vec3f>& points, double radius,
                                  int cells_per_radius = 0) {
  const BallGrid grid(points, radius, cells_per_radius);
  std::vector<int> sizes(points.size());
  std::vector<std::uint32_t> ball;
  for (std::uint32_t k = 0; k < grid.num_points(); ++k) {
    grid.BallOf(k, &ball);
    sizes[grid.order()[k]] = static_cast<int>(ball.size());
  }
  return sizes;
}

}  // namespace ironkit::testing
