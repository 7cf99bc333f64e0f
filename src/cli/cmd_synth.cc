// ironkit synth: simulated KinectFusion scans (or dense sampled scenes) with exact labels.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "io/image_io.h"
#include "io/scan_io.h"
#include "synth/dataset.h"
#include "synth/sequence.h"

namespace ironkit::cli {
namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw FileError(path, "cannot write");
  out << text;
  if (!out) throw FileError(path, "write failed");
}

// Single RGB-D frames in the agreed frame format (datasets/README.md) and their masks.
void WriteFrames(const synth::DatasetOptions& options, const std::string& dir, bool frame_ply, bool quiet) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError(dir, "cannot create directory: " + ec.message());
  if (frame_ply) {
    fs::create_directories(fs::path(dir) / "clouds", ec);
    if (ec) throw FileError(dir + "/clouds", "cannot create directory: " + ec.message());
  }
  const int count = options.ResolvedCount();
  std::vector<synth::GeneratedFrame> frames;
  for (int k = 0; k < count; ++k) {
    synth::GeneratedFrame g = synth::GenerateFrame(options, options.first + k);
    const synth::RgbdFrame& f = g.frame;
    const int w = f.intrinsics.width, h = f.intrinsics.height;
    const std::string base = (fs::path(dir) / g.name).string();
    cv::Mat depth(h, w, CV_16UC1);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double mm = std::round(f.depth[f.Index(u, v)] / 0.001);
        depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::clamp(mm, 0.0, 65535.0));
      }
    WriteImage(base + ".depth.png", depth);
    if (g.has_color) {
      cv::Mat bgr(h, w, CV_8UC3);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const Rgb& c = f.color[f.Index(u, v)];
          bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);
        }
      WriteImage(base + ".color.png", bgr);
    }
    const std::vector<std::uint8_t> wrinkle = synth::FrameWrinkleMask(f), garment = synth::FrameGarmentMask(f);
    WriteImage(base + ".labels.png", cv::Mat(h, w, CV_8UC1, const_cast<std::uint8_t*>(wrinkle.data())).clone());
    WriteImage(base + ".garment.png", cv::Mat(h, w, CV_8UC1, const_cast<std::uint8_t*>(garment.data())).clone());
    WriteText(base + ".intrinsics.json", synth::FrameIntrinsicsJson(f));
    if (frame_ply) WritePly((fs::path(dir) / "clouds" / (g.name + ".ply")).string(), synth::FrameToPlyMesh(g), true);
    const std::size_t valid = static_cast<std::size_t>(std::count_if(f.depth.begin(), f.depth.end(), [](float z) { return z > 0; }));
    log::Progress("[synth] frame " + std::to_string(k + 1) + "/" + std::to_string(count) + " " + g.name);
    if (!quiet)
      std::printf("%s.depth.png: %zu valid pixels, %s %s, %zu wrinkle(s), %zu wrinkle pixels, %.2f s\n",
                  base.c_str(), valid, g.scene.color_name.c_str(), synth::ToString(g.scene.garment_type),
                  g.scene.wrinkles.size(),
                  static_cast<std::size_t>(std::count(wrinkle.begin(), wrinkle.end(), 255)), g.seconds);
    g.frame.color.clear();
    g.frame.color.shrink_to_fit();
    g.scene.garment = synth::GarmentGrid{};
    frames.push_back(std::move(g));
  }
  WriteText((fs::path(dir) / "dataset.json").string(), synth::FramesDatasetJson(options, frames));
}

