// The scan-frame up axis from the evidence a scan carries, for files whose frame nobody
// recorded (camera-frame frames and meshes, world-frame exports).
//
// Direction: the normal of the family of parallel planes with the most distinct levels, then
// the most support. Floor, board, tables and box tops are horizontal planes at different
// heights; a wall stands alone, however large.
// Sign (which side of that family is "up"), strongest evidence first:
//   1. "normals": stored vertex normals or mesh faces (marching cubes of a TSDF orients
//      surfaces toward the free space the camera saw, i.e. the board's top toward up);
//   2. "viewpoint": the sensor position the file records (PCD VIEWPOINT), when it is not
//      the origin (a deliberate value);
//   3. "sensor_at_origin": the scan origin (or a VIEWPOINT at the origin) as the sensor, when
//      it lies clearly on one side of every plane of the family (camera-frame frames and
//      meshes look down at the board);
//   4. "occlusion": nothing is seen just beneath a surface seen from above, while the
//      garment, its folds and objects lie just on top: the side of a family plane with more
//      points close to it inside its footprint is up. Weaker than the sensor side: a thick
//      folded blanket is itself a plane with the table just beneath it (measured on the real
//      uc3m frames: wrong on 4 of 10 when ranked above the sensor side);
//   5. "z_up_prior": +z when the direction is within ~25 degrees of z (a z-up world frame);
//   6. "fallback": the given default.
// Every evidence that could be measured is recorded with its vote, and disagreements among
// decisive ones become warnings.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/scan.h"
#include "perception/plane.h"

namespace ironkit {

struct UpEvidence {
  std::string source;       // "normals", "viewpoint", "occlusion", "sensor_at_origin", "z_up_prior"
  Eigen::Vector3d up;       // the unit up axis this evidence votes for
  double strength = 0.0;    // source-specific measure (see up_axis.cc); >= 1 is decisive
  bool decisive = false;
};

struct UpAxisResult {
  bool found = false;  // false: no plane of options.min_inliers; up = options.up
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::string source = "fallback";
  std::vector<UpEvidence> evidence;
  std::vector<std::string> warnings;  // decisive evidence disagreeing with the chosen sign
};

// Uses options.distance_threshold, voxel_size, max_iterations, min_inliers,
// min_inlier_fraction, max_planes and up (as the fallback).
UpAxisResult EstimateUpFromEvidence(const Scan& scan, const PlaneOptions& options);

}  // namespace ironkit
