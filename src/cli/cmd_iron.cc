// ironkit iron: the closed loop scan -> perceive -> iron -> rescan against a mock arm, Table II
// (--trials), and replay of a recorded arm log (--arm recorded:LOG).
#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "perception/detectors.h"
#include "cli/perceive_output.h"
#include "control/arm_log.h"
#include "control/controller.h"
#include "control/mock_arm.h"
#include "core/check.h"
#include "core/log.h"
#include "core/timer.h"
#include "eval/dataset.h"
#include "io/scan_io.h"
#include "perception/pipeline.h"
#include "synth/scene.h"

namespace ironkit::cli {

namespace {

namespace fs = std::filesystem;
using control::ArmLog;
using control::ArmLogRun;
using nlohmann::json;

constexpr const char* kHelp =
    "Force-controlled ironing (paper II-B) against a simulated TEO right arm, in closed loop with\n"
    "the simulated KinectFusion scanner and the perception: scan -> perceive -> iron -> rescan until\n"
    "the wrinkleness is 0 or --max-iterations ironing passes were made.\n"
    "Controller: joint-space approach (the authors' waypoints), above the first waypoint, tare,\n"
    "descent until the tared F/T reading passes f_d = ((0,0,-200),(0,25,0)) IU, path following\n"
    "c_xy = c_t (cos, sin)(atan2 to waypoint), c_z += K_f (f_dz - f_z), ascent; aborts lift the iron.\n"
    "Mock arm: kinematic joints (3 rad/s), sole plate 0.13 x 0.07 m at the tool-centre point 0.29 m\n"
    "below r15, cloth (3000 N/m) on a padded board (20000 N/m), damping 1000 N s/m, F/T 20 IU/N with\n"
    "bias and seeded noise. Flattening: while the plate presses with >= 5 N, every garment cell under\n"
    "it keeps exp(-dt / 0.3 s) of its height above the flat cloth per control period.\n"
    "Ironing setup: before each pass the robot base moves (exactly known) so that the path's\n"
    "centroid is at --reach-centre in the robot frame with its long axis along robot y and the\n"
    "board top --board-below-waist below the waist (TEO's arm, iron kept vertical, reaches a\n"
    "0.3 x 0.45 m patch; the scan is made from the synthetic scene's own robot pose).\n"
    "Outputs: OUTDIR/run.json, OUTDIR/arm_log.jsonl (one JSON object per control step, see\n"
    "src/control/arm_log.h); --trials N: OUTDIR/trial_K/..., OUTDIR/table2.md, table2.csv, fig5.csv.\n"
    "--arm recorded:LOG replays a log: exit 1 at the first command that differs.\n"
    "Exit: 0 done, 1 error or replay mismatch, 2 usage, 4 (--scan) no board plane or no garment.";

// The synthetic scene's garment height field as the mock arm's contact surface.
class SceneSurface : public control::ContactSurface {
 public:
  explicit SceneSurface(synth::Scene* scene) : scene_(scene) {}
  bool Sample(double x, double y, double* cloth_height) const override {
    const synth::Vec2d p(x, y);
    if (!scene_->board.Contains(p)) return false;
    *cloth_height = 0.0;
    int ix = 0, iy = 0;
    const synth::GarmentGrid& g = scene_->garment;
    if (g.CellOf(p, &ix, &iy) && g.mask[g.Index(ix, iy)]) {
      const double h = g.HeightAt(p);
      *cloth_height = std::isfinite(h) ? h : g.height[g.Index(ix, iy)];
    }
    return true;
  }
  void Press(const Eigen::Vector2d& centre, double yaw, const Eigen::Vector2d& half,
             double keep) override {
    synth::PressFlat(&scene_->garment, centre, yaw, half, keep);
  }

