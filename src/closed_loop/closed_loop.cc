#include "closed_loop/closed_loop.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/check.h"
#include "core/log.h"
#include "core/timer.h"

namespace ironkit::closed_loop {

using control::AbortReason;
using control::ArmLogRun;
using control::ArmModel;
using control::ControllerOptions;
using control::ForceStats;
using control::IroningResult;
using control::MockArm;
using control::MockArmOptions;
using nlohmann::json;

void ClosedLoopOptions::Check() const {
  controller.Check();
  calibration.Check();
  arm_model.Check();
  mock.Check();
  IRONKIT_CHECK_OPTION(max_iterations >= 1, "ClosedLoopOptions.max_iterations", max_iterations, ">= 1");
  IRONKIT_CHECK_OPTION(reach_centre.allFinite(), "ClosedLoopOptions.reach_centre", reach_centre.transpose(),
                       "finite");
  IRONKIT_CHECK_OPTION(std::isfinite(board_below_waist) && board_below_waist > 0 && board_below_waist < 1.0,
                       "ClosedLoopOptions.board_below_waist", board_below_waist, "in (0, 1) m");
  IRONKIT_CHECK_OPTION(max_piece_length > 0 && max_piece_length <= 10.0, "ClosedLoopOptions.max_piece_length",
                       max_piece_length, "in (0, 10] m");
  IRONKIT_CHECK_OPTION(max_board_tilt_deg >= 0 && max_board_tilt_deg <= 90,
                       "ClosedLoopOptions.max_board_tilt_deg", max_board_tilt_deg, "in [0, 90] deg");
}

std::vector<std::vector<Eigen::Vector3d>> SplitPath(const std::vector<Eigen::Vector3d>& path,
                                                    double max_length) {
  IRONKIT_CHECK_OPTION(max_length > 0, "SplitPath max_length", max_length, "> 0 m");
  std::vector<std::vector<Eigen::Vector3d>> pieces;
  if (path.empty()) return pieces;
  pieces.push_back({path.front()});
  double arc = 0.0;  // of the current piece
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double step = (path[i] - path[i - 1]).head<2>().norm();
    if (arc + step > max_length + 1e-9 && pieces.back().size() > 1) {  // 1 nm: summation rounding
      pieces.push_back({pieces.back().back()});
      arc = 0.0;
    }
    pieces.back().push_back(path[i]);
    arc += step;
  }
  return pieces;
}

Eigen::Isometry3d BaseMove(const std::vector<Eigen::Vector3d>& piece, double board_z,
                           const ClosedLoopOptions& cfg) {
  IRONKIT_CHECK(!piece.empty(), "BaseMove: the piece has no waypoint");
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : piece) c += p.head<2>();
  c /= static_cast<double>(piece.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : piece) cov += (p.head<2>() - c) * (p.head<2>() - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);  // principal direction
  // Rotate the principal axis onto robot -y (either sign is fine for reach).
  const double yaw = -M_PI / 2 - std::atan2(axis.y(), axis.x());
  Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
  move.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector2d c_rot = move.linear().topLeftCorner<2, 2>() * c;
  move.pretranslate(Eigen::Vector3d(cfg.reach_centre.x() - c_rot.x(), cfg.reach_centre.y() - c_rot.y(),
                                    -cfg.board_below_waist - board_z));
  return move;
}

