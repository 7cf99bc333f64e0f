#pragma once

#include <array>

#include "core/scan.h"

namespace ironkit {

// h in [0,1) (fraction of a turn), s and v in [0,1]; h = 0 for greys.
std::array<double, 3> RgbToHsv(const Rgb& rgb);

}  // namespace ironkit
