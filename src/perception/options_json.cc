#include "perception/options_json.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "core/check.h"

namespace ironkit {

using nlohmann::json;

NLOHMANN_JSON_SERIALIZE_ENUM(PlaneOptions::Choice, {{PlaneOptions::Choice::kHighestAlongUp, "highest_along_up"},
                                                    {PlaneOptions::Choice::kNearestToOrigin, "nearest_to_origin"}})
NLOHMANN_JSON_SERIALIZE_ENUM(SegmentationOptions::GarmentRule,
                             {{SegmentationOptions::GarmentRule::kHighestCentroid, "highest_centroid"},
                              {SegmentationOptions::GarmentRule::kCentralCentroid, "central_centroid"},
                              {SegmentationOptions::GarmentRule::kSmallest, "smallest"},
                              {SegmentationOptions::GarmentRule::kProudOfCover, "proud_of_cover"}})
NLOHMANN_JSON_SERIALIZE_ENUM(SegmentationOptions::Features,
                             {{SegmentationOptions::Features::kPaper, "paper"},
                              {SegmentationOptions::Features::kColourHeight, "colour_height"}})
NLOHMANN_JSON_SERIALIZE_ENUM(ProjectionOptions::Aggregate, {{ProjectionOptions::Aggregate::kZBuffer, "zbuffer"},
                                                            {ProjectionOptions::Aggregate::kMean, "mean"}})
NLOHMANN_JSON_SERIALIZE_ENUM(RegionOptions::Normalization, {{RegionOptions::Normalization::kMinMax, "minmax"},
                                                            {RegionOptions::Normalization::kNone, "none"}})
NLOHMANN_JSON_SERIALIZE_ENUM(RsdOptions::Implementation, {{RsdOptions::Implementation::kFast, "fast"},
                                                          {RsdOptions::Implementation::kPcl, "pcl"}})

namespace {

// One table drives both directions: each entry reads/writes one field by dotted name.
template <typename F>
void VisitFields(PerceptionOptions& o, F&& f) {
  f("detector", o.detector);
  f("threads", o.threads);
  f("max_garment_height", o.max_garment_height);
  f("max_object_height", o.max_object_height);
  f("object_skirt_height", o.object_skirt_height);
  f("plane.distance_threshold", o.plane.distance_threshold);
  f("plane.up", o.plane.up);
  f("plane.estimate_up", o.plane.estimate_up);
  f("plane.min_up_alignment", o.plane.min_up_alignment);
  f("plane.stop_remaining_fraction", o.plane.stop_remaining_fraction);
  f("plane.max_planes", o.plane.max_planes);
  f("plane.min_inliers", o.plane.min_inliers);
  f("plane.min_inlier_fraction", o.plane.min_inlier_fraction);
  f("plane.same_surface_distance", o.plane.same_surface_distance);
  f("plane.min_board_area", o.plane.min_board_area);
  f("plane.min_board_width", o.plane.min_board_width);
  f("plane.max_iterations", o.plane.max_iterations);
  f("plane.voxel_size", o.plane.voxel_size);
  f("plane.refine_distance", o.plane.refine_distance);
  f("plane.choice", o.plane.choice);
  f("segmentation.clusters", o.segmentation.clusters);
  f("segmentation.min_garment_thickness", o.segmentation.min_garment_thickness);
  f("segmentation.depth_only_min_lift", o.segmentation.depth_only_min_lift);
  f("segmentation.min_cluster_share", o.segmentation.min_cluster_share);
  f("segmentation.spatial_weight", o.segmentation.spatial_weight);
  f("segmentation.colour_weight", o.segmentation.colour_weight);
  f("segmentation.hue_as_circle", o.segmentation.hue_as_circle);
  f("segmentation.attempts", o.segmentation.attempts);
  f("segmentation.max_iterations", o.segmentation.max_iterations);
  f("segmentation.random_seed", o.segmentation.random_seed);
  f("segmentation.rule", o.segmentation.rule);
  f("segmentation.features", o.segmentation.features);
  f("segmentation.height_scale", o.segmentation.height_scale);
  f("segmentation.height_cap", o.segmentation.height_cap);
  f("segmentation.include_overhang", o.segmentation.include_overhang);
  f("segmentation.height_fallback", o.segmentation.height_fallback);
  f("segmentation.overhang_by_geometry", o.segmentation.overhang_by_geometry);
  f("segmentation.split_mixed_clusters", o.segmentation.split_mixed_clusters);
  f("segmentation.split_max_lift", o.segmentation.split_max_lift);
  f("segmentation.raised_join_height", o.segmentation.raised_join_height);
  f("segmentation.overhang_depth", o.segmentation.overhang_depth);
  f("segmentation.min_colour_separation", o.segmentation.min_colour_separation);
  f("segmentation.min_colour_separation_unproud", o.segmentation.min_colour_separation_unproud);
  f("segmentation.min_height", o.segmentation.min_height);
  f("segmentation.cluster_tolerance", o.segmentation.cluster_tolerance);
  f("segmentation.min_cluster_size", o.segmentation.min_cluster_size);
  f("segmentation.cluster_tolerance_spacing_factor", o.segmentation.cluster_tolerance_spacing_factor);
  f("normals.radius", o.normals.radius);
  f("normals.viewpoint", o.normals.viewpoint);
  f("wild.radius", o.wild.radius);
  f("wild.authors_plus_one_bias", o.wild.authors_plus_one_bias);
  f("rsd.radius", o.rsd.radius);
  f("rsd.plane_radius", o.rsd.plane_radius);
  f("rsd.subdivisions", o.rsd.subdivisions);
  f("rsd.implementation", o.rsd.implementation);
  f("height.base_diameter", o.height.base_diameter);
  f("height.base_smoothing", o.height.base_smoothing);
  f("height.relief_smoothing", o.height.relief_smoothing);
  f("height.seed_height", o.height.seed_height);
  f("height.extent_fraction", o.height.extent_fraction);
  f("height.fold_seeds", o.height.fold_seeds);
  f("height.extent_reach", o.height.extent_reach);
  f("fold.near_distance", o.fold.near_distance);
  f("fold.far_distance", o.fold.far_distance);
  f("fold.directions", o.fold.directions);
  f("fold.smoothing", o.fold.smoothing);
  f("fold.min_prominence", o.fold.min_prominence);
  f("fold.noise_factor", o.fold.noise_factor);
  f("fold.min_peak_ratio", o.fold.min_peak_ratio);
  f("fold.min_crest_peak_ratio", o.fold.min_crest_peak_ratio);
  f("fold.max_side_step_ratio", o.fold.max_side_step_ratio);
  f("fold.min_crest_length", o.fold.min_crest_length);
  f("fold.outline_reach", o.fold.outline_reach);
  f("fold.max_outline_fraction", o.fold.max_outline_fraction);
  f("shape_index.sigma", o.shape_index.sigma);
  f("shape_index.min_curvedness", o.shape_index.min_curvedness);
  f("projection.pixel_size", o.projection.pixel_size);
  f("projection.aggregate", o.projection.aggregate);
  f("projection.min_height", o.projection.min_height);
  f("region.dilation_size_px", o.region.dilation_size_px);
  f("region.erosion_size_px", o.region.erosion_size_px);
  f("region.normalization", o.region.normalization);
  f("region.authors_min_max", o.region.authors_min_max);
  f("region.min_normalization_span", o.region.min_normalization_span);
  f("region.lower_threshold", o.region.lower_threshold);
  f("region.upper_threshold", o.region.upper_threshold);
  f("region.min_blob_area_m2", o.region.min_blob_area_m2);
  f("region.min_blob_relief", o.region.min_blob_relief);
  f("region.edge_band_m", o.region.edge_band_m);
  f("region.max_edge_fraction", o.region.max_edge_fraction);
  f("region.fold_gate", o.region.fold_gate);
  f("region.noise_factor", o.region.noise_factor);
  f("path.authors_start_end", o.path.authors_start_end);
}

template <typename V>
json Encode(const V& v) {
  if constexpr (std::is_same_v<V, Eigen::Vector3d> || std::is_same_v<V, Vec3f>) {
    return json::array({v.x(), v.y(), v.z()});
  } else {
    return json(v);
  }
}

template <typename V>
void Decode(const json& j, const std::string& key, V& v) {
  try {
    if constexpr (std::is_same_v<V, Eigen::Vector3d> || std::is_same_v<V, Vec3f>) {
      if (!j.is_array() || j.size() != 3) throw Error("expects [x, y, z]");
      for (int i = 0; i < 3; ++i) {
        if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) throw Error("expects [x, y, z] of finite numbers");
        v[i] = j[i].get<typename V::Scalar>();
      }
    } else if constexpr (std::is_enum_v<V>) {
      const V before = v;
      v = j.get<V>();
      // nlohmann maps unknown strings to the first enumerator: refuse them instead.
      if (json(v) != j) {
        v = before;
        throw Error("unknown value " + j.dump());
      }
    } else if constexpr (std::is_same_v<V, bool>) {
      if (!j.is_boolean()) throw Error("expects true or false");
      v = j.get<bool>();
    } else if constexpr (std::is_integral_v<V>) {
      // Whole numbers only, in the field's range: no 2.7 -> 2, no 1e3, no wrap-around.
      if (!j.is_number_integer()) throw Error("expects a whole number, got " + j.dump());
      if (j.is_number_unsigned() ? j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<V>::max())
                                 : (j.get<std::int64_t>() < static_cast<std::int64_t>(std::numeric_limits<V>::min()) ||
                                    (j.get<std::int64_t>() > 0 &&
                                     static_cast<std::uint64_t>(j.get<std::int64_t>()) >
                                         static_cast<std::uint64_t>(std::numeric_limits<V>::max()))))
        throw Error(j.dump() + " is out of range [" + std::to_string(std::numeric_limits<V>::min()) + ", " +
                    std::to_string(std::numeric_limits<V>::max()) + "]");
      v = j.get<V>();
    } else if constexpr (std::is_floating_point_v<V>) {
      if (!j.is_number()) throw Error("expects a number");
      if (!std::isfinite(j.get<double>())) throw Error("expects a finite number, got " + j.dump());
      v = j.get<V>();
    } else {
      v = j.get<V>();
    }
  } catch (const json::exception& e) {
    throw Error("option '" + key + "': " + e.what());
  } catch (const Error& e) {
    throw Error("option '" + key + "': " + e.what());
  }
}

