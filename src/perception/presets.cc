#include "perception/presets.h"

#include "core/check.h"
#include "perception/options_json.h"

namespace ironkit {

const std::vector<PresetSetting>& PaperPresetSettings() {
  static const std::vector<PresetSetting> kPaper = {
      {"plane.choice", "\"highest_along_up\"", "the plane with the highest z (= along up)"},
      // The paper is silent on when the plane extraction stops; with ironkit's 0.02 and no
      // minimum plane size, small tilted patches of the garment (within |n.u| >= 0.9) are
      // extracted and the highest one wins: paper10 mean JSI 3.4 %, 5 of 10 no_garment
      // (measured). The authors' code stops at 30 % remaining, which keeps only large planes.
      {"plane.stop_remaining_fraction", "0.3", "not in the paper: the authors' code's 30 %"},
      {"plane.min_inlier_fraction", "0", "not in the paper: no minimum"},
      {"plane.same_surface_distance", "0", "not in the paper: no fold-plane merge"},
      {"plane.estimate_up", "", "known up: kept (--up or dataset.json; estimated only without)"},
      {"plane.min_board_area", "0", "any aligned plane"},
      {"plane.refine_distance", "0", "RANSAC's own least-squares fit on its 2 cm inliers"},
      {"plane.min_board_width", "0", "any aligned plane"},
      {"max_object_height", "1000", "not in the paper: nothing excluded under tall objects"},
      {"object_skirt_height", "0", "not in the paper: no object body excluded"},
      {"segmentation.clusters", "2", "k = kG + kB = 2"},
      {"segmentation.rule", "\"highest_centroid\"", "\"spatial location of its centroid\""},
      {"segmentation.random_seed", "", "not in the paper: kept (deterministic)"},
      {"segmentation.features", "\"paper\"", "k-means on (x, y, z, h, s, v)"},
      {"segmentation.include_overhang", "false", "not in the paper: no overhang"},
      {"segmentation.height_fallback", "false", "not in the paper: colour clusters only"},
      {"segmentation.overhang_by_geometry", "false", "not in the paper: no overhang"},
      {"segmentation.split_mixed_clusters", "false", "not in the paper: colour clusters only"},
      {"segmentation.split_max_lift", "", "unused (split_mixed_clusters false)"},
      {"segmentation.raised_join_height", "0", "not in the paper: colour clusters only"},
      {"segmentation.min_colour_separation_unproud", "0", "not in the paper: the garment is assumed"},
      {"segmentation.cluster_tolerance_spacing_factor", "0", "fixed 5 mm tolerance"},
      {"projection.aggregate", "\"zbuffer\"", "z-buffering"},
      {"projection.min_height", "-1000", "not in the paper: no crop of the projected points"},
      {"region.erosion_size_px", "11", "erosion structuring element size 11"},
      {"region.dilation_size_px", "", "not in the paper: kept (7)"},
      {"region.authors_min_max", "false", "min-max over the mask"},
      {"region.min_normalization_span", "0", "pure min-max"},
      {"region.min_blob_area_m2", "0", "no minimum blob area"},
      {"region.min_blob_relief", "0", "no relief gate"},
      {"region.edge_band_m", "0", "every blob is a wrinkle"},
      {"region.max_edge_fraction", "", "unused (edge_band_m 0)"},
      {"region.noise_factor", "0", "not in the paper: fixed thresholds"},
      {"region.fold_gate", "false", "not in the paper: every blob is a wrinkle"},
      {"region.lower_threshold", "0.4", "L_t = 0.4"},
      {"region.upper_threshold", "0.95", "H_t = 0.95"},
      {"wild.authors_plus_one_bias", "false", "the mean"},
      {"path.authors_start_end", "false", "start nearest the contour"},
  };
  return kPaper;
}

std::vector<std::string> PresetAssignments(const std::string& preset) {
  if (preset != "paper") throw Error("unknown preset '" + preset + "' (known: paper)");
  std::vector<std::string> out;
  out.push_back("detector=\"wild\"");
  for (const PresetSetting& s : PaperPresetSettings())
    if (!s.value.empty()) out.push_back(s.field + "=" + s.value);
  return out;
}

std::string PresetDetector(const std::string& preset) {
  if (preset != "paper") throw Error("unknown preset '" + preset + "' (known: paper)");
  return "wild";
}

PerceptionOptions PaperOptions(const PerceptionOptions& base) {
  PerceptionOptions options = base;
  for (const std::string& a : PresetAssignments("paper")) options = ApplySetting(a, options);
  return options;
}

}  // namespace ironkit
