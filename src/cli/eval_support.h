// What `ironkit eval` supplies to the orchestration of eval/run.h: the render module's figure
// writers, and stopping on SIGINT / SIGTERM.
#pragma once

#include <signal.h>

#include <string>
#include <vector>

#include "eval/run.h"

namespace ironkit::cli {

// The render module's per-scan figures `names` (render::WriteScanFigures, 640 x 480) and the
// Table I charts (table1_jsi.png, table1_time.png; a failure is a warning). Empty writers when
// ironkit is built without the render module.
eval::FigureWriters RenderFigures(const std::vector<std::string>& names);

// While one lives, SIGINT / SIGTERM stop the evaluation: no new scan starts, the scans in
// flight finish, the report is written for what finished; a second signal abandons the scans
// in flight at once (_exit(128 + signal): the log already holds every finished scan).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static bool Stopped();
  static int ExitCode();      // 128 + the signal
  static std::string Name();  // "SIGINT" or "SIGTERM"

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace ironkit::cli
