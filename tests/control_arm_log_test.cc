// Arm log (JSONL): round trip, clean replay, and rejection of an altered reading at its step.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <fstream>
#include <string>

#include "control/arm_log.h"
#include "control/mock_arm.h"
#include "core/check.h"

namespace ironkit::control {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/ironkit_control_" + name;
}

ArmLogRun MockRun(Strategy strategy) {
  ArmLogRun run;
  run.controller.strategy = strategy;
  for (int i = 0; i <= 12; ++i) run.path_robot.emplace_back(0.2 + 0.005 * i, -0.36 - 0.004 * i, -0.178);
  const ArmModel model(run.arm_model);
  FlatBoard board(0.1, 0.15, 0.002);
  MockArmOptions mo;
  mo.robot_from_board.translation() << 0.22, -0.4, -0.18;
  MockArm arm(model, &board, mo);
  run.control_period = arm.ControlPeriod();
  const IroningResult r = RunIroning(arm, model, run.path_robot, run.controller, &run.steps);
  EXPECT_TRUE(r.completed) << r.BriefReport();
  return run;
}

int FirstFollowStep(const ArmLogRun& run, int after) {
  int seen = 0;
  for (const StepRecord& s : run.steps)
    if (s.phase == Phase::kFollow && seen++ >= after) return s.step;
  return -1;
}

class ArmLogBothStrategies : public ::testing::TestWithParam<Strategy> {};

TEST_P(ArmLogBothStrategies, WrittenLogReadsBackAndReplaysClean) {
  ArmLog log;
  log.runs.push_back(MockRun(GetParam()));
  const std::string path = TempPath(std::string("clean_") + ToString(GetParam()) + ".jsonl");
  WriteArmLog(path, log);
  const ArmLog back = ReadArmLog(path);
  ASSERT_EQ(back.runs.size(), 1u);
  const ArmLogRun& a = log.runs[0];
  const ArmLogRun& b = back.runs[0];
  ASSERT_EQ(a.steps.size(), b.steps.size());
  EXPECT_EQ(b.controller.strategy, GetParam());
  for (std::size_t k = 0; k < a.steps.size(); ++k) {  // doubles round-trip exactly
    ASSERT_EQ(a.steps[k].reading.q, b.steps[k].reading.q) << k;
    ASSERT_EQ(a.steps[k].reading.wrench, b.steps[k].reading.wrench) << k;
    ASSERT_EQ(a.steps[k].command.value, b.steps[k].command.value) << k;
  }
  const ReplayResult replay = ReplayIroning(b.steps, ArmModel(b.arm_model), b.path_robot,
                                            b.controller, b.control_period);
  EXPECT_TRUE(replay.ok) << replay.message;
  EXPECT_EQ(replay.steps, static_cast<int>(b.steps.size()));
  EXPECT_TRUE(replay.result.completed);
  std::remove(path.c_str());
}

TEST_P(ArmLogBothStrategies, AlteredReadingIsRejectedAtItsStep) {
  ArmLogRun run = MockRun(GetParam());
  const int k = FirstFollowStep(run, 40);
  ASSERT_GT(k, 0);
  run.steps[k].reading.wrench(2) += 30.0;  // 1.5 N more press than was measured
  const ReplayResult replay = ReplayIroning(run.steps, ArmModel(run.arm_model), run.path_robot,
                                            run.controller, run.control_period);
  EXPECT_FALSE(replay.ok);
  EXPECT_EQ(replay.mismatch_step, k) << replay.message;
  EXPECT_FALSE(replay.message.empty());
}

TEST_P(ArmLogBothStrategies, TruncatedLogIsRejected) {
  ArmLogRun run = MockRun(GetParam());
  run.steps.resize(run.steps.size() - 5);
  const ReplayResult replay = ReplayIroning(run.steps, ArmModel(run.arm_model), run.path_robot,
                                            run.controller, run.control_period);
  EXPECT_FALSE(replay.ok);
  EXPECT_EQ(replay.mismatch_step, static_cast<int>(run.steps.size()));
}

INSTANTIATE_TEST_SUITE_P(Strategies, ArmLogBothStrategies,
                         ::testing::Values(Strategy::kPosition, Strategy::kVelocity),
                         [](const auto& info) { return std::string(ToString(info.param)); });

