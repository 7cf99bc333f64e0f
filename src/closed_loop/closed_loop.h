// The closed-loop ironing experiment (paper II-B and Table II): look at the scene (scan +
// perception), iron the perceived path against the mock arm, look again, until perception
// sees no wrinkle or max_iterations passes were made.
//
// One ironing pass: the path (robot frame, as perceived from where the robot scanned) is split
// into pieces of at most max_piece_length of horizontal arc length (TEO's arm, iron kept
// vertical, reaches a ~0.3 x 0.45 m patch); before each piece the robot base moves (exactly
// known) so that the piece's centroid is at reach_centre in the robot frame, its long axis
// along robot y and the board top board_below_waist below the waist; then the controller runs
// against the mock arm pressing on the scene's surface. A perceived board whose normal is
// more than max_board_tilt_deg from robot +z is refused (the force law of the paper assumes a
// horizontal board): the loop stops with abort_reason "board_not_level".
//
// Convergence has two meanings, both reported:
//   converged             ground truth: the scene's true visible wrinkles are 0 when the loop
//                         ends (unknown, nullopt, for a scene without ground truth: a scan);
//   perception_converged  the robot's belief: perception saw wrinkleness 0 (why the loop stopped).
// A loop can believe it converged while a wrinkle remains (false convergence), or stop at
// max_iterations with the scene already flat.
//
// The experiment sits above control (the controller, the arm, the mock), perception and synth
// (issue 24 item 4: control itself depends on core and KDL only); namespace closed_loop.
//
// Scenes plug in through IroningScene: the synthetic scene (closed_loop_scenes.h:
// SyntheticIroningScene, scanned with the simulated KinectFusion and perceived) and a stored
// scan (StoredScanIroningScene: one look, a flat board, no rescan) run the same loop.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "control/arm_log.h"
#include "control/controller.h"
#include "control/mock_arm.h"
#include "control/teo_arm.h"

