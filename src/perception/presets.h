// Named option presets. "paper": exactly the paper's pipeline (Estevez et al. 2017, III-B)
// with the paper's parameters and the WiLD detector: every deviation of the README's
// deviations table set to its paper value. The rows the paper gives no value for (an
// implementation detail it does not describe) keep ironkit's default and say so in `note`.
#pragma once

#include <string>
#include <vector>

#include "perception/perception_options.h"

namespace ironkit {

struct PresetSetting {
  std::string field;  // dotted option path, as in the README table and `--set`
  std::string value;  // JSON value, as `--set field=value` takes it; "" = kept (see note)
  std::string note;   // what the paper says
};

// Every option of the README's deviations table, with its paper value (or why it is kept).
const std::vector<PresetSetting>& PaperPresetSettings();

// The "field=value" assignments of a preset, in order, for `--set`-style application.
// Known presets: "paper". @throws Error naming the preset when unknown.
std::vector<std::string> PresetAssignments(const std::string& preset);
// The detector a preset runs ("wild" for "paper"). @throws Error when unknown.
std::string PresetDetector(const std::string& preset);

// `base` with the paper preset applied (detector "wild").
PerceptionOptions PaperOptions(const PerceptionOptions& base = PerceptionOptions());

}  // namespace ironkit
