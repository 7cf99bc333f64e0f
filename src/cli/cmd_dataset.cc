// ironkit dataset: check a dataset folder (one line per problem) and write a dataset.json
// skeleton (up axis and sensor side guessed from each scan's largest plane).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/text.h"
#include "eval/dataset.h"
#include "io/scan_io.h"
#include "perception/plane.h"
#include "perception/up_axis.h"

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

int Check(const std::string& dir, const DepthFrameOptions& frame, bool quiet) {
  eval::Dataset ds;
  try {
    ds = eval::ReadDataset(dir);
  } catch (const Error& e) {
    std::printf("%s\n", e.what());
    return 1;
  }
  int problems = 0;
  const auto problem = [&](const std::string& line) {
    std::printf("%s\n", line.c_str());
    ++problems;
  };
  const std::string manifest = (fs::path(ds.root.empty() ? "." : ds.root) / "dataset.json").string();
  if (!ds.has_manifest) {
    problem(manifest + ": missing (no up axis recorded: every run estimates it; write one with `ironkit dataset init`)");
  } else {
    const json j = json::parse(std::ifstream(manifest), nullptr, false);
    if (!ds.up) {
      bool every_scan_has_up = true;
      for (const eval::DatasetScan& s : ds.scans) every_scan_has_up = every_scan_has_up && s.up.has_value();
      if (!every_scan_has_up) problem(manifest + ": no \"up_axis\" (dataset or per scan): runs estimate it from the largest plane");
    }
    // Entries naming no scan of the folder.
    if (j.is_object() && j.contains("scans")) {
      std::vector<std::string> keys;
      if (j["scans"].is_array()) {
        for (const json& e : j["scans"])
          if (e.is_object() && (e.contains("file") || e.contains("name")))
            keys.push_back(e.contains("file") ? fs::path(e["file"].get<std::string>()).filename().string()
                                              : e["name"].get<std::string>());
      } else if (j["scans"].is_object()) {
        for (auto it = j["scans"].begin(); it != j["scans"].end(); ++it) keys.push_back(it.key());
      }
      for (const std::string& k : keys) {
        bool found = false;
        for (const eval::DatasetScan& s : ds.scans) found = found || k == s.name || k == fs::path(s.path).filename().string();
        if (!found) problem(manifest + ": scans entry '" + k + "' names no scan in the folder");
      }
    }
  }
  for (eval::DatasetScan& entry : ds.scans) {
    if (!frame.intrinsics.empty()) entry.frame.intrinsics = frame.intrinsics;
    if (frame.depth_scale > 0) entry.frame.depth_scale = frame.depth_scale;
    if (entry.robot_from_scan) {
      const Eigen::Matrix3d r = entry.robot_from_scan->linear();
      if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-3 || std::abs(r.determinant() - 1) > 1e-3)
        problem(manifest + ": robot_from_scan of " + entry.name + " is not a rigid transform (rotation not orthonormal)");
    }
    Scan scan;
    try {
      scan = ReadScan(entry.path, entry.frame);
    } catch (const std::exception& e) {  // ironkit's errors, and std::filesystem's (a symlink loop)
      const std::string what = e.what();
      problem(what.rfind(entry.path, 0) == 0 ? what : entry.path + ": " + what);
      continue;
    }
    eval::LabelOptions label_options;
    if (ds.label_field) label_options.field = *ds.label_field;
    const eval::Labels labels = eval::LoadLabels(scan, entry, label_options);
    if (labels.status != eval::LabelStatus::kOk) {
      problem(labels.message + " [" + eval::ToString(labels.status) + "]");
    } else if (labels.count() == 0) {  // a flat garment is fine: a note, not a problem
      std::printf("note: %s: labels (%s) mark no vertex as wrinkle\n", entry.path.c_str(), labels.source.c_str());
    }
    if (const std::vector<double>* g = scan.property("garment")) {
      if (g->size() != scan.input_vertex_count)
        problem(entry.path + ": property 'garment' has " + std::to_string(g->size()) + " values for " +
                std::to_string(scan.input_vertex_count) + " vertices");
    }
    if (!quiet)
      std::fprintf(stderr, "%s: %zu points, labels %s (%zu vertices)\n", entry.path.c_str(), scan.size(),
                   labels.status == eval::LabelStatus::kOk ? labels.source.c_str() : eval::ToString(labels.status),
                   labels.count());
  }
  std::fprintf(stderr, "%s: %zu scans, %d problem%s\n", dir.c_str(), ds.scans.size(), problems, problems == 1 ? "" : "s");
  return problems == 0 ? 0 : 1;
}