// A TUM RGB-D style sequence of scene `options.first` (rgb/, depth/ at 5000 per metre, rgb.txt,
// depth.txt, associations.txt, groundtruth.txt), its intrinsics.json and the true surface.ply.
void WriteSequence(const synth::DatasetOptions& options, const synth::SequenceOptions& seq, const std::string& dir,
                   bool quiet) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const char* sub : {"", "rgb", "depth"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw FileError(dir, "cannot create directory: " + ec.message());
  }
  const synth::GeneratedFrame g = synth::GenerateFrame(options, options.first);  // the scene
  const synth::ScannerOptions scanner = options.Scanner();
  std::string rgb_txt = "# color images (ironkit synth --sequence)\n# timestamp filename\n";
  std::string depth_txt = "# depth maps, 16-bit, 5000 per metre (ironkit synth --sequence)\n# timestamp filename\n";
  std::string assoc, gt = "# ground truth trajectory, world = the scan frame (ironkit synth --sequence)\n"
                          "# timestamp tx ty tz qx qy qz qw\n";
  char name[64];
  const synth::SequenceTruth truth = synth::SimulateSequence(g.scene, scanner, seq, [&](int k, const synth::RgbdFrame& f) {
    std::snprintf(name, sizeof name, "%.6f", k / seq.frame_rate);
    const int w = f.intrinsics.width, h = f.intrinsics.height;
    cv::Mat depth(h, w, CV_16UC1), bgr(h, w, CV_8UC3);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        depth.at<std::uint16_t>(v, u) =
            static_cast<std::uint16_t>(std::clamp(std::round(f.depth[f.Index(u, v)] * 5000.0), 0.0, 65535.0));
        const Rgb& c = f.color[f.Index(u, v)];
        bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);
      }
    WriteImage((fs::path(dir) / "depth" / (std::string(name) + ".png")).string(), depth);
    WriteImage((fs::path(dir) / "rgb" / (std::string(name) + ".png")).string(), bgr);
    rgb_txt += std::string(name) + " rgb/" + name + ".png\n";
    depth_txt += std::string(name) + " depth/" + name + ".png\n";
    assoc += std::string(name) + " rgb/" + name + ".png " + name + " depth/" + name + ".png\n";
    log::Progress("[synth] sequence frame " + std::to_string(k + 1) + " " + name);
  });
  for (std::size_t k = 0; k < truth.scan_from_camera.size(); ++k) {
    const Eigen::Isometry3d& T = truth.scan_from_camera[k];
    const Eigen::Quaterniond q(T.rotation());
    char line[256];
    std::snprintf(line, sizeof line, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", k / seq.frame_rate, T.translation().x(),
                  T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
    gt += line;
  }
  WriteText((fs::path(dir) / "rgb.txt").string(), rgb_txt);
  WriteText((fs::path(dir) / "depth.txt").string(), depth_txt);
  WriteText((fs::path(dir) / "associations.txt").string(), assoc);
  WriteText((fs::path(dir) / "groundtruth.txt").string(), gt);
  const synth::CameraIntrinsics& K = scanner.intrinsics;
  char json[512];
  std::snprintf(json, sizeof json,
                "{\"fx\": %.6f, \"fy\": %.6f, \"cx\": %.6f, \"cy\": %.6f, \"width\": %d, \"height\": %d, "
                "\"depth_scale\": 0.0002}\n",
                K.fx, K.fy, K.cx, K.cy, K.width, K.height);
  WriteText((fs::path(dir) / "intrinsics.json").string(), json);
  WritePly((fs::path(dir) / "surface.ply").string(), truth.surface, true);
  if (!quiet)
    std::printf("%s: %zu frames of scene %d (%s), groundtruth.txt, surface.ply (%zu true-surface points)\n", dir.c_str(),
                truth.scan_from_camera.size(), options.first, g.name.c_str(), truth.surface.points.size());
}

}  // namespace

