// The scenes the closed loop (closed_loop.h) runs on:
// - SyntheticIroningScene: a synthetic scene (synth/scene.h), scanned with the simulated
//   KinectFusion from the scene's own robot pose and perceived at each look; the iron presses
//   the scene's garment height field, ground truth from its current state.
// - StoredScanIroningScene: a stored scan perceived once; the mock irons a flat board where the
//   plane was found (no garment to flatten, no rescan, no ground truth).
#pragma once

#include <memory>

#include "closed_loop/closed_loop.h"
#include "core/scan.h"
#include "perception/perception_options.h"
#include "synth/scene.h"

namespace ironkit::closed_loop {

// The synthetic scene's garment height field as the mock arm's contact surface.
class SceneSurface : public control::ContactSurface {
 public:
  explicit SceneSurface(synth::Scene* scene) : scene_(scene) {}
  bool Sample(double x, double y, double* cloth_height) const override;
  void Press(const Eigen::Vector2d& centre, double yaw, const Eigen::Vector2d& half, double keep) override;

 private:
  synth::Scene* scene_;
};

class SyntheticIroningScene : public IroningScene {
 public:
  // perception gets the scan only: the up axis is estimated (plane.estimate_up) and its
  // robot_from_scan is the simulator's with the calibration error CalibrationError(noise,
  // seed), the same at every look. seed: the scanner seed of look k is seed * 1000 + k.
  SyntheticIroningScene(synth::Scene scene, PerceptionOptions perception, std::uint64_t seed,
                        CalibrationNoise noise = CalibrationNoise());
  Observation Observe(int look) override;
  control::ContactSurface* Surface() override { return &surface_; }
  Eigen::Isometry3d RobotFromBoard() const override { return scene_.robot_from_board; }
  int TrueVisibleWrinkles() const override;
  nlohmann::json Describe() const override;
  const synth::Scene& scene() const { return scene_; }

 private:
  synth::Scene scene_;
  SceneSurface surface_{&scene_};
  PerceptionOptions perception_;
  std::uint64_t seed_;
  CalibrationNoise noise_;
  Eigen::Isometry3d calibration_error_;  // robot frame: believed = error * true
};

class StoredScanIroningScene : public IroningScene {
 public:
  // perception must carry robot_from_scan (the path is ironed in the robot frame).
  // @throws Error when it does not.
  StoredScanIroningScene(Scan scan, PerceptionOptions perception, std::string name);
  Observation Observe(int look) override;
  control::ContactSurface* Surface() override { return &board_; }
  Eigen::Isometry3d RobotFromBoard() const override { return robot_from_board_; }
  bool CanRescan() const override { return false; }
  nlohmann::json Describe() const override { return {{"scan", name_}}; }

 private:
  Scan scan_;
  PerceptionOptions perception_;
  std::string name_;
  control::FlatBoard board_{1.0, 1.0, 0.002};
  Eigen::Isometry3d robot_from_board_ = Eigen::Isometry3d::Identity();
};

}  // namespace ironkit::closed_loop
