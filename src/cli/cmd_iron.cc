// ironkit iron: the closed loop scan -> perceive -> iron -> rescan against a mock arm, Table II
// (--trials), and replay of a recorded arm log (--arm recorded:LOG).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "perception/detectors.h"
#include "cli/perceive_output.h"
#include "control/arm_log.h"
#include "closed_loop/closed_loop.h"
#include "closed_loop/closed_loop_scenes.h"
#include "core/check.h"
#include "eval/dataset.h"
#include "eval/report.h"
#include "io/scan_io.h"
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
    "the wrinkleness is 0 or --max-iterations ironing passes were made (src/closed_loop/closed_loop.h).\n"
    "Converged = the scene's true visible wrinkles are 0 at the end (ground truth); perception's\n"
    "belief (wrinkleness 0) is reported beside it.\n"
    "Controller: joint-space approach (the authors' waypoints), above the first waypoint, tare,\n"
    "descent until the tared F/T reading passes f_d = ((0,0,-200),(0,25,0)) IU, path following\n"
    "c_xy = c_t (cos, sin)(atan2 to waypoint), c_z += K_f (f_dz - f_z) dt (K_f per second), ascent;\n"
    "aborts lift the iron.\n"
    "Mock arm: kinematic joints (3 rad/s), 50 Hz, sole plate 0.13 x 0.07 m at the tool-centre point\n"
    "0.29 m below r15, cloth (3000 N/m) on a padded board (20000 N/m), damping 1000 N s/m, F/T 20 IU/N\n"
    "with bias and seeded noise. Flattening: where a contact sample presses with >= 550 Pa (5 N over\n"
    "the whole plate), the garment cells under its tile keep exp(-dt / 0.3 s) of their height above\n"
    "the flat cloth per control period.\n"
    "Ironing setup: the path is split into pieces of at most --max-piece-length; before each piece\n"
    "the robot base moves (exactly known) so that the piece's centroid is at --reach-centre in the\n"
    "robot frame with its long axis along robot y and the board top --board-below-waist below the\n"
    "waist (TEO's arm, iron kept vertical, reaches a 0.3 x 0.45 m patch; the scan is made from the\n"
    "synthetic scene's own robot pose). A perceived board tilted more than --max-board-tilt from\n"
    "robot z is refused. --scan runs the same loop on a stored scan: one look, a flat board, no rescan.\n"
    "Outputs: OUTDIR/run.json, OUTDIR/arm_log.jsonl (one JSON object per control step, see\n"
    "src/control/arm_log.h); --trials N: OUTDIR/trial_K/..., OUTDIR/table2.md, table2.csv, fig5.csv.\n"
    "--arm recorded:LOG replays a log: exit 1 at the first command that differs.\n"
    "Exit: 0 done, 1 error, refused board or replay mismatch, 2 usage, 4 (--scan) no board plane or\n"
    "no garment.";

