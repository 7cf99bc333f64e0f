#include "io/depth_frame.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "core/log.h"
#include "io/image_io.h"
#include "io/png_read.h"

namespace ironkit {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool IsImageExtension(const std::string& lower_name) {
  return EndsWith(lower_name, ".png") || EndsWith(lower_name, ".tif") || EndsWith(lower_name, ".tiff");
}

// Strips the last extension and then a ".depth"/".intrinsics" tag: "a.depth.png" -> "a".
std::string StripFrameTag(const std::string& filename) {
  std::string stem = fs::path(filename).stem().string();
  for (const char* tag : {".depth", ".intrinsics"}) {
    if (EndsWith(Lower(stem), tag)) return stem.substr(0, stem.size() - std::string(tag).size());
  }
  return stem;
}

double Number(const json& j, const char* key, const std::string& file, const std::string& where) {
  if (!j.contains(key)) throw FileError(file, where + "missing field \"" + key + "\"");
  if (!j[key].is_number() || !std::isfinite(j[key].get<double>()))
    throw FileError(file, where + "field \"" + key + "\" must be a finite number, got " + j[key].dump());
  return j[key].get<double>();
}

PinholeCamera ReadCamera(const json& j, const std::string& file, const std::string& where) {
  PinholeCamera c;
  c.fx = Number(j, "fx", file, where);
  c.fy = Number(j, "fy", file, where);
  c.cx = Number(j, "cx", file, where);
  c.cy = Number(j, "cy", file, where);
  const double w = Number(j, "width", file, where), h = Number(j, "height", file, where);
  if (!(w >= 1 && h >= 1 && w == std::floor(w) && h == std::floor(h) && w <= 1e5 && h <= 1e5))
    throw FileError(file, where + "width and height must be positive integers (got " + j["width"].dump() + ", " +
                              j["height"].dump() + ")");
  // Bounds that every real camera meets (issue 27): a focal length under a pixel or over 1e6
  // pixels, or a principal point far outside the image, turns the frame into points at infinity
  // or a plane too large to outline; they are errors in the file, not scenes.
  if (!(c.fx >= 1 && c.fx <= 1e6) || !(c.fy >= 1 && c.fy <= 1e6))
    throw FileError(file, where + "fx and fy must be focal lengths in [1, 1e6] pixels (got " + j["fx"].dump() + ", " +
                              j["fy"].dump() + ")");
  if (!(std::abs(c.cx - w / 2) <= 1.5 * w) || !(std::abs(c.cy - h / 2) <= 1.5 * h))
    throw FileError(file, where + "the principal point (cx, cy) = (" + j["cx"].dump() + ", " + j["cy"].dump() +
                              ") must lie within one image size of the " + j["width"].dump() + "x" +
                              j["height"].dump() + " image");
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  return c;
}

// 4 rows of 4 numbers, or 16 numbers (row-major); every entry finite.
Eigen::Matrix4d ReadMatrix4(const json& j, const std::string& file) {
  std::vector<double> v;
  bool shaped = j.is_array() && (j.size() == 16 || j.size() == 4);
  for (const json& row : j.is_array() ? j : json::array()) {
    if (!shaped) break;
    if (j.size() == 16) {
      shaped = row.is_number();
      if (shaped) v.push_back(row.get<double>());
      continue;
    }
    shaped = row.is_array() && row.size() == 4;
    for (const json& x : shaped ? row : json::array()) {
      shaped = shaped && x.is_number();
      if (shaped) v.push_back(x.get<double>());
    }
  }
  if (!shaped || v.size() != 16 || !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
    throw FileError(file, "\"color\".\"color_from_depth\" must be a 4x4 row-major matrix (4 rows of 4 finite numbers, "
                          "or 16 numbers), got " + j.dump());
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  return m;
}

}  // namespace

FrameIntrinsics KinectLikeIntrinsics() {
  FrameIntrinsics k;
  k.depth = PinholeCamera{525.0, 525.0, 319.5, 239.5, 640, 480};
  k.depth_scale = 0.001;
  k.source = "default";
  return k;
}

FrameIntrinsics ReadFrameIntrinsics(const std::string& path) {
  if (path == "default") return KinectLikeIntrinsics();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path, "is a directory, not an intrinsics JSON file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open intrinsics (a frame needs NAME.intrinsics.json or --intrinsics FILE|default)");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {  // json::exception, or a read error of the stream
    throw FileError(path, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw FileError(path, "intrinsics must be a JSON object");
  FrameIntrinsics k;
  k.source = path;
  k.depth = ReadCamera(j, path, "");
  if (j.contains("depth_scale")) {
    k.depth_scale = Number(j, "depth_scale", path, "");
    if (!(k.depth_scale > 0) || !std::isfinite(k.depth_scale))
      throw FileError(path, "\"depth_scale\" must be a finite number > 0, got " + j["depth_scale"].dump());
  }
  if (j.contains("distortion")) {
    const json& d = j["distortion"];
    if (!d.is_array()) throw FileError(path, "\"distortion\" must be an array of numbers, got " + d.dump());
    for (const json& x : d)
      if (!x.is_number() || x.get<double>() != 0.0) k.distortion_given = true;
  }
  if (j.contains("color")) {
    const json& c = j["color"];
    if (!c.is_object()) throw FileError(path, "\"color\" must be an object {fx,fy,cx,cy,width,height,color_from_depth}");
    k.color = ReadCamera(c, path, "\"color\": ");
    if (c.contains("color_from_depth")) k.color_from_depth = ReadMatrix4(c["color_from_depth"], path);
  }
  return k;
}

void DepthFrameOptions::Check() const {
  IRONKIT_CHECK_OPTION(depth_scale >= 0 && std::isfinite(depth_scale), "DepthFrameOptions.depth_scale", depth_scale,
                       ">= 0 (0 = from the intrinsics)");
}

bool IsDepthFramePath(const std::string& path) {
  const std::string name = Lower(fs::path(path).filename().string());
  return IsImageExtension(name) || EndsWith(name, ".intrinsics.json");
}

bool IsDepthFrameFile(const std::string& path) {
  const std::string name = Lower(fs::path(path).filename().string());
  return EndsWith(name, ".depth.png") || EndsWith(name, ".depth.tif") || EndsWith(name, ".depth.tiff");
}

std::string ScanName(const std::string& path) {
  const std::string filename = fs::path(path).filename().string();
  if (IsDepthFramePath(filename)) return StripFrameTag(filename);
  return fs::path(filename).stem().string();
}

FramePaths ResolveFramePaths(const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.parent_path();
  FramePaths f;
  f.name = StripFrameTag(p.filename().string());
  f.intrinsics = (dir / (f.name + ".intrinsics.json")).string();
  std::error_code ec;
  if (EndsWith(Lower(p.filename().string()), ".intrinsics.json")) {
    for (const char* ext : {".depth.png", ".depth.tif", ".depth.tiff"}) {
      const fs::path d = dir / (f.name + ext);
      if (fs::exists(d, ec)) {
        f.depth = d.string();
        break;
      }
    }
    if (f.depth.empty()) throw FileError(path, "no " + f.name + ".depth.png (or .depth.tif) beside these intrinsics");
  } else {
    f.depth = path;
  }
  const fs::path color = dir / (f.name + ".color.png");
  if (fs::exists(color, ec) && color != fs::path(f.depth)) f.color = color.string();
  return f;
}

Scan ReadDepthFrame(const std::string& path, const DepthFrameOptions& options) {
  options.Check();
  const FramePaths files = ResolveFramePaths(path);
  std::error_code ec;
  if (!fs::is_regular_file(files.depth, ec)) throw FileError(files.depth, "no such file");
  std::string intrinsics_file = options.intrinsics.empty() ? files.intrinsics : options.intrinsics;
  if (options.intrinsics.empty() && !fs::exists(intrinsics_file, ec))
    throw FileError(files.depth, "no intrinsics: expected " + fs::path(files.intrinsics).filename().string() +
                                     " beside it, or --intrinsics FILE (or 'default': fx=fy=525, cx=319.5, "
                                     "cy=239.5 at 640x480)");
  const FrameIntrinsics k = ReadFrameIntrinsics(intrinsics_file);
  const double scale = options.depth_scale > 0 ? options.depth_scale : k.depth_scale;
  if (k.distortion_given)
    log::Warning(k.source + ": lens distortion is ignored (the depth is taken as an undistorted pinhole image)");

  int w = 0, h = 0;
  const auto check_size = [&] {
    if (w != k.depth.width || h != k.depth.height)
      throw FileError(files.depth, "depth image is " + std::to_string(w) + "x" + std::to_string(h) + " but " +
                                       (k.source == "default" ? "the default intrinsics (--intrinsics default)" : k.source) +
                                       " gives " + std::to_string(k.depth.width) + "x" + std::to_string(k.depth.height));
  };
  // A PNG's size is compared with the intrinsics before anything is decoded or allocated.
  if (Lower(files.depth).size() >= 4 && EndsWith(Lower(files.depth), ".png")) {
    ReadPngHeaderSize(files.depth, w, h);
    check_size();
  }
  const std::vector<std::uint16_t> depth = ReadImageU16(files.depth, w, h);
  check_size();

  Scan scan;
  scan.source = files.depth;
  scan.input_vertex_count = depth.size();
  scan.points.reserve(depth.size());
  scan.input_index.reserve(depth.size());
  std::size_t readings = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::uint16_t d = depth[static_cast<std::size_t>(v) * w + u];
      if (d == 0) continue;
      ++readings;
      const double z = d * scale;
      const Eigen::Vector3f p(static_cast<float>((u - k.depth.cx) * z / k.depth.fx),
                              static_cast<float>((v - k.depth.cy) * z / k.depth.fy), static_cast<float>(z));
      if (!p.allFinite()) continue;  // dropped and counted, as the PLY/PCD readers do
      scan.points.push_back(p);
      scan.input_index.push_back(static_cast<std::uint32_t>(static_cast<std::size_t>(v) * w + u));
    }
  }
  scan.dropped_nonfinite = depth.size() - scan.points.size();
  if (readings == 0) throw FileError(files.depth, "no pixel has a depth reading (all zero)");
  if (scan.points.empty())
    throw FileError(files.depth, "no finite point: all " + std::to_string(readings) + " depth readings overflow with " +
                                     "depth_scale " + std::to_string(scale) + " m and the intrinsics of " + k.source);

