// ironkit fuse: an RGB-D sequence -> KinectFusion on the CPU -> a coloured triangle mesh.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "core/check.h"
#include "core/log.h"
#include "fusion/fuse.h"
#include "fusion/truth.h"
#include "io/scan_io.h"

namespace ironkit::cli {
namespace {

// mesh.ply -> mesh.poses.txt (beside the mesh).
std::string PosesPathFor(const std::string& mesh) {
  std::filesystem::path p(mesh);
  p.replace_extension(".poses.txt");
  return p.string();
}

void PrintFrame(const fusion::FrameReport& r) {
  char buf[512];
  if (r.tracking)
    std::snprintf(buf, sizeof buf, "[fuse] frame %d/%d %s: tracked, %d of %d pixels matched, residual %.2f mm, %d colour pixels, "
                  "conditioning %.2g, %zu blocks, %.2f s",
                  r.index + 1, r.count, r.frame->name.c_str(), r.tracking->inliers, r.tracking->valid,
                  r.tracking->rms_residual * 1000, r.tracking->color_inliers, r.tracking->conditioning, r.blocks,
                  r.seconds);
  else
    std::snprintf(buf, sizeof buf, "[fuse] frame %d/%d %s: integrated, %zu blocks, %.2f s", r.index + 1, r.count,
                  r.frame->name.c_str(), r.blocks, r.seconds);
  log::Info(buf);
}

}  // namespace

int RunFuse(int argc, char** argv) {
  CLI::App app{
      "Fuse an RGB-D sequence into a coloured triangle mesh: KinectFusion (Newcombe et al. 2011) on the CPU,\n"
      "headless. A truncated signed distance volume in sparse 8^3 blocks (projective distance, weighted\n"
      "running average), marching cubes with shared vertices; the PLY (float x y z, uchar red green blue,\n"
      "triangles) is what kinfu_largeScale + Meshlab gave the paper and what `ironkit perceive` reads.\n"
      "SEQUENCE is a TUM RGB-D folder (rgb.txt + depth.txt or associations.txt, depth/*.png 16-bit,\n"
      "rgb/*.png, optional groundtruth.txt; intrinsics from --intrinsics or SEQUENCE/intrinsics.json, TUM's\n"
      "depth_scale is 0.0002 m per unit) or a folder of frames NAME.depth.png [+ NAME.color.png]\n"
      "+ NAME.intrinsics.json, fused in name order. Colour is registered to the depth through the\n"
      "intrinsics' \"color\" block when given.\n"
      "Without --poses every frame is tracked against the model (frame-to-model point-to-plane ICP, 3\n"
      "levels, residuals weighted by the Kinect's depth noise; --color-weight adds a colour term); a\n"
      "frame that cannot be tracked (too few correspondences, a degenerate system, too large a jump)\n"
      "stops the run with its name. The poses used are written beside the mesh (OUT.poses.txt, TUM format). With a\n"
      "groundtruth.txt in a TUM folder the tracked trajectory's error is printed.\n"
      "Exit: 0 done, 1 error (one line naming the file or frame), 2 usage.",
      "ironkit fuse"};
  std::string sequence_path, out_path, poses_path, intrinsics, truth_path;
  double truth_distance = 0.005;
  fusion::FuseOptions options;
  fusion::SequenceOptions seq_options;
  bool quiet = false, progress = false, ascii = false;
  int threads = 0;
  app.add_option("SEQUENCE", sequence_path, "TUM-style folder or folder of NAME.depth.png frames")->required();
  app.add_option("-o,--output", out_path, "output mesh (.ply)")->required();
  app.add_option("--intrinsics", seq_options.intrinsics,
                 "intrinsics JSON (io format; TUM: depth_scale 0.0002); default SEQUENCE/intrinsics.json (TUM) or "
                 "NAME.intrinsics.json per frame");
  app.add_option("--poses", poses_path,
                 "world_from_camera per frame, TUM format 't tx ty tz qx qy qz qw' (frames folder: t = 0, 1, 2, ... in "
                 "name order); 'groundtruth' = SEQUENCE/groundtruth.txt. Default: track with ICP");
  app.add_option("--voxel", options.tsdf.voxel, "voxel edge in m (kinfu_largeScale --volume_size 1.5 / 512, the paper's)")
      ->capture_default_str()
      ->check(FiniteRange(0.0005, 0.1));
  app.add_option("--truncation", options.tsdf.truncation, "truncation distance in m (KinFu's)")
      ->capture_default_str()
      ->check(FiniteRange(0.001, 1.0));
  app.add_option("--max-weight", options.tsdf.max_weight, "maximum voxel weight (KinFu's 128)")
      ->capture_default_str()
      ->check(FiniteRange(1, 1e6));
  app.add_option("--color-weight", options.tracking.color_weight,
                 "tracking: weight of the colour term (Open3D's hybrid odometry uses 0.032); 0 = depth only, as KinectFusion")
      ->capture_default_str()
      ->check(FiniteRange(0, 0.999));
  app.add_option("--min-depth", options.tsdf.min_depth, "ignore readings nearer than this (m)")
      ->capture_default_str()
      ->check(FiniteRange(0.01, 100));
  app.add_option("--max-depth", options.tsdf.max_depth, "ignore readings farther than this (m)")
      ->capture_default_str()
      ->check(FiniteRange(0.01, 100));
  app.add_option("--max-memory-mb", options.tsdf.max_memory_mb,
                 "memory the volume may take, MiB (0 = 80 % of the available memory); checked before allocating")
      ->capture_default_str()
      ->check(FiniteRange(0, 1e9));
  app.add_option("--max-time-difference", seq_options.max_time_difference,
                 "s, depth <-> colour and frame <-> pose association")
      ->capture_default_str()
      ->check(FiniteRange(1e-6, 1));
  app.add_option("--truth", truth_path,
                 "a true surface (PLY with per-point properties, e.g. synth --sequence's surface.ply, in the poses' "
                 "world frame): its label / garment / surface properties are copied to each vertex from the nearest "
                 "true point within --truth-distance, for `ironkit eval` (tracked runs are aligned by the first "
                 "groundtruth.txt pose)");
  app.add_option("--truth-distance", truth_distance, "m, see --truth")->capture_default_str()->check(FiniteRange(1e-4, 0.1));
  app.add_flag("--ascii", ascii, "write an ASCII PLY (default binary)");
  app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;
  options.Check();

  const fusion::RgbdSequence seq = fusion::ReadSequence(sequence_path, seq_options);
  std::optional<std::vector<Eigen::Isometry3d>> given;
  if (!poses_path.empty()) {
    if (poses_path == "groundtruth") {
      if (seq.groundtruth.empty()) throw FileError(sequence_path, "--poses groundtruth: no groundtruth.txt in the sequence");
      poses_path = seq.groundtruth;
    }
    given = fusion::PosesForFrames(seq, fusion::ReadTumPoses(poses_path), poses_path, seq_options.max_time_difference);
  }
  // Fail on an unwritable output before the work, not after; its folder is made as perceive's -o is.
  {
    std::error_code ec;
    const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    std::FILE* f = std::fopen(out_path.c_str(), "ab");
    if (!f) throw FileError(out_path, "cannot write");
    std::fclose(f);
  }
  log::Info("[fuse] " + seq.path + ": " + std::to_string(seq.frames.size()) + " frames (" +
            (seq.tum ? "TUM layout" : "frames folder") + "), " + (given ? "poses from " + poses_path : "tracking with ICP"));
  fusion::FuseResult res = fusion::FuseSequence(seq, given, options, PrintFrame);
  if (!truth_path.empty()) {
    const Scan truth = ReadScan(truth_path);
    Eigen::Isometry3d truth_from_mesh = Eigen::Isometry3d::Identity();
    if (!given && !seq.groundtruth.empty())
      truth_from_mesh = fusion::PosesForFrames(seq, fusion::ReadTumPoses(seq.groundtruth), seq.groundtruth,
                                               seq_options.max_time_difference)[0];
    PlyMesh moved = res.mesh;
    for (Vec3f& p : moved.points) p = (truth_from_mesh * p.cast<double>()).cast<float>();
    fusion::TransferTruthLabels(truth, truth_distance, &moved);
    res.mesh.properties = std::move(moved.properties);
  }
  WritePly(out_path, res.mesh, !ascii);
  const std::string poses_out = PosesPathFor(out_path);
  fusion::WriteTumPoses(poses_out, res.poses);
  if (!quiet) {
    std::printf("%s: %s\n", out_path.c_str(), res.Summary().c_str());
    std::printf("%s: %zu poses\n", poses_out.c_str(), res.poses.size());
    if (!given && !seq.groundtruth.empty()) {
      std::vector<Eigen::Isometry3d> est;
      for (const auto& p : res.poses) est.push_back(p.world_from_camera);
      const auto truth = fusion::PosesForFrames(seq, fusion::ReadTumPoses(seq.groundtruth), seq.groundtruth,
                                                seq_options.max_time_difference);
      std::printf("trajectory RMS error vs %s: %.2f mm (relative to the first frame)\n", seq.groundtruth.c_str(),
                  fusion::TrajectoryRmsError(truth, est) * 1000);
    }
  }
  return 0;
}

}  // namespace ironkit::cli
