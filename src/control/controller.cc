#include "control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/check.h"

namespace ironkit::control {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Rotation vector (axis * angle) of r.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

std::string Joints(const JointVector& q) {
  std::ostringstream os;
  const JointVector deg = RadToDeg(q);
  for (int i = 0; i < kArmJoints; ++i) os << (i ? ", " : "") << deg(i);
  return os.str();
}

}  // namespace

const char* ToString(Strategy strategy) {
  return strategy == Strategy::kPosition ? "position" : "velocity";
}

Strategy StrategyFromString(const std::string& name) {
  if (name == "position") return Strategy::kPosition;
  if (name == "velocity") return Strategy::kVelocity;
  throw Error("unknown strategy '" + name + "' (expected position or velocity)");
}

const char* ToString(Phase phase) {
  switch (phase) {
    case Phase::kApproach: return "approach";
    case Phase::kMoveAbove: return "move_above";
    case Phase::kTare: return "tare";
    case Phase::kDescent: return "descent";
    case Phase::kFollow: return "follow";
    case Phase::kAscent: return "ascent";
    case Phase::kDone: return "done";
  }
  return "?";
}

const char* ToString(AbortReason reason) {
  switch (reason) {
    case AbortReason::kNone: return "none";
    case AbortReason::kForceLimit: return "force_limit";
    case AbortReason::kIkFailure: return "ik_failure";
    case AbortReason::kJointLimit: return "joint_limit";
    case AbortReason::kSensorTimeout: return "sensor_timeout";
    case AbortReason::kNoContact: return "no_contact";
    case AbortReason::kStalled: return "stalled";
    case AbortReason::kEmptyPath: return "empty_path";
  }
  return "?";
}

void ControllerOptions::Check() const {
  IRONKIT_CHECK_OPTION(!approach_deg.empty(), "ControllerOptions.approach_deg size",
                       approach_deg.size(), ">= 1 waypoint");
  for (const JointVector& w : approach_deg) {
    IRONKIT_CHECK_OPTION(w.allFinite(), "ControllerOptions.approach_deg", w.transpose(), "finite");
  }
  IRONKIT_CHECK_OPTION(approach_joint_speed > 0 && approach_joint_speed <= 3.0,
                       "ControllerOptions.approach_joint_speed", approach_joint_speed,
                       "in (0, 3] rad/s");
  IRONKIT_CHECK_OPTION(approach_height > 0 && approach_height < 0.5,
                       "ControllerOptions.approach_height", approach_height, "in (0, 0.5) m");
  IRONKIT_CHECK_OPTION(std::isfinite(tool_yaw_deg), "ControllerOptions.tool_yaw_deg", tool_yaw_deg,
                       "finite");
  IRONKIT_CHECK_OPTION(tare_time >= 0, "ControllerOptions.tare_time", tare_time, ">= 0 s");
  IRONKIT_CHECK_OPTION(descent_speed > 0 && descent_speed <= 0.1, "ControllerOptions.descent_speed",
                       descent_speed, "in (0, 0.1] m/s");
  IRONKIT_CHECK_OPTION(contact_threshold.allFinite() && contact_threshold.cwiseAbs().maxCoeff() > 0,
                       "ControllerOptions.contact_threshold", contact_threshold.transpose(),
                       "finite with at least one nonzero component");
  IRONKIT_CHECK_OPTION(contact_threshold(2) < 0, "ControllerOptions.contact_threshold f_dz",
                       contact_threshold(2), "< 0 IU (pressing reads negative f_z)");
  IRONKIT_CHECK_OPTION(tangential_speed > 0 && tangential_speed <= 0.2,
                       "ControllerOptions.tangential_speed", tangential_speed, "in (0, 0.2] m/s");
  IRONKIT_CHECK_OPTION(force_gain >= 0 && force_gain < 0.05, "ControllerOptions.force_gain",
                       force_gain, "in [0, 0.05) (m/s)/(IU s)");
  IRONKIT_CHECK_OPTION(max_vertical_speed > 0, "ControllerOptions.max_vertical_speed",
                       max_vertical_speed, "> 0 m/s");
  IRONKIT_CHECK_OPTION(orientation_gain >= 0, "ControllerOptions.orientation_gain",
                       orientation_gain, ">= 0 1/s");
  IRONKIT_CHECK_OPTION(waypoint_tolerance > 0, "ControllerOptions.waypoint_tolerance",
                       waypoint_tolerance, "> 0 m");
  IRONKIT_CHECK_OPTION(waypoint_time_factor >= 1, "ControllerOptions.waypoint_time_factor",
                       waypoint_time_factor, ">= 1");
  IRONKIT_CHECK_OPTION(waypoint_time_margin > 0, "ControllerOptions.waypoint_time_margin",
                       waypoint_time_margin, "> 0 s");
  IRONKIT_CHECK_OPTION(approach_timeout > 0, "ControllerOptions.approach_timeout",
                       approach_timeout, "> 0 s");
  IRONKIT_CHECK_OPTION(ascent_speed > 0, "ControllerOptions.ascent_speed", ascent_speed, "> 0 m/s");
  IRONKIT_CHECK_OPTION(ascent_distance > 0, "ControllerOptions.ascent_distance", ascent_distance,
                       "> 0 m");
  IRONKIT_CHECK_OPTION(max_descent > 0, "ControllerOptions.max_descent", max_descent, "> 0 m");
  IRONKIT_CHECK_OPTION(force_limit > std::abs(contact_threshold(2)),
                       "ControllerOptions.force_limit", force_limit, "> |f_dz|");
  IRONKIT_CHECK_OPTION(sensor_timeout > 0, "ControllerOptions.sensor_timeout", sensor_timeout,
                       "> 0 s");
  IRONKIT_CHECK_OPTION(settle_time >= 0, "ControllerOptions.settle_time", settle_time, ">= 0 s");
}

