// Reading RGB-D sequences (sequence.h). Depth frames through io's ReadDepthFrame (its size and
// format checks), colour images through io's ReadImage.
#include "fusion/sequence.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/check.h"
#include "io/image_io.h"

namespace ironkit::fusion {
namespace fs = std::filesystem;
namespace {

// Data lines of a TUM text file as whitespace-separated fields, with their line numbers.
std::vector<std::pair<int, std::vector<std::string>>> ReadLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::vector<std::pair<int, std::vector<std::string>>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream s(line);
    std::vector<std::string> fields;
    for (std::string f; s >> f;) fields.push_back(f);
    if (!fields.empty()) out.emplace_back(n, std::move(fields));
  }
  return out;
}

double ParseNumber(const std::string& text, const std::string& path, int line, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0')
    throw FileError(path + ":" + std::to_string(line), std::string(what) + " '" + text + "' is not a number");
  if (!std::isfinite(v))
    throw FileError(path + ":" + std::to_string(line), std::string(what) + " '" + text + "' is not finite");
  return v;
}

struct Listed {
  double t;
  std::string file;
};

std::vector<Listed> ReadList(const std::string& dir, const std::string& name) {
  const std::string path = (fs::path(dir) / name).string();
  std::vector<Listed> out;
  for (const auto& [n, f] : ReadLines(path)) {
    if (f.size() < 2) throw FileError(path + ":" + std::to_string(n), "expected 'timestamp file'");
    out.push_back({ParseNumber(f[0], path, n, "timestamp"), f[1]});
  }
  return out;
}

std::string Resolve(const std::string& dir, const std::string& file, const std::string& listed_in, int line) {
  const std::string p = (fs::path(dir) / file).string();
  if (!fs::exists(p))
    throw FileError(p, "missing (listed in " + listed_in + (line > 0 ? ":" + std::to_string(line) : "") + ")");
  return p;
}

RgbdSequence ReadTum(const std::string& dir, const SequenceOptions& o) {
  RgbdSequence seq;
  seq.path = dir;
  seq.tum = true;
  seq.intrinsics = !o.intrinsics.empty() ? o.intrinsics : (fs::path(dir) / "intrinsics.json").string();
  if (o.intrinsics.empty() && !fs::exists(seq.intrinsics))
    throw FileError(dir, "a TUM-style sequence needs --intrinsics FILE (or SEQ/intrinsics.json; depth_scale 0.0002 "
                         "for TUM's 5000 per metre)");
  const std::string assoc = (fs::path(dir) / "associations.txt").string();
  if (fs::exists(assoc)) {
    for (const auto& [n, f] : ReadLines(assoc)) {
      if (f.size() < 4) throw FileError(assoc + ":" + std::to_string(n), "expected 't_rgb rgb_file t_depth depth_file'");
      // associate.py writes its first list first; the depth is the column whose path says so.
      const bool depth_first = f[1].find("depth") != std::string::npos && f[3].find("depth") == std::string::npos;
      const int di = depth_first ? 0 : 2, ci = depth_first ? 2 : 0;
      SequenceFrame fr;
      fr.timestamp = ParseNumber(f[di], assoc, n, "timestamp");
      fr.depth = Resolve(dir, f[di + 1], assoc, n);
      fr.color = Resolve(dir, f[ci + 1], assoc, n);
      fr.name = fs::path(fr.depth).stem().string();
      seq.frames.push_back(fr);
    }
  } else {
    const std::vector<Listed> depth = ReadList(dir, "depth.txt");
    std::vector<Listed> rgb;
    if (fs::exists(fs::path(dir) / "rgb.txt")) rgb = ReadList(dir, "rgb.txt");
    for (std::size_t k = 0; k < depth.size(); ++k) {
      SequenceFrame fr;
      fr.timestamp = depth[k].t;
      fr.depth = Resolve(dir, depth[k].file, "depth.txt", 0);
      fr.name = fs::path(fr.depth).stem().string();
      // Nearest colour image in time (TUM's associate.py with max_difference 0.02 s).
      const Listed* best = nullptr;
      for (const Listed& c : rgb)
        if (!best || std::abs(c.t - fr.timestamp) < std::abs(best->t - fr.timestamp)) best = &c;
      if (best && std::abs(best->t - fr.timestamp) <= o.max_time_difference) fr.color = Resolve(dir, best->file, "rgb.txt", 0);
      seq.frames.push_back(fr);
    }
  }
  const std::string gt = (fs::path(dir) / "groundtruth.txt").string();
  if (fs::exists(gt)) seq.groundtruth = gt;
  if (seq.frames.empty()) throw FileError(dir, "the sequence lists no frame");
  return seq;
}