 private:
  synth::Scene* scene_;
};

struct IronConfig {
  control::ControllerOptions controller;
  control::ArmModelOptions arm_model;
  control::MockArmOptions mock;
  int max_iterations = 3;
  Eigen::Vector2d reach_centre{0.2, -0.38};  // m, robot frame, centre of the arm's patch
  double board_below_waist = 0.18;           // m
  double max_piece_length = 0.3;             // m of path per base placement
  std::uint64_t seed = 1;
  PerceptionOptions perception;  // up and robot_from_scan are set per scan
};

// The base move for one ironing pass: robot_iron_from_robot_scan.
Eigen::Isometry3d BaseMove(const std::vector<Eigen::Vector3d>& path_scan_robot, double board_z,
                           const IronConfig& cfg) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : path_scan_robot) c += p.head<2>();
  c /= static_cast<double>(path_scan_robot.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : path_scan_robot) cov += (p.head<2>() - c) * (p.head<2>() - c).transpose();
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

json ForceSummary(const std::vector<control::IroningResult>& passes, bool steady) {
  int n = 0;
  double sq = 0, abs_sum = 0, mean_sum = 0, max_abs = 0;
  for (const auto& r : passes) {
    const control::ForceStats& f = steady ? r.force_steady : r.force;
    n += f.samples;
    sq += f.rms * f.rms * f.samples;
    abs_sum += f.mean_abs * f.samples;
    mean_sum += f.mean * f.samples;
    max_abs = std::max(max_abs, f.max_abs);
  }
  if (n == 0) return json(nullptr);
  return {{"samples", n}, {"mean_iu", mean_sum / n}, {"mean_abs_iu", abs_sum / n},
          {"rms_iu", std::sqrt(sq / n)}, {"max_abs_iu", max_abs},
          {"mean_abs_relative", abs_sum / n / 200.0}};
}

struct LoopOutcome {
  json run;
  int iterations = 0;
  bool converged = false;
  std::vector<double> wrinkleness;
  std::vector<double> sim_time, compute_time;
  std::vector<control::IroningResult> passes;
};

// One closed-loop experiment on a scene. Writes OUTDIR/run.json and OUTDIR/arm_log.jsonl.
LoopOutcome RunLoop(synth::Scene scene, const IronConfig& cfg, const std::string& outdir,
                    const std::string& label) {
  fs::create_directories(outdir);
  LoopOutcome out;
  ArmLog log;
  json iterations = json::array();
  std::string abort_reason;
  const control::ArmModel model(cfg.arm_model);
  for (int it = 0;; ++it) {
    Timer compute;
    synth::ScannerOptions scanner;
    scanner.seed = cfg.seed * 1000 + static_cast<std::uint64_t>(it);
    const synth::KinfuResult kinfu = synth::SimulateKinfu(scene, scanner);
    PerceptionOptions po = cfg.perception;
    po.plane.up = kinfu.up_in_scan;
    po.robot_from_scan = kinfu.robot_from_scan;
    const PerceptionResult perception = RunPerception(kinfu.scan, po);
    const synth::LabelGrid truth = synth::ComputeLabelGrid(scene);
    const bool no_wrinkles = perception.status == PerceptionStatus::kNoWrinkles;
    const double wrinkleness = no_wrinkles ? 0.0 : perception.wrinkleness;
    out.wrinkleness.push_back(wrinkleness);
    json entry = {{"iteration", it},
                  {"wrinkleness", wrinkleness},
                  {"perception_status", ToString(perception.status)},
                  {"true_visible_wrinkles", truth.visible_wrinkles},
                  {"scan_vertices", kinfu.scan.size()}};
    if (!perception.path_board.empty()) {
      const Eigen::Isometry3d board_from_robot = scene.robot_from_board.inverse();
      const Eigen::Vector3d a = board_from_robot * perception.path_robot.front();
      const Eigen::Vector3d b = board_from_robot * perception.path_robot.back();
      entry["path_board_start_end"] = {{a.x(), a.y()}, {b.x(), b.y()}};
    }
    log::Progress("[iron] " + label + " iteration " + std::to_string(it) + ": " + perception.BriefReport() +
                  " (true visible wrinkles " + std::to_string(truth.visible_wrinkles) + ")");
    if (perception.status == PerceptionStatus::kNoPlane || perception.status == PerceptionStatus::kNoGarment) {
      abort_reason = std::string("perception_") + ToString(perception.status);
      entry["compute_time_s"] = compute.Seconds();
      iterations.push_back(entry);
      break;
    }
    if (wrinkleness == 0.0) {
      out.converged = true;
      entry["compute_time_s"] = compute.Seconds();
      iterations.push_back(entry);
      break;
    }
    if (it >= cfg.max_iterations) {
      entry["compute_time_s"] = compute.Seconds();
      iterations.push_back(entry);
      break;
    }
    if (perception.path_robot.empty()) {
      abort_reason = "empty_path";
      iterations.push_back(entry);
      break;
    }
    // Iron: the path in pieces of at most max_piece_length of arc length (the arm, iron
    // vertical, reaches a ~0.3 x 0.45 m patch); before each piece the base moves so that the
    // piece is centred in that patch; then the controller runs against the mock.
    const double board_z = scene.robot_from_board.translation().z();
    std::vector<std::vector<Eigen::Vector3d>> pieces(1);
    double arc = 0.0;
    for (std::size_t i = 0; i < perception.path_robot.size(); ++i) {
      if (i > 0) arc += (perception.path_robot[i] - perception.path_robot[i - 1]).head<2>().norm();
      if (arc > cfg.max_piece_length && pieces.back().size() > 1) {
        pieces.push_back({pieces.back().back()});
        arc = (perception.path_robot[i] - pieces.back().back()).head<2>().norm();
      }
      pieces.back().push_back(perception.path_robot[i]);
    }
    entry["path_waypoints"] = perception.path_robot.size();
    entry["pieces"] = json::array();
    double pass_time = 0.0;
    control::AbortReason pass_abort = control::AbortReason::kNone;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      const Eigen::Isometry3d move = BaseMove(pieces[k], board_z, cfg);
      ArmLogRun run;
      run.run = static_cast<int>(log.runs.size());
      run.iteration = it + 1;
      run.arm_model = cfg.arm_model;
      run.controller = cfg.controller;
      for (const auto& p : pieces[k]) run.path_robot.push_back(move * p);
      control::MockArmOptions mock = cfg.mock;
      mock.robot_from_board = move * scene.robot_from_board;
      mock.seed = cfg.seed * 1000 + 500 + static_cast<std::uint64_t>(it) * 10 + k;
      SceneSurface surface(&scene);
      control::MockArm arm(model, &surface, mock);
      run.control_period = arm.ControlPeriod();
      const control::IroningResult result =
          control::RunIroning(arm, model, run.path_robot, run.controller, &run.steps);
      {
        Eigen::Vector3d lo = run.path_robot.front(), hi = lo;
        for (const auto& p : run.path_robot) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        std::ostringstream os;
        os << "[iron] " << label << " pass " << it + 1 << " piece " << k + 1 << "/" << pieces.size()
           << ": " << run.path_robot.size() << " waypoints, robot-frame x " << lo.x() << ".." << hi.x()
           << " y " << lo.y() << ".." << hi.y() << ": " << result.BriefReport();
        log::Progress(os.str());
      }
      json piece = control::ToJson(result);
      piece["waypoints"] = run.path_robot.size();
      piece["base_move"] = {{"x", move.translation().x()}, {"y", move.translation().y()},
                            {"z", move.translation().z()},
                            {"yaw_deg", std::atan2(move.linear()(1, 0), move.linear()(0, 0)) * 180 / M_PI}};
      entry["pieces"].push_back(piece);
      pass_time += result.sim_time;
      out.passes.push_back(result);
      log.runs.push_back(std::move(run));
      if (result.abort_reason != control::AbortReason::kNone) {
        pass_abort = result.abort_reason;
        break;
      }
    }
    entry["sim_time_s"] = pass_time;
    entry["compute_time_s"] = compute.Seconds();
    out.sim_time.push_back(pass_time);
    out.compute_time.push_back(compute.Seconds());
    iterations.push_back(entry);
    ++out.iterations;
    if (pass_abort != control::AbortReason::kNone) {
      abort_reason = ToString(pass_abort);
      break;
    }
  }
  control::WriteArmLog((fs::path(outdir) / "arm_log.jsonl").string(), log);
  out.run = {{"scene", {{"preset", scene.preset}, {"seed", scene.seed}, {"index", scene.index},
                        {"garment", synth::ToString(scene.garment_type)}, {"wrinkles", [&] {
                          json w = json::array();
                          for (const auto& wr : scene.wrinkles)
                            w.push_back({{"start", {wr.centreline.front().x(), wr.centreline.front().y()}},
                                         {"end", {wr.centreline.back().x(), wr.centreline.back().y()}},
                                         {"height", wr.height}, {"width", wr.width}, {"length", wr.length}});
                          return w;
                        }()}}},
             {"iterations", out.iterations},
             {"converged", out.converged},
             {"wrinkleness", out.wrinkleness},
             {"sim_time_s", out.sim_time},
             {"compute_time_s", out.compute_time},
             {"force_tracking_error", ForceSummary(out.passes, false)},
             {"force_tracking_error_steady", ForceSummary(out.passes, true)},
             {"abort_reason", abort_reason.empty() ? json(nullptr) : json(abort_reason)},
             {"per_iteration", iterations},
             {"controller", control::ToJson(cfg.controller)},
             {"arm_model", control::ToJson(cfg.arm_model)}};
  std::ofstream f(fs::path(outdir) / "run.json");
  if (!f) throw FileError((fs::path(outdir) / "run.json").string(), "cannot open for writing");
  f << out.run.dump(2) << "\n";
  return out;
}

