// A simulated TEO right arm with the iron, an ironing board and a garment.
//
// Joints: kinematic. Each period a position command is approached at no more than
// max_joint_velocity per joint (the whole step scaled, so the motion stays synchronous); a
// velocity command is clamped to the same bound and integrated (explicit Euler).
//
// Contact (sole plate vs board/garment): the sole plate is a rectangle of plate_half_extents
// in the tcp frame's xy plane, sampled on a grid of sample_spacing. For each sample i at
// board-frame height z_i over a surface point with cloth height h_i (0 on bare board):
//   cloth compression d_c = clamp(h_i - z_i, 0, h_i)    (the garment: a thin compliant layer)
//   board compression d_b = max(0, -z_i)                 (the padded board cover, stiffer)
//   F_i = (k_garment d_c + k_board d_b + c (-dz/dt)) / samples, clamped >= 0, along board +z,
// stiffnesses and damping given for the whole plate. Off the board (no surface) F_i = 0, and
// so is a sample more than board_thickness below the top (it is under the board, not in it:
// the mock models the top surface only, not collisions of the arm or the iron's body with
// the board's edges or underside).
// Friction: mu * sum F_i opposite to the plate's horizontal velocity (smoothed below 1 mm/s).
// The net force acts at the centre of pressure.
//
// F/T sensor (JR3 at the wrist): frame at the r15 origin rotated 180 deg about x (z points
// into the tool, so pressing reads NEGATIVE f_z as in the paper's f_d). It reads the force
// and torque (about its origin) that the environment and gravity apply to the tool,
//   reading = scale * (R_sensor^T [F ; (p - o) x F]) + bias + N(0, sigma)   [IU]
// with force_scale IU/N and torque_scale IU/(N m). The controller tares the bias and the
// iron's weight before descending.
//
// Flattening model: each contact sample stands for the tile around it (sample spacing x sample
// spacing, centred on the sample; the edge samples' tiles reach half a spacing past the plate's
// edge, where those samples read the cloth). A tile whose sample presses with a local pressure of at
// least flatten_min_pressure keeps exp(-dt / flatten_time_constant) of the excess height over
// the flat cloth of the garment cells under it, per period (heat + pressure relax the fold; a
// pass of a few tenths of a second flattens it). Cells under tiles that do not touch, or touch
// lightly, are left as they are: a plate resting on one corner irons only that corner.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "control/arm.h"
#include "control/teo_arm.h"

namespace ironkit::control {

// What the sole plate presses on, in the board frame (z = 0 is the bare board top).
// The synthetic scene's garment height field is adapted to this in the closed loop.
class ContactSurface {
 public:
  virtual ~ContactSurface() = default;
  // false when (x, y) is off the board (nothing to touch). cloth_height: height of the
  // cloth surface above the board top at (x, y), 0 where there is no garment.
  virtual bool Sample(double x, double y, double* cloth_height) const = 0;
  // Flattening: cells under the rectangle keep keep_fraction of their excess height.
  virtual void Press(const Eigen::Vector2d& centre_board, double yaw_rad,
                     const Eigen::Vector2d& half_extents, double keep_fraction) = 0;
};

// A bare board: an axis-aligned rectangle |x| <= half_x, |y| <= half_y, optionally covered
// everywhere by a flat cloth layer of `cloth` m. Press does nothing.
class FlatBoard : public ContactSurface {
 public:
  FlatBoard(double half_x, double half_y, double cloth = 0.0)
      : half_x_(half_x), half_y_(half_y), cloth_(cloth) {}
  bool Sample(double x, double y, double* cloth_height) const override;
  void Press(const Eigen::Vector2d&, double, const Eigen::Vector2d&, double) override {}

