// PerceptionResult -> the JSON of `perceive`'s result.json (no file I/O here).
#pragma once

#include <nlohmann/json.hpp>

#include "core/scan.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit {

// Keys: input, points, input_vertices, dropped_nonfinite, status, message, detector, plane,
// garment_points, wrinkleness, wrinkle_pixels, grid {board_from_scan, origin_x, origin_y,
// pixel_size, cols, rows}, path_pixels, path_board, path_scan, path_robot (when given),
// start, end, options, timings_s.
nlohmann::json ToJson(const PerceptionResult& result, const Scan& scan, const PerceptionOptions& options);

// The grid as stored in result.json (for label masks drawn on the top-view image).
nlohmann::json ToJson(const ImageGrid& grid);
ImageGrid GridFromJson(const nlohmann::json& j);  // @throws Error

}  // namespace ironkit
