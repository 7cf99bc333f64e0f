// The paper's iterative force-controlled path-following ironing (section II-B), one control
// step at a time, so the same code drives a mock arm, a recorded log or (one day) a robot.
//
// Stages: approach (pre-programmed joint waypoints, then the pose at approach_height above the
// first path waypoint with the iron perpendicular to the board: tcp z-axis = robot +z), tare
// (average the F/T reading while still), vertical descent until the tared reading passes
// f_d, path following with the control vector
//   c_x = c_t cos(atan2(w_y - y, w_x - x)),  c_y = c_t sin(...),
//   c_z(k) = c_z(k-1) + K_f (f_dz - f_z) dt  (K_f per second, dt the control period)
// toward the current waypoint w = w(i), then ascent.
// How c becomes a joint command (both of the paper's options):
//   kVelocity: x_dot_d = (c_x, c_y, c_z) m/s (plus an orientation-holding angular velocity);
//              q_dot = J^+(q) x_dot_d (KDL SVD pseudo-inverse), bounded.
//   kPosition: Delta x_d = c dt applied to the measured tcp pose, q_cmd = LMA IK of the target.
// The path is in the robot frame; the board is assumed horizontal (robot z up), as the paper's
// law (x, y along the board, z along its normal) assumes.
//
// Waypoint switching (the authors' code could skip waypoints and loop forever): only the
// current waypoint i is considered; it is reached when the tool is within waypoint_tolerance
// of it horizontally OR has crossed the line through it perpendicular to the direction from
// where the tool was when i became current. The index advances by at most one per step, so
// no waypoint is skipped, and each waypoint has a time budget, so the loop ends (kStalled).
//
// Safety: a tared force norm above force_limit, an IK failure, a joint limit, or F/T
// readings missing for longer than sensor_timeout abort: the iron is lifted (ascent) and the
// reason goes in the result.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "control/arm.h"
#include "control/teo_arm.h"

namespace ironkit::control {

enum class Strategy { kPosition, kVelocity };
const char* ToString(Strategy strategy);  // "position", "velocity"
Strategy StrategyFromString(const std::string& name);  // @throws Error

enum class Phase { kApproach, kMoveAbove, kTare, kDescent, kFollow, kAscent, kDone };
const char* ToString(Phase phase);  // "approach", "move_above", "tare", "descent", ...

enum class AbortReason {
  kNone,
  kForceLimit,     // tared force norm above force_limit
  kIkFailure,      // position IK did not converge / velocity IK failed
  kJointLimit,     // a solution or the measured position outside the joint limits
  kSensorTimeout,  // no F/T reading for longer than sensor_timeout
  kNoContact,      // descended max_descent without passing f_d
  kStalled,        // a waypoint (or approach target) not reached within its time budget
  kEmptyPath,      // nothing to iron
};
const char* ToString(AbortReason reason);  // "none", "force_limit", "ik_failure", ...

struct ControllerOptions {
  Strategy strategy = Strategy::kVelocity;  // the paper's velocity + force loop
  // Pre-programmed approach (deg), the authors' waypoints (teo-right-arm.md); each must be
  // inside the joint limits.
  std::vector<JointVector> approach_deg = {
      (JointVector() << 0, 0, 0, 0, 0, 0).finished(),
      (JointVector() << -40, -30, 0, 30, 0, 0).finished(),
      (JointVector() << -40, -70, 0, 30, 0, 0).finished(),
      (JointVector() << 30, -70, 0, 30, 0, 0).finished(),
      (JointVector() << 29.88, -37.24, 7.15, 61.16, 51.67, -48.75).finished()};
  double approach_joint_speed = 0.6;  // rad/s, joint-space interpolation speed (largest joint)
  // Fixed height (m) of the end of the approach above the first waypoint (paper: "fixed height").
  double approach_height = 0.06;
  // Yaw (deg, robot frame) of the iron's x-axis (its long axis) while ironing.
  double tool_yaw_deg = -45.0;
  // Extra IK seed (deg) for the pose above the first waypoint, used when LMA from the end of
  // the approach does not converge: an elbow-bent posture with the iron vertical.
  JointVector ironing_seed_deg = (JointVector() << -30, -20, 0, 60, 0, -30).finished();
  double tare_time = 0.2;  // s of still readings averaged to remove bias and the iron's weight
  double descent_speed = 0.01;  // m/s (paper's x_dz; authors: 5 mm steps or 3-30 mm/s)
  // Paper's contact threshold f_d = ((0, 0, -200), (0, 25, 0)) IU, tared reading.
  Wrench contact_threshold = (Wrench() << 0, 0, -200, 0, 25, 0).finished();
  // kAny: contact when any nonzero component of f_d is passed (same sign, at least as large);
  // kAll: all of them. The paper's tuple mixes a force and a torque; with the iron centred
  // under the sensor a vertical press makes almost no torque, so kAll would never fire.
  enum class ContactRule { kAny, kAll } contact_rule = ContactRule::kAny;
  double tangential_speed = 0.02;  // m/s, c_t (authors: 1.5 mm/s .. 30 mm/s)
  // K_f, (m/s) per IU per second: c_z integrates the force error over time,
  //   c_z(k) = c_z(k-1) + K_f (f_dz - f_z) dt,
  // so the loop gain does not depend on the control period (50 Hz mock, the authors' 10 Hz,
  // a recorded log). With the mock's contact damping this gives a well-damped loop (see
  // controller.cc); the authors tried 0.05 .. 0.1 per step in their units.
  double force_gain = 7.5e-4;  // = the former 1.5e-5 (m/s)/IU per 20 ms step
  double max_vertical_speed = 0.02;  // m/s, |c_z| bound (the authors' integrator was unclamped)
  double orientation_gain = 2.0;     // 1/s, velocity strategy: holds the iron perpendicular
  double waypoint_tolerance = 0.003;  // m; below the 5 mm path pixel spacing so none is skipped
  // Time budget per waypoint: factor * distance / c_t + margin (s), then kStalled.
  double waypoint_time_factor = 3.0;
  double waypoint_time_margin = 2.0;
  double approach_timeout = 30.0;   // s per approach target
  double ascent_speed = 0.02;       // m/s
  double ascent_distance = 0.06;    // m
  double max_descent = 0.15;        // m below the start of the descent, then kNoContact
  double force_limit = 800.0;       // IU of tared force norm (4 x |f_dz|: 40 N in the mock)
  double sensor_timeout = 0.1;      // s without an F/T reading
  double settle_time = 0.5;         // s after contact excluded from the steady-state stats
  void Check() const;
};

// Statistics of e = f_z - f_dz (tared, IU) over the samples of the follow phase.
struct ForceStats {
  int samples = 0;
  double mean = 0.0;
  double rms = 0.0;
  double max_abs = 0.0;
  double mean_abs = 0.0;
};

struct IroningResult {
  AbortReason abort_reason = AbortReason::kNone;
  std::string abort_detail;   // what exactly failed (joint, value, step)
  bool completed = false;     // every waypoint visited, then lifted
  int steps = 0;
  double sim_time = 0.0;      // s of arm clock from the first to the last step
  double contact_time = -1.0;  // arm clock when contact was detected, -1 = never
  int contact_step = -1;
  double follow_time = 0.0;   // s spent following the path in contact
  std::vector<int> visited;          // waypoint indices in the order they were reached
  std::vector<double> visit_times;   // arm clock
  ForceStats force;                  // whole follow phase
  ForceStats force_steady;           // after settle_time
  std::vector<std::pair<std::string, double>> phase_start;  // phase -> arm clock
  std::string BriefReport() const;
};

class IroningController {
 public:
  // path_robot: waypoints (m, robot frame). @throws Error on invalid options or approach
  // waypoints outside the joint limits.
  IroningController(const ArmModel& model, std::vector<Eigen::Vector3d> path_robot,
                    const ControllerOptions& options, double control_period);
  ArmCommand Step(const ArmReading& reading);
  bool done() const { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }
  const IroningResult& result() const { return result_; }

