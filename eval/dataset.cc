#include "eval/dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/check.h"
#include "core/text.h"
#include "io/depth_frame.h"
#include "io/image_io.h"
#include "perception/grid.h"
#include "perception/options_json.h"
#include "perception/result_json.h"

namespace ironkit::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool IsScanFile(const fs::path& p) {
  const std::string ext = Lower(p.extension().string());
  return ext == ".ply" || ext == ".pcd" || IsDepthFrameFile(p.string());
}

// dataset.json "intrinsics" (a file relative to the dataset folder, or "default") and
// "depth_scale", for depth frames.
// @throws FileError naming the manifest (a wrong type or a depth scale out of range).
void ReadFrameKeys(const json& j, const fs::path& root, DepthFrameOptions& frame, const std::string& manifest) {
  if (j.contains("intrinsics")) {
    if (!j["intrinsics"].is_string())
      throw FileError(manifest, "\"intrinsics\" must be a file name or \"default\", got " + j["intrinsics"].dump());
    const std::string k = j["intrinsics"].get<std::string>();
    frame.intrinsics = k == "default" || fs::path(k).is_absolute() ? k : (root / k).string();
  }
  if (j.contains("depth_scale")) {
    const json& d = j["depth_scale"];
    if (!d.is_number() || !std::isfinite(d.get<double>()) || d.get<double>() < 0)
      throw FileError(manifest, "\"depth_scale\" must be a finite number >= 0 (metres per depth unit; 0 = the "
                                "intrinsics'), got " + d.dump());
    frame.depth_scale = d.get<double>();
  }
}

Eigen::Vector3d ParseUp(const json& j, const std::string& file) {
  if (j.is_array() && j.size() == 3 && j[0].is_number() && j[1].is_number() && j[2].is_number()) {
    const Eigen::Vector3d up(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
    // A length that overflows ([1e308, 1e308, 0]) is refused here, naming this file: normalized()
    // gave 0 0 0, which perception refused later without naming it (issue 27).
    if (up.allFinite() && std::isfinite(up.norm()) && up.norm() > 0) return up.normalized();
  } else if (j.is_string()) {
    std::string s = Lower(j.get<std::string>());
    double sign = 1.0;
    if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
      sign = s[0] == '-' ? -1.0 : 1.0;
      s = s.substr(1);
    }
    if (s == "x") return sign * Eigen::Vector3d::UnitX();
    if (s == "y") return sign * Eigen::Vector3d::UnitY();
    if (s == "z") return sign * Eigen::Vector3d::UnitZ();
  }
  throw FileError(file, "\"up\" must be [x,y,z] (finite, non-zero, of finite length) or one of \"+x\",\"-y\",\"z\"..., got " +
                            j.dump());
}

// dataset.json "scans" entries with "frame": scans kept outside the folder (real frames in
// ../shared, which the project never holds), resolved against "frames_root" (relative to the
// folder). Each must exist: an absent frame is an error naming it, never a silently smaller set.
void AddReferencedFrames(const json& j, const std::string& manifest, Dataset& ds) {
  if (!j.contains("scans") || !j["scans"].is_array()) return;
  const fs::path root(ds.root.empty() ? "." : ds.root);
  std::string frames_root = ".";
  try {
    if (j.contains("frames_root")) frames_root = j["frames_root"].get<std::string>();
  } catch (const json::exception&) {
    throw FileError(manifest, "\"frames_root\" must be a string (a folder relative to the dataset)");
  }
  const fs::path base = fs::path(frames_root).is_absolute() ? fs::path(frames_root) : root / frames_root;
  for (const json& meta : j["scans"]) {
    if (!meta.is_object() || !meta.contains("frame")) continue;
    if (!meta["frame"].is_string()) throw FileError(manifest, "a scan's \"frame\" must be a string");
    const fs::path frame = (base / meta["frame"].get<std::string>()).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(frame, ec))
      throw FileError(frame.string(), "absent: " + manifest + " references this frame (frames_root \"" +
                                          frames_root + "\"); the frames are not part of the project, "
                                          "put them there (e.g. ../shared beside the checkout)");
    DatasetScan s;
    s.name = meta.contains("name") && meta["name"].is_string() ? meta["name"].get<std::string>()
                                                                : ScanName(frame.string());
    s.path = frame.string();
    s.label_dir = root.string();
    s.external = true;
    for (const DatasetScan& other : ds.scans)
      if (other.name == s.name) throw FileError(manifest, "two scans are named \"" + s.name + "\"");
    ds.scans.push_back(s);
  }
}

}  // namespace

json ReadJsonFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not a JSON file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw FileError(path, std::string("malformed JSON: ") + e.what());
  }
}

const std::vector<std::string>& DatasetRoles() {
  static const std::vector<std::string> kRoles{"development", "tuning", "held-out"};
  return kRoles;
}

std::string DatasetRoleLine(const Dataset& dataset) {
  return dataset.role.empty() ? "not stated (no role in dataset.json)" : dataset.role;
}

Dataset ReadDataset(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileError(path, "no such file or folder");
  Dataset ds;
  if (fs::is_directory(path, ec)) {
    ds.root = path;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      // A scan-named entry whose status cannot be read (a symlink loop) is listed, so that
      // reading it is that scan's error and the other scans are still checked and evaluated;
      // a dangling symlink or a folder is not a scan file.
      std::error_code entry_ec;
      const bool regular = entry.is_regular_file(entry_ec);
      const bool unreadable = entry_ec && entry_ec != std::errc::no_such_file_or_directory;
      if ((regular || unreadable) && IsScanFile(entry.path())) {
        DatasetScan s;
        s.name = ScanName(entry.path().string());
        s.path = entry.path().string();
        ds.scans.push_back(s);
      }
    }
    if (ec) throw FileError(path, "cannot list folder: " + ec.message());
  } else {
    if (!IsScanFile(path) && !IsDepthFramePath(path))
      throw FileError(path, "not a folder and not a .ply/.pcd scan or a depth frame (.depth.png, .intrinsics.json)");
    ds.root = fs::path(path).parent_path().string();
    DatasetScan s;
    s.name = ScanName(path);
    s.path = path;
    ds.scans.push_back(s);
  }
  const auto by_path = [](const DatasetScan& a, const DatasetScan& b) { return a.path < b.path; };
  std::sort(ds.scans.begin(), ds.scans.end(), by_path);
  ds.name = fs::path(ds.root.empty() ? "." : ds.root).lexically_normal().filename().string();
  if (ds.name.empty()) ds.name = fs::absolute(ds.root).lexically_normal().parent_path().filename().string();
  const auto no_scans = [&] {
    return FileError(path, "no *.ply or *.pcd scans (nor *.depth.png frames) in this folder");
  };

  const std::string manifest = (fs::path(ds.root.empty() ? "." : ds.root) / "dataset.json").string();
  if (!fs::exists(manifest, ec)) {
    if (ds.scans.empty()) throw no_scans();
    return ds;
  }
  ds.has_manifest = true;
  json j = ReadJsonFile(manifest);
  if (!j.is_object()) throw FileError(manifest, "top level must be a JSON object");
  if (fs::is_directory(path, ec)) AddReferencedFrames(j, manifest, ds);
  if (ds.scans.empty()) throw no_scans();
  std::sort(ds.scans.begin(), ds.scans.end(), by_path);
  try {
    if (j.contains("up")) ds.up = ParseUp(j["up"], manifest);
    else if (j.contains("up_axis")) ds.up = ParseUp(j["up_axis"], manifest);
    if (j.contains("robot_from_scan"))
      ds.robot_from_scan = IsometryFromJson(j["robot_from_scan"]);
    if (j.contains("label_field")) ds.label_field = j["label_field"].get<std::string>();
    if (j.contains("role")) {
      ds.role = j["role"].get<std::string>();
      const std::vector<std::string>& roles = DatasetRoles();
      if (std::find(roles.begin(), roles.end(), ds.role) == roles.end())
        throw FileError(manifest, "role '" + ds.role + "' is not one of development, tuning, held-out");
    }
    const fs::path root(ds.root.empty() ? "." : ds.root);
    ReadFrameKeys(j, root, ds.frame, manifest);
    for (DatasetScan& s : ds.scans) s.frame = ds.frame;
    if (j.contains("scans")) {
      const json& scans = j["scans"];
      auto match = [&](const std::string& key, const json& meta) {
        for (DatasetScan& s : ds.scans) {
          const fs::path p(s.path);
          // dataset init writes names that are not UTF-8 with \xHH escapes (core/text.h)
          if (key != p.filename().string() && key != s.name && key != EscapeInvalidUtf8(p.filename().string()) &&
              key != EscapeInvalidUtf8(s.name))
            continue;
          s.metadata_json = meta.dump();
          if (!meta.is_object()) continue;
          if (meta.contains("up")) s.up = ParseUp(meta["up"], manifest);
          else if (meta.contains("up_axis")) s.up = ParseUp(meta["up_axis"], manifest);
          if (meta.contains("robot_from_scan"))
            s.robot_from_scan = IsometryFromJson(meta["robot_from_scan"]);
          ReadFrameKeys(meta, root, s.frame, manifest);
        }
      };
      if (scans.is_array()) {
        for (const json& meta : scans) {
          if (!meta.is_object()) continue;
          if (meta.contains("frame"))
            match(meta.contains("name") ? meta["name"].get<std::string>() : ScanName(meta["frame"].get<std::string>()), meta);
          else if (meta.contains("file")) match(fs::path(meta["file"].get<std::string>()).filename().string(), meta);
          else if (meta.contains("name")) match(meta["name"].get<std::string>(), meta);
        }
      } else if (scans.is_object()) {
        for (auto it = scans.begin(); it != scans.end(); ++it) match(it.key(), it.value());
      }
      j.erase("scans");
    }
    // Each scan's effective frames: its own entry's, else the dataset's.
    for (DatasetScan& s : ds.scans) {
      if (!s.up) s.up = ds.up;
      if (!s.robot_from_scan) s.robot_from_scan = ds.robot_from_scan;
    }
  } catch (const json::exception& e) {
    throw FileError(manifest, std::string("unexpected value: ") + e.what());
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    throw FileError(manifest, e.what());
  }
  ds.manifest_json = j.dump();
  return ds;
}

