#include "control/teo_arm.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <cmath>

#include "core/check.h"

namespace ironkit::control {

const std::array<const char*, kArmJoints> kJointNames = {
    "FrontalRightShoulder", "SagittalRightShoulder", "AxialRightShoulder",
    "FrontalRightElbow",    "AxialRightWrist",       "FrontalRightWrist"};
const std::array<double, kArmJoints> kJointLowerDeg = {-98.1, -75.5, -80.1, -99.6, -90.0, -115.1};
const std::array<double, kArmJoints> kJointUpperDeg = {106.0, 22.4, 57.0, 98.4, 90.0, 44.7};

namespace {

constexpr double kDeg = M_PI / 180.0;

KDL::Frame ToKdl(const Eigen::Isometry3d& x) {
  const Eigen::Matrix3d& r = x.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(x.translation().x(), x.translation().y(), x.translation().z()));
}

Eigen::Isometry3d FromKdl(const KDL::Frame& f) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) x.linear()(r, c) = f.M(r, c);
    x.translation()(r) = f.p(r);
  }
  return x;
}

KDL::JntArray ToKdl(const JointVector& q) {
  KDL::JntArray out(kArmJoints);
  out.data = q;
  return out;
}

double RotationAngle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

}  // namespace

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kNoConvergence: return "no_convergence";
    case IkStatus::kJointLimit: return "joint_limit";
  }
  return "?";
}

void ArmModelOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::abs(axial_trunk_deg) <= 45.0, "ArmModelOptions.axial_trunk_deg",
                       axial_trunk_deg, "within -45 .. 45");
  IRONKIT_CHECK_OPTION(std::abs(frontal_trunk_deg) <= 10.0, "ArmModelOptions.frontal_trunk_deg",
                       frontal_trunk_deg, "within -10 .. 10");
  IRONKIT_CHECK_OPTION(tcp_offset.allFinite() && tcp_offset.norm() < 1.0,
                       "ArmModelOptions.tcp_offset norm", tcp_offset.norm(), "finite and < 1 m");
  IRONKIT_CHECK_OPTION(max_joint_velocity > 0 && max_joint_velocity <= 3.0,
                       "ArmModelOptions.max_joint_velocity", max_joint_velocity,
                       "in (0, 3] rad/s (the model's maximum)");
  IRONKIT_CHECK_OPTION(joint_limit_margin_deg >= 0 && joint_limit_margin_deg < 10,
                       "ArmModelOptions.joint_limit_margin_deg", joint_limit_margin_deg,
                       "in [0, 10) deg");
  IRONKIT_CHECK_OPTION(ik_eps > 0, "ArmModelOptions.ik_eps", ik_eps, "> 0");
  IRONKIT_CHECK_OPTION(ik_max_iterations >= 1, "ArmModelOptions.ik_max_iterations",
                       ik_max_iterations, ">= 1");
  IRONKIT_CHECK_OPTION(ik_position_tolerance > 0, "ArmModelOptions.ik_position_tolerance",
                       ik_position_tolerance, "> 0");
  IRONKIT_CHECK_OPTION(ik_orientation_tolerance > 0, "ArmModelOptions.ik_orientation_tolerance",
                       ik_orientation_tolerance, "> 0");
  IRONKIT_CHECK_OPTION(pinv_eps > 0, "ArmModelOptions.pinv_eps", pinv_eps, "> 0");
}

struct ArmModel::Impl {
  ArmModelOptions options;
  KDL::Chain chain;  // robot (waist) -> tcp; the solvers below keep a reference to it
  Eigen::Isometry3d r15_from_tcp = Eigen::Isometry3d::Identity();
  JointVector lower, upper;
  // KDL solvers are stateful (CartToJnt is non-const): an ArmModel is not thread-safe.
  mutable std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  mutable std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik_pos;
  mutable std::unique_ptr<KDL::ChainIkSolverVel_pinv> ik_vel;

  explicit Impl(const ArmModelOptions& o) : options(o) {
    options.Check();
    using KDL::Frame;
    using KDL::Joint;
    using KDL::Rotation;
    using KDL::Segment;
    using KDL::Vector;
    // waist -> r30 (axial trunk about z) -> r31 (frontal trunk about y), held fixed, then the
    // offset of r10 from r31. Each body: translation from its parent first, then its joint.
    const Frame waist_from_r10 =
        Frame(Vector(0, 0, 0.1932)) * Frame(Rotation::RotZ(options.axial_trunk_deg * kDeg)) *
        Frame(Rotation::RotY(options.frontal_trunk_deg * kDeg)) * Frame(Vector(0, -0.26292, 0.305));
    chain.addSegment(Segment("trunk", Joint(Joint::None), waist_from_r10));
    // Segment tip frames hold the offset of the NEXT body (KDL applies the joint, then the tip).
    chain.addSegment(Segment("r10", Joint(kJointNames[0], Joint::RotY), Frame(Vector(0, -0.084, 0))));
    chain.addSegment(Segment("r11", Joint(kJointNames[1], Joint::RotX), Frame(Vector(0, 0, -0.329))));
    chain.addSegment(Segment("r12", Joint(kJointNames[2], Joint::RotZ), Frame::Identity()));
    chain.addSegment(Segment("r13", Joint(kJointNames[3], Joint::RotY), Frame(Vector(0, 0, -0.202))));
    chain.addSegment(Segment("r14", Joint(kJointNames[4], Joint::RotZ), Frame::Identity()));
    const Vector tcp(options.tcp_offset.x(), options.tcp_offset.y(), options.tcp_offset.z());
    chain.addSegment(Segment("r15", Joint(kJointNames[5], Joint::RotY), Frame(tcp)));
    r15_from_tcp.translation() = options.tcp_offset;
    const double margin = options.joint_limit_margin_deg * kDeg;
    for (int i = 0; i < kArmJoints; ++i) {
      lower(i) = kJointLowerDeg[i] * kDeg + margin;
      upper(i) = kJointUpperDeg[i] * kDeg - margin;
    }
    fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
    // Weights of the LMA error (position m, rotation rad): rotation weighted 0.1 so that a
    // millimetre and ~0.5 deg count alike (KDL's default 0.01 lets the iron tilt).
    Eigen::Matrix<double, 6, 1> weights;
    weights << 1, 1, 1, 0.1, 0.1, 0.1;
    ik_pos = std::make_unique<KDL::ChainIkSolverPos_LMA>(chain, weights, options.ik_eps,
                                                         options.ik_max_iterations);
    ik_vel = std::make_unique<KDL::ChainIkSolverVel_pinv>(chain, options.pinv_eps);
  }
};