 private:
  void Enter(Phase phase, double time);
  void Abort(AbortReason reason, const std::string& detail, double time);
  ArmCommand Hold() const;
  // One Cartesian step with linear velocity v (m/s, robot frame) and target orientation.
  // On failure aborts (or, during ascent, stops) and returns a hold command.
  ArmCommand CartesianStep(const ArmReading& reading, const Eigen::Vector3d& v,
                           const Eigen::Matrix3d& rotation_target);
  ArmCommand JointStepToward(const JointVector& goal, const ArmReading& reading, bool* arrived);
  bool ContactPassed(const Wrench& tared) const;
  void AccumulateForce(double error, double time);

  ArmModel model_;
  std::vector<Eigen::Vector3d> path_;
  ControllerOptions options_;
  double dt_;
  Phase phase_ = Phase::kApproach;
  IroningResult result_;
  bool initialised_ = false;
  double start_time_ = 0.0, phase_time_ = 0.0;
  int approach_index_ = 0;
  JointVector q_cmd_ = JointVector::Zero();
  JointVector above_q_ = JointVector::Zero();
  Eigen::Matrix3d rotation_des_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rotation_ascent_ = Eigen::Matrix3d::Identity();
  Wrench tare_sum_ = Wrench::Zero();
  int tare_count_ = 0;
  Wrench tare_ = Wrench::Zero();
  bool tared_ = false;
  double last_wrench_time_ = 0.0;
  double descent_start_z_ = 0.0, ascent_start_z_ = 0.0;
  double c_z_ = 0.0;
  std::size_t wp_index_ = 0;
  Eigen::Vector2d wp_from_ = Eigen::Vector2d::Zero();
  double wp_deadline_ = 0.0;
  // Force accumulators (sum, sum of squares, sum of |e|).
  double f_sum_ = 0, f_sq_ = 0, f_abs_ = 0, fs_sum_ = 0, fs_sq_ = 0, fs_abs_ = 0;
};

// One control step as it crossed the arm interface (what a log line holds).
struct StepRecord {
  int step = 0;
  Phase phase = Phase::kApproach;  // phase after the step
  ArmReading reading;
  ArmCommand command;
};

// Drives the controller against `arm` until done (or max_steps, then kStalled).
// records: when non-null, every step is appended.
IroningResult RunIroning(Arm& arm, const ArmModel& model, const std::vector<Eigen::Vector3d>& path_robot,
                         const ControllerOptions& options, std::vector<StepRecord>* records,
                         int max_steps = 200000);

// Replays recorded steps: the controller is driven with the recorded readings and each of its
// commands must match the recorded one (same mode, every joint within tolerance rad or
// rad/s); the controller must also finish exactly when the record ends.
// Default command tolerance of a replay (rad or rad/s): logs store doubles exactly, so a replay
// of the same controller matches to rounding; the CLI uses the same value.
constexpr double kReplayTolerance = 1e-9;
struct ReplayResult {
  bool ok = true;
  int mismatch_step = -1;   // step number of the first mismatch
  std::string message;      // what differed
  int steps = 0;            // steps replayed
  IroningResult result;     // the replayed controller's result
};
ReplayResult ReplayIroning(const std::vector<StepRecord>& records, const ArmModel& model,
                           const std::vector<Eigen::Vector3d>& path_robot,
                           const ControllerOptions& options, double control_period,
                           double tolerance = kReplayTolerance);

}  // namespace ironkit::control
