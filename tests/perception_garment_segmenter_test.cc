// SegmentScene (perception/garment_segmenter.h) on a generated shirt whose colour clusters mix
// garment and cover: the garment found by height keeps the cloth hanging over the board's edge.
#include <gtest/gtest.h>

#include "perception/detectors.h"
#include "perception/pipeline.h"
#include "synth/dataset.h"

namespace ironkit {
namespace {

TEST(GarmentSegmenter, AGarmentSplitByHeightKeepsItsOverhang) {
  // garments seed 5, scene 0 (development seed): a polo whose colour clusters are split by
  // height (split_mixed_clusters), with cloth hanging over the board's side.
  synth::DatasetOptions data;
  data.preset = "garments";
  data.seed = 5;
  data.threads = 2;
  const synth::GeneratedScan generated = synth::GenerateScan(data, 0);
  const Scan& scan = generated.scan;
  const std::vector<double>* truth = scan.property("garment");
  ASSERT_NE(truth, nullptr);
  PerceptionOptions options = DefaultOptionsFor("height");
  options.plane.up = generated.info.up_in_scan;
  options.threads = 2;
  const PerceptionResult result = RunPerception(scan, options);
  ASSERT_FALSE(result.garment.empty()) << result.BriefReport();
  EXPECT_EQ(result.segmenter, "colour_proud_of_cover");
  std::size_t inter = 0, truth_n = 0;
  std::vector<char> found(scan.size(), 0);
  for (std::uint32_t i : result.garment) found[i] = 1;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const bool t = (*truth)[i] > 0.5;
    truth_n += t;
    inter += t && found[i];
  }
  const double iou = static_cast<double>(inter) / static_cast<double>(truth_n + result.garment.size() - inter);
  // 0.977 with the overhang grown by geometry; 0.78 without it (the hanging sleeve lost).
  EXPECT_GT(iou, 0.95) << result.BriefReport();
}

}  // namespace
}  // namespace ironkit