ArmModel::ArmModel(const ArmModelOptions& options) : impl_(std::make_unique<Impl>(options)) {}
ArmModel::~ArmModel() = default;
ArmModel::ArmModel(const ArmModel& other) : impl_(std::make_unique<Impl>(other.options())) {}
ArmModel& ArmModel::operator=(const ArmModel& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(other.options());
  return *this;
}

const ArmModelOptions& ArmModel::options() const { return impl_->options; }

Eigen::Isometry3d ArmModel::RobotFromTcp(const JointVector& q) const {
  KDL::Frame f;
  impl_->fk->JntToCart(ToKdl(q), f);
  return FromKdl(f);
}

Eigen::Isometry3d ArmModel::RobotFromR15(const JointVector& q) const {
  return RobotFromTcp(q) * impl_->r15_from_tcp.inverse();
}

IkResult ArmModel::SolvePosition(const Eigen::Isometry3d& robot_from_tcp_goal,
                                 const JointVector& seed) const {
  IkResult result;
  KDL::JntArray q_out(kArmJoints);
  impl_->ik_pos->CartToJnt(ToKdl(seed), ToKdl(robot_from_tcp_goal), q_out);
  result.q = q_out.data;
  // LMA may wrap joints by 2 pi; bring each to the representative nearest the seed.
  for (int i = 0; i < kArmJoints; ++i) {
    result.q(i) = seed(i) + std::remainder(result.q(i) - seed(i), 2 * M_PI);
  }
  const Eigen::Isometry3d reached = RobotFromTcp(result.q);
  result.position_error = (reached.translation() - robot_from_tcp_goal.translation()).norm();
  result.orientation_error =
      RotationAngle(reached.linear().transpose() * robot_from_tcp_goal.linear());
  if (result.position_error > options().ik_position_tolerance ||
      result.orientation_error > options().ik_orientation_tolerance) {
    result.status = IkStatus::kNoConvergence;
  } else if (!WithinLimits(result.q)) {
    result.status = IkStatus::kJointLimit;
  } else {
    result.status = IkStatus::kOk;
  }
  return result;
}

IkResult ArmModel::SolvePositionMultiStart(const Eigen::Isometry3d& robot_from_tcp_goal,
                                           const std::vector<JointVector>& seeds) const {
  IRONKIT_CHECK(!seeds.empty(), "SolvePositionMultiStart: no seed");
  IkResult first;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    IkResult r = SolvePosition(robot_from_tcp_goal, seeds[i]);
    if (r.ok()) return r;
    if (i == 0) first = r;
  }
  return first;
}

VelocityIkResult ArmModel::SolveVelocity(const JointVector& q, const Twist& twist_robot) const {
  VelocityIkResult result;
  KDL::JntArray qdot(kArmJoints);
  // KDL's twist reference point is the tip (tcp) origin, expressed in the base frame.
  const KDL::Twist twist(KDL::Vector(twist_robot(0), twist_robot(1), twist_robot(2)),
                         KDL::Vector(twist_robot(3), twist_robot(4), twist_robot(5)));
  const int rc = impl_->ik_vel->CartToJnt(ToKdl(q), twist, qdot);
  result.singular = rc == KDL::ChainIkSolverVel_pinv::E_CONVERGE_PINV_SINGULAR;
  result.qdot = qdot.data;
  if (rc < 0 || !result.qdot.allFinite()) {
    result.qdot.setZero();
    result.singular = true;
    result.scale = 0.0;
    return result;
  }
  const double peak = result.qdot.cwiseAbs().maxCoeff();
  if (peak > options().max_joint_velocity) {
    result.scale = options().max_joint_velocity / peak;
    result.qdot *= result.scale;
  }
  return result;
}

int ArmModel::FirstJointOutsideLimits(const JointVector& q) const {
  for (int i = 0; i < kArmJoints; ++i) {
    if (!(q(i) >= impl_->lower(i) && q(i) <= impl_->upper(i))) return i;
  }
  return -1;
}

bool ArmModel::WithinLimits(const JointVector& q) const { return FirstJointOutsideLimits(q) < 0; }
JointVector ArmModel::Lower() const { return impl_->lower; }
JointVector ArmModel::Upper() const { return impl_->upper; }

JointVector DegToRad(const JointVector& deg) { return deg * kDeg; }
JointVector RadToDeg(const JointVector& rad) { return rad / kDeg; }

}  // namespace ironkit::control
