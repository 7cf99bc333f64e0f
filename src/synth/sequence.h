// A simulated RGB-D sequence of a scene (ironkit synth --sequence): the scanner's pan/tilt
// sweep at a finer step, every frame with the simulator's sensor noise and colour, the exact
// camera poses and the true surface, so that `ironkit fuse` can be graded (fused-surface error,
// tracking error) on the scene the simulator's own KinectFusion scan shows.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "io/scan_io.h"
#include "synth/scene.h"

namespace ironkit::synth {

struct SequenceOptions {
  // A continuous path over the scanner's pan / tilt spans: `passes` pan sweeps (back and
  // forth) while the tilt rises steadily, so consecutive frames are close as at 30 Hz (60
  // frames, 3 passes: 1.2 degrees of pan and 0.17 of tilt apart). The scan's serpentine
  // (7 x 3) jumps half the tilt span between rows, which no frame-to-frame tracker should need.
  int frames = 60;
  int passes = 3;
  double frame_rate = 30;         // Hz, timestamps k / frame_rate
  double surface_spacing = 0.002;  // m, grid of the true-surface samples
  int color_shift_px = 1;          // as RgbdFrameOptions (colour bleeding)
  std::uint64_t seed = 0;          // noise seed (combined with the scene seed)
  void Check() const;
};

struct SequenceTruth {
  std::vector<Eigen::Isometry3d> scan_from_camera;  // per frame (world = the scan frame)
  // The noise-free surface seen by the frames, in the scan frame: points on a surface_spacing
  // grid with normals (towards the cameras), "label", "garment" and "surface" per point.
  PlyMesh surface;
};

// Renders the frames (in parallel) and hands each to `each` in order.
SequenceTruth SimulateSequence(const Scene& scene, const ScannerOptions& scanner, const SequenceOptions& options,
                               const std::function<void(int index, const RgbdFrame& frame)>& each);

}  // namespace ironkit::synth