// Colour registered to the depth pixels: the same pixel, or through the "color" block.
std::vector<Rgb> RegisterColor(const std::string& color_path, const FrameIntrinsics& k, const DepthImage& d) {
  const cv::Mat bgr = ReadImage(color_path, /*color=*/true);
  const PinholeCamera cc = k.color ? *k.color : k.depth;
  if (bgr.cols != cc.width || bgr.rows != cc.height)
    throw FileError(color_path, "colour image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " but " +
                                    k.source + (k.color ? " (\"color\")" : "") + " says " + std::to_string(cc.width) + "x" +
                                    std::to_string(cc.height));
  std::vector<Rgb> out(d.depth.size(), Rgb{0, 0, 0});
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * d.width + u;
      long cu = u, cv_ = v;
      if (k.color) {
        const double z = d.depth[i];
        if (!(z > 0)) continue;
        const Eigen::Vector4d p = k.color_from_depth * Eigen::Vector4d(z * (u - k.depth.cx) / k.depth.fx,
                                                                       z * (v - k.depth.cy) / k.depth.fy, z, 1.0);
        if (!(p.z() > 0)) continue;
        cu = std::lround(cc.fx * p.x() / p.z() + cc.cx);
        cv_ = std::lround(cc.fy * p.y() / p.z() + cc.cy);
        if (cu < 0 || cv_ < 0 || cu >= cc.width || cv_ >= cc.height) continue;
      }
      const cv::Vec3b c = bgr.at<cv::Vec3b>(static_cast<int>(cv_), static_cast<int>(cu));
      out[i] = Rgb{c[2], c[1], c[0]};
    }
  return out;
}

}  // namespace

void SequenceOptions::Check() const {
  IRONKIT_CHECK_OPTION(max_time_difference > 0 && max_time_difference <= 1, "SequenceOptions.max_time_difference",
                       max_time_difference, "in (0, 1] s");
}

RgbdSequence ReadSequence(const std::string& path, const SequenceOptions& o) {
  o.Check();
  if (!fs::is_directory(path)) throw FileError(path, fs::exists(path) ? "not a folder (a sequence is a folder)" : "no such folder");
  if (fs::exists(fs::path(path) / "depth.txt") || fs::exists(fs::path(path) / "associations.txt")) return ReadTum(path, o);
  RgbdSequence seq;
  seq.path = path;
  seq.intrinsics = o.intrinsics;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_regular_file() && IsDepthFrameFile(e.path().string())) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (std::size_t k = 0; k < files.size(); ++k) {
    const FramePaths p = ResolveFramePaths(files[k]);
    seq.frames.push_back({p.name, static_cast<double>(k), p.depth, p.color});
  }
  if (seq.frames.empty())
    throw FileError(path, "no frames: neither depth.txt / associations.txt (TUM) nor NAME.depth.png files");
  return seq;
}

