// `ironkit iron` end to end: the stored-scan run goes through the closed-loop library (board
// tilt refusal, --max-piece-length), checked writes, one replay tolerance, --trials honours
// --preset/--index.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"

namespace {

namespace fs = std::filesystem;
using ironkit::testing::RunIronkit;
using ironkit::testing::RunResult;
using nlohmann::json;
using IronCli = ironkit::testing::TempDirTest;

const std::string kData = std::string(IRONKIT_SOURCE_DIR) + "/datasets/";

json ReadJson(const std::string& path) {
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  return json::parse(f, nullptr, false);
}

// robot_from_scan of a scan of datasets/paper10 (its dataset.json entry).
Eigen::Isometry3d RobotFromScan(const std::string& file) {
  const json d = ReadJson(kData + "paper10/dataset.json");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const json& s : d["scans"]) {
    if (s["file"] != file) continue;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t.matrix()(r, c) = s["robot_from_scan"][r][c].get<double>();
    return t;
  }
  ADD_FAILURE() << file << " not in paper10/dataset.json";
  return t;
}

void WriteTransform(const std::string& path, const Eigen::Isometry3d& t) {
  json m = json::array();
  for (int r = 0; r < 4; ++r) m.push_back({t.matrix()(r, 0), t.matrix()(r, 1), t.matrix()(r, 2), t.matrix()(r, 3)});
  std::ofstream(path) << m.dump();
}

TEST_F(IronCli, ScanRefusesABoardNotLevelWithRobotZ) {
  // The robot frame turned 10 deg about robot x: the perceived board normal is 10 deg from z.
  const Eigen::Isometry3d tilted =
      Eigen::Isometry3d(Eigen::AngleAxisd(10.0 * M_PI / 180, Eigen::Vector3d::UnitX())) *
      RobotFromScan("paper10_01.ply");
  WriteTransform(Path("tilted.json"), tilted);
  const std::string scan = kData + "paper10/paper10_01.ply";
  const RunResult r = RunIronkit("iron --arm mock --scan " + scan + " --robot-from-scan " + Path("tilted.json") +
                                 " -o " + Path("a"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("board not level"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max_board_tilt_deg = 3"), std::string::npos) << r.output;
  const json run = ReadJson(Path("a/run.json"));
  EXPECT_EQ(run["abort_reason"], "board_not_level");
  EXPECT_NEAR(run["per_look"][0]["board_tilt_deg"].get<double>(), 10.0, 1.0);
  EXPECT_EQ(run["iterations"], 0);
}

TEST_F(IronCli, ScanHonoursMaxPieceLengthAndReplaysAtTheLibraryTolerance) {
  const std::string scan = kData + "paper10/paper10_01.ply";
  RunResult r = RunIronkit("iron --arm mock --scan " + scan + " --max-piece-length 0.04 -o " + Path("short"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json pieces = ReadJson(Path("short/run.json"));
  const json& look = pieces["per_look"][0];
  const std::size_t n_short = look["pieces"].size();
  EXPECT_GE(n_short, 2u) << pieces.dump();  // the default 0.3 m irons this path in one piece
  // Consecutive pieces share one waypoint: nothing of the path is lost or repeated.
  std::size_t waypoints = 0;
  for (const json& p : look["pieces"]) waypoints += p["waypoints"].get<std::size_t>();
  EXPECT_EQ(waypoints, look["path_waypoints"].get<std::size_t>() + n_short - 1);
  EXPECT_TRUE(pieces["converged"].is_null());  // a stored scan has no ground truth
  EXPECT_EQ(pieces["options"]["max_piece_length"], 0.04);
  // One replay tolerance (the library's): the log replays with no mismatch.
  r = RunIronkit("iron --arm recorded:" + Path("short/arm_log.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string(n_short) + " runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no mismatch (tolerance 1e-09)"), std::string::npos) << r.output;
}

TEST_F(IronCli, UnwritableOutputIsAnErrorNamingIt) {
  std::ofstream(Path("file")) << "x";
  const std::string flat = kData + "tune/tune_00.ply";
  RunResult r = RunIronkit("iron --arm mock --scan " + flat + " -o " + Path("file/sub"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(Path("file/sub")), std::string::npos) << r.output;
  fs::create_directories(Path("out/run.json"));  // run.json cannot be written: a folder is there
  r = RunIronkit("iron --arm mock --scan " + flat + " -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("run.json: cannot open for writing"), std::string::npos) << r.output;
}

TEST_F(IronCli, TrialsHonourPresetAndIndexAndScanRefusesThem) {
  // tune scene 0 is flat: one look, nothing to iron, converged by both measures.
  RunResult r = RunIronkit("iron --arm mock --trials 1 --preset tune --index 0 -o " + Path("t"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json run = ReadJson(Path("t/run.json"));
  EXPECT_EQ(run["trials"][0]["scene"]["preset"], "tune");
  EXPECT_EQ(run["trials"][0]["scene"]["index"], 0);
  EXPECT_EQ(run["trials"][0]["converged"], true);
  EXPECT_EQ(run["converged_trials"], 1);
  std::ifstream md(Path("t/table2.md"));
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("Converged (scene: true visible wrinkles 0)"), std::string::npos) << table;
  r = RunIronkit("iron --arm mock --scan " + kData + "tune/tune_00.ply --trials 2 -o " + Path("s"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = RunIronkit("iron --arm mock --scan " + kData + "tune/tune_00.ply --index 3 -o " + Path("s"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
