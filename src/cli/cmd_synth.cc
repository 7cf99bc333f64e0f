// ironkit synth: simulated KinectFusion scans (or dense sampled scenes) with exact labels.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "io/scan_io.h"
#include "synth/dataset.h"

namespace ironkit::cli {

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
      "room (1: the board, its legs and the floor around it, ~500k vertices; the speed benchmark).\n"
      "Exit: 0 done, 1 error, 2 usage.",
      "ironkit synth"};
  std::string outdir;
  synth::DatasetOptions options;
  bool quiet = false, progress = false;
  app.add_option("OUTDIR", outdir, "output directory (created)")->required();
  app.add_option("--preset", options.preset, "paper10, tune, mixed, hard, dense, room")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "scene seed")->capture_default_str();
  app.add_option("--count", options.count, "number of scans (default: the preset's count)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--first", options.first, "first scene index (default 0)")->check(CLI::NonNegativeNumber);
  app.add_option("--points", options.points,
                 "sample about N points directly on the scene surfaces instead of scanning "
                 "(dense benchmark scenes, e.g. 250000 or 1000000)");
  app.add_option("--voxel", options.voxel, "TSDF voxel size in m (default 0.0025: ~100k vertices)");
  app.add_option("--threads", options.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress); rc >= 0) return rc;
  if (options.threads > 0) SetDefaultThreads(options.threads);
  options.Check();
  std::error_code ec;
  std::filesystem::create_directories(outdir, ec);
  if (ec) throw FileError(outdir, "cannot create directory: " + ec.message());

  const int count = options.ResolvedCount();
  std::vector<synth::GeneratedScan> scans;
  Timer total;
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
    g.scene.garment = synth::GarmentGrid{};
    scans.push_back(std::move(g));
  }
  const std::string json_path = (std::filesystem::path(outdir) / "dataset.json").string();
  std::ofstream out(json_path);
  if (!out) throw FileError(json_path, "cannot write");
  out << synth::DatasetJson(options, scans);
  if (!out) throw FileError(json_path, "write failed");
  if (!quiet) std::printf("wrote %d scan(s) and %s in %.1f s\n", count, json_path.c_str(), total.Seconds());
  return 0;
}

}  // namespace ironkit::cli
