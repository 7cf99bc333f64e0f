#include "eval/metrics.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <opencv2/imgproc.hpp>

#include "core/check.h"

namespace ironkit::eval {

Scores ScoreMasks(const std::vector<std::uint8_t>& detected,
                  const std::vector<std::uint8_t>& labelled) {
  IRONKIT_CHECK(detected.size() == labelled.size(), "ScoreMasks: detected mask has ",
                detected.size(), " vertices but the labels have ", labelled.size());
  std::size_t a_count = 0, b_count = 0, both = 0;
  for (std::size_t i = 0; i < detected.size(); ++i) {
    const bool a = detected[i] != 0, b = labelled[i] != 0;
    a_count += a;
    b_count += b;
    both += a && b;
  }
  return ScoresFromCounts(a_count, b_count, both);
}

Scores ScoresFromCounts(std::size_t detected, std::size_t labelled, std::size_t intersection) {
  Scores s;
  s.detected = detected;
  s.labelled = labelled;
  s.intersection = intersection;
  s.union_size = detected + labelled - intersection;
  s.correct_nothing = s.union_size == 0;
  s.jsi = s.correct_nothing ? 1.0 : double(s.intersection) / double(s.union_size);
  if (s.detected > 0) s.precision = double(s.intersection) / double(s.detected);
  if (s.labelled > 0) s.recall = double(s.intersection) / double(s.labelled);
  s.f1 = s.correct_nothing ? 1.0 : 2.0 * double(s.intersection) / double(s.detected + s.labelled);
  return s;
}

namespace {
std::vector<std::uint8_t> InputMaskOf(const Scan& scan, const PerceptionResult& result,
                                      const std::vector<std::uint8_t>* flags) {
  IRONKIT_CHECK(scan.input_index.size() == scan.points.size(), "scan '", scan.source,
                "': input_index has ", scan.input_index.size(), " entries for ",
                scan.points.size(), " points");
  IRONKIT_CHECK(!flags || flags->empty() || flags->size() == result.garment.size(),
                "perception result: garment_wrinkle has ", flags ? flags->size() : 0,
                " entries for ", result.garment.size(), " garment points");
  std::vector<std::uint8_t> mask(scan.input_vertex_count, 0);
  for (std::size_t g = 0; g < result.garment.size(); ++g) {
    if (flags && (flags->empty() || !(*flags)[g])) continue;
    const std::uint32_t point = result.garment[g];
    IRONKIT_CHECK(point < scan.points.size(), "perception result: garment index ", point,
                  " out of range (", scan.points.size(), " points)");
    const std::uint32_t vertex = scan.input_index[point];
    IRONKIT_CHECK(vertex < mask.size(), "scan '", scan.source, "': input index ", vertex,
                  " out of range (", mask.size(), " input vertices)");
    mask[vertex] = 1;
  }
  return mask;
}
}  // namespace

std::vector<std::uint8_t> DetectedInputMask(const Scan& scan, const PerceptionResult& result) {
  return InputMaskOf(scan, result, &result.garment_wrinkle);
}

std::vector<std::uint8_t> GarmentInputMask(const Scan& scan, const PerceptionResult& result) {
  return InputMaskOf(scan, result, nullptr);
}

void RegionScoreOptions::Check() const {
  IRONKIT_CHECK_OPTION(found_distance >= 0, "RegionScoreOptions.found_distance", found_distance, ">= 0 m");
  IRONKIT_CHECK_OPTION(found_fraction > 0 && found_fraction <= 1, "RegionScoreOptions.found_fraction", found_fraction,
                       "in (0, 1]");
  IRONKIT_CHECK_OPTION(false_distance >= 0, "RegionScoreOptions.false_distance", false_distance, ">= 0 m");
}

namespace {

// Distance (px, exact Euclidean between pixel centres) from every pixel to the nearest nonzero
// pixel of `set`; +inf everywhere when the set is empty (OpenCV would return its own sentinel).
cv::Mat DistanceTo(const cv::Mat& set) {
  if (cv::countNonZero(set) == 0) return cv::Mat(set.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  cv::Mat outside = set == 0;  // distanceTransform measures to the nearest zero pixel
  cv::Mat out;
  cv::distanceTransform(outside, out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return out;
}

}  // namespace

RegionScores ScoreRegions(const cv::Mat& label_ids, const cv::Mat& detected, double pixel_size, bool components,
                          const RegionScoreOptions& options) {
  options.Check();
  IRONKIT_CHECK(label_ids.type() == CV_32S && detected.type() == CV_8U, "ScoreRegions: labels must be CV_32S and "
                "the detection CV_8U");
  IRONKIT_CHECK(label_ids.size() == detected.size(), "ScoreRegions: labels are ", label_ids.cols, "x",
                label_ids.rows, " px but the detection ", detected.cols, "x", detected.rows);
  IRONKIT_CHECK(pixel_size > 0, "ScoreRegions: pixel_size ", pixel_size, " must be > 0");
  RegionScores s;
  s.scored = true;
  const double cm2 = pixel_size * pixel_size * 1e4;
  cv::Mat ids = label_ids;
  if (components) {
    cv::Mat binary = label_ids != 0;
    cv::connectedComponents(binary, ids, 8, CV_32S);
  }
  // Thresholds in pixels; a pixel exactly at the distance is within it (1e-4 px of slack for
  // the rounding of metres to pixels).
  const double found_px = options.found_distance / pixel_size + 1e-4;
  const double false_px = options.false_distance / pixel_size + 1e-4;
  const cv::Mat to_detection = DistanceTo(detected);
  const cv::Mat labelled = ids != 0;
  const cv::Mat to_label = DistanceTo(labelled);
  std::map<int, std::pair<int, int>> region;  // id -> (pixels, covered pixels)
  for (int r = 0; r < ids.rows; ++r) {
    for (int c = 0; c < ids.cols; ++c) {
      const int id = ids.at<int>(r, c);
      const bool det = detected.at<std::uint8_t>(r, c) != 0;
      if (det) {
        s.detected_area_cm2 += cm2;
        if (to_label.at<float>(r, c) > false_px) s.false_area_cm2 += cm2;
      }
      if (id == 0) continue;
      s.labelled_area_cm2 += cm2;
      auto& [pixels, covered] = region[id];
      ++pixels;
      covered += to_detection.at<float>(r, c) <= found_px;
    }
  }
  s.regions = static_cast<int>(region.size());
  for (const auto& [id, counts] : region)
    s.found += counts.second >= options.found_fraction * counts.first;
  if (s.regions > 0) s.region_recall = double(s.found) / double(s.regions);
  return s;
}

cv::Mat LabelIdImage(const Scan& scan, const ImageGrid& grid, const std::vector<std::uint8_t>& labels,
                     const std::vector<std::uint16_t>& region_ids, double min_height, double max_height) {
  IRONKIT_CHECK(labels.size() == scan.input_vertex_count, "LabelIdImage: ", labels.size(), " labels for ",
                scan.input_vertex_count, " vertices");
  IRONKIT_CHECK(region_ids.empty() || region_ids.size() == labels.size(), "LabelIdImage: ", region_ids.size(),
                " region ids for ", labels.size(), " labels");
  cv::Mat ids(grid.rows, grid.cols, CV_32S, cv::Scalar(0));
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const std::uint32_t v = scan.input_index[i];
    if (!labels[v]) continue;
    const Eigen::Vector3d p = grid.board_from_scan * scan.points[i].cast<double>();
    if (p.z() < min_height || p.z() > max_height) continue;
    const Eigen::Vector2i px = grid.PixelOf(p.x(), p.y());
    if (!grid.Contains(px.x(), px.y())) continue;
    ids.at<int>(px.y(), px.x()) = region_ids.empty() ? 1 : std::max<int>(1, region_ids[v]);
  }
  return ids;
}

RegionScores ScoreResultRegions(const Scan& scan, const PerceptionResult& result,
                                const std::vector<std::uint8_t>& labels,
                                const std::vector<std::uint16_t>& region_ids, double min_height,
                                double max_height, const RegionScoreOptions& options) {
  // Named regions (ids) count even where none of their vertices reaches the result's grid (a
  // crease on cloth the segmentation left out, or no plane at all): they are regions not found.
  std::set<int> named;
  if (!region_ids.empty())
    for (std::size_t v = 0; v < labels.size() && v < region_ids.size(); ++v)
      if (labels[v]) named.insert(std::max<int>(1, region_ids[v]));
  RegionScores s;
  if (result.grid.cols > 0 && result.grid.rows > 0) {
    const cv::Mat ids = LabelIdImage(scan, result.grid, labels, region_ids, min_height, max_height);
    cv::Mat detected = result.wrinkle_region;
    if (detected.empty() || detected.size() != ids.size() || detected.type() != CV_8U)
      detected = cv::Mat(ids.size(), CV_8U, cv::Scalar(0));
    s = ScoreRegions(ids, detected, result.grid.pixel_size, /*components=*/region_ids.empty(), options);
  } else if (region_ids.empty()) {
    return s;  // no grid to find connected regions on: not scored
  }
  s.scored = true;
  s.regions = std::max<int>(s.regions, static_cast<int>(named.size()));
  s.region_recall = s.regions > 0 ? std::optional<double>(double(s.found) / double(s.regions)) : std::nullopt;
  return s;
}

}  // namespace ironkit::eval