void LabelOptions::Check() const {
  IRONKIT_CHECK_OPTION(!field.empty(), "LabelOptions.field", "\"\"", "a property name");
  // The readers keep x, y, z as the points (vertices dropped as NaN/far have none), never as
  // a per-vertex property, so a label field of that name could only report "no labels".
  IRONKIT_CHECK_OPTION(field != "x" && field != "y" && field != "z", "LabelOptions.field", "\"" + field + "\"",
                       "a label property, not a coordinate");
  IRONKIT_CHECK_OPTION(png_max_height > png_min_height, "LabelOptions.png_max_height",
                       png_max_height, "> png_min_height");
}

const char* ToString(LabelStatus status) {
  switch (status) {
    case LabelStatus::kOk: return "ok";
    case LabelStatus::kNoLabels: return "no_labels";
    case LabelStatus::kWrongLength: return "labels_wrong_length";
    case LabelStatus::kUnreadable: return "labels_unreadable";
  }
  return "?";
}

std::size_t Labels::count() const {
  return static_cast<std::size_t>(std::count_if(per_vertex.begin(), per_vertex.end(),
                                                [](std::uint8_t v) { return v != 0; }));
}

std::vector<std::int64_t> ReadLabelsText(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not a labels file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::vector<std::int64_t> values;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string token;
    while (ls >> token) {
      std::size_t used = 0;
      std::int64_t v = 0;
      try {
        v = std::stoll(token, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != token.size())
        throw FileError(path, "line " + std::to_string(line_no) + ": '" + token +
                                  "' is not an integer label");
      values.push_back(v);
    }
  }
  return values;
}

namespace {

ImageGrid ReadGridJson(const std::string& path) {
  json j = ReadJsonFile(path);
  try {
    return GridFromJson(j.contains("grid") ? j["grid"] : j);
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
}

}  // namespace

Labels LabelsFromMask(const Scan& scan, const std::string& png, const std::string& grid_json,
                      const LabelOptions& options) {
  Labels labels;
  labels.source = "png:" + fs::path(png).filename().string();
  ImageGrid grid;
  cv::Mat mask;
  try {
    if (!fs::exists(grid_json)) throw FileError(grid_json, "missing: a label mask needs the grid "
                                                           "recorded by `ironkit perceive`");
    grid = ReadGridJson(grid_json);
    mask = ReadImage(png, /*color=*/false);
  } catch (const Error& e) {
    labels.status = LabelStatus::kUnreadable;
    labels.message = e.what();
    return labels;
  }
  if (mask.cols != grid.cols || mask.rows != grid.rows) {
    labels.status = LabelStatus::kWrongLength;
    labels.message = png + ": mask is " + std::to_string(mask.cols) + "x" +
                     std::to_string(mask.rows) + " px but the grid in " + grid_json + " is " +
                     std::to_string(grid.cols) + "x" + std::to_string(grid.rows);
    return labels;
  }
  labels.per_vertex.assign(scan.input_vertex_count, 0);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3d p_board = grid.board_from_scan * scan.points[i].cast<double>();
    if (p_board.z() < options.png_min_height || p_board.z() > options.png_max_height) continue;
    const Eigen::Vector2i px = grid.PixelOf(p_board.x(), p_board.y());
    if (!grid.Contains(px.x(), px.y())) continue;
    if (mask.at<std::uint8_t>(px.y(), px.x()) != 0) labels.per_vertex[scan.input_index[i]] = 1;
  }
  labels.status = LabelStatus::kOk;
  return labels;
}

