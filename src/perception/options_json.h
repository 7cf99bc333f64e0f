// PerceptionOptions <-> JSON, so a run is reproducible from its config file, and
// `--set a.b=value` overrides by dotted path. Unknown keys are errors (a typo must not be
// silently ignored).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "perception/perception_options.h"

namespace ironkit {

nlohmann::json ToJson(const PerceptionOptions& options);
// Applies the keys present in `j` on top of `base`. @throws Error naming an unknown key or a
// value of the wrong type.
PerceptionOptions FromJson(const nlohmann::json& j, const PerceptionOptions& base);
// "region.lower_threshold=0.3" (value parsed as JSON, else taken as a string).
PerceptionOptions ApplySetting(const std::string& assignment, const PerceptionOptions& base);

nlohmann::json ToJson(const Eigen::Isometry3d& transform);  // 4x4 row-major nested array
Eigen::Isometry3d IsometryFromJson(const nlohmann::json& j);  // @throws Error

}  // namespace ironkit