const json* Lookup(const json& j, const std::string& dotted) {
  const json* cur = &j;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

void CollectLeaves(const json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    // A dotted key ({"normals.radius": 1}) is not the nested option: refuse it, never ignore it.
    if (it.key().find('.') != std::string::npos || it.key().empty())
      throw Error("key '" + (prefix.empty() ? "" : prefix + ".") + it.key() +
                  "': write options as nested objects, e.g. {\"normals\": {\"radius\": 0.02}}");
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) CollectLeaves(*it, key, out);
    else out.push_back(key);
  }
}

}  // namespace

json ToJson(const PerceptionOptions& options) {
  PerceptionOptions o = options;
  json j = json::object();
  VisitFields(o, [&](const std::string& key, auto& v) {
    json* cur = &j;
    std::size_t start = 0, dot;
    while ((dot = key.find('.', start)) != std::string::npos) {
      cur = &(*cur)[key.substr(start, dot - start)];
      start = dot + 1;
    }
    (*cur)[key.substr(start)] = Encode(v);
  });
  j["robot_from_scan"] = options.robot_from_scan ? ToJson(*options.robot_from_scan) : json(nullptr);
  return j;
}

PerceptionOptions FromJson(const json& j, const PerceptionOptions& base) {
  IRONKIT_CHECK(j.is_object(), "options must be a JSON object");
  PerceptionOptions o = base;
  std::vector<std::string> known;
  VisitFields(o, [&](const std::string& key, auto& v) {
    known.push_back(key);
    if (const json* value = Lookup(j, key)) Decode(*value, key, v);
  });
  std::vector<std::string> leaves;
  CollectLeaves(j, "", leaves);
  for (const std::string& leaf : leaves) {
    if (leaf == "robot_from_scan" || leaf.rfind("robot_from_scan.", 0) == 0) continue;
    if (std::find(known.begin(), known.end(), leaf) == known.end()) throw Error("unknown option '" + leaf + "'");
  }
  if (j.contains("robot_from_scan") && !j["robot_from_scan"].is_null())
    o.robot_from_scan = IsometryFromJson(j["robot_from_scan"]);
  return o;
}

