#include "synth/dataset.h"

#include <algorithm>
#include <cstdio>
#include <limits>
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
double Round(double v, double scale = 1e4) { return std::round(v * scale) / scale; }

nlohmann::json PatternJson(const Pattern& p) {
  nlohmann::json j;
  j["kind"] = ToString(p.kind);
  if (p.kind == Pattern::Kind::kSolid) return j;
  nlohmann::json colors = nlohmann::json::array();
  for (const Rgb& c : p.colors) colors.push_back(Color(c));
  j["colors_rgb"] = colors;
  j["period_m"] = Round(p.period);
  return j;
}

// What a household scene holds (walls, furniture, objects, patterns, sensor) for dataset.json.
void AddSceneJson(const Scene& s, nlohmann::json* e) {
  (*e)["garment_pattern"] = PatternJson(s.garment_pattern);
  (*e)["cover_pattern"] = PatternJson(s.cover_pattern);
  nlohmann::json walls = nlohmann::json::array();
  for (const Wall& w : s.walls)
    walls.push_back({{"side", w.side}, {"distance_m", Round(w.distance)}, {"color_rgb", Color(w.color)}});
  (*e)["walls"] = walls;
  nlohmann::json objects = nlohmann::json::array();
  for (const SceneObject& o : s.objects)
    objects.push_back({{"kind", ToString(o.kind)}, {"top_z_m", Round(o.top_z)}, {"on_board", o.on_board}});
  (*e)["objects"] = objects;
  const Eigen::Isometry3d board_from_scan = s.BoardFromScan();
  const Vec3d eye = board_from_scan.translation(), axis = board_from_scan.rotation().col(2);
  (*e)["sensor"] = {{"height_above_board_m", Round(eye.z())},
                    {"look_down_deg", Round(std::asin(std::clamp(-axis.z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846, 100)}};
}

// The scene's export plan unless the options force one.
void ResolveExports(const DatasetOptions& o, const Scene& s, bool* up, bool* color) {
  *up = o.up_axis == "plan" ? s.export_up : o.up_axis == "record";
  *color = o.color == "plan" ? s.export_color : o.color == "yes";
}

void AddGarmentJson(const Scene& s, nlohmann::json* e) {
  (*e)["garment"] = ToString(s.garment_type);
  (*e)["color_name"] = s.color_name;
  (*e)["color_rgb"] = Color(s.garment_color);
  (*e)["board_cover_rgb"] = Color(s.board.cover_color);
  (*e)["wrinkles"] = static_cast<int>(s.wrinkles.size());
  if (s.structure.empty()) return;
  (*e)["garment_style"] = s.garment_style;
  (*e)["support"] = s.support;
  (*e)["layer_thickness_m"] = Round(s.layer_thickness, 1e6);
  nlohmann::json parts = nlohmann::json::array();
  for (const GarmentPart& p : s.structure) {
    nlohmann::json q{{"name", p.name}, {"kind", ToString(p.kind)}};
    if (p.kind == StructureKind::kLayer) {
      q["layers"] = p.layers;
      q["step_m"] = Round(p.layers * s.layer_thickness, 1e6);
      if (p.seam_inset >= 0) q["seam_height_m"] = Round(p.height, 1e6);
    } else {
      q["height_m"] = Round(p.height, 1e6);
      q["width_m"] = Round(p.width, 1e6);
    }
    parts.push_back(q);
  }
  (*e)["structure"] = parts;
}

// The labelling rule, stated once for every synthetic dataset (scans and frames).
std::string SyntheticLabelRule(const LabelOptions& l) {
  char buf[640];
  std::snprintf(buf, sizeof(buf),
                "synthetic, rule: a garment vertex on the board top is labelled wrinkle w when the cloth's height "
                "above its unwrinkled surface (which includes layers, seams, buttons and hems) is >= %.2f x the "
                "current peak of wrinkle w (the wrinkle owning that cell: the largest generated relief there); a "
                "wrinkle whose peak is below %.1f mm is not labelled. Layers, seams, hems, buttons and the garment's "
                "edges are never labelled (vertex property 'structure' tells them where present)",
                l.label_fraction, 1000.0 * l.min_wrinkle_height);
  return buf;
}

void AddSurfaceCounts(const std::vector<double>& surface, nlohmann::json* e) {
  std::size_t counts[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (double v : surface) ++counts[std::clamp(static_cast<int>(v), 0, 7)];
  nlohmann::json c;
  for (int k = 0; k < 8; ++k) c[ToString(static_cast<Surface>(k))] = counts[k];
  (*e)["surface_vertices"] = c;
}

void AddCommonRecipe(const DatasetOptions& options, std::size_t count, nlohmann::json* j) {
  (*j)["format_version"] = 1;
  (*j)["preset"] = options.preset;
  (*j)["seed"] = options.seed;
  (*j)["first"] = options.first;
  (*j)["count"] = static_cast<int>(count);
  std::string cmd = "ironkit synth OUTDIR --preset " + options.preset + " --seed " +
                    std::to_string(options.seed) + " --count " + std::to_string(count);
  if (options.first) cmd += " --first " + std::to_string(options.first);
  if (options.points) cmd += " --points " + std::to_string(options.points);
  if (options.voxel > 0) cmd += " --voxel " + std::to_string(options.voxel);
  if (options.up_axis != "plan") cmd += " --up-axis " + options.up_axis;
  if (options.color != "plan") cmd += " --color " + options.color;
  if (!options.role.empty()) cmd += " --role " + options.role;
  (*j)["command"] = cmd;
  (*j)["role"] = options.ResolvedRole();
  if (options.up_axis != "plan") (*j)["up_axis_mode"] = options.up_axis;
  if (options.color != "plan") (*j)["color_mode"] = options.color;
}

const char* kSurfaceCodes = "surface: 0 none, 1 floor, 2 board, 3 leg, 4 garment, 5 wall, 6 furniture, 7 object on the board";
}  // namespace

std::string DatasetOptions::ResolvedRole() const {
  if (!role.empty()) return role;
  return preset == "tune" ? "tuning" : "development";
}

void DatasetOptions::Check() const {
  SceneOptions{preset, seed, 0}.Check();
  IRONKIT_CHECK(role.empty() || role == "development" || role == "tuning" || role == "held-out",
                "DatasetOptions.role = '", role, "' is invalid: must be development, tuning or held-out");
  IRONKIT_CHECK_OPTION(count >= 0 && count <= 10000, "DatasetOptions.count", count, "in [0, 10000]");
  IRONKIT_CHECK_OPTION(first >= 0, "DatasetOptions.first", first, ">= 0");
  IRONKIT_CHECK_OPTION(points == 0 || (points >= 1000 && points <= 100000000), "DatasetOptions.points",
                       points, "0 or in [1000, 1e8]");
  IRONKIT_CHECK_OPTION(voxel == 0 || (voxel >= 0.0005 && voxel <= 0.05), "DatasetOptions.voxel", voxel,
                       "0 or in [0.0005, 0.05] m");
  IRONKIT_CHECK_OPTION(threads >= 0, "DatasetOptions.threads", threads, ">= 0");
  IRONKIT_CHECK(up_axis == "plan" || up_axis == "record" || up_axis == "omit", "DatasetOptions.up_axis = '",
                up_axis, "' is invalid: must be plan, record or omit");
  IRONKIT_CHECK(color == "plan" || color == "yes" || color == "no", "DatasetOptions.color = '", color,
                "' is invalid: must be plan, yes or no");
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
  ResolveExports(options, out.scene, &out.up_recorded, &out.has_color);
  if (!out.has_color) out.scan.colors.clear();
  out.seconds = timer.Seconds();
  return out;
}

GeneratedFrame GenerateFrame(const DatasetOptions& options, int index) {
  options.Check();
  Timer timer;
  GeneratedFrame out;
  out.index = index;
  out.name = ScanFileName(options.preset, index);
  out.name.resize(out.name.size() - 4);  // no ".ply"
  out.scene = MakeScene(SceneOptions{options.preset, options.seed, index});
  out.frame = SimulateRgbdFrame(out.scene, options.Scanner());
  ResolveExports(options, out.scene, &out.up_recorded, &out.has_color);
  out.seconds = timer.Seconds();
  return out;
}

std::vector<std::uint8_t> FrameWrinkleMask(const RgbdFrame& f) {
  std::vector<std::uint8_t> m(f.depth.size(), 0);
  for (std::size_t i = 0; i < m.size(); ++i)
    if (f.depth[i] > 0 && f.label[i] > 0 && f.surface[i] == static_cast<std::uint8_t>(Surface::kGarment)) m[i] = 255;
  return m;
}

std::vector<std::uint8_t> FrameGarmentMask(const RgbdFrame& f) {
  std::vector<std::uint8_t> m(f.depth.size(), 0);
  for (std::size_t i = 0; i < m.size(); ++i)
    if (f.depth[i] > 0 && f.surface[i] == static_cast<std::uint8_t>(Surface::kGarment)) m[i] = 255;
  return m;
}

PlyMesh FrameToPlyMesh(const GeneratedFrame& g) {
  const RgbdFrame& f = g.frame;
  const CameraIntrinsics& K = f.intrinsics;
  PlyMesh mesh;
  const std::size_t n = f.depth.size();
  mesh.points.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const std::size_t i = f.Index(u, v);
      const double z = f.depth[i];
      mesh.points[i] = z > 0 ? Vec3f(static_cast<float>(z * (u - K.cx) / K.fx),
                                     static_cast<float>(z * (v - K.cy) / K.fy), static_cast<float>(z))
                             : Vec3f(nan, nan, nan);
    }
  if (g.has_color) mesh.colors = f.color;
  const std::vector<std::uint8_t> wrinkle = FrameWrinkleMask(f), garment = FrameGarmentMask(f);
  PlyProperty label{"label", PlyProperty::Type::kUChar, std::vector<double>(n)};
  PlyProperty gp{"garment", PlyProperty::Type::kUChar, std::vector<double>(n)};
  PlyProperty sp{"surface", PlyProperty::Type::kUChar, std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    label.values[i] = wrinkle[i] ? f.label[i] : 0;
    gp.values[i] = garment[i] ? 1 : 0;
    sp.values[i] = f.depth[i] > 0 ? f.surface[i] : 0;
  }
  mesh.properties = {label, gp, sp};
  return mesh;
}

std::string FrameIntrinsicsJson(const RgbdFrame& f) {
  nlohmann::json j;
  j["fx"] = f.intrinsics.fx;
  j["fy"] = f.intrinsics.fy;
  j["cx"] = f.intrinsics.cx;
  j["cy"] = f.intrinsics.cy;
  j["width"] = f.intrinsics.width;
  j["height"] = f.intrinsics.height;
  j["depth_scale"] = 0.001;
  return j.dump(2) + "\n";
}

PlyMesh ToPlyMesh(const Scan& scan) {
  PlyMesh mesh;
  mesh.points = scan.points;
  mesh.colors = scan.colors;
  mesh.normals = scan.normals;
  for (const char* name : {"label", "garment", "surface", "structure"}) {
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
  j["mode"] = options.points > 0 ? "dense_points" : "kinfu";
  j["points"] = options.points;
  const ScannerOptions scanner = options.Scanner();
  j["voxel"] = options.points > 0 ? 0.0 : scanner.voxel;
  AddCommonRecipe(options, scans.size(), &j);
  const bool household = options.preset == "household";
  bool all_up = true;
  for (const GeneratedScan& g : scans) all_up = all_up && g.up_recorded;
  j["frame"] = household ? "scan frame = the RGB-D camera (x right, y down, z forward) at the sweep's reference pose, "
                           "a random sensor pose per scan; the sensor is at the origin"
                         : "scan frame = the RGB-D camera (x right, y down, z forward) at the head's reference pose, as KinectFusion outputs";
  j["label_field"] = "label";
  j["garment_field"] = "garment";
  j["labels"] = SyntheticLabelRule(scanner.labels);
  j["label_rule"] =
      "label = 1-based wrinkle id (0 none): a garment vertex on the board top whose wrinkle "
      "height above the flat cloth is >= label_fraction x that wrinkle's current peak; a wrinkle "
      "whose peak is below min_wrinkle_height is not labelled";
  if (options.preset == "garments" || options.preset == "household") {
    j["structure_field"] = "structure";
    j["structure_codes"] = "structure: 0 body (or not garment), 1 layer (collar, placket, hem, pocket, waistband, "
                           "folded sleeve), 2 seam ridge, 3 button; only in scans whose garment has structure";
  }
  j["label_fraction"] = scanner.labels.label_fraction;
  j["min_wrinkle_height_m"] = scanner.labels.min_wrinkle_height;
  if (household) {
    j["surface_field"] = "surface";
    j["surface_codes"] = kSurfaceCodes;
    j["up_rule"] = "a scan's up axis and frames are recorded only where up_recorded is true; truth_up_axis and "
                   "truth_board_from_scan are the ground truth for every scan (not for the perception to read)";
  }
  if (!scans.empty() && all_up && !household) {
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
    for (const Wrinkle& w : s.wrinkles) {
      nlohmann::json wj{{"height_m", std::round(w.height * 1e6) / 1e6},
                        {"width_m", std::round(w.width * 1e6) / 1e6},
                        {"length_m", std::round(w.length * 1e6) / 1e6}};
      if (w.kind != "painted") {
        wj["kind"] = w.kind;
        wj["family"] = w.family;
      }
      wl.push_back(wj);
    }
    nlohmann::json e;
    e["file"] = g.file;
    e["index"] = g.index;
    e["preset"] = s.preset;
    e["seed"] = s.seed;
    AddGarmentJson(s, &e);
    e["wrinkle_list"] = wl;
    e["vertices"] = g.scan.input_vertex_count;
    e["garment_vertices"] = garment;
    e["labelled_vertices"] = labelled;
    if (g.up_recorded) {
      e["up_axis"] = Vec(g.info.up_in_scan);
      e["board_from_scan"] = Matrix(g.info.board_from_scan);
      e["robot_from_scan"] = Matrix(g.info.robot_from_scan);
    }
    if (household || !g.up_recorded || !g.has_color) {
      e["up_recorded"] = g.up_recorded;
      e["color"] = g.has_color;
      e["normals"] = s.household() && s.export_normals;
      e["truth_up_axis"] = Vec(g.info.up_in_scan);
      e["truth_board_from_scan"] = Matrix(g.info.board_from_scan);
    }
    if (household) {
      AddSceneJson(s, &e);
      if (const auto* sp = g.scan.property("surface")) AddSurfaceCounts(*sp, &e);
    }
    if (options.points == 0) e["missing_pixel_fraction"] = std::round(g.info.missing_pixel_fraction * 1e6) / 1e6;
    list.push_back(e);
  }
  j["scans"] = list;
  return j.dump(2) + "\n";
}

std::string FramesDatasetJson(const DatasetOptions& options, const std::vector<GeneratedFrame>& frames) {
  nlohmann::json j;
  j["generator"] = "ironkit synth --export frames";
  j["mode"] = "rgbd_frames";
  AddCommonRecipe(options, frames.size(), &j);
  j["command"] = j["command"].get<std::string>() + " --export frames";
  j["frame"] = "camera frame (x right, y down, z forward), the sensor at the origin: the same camera as the scan "
               "frame of the fused scan of the same preset, seed and index";
  j["files"] = "NAME.depth.png (16-bit, mm, 0 = no reading), NAME.color.png (8-bit RGB, registered; absent when "
               "color is false), NAME.intrinsics.json, NAME.labels.png (255 = wrinkle pixel), NAME.garment.png "
               "(255 = garment pixel); masks are 0 where the depth has no reading";
  const ScannerOptions scanner = options.Scanner();
  j["labels"] = SyntheticLabelRule(scanner.labels);
  j["label_rule"] = "as the fused scans: a garment pixel on the board top whose wrinkle height is >= label_fraction "
                    "x that wrinkle's peak, decided on the noise-free surface seen through the pixel";
  j["label_fraction"] = scanner.labels.label_fraction;
  j["min_wrinkle_height_m"] = scanner.labels.min_wrinkle_height;
  j["surface_codes"] = kSurfaceCodes;
  j["noise"] = {{"noise_a_m", scanner.noise_a}, {"noise_b_per_m", scanner.noise_b}, {"noise_scale", scanner.noise_scale},
                {"disparity_step_px", scanner.disparity_step_px}, {"baseline_m", scanner.baseline},
                {"projector_shadow", scanner.projector_shadow}, {"edge_dropout", scanner.edge_dropout},
                {"random_dropout", scanner.random_dropout}, {"color_shift_px", RgbdFrameOptions{}.color_shift_px}};
  nlohmann::json list = nlohmann::json::array();
  for (const GeneratedFrame& g : frames) {
    const Scene& s = g.scene;
    const RgbdFrame& f = g.frame;
    std::size_t valid = 0, hit = 0;
    std::vector<double> surface(f.depth.size(), 0.0);
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      hit += f.true_depth[i] > 0;
      if (f.depth[i] > 0) {
        ++valid;
        surface[i] = f.surface[i];
      }
    }
    const std::vector<std::uint8_t> wm = FrameWrinkleMask(f), gm = FrameGarmentMask(f);
    nlohmann::json e;
    e["file"] = g.name + ".depth.png";
    e["name"] = g.name;
    e["index"] = g.index;
    AddGarmentJson(s, &e);
    e["valid_pixels"] = valid;
    e["missing_pixel_fraction"] = hit ? Round(1.0 - static_cast<double>(valid) / hit, 1e6) : 0.0;
    e["garment_pixels"] = static_cast<std::size_t>(std::count(gm.begin(), gm.end(), 255));
    e["labelled_pixels"] = static_cast<std::size_t>(std::count(wm.begin(), wm.end(), 255));
    const Eigen::Isometry3d board_from_camera = f.board_from_camera;
    const Vec3d up = board_from_camera.rotation().transpose() * Vec3d::UnitZ();
    if (g.up_recorded) {
      e["up_axis"] = Vec(up);
      e["board_from_scan"] = Matrix(board_from_camera);
      e["robot_from_scan"] = Matrix(s.robot_from_board * board_from_camera);
    }
    e["up_recorded"] = g.up_recorded;
    e["color"] = g.has_color;
    e["truth_up_axis"] = Vec(up);
    e["truth_board_from_scan"] = Matrix(board_from_camera);
    if (s.household()) AddSceneJson(s, &e);
    AddSurfaceCounts(surface, &e);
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
    o.up_axis = j.value("up_axis_mode", std::string("plan"));
    o.color = j.value("color_mode", std::string("plan"));
    o.role = j.value("role", std::string());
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