// The files that make up a scan (a frame: depth, colour, intrinsics; labels; a mask's grid).
std::vector<fs::path> ScanFiles(const fs::path& scan) {
  std::vector<fs::path> files{scan};
  const std::string name = ScanName(scan.string());
  const fs::path dir = scan.parent_path();
  std::vector<std::string> sidecars{".labels.txt", ".labels.png", ".result.json"};
  if (IsDepthFramePath(scan.string())) {
    const FramePaths f = ResolveFramePaths(scan.string());
    files = {f.depth};
    if (!f.color.empty()) files.push_back(f.color);
    sidecars.push_back(".intrinsics.json");
  }
  for (const std::string& s : sidecars)
    if (fs::exists(dir / (name + s))) files.push_back(dir / (name + s));
  return files;
}

json Rounded(const Eigen::Vector3d& v) {
  return json::array({std::round(v.x() * 1000) / 1000, std::round(v.y() * 1000) / 1000, std::round(v.z() * 1000) / 1000});
}

int Init(const std::string& dir, std::vector<std::string> scans, const DepthFrameOptions& frame, bool force) {
  fs::create_directories(dir);
  const fs::path manifest = fs::path(dir) / "dataset.json";
  if (fs::exists(manifest) && !force) throw FileError(manifest.string(), "exists (--force to overwrite)");
  if (scans.empty()) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string p = e.path().string();
      const std::string ext = e.path().extension().string();
      std::error_code ec;  // a symlink loop: not a regular file (is_regular_file() would throw)
      if (e.is_regular_file(ec) && (ext == ".ply" || ext == ".pcd" || IsDepthFrameFile(p))) scans.push_back(p);
    }
    std::sort(scans.begin(), scans.end());
    if (scans.empty()) throw FileError(dir, "no scans given and none in the folder (*.ply, *.pcd, *.depth.png)");
  }
  // Two scans of one name would land on one file in DIR and one manifest entry: refused
  // before anything is copied (issue 27).
  std::map<std::string, std::string> by_name;
  for (const std::string& given : scans) {
    const std::string name = ScanName(given);
    const auto [it, inserted] = by_name.emplace(name, given);
    std::error_code ec;
    if (!inserted && !fs::equivalent(it->second, given, ec))
      throw FileError(given, "has the same scan name '" + EscapeInvalidUtf8(name, true) + "' as " + it->second +
                                 ": a dataset names each scan once (rename one of them)");
  }
  json entries = json::array();
  std::vector<Eigen::Vector3d> ups;
  for (const std::string& given : scans) {
    fs::path scan(given);
    if (!fs::exists(scan)) throw FileError(given, "no such file");
    if (IsDepthFramePath(given)) scan = ResolveFramePaths(given).depth;
    // Scans outside DIR are copied in with their sidecars (a dataset is one folder). A plain
    // depth image (e.g. CloPeMa's cloD01158.png) becomes NAME.depth.png: a folder lists frames
    // by that name.
    const bool plain_image = IsDepthFramePath(scan.string()) && !IsDepthFrameFile(scan.string());
    const fs::path depth_name =
        plain_image ? fs::path(ScanName(scan.string()) + ".depth" + scan.extension().string()) : scan.filename();
    if (plain_image || fs::weakly_canonical(scan.parent_path()) != fs::weakly_canonical(dir)) {
      for (const fs::path& f : ScanFiles(scan)) {
        const fs::path target = fs::path(dir) / (f == scan ? depth_name : f.filename());
        if (fs::exists(target) && fs::equivalent(f, target)) continue;
        fs::copy_file(f, target, fs::copy_options::overwrite_existing);
        std::printf("copied %s -> %s\n", f.string().c_str(), target.string().c_str());
      }
      scan = fs::path(dir) / depth_name;
    }
    DepthFrameOptions read = frame;
    if (read.intrinsics.empty() && IsDepthFramePath(scan.string()) && !fs::exists(ResolveFramePaths(scan.string()).intrinsics))
      throw FileError(scan.string(), "a depth frame without NAME.intrinsics.json: give --intrinsics FILE|default");
    const Scan s = ReadScan(scan.string(), read);
    PlaneOptions plane;
    const UpAxisResult estimate = EstimateUpFromEvidence(s, plane);
    const Eigen::Vector3d up = estimate.up;
    ups.push_back(up);
    const bool z_up = estimate.source == "z_up_prior";
    json entry = {{"file", EscapeInvalidUtf8(scan.filename().string())},
                  {"up_axis", Rounded(up)},
                  {"sensor", z_up ? "z-up frame: up is +z (the sensor position is not used)"
                                  : "camera frame: the sensor at the origin looks down at the board; up points toward it"},
                  {"up_evidence", estimate.source},
                  {"garment", ""},
                  {"wrinkles", nullptr}};
    entries.push_back(entry);
    std::printf("%s: up axis guessed %s (%s, evidence: %s)\n", scan.string().c_str(), Rounded(up).dump().c_str(),
                z_up ? "z-up frame" : "camera frame, sensor side", estimate.source.c_str());
  }
  // One dataset up axis when every scan agrees within 10 degrees; else per scan only.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& u : ups) mean += u;
  mean.normalize();
  bool agree = true;
  for (const Eigen::Vector3d& u : ups) agree = agree && u.dot(mean) >= std::cos(10.0 * 3.14159265358979323846 / 180.0);
  json j = {{"description", "made by `ironkit dataset init`; fill in garment/wrinkles, check up_axis"}};
  if (agree) {
    j["up_axis"] = Rounded(mean);
    for (json& e : entries) e.erase("up_axis");
  }
  j["up_axis_source"] = "guessed by `ironkit dataset init` (perception/up_axis.h: the planes' direction, signed by "
                        "each scan's evidence, see up_evidence; the sensor side in camera frames)";
  if (!frame.intrinsics.empty()) {
    std::string k = frame.intrinsics;
    if (k != "default") {
      const fs::path target = fs::path(dir) / fs::path(k).filename();
      if (fs::weakly_canonical(k) != fs::weakly_canonical(target)) fs::copy_file(k, target, fs::copy_options::overwrite_existing);
      k = target.filename().string();
    }
    j["intrinsics"] = k;
  }
  if (frame.depth_scale > 0) j["depth_scale"] = frame.depth_scale;
  j["scans"] = entries;
  std::ofstream out(manifest);
  if (!out) throw FileError(manifest.string(), "cannot open for writing");
  out << j.dump(2) << "\n";
  std::printf("%s: %zu scans%s\n", manifest.string().c_str(), entries.size(),
              agree ? ", one up axis" : ", up axes differ: recorded per scan");
  return 0;
}

}  // namespace

