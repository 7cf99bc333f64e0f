// Simulated RGB-D sequences (sequence.h).
#include "synth/sequence.h"

#include <omp.h>

#include <cmath>
#include <unordered_set>

#include "core/check.h"
#include "core/threads.h"
#include "synth/internal.h"

namespace ironkit::synth {

void SequenceOptions::Check() const {
  IRONKIT_CHECK_OPTION(frames >= 2 && frames <= 10000, "SequenceOptions.frames", frames, "in [2, 10000]");
  IRONKIT_CHECK_OPTION(passes >= 1 && passes <= 100, "SequenceOptions.passes", passes, "in [1, 100]");
  IRONKIT_CHECK_OPTION(frame_rate > 0, "SequenceOptions.frame_rate", frame_rate, "> 0 Hz");
  IRONKIT_CHECK_OPTION(surface_spacing >= 0.0005 && surface_spacing <= 0.05, "SequenceOptions.surface_spacing",
                       surface_spacing, "in [0.0005, 0.05] m");
}

SequenceTruth SimulateSequence(const Scene& scene, const ScannerOptions& scanner_in, const SequenceOptions& o,
                               const std::function<void(int, const RgbdFrame&)>& each) {
  o.Check();
  const ScannerOptions& scanner = scanner_in;
  scanner.Check();
  RgbdFrameOptions frame_options;
  frame_options.color_shift_px = o.color_shift_px;
  std::vector<std::pair<double, double>> angles;  // (pan, tilt) in degrees
  for (int k = 0; k < o.frames; ++k) {
    const double s = static_cast<double>(k) / (o.frames - 1);
    const double phase = std::fmod(s * o.passes, 2.0);  // 0..2: there and back
    const double sweep = phase <= 1.0 ? phase : 2.0 - phase;
    angles.emplace_back(scene.head.pan0_deg + scanner.pan_span_deg * (sweep - 0.5),
                        scene.head.tilt0_deg + scanner.tilt_span_deg * (s - 0.5));
  }
  const int n = static_cast<int>(angles.size()), threads = ResolveThreads(scanner.threads);
  const Eigen::Isometry3d scan_from_board = scene.BoardFromScan().inverse();
  const std::uint64_t base = internal::MixSeed(scene.seed, static_cast<std::uint64_t>(scene.index), o.seed + 0x5E0ull);
  SequenceTruth truth;
  std::unordered_set<std::uint64_t> taken;
  std::vector<double> label, garment, surface;
  const CameraIntrinsics& K = scanner.intrinsics;
  for (int first = 0; first < n; first += threads) {
    const int count = std::min(threads, n - first);
    std::vector<RgbdFrame> frames(count);
    std::vector<std::vector<Eigen::Vector3f>> normals(count);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int j = 0; j < count; ++j) {
      const int k = first + j;
      frames[j] = SimulateRgbdFrameAt(scene, scanner, frame_options, scene.BoardFromCamera(angles[k].first, angles[k].second),
                                      internal::MixSeed(base, static_cast<std::uint64_t>(k)), &normals[j]);
    }
    for (int j = 0; j < count; ++j) {
      const RgbdFrame& f = frames[j];
      const Eigen::Isometry3d scan_from_camera = scan_from_board * f.board_from_camera;
      truth.scan_from_camera.push_back(scan_from_camera);
      const Eigen::Matrix3d scan_from_board_R = scan_from_board.rotation();
      for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
          const std::size_t i = f.Index(u, v);
          const double z = f.true_depth[i];
          if (z <= 0) continue;
          const Vec3d p = scan_from_camera * Vec3d(z * (u - K.cx) / K.fx, z * (v - K.cy) / K.fy, z);
          const Eigen::Vector3i cell = (p / o.surface_spacing).array().floor().cast<int>();
          const std::uint64_t key = (static_cast<std::uint64_t>(cell.x() + (1 << 20)) << 42) |
                                    (static_cast<std::uint64_t>(cell.y() + (1 << 20)) << 21) |
                                    static_cast<std::uint64_t>(cell.z() + (1 << 20));
          if (!taken.insert(key).second) continue;
          truth.surface.points.push_back(p.cast<float>());
          truth.surface.normals.push_back((scan_from_board_R * normals[j][i].cast<double>()).normalized().cast<float>());
          label.push_back(f.label[i]);
          garment.push_back(f.surface[i] == static_cast<std::uint8_t>(Surface::kGarment) ? 1.0 : 0.0);
          surface.push_back(f.surface[i]);
        }
      each(first + j, f);
    }
  }
  truth.surface.properties.push_back({"label", PlyProperty::Type::kUChar, std::move(label)});
  truth.surface.properties.push_back({"garment", PlyProperty::Type::kUChar, std::move(garment)});
  truth.surface.properties.push_back({"surface", PlyProperty::Type::kUChar, std::move(surface)});
  return truth;
}

}  // namespace ironkit::synth
