#include "perception/pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>
#include <unordered_set>

#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "perception/board_frame.h"
#include "perception/board_outline.h"
#include "perception/detector_height.h"
#include "perception/detectors.h"
#include "perception/garment_segmenter.h"
#include "perception/options_json.h"
#include "perception/projection.h"
#include "perception/region.h"
#include "perception/skeleton_path.h"
#include "perception/up_axis.h"

namespace ironkit {

void PerceptionOptions::Check() const {
  IRONKIT_CHECK(FindDetector(detector) != nullptr, "detector = '", detector, "' is not registered");
  plane.Check();
  segmentation.Check();
  normals.Check();
  wild.Check();
  rsd.Check();
  height.Check();
  fold.Check();
  shape_index.Check();
  projection.Check();
  region.Check();
  path.Check();
  IRONKIT_CHECK_OPTION(max_garment_height > 0 && std::isfinite(max_garment_height), "max_garment_height", max_garment_height, "> 0");
  IRONKIT_CHECK_OPTION(object_skirt_height >= 0 && object_skirt_height < max_garment_height, "object_skirt_height",
                       object_skirt_height, "in [0, max_garment_height) (0 = off)");
  IRONKIT_CHECK_OPTION(max_object_height > max_garment_height && std::isfinite(max_object_height), "max_object_height",
                       max_object_height, "> max_garment_height");
  IRONKIT_CHECK_OPTION(threads >= 0, "threads", threads, ">= 0 (0 = all cores; above the cap: capped)");
  // Smoothing discs in pixels: the metric sizes over the pixel size.
  IRONKIT_CHECK_OPTION(height.base_diameter / projection.pixel_size <= 1001, "height.base_diameter", height.base_diameter,
                       "<= 1001 pixels of projection.pixel_size");
}

namespace {

class StageClock {
 public:
  explicit StageClock(PerceptionResult& r) : result_(r) {}
  double Stage(const std::string& name) {
    const double s = timer_.Seconds();
    result_.timings_s.emplace_back(name, s);
    total_ += s;
    log::Progress("[perceive] " + name + " " + std::to_string(s) + " s");
    timer_.Reset();
    return s;
  }
  // A stage an earlier run measured (PerceptionMemo): its time, not this run's copy of it.
  void Reused(const std::string& name, double s) {
    result_.timings_s.emplace_back(name, s);
    total_ += s;
    timer_.Reset();
  }
  // Stages already in the result (the memo's scene): counted in the total.
  void Reused(const std::vector<std::pair<std::string, double>>& stages) {
    for (const auto& [name, s] : stages) total_ += s;
    timer_.Reset();
  }
  void Finish() { result_.timings_s.emplace_back("total", total_ + timer_.Seconds()); }