double BoardTiltDeg(const Eigen::Isometry3d& robot_from_board) {
  const double c = std::clamp(robot_from_board.linear().col(2).normalized().z(), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

std::vector<IroningResult> ClosedLoopResult::Passes() const {
  std::vector<IroningResult> all;
  for (const LookRecord& l : looks)
    for (const PieceRecord& p : l.pieces) all.push_back(p.result);
  return all;
}

std::string ClosedLoopResult::BriefReport() const {
  std::ostringstream os;
  os << "passes " << passes << ", converged (true visible wrinkles 0) "
     << (converged ? (*converged ? "yes" : "no") : "unknown") << ", perception converged "
     << (perception_converged ? "yes" : "no") << ", wrinkleness";
  for (const LookRecord& l : looks) os << " " << std::fixed << std::setprecision(4) << l.observation.wrinkleness;
  if (converged.has_value()) {
    os << ", true visible wrinkles";
    for (const LookRecord& l : looks) os << " " << l.observation.true_visible_wrinkles;
  }
  os << ", abort " << (abort_reason.empty() ? "none" : abort_reason);
  return os.str();
}

ClosedLoopResult RunClosedLoop(IroningScene& scene, const ClosedLoopOptions& cfg, const std::string& label) {
  cfg.Check();
  ClosedLoopResult out;
  out.scene = scene.Describe();
  const ArmModel model(cfg.arm_model);
  for (int look = 0;; ++look) {
    Timer compute;
    LookRecord rec;
    rec.look = look;
    rec.observation = scene.Observe(look);
    rec.observation.true_visible_wrinkles = scene.TrueVisibleWrinkles();
    const Observation& obs = rec.observation;
    std::ostringstream line;
    line << "[iron] " << label << " look " << look << ": " << obs.brief;
    if (obs.true_visible_wrinkles >= 0) line << " (true visible wrinkles " << obs.true_visible_wrinkles << ")";
    log::Progress(line.str());
    auto finish = [&] {
      rec.compute_time = compute.Seconds();
      out.looks.push_back(std::move(rec));
    };
    if (obs.NothingToIron()) {
      out.abort_reason = "perception_" + obs.status;
      out.abort_detail = obs.brief;
      finish();
      break;
    }
    if (obs.wrinkleness == 0.0) {
      out.perception_converged = true;
      finish();
      break;
    }
    if (out.passes >= cfg.max_iterations) {
      finish();
      break;
    }
    if (obs.path_robot.empty()) {
      out.abort_reason = "empty_path";
      out.abort_detail = "perception found wrinkles but no ironing path";
      finish();
      break;
    }
    const double tilt = BoardTiltDeg(obs.robot_from_board);
    if (tilt > cfg.max_board_tilt_deg) {
      std::ostringstream os;
      os << "the perceived board normal is " << std::setprecision(3) << tilt
         << " deg from robot +z (ClosedLoopOptions.max_board_tilt_deg = " << cfg.max_board_tilt_deg
         << "): the force law assumes a horizontal board";
      out.abort_reason = "board_not_level";
      out.abort_detail = os.str();
      finish();
      break;
    }
    // Iron: the path in pieces; before each the base moves (exactly known), then the controller
    // runs against the mock pressing on the scene's surface.
    const double board_z = obs.robot_from_board.translation().z();
    const auto pieces = SplitPath(obs.path_robot, cfg.max_piece_length);
    AbortReason pass_abort = AbortReason::kNone;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      PieceRecord piece;
      piece.base_move = BaseMove(pieces[k], board_z, cfg);
      ArmLogRun run;
      run.run = static_cast<int>(out.log.runs.size());
      run.iteration = out.passes + 1;
      run.arm_model = cfg.arm_model;
      run.controller = cfg.controller;
      for (const auto& p : pieces[k]) run.path_robot.push_back(piece.base_move * p);
      MockArmOptions mock = cfg.mock;
      mock.robot_from_board = piece.base_move * scene.RobotFromBoard();
      mock.seed = cfg.seed * 1000 + 500 + static_cast<std::uint64_t>(look) * 10 + k;
      MockArm arm(model, scene.Surface(), mock);
      run.control_period = arm.ControlPeriod();
      piece.result = RunIroning(arm, model, run.path_robot, run.controller, &run.steps);
      piece.waypoints = static_cast<int>(run.path_robot.size());
      {
        Eigen::Vector3d lo = run.path_robot.front(), hi = lo;
        for (const auto& p : run.path_robot) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        std::ostringstream os;
        os << "[iron] " << label << " pass " << out.passes + 1 << " piece " << k + 1 << "/" << pieces.size()
           << ": " << run.path_robot.size() << " waypoints, robot-frame x " << lo.x() << ".." << hi.x()
           << " y " << lo.y() << ".." << hi.y() << ": " << piece.result.BriefReport();
        log::Progress(os.str());
      }
      rec.sim_time += piece.result.sim_time;
      pass_abort = piece.result.abort_reason;
      if (pass_abort != AbortReason::kNone) {
        out.abort_reason = ToString(pass_abort);
        out.abort_detail = piece.result.abort_detail;
      }
      rec.pieces.push_back(std::move(piece));
      out.log.runs.push_back(std::move(run));
      if (pass_abort != AbortReason::kNone) break;
    }
    ++out.passes;
    finish();
    if (pass_abort != AbortReason::kNone || !scene.CanRescan()) break;
  }
  out.final_true_visible_wrinkles = scene.TrueVisibleWrinkles();
  if (out.final_true_visible_wrinkles >= 0) out.converged = out.final_true_visible_wrinkles == 0;
  return out;
}

void CalibrationNoise::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(translation_m) && translation_m >= 0 && translation_m <= 0.1,
                       "CalibrationNoise.translation_m", translation_m, "in [0, 0.1] m");
  IRONKIT_CHECK_OPTION(std::isfinite(rotation_deg) && rotation_deg >= 0 && rotation_deg <= 10,
                       "CalibrationNoise.rotation_deg", rotation_deg, "in [0, 10] deg");
}

