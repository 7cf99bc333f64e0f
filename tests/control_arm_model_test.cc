// TEO right-arm model: forward kinematics against the facts, IK round trips, velocity bounds.
#include <gtest/gtest.h>

#include <random>

#include "control/teo_arm.h"
#include "core/check.h"

namespace ironkit::control {
namespace {

TEST(ArmModelOptions, DefaultsAreValid) { EXPECT_NO_THROW(ArmModelOptions().Check()); }

TEST(ArmModelOptions, InvalidNamesFieldAndBound) {
  ArmModelOptions o;
  o.max_joint_velocity = 5.0;
  try {
    o.Check();
    FAIL() << "expected a throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ArmModelOptions.max_joint_velocity = 5"), std::string::npos)
        << e.what();
  }
  o = ArmModelOptions();
  o.frontal_trunk_deg = 30;
  EXPECT_THROW(ArmModel{o}, Error);
}

TEST(ArmModel, ZeroPoseHangsStraightDown) {
  const ArmModel model;
  const Eigen::Isometry3d x = model.RobotFromTcp(JointVector::Zero());
  // Shoulder at (0, -0.26292 - 0.084, 0.1932 + 0.305); arm 0.329 + 0.202; tcp 0.29 below r15.
  EXPECT_NEAR(x.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(x.translation().y(), -0.34692, 1e-12);
  EXPECT_NEAR(x.translation().z(), 0.1932 + 0.305 - 0.329 - 0.202 - 0.29, 1e-12);
  EXPECT_TRUE(x.linear().isIdentity(1e-12));
  EXPECT_NEAR(model.RobotFromR15(JointVector::Zero()).translation().z(), 0.1932 + 0.305 - 0.531,
              1e-12);
}

TEST(ArmModel, ElbowAxisBendsForearmAboutY) {
  const ArmModel model;
  JointVector q = JointVector::Zero();
  q(3) = M_PI / 2;  // FrontalRightElbow about +y: the forearm (0.202 + 0.29 tool) turns to -x
  const Eigen::Vector3d p = model.RobotFromTcp(q).translation();
  EXPECT_NEAR(p.x(), -(0.202 + 0.29), 1e-12);
  EXPECT_NEAR(p.z(), 0.1932 + 0.305 - 0.329, 1e-12);
}

TEST(ArmModel, TcpOffsetIsConfigurable) {
  ArmModelOptions o;
  o.tcp_offset = Eigen::Vector3d(0, 0, -0.25);
  EXPECT_NEAR(ArmModel(o).RobotFromTcp(JointVector::Zero()).translation().z(), -0.2828, 1e-12);
}

TEST(ArmModel, PositionIkRoundTripsRandomReachablePoses) {
  const ArmModel model;
  std::mt19937 rng(123);
  const JointVector lo = model.Lower(), hi = model.Upper();
  int solved = 0, trials = 200;
  double worst = 0.0;
  for (int k = 0; k < trials; ++k) {
    JointVector q, seed;
    for (int i = 0; i < kArmJoints; ++i) {
      q(i) = std::uniform_real_distribution<double>(lo(i), hi(i))(rng);
      seed(i) = std::clamp(q(i) + std::uniform_real_distribution<double>(-0.3, 0.3)(rng), lo(i), hi(i));
    }
    const Eigen::Isometry3d goal = model.RobotFromTcp(q);
    const IkResult ik = model.SolvePosition(goal, seed);
    if (ik.status == IkStatus::kNoConvergence) continue;
    ++solved;
    const double err = (model.RobotFromTcp(ik.q).translation() - goal.translation()).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-3) << "trial " << k;
    EXPECT_NEAR(err, ik.position_error, 1e-12);
    if (ik.status == IkStatus::kOk) EXPECT_TRUE(model.WithinLimits(ik.q));
  }
  EXPECT_GE(solved, trials * 95 / 100) << "worst error " << worst;
}

TEST(ArmModel, IkReportsUnreachableGoal) {
  const ArmModel model;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 1.5, -0.3, 0.0;  // 1.5 m ahead, the arm reaches ~0.8 m
  const IkResult ik = model.SolvePosition(far, JointVector::Zero());
  EXPECT_EQ(ik.status, IkStatus::kNoConvergence);
  EXPECT_GT(ik.position_error, 0.5);
}

TEST(ArmModel, VelocityIkRealisesTheTwist) {
  const ArmModel model;
  JointVector q;
  q << -0.5, -0.35, 0.0, 1.05, 0.0, -0.5;
  Twist twist;
  twist << 0.01, -0.02, 0.005, 0.0, 0.0, 0.05;
  const VelocityIkResult v = model.SolveVelocity(q, twist);
  EXPECT_DOUBLE_EQ(v.scale, 1.0);
  const double h = 1e-6;
  const Eigen::Isometry3d a = model.RobotFromTcp(q), b = model.RobotFromTcp(q + h * v.qdot);
  const Eigen::Vector3d lin = (b.translation() - a.translation()) / h;
  const Eigen::AngleAxisd rot(b.linear() * a.linear().transpose());
  EXPECT_LT((lin - twist.head<3>()).norm(), 1e-5);
  EXPECT_LT((rot.axis() * rot.angle() / h - twist.tail<3>()).norm(), 1e-5);
}

TEST(ArmModel, VelocityIsBoundedAndKeepsDirection) {
  ArmModelOptions o;
  o.max_joint_velocity = 0.5;
  const ArmModel model(o);
  JointVector q;
  q << -0.5, -0.35, 0.0, 1.05, 0.0, -0.5;
  Twist small, big;
  small << 0.0, 0.0, -0.01, 0, 0, 0;
  big = 100.0 * small;  // 1 m/s down: far above what 0.5 rad/s joints give
  const VelocityIkResult vs = model.SolveVelocity(q, small);
  const VelocityIkResult vb = model.SolveVelocity(q, big);
  EXPECT_LT(vb.scale, 1.0);
  EXPECT_NEAR(vb.qdot.cwiseAbs().maxCoeff(), 0.5, 1e-12);
  EXPECT_LT((vb.qdot.normalized() - vs.qdot.normalized()).norm(), 1e-9);
}

TEST(ArmModel, NearSingularityVelocityStaysBounded) {
  const ArmModel model;  // default bound 1 rad/s
  // Arm straight down: shoulder and wrist axes aligned, a singular configuration.
  Twist twist;
  twist << 0.05, 0.0, 0.0, 0, 0, 0;
  const VelocityIkResult v = model.SolveVelocity(JointVector::Zero(), twist);
  EXPECT_TRUE(v.qdot.allFinite());
  EXPECT_LE(v.qdot.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
}

TEST(ArmModel, LimitsFromTheFactsWithMargin) {
  const ArmModel model;
  EXPECT_NEAR(RadToDeg(model.Lower())(1), -75.5 + 0.5, 1e-9);
  EXPECT_NEAR(RadToDeg(model.Upper())(5), 44.7 - 0.5, 1e-9);
  JointVector q = JointVector::Zero();
  q(2) = DegToRad((JointVector() << 0, 0, 57.0, 0, 0, 0).finished())(2);  // at the stop
  EXPECT_EQ(model.FirstJointOutsideLimits(q), 2);
}

}  // namespace
}  // namespace ironkit::control
