// Board plane (paper II-A): RANSAC planes, keep those whose normal is aligned with the up
// axis, choose the highest one along up.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/scan.h"

namespace ironkit {

struct PlaneOptions {
  double distance_threshold = 0.02;  // m; paper III-B "RANSAC threshold = 0.02"
  // Up axis in the scan frame (KinectFusion output is in the camera frame, so this is a
  // per-dataset setting). Normalised internally.
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  // Not in the paper: true = ignore `up` and estimate it from the scan (EstimateUpAxis), for
  // scans whose frame is unknown. The CLI uses it when neither --up nor a dataset.json says.
  bool estimate_up = false;
  // A candidate plane's normal n must satisfy |n . up| >= min_up_alignment (authors: 0.9).
  double min_up_alignment = 0.9;
  // Planes are extracted repeatedly until fewer than this fraction of the points remain or
  // max_planes were found. The authors' code stopped at 0.3, which misses a board that holds
  // less than 30 % of a scene dominated by the floor; 0.02 keeps looking.
  double stop_remaining_fraction = 0.02;
  int max_planes = 6;
  // A plane needs at least this many inliers to count (a board seen by KinectFusion has
  // tens of thousands; this rejects specks).
  int min_inliers = 500;
  // ... and at least this fraction of the cloud: after the board is extracted, RANSAC keeps
  // finding small "planes" (the board's nose, drooping cloth, legs) that may lie higher than
  // the board and would win the highest-plane rule.
  double min_inlier_fraction = 0.05;
  // An aligned plane whose inlier centroid lies within this distance of a better supported
  // aligned plane is the same surface (a slightly tilted plane through a garment's folds, found after the
  // board was removed, lies a few mm above the board and would win the highest-plane rule);
  // only the better supported one stays a candidate.
  double same_surface_distance = 0.05;  // m
  int max_iterations = 1000;  // RANSAC iterations per extracted plane
  // RANSAC runs on a voxel-downsampled copy (authors: 1 cm) for speed; the final inliers are
  // taken on the full cloud with distance_threshold.
  double voxel_size = 0.01;
  // RANSAC sampling is deterministic: PCL's sample-consensus models draw from their own
  // generator with a fixed seed (12345), not from a global RNG.
  // Paper rule: the highest aligned plane (largest mean height along up). The authors' code
  // picked the aligned plane nearest the camera origin instead.
  enum class Choice { kHighestAlongUp, kNearestToOrigin } choice = Choice::kHighestAlongUp;
  void Check() const;
};

struct PlaneResult {
  bool found = false;
  Eigen::Vector4d coefficients = Eigen::Vector4d::Zero();  // unit normal with n . up > 0
  std::vector<std::uint32_t> inliers;  // indices into points within distance_threshold
  int candidates = 0;                  // planes extracted before choosing
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the up axis used (unit)
};

PlaneResult FindBoardPlane(const std::vector<Vec3f>& points, const PlaneOptions& options);

// Up axis of a scan from its largest plane (RANSAC, distance_threshold, on the voxel grid of
// options): a household scan's largest plane is the board or the floor, both horizontal.
// Sign: in a frame that is already z-up (|n.z| >= 0.9) the one with n.z > 0; otherwise the
// side facing the scan origin, i.e. the sensor of a camera-frame (KinectFusion) scan, which
// looks down at the board. Returns options.up when no plane of min_inliers is found.
Eigen::Vector3d EstimateUpAxis(const std::vector<Vec3f>& points, const PlaneOptions& options);

}  // namespace ironkit
