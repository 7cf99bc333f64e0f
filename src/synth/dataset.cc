#include "synth/dataset.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "core/timer.h"

namespace ironkit::synth {
namespace {
nlohmann::json Matrix(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(std::round(t.matrix()(r, c) * 1e9) / 1e9);
    rows.push_back(row);
  }
  return rows;
}
nlohmann::json Vec(const Vec3d& v) {
  return {std::round(v.x() * 1e9) / 1e9, std::round(v.y() * 1e9) / 1e9, std::round(v.z() * 1e9) / 1e9};
}
nlohmann::json Color(const Rgb& c) { return {c[0], c[1], c[2]}; }
}  // namespace

void DatasetOptions::Check() const {
  SceneOptions{preset, seed, 0}.Check();
  IRONKIT_CHECK_OPTION(count >= 0 && count <= 10000, "DatasetOptions.count", count, "in [0, 10000]");
  IRONKIT_CHECK_OPTION(first >= 0, "DatasetOptions.first", first, ">= 0");
  IRONKIT_CHECK_OPTION(points == 0 || (points >= 1000 && points <= 100000000), "DatasetOptions.points",
                       points, "0 or in [1000, 1e8]");
  IRONKIT_CHECK_OPTION(voxel == 0 || (voxel >= 0.0005 && voxel <= 0.05), "DatasetOptions.voxel", voxel,
                       "0 or in [0.0005, 0.05] m");
  IRONKIT_CHECK_OPTION(threads >= 0, "DatasetOptions.threads", threads, ">= 0");
}

int DatasetOptions::ResolvedCount() const { return count > 0 ? count : PresetDefaultCount(preset); }

ScannerOptions DatasetOptions::Scanner() const {
  ScannerOptions o = PresetScannerOptions(preset);
  if (voxel > 0) o.voxel = voxel;
  o.threads = threads;
  return o;
}

std::string ScanFileName(const std::string& preset, int index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "_%02d.ply", index);
  return preset + buf;
}

GeneratedScan GenerateScan(const DatasetOptions& options, int index) {
  options.Check();
  Timer timer;
  GeneratedScan out;
  out.index = index;
  out.file = ScanFileName(options.preset, index);
  out.scene = MakeScene(SceneOptions{options.preset, options.seed, index});
  const ScannerOptions scanner = options.Scanner();
  if (options.points > 0) {
    DenseOptions dense;
    dense.points = options.points;
    dense.labels = scanner.labels;
    out.scan = SampleDenseScene(out.scene, dense);
    out.info.board_from_scan = out.scene.BoardFromScan();
    out.info.robot_from_scan = out.scene.RobotFromScan();
    out.info.up_in_scan = out.scene.UpInScan();
  } else {
    out.info = SimulateKinfu(out.scene, scanner);
    out.scan = std::move(out.info.scan);
    out.info.scan = Scan{};
  }
  out.seconds = timer.Seconds();
  return out;
}

PlyMesh ToPlyMesh(const Scan& scan) {
  PlyMesh mesh;
  mesh.points = scan.points;
  mesh.colors = scan.colors;
  for (const char* name : {"label", "garment"}) {
    const std::vector<double>* values = scan.property(name);
    if (!values) continue;
    PlyProperty p;
    p.name = name;
    p.type = PlyProperty::Type::kUChar;
    // properties are per input vertex; generated scans map input vertex i to point i
    p.values.resize(scan.points.size());
    for (std::size_t i = 0; i < scan.points.size(); ++i)
      p.values[i] = (*values)[scan.input_index.empty() ? i : scan.input_index[i]];
    mesh.properties.push_back(std::move(p));
  }
  return mesh;
}

