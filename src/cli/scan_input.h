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

// ReadScan with the frame options: the command line's, else (for a depth frame) the
// "intrinsics"/"depth_scale" of the dataset.json beside it. @throws FileError.
Scan ReadScanInput(const std::string& path, const DepthFrameOptions& frame);

// For result.json: {"frame": {"intrinsics": FILE (absolute) or "default", "depth_scale": M or 0,
// "width", "height"}} when `path` is a depth frame, else {}.
nlohmann::json FrameJson(const std::string& path, const Scan& scan, const DepthFrameOptions& frame);
// The frame options recorded by FrameJson in a result.json (defaults when absent).
// @throws FileError naming `file` when malformed.
DepthFrameOptions FrameFromResultJson(const nlohmann::json& result, const std::string& file);

}  // namespace ironkit::cli