std::string PngText(const std::string& png, const std::string& keyword) {
  std::ifstream in(png, std::ios::binary);
  char signature[8];
  if (!in.read(signature, 8) || std::string(signature, 8) != std::string("\x89PNG\r\n\x1a\n", 8)) return "";
  for (;;) {
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) return "";
    const std::uint32_t length = (std::uint32_t{head[0]} << 24) | (std::uint32_t{head[1]} << 16) |
                                 (std::uint32_t{head[2]} << 8) | std::uint32_t{head[3]};
    const std::string type(reinterpret_cast<char*>(head) + 4, 4);
    if (type == "IEND" || length > (1u << 24)) return "";
    if (type != "tEXt") {
      in.seekg(static_cast<std::streamoff>(length) + 4, std::ios::cur);
      continue;
    }
    std::string body(length, '\0');
    if (!in.read(body.data(), length)) return "";
    in.seekg(4, std::ios::cur);  // CRC
    const std::size_t nul = body.find('\0');
    if (nul != std::string::npos && body.substr(0, nul) == keyword) return body.substr(nul + 1);
  }
}

namespace {

// A label image with one pixel per input vertex (pixel (u, v) is vertex v * width + u): a
// vertex label image (region_image: value = region id, its provenance in a tEXt chunk) or a
// depth frame's per-pixel mask (0 / non-zero).
Labels PerPixelLabels(const Scan& scan, const std::string& png, bool region_image) {
  Labels labels;
  labels.source = (region_image ? "vertex_png:" : "png-frame:") + fs::path(png).filename().string();
  cv::Mat image;
  try {
    image = ReadImage(png, /*color=*/false);
  } catch (const Error& e) {
    labels.status = LabelStatus::kUnreadable;
    labels.message = e.what();
    return labels;
  }
  const bool grey8 = image.type() == CV_8U;
  if (!grey8 || static_cast<std::size_t>(image.total()) != scan.input_vertex_count) {
    labels.status = grey8 ? LabelStatus::kWrongLength : LabelStatus::kUnreadable;
    const std::string size = std::to_string(image.cols) + "x" + std::to_string(image.rows);
    labels.message =
        region_image ? png + ": vertex label image is " + size + (grey8 ? "" : " but not 8-bit grey") + " (" +
                           std::to_string(image.total()) + " px) but the scan has " +
                           std::to_string(scan.input_vertex_count) + " vertices"
                     : png + ": a per-pixel frame mask of " + size + " px" + (grey8 ? "" : ", not 8-bit grey,") +
                           " but the frame has " + std::to_string(scan.input_vertex_count) +
                           " pixels (a top-view mask needs its NAME.result.json beside it)";
    return labels;
  }
  labels.per_vertex.assign(scan.input_vertex_count, 0);
  if (region_image) labels.region_ids.assign(scan.input_vertex_count, 0);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const std::uint8_t v = image.at<std::uint8_t>(r, c);
      const std::size_t i = static_cast<std::size_t>(r) * image.cols + c;
      labels.per_vertex[i] = v != 0;
      if (region_image) labels.region_ids[i] = v;
    }
  }
  if (region_image) labels.provenance = PngText(png, "ironkit:label-start");
  labels.status = LabelStatus::kOk;
  return labels;
}

// A depth frame's per-pixel mask.
Labels FrameMaskLabels(const Scan& scan, const std::string& png) { return PerPixelLabels(scan, png, false); }

}  // namespace

Labels LabelsFromVertexImage(const Scan& scan, const std::string& png) { return PerPixelLabels(scan, png, true); }

