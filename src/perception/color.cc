#include "perception/color.h"

#include <algorithm>
#include <cmath>

namespace ironkit {

std::array<double, 3> RgbToHsv(const Rgb& rgb) {
  const double r = rgb[0] / 255.0, g = rgb[1] / 255.0, b = rgb[2] / 255.0;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const double delta = mx - mn;
  double h = 0.0;
  if (delta > 1e-12) {
    if (mx == r) h = std::fmod((g - b) / delta, 6.0);
    else if (mx == g) h = (b - r) / delta + 2.0;
    else h = (r - g) / delta + 4.0;
    h /= 6.0;
    if (h < 0) h += 1.0;
  }
  const double s = mx > 1e-12 ? delta / mx : 0.0;
  return {h, s, mx};
}

Eigen::Vector3d HsvCone(const Rgb& rgb) {
  const auto hsv = RgbToHsv(rgb);
  return {hsv[1] * std::cos(2 * M_PI * hsv[0]), hsv[1] * std::sin(2 * M_PI * hsv[0]), hsv[2]};
}

}  // namespace ironkit