// Creates OUTDIR (and parents). @throws FileError naming it when that fails.
void MakeOutputDir(const std::string& outdir) {
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec || !fs::is_directory(outdir)) {
    throw FileError(outdir, "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  }
}

// One loop's outputs: OUTDIR/run.json, OUTDIR/arm_log.jsonl. @throws FileError.
json WriteLoop(const std::string& outdir, const closed_loop::ClosedLoopResult& result,
               const closed_loop::ClosedLoopOptions& cfg) {
  MakeOutputDir(outdir);
  control::WriteArmLog((fs::path(outdir) / "arm_log.jsonl").string(), result.log);
  json run = closed_loop::ToJson(result, cfg);
  eval::WriteTextFile((fs::path(outdir) / "run.json").string(), run.dump(2) + "\n");
  return run;
}

void PrintSteadyForce(const json& f, const char* prefix) {
  if (f.is_null()) return;
  std::printf("%ssteady |f_z - f_dz| mean %.2f IU, rms %.2f IU, max %.2f IU", prefix, f["mean_abs_iu"].get<double>(),
              f["rms_iu"].get<double>(), f["max_abs_iu"].get<double>());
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

}  // namespace

int RunIron(int argc, char** argv) {
  CLI::App app{kHelp, "ironkit iron"};
  std::string detector = kCommandLineDefaultDetector, perception_config, perception_preset;
  std::vector<std::string> perception_set;
  std::string arm = "mock", outdir, scan_path, strategy = "velocity", robot, up, preset = "paper10";
  std::uint64_t scene_seed = 1;
  int index = 5, trials = 0;
  double tolerance = control::kReplayTolerance;
  closed_loop::ClosedLoopOptions cfg;
  std::vector<double> reach{cfg.reach_centre.x(), cfg.reach_centre.y()};
  std::vector<double> calibration_noise{1000.0 * cfg.calibration.translation_m, cfg.calibration.rotation_deg};
  bool quiet = false, progress = false;
  app.add_option("--arm", arm, "mock, or recorded:LOG to replay a log (default mock)");
  app.add_option("--scene", scene_seed, "synthetic scene seed (default 1)");
  CLI::Option* preset_opt = app.add_option("--preset", preset, "synthetic scene preset (default paper10)");
  CLI::Option* index_opt = app.add_option(
      "--index", index, "scene index within the preset (default 5: a 2-wrinkle paper10 scene); with --trials "
      "the first of the trials' scenes")->check(CLI::Range(0, 1000000));
  app.add_option("--scan", scan_path, "iron the path of this scan once (flat board mock, no rescan)");
  app.add_option("--up", up, std::string("with --scan: ") + kUpOptionHelp);
  app.add_option("--robot-from-scan", robot, "with --scan: 4x4 robot_from_scan (JSON array or 16 numbers)");
  app.add_option("--max-iterations", cfg.max_iterations, "ironing passes at most (default 3)")
      ->check(CLI::PositiveNumber);
  app.add_option("--trials", trials,
                 "Table II: N trials on scenes --index, --index + 1, ... of --preset (default the paper10 "
                 "2-wrinkle scenes 5..9)")
      ->check(CLI::Range(1, 100));
  app.add_option("--strategy", strategy, "velocity (default) or position");
  app.add_option("--tolerance", tolerance, "replay: command tolerance, rad or rad/s (default 1e-9)")
      ->check(FiniteRange(0.0, 1e9));
  app.add_option("--reach-centre", reach, "robot-frame x y (m) where a piece's centroid is put (default 0.2 -0.38)")
      ->expected(2)
      ->check(FiniteRange(-100.0, 100.0));
  app.add_option("--max-piece-length", cfg.max_piece_length, "m of path ironed per base placement (default 0.3)")
      ->check(FiniteRange(1e-3, 100.0));
  app.add_option("--board-below-waist", cfg.board_below_waist, "m, board top below the waist while ironing (default 0.18)");
  app.add_option("--calibration-noise", calibration_noise,
                 "synthetic scenes: error of the robot's camera calibration robot_from_scan, MM,DEG "
                 "(a fixed rigid error per trial; default 2,0.5; 0,0 = the simulator's truth)")
      ->expected(2)
      ->delimiter(',')
      ->check(FiniteRange(0.0, 100.0));
  app.add_option("--max-board-tilt", cfg.max_board_tilt_deg,
                 "deg, refuse a perceived board whose normal is further than this from robot +z (default 3)");
  app.add_option("--detector", detector, "wrinkle detector of the perception (default height; wild = the paper's)");
  CLI::Option* detector_opt = app.get_option("--detector");
  app.add_option("--perception-preset", perception_preset,
                 "paper: the perception is exactly the paper's pipeline with its parameters (WiLD, every "
                 "README deviation at its paper value; --perception-config and --set still apply on top)");
  app.add_option("--perception-config", perception_config, "JSON perception options (as ironkit perceive --print-options)");
  app.add_option("--set", perception_set, "override one perception option, e.g. --set region.lower_threshold=0.3");
  app.add_option("-o,--output", outdir, "output directory");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress); rc >= 0) return rc;
  cfg.reach_centre = Eigen::Vector2d(reach[0], reach[1]);
  cfg.calibration.translation_m = calibration_noise[0] / 1000.0;
  cfg.calibration.rotation_deg = calibration_noise[1];
  cfg.seed = scene_seed;
  if (!ApplyPerceptionPreset("iron", "--perception-preset", perception_preset, detector_opt->count() > 0, &detector,
                             &perception_set))
    return 2;

  if (arm.rfind("recorded:", 0) == 0) return Replay(arm.substr(9), tolerance);
  if (arm != "mock") {
    std::fprintf(stderr, "ironkit iron: --arm must be mock or recorded:LOG (got '%s')\n", arm.c_str());
    return 2;
  }
  if (outdir.empty()) {
    std::fprintf(stderr, "ironkit iron: -o OUTDIR is required with --arm mock\n");
    return 2;
  }
  if (!scan_path.empty() && (trials > 0 || preset_opt->count() > 0 || index_opt->count() > 0)) {
    std::fprintf(stderr, "ironkit iron: --scan irons a stored scan: --trials, --preset and --index do not apply\n");
    return 2;
  }
  cfg.controller.strategy = control::StrategyFromString(strategy);
  cfg.Check();
  MakeOutputDir(outdir);  // before any work: an unwritable OUTDIR is an error at once

  if (!scan_path.empty()) {
    // One pass on a stored scan: the mock's board is the perceived plane, without a garment.
    Scan scan = ReadScan(scan_path);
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
    closed_loop::StoredScanIroningScene scene(std::move(scan), po, scan_path);
    const closed_loop::ClosedLoopResult r = closed_loop::RunClosedLoop(scene, cfg, "scan");
    WriteLoop(outdir, r, cfg);
    const closed_loop::Observation& obs = r.looks.front().observation;
    if (r.perception_converged) {
      std::printf("%s: no wrinkles, nothing to iron (wrinkleness 0)\n", scan_path.c_str());
      return 0;
    }
    if (r.passes == 0) {
      std::fprintf(stderr, "ironkit iron: error: %s: %s (%s)\n", scan_path.c_str(),
                   r.abort_reason == "board_not_level" ? "board not level" : "no ironing path",
                   r.abort_detail.empty() ? obs.status.c_str() : r.abort_detail.c_str());
      return obs.NothingToIron() ? kExitNothingToIron : 1;
    }
    const control::IroningResult& pass = r.looks.front().pieces.back().result;
    if (!quiet) {
      std::printf("%s: %zu piece(s): %s\n", scan_path.c_str(), r.looks.front().pieces.size(),
                  pass.BriefReport().c_str());
    }
    return 0;
  }

  // Synthetic scenes: one (default), or --trials N for Table II.
  const PerceptionOptions perception = LoadPerceptionOptions(detector, perception_config, perception_set, "", "", 0);
  auto run_scene = [&](int scene_index, const std::string& dir, const std::string& label) {
    synth::SceneOptions so;
    so.preset = preset;
    so.seed = scene_seed;
    so.index = scene_index;
    closed_loop::SyntheticIroningScene scene(synth::MakeScene(so), perception, scene_seed, cfg.calibration);
    closed_loop::ClosedLoopResult r = closed_loop::RunClosedLoop(scene, cfg, label);
    WriteLoop(dir, r, cfg);
    return r;
  };
  if (trials == 0) {
    const closed_loop::ClosedLoopResult r = run_scene(index, outdir, "scene");
    if (!quiet) {
      std::printf("%s", r.BriefReport().c_str());
      PrintSteadyForce(closed_loop::ForceSummary(r.Passes(), true, cfg.controller), ", ");
      std::printf("\n");
    }
    return 0;
  }

  // Table II: trials on scenes index .. index + trials - 1 (default: the paper10 2-wrinkle scenes).
  MakeOutputDir(outdir);
  std::vector<closed_loop::ClosedLoopResult> results;
  json summary_trials = json::array();
  for (int t = 0; t < trials; ++t) {
    const std::string dir = (fs::path(outdir) / ("trial_" + std::to_string(t + 1))).string();
    results.push_back(run_scene(index + t, dir, "trial " + std::to_string(t + 1)));
    summary_trials.push_back(closed_loop::ToJson(results.back(), cfg));
  }
  const closed_loop::Table2 table = closed_loop::MakeTable2(results);
  eval::WriteTextFile((fs::path(outdir) / "table2.md").string(), table.markdown);
  eval::WriteTextFile((fs::path(outdir) / "table2.csv").string(), table.csv);
  eval::WriteTextFile((fs::path(outdir) / "fig5.csv").string(), table.fig5_csv);
  std::vector<control::IroningResult> all;
  int converged = 0, believed = 0;
  for (const closed_loop::ClosedLoopResult& r : results) {
    const auto passes = r.Passes();
    all.insert(all.end(), passes.begin(), passes.end());
    converged += r.converged.value_or(false) ? 1 : 0;
    believed += r.perception_converged ? 1 : 0;
  }
  const json summary = {{"trials", summary_trials},
                        {"converged_trials", converged},
                        {"perception_converged_trials", believed},
                        {"all_converged", converged == trials},
                        {"summary", table.summary},
                        {"force_tracking_error", closed_loop::ForceSummary(all, false, cfg.controller)},
                        {"force_tracking_error_steady", closed_loop::ForceSummary(all, true, cfg.controller)}};
  eval::WriteTextFile((fs::path(outdir) / "run.json").string(), summary.dump(2) + "\n");
  if (!quiet) {
    std::printf("%s\n", table.markdown.c_str());
    PrintSteadyForce(summary["force_tracking_error_steady"], "force tracking (all passes): ");
    std::printf(" (f_dz = -200 IU)\n");
  }
  return 0;
}

}  // namespace ironkit::cli