 private:
  double half_x_, half_y_, cloth_;
};

struct MockArmOptions {
  double control_period = 0.02;  // s; 50 Hz (the paper gives no rate; the authors' loop ran at 10 Hz)
  double max_joint_velocity = 3.0;  // rad/s, the model's maximum (teo-right-arm.md)
  JointVector initial_q = JointVector::Zero();  // rad, arm hanging down
  // Board pose: where the mock puts the board relative to the robot.
  Eigen::Isometry3d robot_from_board = Eigen::Isometry3d::Identity();
  // Sole plate: the bottom face of the iron box (half extents 0.065 x 0.035 m).
  Eigen::Vector2d plate_half_extents{0.065, 0.035};
  double sample_spacing = 0.005;  // m, contact samples on the plate (27 x 15)
  double k_garment = 3000.0;      // N/m over the plate; cloth compresses a few mm under 10 N
  double k_board = 20000.0;       // N/m over the plate; padded board cover
  double board_thickness = 0.03;  // m, top cover + frame (synth Board::thickness)
  // N s/m over the plate. Cloth and foam are strongly damped (relaxation time c/k ~ 0.05-0.3 s);
  // this is also what damps the paper's integrating force law.
  double damping = 1000.0;
  double friction = 0.3;          // Coulomb coefficient, cotton on a steel sole plate
  // Tool (iron) mass and centre of mass in r15, for the weight the sensor reads.
  double tool_mass = 1.2;          // kg, a household iron
  Eigen::Vector3d tool_com_r15{0.0, 0.0, -0.2};
  // Sensor.
  double force_scale = 20.0;   // IU/N: the paper's f_dz = -200 IU is then a 10 N press
  double torque_scale = 200.0; // IU/(N m)
  Wrench bias = (Wrench() << 12.0, -7.0, 30.0, 1.5, -2.0, 0.5).finished();  // IU, arbitrary
  double force_noise = 2.0;    // IU, 1 sigma per axis (0.1 N)
  double torque_noise = 0.5;   // IU
  std::uint64_t seed = 1;
  // Flattening. Local pressure (N/m^2) a sample must press with to flatten its tile: 550 Pa is
  // 5 N (half the paper's 10 N press) spread over the whole 0.13 x 0.07 m plate.
  double flatten_min_pressure = 550.0;
  double flatten_time_constant = 0.3;  // s
  // Injected faults (for tests and what-if runs). Times are arm clock seconds; < 0 = off.
  double fault_missing_wrench_from = -1.0;  // F/T readings missing from this time ...
  double fault_missing_wrench_for = 0.0;    // ... for this long (s)
  double fault_force_spike_from = -1.0;     // an extra force along -z_sensor (IU) from this time
  double fault_force_spike = 0.0;           // IU
  void Check() const;
};

// Ground truth of the last period, for tests and logs.
struct MockContactState {
  double normal_force = 0.0;  // N, total along board +z
  int samples_in_contact = 0;
  int samples_pressed = 0;  // samples whose tile was flattened this period
  Eigen::Vector3d tcp_board = Eigen::Vector3d::Zero();
  bool pressing = false;  // flattening active this period (samples_pressed > 0)
};

class MockArm : public Arm {
 public:
  // `surface` may be null (no board: free space); it must outlive the arm.
  // @throws Error on invalid options.
  MockArm(const ArmModel& model, ContactSurface* surface, const MockArmOptions& options);
  double ControlPeriod() const override { return options_.control_period; }
  ArmReading Read() override;
  void Send(const ArmCommand& command) override;

  const JointVector& q() const { return q_; }
  double time() const { return time_; }
  const MockContactState& contact() const { return contact_; }
  // The sensor reading without bias/noise/weight (IU), of the current state.
  Wrench TrueContactWrench() const { return true_contact_wrench_; }
  const MockArmOptions& options() const { return options_; }

 private:
  void UpdateContact(double dt, bool flatten);

  ArmModel model_;
  ContactSurface* surface_;
  MockArmOptions options_;
  JointVector q_;
  double time_ = 0.0;
  Eigen::Vector3d last_tcp_robot_;
  Eigen::Vector3d tcp_velocity_ = Eigen::Vector3d::Zero();  // robot frame, m/s
  Wrench wrench_sensor_iu_ = Wrench::Zero();   // with weight, before bias/noise
  Wrench true_contact_wrench_ = Wrench::Zero();
  MockContactState contact_;
  std::mt19937_64 rng_;
};

}  // namespace ironkit::control