std::string CalibrationNoise::Text() const {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g mm / %g deg", 1000.0 * translation_m, rotation_deg);
  return buf;
}

Eigen::Isometry3d CalibrationError(const CalibrationNoise& noise, std::uint64_t seed) {
  noise.Check();
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0xCA11Bull);
  std::normal_distribution<double> g(0.0, 1.0);
  auto unit = [&] {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(g(rng), g(rng), g(rng));
    while (v.norm() < 1e-6);
    return Eigen::Vector3d(v.normalized());
  };
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = Eigen::AngleAxisd(noise.rotation_deg * M_PI / 180.0, unit()).toRotationMatrix();
  e.translation() = noise.translation_m * unit();
  return e;
}

json ForceSummary(const std::vector<IroningResult>& passes, bool steady, const ControllerOptions& controller) {
  int n = 0;
  double sq = 0, abs_sum = 0, mean_sum = 0, max_abs = 0;
  for (const auto& r : passes) {
    const ForceStats& f = steady ? r.force_steady : r.force;
    n += f.samples;
    sq += f.rms * f.rms * f.samples;
    abs_sum += f.mean_abs * f.samples;
    mean_sum += f.mean * f.samples;
    max_abs = std::max(max_abs, f.max_abs);
  }
  if (n == 0) return json(nullptr);
  return {{"samples", n}, {"mean_iu", mean_sum / n}, {"mean_abs_iu", abs_sum / n},
          {"rms_iu", std::sqrt(sq / n)}, {"max_abs_iu", max_abs},
          {"mean_abs_relative", abs_sum / n / std::abs(controller.contact_threshold(2))}};
}

