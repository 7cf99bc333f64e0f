#include "control/mock_arm.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace ironkit::control {

namespace {
constexpr double kGravity = 9.81;  // m/s^2
}  // namespace

bool FlatBoard::Sample(double x, double y, double* cloth_height) const {
  if (std::abs(x) > half_x_ || std::abs(y) > half_y_) return false;
  *cloth_height = cloth_;
  return true;
}

void MockArmOptions::Check() const {
  IRONKIT_CHECK_OPTION(control_period > 0 && control_period <= 0.5,
                       "MockArmOptions.control_period", control_period, "in (0, 0.5] s");
  IRONKIT_CHECK_OPTION(max_joint_velocity > 0, "MockArmOptions.max_joint_velocity",
                       max_joint_velocity, "> 0 rad/s");
  IRONKIT_CHECK_OPTION(initial_q.allFinite(), "MockArmOptions.initial_q", initial_q.transpose(),
                       "finite");
  IRONKIT_CHECK_OPTION(plate_half_extents.minCoeff() > 0, "MockArmOptions.plate_half_extents",
                       plate_half_extents.transpose(), "> 0 m");
  IRONKIT_CHECK_OPTION(sample_spacing > 0 && sample_spacing <= plate_half_extents.minCoeff(),
                       "MockArmOptions.sample_spacing", sample_spacing,
                       "in (0, smallest plate half extent]");
  IRONKIT_CHECK_OPTION(k_garment > 0, "MockArmOptions.k_garment", k_garment, "> 0 N/m");
  IRONKIT_CHECK_OPTION(k_board > 0, "MockArmOptions.k_board", k_board, "> 0 N/m");
  IRONKIT_CHECK_OPTION(board_thickness > 0, "MockArmOptions.board_thickness", board_thickness,
                       "> 0 m");
  IRONKIT_CHECK_OPTION(damping >= 0, "MockArmOptions.damping", damping, ">= 0 N s/m");
  IRONKIT_CHECK_OPTION(friction >= 0 && friction <= 2, "MockArmOptions.friction", friction,
                       "in [0, 2]");
  IRONKIT_CHECK_OPTION(tool_mass >= 0, "MockArmOptions.tool_mass", tool_mass, ">= 0 kg");
  IRONKIT_CHECK_OPTION(force_scale > 0, "MockArmOptions.force_scale", force_scale, "> 0 IU/N");
  IRONKIT_CHECK_OPTION(torque_scale > 0, "MockArmOptions.torque_scale", torque_scale,
                       "> 0 IU/(N m)");
  IRONKIT_CHECK_OPTION(force_noise >= 0, "MockArmOptions.force_noise", force_noise, ">= 0 IU");
  IRONKIT_CHECK_OPTION(torque_noise >= 0, "MockArmOptions.torque_noise", torque_noise, ">= 0 IU");
  IRONKIT_CHECK_OPTION(flatten_min_pressure >= 0, "MockArmOptions.flatten_min_pressure",
                       flatten_min_pressure, ">= 0 N/m^2");
  IRONKIT_CHECK_OPTION(flatten_time_constant > 0, "MockArmOptions.flatten_time_constant",
                       flatten_time_constant, "> 0 s");
  IRONKIT_CHECK_OPTION(fault_missing_wrench_for >= 0, "MockArmOptions.fault_missing_wrench_for",
                       fault_missing_wrench_for, ">= 0 s");
}

MockArm::MockArm(const ArmModel& model, ContactSurface* surface, const MockArmOptions& options)
    : model_(model), surface_(surface), options_(options), q_(options.initial_q),
      rng_(options.seed) {
  options_.Check();
  last_tcp_robot_ = model_.RobotFromTcp(q_).translation();
  UpdateContact(options_.control_period, /*flatten=*/false);
}

ArmReading MockArm::Read() {
  ArmReading reading;
  reading.time = time_;
  reading.q = q_;
  const bool missing = options_.fault_missing_wrench_from >= 0 &&
                       time_ >= options_.fault_missing_wrench_from - 1e-9 &&
                       time_ < options_.fault_missing_wrench_from + options_.fault_missing_wrench_for;
  std::normal_distribution<double> force_noise(0.0, options_.force_noise);
  std::normal_distribution<double> torque_noise(0.0, options_.torque_noise);
  Wrench noise;
  for (int i = 0; i < 3; ++i) noise(i) = options_.force_noise > 0 ? force_noise(rng_) : 0.0;
  for (int i = 3; i < 6; ++i) noise(i) = options_.torque_noise > 0 ? torque_noise(rng_) : 0.0;
  reading.has_wrench = !missing;
  if (missing) return reading;
  reading.wrench = wrench_sensor_iu_ + options_.bias + noise;
  if (options_.fault_force_spike_from >= 0 && time_ >= options_.fault_force_spike_from - 1e-9) {
    reading.wrench(2) -= options_.fault_force_spike;
  }
  return reading;
}

void MockArm::Send(const ArmCommand& command) {
  const double dt = options_.control_period;
  const double max_step = options_.max_joint_velocity * dt;
  JointVector step = JointVector::Zero();
  if (command.mode == CommandMode::kPosition) {
    step = command.value - q_;
  } else if (command.mode == CommandMode::kVelocity) {
    step = command.value * dt;
  }
  IRONKIT_CHECK(step.allFinite(), "MockArm: non-finite command");
  const double peak = step.cwiseAbs().maxCoeff();
  if (peak > max_step) step *= max_step / peak;
  q_ += step;
  time_ += dt;
  UpdateContact(dt, /*flatten=*/true);
}