  if (!files.color.empty()) {
    if (EndsWith(Lower(files.color), ".png")) {  // the colour camera's size, before decoding
      int cw = 0, ch = 0;
      ReadPngHeaderSize(files.color, cw, ch);
      const int want_w = k.color ? k.color->width : w, want_h = k.color ? k.color->height : h;
      if (cw != want_w || ch != want_h)
        throw FileError(files.color, "colour image is " + std::to_string(cw) + "x" + std::to_string(ch) + " but " +
                                         (k.color ? "the \"color\" intrinsics in " + k.source + " say "
                                                  : std::string("the depth is ")) +
                                         std::to_string(want_w) + "x" + std::to_string(want_h) +
                                         (k.color ? "" : " (a separate colour camera needs a \"color\" block in the intrinsics)"));
    }
    const cv::Mat bgr = ReadImage(files.color, /*color=*/true);
    scan.colors.resize(scan.points.size());
    if (!k.color) {
      if (bgr.cols != w || bgr.rows != h)
        throw FileError(files.color, "colour image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                         " but the depth is " + std::to_string(w) + "x" + std::to_string(h) +
                                         " (a separate colour camera needs a \"color\" block in the intrinsics)");
      for (std::size_t i = 0; i < scan.points.size(); ++i) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(static_cast<int>(scan.input_index[i] / w), static_cast<int>(scan.input_index[i] % w));
        scan.colors[i] = Rgb{c[2], c[1], c[0]};
      }
    } else {
      const PinholeCamera& cc = *k.color;
      if (bgr.cols != cc.width || bgr.rows != cc.height)
        throw FileError(files.color, "colour image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                         " but the \"color\" intrinsics in " + k.source + " say " +
                                         std::to_string(cc.width) + "x" + std::to_string(cc.height));
      // Reprojection: each depth point into the colour camera, nearest pixel. Occlusion between
      // the two viewpoints is not handled; points outside the colour image get the mean colour.
      std::vector<bool> seen(scan.points.size(), false);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::size_t n_seen = 0;
      for (std::size_t i = 0; i < scan.points.size(); ++i) {
        const Eigen::Vector4d p = k.color_from_depth * scan.points[i].cast<double>().homogeneous();
        if (!(p.z() > 0)) continue;
        const long u = std::lround(cc.fx * p.x() / p.z() + cc.cx), v = std::lround(cc.fy * p.y() / p.z() + cc.cy);
        if (u < 0 || v < 0 || u >= cc.width || v >= cc.height) continue;
        const cv::Vec3b c = bgr.at<cv::Vec3b>(static_cast<int>(v), static_cast<int>(u));
        scan.colors[i] = Rgb{c[2], c[1], c[0]};
        sum += Eigen::Vector3d(c[2], c[1], c[0]);
        seen[i] = true;
        ++n_seen;
      }
      const Eigen::Vector3d mean = n_seen ? Eigen::Vector3d(sum / static_cast<double>(n_seen)) : Eigen::Vector3d(128, 128, 128);
      const Rgb fill{static_cast<std::uint8_t>(std::lround(mean.x())), static_cast<std::uint8_t>(std::lround(mean.y())),
                     static_cast<std::uint8_t>(std::lround(mean.z()))};
      for (std::size_t i = 0; i < scan.points.size(); ++i)
        if (!seen[i]) scan.colors[i] = fill;
      log::Info(files.color + ": colour reprojected from its own camera (" + k.source + " \"color\"): " +
                std::to_string(n_seen) + " of " + std::to_string(scan.points.size()) +
                " points inside the colour image, the rest get the mean colour; occlusion not handled");
    }
  }
  return scan;
}

}  // namespace ironkit
