// `ironkit synth` end to end on a small dense scene, and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include "io/scan_io.h"

namespace {

int RunSynth(const std::string& args, std::string* err = nullptr) {
  const std::string log = (std::filesystem::temp_directory_path() / "ironkit_synth_cli.err").string();
  const int rc = std::system((std::string(IRONKIT_BINARY) + " synth " + args + " >/dev/null 2>" + log).c_str());
  if (err) {
    std::ifstream in(log);
    err->assign(std::istreambuf_iterator<char>(in), {});
  }
  return WEXITSTATUS(rc);
}

TEST(SynthCli, DensePointsWriteAPlyAndARecipe) {
  const auto dir = std::filesystem::temp_directory_path() / "ironkit_synth_cli";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(RunSynth(dir.string() + " --preset dense --seed 4 --points 20000"), 0);
  const ironkit::Scan scan = ironkit::ReadPly((dir / "dense_00.ply").string());
  EXPECT_GT(scan.size(), 18000u);
  EXPECT_LT(scan.size(), 22000u);
  ASSERT_NE(scan.property("label"), nullptr);
  ASSERT_NE(scan.property("garment"), nullptr);
  std::ifstream in(dir / "dataset.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("preset"), "dense");
  EXPECT_EQ(j.at("seed"), 4);
  EXPECT_EQ(j.at("points"), 20000);
  EXPECT_EQ(j.at("scans").at(0).at("vertices").get<std::size_t>(), scan.size());
  std::filesystem::remove_all(dir);
}

// Bit depth and colour type of a PNG (IHDR bytes 24 and 25); {0, 0} when unreadable.
std::pair<int, int> PngDepthAndType(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char header[26] = {};
  if (!in.read(header, sizeof(header))) return {0, 0};
  return {static_cast<unsigned char>(header[24]), static_cast<unsigned char>(header[25])};
}

TEST(SynthCli, HouseholdFramesAreWrittenInTheAgreedFormat) {
  const auto dir = std::filesystem::temp_directory_path() / "ironkit_synth_cli_frames";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(RunSynth(dir.string() + " --preset household --seed 3 --count 1 --export frames --frame-ply --color yes"), 0);
  EXPECT_EQ(PngDepthAndType(dir / "household_00.depth.png"), std::make_pair(16, 0));  // 16-bit grey
  EXPECT_EQ(PngDepthAndType(dir / "household_00.color.png"), std::make_pair(8, 2));   // 8-bit RGB
  EXPECT_EQ(PngDepthAndType(dir / "household_00.labels.png"), std::make_pair(8, 0));
  EXPECT_EQ(PngDepthAndType(dir / "household_00.garment.png"), std::make_pair(8, 0));
  std::ifstream in(dir / "household_00.intrinsics.json");
  const nlohmann::json k = nlohmann::json::parse(in);
  EXPECT_EQ(k.size(), 7u) << k;
  for (const char* key : {"fx", "fy", "cx", "cy", "width", "height"}) EXPECT_GT(k.at(key).get<double>(), 0) << key;
  EXPECT_EQ(k.at("depth_scale").get<double>(), 0.001);
  // The organised cloud: one vertex per pixel, the missing ones dropped but counted.
  const ironkit::Scan cloud = ironkit::ReadPly((dir / "clouds" / "household_00.ply").string());
  EXPECT_EQ(cloud.input_vertex_count, static_cast<std::size_t>(640 * 480));
  EXPECT_GT(cloud.dropped_nonfinite, 0u);
  ASSERT_NE(cloud.property("garment"), nullptr);
  std::ifstream dj(dir / "dataset.json");
  const nlohmann::json j = nlohmann::json::parse(dj);
  EXPECT_EQ(j.at("scans").at(0).at("file"), "household_00.depth.png");
  const auto& gp = *cloud.property("garment");
  EXPECT_EQ(static_cast<std::size_t>(std::count(gp.begin(), gp.end(), 1.0)),
            j["scans"][0].at("garment_pixels").get<std::size_t>());
  std::filesystem::remove_all(dir);
}

TEST(SynthCli, BadInputGivesAOneLineErrorAndNonZeroExit) {
  std::string err;
  const std::string bad = (std::filesystem::temp_directory_path() / "ironkit_synth_bad").string();
  EXPECT_EQ(RunSynth(bad + " --preset nope", &err), 1);
  EXPECT_NE(err.find("preset"), std::string::npos) << err;
  EXPECT_EQ(RunSynth(bad + " --points 5", &err), 1);
  EXPECT_NE(err.find("points"), std::string::npos) << err;
  EXPECT_EQ(RunSynth(bad + " --export pictures", &err), 1);
  EXPECT_NE(err.find("--export"), std::string::npos) << err;
  EXPECT_EQ(RunSynth(bad + " --up-axis maybe", &err), 1);
  EXPECT_NE(err.find("up_axis"), std::string::npos) << err;
  EXPECT_EQ(RunSynth("", &err), 2);  // usage
}

}  // namespace