void MockArm::UpdateContact(double dt, bool flatten) {
  const Eigen::Isometry3d robot_from_tcp = model_.RobotFromTcp(q_);
  const Eigen::Isometry3d robot_from_r15 = model_.RobotFromR15(q_);
  const Eigen::Vector3d tcp_robot = robot_from_tcp.translation();
  tcp_velocity_ = (tcp_robot - last_tcp_robot_) / dt;
  last_tcp_robot_ = tcp_robot;
  const Eigen::Isometry3d& robot_from_board = options_.robot_from_board;
  const Eigen::Isometry3d board_from_tcp = robot_from_board.inverse() * robot_from_tcp;
  const Eigen::Vector3d v_board = robot_from_board.linear().transpose() * tcp_velocity_;

  // Normal force per plate sample; each sample stands for the du x dv tile around it.
  const Eigen::Vector2d& half = options_.plate_half_extents;
  const int nu = 1 + static_cast<int>(std::floor(2 * half.x() / options_.sample_spacing + 1e-9));
  const int nv = 1 + static_cast<int>(std::floor(2 * half.y() / options_.sample_spacing + 1e-9));
  const double per_sample = 1.0 / (nu * nv);
  const double tile_area = 4.0 * half.x() * half.y() * per_sample;  // m^2
  const double du = nu == 1 ? 2 * half.x() : 2 * half.x() / (nu - 1);
  const double dv = nv == 1 ? 2 * half.y() : 2 * half.y() / (nv - 1);
  double normal = 0.0;
  Eigen::Vector3d moment_sum = Eigen::Vector3d::Zero();  // sum F_i p_i (board frame)
  int in_contact = 0;
  std::vector<Eigen::Vector2d> pressed;  // tcp-frame (u, v) of the samples that flatten
  if (surface_ != nullptr) {
    for (int iu = 0; iu < nu; ++iu) {
      const double u = nu == 1 ? 0.0 : -half.x() + 2 * half.x() * iu / (nu - 1);
      for (int iv = 0; iv < nv; ++iv) {
        const double v = nv == 1 ? 0.0 : -half.y() + 2 * half.y() * iv / (nv - 1);
        const Eigen::Vector3d p = board_from_tcp * Eigen::Vector3d(u, v, 0.0);
        double cloth = 0.0;
        if (!surface_->Sample(p.x(), p.y(), &cloth)) continue;
        if (p.z() < -options_.board_thickness) continue;  // under the board
        cloth = std::max(0.0, cloth);
        const double d_cloth = std::clamp(cloth - p.z(), 0.0, cloth);
        const double d_board = std::max(0.0, -p.z());
        if (d_cloth <= 0.0 && d_board <= 0.0) continue;
        const double f = per_sample * (options_.k_garment * d_cloth + options_.k_board * d_board -
                                       options_.damping * v_board.z());
        if (f <= 0.0) continue;
        ++in_contact;
        normal += f;
        moment_sum += f * p;
        if (f >= options_.flatten_min_pressure * tile_area) {
          pressed.push_back(Eigen::Vector2d(u, v));  // its tile: du x dv around the sample
        }
      }
    }
  }
  contact_.normal_force = normal;
  contact_.samples_in_contact = in_contact;
  contact_.tcp_board = board_from_tcp.translation();
  contact_.pressing = false;

  Eigen::Vector3d force_board = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_board = board_from_tcp.translation();
  if (normal > 0.0) {
    centre_board = moment_sum / normal;
    const Eigen::Vector2d v_h(v_board.x(), v_board.y());
    const Eigen::Vector2d friction = -options_.friction * normal * v_h / std::max(v_h.norm(), 1e-3);
    force_board = Eigen::Vector3d(friction.x(), friction.y(), normal);
  }
  const Eigen::Vector3d force_robot = robot_from_board.linear() * force_board;
  const Eigen::Vector3d centre_robot = robot_from_board * centre_board;
  const Eigen::Vector3d weight_robot(0.0, 0.0, -options_.tool_mass * kGravity);
  const Eigen::Vector3d com_robot = robot_from_r15 * options_.tool_com_r15;

  Eigen::Isometry3d robot_from_sensor = robot_from_r15;
  robot_from_sensor.linear() = robot_from_r15.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d sensor_from_robot = robot_from_sensor.linear().transpose();
  const Eigen::Vector3d origin = robot_from_sensor.translation();
  auto to_sensor = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& at) {
    Wrench w;
    w.head<3>() = options_.force_scale * (sensor_from_robot * f);
    w.tail<3>() = options_.torque_scale * (sensor_from_robot * (at - origin).cross(f));
    return w;
  };
  true_contact_wrench_ = to_sensor(force_robot, centre_robot);
  wrench_sensor_iu_ = true_contact_wrench_ + to_sensor(weight_robot, com_robot);

  contact_.samples_pressed = 0;
  if (flatten && surface_ != nullptr && !pressed.empty()) {
    const Eigen::Vector3d x_axis = board_from_tcp.linear().col(0);
    const double yaw = std::atan2(x_axis.y(), x_axis.x());
    const double keep = std::exp(-dt / options_.flatten_time_constant);
    const Eigen::Vector2d tile_half(du / 2, dv / 2);
    for (const Eigen::Vector2d& uv : pressed) {
      const Eigen::Vector3d c = board_from_tcp * Eigen::Vector3d(uv.x(), uv.y(), 0.0);
      surface_->Press(c.head<2>(), yaw, tile_half, keep);
    }
    contact_.samples_pressed = static_cast<int>(pressed.size());
    contact_.pressing = true;
  }
}

}  // namespace ironkit::control
