// The arm log: what crossed the arm interface, one JSON object per line (JSONL), so a run can
// be replayed against the controller (RecordedArm / ReplayIroning) and diffed in CI.
//
// Format (version 2; version 1 had force_gain per control step: read as force_gain / control_period). Every line is
// an object with "type":
//   {"type": "run", "version": 2, "run": R, "iteration": I, "control_period": s,
//    "arm_model": {ArmModelOptions}, "controller": {ControllerOptions},
//    "path_robot": [[x, y, z], ...]}                      -- starts ironing run R
//   {"type": "step", "run": R, "step": K, "t": s, "phase": "follow",
//    "q": [6 rad], "wrench": [fx, fy, fz, tx, ty, tz] IU or null when the reading was missing,
//    "command": {"mode": "none"|"position"|"velocity", "value": [6 rad or rad/s]}}
//   one per control step of run R, K = 0, 1, ...; "phase" is the controller phase after the
//   step (informative, not checked on replay).
//   {"type": "end", "runs": N, "steps": S}                -- last line: totals, so a truncated
//   or shortened log is an error. Version 1 logs (no end line) are still read, unchecked.
//   run, iteration, step and the totals are whole numbers (5, not 5.0).
// Doubles are written with enough digits to round-trip exactly.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/teo_arm.h"

namespace ironkit::control {

struct ArmLogRun {
  int run = 0;
  int iteration = 0;
  double control_period = 0.02;
  ArmModelOptions arm_model;
  ControllerOptions controller;
  std::vector<Eigen::Vector3d> path_robot;
  std::vector<StepRecord> steps;
};

struct ArmLog {
  std::vector<ArmLogRun> runs;
};

nlohmann::json ToJson(const ArmModelOptions& options);
nlohmann::json ToJson(const ControllerOptions& options);
nlohmann::json ToJson(const IroningResult& result);
// @throws Error naming the missing/bad field.
ArmModelOptions ArmModelOptionsFromJson(const nlohmann::json& j);
ControllerOptions ControllerOptionsFromJson(const nlohmann::json& j);

constexpr int kArmLogVersion = 2;

std::string ArmLogRunHeader(const ArmLogRun& run);       // one line, no newline
std::string ArmLogStepLine(int run, const StepRecord& s);  // one line, no newline
std::string ArmLogFooter(std::size_t runs, std::size_t steps);  // the "end" line, no newline

// @throws FileError ("FILE: problem") when the file cannot be written.
void WriteArmLog(const std::string& path, const ArmLog& log);
// @throws FileError ("FILE:LINE: problem") on unreadable or malformed content.
ArmLog ReadArmLog(const std::string& path);

}  // namespace ironkit::control
