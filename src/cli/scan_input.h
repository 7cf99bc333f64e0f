// How the subcommands that read one scan take a depth frame: --intrinsics / --depth-scale,
// else the frame keys of a dataset.json beside the scan, else NAME.intrinsics.json.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "core/scan.h"
#include "io/depth_frame.h"

namespace ironkit::cli {

// Adds --intrinsics FILE|default and --depth-scale M to `app`, bound to `frame`.
void AddFrameOptions(CLI::App& app, DepthFrameOptions& frame);

// The frame options a scan is read with: the command line's `frame` when it names intrinsics,
// else (for a depth frame) the "intrinsics"/"depth_scale" of the dataset.json beside it (a
// --depth-scale still wins), else `frame` (NAME.intrinsics.json). @throws FileError.
DepthFrameOptions EffectiveFrameOptions(const std::string& path, const DepthFrameOptions& frame);

// ReadScan with EffectiveFrameOptions(path, frame). @throws FileError.
Scan ReadScanInput(const std::string& path, const DepthFrameOptions& frame);

// For result.json: {"frame": {"intrinsics": FILE (absolute) or "default", "depth_scale": M or 0,
// "width", "height"}} when `path` is a depth frame (as EffectiveFrameOptions reads it), else {}.
nlohmann::json FrameJson(const std::string& path, const Scan& scan, const DepthFrameOptions& frame);
// The frame options recorded by FrameJson in a result.json (defaults when absent).
// @throws FileError naming `file` when malformed.
DepthFrameOptions FrameFromResultJson(const nlohmann::json& result, const std::string& file);

}  // namespace ironkit::cli
