// Mock arm: joint integration with velocity limits, contact force, F/T sensor model, flattening.
#include <gtest/gtest.h>

#include <cmath>

#include "control/mock_arm.h"
#include "core/check.h"

namespace ironkit::control {
namespace {

// A board with a cloth height field: by default one ridge along x (for the flattening tests);
// `excess(x, y)` gives another field of heights above the flat cloth.
class RidgeCloth : public ContactSurface {
 public:
  static constexpr double kCell = 0.002, kFlat = 0.002, kRidge = 0.01;
  RidgeCloth() : RidgeCloth([](double, double y) { return std::abs(y) < 0.01 ? kRidge : 0.0; }) {}
  template <class F>
  explicit RidgeCloth(F excess) : n_(200), height_(n_ * n_, kFlat) {
    for (int iy = 0; iy < n_; ++iy)
      for (int ix = 0; ix < n_; ++ix) height_[iy * n_ + ix] = kFlat + excess(X(ix), Y(iy));
  }
  double X(int ix) const { return (ix - n_ / 2) * kCell; }
  double Y(int iy) const { return (iy - n_ / 2) * kCell; }
  double At(double x, double y) const {
    const int ix = static_cast<int>(std::lround(x / kCell)) + n_ / 2;
    const int iy = static_cast<int>(std::lround(y / kCell)) + n_ / 2;
    if (ix < 0 || iy < 0 || ix >= n_ || iy >= n_) return -1;
    return height_[iy * n_ + ix];
  }
  bool Sample(double x, double y, double* h) const override {
    *h = At(x, y);
    return *h >= 0;
  }
  void Press(const Eigen::Vector2d& c, double yaw, const Eigen::Vector2d& half, double keep) override {
    ++presses;
    for (int iy = 0; iy < n_; ++iy)
      for (int ix = 0; ix < n_; ++ix) {
        const Eigen::Vector2d d = Eigen::Rotation2Dd(-yaw) * (Eigen::Vector2d(X(ix), Y(iy)) - c);
        if (std::abs(d.x()) <= half.x() && std::abs(d.y()) <= half.y()) {
          float& h = height_[iy * n_ + ix];
          h = kFlat + keep * (h - kFlat);
        }
      }
  }
  int presses = 0;

