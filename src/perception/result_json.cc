#include "perception/result_json.h"

#include <filesystem>

#include "core/check.h"
#include "core/text.h"
#include "perception/options_json.h"

namespace ironkit {

using nlohmann::json;

json ToJson(const ImageGrid& grid) {
  return {{"board_from_scan", ToJson(grid.board_from_scan)},
          {"origin_x", grid.origin_x},
          {"origin_y", grid.origin_y},
          {"pixel_size", grid.pixel_size},
          {"cols", grid.cols},
          {"rows", grid.rows},
          {"convention", "col = floor((x - origin_x)/pixel_size), row = floor((origin_y - y)/pixel_size), board frame"}};
}

ImageGrid GridFromJson(const json& j) {
  try {
    ImageGrid g;
    g.board_from_scan = IsometryFromJson(j.at("board_from_scan"));
    g.origin_x = j.at("origin_x").get<double>();
    g.origin_y = j.at("origin_y").get<double>();
    g.pixel_size = j.at("pixel_size").get<double>();
    g.cols = j.at("cols").get<int>();
    g.rows = j.at("rows").get<int>();
    IRONKIT_CHECK(g.pixel_size > 0 && g.cols > 0 && g.rows > 0, "grid has non-positive size");
    return g;
  } catch (const json::exception& e) {
    throw Error(std::string("malformed grid: ") + e.what());
  }
}

json ToJson(const PerceptionResult& r, const Scan& scan, const PerceptionOptions& options) {
  const auto vec3 = [](const std::vector<Eigen::Vector3d>& v) {
    json a = json::array();
    for (const auto& p : v) a.push_back({p.x(), p.y(), p.z()});
    return a;
  };
  json j;
  // Absolute, so `render OUTDIR` finds the scan from any folder; non-UTF-8 file names as \xHH.
  j["input"] = EscapeInvalidUtf8(
      scan.source.empty() ? scan.source : std::filesystem::absolute(scan.source).lexically_normal().string());
  j["points"] = scan.size();
  j["input_vertices"] = scan.input_vertex_count;
  j["dropped_nonfinite"] = scan.dropped_nonfinite;
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["detector"] = r.detector;
  j["plane"] = {r.plane_scan[0], r.plane_scan[1], r.plane_scan[2], r.plane_scan[3]};
  j["up"] = {r.up_scan.x(), r.up_scan.y(), r.up_scan.z()};
  j["up_source"] = r.up_source;
  json evidence = json::array();
  for (const auto& e : r.up_evidence)
    evidence.push_back({{"source", e.source}, {"up", {e.up.x(), e.up.y(), e.up.z()}}, {"strength", e.strength},
                        {"decisive", e.decisive}});
  j["up_evidence"] = evidence;
  j["warnings"] = r.warnings;
  j["excluded_tall_points"] = r.excluded_tall_points;
  j["garment_lift"] = r.garment_lift;
  j["segmenter"] = r.segmenter;
  j["segmenter_fallback"] = r.segmenter_fallback;
  j["relief_noise"] = r.relief_noise;
  j["fold_noise"] = r.fold_noise;
  j["fold_threshold"] = r.fold_threshold;
  j["effective_seed_height"] = r.effective_seed_height;
  j["effective_min_blob_relief"] = r.effective_min_blob_relief;
  j["plane_inliers"] = r.plane_inliers.size();
  j["garment_points"] = r.garment.size();
  j["colour_separation"] = r.colour_separation;
  j["colour_distance"] = r.colour_distance;
  j["wrinkleness"] = r.wrinkleness;
  j["wrinkleness_points"] = r.wrinkleness_points;  // G: garment points on the ironing surface
  j["wrinkle_pixels"] = r.wrinkle_pixels;
  j["wrinkle_blobs"] = r.wrinkle_blobs;
  j["grid"] = r.grid.cols > 0 ? ToJson(r.grid) : json(nullptr);
  json px = json::array();
  for (const auto& p : r.path_pixels) px.push_back({p.x(), p.y()});
  j["path_pixels"] = px;
  j["path_board"] = vec3(r.path_board);
  j["path_scan"] = vec3(r.path_scan);
  if (r.has_robot_frame) j["path_robot"] = vec3(r.path_robot);
  if (!r.path_pixels.empty()) {
    const auto point = [&](std::size_t i) {
      json p = {{"pixel", {r.path_pixels[i].x(), r.path_pixels[i].y()}},
                {"board", {r.path_board[i].x(), r.path_board[i].y(), r.path_board[i].z()}},
                {"scan", {r.path_scan[i].x(), r.path_scan[i].y(), r.path_scan[i].z()}}};
      if (r.has_robot_frame) p["robot"] = {r.path_robot[i].x(), r.path_robot[i].y(), r.path_robot[i].z()};
      return p;
    };
    j["start"] = point(0);
    j["end"] = point(r.path_pixels.size() - 1);
  } else {
    j["start"] = nullptr;
    j["end"] = nullptr;
  }
  j["options"] = ToJson(options);
  json t = json::object();
  for (const auto& [name, s] : r.timings_s) t[name] = s;
  j["timings_s"] = t;
  return j;
}

}  // namespace ironkit