std::string IroningResult::BriefReport() const {
  std::ostringstream os;
  os << (completed ? "completed" : "not completed") << ", abort " << ToString(abort_reason)
     << ", " << visited.size() << " waypoints, " << steps << " steps, " << sim_time << " s";
  if (force.samples > 0) {
    os << ", |f_z - f_dz| mean " << force.mean_abs << " IU (steady " << force_steady.mean_abs
       << ", rms " << force_steady.rms << ")";
  }
  if (!abort_detail.empty()) os << ": " << abort_detail;
  return os.str();
}

IroningController::IroningController(const ArmModel& model, std::vector<Eigen::Vector3d> path_robot,
                                     const ControllerOptions& options, double control_period)
    : model_(model), path_(std::move(path_robot)), options_(options), dt_(control_period) {
  options_.Check();
  IRONKIT_CHECK_OPTION(control_period > 0, "control_period", control_period, "> 0 s");
  for (std::size_t i = 0; i < options_.approach_deg.size(); ++i) {
    const int j = model_.FirstJointOutsideLimits(DegToRad(options_.approach_deg[i]));
    IRONKIT_CHECK(j < 0, "ControllerOptions.approach_deg[", i, "] joint ", j < 0 ? "" : kJointNames[j],
                  " = ", j < 0 ? 0.0 : options_.approach_deg[i](j), " deg is outside its limits");
  }
  for (const Eigen::Vector3d& w : path_) {
    IRONKIT_CHECK(w.allFinite(), "ironing path: non-finite waypoint");
  }
  rotation_des_ = Eigen::AngleAxisd(options_.tool_yaw_deg * kDeg, Eigen::Vector3d::UnitZ())
                      .toRotationMatrix();
}

void IroningController::Enter(Phase phase, double time) {
  phase_ = phase;
  phase_time_ = time;
  result_.phase_start.emplace_back(ToString(phase), time);
}

void IroningController::Abort(AbortReason reason, const std::string& detail, double time) {
  if (result_.abort_reason == AbortReason::kNone) {
    result_.abort_reason = reason;
    result_.abort_detail = detail;
  }
  if (phase_ == Phase::kAscent || phase_ == Phase::kDone) {
    // Already lifting: cannot lift further safely, stop here.
    if (phase_ != Phase::kDone) Enter(Phase::kDone, time);
    return;
  }
  Enter(Phase::kAscent, time);
  ascent_start_z_ = std::numeric_limits<double>::quiet_NaN();  // set on the next step
}

