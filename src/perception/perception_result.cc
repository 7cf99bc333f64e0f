#include "perception/perception_result.h"

#include <cstdio>

namespace ironkit {

const char* ToString(PerceptionStatus status) {
  switch (status) {
    case PerceptionStatus::kOk: return "ok";
    case PerceptionStatus::kNoPlane: return "no_plane";
    case PerceptionStatus::kNoGarment: return "no_garment";
    case PerceptionStatus::kNoWrinkles: return "no_wrinkles";
  }
  return "unknown";
}

double PerceptionResult::Timing(const std::string& stage) const {
  for (const auto& [name, s] : timings_s)
    if (name == stage) return s;
  return 0.0;
}

std::string PerceptionResult::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "status=%s detector=%s garment_points=%zu wrinkle_pixels=%d wrinkleness=%.4f "
                "path=%zu total=%.3fs",
                ToString(status), detector.c_str(), garment.size(), wrinkle_pixels, wrinkleness,
                path_pixels.size(), Timing("total"));
  return buf;
}

}  // namespace ironkit
