// Issue 23 item 8: the closed loop on the scan only. The robot's calibration robot_from_scan
// carries a fixed rigid error of the configured size (default 2 mm / 0.5 deg), recorded in
// run.json and stated under Table II; the force error relative to the configured contact
// threshold, not to a literal 200 IU.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_loop/closed_loop.h"
#include "closed_loop/closed_loop_scenes.h"
#include "core/check.h"
#include "synth/scene.h"

namespace ironkit::closed_loop {
namespace {

using namespace control;  // the controller, arm and mock the loop runs

TEST(CalibrationNoise, TheErrorHasExactlyTheConfiguredSize) {
  const CalibrationNoise noise;  // defaults
  EXPECT_DOUBLE_EQ(noise.translation_m, 0.002);
  EXPECT_DOUBLE_EQ(noise.rotation_deg, 0.5);
  EXPECT_EQ(noise.Text(), "2 mm / 0.5 deg");
  for (std::uint64_t seed : {1u, 2u, 77u}) {
    const Eigen::Isometry3d e = CalibrationError(noise, seed);
    EXPECT_NEAR(e.translation().norm(), 0.002, 1e-12);
    EXPECT_NEAR(Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI, 0.5, 1e-9);
  }
  // Seeded: the same trial, the same calibration; another trial, another one.
  EXPECT_TRUE(CalibrationError(noise, 5).isApprox(CalibrationError(noise, 5)));
  EXPECT_FALSE(CalibrationError(noise, 5).isApprox(CalibrationError(noise, 6)));
  EXPECT_TRUE(CalibrationError({0.0, 0.0}, 3).isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_THROW(CalibrationError({-0.001, 0.5}, 1), Error);
  ClosedLoopOptions bad;
  bad.calibration.rotation_deg = 45;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(CalibrationNoise, TheSyntheticSceneRecordsItAndTableIIStatesIt) {
  synth::SceneOptions so;
  so.preset = "paper10";
  so.seed = 1;
  so.index = 5;
  const SyntheticIroningScene scene(synth::MakeScene(so), PerceptionOptions(), 1);
  const nlohmann::json d = scene.Describe();
  EXPECT_EQ(d.at("calibration_noise"), "2 mm / 0.5 deg");
  const auto& t = d.at("calibration_error").at("translation_m");
  EXPECT_NEAR(std::hypot(t[0].get<double>(), t[1].get<double>(), t[2].get<double>()), 0.002, 1e-12);
  EXPECT_NEAR(d.at("calibration_error").at("rotation_deg").get<double>(), 0.5, 1e-9);
  ClosedLoopResult r;
  r.scene = d;
  const Table2 table = MakeTable2({r});
  EXPECT_NE(table.markdown.find("calibration error of 2 mm / 0.5 deg"), std::string::npos) << table.markdown;
  EXPECT_NE(table.markdown.find("gets the scan only"), std::string::npos) << table.markdown;
  // run.json records the option.
  const nlohmann::json j = ToJson(r, ClosedLoopOptions());
  EXPECT_DOUBLE_EQ(j["options"]["calibration_noise"]["translation_m"].get<double>(), 0.002);
  EXPECT_DOUBLE_EQ(j["options"]["calibration_noise"]["rotation_deg"].get<double>(), 0.5);
}

TEST(ForceSummary, RelativeToTheConfiguredContactThreshold) {
  IroningResult pass;
  pass.force_steady.samples = 10;
  pass.force_steady.mean_abs = 30.0;
  pass.force.samples = 10;
  pass.force.mean_abs = 30.0;
  ClosedLoopResult r;
  r.looks.resize(1);
  r.looks[0].pieces.push_back({pass, 2, Eigen::Isometry3d::Identity()});
  ClosedLoopOptions cfg;
  cfg.controller.contact_threshold(2) = -100.0;
  const nlohmann::json j = ToJson(r, cfg);
  EXPECT_DOUBLE_EQ(j["force_tracking_error_steady"]["mean_abs_iu"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(j["force_tracking_error_steady"]["mean_abs_relative"].get<double>(), 0.3);
}

}  // namespace
}  // namespace ironkit::closed_loop