int RunIronkit(const std::string& args) {
  const int rc = std::system((std::string(IRONKIT_BINARY) + " iron " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(ArmLogCli, RecordedArmReplaysCleanAndRejectsAnAlteredLog) {
  ArmLog log;
  log.runs.push_back(MockRun(Strategy::kVelocity));
  const std::string clean = TempPath("cli_clean.jsonl"), altered = TempPath("cli_altered.jsonl");
  WriteArmLog(clean, log);
  EXPECT_EQ(RunIronkit("--arm recorded:" + clean), 0);
  const int k = FirstFollowStep(log.runs[0], 10);
  log.runs[0].steps[k].reading.wrench(2) -= 25.0;
  WriteArmLog(altered, log);
  EXPECT_EQ(RunIronkit("--arm recorded:" + altered), 1);
  EXPECT_EQ(RunIronkit("--arm recorded:" + TempPath("missing.jsonl")), 1);
  EXPECT_EQ(RunIronkit("--arm robot -o " + TempPath("x")), 2);
  std::remove(clean.c_str());
  std::remove(altered.c_str());
}

TEST(ArmLog, OptionsRoundTripThroughJson) {
  ControllerOptions o;
  o.strategy = Strategy::kPosition;
  o.force_gain = 2.5e-5;
  o.contact_rule = ControllerOptions::ContactRule::kAll;
  o.approach_deg.pop_back();
  const ControllerOptions back = ControllerOptionsFromJson(ToJson(o));
  EXPECT_EQ(back.strategy, Strategy::kPosition);
  EXPECT_EQ(back.force_gain, 2.5e-5);
  EXPECT_EQ(back.contact_rule, ControllerOptions::ContactRule::kAll);
  EXPECT_EQ(back.approach_deg.size(), o.approach_deg.size());
  ArmModelOptions a;
  a.tcp_offset.z() = -0.27;
  EXPECT_EQ(ArmModelOptionsFromJson(ToJson(a)).tcp_offset.z(), -0.27);
}

TEST(ArmLog, MalformedLineNamesFileAndLine) {
  const std::string path = TempPath("bad.jsonl");
  ArmLog log;
  ArmLogRun run;
  run.path_robot.emplace_back(0.2, -0.35, -0.18);
  log.runs.push_back(run);
  {
    std::ofstream out(path);
    out << ArmLogRunHeader(run) << "\n";
    out << "{\"type\": \"step\", \"run\": 0, \"step\": 0, \"t\": 0, \"q\": [1, 2]}\n";
  }
  try {
    ReadArmLog(path);
    FAIL() << "expected a FileError";
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ":2:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'q'"), std::string::npos) << msg;
  }
  EXPECT_THROW(ReadArmLog(TempPath("does_not_exist.jsonl")), FileError);
  std::remove(path.c_str());
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << "\n";
}

// Expects ReadArmLog to fail with a message containing `what`.
void ExpectReadError(const std::string& path, const std::string& what) {
  try {
    ReadArmLog(path);
    FAIL() << "expected a FileError containing '" << what << "'";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(ArmLog, EndLineDetectsTruncationAndStepsMustBeWholeNumbers) {
  ArmLog log;
  for (int r = 0; r < 2; ++r) {
    ArmLogRun run;
    run.run = r;
    run.path_robot.emplace_back(0.2, -0.35, -0.18);
    for (int k = 0; k < 3; ++k) {
      StepRecord s;
      s.step = k;
      run.steps.push_back(s);
    }
    log.runs.push_back(run);
  }
  const std::string path = TempPath("footer.jsonl");
  WriteArmLog(path, log);
  const std::vector<std::string> lines = Lines(path);
  ASSERT_EQ(lines.size(), 2u * 4u + 1u);
  EXPECT_NE(lines.back().find("\"end\""), std::string::npos);
  EXPECT_EQ(ReadArmLog(path).runs.size(), 2u);

  // The whole last run removed (its run line and steps), end line kept.
  WriteLines(path, {lines[0], lines[1], lines[2], lines[3], lines.back()});
  ExpectReadError(path, "runs or steps removed");
  // Cut before the end line.
  WriteLines(path, std::vector<std::string>(lines.begin(), lines.end() - 1));
  ExpectReadError(path, "truncated: no end line");
  // A step number that is not a whole number.
  std::vector<std::string> edited = lines;
  edited[2].replace(edited[2].find("\"step\":1"), 8, "\"step\":1.5");
  WriteLines(path, edited);
  ExpectReadError(path, "not a whole number");
  // Version 1 logs (before the end line) are still read.
  std::vector<std::string> v1(lines.begin(), lines.end() - 1);
  for (std::string& l : v1) {
    const std::size_t at = l.find("\"version\":2");
    if (at != std::string::npos) l.replace(at, 11, "\"version\":1");
  }
  WriteLines(path, v1);
  EXPECT_EQ(ReadArmLog(path).runs.size(), 2u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ironkit::control