ArmCommand IroningController::Hold() const {
  ArmCommand c;
  c.mode = CommandMode::kNone;
  return c;
}

ArmCommand IroningController::JointStepToward(const JointVector& goal, const ArmReading& reading,
                                              bool* arrived) {
  JointVector delta = goal - q_cmd_;
  const double max_step = options_.approach_joint_speed * dt_;
  const double peak = delta.cwiseAbs().maxCoeff();
  if (peak > max_step) delta *= max_step / peak;
  q_cmd_ += delta;
  *arrived = peak <= max_step && (reading.q - goal).cwiseAbs().maxCoeff() < 1e-3;
  ArmCommand c;
  c.mode = CommandMode::kPosition;
  c.value = q_cmd_;
  return c;
}

ArmCommand IroningController::CartesianStep(const ArmReading& reading, const Eigen::Vector3d& v,
                                            const Eigen::Matrix3d& rotation_target) {
  const Eigen::Isometry3d measured = model_.RobotFromTcp(reading.q);
  ArmCommand c;
  if (options_.strategy == Strategy::kPosition) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = rotation_target;
    target.translation() = measured.translation() + v * dt_;
    const IkResult ik = model_.SolvePosition(target, reading.q);
    if (!ik.ok()) {
      std::ostringstream os;
      os << "position IK " << ToString(ik.status) << " at t = " << reading.time << " s (error "
         << ik.position_error << " m, " << ik.orientation_error << " rad; q = " << Joints(ik.q)
         << " deg)";
      Abort(ik.status == IkStatus::kJointLimit ? AbortReason::kJointLimit : AbortReason::kIkFailure,
            os.str(), reading.time);
      if (phase_ == Phase::kDone) return Hold();
      return Hold();
    }
    q_cmd_ = ik.q;
    c.mode = CommandMode::kPosition;
    c.value = ik.q;
    return c;
  }
  Twist twist;
  twist.head<3>() = v;
  twist.tail<3>() =
      options_.orientation_gain * RotationVector(rotation_target * measured.linear().transpose());
  const VelocityIkResult vel = model_.SolveVelocity(reading.q, twist);
  if (vel.scale <= 0.0) {
    std::ostringstream os;
    os << "velocity IK failed at t = " << reading.time << " s (q = " << Joints(reading.q) << " deg)";
    Abort(AbortReason::kIkFailure, os.str(), reading.time);
    return Hold();
  }
  const JointVector next = reading.q + vel.qdot * dt_;
  const int j = model_.FirstJointOutsideLimits(next);
  if (j >= 0) {
    std::ostringstream os;
    os << "joint " << kJointNames[j] << " would reach " << RadToDeg(next)(j) << " deg at t = "
       << reading.time << " s (limits " << RadToDeg(model_.Lower())(j) << " .. "
       << RadToDeg(model_.Upper())(j) << ")";
    Abort(AbortReason::kJointLimit, os.str(), reading.time);
    return Hold();
  }
  q_cmd_ = next;
  c.mode = CommandMode::kVelocity;
  c.value = vel.qdot;
  return c;
}

bool IroningController::ContactPassed(const Wrench& tared) const {
  int nonzero = 0, passed = 0;
  for (int i = 0; i < 6; ++i) {
    const double t = options_.contact_threshold(i);
    if (t == 0.0) continue;
    ++nonzero;
    if ((t < 0 && tared(i) <= t) || (t > 0 && tared(i) >= t)) ++passed;
  }
  return options_.contact_rule == ControllerOptions::ContactRule::kAny ? passed > 0
                                                                      : passed == nonzero;
}

