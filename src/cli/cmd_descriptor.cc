// ironkit descriptor: one per-vertex descriptor of a whole scan as raw little-endian float32,
// one value per INPUT vertex in file order, NaN where undefined (or the vertex was dropped).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "io/scan_io.h"
#include "perception/normals.h"
#include "perception/rsd.h"
#include "perception/wild.h"

namespace ironkit::cli {
namespace {

void WriteFloat32(const std::string& path, const std::vector<float>& values) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw FileError(path, std::string("cannot open for writing: ") + std::strerror(errno));
  std::vector<unsigned char> bytes(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint32_t u;
    std::memcpy(&u, &values[i], 4);
    for (int b = 0; b < 4; ++b) bytes[4 * i + b] = static_cast<unsigned char>(u >> (8 * b));
  }
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) throw FileError(path, "write failed (disk full?)");
}

}  // namespace

int RunDescriptor(int argc, char** argv) {
  CLI::App app{
      "Compute a per-vertex descriptor on a whole scan (normals by PCA over the radius ball, oriented\n"
      "toward --viewpoint) and write it as raw little-endian float32: one value per INPUT vertex in\n"
      "file order (so it lines up with the file's vertices), NaN where undefined or where the vertex\n"
      "was not finite. Descriptors: wild (paper eq. 4), curvature (surface variation l0/(l0+l1+l2)),\n"
      "rsd_min / rsd_max (PCL RSD radii, m). Exit: 0 ok, 1 error, 2 usage.",
      "ironkit descriptor"};
  std::string scan_path, out_path, descriptor = "wild", method = "fast", viewpoint_text = "0,0,1000";
  int threads = 0;
  bool progress = false;
  NormalOptions normal_options;
  WildOptions wild_options;
  RsdOptions rsd_options;
  DepthFrameOptions frame;
  app.add_option("SCAN", scan_path, "input scan (.ply, .pcd, depth frame NAME.depth.png)")->required();
  AddFrameOptions(app, frame);
  app.add_option("--descriptor", descriptor, "wild (default), curvature, rsd_min, rsd_max")
      ->check(CLI::IsMember({"wild", "curvature", "rsd_min", "rsd_max"}));
  app.add_option("--out", out_path, "output FILE.f32")->required();
  app.add_option("--threads", threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--method", method, "fast (default) or pcl (the authors' PCL way, slow)")
      ->check(CLI::IsMember({"fast", "pcl"}));
  app.add_option("--normal-radius", normal_options.radius, "m (paper: 0.02)")->check(FiniteRange(0, 1e3));
  app.add_option("--wild-radius", wild_options.radius, "m (paper: 0.03)")->check(FiniteRange(0, 1e3));
  app.add_option("--viewpoint", viewpoint_text,
                 "x,y,z the normals are oriented toward, scan frame (default 0,0,1000)");
  std::string simd = "auto";
  app.add_option("--simd", simd, "kernel variant of the fast method: auto, sse2, avx2, avx512 (speed only)");
  app.add_flag("--authors-bias", wild_options.authors_plus_one_bias,
               "WiLD as the authors' code: (1 + sum)/k instead of the mean");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParseError(app, e);
  }
  if (threads > 0) SetDefaultThreads(threads);
  if (progress) log::SetProgress(true);
  try {
    normal_options.viewpoint = ParseVector3(viewpoint_text, "--viewpoint").cast<float>();
  } catch (const Error& e) {
    std::fprintf(stderr, "ironkit descriptor: %s\n", e.what());
    return 2;
  }
  normal_options.threads = wild_options.threads = rsd_options.threads = threads;
  normal_options.simd = wild_options.simd = ResolveSimd(ParseSimd(simd));
  normal_options.Check();
  wild_options.Check();

  Timer timer;
  const Scan scan = ReadScanInput(scan_path, frame);
  log::Progress("[descriptor] load " + std::to_string(timer.Seconds()) + " s, " +
                std::to_string(scan.size()) + " points");
  timer.Reset();
  const bool pcl = method == "pcl";
  const NormalsResult normals =
      pcl ? EstimateNormalsPcl(scan.points, normal_options) : EstimateNormals(scan.points, normal_options);
  log::Progress("[descriptor] normals " + std::to_string(timer.Seconds()) + " s");
  timer.Reset();
  std::vector<float> values;
  if (descriptor == "wild") {
    values = pcl ? ComputeWildPcl(scan.points, normals.normals, wild_options)
                 : ComputeWild(scan.points, normals.normals, wild_options);
  } else if (descriptor == "curvature") {
    values = normals.curvature;
  } else {
    RsdResult radii = ComputeRsd(scan.points, normals.normals, rsd_options);
    values = descriptor == "rsd_min" ? std::move(radii.r_min) : std::move(radii.r_max);
  }
  log::Progress("[descriptor] " + descriptor + " " + std::to_string(timer.Seconds()) + " s");

  std::vector<float> per_vertex(scan.input_vertex_count, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    IRONKIT_CHECK(scan.input_index[i] < per_vertex.size(), scan_path, ": input index ",
                  scan.input_index[i], " out of range");
    per_vertex[scan.input_index[i]] = values[i];
  }
  WriteFloat32(out_path, per_vertex);
  std::size_t defined = 0;
  for (float v : per_vertex) defined += std::isnan(v) ? 0 : 1;
  log::Info(out_path + ": " + std::to_string(per_vertex.size()) + " float32 values (" +
            std::to_string(defined) + " defined)");
  return 0;
}

}  // namespace ironkit::cli