json ToJson(const ClosedLoopResult& r, const ClosedLoopOptions& cfg) {
  json looks = json::array();
  std::vector<double> wrinkleness, sim_time, compute_time;
  json truth = json::array();
  for (const LookRecord& l : r.looks) {
    const Observation& o = l.observation;
    json entry = o.extra;
    entry["look"] = l.look;
    entry["wrinkleness"] = o.wrinkleness;
    entry["perception_status"] = o.status;
    entry["true_visible_wrinkles"] = o.true_visible_wrinkles >= 0 ? json(o.true_visible_wrinkles) : json(nullptr);
    entry["board_tilt_deg"] = BoardTiltDeg(o.robot_from_board);
    entry["path_waypoints"] = o.path_robot.size();
    entry["compute_time_s"] = l.compute_time;
    wrinkleness.push_back(o.wrinkleness);
    truth.push_back(entry["true_visible_wrinkles"]);
    compute_time.push_back(l.compute_time);
    if (!l.pieces.empty()) {
      entry["sim_time_s"] = l.sim_time;
      sim_time.push_back(l.sim_time);
      json pieces = json::array();
      for (const PieceRecord& p : l.pieces) {
        json piece = ToJson(p.result);
        piece["waypoints"] = p.waypoints;
        const Eigen::Isometry3d& m = p.base_move;
        piece["base_move"] = {{"x", m.translation().x()}, {"y", m.translation().y()}, {"z", m.translation().z()},
                              {"yaw_deg", std::atan2(m.linear()(1, 0), m.linear()(0, 0)) * 180 / M_PI}};
        pieces.push_back(piece);
      }
      entry["pieces"] = pieces;
    }
    looks.push_back(entry);
  }
  const auto passes = r.Passes();
  return {{"scene", r.scene},
          {"iterations", r.passes},
          {"converged", r.converged ? json(*r.converged) : json(nullptr)},
          {"converged_rule", "ground truth: true visible wrinkles 0 at the end of the loop"},
          {"final_true_visible_wrinkles",
           r.final_true_visible_wrinkles >= 0 ? json(r.final_true_visible_wrinkles) : json(nullptr)},
          {"perception_converged", r.perception_converged},
          {"wrinkleness", wrinkleness},
          {"true_visible_wrinkles", truth},
          {"sim_time_s", sim_time},
          {"compute_time_s", compute_time},
          {"force_tracking_error", ForceSummary(passes, false, cfg.controller)},
          {"force_tracking_error_steady", ForceSummary(passes, true, cfg.controller)},
          {"abort_reason", r.abort_reason.empty() ? json(nullptr) : json(r.abort_reason)},
          {"abort_detail", r.abort_detail.empty() ? json(nullptr) : json(r.abort_detail)},
          {"per_look", looks},
          {"options", {{"max_iterations", cfg.max_iterations},
                       {"reach_centre", {cfg.reach_centre.x(), cfg.reach_centre.y()}},
                       {"board_below_waist", cfg.board_below_waist},
                       {"max_piece_length", cfg.max_piece_length},
                       {"max_board_tilt_deg", cfg.max_board_tilt_deg},
                       {"seed", cfg.seed},
                       {"calibration_noise", {{"translation_m", cfg.calibration.translation_m},
                                              {"rotation_deg", cfg.calibration.rotation_deg}}},
                       {"mock_control_period", cfg.mock.control_period}}},
          {"controller", ToJson(cfg.controller)},
          {"arm_model", ToJson(cfg.arm_model)}};
}

namespace {

std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

std::string YesNo(const std::optional<bool>& b) { return b ? (*b ? "yes" : "no") : "unknown"; }

}  // namespace

