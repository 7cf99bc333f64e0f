// The bundled datasets regenerate from their recorded recipe (dataset.json), byte for byte,
// and their metadata matches the files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <iterator>
#include <set>
#include <nlohmann/json.hpp>

#include "io/scan_io.h"
#include "synth/dataset.h"

namespace ironkit::synth {
namespace {

const std::string kDatasets = std::string(IRONKIT_SOURCE_DIR) + "/datasets";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SynthRegenerate, BundledScanIsByteIdentical) {
  const std::string dir = kDatasets + "/paper10";
  const DatasetOptions recipe = ReadDatasetRecipe(dir + "/dataset.json");
  EXPECT_EQ(recipe.preset, "paper10");
  const int index = 7;  // a two-wrinkle scan
  const GeneratedScan g = GenerateScan(recipe, index);
  const std::string bundled = dir + "/" + g.file;
  const Scan stored = ReadPly(bundled);
  ASSERT_EQ(stored.size(), g.scan.size()) << bundled;
  EXPECT_TRUE(std::equal(stored.points.begin(), stored.points.end(), g.scan.points.begin()));
  EXPECT_EQ(stored.colors, g.scan.colors);
  EXPECT_EQ(*stored.property("label"), *g.scan.property("label"));
  EXPECT_EQ(*stored.property("garment"), *g.scan.property("garment"));
  const std::string tmp = (std::filesystem::temp_directory_path() / "ironkit_synth_regen.ply").string();
  WritePly(tmp, ToPlyMesh(g.scan), true);
  EXPECT_TRUE(Slurp(tmp) == Slurp(bundled)) << "regenerated " << g.file << " differs from the bundled file";
  std::filesystem::remove(tmp);
}

TEST(SynthRegenerate, BundledMetadataMatchesTheFiles) {
  struct Expect {
    const char* name;
    std::vector<int> wrinkles;
  };
  for (const Expect& e : {Expect{"paper10", {1, 1, 1, 1, 1, 2, 2, 2, 2, 2}}, Expect{"tune", {0, 1, 2, 3}}}) {
    const std::string dir = kDatasets + "/" + e.name;
    std::ifstream in(dir + "/dataset.json");
    ASSERT_TRUE(in) << dir;
    const nlohmann::json j = nlohmann::json::parse(in);
    ASSERT_EQ(j.at("scans").size(), e.wrinkles.size()) << dir;
    std::set<std::string> garments;
    for (std::size_t i = 0; i < e.wrinkles.size(); ++i) {
      const auto& s = j["scans"][i];
      EXPECT_EQ(s.at("wrinkles").get<int>(), e.wrinkles[i]) << s;
      garments.insert(s.at("garment").get<std::string>());
      const Scan scan = ReadPly(dir + "/" + s.at("file").get<std::string>());
      EXPECT_EQ(scan.size(), s.at("vertices").get<std::size_t>());
      EXPECT_GE(scan.size(), 80000u);
      EXPECT_LE(scan.size(), 500000u);
      const auto& label = *scan.property("label");
      const auto& garment = *scan.property("garment");
      const auto labelled = static_cast<std::size_t>(std::count_if(label.begin(), label.end(), [](double v) { return v != 0; }));
      EXPECT_EQ(labelled, s.at("labelled_vertices").get<std::size_t>());
      EXPECT_EQ(labelled == 0, e.wrinkles[i] == 0) << s.at("file");
      EXPECT_GT(std::count(garment.begin(), garment.end(), 1.0), 10000);
    }
    EXPECT_GE(garments.size(), e.name == std::string("paper10") ? 4u : 3u);
    ASSERT_EQ(j.at("up_axis").size(), 3u);
    EXPECT_LT(j["up_axis"][2].get<double>(), -0.5);  // camera frame: up is not +z
  }
}

}  // namespace
}  // namespace ironkit::synth
