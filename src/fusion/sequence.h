// RGB-D sequences for `ironkit fuse`, in the two layouts users have:
//  - TUM RGB-D (Sturm et al. 2012): rgb.txt and depth.txt ("timestamp file" lines, '#'
//    comments) or associations.txt ("t_rgb rgb/F.png t_depth depth/F.png", either order),
//    depth/*.png 16-bit, rgb/*.png, optional groundtruth.txt ("t tx ty tz qx qy qz qw"); the
//    intrinsics JSON (io/depth_frame.h format) from --intrinsics or SEQ/intrinsics.json, with
//    depth_scale 0.0002 (TUM's 5000 per metre);
//  - a folder of the project's own frames (NAME.depth.png, NAME.color.png,
//    NAME.intrinsics.json), fused in name order (timestamps 0, 1, 2, ...).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "fusion/tsdf_volume.h"
#include "io/depth_frame.h"

namespace ironkit::fusion {

struct SequenceFrame {
  std::string name;       // depth file stem
  double timestamp = 0;   // s (TUM) or the frame's ordinal (frames folder)
  std::string depth;      // path
  std::string color;      // path or ""
};

struct RgbdSequence {
  std::string path;
  bool tum = false;
  std::vector<SequenceFrame> frames;
  std::string intrinsics;   // TUM: the intrinsics file; frames folder: "" (one per frame)
  std::string groundtruth;  // SEQ/groundtruth.txt when present, else ""
};

struct SequenceOptions {
  std::string intrinsics;             // "" = SEQ/intrinsics.json (TUM) / NAME.intrinsics.json
  double max_time_difference = 0.02;  // s, rgb <-> depth and pose <-> frame (TUM associate.py's)
  void Check() const;
};

// @throws FileError naming the folder or list file: not a sequence, a malformed line, a listed
//         file that does not exist, no frame.
RgbdSequence ReadSequence(const std::string& path, const SequenceOptions& options);

// One frame as depth in metres with colour registered to the depth pixels (the intrinsics'
// "color" block when given). The camera is the depth camera of its intrinsics.
// @throws FileError naming the file: unreadable, a size different from the intrinsics.
DepthImage LoadFrame(const RgbdSequence& sequence, const SequenceFrame& frame, PinholeCamera* camera);

struct StampedPose {
  double timestamp = 0;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};
// TUM trajectory "t tx ty tz qx qy qz qw" ('#' comments).
// @throws FileError "FILE:LINE: problem": not 8 numbers, non-finite, a quaternion whose norm is
//         not 1 (within 1e-3), no pose.
std::vector<StampedPose> ReadTumPoses(const std::string& path);
// @throws FileError when it cannot be written.
void WriteTumPoses(const std::string& path, const std::vector<StampedPose>& poses);
// The pose nearest in time to every frame. @throws FileError naming the file and the frame
// when no pose lies within max_time_difference.
std::vector<Eigen::Isometry3d> PosesForFrames(const RgbdSequence& sequence, const std::vector<StampedPose>& poses,
                                              const std::string& poses_path, double max_time_difference);

}  // namespace ironkit::fusion
