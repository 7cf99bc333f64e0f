// The paper's perception (section II-A) as one call: scan in, PerceptionResult out.
// Each stage has its own Options struct (see the stage headers); PerceptionOptions gathers
// them so a run is reproducible from one JSON config.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/scan.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit {

// What runs on the same scan can share (issue 25: eval runs seven detectors on each scan, and
// the up axis, board plane and garment segmentation were 60-70 % of each run): the scene
// (stages 1-2) and the garment's normals of the last run, each kept with the options it
// depends on. A later run reuses them only when its options for them are the same (SceneKey,
// ToJson(normals)), so its result is the one it would compute itself; its timings list the
// reused stages with the times measured when they ran. One memo serves one scan (the caller
// keeps it while the scan lives); an empty memo reuses nothing.
struct PerceptionMemo {
  const Scan* scan = nullptr;
  std::string scene_key;
  bool scene_found = false;     // false: the scene run ended with no plane / no garment
  PerceptionResult scene;       // the result after stage 2, timings of stages 1-2 included
  std::string normals_key;      // "" = no normals kept
  NormalsResult normals;
  double normals_s = 0.0;
};

// The options the scene (up axis, plane, segmentation) depends on, as one string: every option
// but those only the later stages read (detector, normals, descriptors, projection, region,
// path, robot frame). A new option is part of the key until it is listed as a later stage's.
std::string SceneKey(const PerceptionOptions& options);

// @throws Error on invalid options (Check()); never for "nothing found" (see status).
// memo: nullptr, or a memo of the same scan that this run reads and updates.
PerceptionResult RunPerception(const Scan& scan, const PerceptionOptions& options,
                               PerceptionMemo* memo = nullptr);

}  // namespace ironkit
