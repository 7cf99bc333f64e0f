// TEO's right arm (six revolute joints, r31 -> r15) with the iron as the tool, built as an
// orocos-KDL chain from ../shared/teo-right-arm.md. KDL stays inside teo_arm.cc (pimpl): this
// header speaks Eigen.
//
// Frames
//   robot : TEO's waist frame (x forward, y left, z up). The ironing path arrives in it.
//   r15   : the last wrist body; at q = 0 all frames are aligned with the robot frame and the
//           arm hangs straight down (-z).
//   tcp   : tool-centre point, the centre of the iron's sole plate, tcp_offset in r15
//           (default (0, 0, -0.29) m). The sole plate's outward normal is -z of the tcp frame,
//           so "iron perpendicular to the board" = tcp z-axis along the board's up normal.
//   sensor: the JR3 wrist F/T sensor, at the r15 origin, z pointing into the tool (see
//           mock_arm.h); only its pose is defined here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ironkit::control {

constexpr int kArmJoints = 6;
using JointVector = Eigen::Matrix<double, kArmJoints, 1>;
using Twist = Eigen::Matrix<double, 6, 1>;  // (linear m/s, angular rad/s) in the robot frame

// Joint names and limits (degrees) from teo-right-arm.md.
extern const std::array<const char*, kArmJoints> kJointNames;
extern const std::array<double, kArmJoints> kJointLowerDeg;
extern const std::array<double, kArmJoints> kJointUpperDeg;

struct ArmModelOptions {
  // Trunk joints are not part of the arm chain; they are held at these angles (deg). The
  // authors turned the trunk before ironing; 0 keeps the arm's base at the waist frame's axes.
  double axial_trunk_deg = 0.0;    // limits -45 .. 45
  double frontal_trunk_deg = 0.0;  // limits -10 .. 10
  // Centre of the sole plate in r15 (m): teo-right-arm.md "about 0.29 m below r15 along -z".
  Eigen::Vector3d tcp_offset{0.0, 0.0, -0.29};
  // Joint velocity bound (rad/s) applied to every velocity solution (model maximum: 3 rad/s;
  // near singularities the pseudo-inverse can ask for much more).
  double max_joint_velocity = 1.0;
  // Joint limits are shrunk by this margin (deg) when checking solutions, so a command is
  // never exactly at the mechanical stop.
  double joint_limit_margin_deg = 0.5;
  // Position IK (KDL ChainIkSolverPos_LMA): convergence and iteration bound.
  double ik_eps = 1e-6;      // LMA's error norm (weighted, ~ m and rad)
  int ik_max_iterations = 500;
  // A solution counts only when its tcp position error is below this (m) and its
  // orientation error below ik_orientation_tolerance (rad).
  double ik_position_tolerance = 1e-3;
  double ik_orientation_tolerance = 5e-3;
  // Velocity IK (KDL ChainIkSolverVel_pinv): singular values below this are treated as zero.
  double pinv_eps = 1e-5;
  void Check() const;
};

enum class IkStatus { kOk, kNoConvergence, kJointLimit };
const char* ToString(IkStatus status);  // "ok", "no_convergence", "joint_limit"

struct IkResult {
  IkStatus status = IkStatus::kNoConvergence;
  JointVector q = JointVector::Zero();
  double position_error = 0.0;     // m, |p(q) - p_goal|
  double orientation_error = 0.0;  // rad
  bool ok() const { return status == IkStatus::kOk; }
};

struct VelocityIkResult {
  JointVector qdot = JointVector::Zero();
  double scale = 1.0;       // < 1 when the solution was scaled down to max_joint_velocity
  bool singular = false;    // KDL reported a (near-)singular pseudo-inverse
};

class ArmModel {
 public:
  // @throws Error on invalid options.
  explicit ArmModel(const ArmModelOptions& options = {});
  ~ArmModel();
  ArmModel(const ArmModel& other);
  ArmModel& operator=(const ArmModel& other);

  const ArmModelOptions& options() const;
  Eigen::Isometry3d RobotFromTcp(const JointVector& q) const;
  Eigen::Isometry3d RobotFromR15(const JointVector& q) const;
  // Position IK from a seed (LMA); the solution is checked against the joint limits.
  IkResult SolvePosition(const Eigen::Isometry3d& robot_from_tcp_goal, const JointVector& seed) const;
  // Tries each seed in order and returns the first kOk solution; when none is kOk, the result
  // of the first seed (its status says why). Deterministic.
  IkResult SolvePositionMultiStart(const Eigen::Isometry3d& robot_from_tcp_goal,
                                   const std::vector<JointVector>& seeds) const;
  // qdot = J^+(q) twist (KDL SVD pseudo-inverse), scaled uniformly so that every
  // |qdot_i| <= max_joint_velocity (the direction of motion is kept).
  VelocityIkResult SolveVelocity(const JointVector& q, const Twist& twist_robot) const;

  bool WithinLimits(const JointVector& q) const;  // with the margin
  // Index of the first joint outside its limits (with margin), or -1.
  int FirstJointOutsideLimits(const JointVector& q) const;
  JointVector Lower() const;  // rad, with margin
  JointVector Upper() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

JointVector DegToRad(const JointVector& deg);
JointVector RadToDeg(const JointVector& rad);

}  // namespace ironkit::control
