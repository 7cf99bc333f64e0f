#pragma once

#include <Eigen/Core>
#include <array>

#include "core/scan.h"

namespace ironkit {

// h in [0,1) (fraction of a turn), s and v in [0,1]; h = 0 for greys.
std::array<double, 3> RgbToHsv(const Rgb& rgb);

// The HSV cone (s cos 2 pi h, s sin 2 pi h, v): greys have no hue, reds do not wrap around.
Eigen::Vector3d HsvCone(const Rgb& rgb);

}  // namespace ironkit