namespace ironkit::closed_loop {

// The robot's calibration of its camera, robot_from_scan, is never exact (issue 23 item 8):
// the synthetic scene gives perception only the scan (up and board estimated from it) and a
// robot_from_scan off the simulator's truth by a rigid error of exactly these magnitudes, in a
// direction drawn once per trial from the loop's seed (the same error at every look, as a
// calibration is). Recorded in run.json ("calibration") and stated under Table II.
struct CalibrationNoise {
  double translation_m = 0.002;  // m, |error translation|
  double rotation_deg = 0.5;     // deg, error rotation angle
  void Check() const;            // @throws Error: negative, translation > 0.1 m or rotation > 10 deg
  std::string Text() const;      // "2 mm / 0.5 deg"
};

// The error transform (robot frame) of a calibration noise for a seed: translation of length
// translation_m along a random unit vector, rotation of rotation_deg about a random unit axis.
Eigen::Isometry3d CalibrationError(const CalibrationNoise& noise, std::uint64_t seed);

struct ClosedLoopOptions {
  control::ControllerOptions controller;
  CalibrationNoise calibration;  // of robot_from_scan, given to the synthetic scene's perception
  control::ArmModelOptions arm_model;
  control::MockArmOptions mock;  // robot_from_board and seed are set per piece
  int max_iterations = 3;                      // ironing passes at most
  Eigen::Vector2d reach_centre{0.2, -0.38};   // m, robot frame, where a piece's centroid is put
  double board_below_waist = 0.18;            // m, board top below the waist while ironing
  double max_piece_length = 0.3;              // m of path (horizontal arc length) per base placement
  // deg; a perceived board normal further than this from robot +z is refused. The paper's law
  // (x, y along the board, z along its normal) assumes a horizontal board.
  double max_board_tilt_deg = 3.0;
  std::uint64_t seed = 1;  // scanner seed = seed * 1000 + look, mock seed = seed * 1000 + 500 + ...
  void Check() const;  // @throws Error naming the field, value and bound
};

// Pieces of at most max_length (m) of horizontal arc length, in path order; consecutive pieces
// share their end point (the next piece starts where the last one ended). A segment longer than
// max_length on its own forms a piece of its two end points. Empty path: no piece.
// @throws Error when max_length <= 0.
std::vector<std::vector<Eigen::Vector3d>> SplitPath(const std::vector<Eigen::Vector3d>& path_robot,
                                                    double max_length);

// The base move for one piece: robot_iron_from_robot_scan, a rotation about z and a translation
// that put the piece's centroid at reach_centre, its principal axis along robot y and the board
// top (at robot-frame height board_z before the move) at -board_below_waist.
// @throws Error for an empty piece.
Eigen::Isometry3d BaseMove(const std::vector<Eigen::Vector3d>& piece_robot, double board_z,
                           const ClosedLoopOptions& options);

// Angle (deg) between the board's +z axis and robot +z.
double BoardTiltDeg(const Eigen::Isometry3d& robot_from_board);

// What one look at the scene gives the loop.
struct Observation {
  std::string status = "ok";  // perception status: "ok", "no_wrinkles", "no_plane", "no_garment"
  std::string brief;          // one line for progress output
  double wrinkleness = 0.0;   // perception's (0 when no_wrinkles)
  std::vector<Eigen::Vector3d> path_robot;  // m, robot frame at the look's base pose
  Eigen::Isometry3d robot_from_board = Eigen::Isometry3d::Identity();  // the perceived board
  // Ground truth at the look (set by the loop from IroningScene::TrueVisibleWrinkles); -1 = none.
  int true_visible_wrinkles = -1;
  nlohmann::json extra = nlohmann::json::object();  // recorded in the iteration's entry
  bool NothingToIron() const { return status == "no_plane" || status == "no_garment"; }
};

class IroningScene {
 public:
  virtual ~IroningScene() = default;
  // Scans and perceives the scene in its current state (look = 0, 1, ...), from the robot's
  // scanning pose (the frame of Observation::path_robot).
  virtual Observation Observe(int look) = 0;
  // What the iron presses on, board frame; flattened by the mock as it presses.
  virtual control::ContactSurface* Surface() = 0;
  // The true board pose in the robot's scanning frame (where the mock puts the board).
  virtual Eigen::Isometry3d RobotFromBoard() const = 0;
  // false: one look only (a stored scan): the loop irons once and stops, convergence unknown.
  virtual bool CanRescan() const { return true; }
  // Ground truth of the current state: visible wrinkles, -1 when the scene has none.
  virtual int TrueVisibleWrinkles() const { return -1; }
  // What the scene is, for run.json.
  virtual nlohmann::json Describe() const { return nlohmann::json::object(); }
};

struct PieceRecord {
  control::IroningResult result;
  int waypoints = 0;
  Eigen::Isometry3d base_move = Eigen::Isometry3d::Identity();  // robot_iron_from_robot_scan
};

struct LookRecord {
  int look = 0;  // 0 = before any ironing; look k follows pass k
  Observation observation;
  std::vector<PieceRecord> pieces;  // the pass after this look (empty when none was made)
  double sim_time = 0.0;            // s of arm clock of that pass
  double compute_time = 0.0;        // s of wall time of the look and the pass
};

struct ClosedLoopResult {
  std::vector<LookRecord> looks;
  int passes = 0;                     // ironing passes made (Table II "iterations")
  std::optional<bool> converged;      // ground truth at the end (see the file comment)
  int final_true_visible_wrinkles = -1;  // at the end of the loop; -1 = no ground truth
  bool perception_converged = false;  // perception saw wrinkleness 0
  std::string abort_reason;           // "" when none; perception_no_plane, board_not_level, ...
  std::string abort_detail;
  nlohmann::json scene = nlohmann::json::object();  // IroningScene::Describe()
  control::ArmLog log;                // every piece's control steps, for replay
  std::vector<control::IroningResult> Passes() const;  // every piece's result, in order
  std::string BriefReport() const;
};

// Runs the loop. label prefixes the progress lines. @throws Error on invalid options.
ClosedLoopResult RunClosedLoop(IroningScene& scene, const ClosedLoopOptions& options,
                               const std::string& label = "loop");

// Statistics of f_z - f_dz over the follow phases of `passes` (steady: after settle_time);
// null when there is no sample. mean_abs_relative is the mean absolute error over the
// configured contact threshold's force |contact_threshold.z| (ControllerOptions).
nlohmann::json ForceSummary(const std::vector<control::IroningResult>& passes, bool steady,
                            const control::ControllerOptions& controller);
// run.json of one loop.
nlohmann::json ToJson(const ClosedLoopResult& result, const ClosedLoopOptions& options);

// Table II over trials: ground-truth convergence as the headline row, perception's belief
// beside it, passes, wrinkleness and true wrinkles per look, times, force error, aborts.
struct Table2 {
  std::string markdown;  // table2.md
  std::string csv;       // table2.csv (row, #1, #2, ...)
  std::string fig5_csv;  // trial, look, wrinkleness, true_visible_wrinkles
  std::string summary;   // one line: how many converged (truth / perception), false convergences
};
Table2 MakeTable2(const std::vector<ClosedLoopResult>& trials);

}  // namespace ironkit::closed_loop
