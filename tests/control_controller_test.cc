// The ironing controller against the mock arm on a flat board: contact detection, force
// tracking, waypoint switching, safety aborts.
#include <gtest/gtest.h>

#include <cmath>

#include "control/controller.h"
#include "control/mock_arm.h"
#include "core/check.h"

namespace ironkit::control {
namespace {

constexpr double kBoardZ = -0.18;  // robot-frame height of the board top in these tests
constexpr double kCloth = 0.002;   // flat cloth layer

// The board in front of the robot: x in [0.1, 0.3], y in [-0.55, -0.25] (robot frame), so the
// iron hanging at rest (tcp at x = 0, plate to x = 0.065) is clear of it.
FlatBoard Board() { return FlatBoard(0.1, 0.15, kCloth); }

MockArmOptions Mock(double noise = 2.0) {
  MockArmOptions o;
  o.robot_from_board.translation() << 0.2, -0.4, kBoardZ;
  o.force_noise = noise;
  o.torque_noise = noise / 4;
  return o;
}

// Straight path from (x0, y0) to (x1, y1) in the robot frame, 5 mm spacing, on the cloth.
std::vector<Eigen::Vector3d> Line(double x0, double y0, double x1, double y1) {
  std::vector<Eigen::Vector3d> path;
  const int n = std::max(1, static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 0.005));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    path.emplace_back(x0 + t * (x1 - x0), y0 + t * (y1 - y0), kBoardZ + kCloth);
  }
  return path;
}

struct IronRun {
  IroningResult result;
  std::vector<StepRecord> records;
  std::vector<double> true_fz;  // noise-free contact f_z (IU) at each step's reading
  std::vector<double> tcp_z;
};

IronRun Iron(const std::vector<Eigen::Vector3d>& path, const ControllerOptions& co,
         const MockArmOptions& mo, ContactSurface* surface) {
  const ArmModel model;
  MockArm arm(model, surface, mo);
  IroningController controller(model, path, co, arm.ControlPeriod());
  IronRun run;
  int step = 0;
  while (!controller.done() && step < 100000) {
    const ArmReading reading = arm.Read();
    run.true_fz.push_back(arm.TrueContactWrench()(2));
    run.tcp_z.push_back(arm.contact().tcp_board.z());
    const ArmCommand command = controller.Step(reading);
    run.records.push_back({step++, controller.phase(), reading, command});
    arm.Send(command);
  }
  run.result = controller.result();
  return run;
}

class ControllerBothStrategies : public ::testing::TestWithParam<Strategy> {};

TEST(ControllerOptions, DefaultsAreValid) { EXPECT_NO_THROW(ControllerOptions().Check()); }

TEST(ControllerOptions, InvalidNamesField) {
  ControllerOptions o;
  o.contact_threshold(2) = 50;
  try {
    o.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("contact_threshold f_dz"), std::string::npos) << e.what();
  }
  o = ControllerOptions();
  o.approach_deg.push_back((JointVector() << 0, 30, 0, 0, 0, 0).finished());  // 30 > 22.4
  EXPECT_THROW(IroningController(ArmModel(), Line(0.1, -0.3, 0.2, -0.4), o, 0.02), Error);
}

TEST_P(ControllerBothStrategies, CompletesAFlatBoardPathWithSteadyForce) {
  FlatBoard board = Board();
  ControllerOptions co;
  co.strategy = GetParam();
  const auto path = Line(0.2, -0.3, 0.26, -0.48);
  const IronRun run = Iron(path, co, Mock(), &board);
  const IroningResult& r = run.result;
  ASSERT_TRUE(r.completed) << r.BriefReport();
  EXPECT_EQ(r.abort_reason, AbortReason::kNone);
  ASSERT_EQ(r.visited.size(), path.size());
  // Steady state: the TRUE contact force (mock ground truth, no noise) within 10 % of f_dz.
  const double f_dz = co.contact_threshold(2);
  int samples = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < run.records.size(); ++k) {
    const double t = run.records[k].reading.time;
    if (run.records[k].phase != Phase::kFollow || t < r.contact_time + co.settle_time) continue;
    worst = std::max(worst, std::abs(run.true_fz[k] - f_dz));
    ++samples;
  }
  EXPECT_GT(samples, 200);
  EXPECT_LT(worst, 0.1 * std::abs(f_dz)) << "worst |f_z - f_dz| = " << worst << " IU";
  EXPECT_LT(r.force_steady.mean_abs, 0.1 * std::abs(f_dz));
  // The iron ends lifted above the board.
  EXPECT_GT(run.tcp_z.back(), kCloth + 0.5 * co.ascent_distance);
}

