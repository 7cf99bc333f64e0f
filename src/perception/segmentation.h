// Garment / board separation on the board plane's points (paper II-A): k-means (k = 2) on
// (x, y, z, h, s, v), then Euclidean clustering keeps the main garment cluster.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/scan.h"

namespace ironkit {

struct SegmentationOptions {
  // Paper: k = kG + kB = 2 (uniform garment, uniform cover). Default 4: a two-colour garment
  // on a two-colour cover needs four clusters; kProudOfCover then labels each (features
  // kColourHeight). The paper preset sets 2.
  int clusters = 4;
  // Feature scaling: x, y, z are each min-max normalised to [0,1] over the candidates
  // (authors); h, s, v in [0,1]. colour_weight multiplies the hsv block (1 = unweighted,
  // authors). Hue wraps around: with hue_as_circle it becomes (cos, sin) * s, which keeps
  // reds together and makes hue meaningless for grey (s ~ 0) surfaces.
  double spatial_weight = 1.0;
  double colour_weight = 1.0;
  bool hue_as_circle = false;  // false = the paper's / authors' plain h
  int attempts = 3;            // k-means++ restarts (best compactness kept)
  int max_iterations = 100;
  unsigned random_seed = 7;
  // Which cluster is the garment. The paper: "based on the spatial location of its
  // centroid": kHighestCentroid = the cluster whose centroid is highest above the board
  // (the garment lies on the board); kCentralCentroid = centroid nearest the plane points'
  // centroid; kSmallest = fewer points (a rule that fails when the garment covers the board).
  // kProudOfCover (beyond the paper; kColourHeight only): the garment lies ON the cover, so
  // every cluster whose median height stands at least min_garment_thickness above the lowest
  // substantial cluster (the cover) is garment. With k > 2 clusters this keeps a striped or
  // printed garment whole and a patterned cover out, with or without colour. When no cluster
  // stands proud it falls back to kHighestCentroid and says so (a warning).
  enum class GarmentRule { kHighestCentroid, kCentralCentroid, kSmallest, kProudOfCover } rule =
      GarmentRule::kProudOfCover;
  // m; cloth is 1-5 mm thick (synthetic 1.5-3 mm), but a KinectFusion mesh smooths the step
  // at the garment's edge: tuned on datasets/tune (scan 02's flat cloth stood 0.95 mm proud:
  // garment IoU 0.26 at 1 mm, 0.998 at 0.6-0.8 mm; paper10 and the household tuning split
  // unchanged) and kept at 0.8 mm, above a fused mesh's 0.3 mm per-point noise.
  double min_garment_thickness = 0.0008;
  // Depth-only scans (no colour): cells standing this much above the board's lower plane are
  // garment (ProudCellLabels), or 3 x the cover cells' robust spread when that is larger (raw
  // depth frames). Household tuning split (seed 1, its two depth-only scans, after the board
  // refit of session 5): summed garment IoU 1.850 at 0.4-0.5 mm, 1.849 at 0.6, 1.819 at 0.8,
  // 1.784 at 1 mm; 0.6 mm, the plateau's end farthest from the fused mesh's 0.3-0.45 mm
  // per-point noise. (Before the refit, 0.8 mm lost a garment: IoU 0.96 -> 0.)
  double depth_only_min_lift = 0.0006;
  // Clusters smaller than this share of the candidates take no level (neither cover nor
  // garment by themselves; the garment's hole filling and Euclidean cleanup decide them).
  double min_cluster_share = 0.05;
  // Feature set. kPaper: (x, y, z, h, s, v) as above. kColourHeight (beyond the paper; see
  // issue 7's failure list: boards split on hue noise, spatial splits of large boards):
  // colour as the HSV cone (s cos h, s sin h, v), which gives greys no hue, plus the height
  // above the board min(z, height_cap) / height_scale, because the garment lies ON the board;
  // no x, y. Holes of the garment's top-view mask are then filled with the board-cluster
  // points inside them (shading or print specks on the cloth).
  enum class Features { kPaper, kColourHeight } features = Features::kColourHeight;
  // m; kColourHeight: height feature unit. Large on purpose: height is a weak tie-breaker and
  // colour decides. Tuned on datasets/tune and a `hard` set of our own (seed 777): at 0.004 a
  // slightly tilted plane fit split garments by height; 0.08 kept tune/mixed at IoU >= 0.998
  // and raised hard (white on pale grey, black on dark) from 0.32-0.79 to 0.75-1.0.
  double height_scale = 0.08;
  double height_cap = 0.006;    // m; heights above are capped so tall wrinkles are not a cluster
  // kColourHeight only: the cloth hanging over the board's edges is garment too. Points
  // below the board (down to overhang_depth) whose colour is nearer the garment cluster's
  // than any other cluster's, and that connect to the garment (cluster_tolerance), are added.
  bool include_overhang = true;
  // Not in the paper: when no colour cluster stands proud of the cover (a printed or checked
  // garment on a striped cover mixes both in every colour cluster), the pipeline segments again
  // by height alone (the depth-only rule) and keeps that garment when it stands proud, with a
  // warning. Held-out household scans of that kind found 3-4 % of the garment (the highest
  // cluster, a warning) instead of the garment.
  bool height_fallback = true;
  // Not in the paper: the points below the board along its edge, next to the garment and
  // connected to it, in pieces reaching below the board's side, are the hanging cloth
  // (GrowOverhangByGeometry), where the garment was found without colour (a depth-only scan,
  // the height fallback, clusters split by height): household dev scans of that kind missed
  // 3,500-7,100 hanging garment points (garment IoU 0.61-0.83).
  bool overhang_by_geometry = true;
  // Not in the paper: colour clusters that mix garment and cover are split by height (see
  // SegmentGarment), when the lift threshold of the height labels is at most split_max_lift
  // (m; fused meshes 0.6-1 mm, raw depth frames 3-5 mm). Dev household scans with a garment
  // and a cover of the same colours: garment IoU 0.54 (a checked cover taken) and 0 (none).
  bool split_mixed_clusters = true;
  // Not in the paper: candidates standing at least this high (m) above the board plane join
  // the garment when they connect to it, whatever their colour cluster (the shaded flank of a
  // tall wrinkle on a pale cover). Above a cloth's thickness (1.5-3 mm synthetic), below the
  // 5 mm wrinkle seed. 0 = off.
  double raised_join_height = 0.004;
  double split_max_lift = 0.0015;
  double overhang_depth = 0.4;  // m below the board plane
  // The paper assumes garment and board are separable by colour. The separation of the two
  // clusters' mean colours (HSV cone) in units of their pooled standard deviation must reach
  // this, else there is no garment (a uniform or textured surface split in two by k-means).
  // Off by default: measured 2.7-36 on every synthetic scan (tune, paper10, hard, mixed) and
  // 1.8-2.5 on the two real table clouds without a garment; the margin is too thin to trust
  // on real textured garments. result.json reports the value (colour_separation).
  double min_colour_separation = 0.0;
  // kProudOfCover: when no cluster stands proud, the highest cluster is a garment only if its
  // colour separates from the rest by at least this (pooled std units); else no garment.
  // Measured: 2.7-36 on every synthetic garment, 0.5 and 2.3 on PCL's two garment-free table
  // clouds. 0 = always take the highest cluster (with a warning).
  double min_colour_separation_unproud = 3.0;
  // Points kept for segmentation: board-frame height >= min_height (authors: -0.01 m).
  double min_height = -0.01;
  // Euclidean cleanup (authors): tolerance 5 mm, clusters of >= 100 points, keep largest.
  double cluster_tolerance = 0.005;
  int min_cluster_size = 100;
  // Not in the paper: the tolerance used is max(cluster_tolerance, factor x the candidates'
  // mean point spacing), so a coarser scan (a KinectFusion voxel of 4-6 mm, where 5 mm no
  // longer links neighbouring vertices and no garment survives) keeps its garment in one
  // piece. At the bundled scans' 2.5 mm voxel (spacing ~2.3 mm) it stays at 5 mm.
  // 0 = the paper's fixed tolerance.
  double cluster_tolerance_spacing_factor = 2.0;
  void Check() const;
};

struct SegmentationResult {
  std::vector<std::uint32_t> garment;  // indices into the input points, ascending
  std::vector<int> cluster_of;         // k-means cluster per candidate (diagnostics)
  int garment_cluster = -1;            // the largest garment cluster
  std::vector<char> garment_clusters;  // per cluster: labelled garment
  double garment_lift = 0.0;           // m, median height of garment minus cover clusters
  std::vector<std::string> warnings;   // unsure separations (see GarmentRule::kProudOfCover)
  bool nothing_proud = false;          // kProudOfCover found no cluster standing proud
  bool by_height = false;              // found by height alone (the pipeline's height fallback)
  std::string no_garment_reason;       // why garment is empty, when the rule decided so
  std::size_t candidates = 0;
  double colour_separation = 0.0;  // see SegmentationOptions::min_colour_separation
  double colour_distance = 0.0;    // |mean colour difference| of the two sides, HSV cone units
  double point_spacing = 0.0;      // m, mean spacing of the candidates (top view)
  double cluster_tolerance = 0.0;  // m, the Euclidean tolerance used
};

// points_board: points in the board frame (z = height above the plane), colors per point.
// candidates: indices (into points_board) of the board plane's points.

SegmentationResult SegmentGarment(const std::vector<Vec3f>& points_board,
                                  const std::vector<Rgb>& colors,
                                  const std::vector<std::uint32_t>& candidates,
                                  const SegmentationOptions& options);

}  // namespace ironkit