int Replay(const std::string& path, double tolerance) {
  const ArmLog log = control::ReadArmLog(path);
  int steps = 0;
  for (const ArmLogRun& run : log.runs) {
    const control::ReplayResult r = control::ReplayIroning(
        run.steps, control::ArmModel(run.arm_model), run.path_robot, run.controller, run.control_period,
        tolerance);
    steps += r.steps;
    if (!r.ok) {
      std::fprintf(stderr, "%s: run %d (iteration %d) step %d: mismatch: %s\n", path.c_str(), run.run,
                   run.iteration, r.mismatch_step, r.message.c_str());
      return 1;
    }
    std::printf("run %d (iteration %d): %zu steps replayed, commands match (%s)\n", run.run, run.iteration,
                run.steps.size(), r.result.BriefReport().c_str());
  }
  std::printf("%s: %zu runs, %d steps, no mismatch (tolerance %g)\n", path.c_str(), log.runs.size(), steps,
              tolerance);
  return 0;
}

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

}  // namespace

int RunIron(int argc, char** argv) {
  CLI::App app{kHelp, "ironkit iron"};
  std::string detector = kCommandLineDefaultDetector, perception_config;
  std::vector<std::string> perception_set;
  std::string arm = "mock", outdir, scan_path, strategy = "velocity", robot, up, preset = "paper10";
  std::uint64_t scene_seed = 1;
  int index = 5, trials = 0;
  double tolerance = 1e-6;
  IronConfig cfg;
  std::vector<double> reach{cfg.reach_centre.x(), cfg.reach_centre.y()};
  bool quiet = false, progress = false;
  app.add_option("--arm", arm, "mock, or recorded:LOG to replay a log (default mock)");
  app.add_option("--scene", scene_seed, "synthetic scene seed (default 1)");
  app.add_option("--preset", preset, "synthetic scene preset (default paper10)");
  app.add_option("--index", index, "scene index within the preset (default 5: a 2-wrinkle paper10 scene)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--scan", scan_path, "iron the path of this scan once (flat board mock, no rescan)");
  app.add_option("--up", up, std::string("with --scan: ") + kUpOptionHelp);
  app.add_option("--robot-from-scan", robot, "with --scan: 4x4 robot_from_scan (JSON array or 16 numbers)");
  app.add_option("--max-iterations", cfg.max_iterations, "ironing passes at most (default 3)")
      ->check(CLI::PositiveNumber);
  app.add_option("--trials", trials, "Table II: N trials on the paper10 2-wrinkle scenes (indices 5..9)")
      ->check(CLI::Range(1, 5));
  app.add_option("--strategy", strategy, "velocity (default) or position");
  app.add_option("--tolerance", tolerance, "replay: command tolerance, rad or rad/s (default 1e-6)")
      ->check(FiniteRange(0.0, 1e9));
  app.add_option("--reach-centre", reach, "robot-frame x y (m) where the path centroid is put (default 0.2 -0.38)")
      ->expected(2)
      ->check(FiniteRange(-100.0, 100.0));
  app.add_option("--max-piece-length", cfg.max_piece_length, "m of path ironed per base placement (default 0.3)")
      ->check(FiniteRange(1e-3, 100.0));
  app.add_option("--board-below-waist", cfg.board_below_waist, "m, board top below the waist while ironing (default 0.18)");
  app.add_option("--detector", detector, "wrinkle detector of the perception (default height; wild = the paper's)");
  app.add_option("--perception-config", perception_config, "JSON perception options (as ironkit perceive --print-options)");
  app.add_option("--set", perception_set, "override one perception option, e.g. --set region.lower_threshold=0.3");
  app.add_option("-o,--output", outdir, "output directory");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress); rc >= 0) return rc;
  cfg.reach_centre = Eigen::Vector2d(reach[0], reach[1]);
  cfg.seed = scene_seed;

  if (arm.rfind("recorded:", 0) == 0) return Replay(arm.substr(9), tolerance);
  if (arm != "mock") {
    std::fprintf(stderr, "ironkit iron: --arm must be mock or recorded:LOG (got '%s')\n", arm.c_str());
    return 2;
  }
  if (outdir.empty()) {
    std::fprintf(stderr, "ironkit iron: -o OUTDIR is required with --arm mock\n");
    return 2;
  }
  cfg.controller.strategy = control::StrategyFromString(strategy);
  cfg.perception = LoadPerceptionOptions(detector, perception_config, perception_set, "", "", 0);

  if (!scan_path.empty()) {
    // One pass on a stored scan: the mock's board is the perceived plane, without a garment.
    const Scan scan = ReadScan(scan_path);
    // The scan's dataset.json (read once, when a frame is not on the command line).
    const bool up_from_dataset = UpComesFromDataset(up, perception_config, perception_set);
    std::optional<eval::DatasetScan> entry;
    if (up_from_dataset || robot.empty()) entry = eval::ReadDataset(scan_path).scans.front();
    PerceptionOptions po = LoadPerceptionOptions(detector, perception_config, perception_set, robot,
                                                 up_from_dataset ? UpArgumentFrom(*entry, "iron") : up, 0);
    if (!po.robot_from_scan) {
      if (!entry || !entry->robot_from_scan) {
        throw Error(scan_path + ": the path must be in the robot frame: give --robot-from-scan T.json "
                    "(or a dataset.json beside the scan with robot_from_scan)");
      }
      po.robot_from_scan = *entry->robot_from_scan;
    }
    const PerceptionResult perception = RunPerception(scan, po);
    if (perception.status == PerceptionStatus::kNoWrinkles) {
      std::printf("%s: no wrinkles, nothing to iron (wrinkleness 0)\n", scan_path.c_str());
      return 0;
    }
    if (perception.status != PerceptionStatus::kOk || perception.path_robot.empty()) {
      std::fprintf(stderr, "ironkit iron: error: %s: no ironing path (%s%s%s)\n", scan_path.c_str(),
                   ToString(perception.status), perception.message.empty() ? "" : ": ",
                   perception.message.c_str());
      return perception.status == PerceptionStatus::kNoPlane || perception.status == PerceptionStatus::kNoGarment
                 ? kExitNothingToIron
                 : 1;
    }
    const Eigen::Isometry3d robot_from_scan = po.robot_from_scan.value_or(Eigen::Isometry3d::Identity());
    const Eigen::Isometry3d robot_from_board = robot_from_scan * perception.grid.board_from_scan.inverse();
    const Eigen::Isometry3d move = BaseMove(perception.path_robot, robot_from_board.translation().z(), cfg);
    fs::create_directories(outdir);
    ArmLog log;
    ArmLogRun run;
    run.iteration = 1;
    run.arm_model = cfg.arm_model;
    run.controller = cfg.controller;
    for (const auto& p : perception.path_robot) run.path_robot.push_back(move * p);
    control::MockArmOptions mock = cfg.mock;
    mock.robot_from_board = move * robot_from_board;
    control::FlatBoard board(1.0, 1.0, 0.002);
    const control::ArmModel model(cfg.arm_model);
    control::MockArm mock_arm(model, &board, mock);
    run.control_period = mock_arm.ControlPeriod();
    const auto result = control::RunIroning(mock_arm, model, run.path_robot, run.controller, &run.steps);
    log.runs.push_back(run);
    control::WriteArmLog((fs::path(outdir) / "arm_log.jsonl").string(), log);
    json j = {{"scan", scan_path}, {"iterations", 1}, {"converged", nullptr},
              {"wrinkleness", {perception.wrinkleness}}, {"sim_time_s", {result.sim_time}},
              {"force_tracking_error", ForceSummary({result}, false)},
              {"force_tracking_error_steady", ForceSummary({result}, true)},
              {"abort_reason", result.abort_reason == control::AbortReason::kNone ? json(nullptr)
                                                                                  : json(ToString(result.abort_reason))},
              {"ironing", control::ToJson(result)}};
    std::ofstream(fs::path(outdir) / "run.json") << j.dump(2) << "\n";
    if (!quiet) std::printf("%s: %s\n", scan_path.c_str(), result.BriefReport().c_str());
    return 0;
  }

  if (trials == 0) {
    synth::SceneOptions so;
    so.preset = preset;
    so.seed = scene_seed;
    so.index = index;
    const LoopOutcome o = RunLoop(synth::MakeScene(so), cfg, outdir, "scene");
    if (!quiet) {
      std::printf("iterations %d, converged %s, wrinkleness", o.iterations, o.converged ? "yes" : "no");
      for (double w : o.wrinkleness) std::printf(" %.4f", w);
      const json& f = o.run["force_tracking_error_steady"];
      if (!f.is_null())
        std::printf(", steady |f_z - f_dz| mean %.2f IU, rms %.2f IU, max %.2f IU",
                    f["mean_abs_iu"].get<double>(), f["rms_iu"].get<double>(), f["max_abs_iu"].get<double>());
      std::printf(", abort %s\n", o.run["abort_reason"].is_null() ? "none" : o.run["abort_reason"].get<std::string>().c_str());
    }
    return 0;
  }

  // Table II: trials on the paper10 scenes with 2 wrinkles (indices 5..9).
  fs::create_directories(outdir);
  std::vector<LoopOutcome> outcomes;
  for (int t = 0; t < trials; ++t) {
    synth::SceneOptions so;
    so.preset = "paper10";
    so.seed = scene_seed;
    so.index = 5 + t;
    const synth::Scene scene = synth::MakeScene(so);
    IRONKIT_CHECK(scene.wrinkles.size() == 2, "paper10 scene ", so.index, " has ", scene.wrinkles.size(),
                  " wrinkles, expected 2");
    outcomes.push_back(RunLoop(scene, cfg, (fs::path(outdir) / ("trial_" + std::to_string(t + 1))).string(),
                               "trial " + std::to_string(t + 1)));
  }
  std::ostringstream md, csv, fig;
  md << "| Experiment | ";
  for (int t = 0; t < trials; ++t) md << "#" << t + 1 << " | ";
  md << "\n|---|";
  for (int t = 0; t < trials; ++t) md << "---|";
  auto row = [&](const std::string& name, auto value) {
    md << "\n| " << name << " | ";
    csv << name;
    for (const LoopOutcome& o : outcomes) {
      const std::string v = value(o);
      md << v << " | ";
      csv << "," << v;
    }
    csv << "\n";
  };
  csv << "row";
  for (int t = 0; t < trials; ++t) csv << ",#" << t + 1;
  csv << "\n";
  row("Number of iterations", [](const LoopOutcome& o) { return std::to_string(o.iterations); });
  row("Converged (wrinkleness 0)", [](const LoopOutcome& o) { return std::string(o.converged ? "yes" : "no"); });
  row("Final wrinkleness (perception)", [](const LoopOutcome& o) { return Fixed(o.wrinkleness.back(), 4); });
  row("True visible wrinkles at the end (scene)", [](const LoopOutcome& o) {
    return std::to_string(o.run["per_iteration"].back()["true_visible_wrinkles"].get<int>());
  });
  row("Avg. simulated arm time (s) / iteration", [](const LoopOutcome& o) { return Fixed(Mean(o.sim_time), 1); });
  row("Avg. compute time (s) / iteration", [](const LoopOutcome& o) { return Fixed(Mean(o.compute_time), 1); });
  row("Steady force error mean abs (IU)", [](const LoopOutcome& o) {
    const json& f = o.run["force_tracking_error_steady"];
    return f.is_null() ? std::string("-") : Fixed(f["mean_abs_iu"].get<double>(), 2);
  });
  row("Abort", [](const LoopOutcome& o) {
    return o.run["abort_reason"].is_null() ? std::string("none") : o.run["abort_reason"].get<std::string>();
  });
  md << "\n\nPaper (Table II): 2 iterations in all 5 trials; 71.8, 67.8, 72.6, 75.7, 63.7 s per iteration "
        "(real robot, scan + perception + ironing).\n";
  fig << "trial,iteration,wrinkleness\n";
  for (int t = 0; t < trials; ++t)
    for (std::size_t i = 0; i < outcomes[t].wrinkleness.size(); ++i)
      fig << t + 1 << "," << i << "," << outcomes[t].wrinkleness[i] << "\n";
  std::ofstream(fs::path(outdir) / "table2.md") << md.str();
  std::ofstream(fs::path(outdir) / "table2.csv") << csv.str();
  std::ofstream(fs::path(outdir) / "fig5.csv") << fig.str();
  std::vector<control::IroningResult> all;
  json summary_trials = json::array();
  bool all_converged = true;
  for (const LoopOutcome& o : outcomes) {
    all.insert(all.end(), o.passes.begin(), o.passes.end());
    summary_trials.push_back(o.run);
    all_converged = all_converged && o.converged;
  }
  const json summary = {{"trials", summary_trials},
                        {"all_converged", all_converged},
                        {"force_tracking_error", ForceSummary(all, false)},
                        {"force_tracking_error_steady", ForceSummary(all, true)}};
  std::ofstream(fs::path(outdir) / "run.json") << summary.dump(2) << "\n";
  if (!quiet) {
    std::printf("%s\n", md.str().c_str());
    const json& f = summary["force_tracking_error_steady"];
    if (!f.is_null())
      std::printf("force tracking (steady, all passes): |f_z - f_dz| mean %.2f IU, rms %.2f IU, max %.2f IU "
                  "(f_dz = -200 IU)\n",
                  f["mean_abs_iu"].get<double>(), f["rms_iu"].get<double>(), f["max_abs_iu"].get<double>());
  }
  return 0;
}

}  // namespace ironkit::cli
