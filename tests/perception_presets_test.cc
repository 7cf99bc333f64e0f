// `--preset paper` (issue 12 item 5): every deviation of the README's deviations table has a
// paper value in the preset (or a stated reason to keep ironkit's), and the preset's options
// are the paper's.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "core/check.h"
#include "perception/options_json.h"
#include "perception/presets.h"

namespace ironkit {
namespace {

// The option names of the README's "Deviations from the paper" table.
std::vector<std::string> ReadmeDeviationOptions() {
  std::ifstream in(std::string(IRONKIT_SOURCE_DIR) + "/README.md");
  std::string line;
  bool in_table = false;
  std::vector<std::string> out;
  while (std::getline(in, line)) {
    if (line.rfind("## Deviations from the paper", 0) == 0) {
      in_table = true;
      continue;
    }
    if (in_table && line.rfind("## ", 0) == 0) break;
    if (!in_table || line.rfind("| `", 0) != 0) continue;
    const std::string first_cell = line.substr(1, line.find('|', 1) - 1);
    std::string section;
    const std::regex name("`([a-z_.]+)`");
    for (auto it = std::sregex_iterator(first_cell.begin(), first_cell.end(), name);
         it != std::sregex_iterator(); ++it) {
      std::string n = (*it)[1];
      if (n.find('.') == std::string::npos) n = section + n;  // "`a.b` / `c`" = a.b, a.c
      else section = n.substr(0, n.find('.') + 1);
      out.push_back(n);
    }
  }
  return out;
}

TEST(PaperPreset, EveryReadmeDeviationHasItsPaperValueOrAReason) {
  const std::vector<std::string> readme = ReadmeDeviationOptions();
  ASSERT_GE(readme.size(), 15u) << "README deviations table not found";
  std::set<std::string> preset;
  for (const PresetSetting& s : PaperPresetSettings()) {
    preset.insert(s.field);
    EXPECT_FALSE(s.note.empty()) << s.field;
  }
  for (const std::string& n : readme)
    EXPECT_TRUE(preset.count(n)) << "README deviation '" << n
                                 << "' is not in PaperPresetSettings() (perception/presets.cc)";
}

TEST(PaperPreset, OptionsAreThePapers) {
  const PerceptionOptions p = PaperOptions();
  EXPECT_NO_THROW(p.Check());
  EXPECT_EQ(p.detector, "wild");
  EXPECT_EQ(p.region.min_blob_relief, 0.0);
  EXPECT_EQ(p.region.min_normalization_span, 0.0);
  EXPECT_EQ(p.region.min_blob_area_m2, 0.0);
  EXPECT_EQ(p.region.lower_threshold, 0.4);
  EXPECT_EQ(p.region.upper_threshold, 0.95);
  EXPECT_EQ(p.region.erosion_size_px, 11);
  EXPECT_FALSE(p.region.authors_min_max);
  EXPECT_EQ(p.segmentation.features, SegmentationOptions::Features::kPaper);
  EXPECT_FALSE(p.segmentation.include_overhang);
  EXPECT_EQ(p.segmentation.cluster_tolerance_spacing_factor, 0.0);
  EXPECT_EQ(p.plane.min_inlier_fraction, 0.0);
  EXPECT_EQ(p.plane.stop_remaining_fraction, 0.3);  // the authors' code, where the paper is silent
  EXPECT_EQ(p.plane.same_surface_distance, 0.0);
  EXPECT_LT(p.projection.min_height, -1.0);  // no crop
  EXPECT_EQ(p.projection.aggregate, ProjectionOptions::Aggregate::kZBuffer);
  EXPECT_FALSE(p.wild.authors_plus_one_bias);
  EXPECT_FALSE(p.path.authors_start_end);
  // The default options differ from it where ironkit deviates.
  const PerceptionOptions d;
  EXPECT_GT(d.region.min_blob_relief, 0.0);
  EXPECT_NE(ToJson(d), ToJson(p));
  // Kept fields keep the base's value.
  PerceptionOptions base;
  base.segmentation.random_seed = 123;
  EXPECT_EQ(PaperOptions(base).segmentation.random_seed, 123);
}

TEST(PaperPreset, UnknownPresetIsAnError) {
  EXPECT_THROW(PresetAssignments("fast"), Error);
  EXPECT_THROW(PresetDetector("fast"), Error);
}

}  // namespace
}  // namespace ironkit
