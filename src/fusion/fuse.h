// `ironkit fuse`: an RGB-D sequence -> KinectFusion's TSDF -> a coloured triangle mesh. With
// poses given the frames are integrated at those poses; without, each frame is tracked
// against the model (tracking.h) and a lost track stops the run with the frame's name.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fusion/sequence.h"
#include "fusion/tracking.h"
#include "fusion/tsdf_volume.h"

namespace ironkit::fusion {

struct FuseOptions {
  TsdfOptions tsdf;
  TrackingOptions tracking;
  void Check() const;
};

struct FuseResult {
  PlyMesh mesh;                          // world frame (the first camera's when tracked)
  std::vector<StampedPose> poses;        // world_from_camera per frame, as used
  int frames = 0;
  std::size_t blocks = 0;
  double volume_mb = 0, peak_memory_mb = 0;
  double load_seconds = 0, track_seconds = 0, integrate_seconds = 0, mesh_seconds = 0;
  std::string Summary() const;  // one line
};

struct FrameReport {
  int index = 0, count = 0;
  const SequenceFrame* frame = nullptr;
  const TrackingResult* tracking = nullptr;  // null when poses are given
  std::size_t blocks = 0;
  double seconds = 0;
};

// `given` = world_from_camera per frame (PosesForFrames) or nullopt to track.
// @throws Error "frame NAME: tracking lost: ..." / FileError from the frames / Error when the
//         volume would exceed its memory / Error "empty volume" when no surface was found.
FuseResult FuseSequence(const RgbdSequence& sequence, const std::optional<std::vector<Eigen::Isometry3d>>& given,
                        const FuseOptions& options, const std::function<void(const FrameReport&)>& progress = {});

// Root-mean-square translation error of `estimated` against `truth` after expressing both
// relative to their first pose (m). Both the same length.
double TrajectoryRmsError(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& estimated);

}  // namespace ironkit::fusion
