// `ironkit synth` end to end on a small dense scene, and its errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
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

TEST(SynthCli, BadInputGivesAOneLineErrorAndNonZeroExit) {
  std::string err;
  EXPECT_EQ(RunSynth("/tmp/ironkit_synth_bad --preset nope", &err), 1);
  EXPECT_NE(err.find("preset"), std::string::npos) << err;
  EXPECT_EQ(RunSynth("/tmp/ironkit_synth_bad --points 5", &err), 1);
  EXPECT_NE(err.find("points"), std::string::npos) << err;
  EXPECT_EQ(RunSynth("", &err), 2);  // usage
}

}  // namespace