DepthImage LoadFrame(const RgbdSequence& seq, const SequenceFrame& frame, PinholeCamera* camera) {
  if (!fs::exists(frame.depth)) throw FileError(frame.depth, "missing");
  DepthFrameOptions opt;
  opt.intrinsics = seq.intrinsics;
  const FrameIntrinsics k = ReadFrameIntrinsics(
      !seq.intrinsics.empty() ? seq.intrinsics : ResolveFramePaths(frame.depth).intrinsics);
  Scan scan = ReadDepthFrame(frame.depth, opt);  // size / format checks, metres
  DepthImage d;
  d.width = k.depth.width;
  d.height = k.depth.height;
  d.depth.assign(static_cast<std::size_t>(d.width) * d.height, 0.f);
  for (std::size_t i = 0; i < scan.points.size(); ++i) d.depth[scan.input_index[i]] = scan.points[i].z();
  if (!scan.colors.empty()) {  // NAME.color.png, registered by ReadDepthFrame
    d.color.assign(d.depth.size(), Rgb{0, 0, 0});
    for (std::size_t i = 0; i < scan.points.size(); ++i) d.color[scan.input_index[i]] = scan.colors[i];
  } else if (!frame.color.empty()) {
    d.color = RegisterColor(frame.color, k, d);
  }
  *camera = k.depth;
  return d;
}

std::vector<StampedPose> ReadTumPoses(const std::string& path) {
  std::vector<StampedPose> out;
  for (const auto& [n, f] : ReadLines(path)) {
    const std::string where = path + ":" + std::to_string(n);
    if (f.size() != 8) throw FileError(where, "expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(f.size()));
    double x[8];
    for (int i = 0; i < 8; ++i) x[i] = ParseNumber(f[i], path, n, i == 0 ? "timestamp" : i < 4 ? "translation" : "quaternion");
    const Eigen::Quaterniond q(x[7], x[4], x[5], x[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      std::ostringstream s;
      s << "quaternion (" << x[4] << ", " << x[5] << ", " << x[6] << ", " << x[7] << ") has norm " << q.norm()
        << ", not 1 (within 1e-3)";
      throw FileError(where, s.str());
    }
    StampedPose p;
    p.timestamp = x[0];
    p.world_from_camera.linear() = q.normalized().toRotationMatrix();
    p.world_from_camera.translation() = Eigen::Vector3d(x[1], x[2], x[3]);
    out.push_back(p);
  }
  if (out.empty()) throw FileError(path, "no pose");
  return out;
}

void WriteTumPoses(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) throw FileError(path, "cannot write");
  out << "# timestamp tx ty tz qx qy qz qw (world_from_camera, TUM format; written by ironkit fuse)\n";
  out << std::fixed;
  for (const StampedPose& p : poses) {
    const Eigen::Quaterniond q(p.world_from_camera.rotation());
    const Eigen::Vector3d t = p.world_from_camera.translation();
    out << std::setprecision(6) << p.timestamp << std::setprecision(9) << " " << t.x() << " " << t.y() << " " << t.z()
        << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
  }
  if (!out) throw FileError(path, "write failed");
}

std::vector<Eigen::Isometry3d> PosesForFrames(const RgbdSequence& seq, const std::vector<StampedPose>& poses,
                                              const std::string& path, double max_dt) {
  std::vector<StampedPose> sorted = poses;
  std::sort(sorted.begin(), sorted.end(), [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  std::vector<Eigen::Isometry3d> out;
  for (const SequenceFrame& f : seq.frames) {
    auto it = std::lower_bound(sorted.begin(), sorted.end(), f.timestamp,
                               [](const StampedPose& p, double t) { return p.timestamp < t; });
    const StampedPose* best = nullptr;
    if (it != sorted.end()) best = &*it;
    if (it != sorted.begin() && (!best || std::abs(std::prev(it)->timestamp - f.timestamp) < std::abs(best->timestamp - f.timestamp)))
      best = &*std::prev(it);
    if (!best || std::abs(best->timestamp - f.timestamp) > max_dt) {
      std::ostringstream s;
      s << std::fixed << std::setprecision(6) << "no pose within " << max_dt << " s of frame " << f.name << " (t = " << f.timestamp
        << ")";
      throw FileError(path, s.str());
    }
    out.push_back(best->world_from_camera);
  }
  return out;
}

}  // namespace ironkit::fusion
