// Everything the perception pipeline produces for one scan: plain data, consumed by the
// writers (cli), the evaluation (eval), the figures (render) and the controller (control).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/scan.h"
#include "perception/grid.h"

namespace ironkit {

enum class PerceptionStatus { kOk, kNoPlane, kNoGarment, kNoWrinkles };
const char* ToString(PerceptionStatus status);  // "ok", "no_plane", "no_garment", "no_wrinkles"

struct PerceptionResult {
  PerceptionStatus status = PerceptionStatus::kNoPlane;
  std::string message;   // human-readable reason for a non-ok status
  std::string detector;  // "wild", "rsd", ...

  Eigen::Vector3d up_scan = Eigen::Vector3d::UnitZ();  // the up axis used (given or estimated)
  // Where up_scan came from: "option", "dataset.json", or the deciding evidence of the
  // estimate ("normals", "viewpoint", "occlusion", "sensor_at_origin", "z_up_prior", "fallback").
  std::string up_source = "option";
  struct UpVote {
    std::string source;
    Eigen::Vector3d up;
    double strength;
    bool decisive;
  };
  std::vector<UpVote> up_evidence;  // every evidence the estimate measured (empty when given)
  // Named warnings for tools and readers: evidence disagreeing on the up axis, an unsure
  // garment/board separation, ... One line each, also printed on stderr by the CLI.
  std::vector<std::string> warnings;
  std::size_t excluded_tall_points = 0;
  double garment_lift = 0.0;  // m, garment clusters' median height above the cover's
  // The segmenter whose garment was kept (perception/garment_segmenter.h: paper_kmeans,
  // colour_proud_of_cover, depth_only) and whether depth_only was the colour one's fallback.
  std::string segmenter;
  bool segmenter_fallback = false;
  // Relief noise of the flat cloth (m, ReliefNoise) and the no-wrinkle thresholds it set
  // (RegionOptions::noise_factor); 0 when the relief was not computed.
  double relief_noise = 0.0;
  // The fold test (perception/fold.h): prominence noise and the crest threshold it set (m),
  // and the crest pixels (CV_8U 0/255 on the grid); 0 / empty when it did not run.
  double fold_noise = 0.0;
  double fold_threshold = 0.0;
  cv::Mat fold_crests;
  double effective_seed_height = 0.0;
  double effective_min_blob_relief = 0.0;  // candidates dropped under tall objects / walls
  // Board plane a x + b y + c z + d = 0 in the scan frame, normal pointing "up".
  Eigen::Vector4d plane_scan = Eigen::Vector4d::Zero();
  std::vector<std::uint32_t> plane_inliers;  // indices into Scan::points

  // Garment: indices into Scan::points, and per garment point data (same order).
  double colour_separation = 0.0;  // garment vs board colour separation (segmentation)
  double colour_distance = 0.0;    // garment vs board mean colour distance (HSV cone units)
  std::vector<std::uint32_t> garment;
  std::vector<Vec3f> garment_board;      // positions in the board frame
  std::vector<Vec3f> garment_normals;    // board frame, NaN where undefined
  std::vector<float> descriptor;         // raw detector value per garment point (NaN = none)
  std::vector<std::int32_t> garment_pixel;  // linear pixel index (row*cols+col) or -1
  std::vector<std::uint8_t> garment_wrinkle;  // 1 when its pixel is in the wrinkle region

  ImageGrid grid;
  cv::Mat descriptor_image;   // CV_32F, per-pixel descriptor, NaN where no point
  cv::Mat normalized_image;   // CV_32F, the image the thresholds were applied to
  cv::Mat mask;               // CV_8U 0/255: a garment point projected here
  cv::Mat inner_mask;         // CV_8U 0/255: mask after closing (border removed)
  cv::Mat wrinkle_region;     // CV_8U 0/255: all blobs kept (after min area)
  cv::Mat relief_image;       // CV_32F m, relief above the flat cloth (when the relief gate ran)
  cv::Mat skeleton;           // CV_8U 0/255: skeleton of the blob the path follows
  std::vector<cv::Point> contour;  // garment contour (of inner_mask), pixel coordinates

  std::vector<Eigen::Vector2i> path_pixels;  // (col,row), start first
  std::vector<Eigen::Vector3d> path_board;   // m, board frame (z on the cloth surface)
  std::vector<Eigen::Vector3d> path_scan;    // m, scan frame
  std::vector<Eigen::Vector3d> path_robot;   // m, robot frame when robot_from_scan given
  bool has_robot_frame = false;

  // Paper eq. 8: garment points flagged wrinkle / G, with G = the garment points projected
  // into the top-view image (wrinkleness_points): overhang below projection.min_height, which
  // can never be flagged, is not in G.
  double wrinkleness = 0.0;
  std::size_t wrinkleness_points = 0;
  int wrinkle_pixels = 0;
  int wrinkle_blobs = 0;      // connected blobs of wrinkle_region
  std::vector<std::pair<std::string, double>> timings_s;  // stage -> seconds, in run order

  double Timing(const std::string& stage) const;
  // One line for tools to print.
  std::string BriefReport() const;
};

}  // namespace ironkit
