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
  // 20 x 3 = 60 frames over the scanner's pan / tilt spans (the scan uses 7 x 3): about 1.3
  // degrees of pan between frames, a head moving slowly while KinectFusion integrates.
  int pan_steps = 20;
  int tilt_steps = 3;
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
