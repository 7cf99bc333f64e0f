// RGB-D frames as scans (format in datasets/README.md): a frame NAME is
//   NAME.depth.png (or .tif/.tiff)  16-bit unsigned, one channel, depth along the optical axis
//                                   in units of depth_scale metres; 0 = no reading
//   NAME.color.png                  optional 8-bit RGB, registered (same size as the depth) or,
//                                   with a "color" block in the intrinsics, its own camera
//   NAME.intrinsics.json            {"fx","fy","cx","cy","width","height","depth_scale"}
//                                   (+ optional "distortion" [ignored, warned] and "color":
//                                   {fx,fy,cx,cy,width,height,"color_from_depth": 4x4 row-major})
// The result is an organised cloud in the camera frame (x right, y down, z forward), the sensor
// at the origin: input vertex v*width+u is pixel (u, v) (input_vertex_count = width*height, the
// intrinsics' size); pixels without a reading are dropped but keep their index, so labels per
// vertex are labels per pixel. (Scan has no width/height fields: adding them to core/scan.h
// rebuilds every module; the intrinsics carry the size.)
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "core/scan.h"

namespace ironkit {

struct PinholeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  int width = 0, height = 0;              // pixels
};

struct FrameIntrinsics {
  PinholeCamera depth;
  double depth_scale = 0.001;  // metres per depth unit (0.001 = millimetres)
  bool distortion_given = false;  // a non-zero "distortion" was present (and is ignored)
  std::optional<PinholeCamera> color;  // the colour camera when it is not registered
  Eigen::Matrix4d color_from_depth = Eigen::Matrix4d::Identity();
  std::string source;  // the file read, or "default"
};

// The Kinect-like default of ../shared/data/real/README.md: fx = fy = 525, cx = 319.5,
// cy = 239.5 at 640x480, millimetres. What `--intrinsics default` selects.
FrameIntrinsics KinectLikeIntrinsics();

// Reads NAME.intrinsics.json; "default" gives KinectLikeIntrinsics().
// @throws FileError naming the file: missing, malformed, a missing or non-positive field.
FrameIntrinsics ReadFrameIntrinsics(const std::string& path);

struct DepthFrameOptions {
  // "" = NAME.intrinsics.json beside the depth image; "default" = KinectLikeIntrinsics();
  // else a JSON file in the format above (for frames that come without one, e.g. CloPeMa).
  std::string intrinsics;
  double depth_scale = 0.0;  // metres per depth unit; 0 = the intrinsics' (default 0.001)
  void Check() const;
};

// The files of a frame, from any of its names: NAME.depth.png/.tif/.tiff, NAME.intrinsics.json,
// or a plain 16-bit PNG/TIFF (then NAME is its stem, e.g. CloPeMa's cloD01158.png).
struct FramePaths {
  std::string name;        // NAME (no folder)
  std::string depth;       // depth image
  std::string color;       // NAME.color.png when it exists, else ""
  std::string intrinsics;  // NAME.intrinsics.json (may not exist)
};
// @throws FileError when a NAME.intrinsics.json has no depth image beside it.
FramePaths ResolveFramePaths(const std::string& path);

// True for the names a frame is given by (.png, .tif, .tiff, .intrinsics.json), case-insensitive.
bool IsDepthFramePath(const std::string& path);
// True for a frame's own name in a folder listing: NAME.depth.png/.tif/.tiff.
bool IsDepthFrameFile(const std::string& path);
// The scan's NAME: the file stem, with ".depth" / ".intrinsics" removed for frames
// ("shirt_01" for shirt_01.ply, shirt_01.depth.png and shirt_01.intrinsics.json).
std::string ScanName(const std::string& path);

// @throws FileError naming the file: unreadable image, not 16-bit unsigned one channel, a size
//         different from the intrinsics, a colour image of the wrong size, no valid pixel.
Scan ReadDepthFrame(const std::string& path, const DepthFrameOptions& options = {});

// ReadScan (io/scan_io.h) with frame options: .ply/.pcd as ReadScan, anything else as a depth
// frame (IsDepthFramePath) read with `frame`. @throws FileError.
Scan ReadScan(const std::string& path, const DepthFrameOptions& frame);

}  // namespace ironkit