void IroningController::AccumulateForce(double e, double time) {
  ForceStats& all = result_.force;
  ++all.samples;
  f_sum_ += e;
  f_sq_ += e * e;
  f_abs_ += std::abs(e);
  all.max_abs = std::max(all.max_abs, std::abs(e));
  all.mean = f_sum_ / all.samples;
  all.rms = std::sqrt(f_sq_ / all.samples);
  all.mean_abs = f_abs_ / all.samples;
  if (time - result_.contact_time < options_.settle_time) return;
  ForceStats& st = result_.force_steady;
  ++st.samples;
  fs_sum_ += e;
  fs_sq_ += e * e;
  fs_abs_ += std::abs(e);
  st.max_abs = std::max(st.max_abs, std::abs(e));
  st.mean = fs_sum_ / st.samples;
  st.rms = std::sqrt(fs_sq_ / st.samples);
  st.mean_abs = fs_abs_ / st.samples;
}

ArmCommand IroningController::Step(const ArmReading& reading) {
  const double t = reading.time;
  if (!initialised_) {
    initialised_ = true;
    start_time_ = t;
    last_wrench_time_ = t;
    q_cmd_ = reading.q;
    Enter(Phase::kApproach, t);
    if (path_.empty()) {
      result_.abort_reason = AbortReason::kEmptyPath;
      result_.abort_detail = "the ironing path has no waypoints";
      Enter(Phase::kDone, t);
    }
  }
  ++result_.steps;
  result_.sim_time = t - start_time_;
  if (phase_ == Phase::kDone) return Hold();

  // Sensor supervision.
  Wrench tared = Wrench::Zero();
  if (reading.has_wrench) {
    last_wrench_time_ = t;
    tared = reading.wrench - tare_;
  } else if (t - last_wrench_time_ > options_.sensor_timeout + 1e-9 && phase_ != Phase::kAscent) {
    std::ostringstream os;
    os << "no F/T reading since t = " << last_wrench_time_ << " s (now " << t << " s, timeout "
       << options_.sensor_timeout << " s)";
    Abort(AbortReason::kSensorTimeout, os.str(), t);
  }
  if (phase_ != Phase::kAscent) {
    const int j = model_.FirstJointOutsideLimits(reading.q);
    if (j >= 0) {
      std::ostringstream os;
      os << "measured joint " << kJointNames[j] << " = " << RadToDeg(reading.q)(j)
         << " deg is outside its limits at t = " << t << " s";
      Abort(AbortReason::kJointLimit, os.str(), t);
    }
  }
  if (reading.has_wrench && tared_ && (phase_ == Phase::kDescent || phase_ == Phase::kFollow) &&
      tared.head<3>().norm() > options_.force_limit) {
    std::ostringstream os;
    os << "force " << tared.head<3>().norm() << " IU above the limit " << options_.force_limit
       << " IU at t = " << t << " s";
    Abort(AbortReason::kForceLimit, os.str(), t);
  }

  const Eigen::Isometry3d measured = model_.RobotFromTcp(reading.q);
  switch (phase_) {
    case Phase::kApproach: {
      const JointVector goal = DegToRad(options_.approach_deg[approach_index_]);
      bool arrived = false;
      const ArmCommand c = JointStepToward(goal, reading, &arrived);
      if (arrived) {
        ++approach_index_;
        if (approach_index_ == static_cast<int>(options_.approach_deg.size())) {
          Enter(Phase::kMoveAbove, t);
          Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
          above.linear() = rotation_des_;
          above.translation() = path_.front() + Eigen::Vector3d(0, 0, options_.approach_height);
          // Seeds: where the approach ended, the ironing posture, then variants of it (the
          // LMA from one seed often lands outside TEO's tight shoulder/wrist limits).
          std::vector<JointVector> seeds = {reading.q, DegToRad(options_.ironing_seed_deg)};
          for (double shoulder : {0.0, -30.0})
            for (double axial : {-40.0, 0.0, 40.0})
              for (double wrist : {-60.0, 0.0, 60.0}) {
                JointVector s = options_.ironing_seed_deg;
                s(0) += shoulder;
                s(2) += axial;
                s(4) += wrist;
                seeds.push_back(DegToRad(s));
              }
          const IkResult ik = model_.SolvePositionMultiStart(above, seeds);
          if (!ik.ok()) {
            std::ostringstream os;
            os << "no IK solution above the first waypoint (" << above.translation().transpose()
               << ") m: " << ToString(ik.status) << ", error " << ik.position_error << " m";
            Abort(ik.status == IkStatus::kJointLimit ? AbortReason::kJointLimit
                                                     : AbortReason::kIkFailure,
                  os.str(), t);
          }
          above_q_ = ik.q;
        } else {
          phase_time_ = t;
        }
      } else if (t - phase_time_ > options_.approach_timeout) {
        Abort(AbortReason::kStalled, "approach waypoint not reached in time", t);
      }
      if (phase_ == Phase::kAscent) return Hold();
      return c;
    }
    case Phase::kMoveAbove: {
      bool arrived = false;
      const ArmCommand c = JointStepToward(above_q_, reading, &arrived);
      if (arrived) {
        Enter(Phase::kTare, t);
      } else if (t - phase_time_ > options_.approach_timeout) {
        Abort(AbortReason::kStalled, "pose above the first waypoint not reached in time", t);
        return Hold();
      }
      return c;
    }
    case Phase::kTare: {
      if (reading.has_wrench) {
        tare_sum_ += reading.wrench;
        ++tare_count_;
      }
      if (t - phase_time_ >= options_.tare_time - 1e-9 && tare_count_ > 0) {
        tare_ = tare_sum_ / tare_count_;
        tared_ = true;
        descent_start_z_ = measured.translation().z();
        Enter(Phase::kDescent, t);
      }
      ArmCommand c;
      c.mode = CommandMode::kPosition;
      c.value = q_cmd_;
      return c;
    }
    case Phase::kDescent: {
      if (reading.has_wrench && ContactPassed(tared)) {
        result_.contact_time = t;
        result_.contact_step = result_.steps - 1;
        c_z_ = 0.0;
        wp_index_ = 0;
        wp_from_ = measured.translation().head<2>();
        wp_deadline_ = t + options_.waypoint_time_margin;
        Enter(Phase::kFollow, t);
        // fall through to the first follow step below
      } else {
        if (descent_start_z_ - measured.translation().z() > options_.max_descent) {
          std::ostringstream os;
          os << "descended " << options_.max_descent << " m without passing f_d";
          Abort(AbortReason::kNoContact, os.str(), t);
          return Hold();
        }
        return CartesianStep(reading, Eigen::Vector3d(0, 0, -options_.descent_speed),
                             rotation_des_);
      }
    }
    [[fallthrough]];
    case Phase::kFollow: {
      const Eigen::Vector2d p = measured.translation().head<2>();
      // Waypoint switching: at most one advance per step (no skip).
      const Eigen::Vector2d w = path_[wp_index_].head<2>();
      const Eigen::Vector2d approach = w - wp_from_;
      const bool near = (w - p).norm() < options_.waypoint_tolerance;
      const bool crossed =
          approach.norm() > options_.waypoint_tolerance && (w - p).dot(approach) <= 0.0;
      if (near || crossed) {
        result_.visited.push_back(static_cast<int>(wp_index_));
        result_.visit_times.push_back(t);
        ++wp_index_;
        if (wp_index_ == path_.size()) {
          result_.completed = true;
          result_.follow_time = t - result_.contact_time;
          Enter(Phase::kAscent, t);
          ascent_start_z_ = std::numeric_limits<double>::quiet_NaN();
          break;  // ascent starts next step
        }
        wp_from_ = p;
        const double dist = (path_[wp_index_].head<2>() - p).norm();
        wp_deadline_ = t + options_.waypoint_time_factor * dist / options_.tangential_speed +
                       options_.waypoint_time_margin;
      } else if (t > wp_deadline_) {
        std::ostringstream os;
        os << "waypoint " << wp_index_ << " not reached by t = " << wp_deadline_ << " s (distance "
           << (w - p).norm() << " m)";
        Abort(AbortReason::kStalled, os.str(), t);
        return Hold();
      }
      const Eigen::Vector2d target = path_[wp_index_].head<2>();
      const double heading = std::atan2(target.y() - p.y(), target.x() - p.x());
      if (reading.has_wrench) {
        const double e = options_.contact_threshold(2) - tared(2);  // f_dz - f_z
        c_z_ += options_.force_gain * e * dt_;
        c_z_ = std::clamp(c_z_, -options_.max_vertical_speed, options_.max_vertical_speed);
        AccumulateForce(-e, t);
      }
      const Eigen::Vector3d c(options_.tangential_speed * std::cos(heading),
                              options_.tangential_speed * std::sin(heading), c_z_);
      return CartesianStep(reading, c, rotation_des_);
    }
    case Phase::kAscent:
    case Phase::kDone:
      break;
  }
  if (phase_ == Phase::kAscent) {
    if (std::isnan(ascent_start_z_)) {
      ascent_start_z_ = measured.translation().z();
      rotation_ascent_ = measured.linear();
      if (result_.follow_time == 0.0 && result_.contact_time >= 0)
        result_.follow_time = t - result_.contact_time;
    }
    if (measured.translation().z() - ascent_start_z_ >= options_.ascent_distance - 1e-9) {
      Enter(Phase::kDone, t);
      return Hold();
    }
    const ArmCommand c =
        CartesianStep(reading, Eigen::Vector3d(0, 0, options_.ascent_speed), rotation_ascent_);
    return c;
  }
  return Hold();
}

