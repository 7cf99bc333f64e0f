// The paper's perception (section II-A) as one call: scan in, PerceptionResult out.
// Each stage has its own Options struct (see the stage headers); PerceptionOptions gathers
// them so a run is reproducible from one JSON config.
#pragma once

#include <optional>
#include <string>

#include "core/scan.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit {

// @throws Error on invalid options (Check()); never for "nothing found" (see status).
PerceptionResult RunPerception(const Scan& scan, const PerceptionOptions& options);

}  // namespace ironkit
