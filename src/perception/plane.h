// Board plane (paper II-A): RANSAC planes, keep those whose normal is aligned with the up
// axis, choose the highest one along up.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scan.h"

namespace ironkit {

struct PlaneOptions {
  double distance_threshold = 0.02;  // m; paper III-B "RANSAC threshold = 0.02"
  // Up axis in the scan frame (KinectFusion output is in the camera frame, so this is a
  // per-dataset setting). Normalised internally.
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  // Not in the paper: true = ignore `up` and estimate it from the evidence the scan carries
  // (perception/up_axis.h: normals, viewpoint, occlusion, sensor side), for scans whose frame
  // is unknown. The CLI uses it when neither --up nor a dataset.json says.
  bool estimate_up = false;
  // Where `up` came from when it is given ("option", "dataset.json"); recorded in result.json.
  std::string up_source = "option";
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
  // the board and would win the highest-plane rule. 0.01, not 0.05: in a single depth frame of
  // a room (the walkthrough's frames: the board 0.8 m from the sensor, the floor 1.6 m) the
  // board held under 5 % of the 1 cm voxels, the floor won and the "garment" was 476 scattered
  // points; the board-shape test below (min_board_area, min_board_width) is what rejects the
  // specks. paper10's results are identical at 0.01 and 0.05.
  double min_inlier_fraction = 0.01;
  // An aligned plane whose inlier centroid lies within this distance of a better supported
  // aligned plane is the same surface (a slightly tilted plane through a garment's folds, found after the
  // board was removed, lies a few mm above the board and would win the highest-plane rule);
  // only the better supported one stays a candidate.
  double same_surface_distance = 0.05;  // m
  // Not in the paper: the surface a garment lies on is an ironing board (about 0.3-0.5 m by
  // 1-1.5 m) or a table, not a box top, a shelf or a stool. Aligned planes whose outline (the
  // connected region of their inliers, perception/board_outline.h) is smaller than this area
  // or narrower than this width are not candidates (unless no plane passes: then all are).
  // 0 = the paper (any aligned plane).
  double min_board_area = 0.12;   // m^2
  double min_board_width = 0.22;  // m, short side of the outline's minimum-area rectangle
  int max_iterations = 1000;  // RANSAC iterations per extracted plane
  // RANSAC runs on a voxel-downsampled copy (authors: 1 cm) for speed; the final inliers are
  // taken on the full cloud with distance_threshold.
  double voxel_size = 0.01;
  // Not in the paper: the chosen plane is refitted (PCL's least-squares plane) on the points
  // within a band that halves from distance_threshold down to this width. RANSAC's own fit
  // uses every point within 2 cm: cloth hanging over the board's edge, the feet of objects and
  // fusion ripple then tilt the board frame by 1-5 degrees on cluttered scenes (measured on
  // synthetic household scans against their true frame), and a tilted frame turns into a
  // false relief ramp at the garment's rim. 0 = the paper (RANSAC's fit as it is).
  double refine_distance = 0.005;  // m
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
  int rejected_by_shape = 0;           // aligned planes too small or narrow to carry a garment
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the up axis used (unit)
};

PlaneResult FindBoardPlane(const std::vector<Vec3f>& points, const PlaneOptions& options);

// A plane found by repeated RANSAC on the voxel-downsampled cloud (options.voxel_size).
struct ExtractedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit; sign as RANSAC returned it
  double offset = 0.0;                                 // normal . p + offset = 0
  std::vector<Vec3f> inliers;                          // downsampled inlier points
};

// Up to options.max_planes planes of any orientation, largest first, each with at least the
// inlier floor of FindBoardPlane. `sample` receives the downsampled cloud they were found in.
std::vector<ExtractedPlane> ExtractPlanes(const std::vector<Vec3f>& points, const PlaneOptions& options,
                                          std::vector<Vec3f>* sample);

}  // namespace ironkit
