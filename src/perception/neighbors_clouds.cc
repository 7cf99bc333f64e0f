#include "perception/neighbors_clouds.h"

#include <cmath>
#include <random>

#include "core/check.h"

namespace ironkit {

void WavySheetOptions::Check() const {
  IRONKIT_CHECK_OPTION(points >= 1, "WavySheetOptions.points", points, ">= 1");
  IRONKIT_CHECK_OPTION(std::isfinite(area_m2) && area_m2 > 0.0, "WavySheetOptions.area_m2",
                       area_m2, "finite and > 0");
  IRONKIT_CHECK_OPTION(std::isfinite(amplitude), "WavySheetOptions.amplitude", amplitude,
                       "finite");
  IRONKIT_CHECK_OPTION(std::isfinite(tilt_deg), "WavySheetOptions.tilt_deg", tilt_deg, "finite");
  IRONKIT_CHECK_OPTION(std::isfinite(wavelength) && wavelength > 0.0,
                       "WavySheetOptions.wavelength", wavelength, "finite and > 0");
}

std::vector<Vec3f> MakeWavySheet(const WavySheetOptions& options) {
  options.Check();
  const double side = std::sqrt(options.area_m2);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u(0.0, side);
  const double k = 2.0 * M_PI / options.wavelength;
  const double c = std::cos(options.tilt_deg * M_PI / 180), s = std::sin(options.tilt_deg * M_PI / 180);
  std::vector<Vec3f> points(options.points);
  for (Vec3f& p : points) {
    const double x = u(rng), y0 = u(rng);
    const double z0 = options.amplitude * std::sin(k * x) * std::cos(k * y0) + 0.1 * x;
    const double y = c * y0 - s * z0, z = s * y0 + c * z0;
    // Offset like a scan in a camera frame (~1 m away): float coordinates far from 0.
    p = Vec3f(static_cast<float>(x - 0.3), static_cast<float>(y - 0.2),
              static_cast<float>(z + 0.9));
  }
  return points;
}

}  // namespace ironkit