PerceptionOptions ApplySetting(const std::string& assignment, const PerceptionOptions& base) {
  const std::size_t eq = assignment.find('=');
  IRONKIT_CHECK(eq != std::string::npos && eq > 0, "--set expects key=value, got '", assignment, "'");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  IRONKIT_CHECK(!key.empty() && key.front() != '.' && key.back() != '.' && key.find("..") == std::string::npos,
                "--set key '", key, "' is not a dotted option name");
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;  // a bare word: an enum value or detector name
  json patch = json::object();
  json* cur = &patch;
  std::size_t start = 0, dot;
  while ((dot = key.find('.', start)) != std::string::npos) {
    cur = &(*cur)[key.substr(start, dot - start)];
    start = dot + 1;
  }
  (*cur)[key.substr(start)] = value;
  return FromJson(patch, base);
}

json ToJson(const Eigen::Isometry3d& t) {
  json rows = json::array();
  const Eigen::Matrix4d m = t.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return rows;
}

namespace {
double TransformEntry(const json& v) {
  IRONKIT_CHECK(v.is_number(), "transform entry ", v.dump(), " is not a number");
  return v.get<double>();
}
}  // namespace

Eigen::Isometry3d IsometryFromJson(const json& j) {
  Eigen::Matrix4d m;
  const json* rows = &j;
  if (j.is_object() && j.contains("robot_from_scan")) rows = &j["robot_from_scan"];
  if (j.is_object() && j.contains("matrix")) rows = &j["matrix"];
  if (rows->is_array() && rows->size() == 16) {
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = TransformEntry((*rows)[i]);
  } else {
    IRONKIT_CHECK(rows->is_array() && rows->size() == 4, "a transform must be a 4x4 array (or 16 numbers)");
    for (int r = 0; r < 4; ++r) {
      IRONKIT_CHECK((*rows)[r].is_array() && (*rows)[r].size() == 4, "transform row ", r, " must have 4 numbers");
      for (int c = 0; c < 4; ++c) m(r, c) = TransformEntry((*rows)[r][c]);
    }
  }
  IRONKIT_CHECK(m.allFinite(), "transform has non-finite entries");
  const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
  IRONKIT_CHECK((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0,
                "transform's rotation block is not a rotation (R R^T != I or det <= 0)");
  IRONKIT_CHECK((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() < 1e-9, "transform's last row must be 0 0 0 1");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = R;
  t.translation() = m.block<3, 1>(0, 3);
  return t;
}

}  // namespace ironkit