int RunSynth(int argc, char** argv) {
  CLI::App app{
      "Make simulated scans of an ironing board with a wrinkled garment, with exact ground truth.\n"
      "Each scene: floor, a tapered ironing board with a rounded nose and legs, a garment (patch,\n"
      "T-shirt, trouser leg, towel) of a uniform colour with drooping edges, 0-3 ridge wrinkles.\n"
      "Each scan: a 640x480 Kinect-like depth camera (noise ~ depth^2, missing pixels at grazing\n"
      "angles) swept in pan/tilt by the robot head, fused into a TSDF, marching-cubes vertices.\n"
      "Writes OUTDIR/<preset>_NN.ply (binary PLY: x y z, red green blue, label, garment; label =\n"
      "1-based wrinkle id, 0 none) and OUTDIR/dataset.json (recipe, up axis, robot_from_scan,\n"
      "per-scan metadata). Deterministic for a preset and seed, whatever --threads.\n"
      "Presets: paper10 (10: 5 x 1 wrinkle, 5 x 2), tune (4: flat, 1, 2, 3), mixed (12),\n"
      "hard (8: white on pale grey, black on dark, wide shallow wrinkles, 2x noise), dense (1),\n"
      "room (1: the board, its legs and the floor around it, ~500k vertices; the speed benchmark),\n"
      "household (12: floor, walls (some touching the board), a table / shelf / clutter box with tops\n"
      "near the board's height, an iron or a bottle on the board, striped / checked / dotted / printed\n"
      "garments and covers, low-contrast pairs, 0-3 wrinkles, a random sensor pose; per scan a mix of\n"
      "exports without up axis, without colour, with normals; vertex property surface; half of the\n"
      "garments with structure as below, some with a compression crease family),\n"
      "garments (12: shirts / polos, trousers, towels, dishcloths on a table, with collars, plackets,\n"
      "buttons, pockets, waistbands, hems, seams and folded sleeves; 4 flat (structure only), 8 with\n"
      "compression crease families (tapered, branching, crossing) or painted bumps; vertex property\n"
      "structure: 1 layer, 2 seam, 3 button). Labels mark wrinkles only, never structure; dataset.json\n"
      "\"labels\" states the rule, \"role\" the dataset's role (--role).\n"
      "--export frames writes single organised RGB-D frames instead (NAME.depth.png 16-bit mm,\n"
      "NAME.color.png, NAME.intrinsics.json, NAME.labels.png and NAME.garment.png masks 0/255).\n"
      "--sequence DIR also writes an RGB-D sequence of the first scene for `ironkit fuse`.\n"
      "Exit: 0 done, 1 error, 2 usage.",
      "ironkit synth"};
  std::string outdir;
  synth::DatasetOptions options;
  bool quiet = false, progress = false, frame_ply = false;
  std::string export_kind = "mesh", sequence_dir;
  synth::SequenceOptions sequence;
  app.add_option("OUTDIR", outdir, "output directory (created)")->required();
  app.add_option("--preset", options.preset, "paper10, tune, mixed, hard, dense, room, household, garments")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "scene seed")->capture_default_str();
  app.add_option("--role", options.role,
                 "dataset.json role: development, tuning or held-out (default: tuning for the tune "
                 "preset, else development; a held-out set: --role held-out once, its seed recorded)")
      ->check(CLI::IsMember({"development", "tuning", "held-out"}));
  app.add_option("--count", options.count, "number of scans (default: the preset's count)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--first", options.first, "first scene index (default 0)")->check(CLI::NonNegativeNumber);
  app.add_option("--points", options.points,
                 "sample about N points directly on the scene surfaces instead of scanning "
                 "(dense benchmark scenes, e.g. 250000 or 1000000)");
  app.add_option("--voxel", options.voxel, "TSDF voxel size in m (default or 0: the preset's, 0.0025 for most: ~100k vertices)");
  app.add_option("--up-axis", options.up_axis,
                 "record the up axis in dataset.json: plan (the preset's plan: household scans mix), "
                 "record, omit")
      ->capture_default_str();
  app.add_option("--color", options.color, "colour in the files: plan (household scans mix), yes, no")
      ->capture_default_str();
  app.add_option("--export", export_kind,
                 "mesh (fused scans), frames (single RGB-D frames), both (frames in OUTDIR/frames)")
      ->capture_default_str();
  app.add_flag("--frame-ply", frame_ply,
               "with frames: also OUTDIR[/frames]/clouds/NAME.ply, the organised camera-frame cloud "
               "(NaN where no reading) with label, garment and surface");
  app.add_option("--sequence", sequence_dir,
                 "also write a TUM RGB-D style sequence of the first scene in DIR (rgb/, depth/ at 5000 per metre, "
                 "rgb.txt, depth.txt, associations.txt, groundtruth.txt, intrinsics.json, surface.ply: the true "
                 "surface) for `ironkit fuse`");
  app.add_option("--sequence-frames", sequence.frames,
                 "frames of the sequence (a continuous path: 3 pan sweeps over the scanner's span while the tilt rises)")
      ->capture_default_str()
      ->check(CLI::Range(2, 10000));
  app.add_option("--threads", options.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress); rc >= 0) return rc;
  if (options.threads > 0) SetDefaultThreads(options.threads);
  options.Check();
  if (export_kind != "mesh" && export_kind != "frames" && export_kind != "both")
    throw Error("--export = '" + export_kind + "' is invalid: must be mesh, frames or both");
  if (export_kind != "mesh" && options.points > 0)
    throw Error("--export " + export_kind + " cannot be combined with --points (frames are rendered)");
  std::error_code ec;
  std::filesystem::create_directories(outdir, ec);
  if (ec) throw FileError(outdir, "cannot create directory: " + ec.message());

  const int count = options.ResolvedCount();
  Timer total;
  if (!sequence_dir.empty()) WriteSequence(options, sequence, sequence_dir, quiet);
  if (export_kind != "mesh") {
    const std::string dir = export_kind == "both" ? (std::filesystem::path(outdir) / "frames").string() : outdir;
    WriteFrames(options, dir, frame_ply, quiet);
    if (export_kind == "frames") {
      if (!quiet) std::printf("wrote %d frame(s) in %.1f s\n", count, total.Seconds());
      return 0;
    }
  }
  std::vector<synth::GeneratedScan> scans;
  for (int k = 0; k < count; ++k) {
    const int index = options.first + k;
    synth::GeneratedScan g = synth::GenerateScan(options, index);
    const std::string path = (std::filesystem::path(outdir) / g.file).string();
    WritePly(path, synth::ToPlyMesh(g.scan), true);
    std::size_t labelled = 0;
    const auto* lp = g.scan.property("label");
    for (std::size_t i = 0; lp && i < lp->size(); ++i) labelled += (*lp)[i] != 0;
    log::Progress("[synth] " + std::to_string(k + 1) + "/" + std::to_string(count) + " " + g.file);
    if (!quiet)
      std::printf("%s: %zu vertices, %s %s, %zu wrinkle(s), %zu labelled, %.2f s\n", path.c_str(),
                  g.scan.points.size(), g.scene.color_name.c_str(), synth::ToString(g.scene.garment_type),
                  g.scene.wrinkles.size(), labelled, g.seconds);
    g.scan.colors.clear();  // keep only what dataset.json needs in memory
    g.scan.points.clear();
    g.scan.normals.clear();
    g.scene.garment = synth::GarmentGrid{};
    scans.push_back(std::move(g));
  }
  const std::string json_path = (std::filesystem::path(outdir) / "dataset.json").string();
  WriteText(json_path, synth::DatasetJson(options, scans));
  if (!quiet) std::printf("wrote %d scan(s) and %s in %.1f s\n", count, json_path.c_str(), total.Seconds());
  return 0;
}

}  // namespace ironkit::cli