std::string DatasetJson(const DatasetOptions& options, const std::vector<GeneratedScan>& scans) {
  nlohmann::json j;
  j["generator"] = "ironkit synth";
  j["format_version"] = 1;
  j["preset"] = options.preset;
  j["seed"] = options.seed;
  j["first"] = options.first;
  j["count"] = static_cast<int>(scans.size());
  j["mode"] = options.points > 0 ? "dense_points" : "kinfu";
  j["points"] = options.points;
  const ScannerOptions scanner = options.Scanner();
  j["voxel"] = options.points > 0 ? 0.0 : scanner.voxel;
  std::string cmd = "ironkit synth OUTDIR --preset " + options.preset + " --seed " +
                    std::to_string(options.seed) + " --count " + std::to_string(scans.size());
  if (options.first) cmd += " --first " + std::to_string(options.first);
  if (options.points) cmd += " --points " + std::to_string(options.points);
  if (options.voxel > 0) cmd += " --voxel " + std::to_string(options.voxel);
  j["command"] = cmd;
  j["frame"] = "scan frame = the RGB-D camera (x right, y down, z forward) at the head's reference pose, as KinectFusion outputs";
  j["label_field"] = "label";
  j["garment_field"] = "garment";
  j["label_rule"] =
      "label = 1-based wrinkle id (0 none): a garment vertex on the board top whose wrinkle "
      "height above the flat cloth is >= label_fraction x that wrinkle's current peak; a wrinkle "
      "whose peak is below min_wrinkle_height is not labelled";
  j["label_fraction"] = scanner.labels.label_fraction;
  j["min_wrinkle_height_m"] = scanner.labels.min_wrinkle_height;
  if (!scans.empty()) {
    j["up_axis"] = Vec(scans.front().info.up_in_scan);
    j["robot_from_scan"] = Matrix(scans.front().info.robot_from_scan);
    j["board_from_scan"] = Matrix(scans.front().info.board_from_scan);
  }
  j["scanner"] = {{"width", scanner.intrinsics.width}, {"height", scanner.intrinsics.height},
                  {"fx", scanner.intrinsics.fx}, {"fy", scanner.intrinsics.fy},
                  {"cx", scanner.intrinsics.cx}, {"cy", scanner.intrinsics.cy},
                  {"frames", scanner.pan_steps * scanner.tilt_steps},
                  {"pan_span_deg", scanner.pan_span_deg}, {"tilt_span_deg", scanner.tilt_span_deg},
                  {"noise_scale", scanner.noise_scale}, {"truncation_voxels", scanner.truncation_voxels}};
  nlohmann::json list = nlohmann::json::array();
  for (const GeneratedScan& g : scans) {
    const Scene& s = g.scene;
    std::size_t garment = 0, labelled = 0;
    const auto* gp = g.scan.property("garment");
    const auto* lp = g.scan.property("label");
    for (std::size_t i = 0; gp && i < gp->size(); ++i) garment += (*gp)[i] != 0;
    for (std::size_t i = 0; lp && i < lp->size(); ++i) labelled += (*lp)[i] != 0;
    nlohmann::json wl = nlohmann::json::array();
    for (const Wrinkle& w : s.wrinkles)
      wl.push_back({{"height_m", std::round(w.height * 1e6) / 1e6},
                    {"width_m", std::round(w.width * 1e6) / 1e6},
                    {"length_m", std::round(w.length * 1e6) / 1e6}});
    nlohmann::json e;
    e["file"] = g.file;
    e["index"] = g.index;
    e["preset"] = s.preset;
    e["seed"] = s.seed;
    e["garment"] = ToString(s.garment_type);
    e["color_name"] = s.color_name;
    e["color_rgb"] = Color(s.garment_color);
    e["board_cover_rgb"] = Color(s.board.cover_color);
    e["wrinkles"] = static_cast<int>(s.wrinkles.size());
    e["wrinkle_list"] = wl;
    e["vertices"] = g.scan.input_vertex_count;
    e["garment_vertices"] = garment;
    e["labelled_vertices"] = labelled;
    e["up_axis"] = Vec(g.info.up_in_scan);
    e["board_from_scan"] = Matrix(g.info.board_from_scan);
    e["robot_from_scan"] = Matrix(g.info.robot_from_scan);
    if (options.points == 0) e["missing_pixel_fraction"] = std::round(g.info.missing_pixel_fraction * 1e6) / 1e6;
    list.push_back(e);
  }
  j["scans"] = list;
  return j.dump(2) + "\n";
}

DatasetOptions ReadDatasetRecipe(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw FileError(path, std::string("malformed JSON: ") + e.what());
  }
  DatasetOptions o;
  try {
    o.preset = j.at("preset").get<std::string>();
    o.seed = j.at("seed").get<std::uint64_t>();
    o.first = j.value("first", 0);
    o.count = j.value("count", 0);
    o.points = j.value("points", static_cast<std::size_t>(0));
    if (j.value("mode", std::string("kinfu")) == "kinfu") {
      const double v = j.value("voxel", 0.0);
      if (v != PresetScannerOptions(o.preset).voxel) o.voxel = v;
    }
  } catch (const std::exception& e) {
    throw FileError(path, std::string("not an ironkit synth recipe: ") + e.what());
  }
  return o;
}

}  // namespace ironkit::synth
