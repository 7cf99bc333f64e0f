// KinectFusion's volume on the CPU: a truncated signed distance function in sparse 8^3-voxel
// blocks (allocated along the observed rays, as Open3D's ScalableTSDFVolume and
// kinfu_largeScale's shifting cube keep only the band around surfaces), updated with the
// projective signed distance and the weighted running average of Newcombe et al. 2011, and
// meshed by marching cubes with shared vertices. Frames: world_from_camera, camera x right,
// y down, z forward (depth along the optical axis).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/scan.h"
#include "io/depth_frame.h"
#include "io/scan_io.h"

namespace ironkit::fusion {

struct TsdfOptions {
  // kinfu_largeScale's cube is 512 voxels wide; the paper ran it with --volume_size 1.5 (m),
  // hence 1.5 / 512 m = 2.93 mm voxels.
  double voxel = 1.5 / 512;       // m, voxel edge
  double truncation = 0.03;       // m, KinFu's tranc_dist (PCL kinfu / kinfu_largeScale default)
  float max_weight = 128.f;       // KinFu's MAX_WEIGHT (1 << 7): the running average forgets slowly
  double min_depth = 0.3;         // m, readings nearer are ignored (Kinect's near limit)
  double max_depth = 3.0;         // m, readings farther are ignored (KinFu's 3 m cube)
  // Marching cubes skips a sign change whose two values differ by more than this (in units of
  // the truncation): a real surface crossing changes by about voxel / truncation, a jump of
  // half the band is the +1 / -1 seam at an occlusion edge, not a surface.
  float max_crossing_jump = 0.5f;
  // Memory the volume may take (MiB); 0 = 80 % of the memory available when the volume is
  // made (/proc/meminfo MemAvailable). Checked before each allocation.
  double max_memory_mb = 0.0;
  int threads = 0;  // 0 = ironkit::DefaultThreads()
  void Check() const;
};

// A depth image in metres (0 = no reading) with its colour registered to the depth pixels.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;  // row-major, m along the optical axis
  std::vector<Rgb> color;    // empty or one per pixel
};

struct MeshStats {
  std::size_t vertices = 0, triangles = 0;
};

class TsdfVolume {
 public:
  // @throws Error on invalid options.
  explicit TsdfVolume(const TsdfOptions& options);
  ~TsdfVolume();
  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;

  // Fuses one frame. @throws Error ("volume would need N MiB, more than the M MiB allowed")
  // before allocating when the new blocks exceed max_memory_mb.
  void Integrate(const DepthImage& frame, const PinholeCamera& camera,
                 const Eigen::Isometry3d& world_from_camera);

  // Marching cubes over the observed voxels: vertices shared between triangles (one per voxel
  // edge with a zero crossing), colour interpolated like the position. Deterministic (blocks
  // in key order) whatever the thread count. World frame.
  PlyMesh ExtractMesh() const;

  // The model seen from a camera (KinectFusion's surface prediction): per pixel the first
  // zero crossing along the ray (world frame) and the TSDF gradient's unit normal; NaN where
  // no surface. width*height entries each.
  void Raycast(const PinholeCamera& camera, const Eigen::Isometry3d& world_from_camera,
               std::vector<Eigen::Vector3f>* points, std::vector<Eigen::Vector3f>* normals) const;

  std::size_t BlockCount() const;
  double MemoryMb() const;  // the blocks' voxel data
  double MemoryLimitMb() const { return limit_mb_; }
  const TsdfOptions& options() const { return options_; }

  struct Impl;

 private:
  TsdfOptions options_;
  double limit_mb_ = 0;
  std::unique_ptr<Impl> impl_;
};

// Peak resident memory of this process (VmHWM, MiB); 0 when /proc is not readable.
double PeakMemoryMb();
// MemAvailable from /proc/meminfo (MiB); 0 when unknown.
double AvailableMemoryMb();

}  // namespace ironkit::fusion
