#include "control/arm.h"

#include "core/check.h"

namespace ironkit::control {

const char* ToString(CommandMode mode) {
  switch (mode) {
    case CommandMode::kNone: return "none";
    case CommandMode::kPosition: return "position";
    case CommandMode::kVelocity: return "velocity";
  }
  return "?";
}

CommandMode CommandModeFromString(const std::string& name) {
  if (name == "none") return CommandMode::kNone;
  if (name == "position") return CommandMode::kPosition;
  if (name == "velocity") return CommandMode::kVelocity;
  throw Error("unknown command mode '" + name + "' (expected none, position or velocity)");
}

}  // namespace ironkit::control
