#include "closed_loop/closed_loop_scenes.h"

#include <cmath>

#include "core/check.h"
#include "perception/pipeline.h"

namespace ironkit::closed_loop {

using nlohmann::json;

namespace {

// The loop's view of a perception result.
Observation FromPerception(const PerceptionResult& p, const Eigen::Isometry3d& robot_from_scan) {
  Observation o;
  o.status = ToString(p.status);
  o.brief = p.BriefReport();
  o.wrinkleness = p.status == PerceptionStatus::kNoWrinkles ? 0.0 : p.wrinkleness;
  if (p.status == PerceptionStatus::kOk) o.path_robot = p.path_robot;
  o.robot_from_board = robot_from_scan * p.grid.board_from_scan.inverse();
  return o;
}

}  // namespace

bool SceneSurface::Sample(double x, double y, double* cloth_height) const {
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

void SceneSurface::Press(const Eigen::Vector2d& centre, double yaw, const Eigen::Vector2d& half, double keep) {
  synth::PressFlat(&scene_->garment, centre, yaw, half, keep);
}

SyntheticIroningScene::SyntheticIroningScene(synth::Scene scene, PerceptionOptions perception, std::uint64_t seed,
                                             CalibrationNoise noise)
    : scene_(std::move(scene)),
      perception_(std::move(perception)),
      seed_(seed),
      noise_(noise),
      calibration_error_(CalibrationError(noise, seed)) {}

Observation SyntheticIroningScene::Observe(int look) {
  synth::ScannerOptions scanner;
  scanner.seed = seed_ * 1000 + static_cast<std::uint64_t>(look);
  const synth::KinfuResult kinfu = synth::SimulateKinfu(scene_, scanner);
  // The scan only: no simulator up axis; the robot's calibration, not the simulator's truth.
  PerceptionOptions po = perception_;
  po.plane.estimate_up = true;
  const Eigen::Isometry3d believed_robot_from_scan = calibration_error_ * kinfu.robot_from_scan;
  po.robot_from_scan = believed_robot_from_scan;
  const PerceptionResult perception = RunPerception(kinfu.scan, po);
  Observation o = FromPerception(perception, believed_robot_from_scan);
  o.extra["scan_vertices"] = kinfu.scan.size();
  o.extra["up_source"] = perception.up_source;
  if (!perception.path_robot.empty()) {
    const Eigen::Isometry3d board_from_robot = scene_.robot_from_board.inverse();
    const Eigen::Vector3d a = board_from_robot * perception.path_robot.front();
    const Eigen::Vector3d b = board_from_robot * perception.path_robot.back();
    o.extra["path_board_start_end"] = {{a.x(), a.y()}, {b.x(), b.y()}};
  }
  return o;
}

int SyntheticIroningScene::TrueVisibleWrinkles() const { return synth::ComputeLabelGrid(scene_).visible_wrinkles; }

json SyntheticIroningScene::Describe() const {
  json w = json::array();
  for (const auto& wr : scene_.wrinkles)
    w.push_back({{"start", {wr.centreline.front().x(), wr.centreline.front().y()}},
                 {"end", {wr.centreline.back().x(), wr.centreline.back().y()}},
                 {"height", wr.height}, {"width", wr.width}, {"length", wr.length}});
  const Eigen::AngleAxisd r(calibration_error_.linear());
  const Eigen::Vector3d t = calibration_error_.translation();
  return {{"preset", scene_.preset}, {"seed", scene_.seed}, {"index", scene_.index},
          {"garment", synth::ToString(scene_.garment_type)}, {"wrinkles", w},
          {"calibration_noise", noise_.Text()},
          {"calibration_error", {{"translation_m", {t.x(), t.y(), t.z()}},
                                 {"rotation_deg", r.angle() * 180.0 / M_PI},
                                 {"rotation_axis", {r.axis().x(), r.axis().y(), r.axis().z()}}}}};
}

StoredScanIroningScene::StoredScanIroningScene(Scan scan, PerceptionOptions perception, std::string name)
    : scan_(std::move(scan)), perception_(std::move(perception)), name_(std::move(name)) {
  IRONKIT_CHECK(perception_.robot_from_scan.has_value(), name_,
                ": the path must be in the robot frame: robot_from_scan is required");
}

Observation StoredScanIroningScene::Observe(int look) {
  IRONKIT_CHECK(look == 0, name_, ": a stored scan is looked at once");
  const PerceptionResult perception = RunPerception(scan_, perception_);
  Observation o = FromPerception(perception, *perception_.robot_from_scan);
  o.brief = name_ + ": " + o.brief;
  if (!perception.message.empty()) o.extra["perception_message"] = perception.message;
  robot_from_board_ = o.robot_from_board;  // the mock's flat board lies where the plane was found
  return o;
}

}  // namespace ironkit::closed_loop