Table2 MakeTable2(const std::vector<ClosedLoopResult>& trials) {
  Table2 t;
  std::ostringstream md, csv, fig;
  const int n = static_cast<int>(trials.size());
  md << "| Experiment | ";
  for (int i = 0; i < n; ++i) md << "#" << i + 1 << " | ";
  md << "\n|---|";
  for (int i = 0; i < n; ++i) md << "---|";
  csv << "row";
  for (int i = 0; i < n; ++i) csv << ",#" << i + 1;
  csv << "\n";
  auto row = [&](const std::string& name, auto value) {
    md << "\n| " << name << " | ";
    csv << name;
    for (const ClosedLoopResult& r : trials) {
      const std::string v = value(r);
      md << v << " | ";
      csv << "," << v;
    }
    csv << "\n";
  };
  auto per_look = [](const ClosedLoopResult& r, auto value) {
    std::string s;
    for (const LookRecord& l : r.looks) s += (s.empty() ? "" : " -> ") + value(l.observation);
    return s;
  };
  row("**Converged (scene: true visible wrinkles 0)**", [](const ClosedLoopResult& r) {
    return "**" + YesNo(r.converged) + "**";
  });
  row("Perception's belief: converged (wrinkleness 0)",
      [](const ClosedLoopResult& r) { return std::string(r.perception_converged ? "yes" : "no"); });
  row("Number of iterations (ironing passes)", [](const ClosedLoopResult& r) { return std::to_string(r.passes); });
  row("True visible wrinkles per look (scene)", [&](const ClosedLoopResult& r) {
    return per_look(r, [](const Observation& o) {
      return o.true_visible_wrinkles >= 0 ? std::to_string(o.true_visible_wrinkles) : std::string("?");
    });
  });
  row("True visible wrinkles at the end (scene)", [](const ClosedLoopResult& r) {
    return r.final_true_visible_wrinkles >= 0 ? std::to_string(r.final_true_visible_wrinkles) : std::string("?");
  });
  row("Wrinkleness per look (perception)", [&](const ClosedLoopResult& r) {
    return per_look(r, [](const Observation& o) { return Fixed(o.wrinkleness, 4); });
  });
  row("Avg. simulated arm time (s) / iteration", [](const ClosedLoopResult& r) {
    std::vector<double> v;
    for (const LookRecord& l : r.looks)
      if (!l.pieces.empty()) v.push_back(l.sim_time);
    return Fixed(Mean(v), 1);
  });
  row("Avg. compute time (s) / look", [](const ClosedLoopResult& r) {
    std::vector<double> v;
    for (const LookRecord& l : r.looks) v.push_back(l.compute_time);
    return Fixed(Mean(v), 1);
  });
  row("Steady force error mean abs (IU)", [](const ClosedLoopResult& r) {
    const json f = ForceSummary(r.Passes(), true, ControllerOptions());  // IU only: no threshold
    return f.is_null() ? std::string("-") : Fixed(f["mean_abs_iu"].get<double>(), 2);
  });
  row("Abort", [](const ClosedLoopResult& r) { return r.abort_reason.empty() ? std::string("none") : r.abort_reason; });
  int truth = 0, known = 0, belief = 0, false_conv = 0, missed = 0;
  for (const ClosedLoopResult& r : trials) {
    if (r.converged) {
      ++known;
      truth += *r.converged ? 1 : 0;
      false_conv += (r.perception_converged && !*r.converged) ? 1 : 0;
      missed += (!r.perception_converged && *r.converged) ? 1 : 0;
    }
    belief += r.perception_converged ? 1 : 0;
  }
  std::ostringstream sum;
  sum << "Converged (true visible wrinkles 0): " << truth << " of " << known << " trials with ground truth; "
      << "perception believed " << belief << " of " << n << "; false convergence (perception 0 while a wrinkle "
      << "remains): " << false_conv << "; flat but not believed: " << missed << ".";
  t.summary = sum.str();
  md << "\n\n" << t.summary << "\n";
  {
    std::string noise;  // the synthetic scenes' calibration (SyntheticIroningScene::Describe)
    for (const ClosedLoopResult& r : trials)
      if (r.scene.contains("calibration_noise") && noise.empty()) noise = r.scene["calibration_noise"].get<std::string>();
    md << "\nPerception in the loop gets the scan only (it estimates the up axis and the board); its robot_from_scan "
       << (noise.empty() ? std::string("is the scene's own (a stored scan's calibration)")
                         : "carries a calibration error of " + noise + " (a fixed error per trial, drawn from its seed)")
       << ".\n";
  }
  md << "\nPaper (Table II): 2 iterations in all 5 trials; 71.8, 67.8, 72.6, 75.7, 63.7 s per iteration "
        "(real robot, scan + perception + ironing; convergence as judged by the paper's perception).\n";
  fig << "trial,look,wrinkleness,true_visible_wrinkles\n";
  for (int i = 0; i < n; ++i)
    for (const LookRecord& l : trials[i].looks)
      fig << i + 1 << "," << l.look << "," << l.observation.wrinkleness << ","
          << (l.observation.true_visible_wrinkles >= 0 ? std::to_string(l.observation.true_visible_wrinkles) : "")
          << "\n";
  t.markdown = md.str();
  t.csv = csv.str();
  t.fig5_csv = fig.str();
  return t;
}

}  // namespace ironkit::closed_loop