 private:
  int n_;
  std::vector<float> height_;
};

// Joint angles that put the tcp at robot (x, y, z), iron vertical with yaw 0.
JointVector Pose(const ArmModel& model, double x, double y, double z) {
  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.translation() << x, y, z;
  JointVector seed;
  seed << -0.5, -0.35, 0.0, 1.05, 0.0, -0.5;
  const IkResult ik = model.SolvePosition(g, seed);
  EXPECT_TRUE(ik.ok()) << ToString(ik.status);
  return ik.q;
}

MockArmOptions Quiet() {
  MockArmOptions o;
  o.force_noise = 0;
  o.torque_noise = 0;
  o.robot_from_board.translation() << 0.15, -0.35, -0.22;
  return o;
}

TEST(MockArmOptions, DefaultsAreValid) { EXPECT_NO_THROW(MockArmOptions().Check()); }

TEST(MockArmOptions, InvalidThrows) {
  MockArmOptions o;
  o.control_period = 0;
  EXPECT_THROW(o.Check(), Error);
}

TEST(MockArm, PositionCommandsAreRateLimited) {
  const ArmModel model;
  MockArmOptions o = Quiet();
  MockArm arm(model, nullptr, o);
  ArmCommand c;
  c.mode = CommandMode::kPosition;
  c.value << 1.0, -0.5, 0, 0, 0, 0;
  arm.Send(c);
  // Largest joint moves 3 rad/s * 0.02 s = 0.06 rad; the other scaled alike (synchronous).
  EXPECT_NEAR(arm.q()(0), 0.06, 1e-12);
  EXPECT_NEAR(arm.q()(1), -0.03, 1e-12);
  EXPECT_NEAR(arm.time(), 0.02, 1e-15);
  for (int k = 0; k < 20; ++k) arm.Send(c);
  EXPECT_NEAR(arm.q()(0), 1.0, 1e-12);
}

TEST(MockArm, VelocityCommandsIntegrate) {
  const ArmModel model;
  MockArm arm(model, nullptr, Quiet());
  ArmCommand c;
  c.mode = CommandMode::kVelocity;
  c.value << 0.5, 0, 0, 0, 0, 10.0;  // joint 6 asks 10 rad/s: bounded to 3, all scaled
  arm.Send(c);
  EXPECT_NEAR(arm.q()(5), 0.06, 1e-12);
  EXPECT_NEAR(arm.q()(0), 0.003, 1e-12);
}

TEST(MockArm, ContactForceAndSensorReading) {
  const ArmModel model;
  FlatBoard board(0.5, 0.5, /*cloth=*/0.002);
  MockArmOptions o = Quiet();
  o.initial_q = Pose(model, 0.15, -0.35, -0.22 + 0.05);  // 5 cm above the board
  const Wrench free = MockArm(model, &board, o).Read().wrench;
  // Sensor z points into the tool: with the iron vertical the weight reads +m g along z.
  EXPECT_NEAR(free(2) - o.bias(2), o.force_scale * o.tool_mass * 9.81, 1e-6);
  // 1 mm below the board top: cloth fully compressed (2 mm) + 1 mm of board cover.
  o.initial_q = Pose(model, 0.15, -0.35, -0.22 - 0.001);
  MockArm arm(model, &board, o);
  const double expected_n = o.k_garment * 0.002 + o.k_board * 0.001;  // 6 + 20 N
  EXPECT_NEAR(arm.contact().normal_force, expected_n, 1e-3);  // IK solves to ~nm
  const Wrench w = arm.Read().wrench - free;
  EXPECT_NEAR(w(2), -o.force_scale * expected_n, 0.02);  // pressing reads negative f_z
  EXPECT_NEAR(w(0), 0.0, 1e-4);
  EXPECT_NEAR(w(4), 0.0, 1e-3);  // centred vertical press: no torque
}

TEST(MockArm, SensorNoiseIsSeeded) {
  const ArmModel model;
  MockArmOptions o = Quiet();
  o.force_noise = 2.0;
  MockArm a(model, nullptr, o), b(model, nullptr, o);
  EXPECT_EQ(a.Read().wrench, b.Read().wrench);
  o.seed = 2;
  MockArm c(model, nullptr, o);
  EXPECT_NE(MockArm(model, nullptr, Quiet()).Read().wrench(0), c.Read().wrench(0));
}

TEST(MockArm, MissingReadingFault) {
  const ArmModel model;
  MockArmOptions o = Quiet();
  o.fault_missing_wrench_from = 0.04;
  o.fault_missing_wrench_for = 0.04;
  MockArm arm(model, nullptr, o);
  std::vector<bool> has;
  for (int k = 0; k < 5; ++k) {
    has.push_back(arm.Read().has_wrench);
    arm.Send({});
  }
  EXPECT_EQ(has, (std::vector<bool>{true, true, false, false, true}));
}

TEST(MockArm, PressingFlattensTheRidgeUnderThePlateOnly) {
  const ArmModel model;
  RidgeCloth cloth;
  MockArmOptions o = Quiet();
  o.robot_from_board.translation() << 0.15, -0.35, -0.22;
  // Plate centred on the ridge, its sole at the flat cloth top: the ridge (3 of the 15 sample
  // rows across the plate, |y| < 1 cm) is compressed by its full 10 mm.
  o.initial_q = Pose(model, 0.15, -0.35, -0.22 + RidgeCloth::kFlat);
  MockArm arm(model, &cloth, o);
  EXPECT_NEAR(arm.contact().normal_force, o.k_garment * RidgeCloth::kRidge * 3.0 / 15.0, 1e-3);
  arm.Send({});  // hold one period
  EXPECT_EQ(cloth.presses, 3 * 27);  // the tiles of the 3 pressed sample rows, 27 samples each
  EXPECT_EQ(arm.contact().samples_pressed, 3 * 27);
  const double keep = std::exp(-o.control_period / o.flatten_time_constant);
  EXPECT_NEAR(cloth.At(0.0, 0.0) - RidgeCloth::kFlat, keep * RidgeCloth::kRidge, 1e-6);
  // Held at the same height, the lowered ridge pushes back less: a tile stops flattening once
  // its local pressure falls below flatten_min_pressure. Ridge pressure k h / A = 3000 N/m *
  // 0.01 m / 0.0091 m^2 = 3297 Pa; 3297 keep^(k-1) >= 550 Pa for the periods k = 1 .. 27.
  for (int k = 0; k < 39; ++k) arm.Send({});
  EXPECT_EQ(cloth.presses, 27 * 3 * 27);
  EXPECT_NEAR(cloth.At(0.0, 0.0) - RidgeCloth::kFlat, std::pow(keep, 27) * RidgeCloth::kRidge, 1e-6);
  // Beyond the plate's half length (0.065 m) the ridge is untouched.
  EXPECT_NEAR(cloth.At(0.1, 0.0) - RidgeCloth::kFlat, RidgeCloth::kRidge, 1e-9);
}

TEST(MockArm, LightTouchDoesNotFlatten) {
  const ArmModel model;
  RidgeCloth cloth;
  MockArmOptions o = Quiet();
  o.initial_q = Pose(model, 0.15, -0.35, -0.22 + RidgeCloth::kFlat + RidgeCloth::kRidge - 0.0002);
  MockArm arm(model, &cloth, o);
  EXPECT_GT(arm.contact().normal_force, 0.0);
  arm.Send({});
  EXPECT_GT(arm.contact().samples_in_contact, 0);
  EXPECT_EQ(arm.contact().samples_pressed, 0);
  EXPECT_EQ(cloth.presses, 0);
  EXPECT_NEAR(cloth.At(0.0, 0.0) - RidgeCloth::kFlat, RidgeCloth::kRidge, 1e-9);
}

// The plate rests on a tall fold under one corner (6 N in all, more than the 5 N that once
// flattened the whole plate footprint): only the cells under the touching samples are
// flattened; a low fold elsewhere under the plate, which the sole does not reach, stays.
TEST(MockArm, OneCornerTouchFlattensOnlyThatCorner) {
  const ArmModel model;
  constexpr double kTall = 0.025, kLow = 0.003;
  RidgeCloth cloth([](double x, double y) {
    if (x >= 0.027 && y >= 0.0125) return kTall;  // under the samples u >= 0.03, v >= 0.015 only
    if (y >= -0.02 && y <= -0.01) return kLow;    // a low fold across the plate
    return 0.0;
  });
  MockArmOptions o = Quiet();
  o.initial_q = Pose(model, 0.15, -0.35, -0.22 + RidgeCloth::kFlat + 0.004);  // sole 1 mm above the low fold
  MockArm arm(model, &cloth, o);
  EXPECT_GT(arm.contact().normal_force, 5.0);
  arm.Send({});
  EXPECT_EQ(arm.contact().samples_pressed, 8 * 5);  // u = 0.03 .. 0.065, v = 0.015 .. 0.035
  const double keep = std::exp(-o.control_period / o.flatten_time_constant);
  EXPECT_NEAR(cloth.At(0.05, 0.03) - RidgeCloth::kFlat, keep * kTall, 1e-6);
  EXPECT_NEAR(cloth.At(0.0, -0.016) - RidgeCloth::kFlat, kLow, 1e-9);   // low fold untouched
  EXPECT_NEAR(cloth.At(-0.05, 0.03) - RidgeCloth::kFlat, 0.0, 1e-9);    // flat cloth stays flat
}

}  // namespace
}  // namespace ironkit::control
