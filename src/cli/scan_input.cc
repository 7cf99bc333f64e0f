#include "cli/scan_input.h"

#include <cmath>
#include <filesystem>

#include "core/check.h"
#include "eval/dataset.h"
#include "io/scan_io.h"

namespace ironkit::cli {

void AddFrameOptions(CLI::App& app, DepthFrameOptions& frame) {
  app.add_option("--intrinsics", frame.intrinsics,
                 "depth frames: intrinsics JSON (fx, fy, cx, cy, width, height, depth_scale), or 'default' "
                 "(Kinect-like fx=fy=525, cx=319.5, cy=239.5 at 640x480, mm); default: NAME.intrinsics.json "
                 "beside the frame, or dataset.json \"intrinsics\"");
  app.add_option("--depth-scale", frame.depth_scale,
                 "depth frames: metres per depth unit (default: the intrinsics' depth_scale, else 0.001)")
      ->check(CLI::Validator(
          [](std::string& text) {
            // CLI::PositiveNumber lets "nan" through (nan <= 0 is false), and a NaN was then ignored.
            double v = 0;
            if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v > 0))
              return "--depth-scale '" + text + "': must be a finite number > 0 (metres per depth unit)";
            return std::string();
          },
          "POSITIVE"));
}

DepthFrameOptions EffectiveFrameOptions(const std::string& path, const DepthFrameOptions& frame) {
  if (!IsDepthFramePath(path) || !frame.intrinsics.empty()) return frame;
  std::error_code ec;
  const std::filesystem::path manifest = std::filesystem::path(path).parent_path() / "dataset.json";
  if (!std::filesystem::exists(manifest, ec)) return frame;
  DepthFrameOptions from_dataset = eval::ReadDataset(path).scans.front().frame;
  if (frame.depth_scale > 0) from_dataset.depth_scale = frame.depth_scale;
  return from_dataset;
}

Scan ReadScanInput(const std::string& path, const DepthFrameOptions& frame) {
  return ReadScan(path, EffectiveFrameOptions(path, frame));
}

nlohmann::json FrameJson(const std::string& path, const Scan& scan, const DepthFrameOptions& given) {
  if (!IsDepthFramePath(path)) return nlohmann::json::object();
  const DepthFrameOptions frame = EffectiveFrameOptions(path, given);
  std::string intrinsics = frame.intrinsics;
  if (intrinsics.empty()) intrinsics = ResolveFramePaths(path).intrinsics;
  if (intrinsics != "default") intrinsics = std::filesystem::absolute(intrinsics).lexically_normal().string();
  const FrameIntrinsics k = ReadFrameIntrinsics(intrinsics);
  return {{"frame",
           {{"intrinsics", intrinsics},
            {"depth_scale", frame.depth_scale > 0 ? frame.depth_scale : k.depth_scale},
            {"width", k.depth.width},
            {"height", k.depth.height},
            {"points", scan.size()}}}};
}

DepthFrameOptions FrameFromResultJson(const nlohmann::json& result, const std::string& file) {
  DepthFrameOptions frame;
  if (!result.is_object() || !result.contains("frame")) return frame;
  try {
    const nlohmann::json& f = result.at("frame");
    frame.intrinsics = f.value("intrinsics", std::string());
    frame.depth_scale = f.value("depth_scale", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(file, std::string("malformed \"frame\": ") + e.what());
  }
  return frame;
}

}  // namespace ironkit::cli