 private:
  PerceptionResult& result_;
  Timer timer_;
  double total_ = 0;
};

// Stages 1-2 into `result`: false when the scan has no plane or no garment (status and
// message set). Reads only the options SceneKey keeps.
bool FindScene(const Scan& scan, PerceptionOptions& options, PerceptionResult& result, StageClock& clock) {
  // 1. Up axis (given, or from the scan's evidence) and the board plane.
  result.up_source = options.plane.up_source;
  if (options.plane.estimate_up) {
    const UpAxisResult up = EstimateUpFromEvidence(scan, options.plane);
    options.plane.up = up.up;
    options.plane.estimate_up = false;
    result.up_source = up.source;
    for (const UpEvidence& e : up.evidence) result.up_evidence.push_back({e.source, e.up, e.strength, e.decisive});
    for (const std::string& w : up.warnings) result.warnings.push_back(w);
  }
  const PlaneResult plane = FindBoardPlane(scan.points, options.plane);
  clock.Stage("plane");
  result.up_scan = plane.up;
  if (!plane.found) {
    result.status = PerceptionStatus::kNoPlane;
    std::ostringstream message;
    message << std::setprecision(3) << "no plane with |n.up| >= " << options.plane.min_up_alignment
            << " and >= " << options.plane.min_inliers << " inliers (up = " << plane.up.x() << ","
            << plane.up.y() << "," << plane.up.z() << ", from " << result.up_source
            << "; try --up)";
    result.message = message.str();
    return false;
  }
  result.plane_scan = plane.coefficients;
  result.plane_inliers = plane.inliers;
  const Eigen::Isometry3d board_from_scan = BoardFromScan(scan.points, plane.inliers, plane.coefficients);
  result.grid.board_from_scan = board_from_scan;

  // 2. Garment segmentation.
  const std::vector<Vec3f> points_board = Transform(board_from_scan, scan.points);
  std::vector<Eigen::Vector2f> inliers_xy;
  inliers_xy.reserve(plane.inliers.size());
  for (std::uint32_t i : plane.inliers) inliers_xy.push_back(points_board[i].head<2>());
  const Outline outline = MakeOutline(inliers_xy, OutlineOptions());
  const std::vector<std::uint32_t> candidates =
      GarmentCandidates(points_board, outline, options.segmentation.min_height, options.max_garment_height,
                        options.max_object_height, options.object_skirt_height, &result.excluded_tall_points);
  const SceneSegmentation scene = SegmentScene(points_board, scan.colors, outline, candidates, options.segmentation,
                                               options.max_garment_height);
  const SegmentationResult& seg = scene.segmentation;
  result.segmenter = SegmenterName(scene.segmenter);
  result.segmenter_fallback = scene.fallback;
  for (const std::string& w : seg.warnings) result.warnings.push_back(w);
  result.garment_lift = seg.garment_lift;
  clock.Stage("segmentation");
  result.colour_separation = seg.colour_separation;
  result.colour_distance = seg.colour_distance;
  if (seg.garment.empty()) {
    result.status = PerceptionStatus::kNoGarment;
    result.message = !seg.no_garment_reason.empty() ? "no garment: " + seg.no_garment_reason
                     : seg.colour_separation < options.segmentation.min_colour_separation
                         ? "no garment: the board-plane points do not split into two colours (separation " +
                               std::to_string(seg.colour_separation) + " < " +
                               std::to_string(options.segmentation.min_colour_separation) + ")"
                         : "no garment cluster of >= " + std::to_string(options.segmentation.min_cluster_size) +
                               " points among " + std::to_string(candidates.size()) + " board-plane points";
    return false;
  }
  result.garment = seg.garment;
  result.garment_board.reserve(seg.garment.size());
  for (std::uint32_t i : seg.garment) result.garment_board.push_back(points_board[i]);
  return true;
}

}  // namespace

std::string SceneKey(const PerceptionOptions& options) {
  nlohmann::json j = ToJson(options);
  for (const char* later : {"detector", "normals", "wild", "rsd", "height", "shape_index", "projection",
                            "region", "path", "robot_from_scan"})
    j.erase(later);
  j["plane"]["up_source"] = options.plane.up_source;  // copied into the result, not in the JSON
  return j.dump();
}

namespace {

// The options the normals depend on (the JSON's and those it leaves out: speed and rounding).
std::string NormalsKey(const PerceptionOptions& options) {
  nlohmann::json j = ToJson(options).at("normals");
  j["threads"] = options.normals.threads;
  j["cells_per_radius"] = options.normals.cells_per_radius;
  j["simd"] = static_cast<int>(options.normals.simd);
  return j.dump();
}

// 3. Per-point detectors: normals (when they read them) and the descriptor, on the garment in
// the board frame. Top-view detectors read the height map instead (stage 4).
void DescribePoints(const DetectorInfo& detector, const PerceptionOptions& options, PerceptionMemo* memo,
                    PerceptionResult& result, StageClock& clock) {
  NormalsResult normals;
  if (detector.needs_normals) {
    const std::string normals_key = memo ? NormalsKey(options) : std::string();
    if (memo && memo->normals_key == normals_key) {
      normals = memo->normals;
      clock.Reused("normals", memo->normals_s);
    } else {
      normals = EstimateNormals(result.garment_board, options.normals);
      const double seconds = clock.Stage("normals");
      if (memo) memo->normals_key = normals_key, memo->normals = normals, memo->normals_s = seconds;
    }
    result.garment_normals = normals.normals;
  }
  result.descriptor = detector.per_point(DetectorInput{result.garment_board, normals, options});
  IRONKIT_CHECK(result.descriptor.size() == result.garment_board.size(), "detector '", detector.name,
                "' returned ", result.descriptor.size(), " values for ", result.garment_board.size(), " points");
  clock.Stage("descriptor");
}

// 4. Projection to the top-view image (a top-view detector's values are the heights).
Projection ProjectGarment(const DetectorInfo& detector, const PerceptionOptions& options, PerceptionResult& result,
                          StageClock& clock) {
  std::vector<float> board_heights;
  if (detector.IsTopView()) {
    board_heights.reserve(result.garment_board.size());
    for (const Vec3f& p : result.garment_board) board_heights.push_back(p.z());
  }
  std::vector<Vec3f> on_board;
  on_board.reserve(result.garment_board.size());
  for (const Vec3f& p : result.garment_board)
    if (p.z() >= options.projection.min_height) on_board.push_back(p);
  ImageGrid grid = MakeGrid(on_board.empty() ? result.garment_board : on_board, options.projection.pixel_size);
  grid.board_from_scan = result.grid.board_from_scan;
  Projection projection =
      ProjectToImage(result.garment_board, detector.IsTopView() ? board_heights : result.descriptor, grid, options.projection);
  result.grid = grid;
  result.descriptor_image = projection.values;
  result.mask = projection.mask;
  result.garment_pixel = projection.pixel_of;
  clock.Stage("projection");
  return projection;
}

// 5. Mask closing and normalisation, the detector's image or region, then the one set of blob
// gates (perception/region.h: band, minimum blob area, relief, edge band, fold test); the
// region's results and the wrinkleness (paper eq. 8) into result.
Region FindWrinkleRegion(const DetectorInfo& detector, const PerceptionOptions& options, const Projection& projection,
                         PerceptionResult& result, StageClock& clock) {
  const ImageGrid& grid = result.grid;
  Region region = PrepareRegion(projection.values, projection.mask, options.region);
  // A top-view detector's own stage is its work: timed as "detector_region" (with the relief,
  // its input for "height"), which the evaluation counts as its time.
  if (detector.IsTopView()) clock.Stage("region");
  // The cloth's relief, computed once: the "height" detector's input and the relief gate's
  // measure; its noise sets the floor of both (the options themselves are left as given).
  RegionOptions gates = options.region;
  double noise_floor = 0.0;
  if (detector.uses_relief || options.region.min_blob_relief > 0) {
    result.relief_image = ReliefImage(projection.height, projection.mask, grid.pixel_size, options.height);
    result.relief_noise = ReliefNoise(result.relief_image, region.inner_mask);
    noise_floor = options.region.noise_factor * result.relief_noise;
    if (gates.min_blob_relief > 0) gates.min_blob_relief = std::max(gates.min_blob_relief, noise_floor);
    result.effective_seed_height = std::max(options.height.seed_height, noise_floor);
    result.effective_min_blob_relief = gates.min_blob_relief;
  }
  // The fold test (perception/fold.h): the height detector's seeds and the shared fold gate.
  FoldCrests folds;
  if ((detector.uses_relief && options.height.fold_seeds) || options.region.fold_gate) {
    folds = FindFoldCrests(projection.height, projection.mask, region.inner_mask, grid.pixel_size, options.fold,
                           result.relief_noise);
    result.fold_noise = folds.noise;
    result.fold_threshold = folds.threshold;
    result.fold_crests = folds.crests;
  }
  // The band's input: the normalised projection, or a top-view detector's own image; or the
  // region a top-view detector made itself (then no band).
  TopViewOutput own;
  const cv::Mat* band_input = &region.normalized;
  if (detector.IsTopView()) {
    own = detector.top_view(TopViewInput{projection, region.inner_mask, result.relief_image, folds, noise_floor, options});
    region.normalized = own.shown;
    band_input = &own.values;
    // The per-point value of a top-view detector: its image at the point's pixel.
    result.descriptor.assign(result.garment.size(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < result.garment.size(); ++i)
      if (const int px = result.garment_pixel[i]; px >= 0 && !own.shown.empty())
        result.descriptor[i] = reinterpret_cast<const float*>(own.shown.data)[px];
    clock.Stage("detector_region");
  }
  region.region = own.region.empty()
                      ? WrinkleRegion(*band_input, region.inner_mask, options.region.lower_threshold,
                                      options.region.upper_threshold, result.relief_image, grid.pixel_size, gates,
                                      &region.blobs, result.fold_crests)
                      : GateBlobs(own.region, region.inner_mask, result.relief_image, grid.pixel_size, gates,
                                  &region.blobs, result.fold_crests);
  region.largest_blob = LargestBlobFilled(region.region);
  result.inner_mask = region.inner_mask;
  result.contour = region.contour;
  result.normalized_image = region.normalized;
  result.wrinkle_region = region.region;
  result.wrinkle_pixels = cv::countNonZero(region.region);
  result.wrinkle_blobs = region.blobs;
  result.garment_wrinkle.assign(result.garment.size(), 0);
  std::size_t flagged = 0, projected = 0;
  for (std::size_t i = 0; i < result.garment.size(); ++i) {
    const int px = result.garment_pixel[i];
    if (px < 0) continue;
    ++projected;
    if (region.region.data[px]) {
      result.garment_wrinkle[i] = 1;
      ++flagged;
    }
  }
  // Paper eq. 8 with G = the garment points on the ironing surface (projected into the
  // image): cloth hanging over the board (below projection.min_height) can never be flagged
  // and is left out, the same for every detector (issue 12 item 10).
  result.wrinkleness_points = projected;
  result.wrinkleness = projected ? static_cast<double>(flagged) / static_cast<double>(projected) : 0.0;
  clock.Stage(detector.IsTopView() ? "region_blobs" : "region");
  return region;
}

// 6. Skeleton and path of the largest blob, back in 3D (board, scan and robot frames).
void PlanPath(const PerceptionOptions& options, const Projection& projection, const Region& region,
              PerceptionResult& result, StageClock& clock) {
  const ImageGrid& grid = result.grid;
  const Eigen::Isometry3d board_from_scan = grid.board_from_scan;
  if (result.wrinkle_pixels == 0) {
    result.status = PerceptionStatus::kNoWrinkles;
    result.message = "no wrinkle region passed the thresholds and the minimum area";
    result.skeleton = cv::Mat::zeros(region.region.size(), CV_8U);
    clock.Stage("path");
    return;
  }
  const SkeletonPath path = ComputeIroningPath(region.largest_blob, region.inner_mask, options.path);
  result.skeleton = path.skeleton;
  result.path_pixels = path.pixels;
  // Back to 3D: pixel centre in the board frame at the cloth height of that pixel.
  std::vector<float> heights;
  for (const Vec3f& p : result.garment_board) heights.push_back(p.z());
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double median_height = heights[heights.size() / 2];
  const Eigen::Isometry3d scan_from_board = board_from_scan.inverse();
  for (const Eigen::Vector2i& px : result.path_pixels) {
    const Eigen::Vector2d xy = grid.CenterOf(px.x(), px.y());
    const float h = projection.height.at<float>(px.y(), px.x());
    const Eigen::Vector3d p_board(xy.x(), xy.y(), std::isfinite(h) ? h : median_height);
    result.path_board.push_back(p_board);
    result.path_scan.push_back(scan_from_board * p_board);
    if (options.robot_from_scan) result.path_robot.push_back(*options.robot_from_scan * result.path_scan.back());
  }
  result.has_robot_frame = options.robot_from_scan.has_value();
  result.status = result.path_pixels.empty() ? PerceptionStatus::kNoWrinkles : PerceptionStatus::kOk;
  clock.Stage("path");
}

}  // namespace

PerceptionResult RunPerception(const Scan& scan, const PerceptionOptions& options_in, PerceptionMemo* memo) {
  options_in.Check();
  PerceptionOptions options = options_in;
  const int threads = ResolveThreads(options.threads);
  options.normals.threads = options.normals.threads > 0 ? options.normals.threads : threads;
  options.wild.threads = options.wild.threads > 0 ? options.wild.threads : threads;
  options.rsd.threads = options.rsd.threads > 0 ? options.rsd.threads : threads;
  const DetectorInfo& detector = *FindDetector(options.detector);

  PerceptionResult result;
  result.detector = options.detector;
  StageClock clock(result);
  IRONKIT_CHECK(!scan.points.empty(), "scan '", scan.source, "' has no points");

  // 1-2. The scene: up axis, board plane and garment (or the memo's, from the same options).
  if (memo && memo->scan != &scan) *memo = PerceptionMemo{};
  const std::string scene_key = memo ? SceneKey(options) : std::string();
  bool found = false;
  if (memo && memo->scan == &scan && memo->scene_key == scene_key) {
    result = memo->scene;
    result.detector = options.detector;
    found = memo->scene_found;
    clock.Reused(result.timings_s);
  } else {
    found = FindScene(scan, options, result, clock);
    if (memo) *memo = PerceptionMemo{&scan, scene_key, found, result, "", {}, 0.0};
  }
  if (!found) {
    clock.Finish();
    return result;
  }
  if (!detector.IsTopView()) DescribePoints(detector, options, memo, result, clock);
  const Projection projection = ProjectGarment(detector, options, result, clock);
  const Region region = FindWrinkleRegion(detector, options, projection, result, clock);
  PlanPath(options, projection, region, result, clock);
  clock.Finish();
  return result;
}

}  // namespace ironkit