int RunDataset(int argc, char** argv) {
  CLI::App app{"Assemble a dataset for `ironkit eval` (format: datasets/README.md).\n"
               "  ironkit dataset check DIR          one line per problem on stdout; exit 1 when any\n"
               "  ironkit dataset init DIR [SCANS]   write DIR/dataset.json (scans outside DIR are copied in)",
               "ironkit dataset"};
  app.require_subcommand(1);
  bool quiet = false, progress = false, force = false;
  std::string dir;
  std::vector<std::string> scans;
  DepthFrameOptions frame;
  CLI::App* check = app.add_subcommand("check", "validate DIR: scans readable, labels present and of the right length "
                                                "or grid, dataset.json frames and up axis, garment ground truth");
  check->add_option("DIR", dir, "dataset folder")->required();
  AddFrameOptions(*check, frame);
  check->add_flag("-q,--quiet", quiet, "problems only");
  CLI::App* init = app.add_subcommand("init", "write DIR/dataset.json for SCANS (default: the scans in DIR), "
                                              "up axis and sensor side guessed from each scan's largest plane");
  init->add_option("DIR", dir, "dataset folder (created)")->required();
  init->add_option("SCANS", scans, "scans or frames (copied into DIR when elsewhere)");
  AddFrameOptions(*init, frame);
  init->add_flag("--force", force, "overwrite an existing dataset.json");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress); rc >= 0) return rc;
  if (check->parsed()) return Check(dir, frame, quiet);
  return Init(dir, scans, frame, force);
}

}  // namespace ironkit::cli
