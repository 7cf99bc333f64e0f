// KinectFusion's camera tracking (Newcombe et al. 2011, Sec. 3.5): the new depth frame,
// bilateral-filtered, as a 3-level vertex / normal pyramid, aligned to the model's surface
// predicted from the previous pose (frame-to-model) by point-to-plane ICP with projective
// data association, coarse to fine. A frame that cannot be aligned is a TrackingLost result.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "fusion/tsdf_volume.h"

namespace ironkit::fusion {

struct TrackingOptions {
  // PCL kinfu's defaults: 3 levels with {10, 5, 4} iterations (finest first), correspondences
  // closer than 0.1 m whose normals differ by less than 20 degrees.
  std::vector<int> iterations = {10, 5, 4};  // per level, finest first
  double max_distance = 0.10;                // m, projective association
  double max_normal_angle_deg = 20.0;
  // Bilateral filter of the depth for tracking (KinFu: 7x7 kernel, sigma_space 4.5 px,
  // sigma_depth 30 mm); the volume integrates the raw depth, as KinectFusion does.
  int bilateral_kernel = 7;
  double bilateral_sigma_space = 4.5;  // px
  double bilateral_sigma_depth = 0.03;  // m
  // Lost-tracking checks (ironkit's; KinFu only resets on a singular system):
  double min_inlier_fraction = 0.25;  // of the frame's valid pixels at the finest level
  int min_inliers = 500;
  double max_translation = 0.10;      // m between consecutive frames
  double max_rotation_deg = 20.0;     // between consecutive frames
  void Check() const;
};

struct TrackingResult {
  bool ok = false;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  int inliers = 0, valid = 0;  // finest level
  double rms_residual = 0;     // m, point-to-plane, finest level
  std::string problem;         // why tracking was lost (empty when ok)
};

// Aligns `frame` (depth in m) to the model raycast from `previous` (world_from_camera of the
// last frame) and returns the new pose. Does not throw on a lost track: see ok / problem.
TrackingResult TrackFrame(const TsdfVolume& volume, const DepthImage& frame, const PinholeCamera& camera,
                          const Eigen::Isometry3d& previous, const TrackingOptions& options);

}  // namespace ironkit::fusion