IroningResult RunIroning(Arm& arm, const ArmModel& model, const std::vector<Eigen::Vector3d>& path_robot,
                         const ControllerOptions& options, std::vector<StepRecord>* records,
                         int max_steps) {
  IroningController controller(model, path_robot, options, arm.ControlPeriod());
  int step = 0;
  while (!controller.done()) {
    const ArmReading reading = arm.Read();
    if (step >= max_steps) {
      IroningResult r = controller.result();
      r.abort_reason = AbortReason::kStalled;
      r.abort_detail = "step limit reached";
      return r;
    }
    const ArmCommand command = controller.Step(reading);
    if (records != nullptr) records->push_back({step, controller.phase(), reading, command});
    arm.Send(command);
    ++step;
  }
  return controller.result();
}

ReplayResult ReplayIroning(const std::vector<StepRecord>& records, const ArmModel& model,
                           const std::vector<Eigen::Vector3d>& path_robot,
                           const ControllerOptions& options, double control_period,
                           double tolerance) {
  ReplayResult out;
  IroningController controller(model, path_robot, options, control_period);
  for (std::size_t k = 0; k < records.size(); ++k) {
    const StepRecord& rec = records[k];
    if (controller.done()) {
      out.ok = false;
      out.mismatch_step = rec.step;
      out.message = "the controller finished before the recorded step " + std::to_string(rec.step);
      break;
    }
    const ArmCommand c = controller.Step(rec.reading);
    ++out.steps;
    std::ostringstream os;
    if (c.mode != rec.command.mode) {
      os << "command mode " << ToString(c.mode) << ", recorded " << ToString(rec.command.mode);
    } else if (c.mode != CommandMode::kNone) {
      const JointVector diff = (c.value - rec.command.value).cwiseAbs();
      int j = 0;
      if (!(diff.maxCoeff(&j) <= tolerance)) {
        os << ToString(c.mode) << " command joint " << kJointNames[j] << " = " << c.value(j)
           << ", recorded " << rec.command.value(j) << " (difference " << diff(j)
           << ", tolerance " << tolerance << ")";
      }
    }
    if (!os.str().empty()) {
      out.ok = false;
      out.mismatch_step = rec.step;
      out.message = os.str();
      break;
    }
  }
  if (out.ok && !controller.done()) {
    out.ok = false;
    out.mismatch_step = records.empty() ? 0 : records.back().step + 1;
    out.message = "the record ends but the controller is still running (phase " +
                  std::string(ToString(controller.phase())) + ")";
  }
  out.result = controller.result();
  return out;
}

}  // namespace ironkit::control