namespace {

// A labels.txt header comment "# label-start: ..." (written by `label --import`).
std::string TextProvenance(const std::string& txt) {
  std::ifstream in(txt);
  std::string line;
  const std::string key = "# label-start:";
  for (int n = 0; n < 5 && std::getline(in, line); ++n)
    if (line.rfind(key, 0) == 0) {
      const std::size_t b = line.find_first_not_of(" \t", key.size()), e = line.find_last_not_of(" \t\r");
      return b == std::string::npos ? "" : line.substr(b, e - b + 1);
    }
  return "";
}

}  // namespace

Labels LoadLabels(const Scan& scan, const DatasetScan& entry, const LabelOptions& options) {
  Labels labels = LoadLabelsFrom(scan, entry, options);
  if (labels.status == LabelStatus::kOk && labels.provenance.empty()) {
    // dataset.json's word for this scan's labels, when the files do not say.
    const json meta = json::parse(entry.metadata_json, nullptr, /*allow_exceptions=*/false);
    if (meta.is_object() && meta.contains("label_provenance") && meta["label_provenance"].is_string())
      labels.provenance = meta["label_provenance"].get<std::string>();
  }
  return labels;
}

Labels LoadLabelsFrom(const Scan& scan, const DatasetScan& entry, const LabelOptions& options) {
  options.Check();
  const fs::path dir = entry.label_dir.empty() ? fs::path(entry.path).parent_path() : fs::path(entry.label_dir);
  const std::string vertex_png = (dir / (entry.name + ".vertex_labels.png")).string();
  const std::string txt = (dir / (entry.name + ".labels.txt")).string();
  const std::string png = (dir / (entry.name + ".labels.png")).string();
  const std::string grid = (dir / (entry.name + ".result.json")).string();
  std::error_code ec;
  Labels labels;
  if (fs::exists(txt, ec)) {
    labels.source = "file:" + fs::path(txt).filename().string();
    std::vector<std::int64_t> values;
    try {
      values = ReadLabelsText(txt);
    } catch (const Error& e) {
      labels.status = LabelStatus::kUnreadable;
      labels.message = e.what();
      return labels;
    }
    if (values.size() != scan.input_vertex_count) {
      labels.status = LabelStatus::kWrongLength;
      labels.message = txt + ": " + std::to_string(values.size()) + " labels but the scan has " +
                       std::to_string(scan.input_vertex_count) + " vertices";
      return labels;
    }
    labels.per_vertex.resize(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) labels.per_vertex[i] = values[i] != 0;
    labels.provenance = TextProvenance(txt);
    labels.status = LabelStatus::kOk;
    return labels;
  }
  if (fs::exists(vertex_png, ec)) return LabelsFromVertexImage(scan, vertex_png);
  // One file name, two layouts (issue 27): beside a depth frame without NAME.result.json,
  // NAME.labels.png is the per-pixel mask of the frame (`synth --export frames`); else a top-view
  // mask over the grid recorded in NAME.result.json (`ironkit label`).
  if (fs::exists(png, ec) && IsDepthFrameFile(entry.path) && !fs::exists(grid, ec)) return FrameMaskLabels(scan, png);
  if (fs::exists(png, ec)) {
    Labels mask = LabelsFromMask(scan, png, grid, options);
    mask.provenance = PngText(png, "ironkit:label-start");
    return mask;
  }
  if (const std::vector<double>* prop = scan.property(options.field)) {
    labels.source = "property:" + options.field;
    if (prop->size() != scan.input_vertex_count) {
      labels.status = LabelStatus::kWrongLength;
      labels.message = entry.path + ": property '" + options.field + "' has " +
                       std::to_string(prop->size()) + " values for " +
                       std::to_string(scan.input_vertex_count) + " vertices";
      return labels;
    }
    labels.per_vertex.resize(prop->size());
    for (std::size_t i = 0; i < prop->size(); ++i)
      labels.per_vertex[i] = std::isfinite((*prop)[i]) && (*prop)[i] != 0.0;
    labels.status = LabelStatus::kOk;
    return labels;
  }
  labels.status = LabelStatus::kNoLabels;
  labels.message = entry.path + ": no labels (no vertex property '" + options.field + "', no " +
                   fs::path(txt).filename().string() + ", no " + fs::path(vertex_png).filename().string() + ", no " +
                   fs::path(png).filename().string() + ")";
  return labels;
}

}  // namespace ironkit::eval
