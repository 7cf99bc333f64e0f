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
  // Noise weighting (deviation from KinectFusion, which weighs every pixel alike): each
  // point-to-plane residual is weighted by (noise_a / sigma(z))^2, sigma the Kinect's axial noise
  // of Nguyen et al. 2012 (sigma = noise_a + noise_b (z - noise_z0)^2, m). Why: on synth
  // --sequence paper10_00 with depth to 3 m the far floor's readings (sigma 6-15 mm) pulled
  // depth-only ICP to 338 mm RMS over 60 frames; weighted, 1.74 mm.
  bool noise_weighting = true;
  double noise_a = 0.0012, noise_b = 0.0019, noise_z0 = 0.4;  // m, Nguyen et al.'s fit
  // Colour term, off by default: Open3D's hybrid RGB-D odometry (Steinbruecker et al. 2011,
  // Open3D's lambda_hybrid 0.968 = weight 0.032): point-to-plane residuals (m) weighted by
  // 1 - color_weight, intensity differences (0..1) against a key frame by color_weight. It sees a
  // slide along a textured plane that depth cannot (test), but on the simulated sequence it
  // cost accuracy (2.8 mm RMS against 0.8 mm depth-only unweighted, in a 1.5 m volume): its own error of
  // about 1 mm per alignment on point-sampled colour edges. 0 = depth only, as KinectFusion.
  double color_weight = 0.0;
  double color_max_depth_difference = 0.03;  // m, Open3D's max_depth_diff: occlusion check
  // The colour reference is replaced when the camera moved farther than this from it.
  double key_frame_translation = 0.05;  // m
  double key_frame_rotation_deg = 5.0;
  // Degeneracy check (ironkit's): the weakest direction of the 6x6 normal matrix, with rotation
  // scaled by the mean depth so that both are motion in metres at the scene, relative to the
  // strongest. Below this the frame is lost ("degenerate"), rather than drifting silently.
  double min_conditioning = 1e-4;
  void Check() const;
};

struct TrackingResult {
  bool ok = false;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  int inliers = 0, valid = 0;  // finest level
  double rms_residual = 0;     // m, point-to-plane, finest level
  double conditioning = 0;     // weakest / strongest eigenvalue (see min_conditioning)
  int color_inliers = 0;       // finest level
  std::string problem;         // why tracking was lost (empty when ok)
};

// The colour term's reference: an earlier frame and the pose it was tracked at (a key frame,
// kept while the camera stays near it, so that the colour term's small per-alignment error
// does not add up frame after frame).
struct ColorReference {
  const DepthImage* image = nullptr;  // null: no colour term
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};

// Aligns `frame` (depth in m) to the model raycast from `previous` (world_from_camera of the
// last frame) and returns the new pose. `reference` gives the colour term; it is skipped when
// either frame has no colour. Does not throw on a lost track: see ok / problem.
TrackingResult TrackFrame(const TsdfVolume& volume, const DepthImage& frame, const PinholeCamera& camera,
                          const Eigen::Isometry3d& previous, const TrackingOptions& options,
                          const ColorReference& reference = {});

// Whether `reference` should be replaced by the frame just tracked at `current` (it moved
// more than options.key_frame_* from it).
bool NeedsNewKeyFrame(const ColorReference& reference, const Eigen::Isometry3d& current,
                      const TrackingOptions& options);

}  // namespace ironkit::fusion
