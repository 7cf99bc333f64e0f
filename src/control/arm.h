// The arm interface the ironing controller talks to, and what crosses it: joint positions, the
// wrist force/torque reading (sensor internal units, IU) and a clock; commands are joint
// positions or joint velocities for the next control period.
//
// One control step: reading = arm.Read(); command = controller.Step(reading); arm.Send(command)
// (Send advances the arm's clock by one control period).
#pragma once

#include <Eigen/Core>
#include <string>

#include "control/teo_arm.h"

namespace ironkit::control {

using Wrench = Eigen::Matrix<double, 6, 1>;  // (fx, fy, fz, tx, ty, tz), IU, sensor frame

struct ArmReading {
  double time = 0.0;            // s, the arm's clock
  JointVector q = JointVector::Zero();  // rad, measured joint positions
  bool has_wrench = false;      // false when the F/T reading is missing this step
  Wrench wrench = Wrench::Zero();
};

enum class CommandMode { kNone, kPosition, kVelocity };
const char* ToString(CommandMode mode);  // "none", "position", "velocity"
// @throws Error for an unknown name.
CommandMode CommandModeFromString(const std::string& name);

struct ArmCommand {
  CommandMode mode = CommandMode::kNone;  // kNone: hold the current position
  JointVector value = JointVector::Zero();  // rad (position) or rad/s (velocity)
};

class Arm {
 public:
  virtual ~Arm() = default;
  virtual double ControlPeriod() const = 0;  // s
  virtual ArmReading Read() = 0;
  virtual void Send(const ArmCommand& command) = 0;
};

}  // namespace ironkit::control