TEST_P(ControllerBothStrategies, ContactDetectedWithinOneStepOfTheThreshold) {
  FlatBoard board = Board();
  ControllerOptions co;
  co.strategy = GetParam();
  const IronRun run = Iron(Line(0.2, -0.36, 0.24, -0.4), co, Mock(), &board);
  ASSERT_GE(run.result.contact_step, 0) << run.result.BriefReport();
  int first_passed = -1;
  for (std::size_t k = 0; k < run.true_fz.size(); ++k) {
    if (run.true_fz[k] <= co.contact_threshold(2)) {
      first_passed = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(first_passed, 0);
  EXPECT_LE(std::abs(run.result.contact_step - first_passed), 1)
      << "detected at step " << run.result.contact_step << ", true force passed at step "
      << first_passed;
}

TEST_P(ControllerBothStrategies, DoublingBackPathVisitsEveryWaypointInOrder) {
  FlatBoard board = Board();
  ControllerOptions co;
  co.strategy = GetParam();
  // Out and back along the same line, then a sharp zigzag, with a repeated point: a rule that
  // only compares signed errors (the authors' bug) skips the waypoints behind the tool.
  std::vector<Eigen::Vector3d> path = Line(0.2, -0.38, 0.28, -0.38);
  const auto back = Line(0.28, -0.38, 0.2, -0.38);
  path.insert(path.end(), back.begin() + 1, back.end());
  path.push_back(path.back());
  for (int i = 1; i <= 4; ++i)
    path.emplace_back(0.2 + 0.02 * i, -0.38 - 0.03 * (i % 2), kBoardZ + kCloth);
  const IronRun run = Iron(path, co, Mock(), &board);
  ASSERT_TRUE(run.result.completed) << run.result.BriefReport();
  std::vector<int> expected(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) expected[i] = static_cast<int>(i);
  EXPECT_EQ(run.result.visited, expected);
  for (std::size_t i = 1; i < run.result.visit_times.size(); ++i)
    EXPECT_GT(run.result.visit_times[i], run.result.visit_times[i - 1]);
}

INSTANTIATE_TEST_SUITE_P(Strategies, ControllerBothStrategies,
                         ::testing::Values(Strategy::kPosition, Strategy::kVelocity),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// K_f is per second: the same force law at the mock's 50 Hz and at the authors' 10 Hz gives the
// same force response (true contact f_z after contact, noise-free). A 6 mm cloth keeps the
// press in the cloth (3000 N/m holds 18 N before the board cover is reached), where the 10 Hz
// loop is stable with the default gain (see ControllerOptions::force_gain). Compared from 0.6 s
// after contact: before that the responses differ by the contact detection itself (the 10 Hz
// descent passes f_d one 1 mm step deeper). With the gain per step (before), the 10 Hz loop was
// 5 x slower: 50 IU apart at 0.8 s.
TEST(ControllerForceLaw, GainPerSecondGivesTheSameResponseAt50And10Hz) {
  constexpr double kThick = 0.006;
  FlatBoard board(0.1, 0.15, kThick);
  ControllerOptions co;
  std::vector<Eigen::Vector3d> path = Line(0.2, -0.3, 0.26, -0.48);
  for (auto& p : path) p.z() = kBoardZ + kThick;
  const double f_dz = co.contact_threshold(2);
  std::vector<std::vector<double>> response;  // true f_z at the sample times, per rate
  const std::vector<double> after = {0.6, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0};
  for (double period : {0.02, 0.1}) {
    MockArmOptions mo = Mock(0.0);
    mo.control_period = period;
    const IronRun run = Iron(path, co, mo, &board);
    ASSERT_TRUE(run.result.completed) << period << " s: " << run.result.BriefReport();
    std::vector<double> f;
    for (double tau : after) {
      double value = std::nan("");
      for (std::size_t k = 0; k < run.records.size(); ++k)
        if (run.records[k].reading.time <= run.result.contact_time + tau + 1e-9) value = run.true_fz[k];
      f.push_back(value);
    }
    response.push_back(f);
  }
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_NEAR(response[0][i], response[1][i], 0.1 * std::abs(f_dz))
        << "t_contact + " << after[i] << " s: 50 Hz " << response[0][i] << " IU, 10 Hz " << response[1][i] << " IU";
  }
  EXPECT_NEAR(response[0].back(), f_dz, 0.05 * std::abs(f_dz));
  EXPECT_NEAR(response[1].back(), f_dz, 0.05 * std::abs(f_dz));
}

// Time of contact in a nominal run, to place injected faults in the follow phase.
double NominalContactTime(const std::vector<Eigen::Vector3d>& path, const ControllerOptions& co) {
  FlatBoard board = Board();
  return Iron(path, co, Mock(), &board).result.contact_time;
}

void ExpectAbortAndLift(const IronRun& run, AbortReason reason, double lift) {
  EXPECT_EQ(run.result.abort_reason, reason) << run.result.BriefReport();
  EXPECT_FALSE(run.result.completed);
  EXPECT_FALSE(run.result.abort_detail.empty());
  EXPECT_EQ(run.records.back().phase, Phase::kDone);
  if (lift > 0) EXPECT_GT(run.tcp_z.back(), kCloth + lift) << run.result.BriefReport();
}

TEST(ControllerAbort, ForceAboveTheLimit) {
  FlatBoard board = Board();
  ControllerOptions co;
  const auto path = Line(0.2, -0.3, 0.26, -0.48);
  MockArmOptions mo = Mock();
  mo.fault_force_spike_from = NominalContactTime(path, co) + 1.0;
  mo.fault_force_spike = 1000.0;  // IU, a sudden 50 N
  ExpectAbortAndLift(Iron(path, co, mo, &board), AbortReason::kForceLimit,
                     0.5 * co.ascent_distance);
}

TEST(ControllerAbort, SensorReadingsMissing) {
  FlatBoard board = Board();
  ControllerOptions co;
  const auto path = Line(0.2, -0.3, 0.26, -0.48);
  MockArmOptions mo = Mock();
  mo.fault_missing_wrench_from = NominalContactTime(path, co) + 1.0;
  mo.fault_missing_wrench_for = 0.5;
  const IronRun run = Iron(path, co, mo, &board);
  ExpectAbortAndLift(run, AbortReason::kSensorTimeout, 0.5 * co.ascent_distance);
  // Aborted after the timeout (0.1 s = 5 periods), not before.
  double abort_t = -1;
  for (const auto& [phase, t] : run.result.phase_start)
    if (phase == "ascent") abort_t = t;
  EXPECT_NEAR(abort_t - mo.fault_missing_wrench_from, co.sensor_timeout, 0.03);
}

TEST(ControllerAbort, MissingReadingsShorterThanTheTimeoutAreTolerated) {
  FlatBoard board = Board();
  ControllerOptions co;
  const auto path = Line(0.2, -0.32, 0.24, -0.38);
  MockArmOptions mo = Mock();
  mo.fault_missing_wrench_from = NominalContactTime(path, co) + 1.0;
  mo.fault_missing_wrench_for = 0.06;
  const IronRun run = Iron(path, co, mo, &board);
  EXPECT_TRUE(run.result.completed) << run.result.BriefReport();
}

TEST(ControllerAbort, IkFailureForAnUnreachablePath) {
  ControllerOptions co;
  const IronRun run = Iron(Line(1.2, -0.3, 1.3, -0.3), co, Mock(), nullptr);
  ExpectAbortAndLift(run, AbortReason::kIkFailure, 0.0);
  EXPECT_LT(run.result.contact_step, 0);
}

TEST(ControllerAbort, IkFailureWhenThePathLeavesTheWorkspace) {
  FlatBoard board(0.5, 0.15, kCloth);  // x in [0.1, 1.1]
  MockArmOptions mo = Mock();
  mo.robot_from_board.translation().x() = 0.6;
  ControllerOptions co;
  co.strategy = Strategy::kPosition;
  const IronRun run = Iron(Line(0.2, -0.4, 0.8, -0.4), co, mo, &board);  // runs out of reach
  EXPECT_TRUE(run.result.abort_reason == AbortReason::kIkFailure ||
              run.result.abort_reason == AbortReason::kJointLimit)
      << run.result.BriefReport();
  ExpectAbortAndLift(run, run.result.abort_reason, 0.0);
  EXPECT_GE(run.result.contact_step, 0);
}

TEST(ControllerAbort, JointLimit) {
  FlatBoard board(0.1, 0.6, kCloth);  // y in [-1.0, 0.2]
  ControllerOptions co;
  co.strategy = Strategy::kVelocity;
  // Toward the body (y -> 0): the shoulder's axial joint runs into its stop first.
  const IronRun run = Iron(Line(0.2, -0.4, 0.2, 0.1), co, Mock(), &board);
  ExpectAbortAndLift(run, AbortReason::kJointLimit, 0.0);
  EXPECT_NE(run.result.abort_detail.find("joint"), std::string::npos);
}

TEST(ControllerAbort, NoContactWithoutABoard) {
  ControllerOptions co;
  co.max_descent = 0.08;  // the approach ends 6 cm above the (missing) board
  const IronRun run = Iron(Line(0.2, -0.36, 0.24, -0.4), co, Mock(), nullptr);
  ExpectAbortAndLift(run, AbortReason::kNoContact, 0.0);
}

TEST(ControllerAbort, StalledWaypointEndsTheLoop) {
  FlatBoard board = Board();
  ControllerOptions co;
  co.tangential_speed = 0.001;    // 1 mm/s ...
  co.waypoint_time_factor = 1.0;  // ... with no slack
  co.waypoint_time_margin = 0.5;
  const IronRun run = Iron(Line(0.2, -0.4, 0.28, -0.4), co, Mock(), &board);
  // Waypoints are 5 mm apart: 5 s at 1 mm/s, budget 5.5 s; tracking lag must not loop forever.
  EXPECT_TRUE(run.result.completed || run.result.abort_reason == AbortReason::kStalled)
      << run.result.BriefReport();
}

TEST(ControllerAbort, EmptyPath) {
  FlatBoard board = Board();
  const IronRun run = Iron({}, ControllerOptions(), Mock(), &board);
  EXPECT_EQ(run.result.abort_reason, AbortReason::kEmptyPath);
  EXPECT_EQ(run.records.size(), 1u);
}

}  // namespace
}  // namespace ironkit::control
