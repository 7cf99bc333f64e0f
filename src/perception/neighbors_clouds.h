// Deterministic synthetic clouds for the descriptor benchmarks (bench/, `ironkit bench
// --dense N`) until full simulated scenes are used: a wavy sheet sampled uniformly at random.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scan.h"

namespace ironkit {

struct WavySheetOptions {
  std::size_t points = 1000000;
  // m^2 of the sheet's x-y footprint. 0.47 m^2 for 1M points gives ~6000 neighbours within
  // 0.03 m, the density of the dense benchmark scene.
  double area_m2 = 0.47;
  double amplitude = 0.01;   // m, height of the waves (wrinkle-like)
  double wavelength = 0.12;  // m
  // Rotation of the sheet about the x axis, degrees: KinectFusion scans in the camera frame
  // see the board at ~45 degrees, which puts surfaces across grid cells.
  double tilt_deg = 0.0;
  std::uint64_t seed = 1;
  void Check() const;
};

// Points (x, y, z) with x, y uniform in a square of the given area and
// z = amplitude * sin(2 pi x / wavelength) * cos(2 pi y / wavelength) + 0.1 x, rotated by
// tilt_deg about x.
std::vector<Vec3f> MakeWavySheet(const WavySheetOptions& options);

}  // namespace ironkit
