// End-to-end runs of the ironkit binary: exit codes, one-line errors, outputs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "io/scan_io.h"
#include "test_scenes.h"

namespace {

namespace fs = std::filesystem;
using ironkit::testing::RunIronkit;
using ironkit::testing::RunResult;
using Cli = ironkit::testing::TempDirTest;

TEST_F(Cli, HelpListsSubcommands) {
  const RunResult r = RunIronkit("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"perceive", "eval", "synth", "render", "iron", "bench"})
    EXPECT_NE(r.output.find(c), std::string::npos) << c;
  const RunResult p = RunIronkit("perceive --help");
  EXPECT_EQ(p.exit_code, 0);
  EXPECT_NE(p.output.find("--robot-from-scan"), std::string::npos);
  EXPECT_EQ(RunIronkit("nonsense").exit_code, 2);
}

TEST_F(Cli, BadInputsExitNonZeroWithOneLine) {
  std::ofstream(Path("empty.ply")) << "";
  std::ofstream(Path("trunc.ply")) << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
                                      "property float y\nproperty float z\nend_header\n\x01\x02\x03";
  std::ofstream(Path("nan.ply")) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                    "property float z\nend_header\nnan nan nan\n";
  std::ofstream(Path("bad.json")) << "{ not json";
  const std::string out = " -o " + Path("out") + " -q";
  for (const std::string& args :
       {"perceive " + Path("missing.ply") + out, "perceive " + Path("empty.ply") + out,
        "perceive " + Path("trunc.ply") + out, "perceive " + Path("nan.ply") + out,
        "perceive " + Path("empty.ply") + out + " --config " + Path("bad.json"),
        "perceive " + Path("empty.ply") + out + " --set region.nope=1"}) {
    const RunResult r = RunIronkit(args);
    EXPECT_FALSE(r.signaled) << args;
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
  }
}

TEST_F(Cli, PerceiveWritesResultsOnASyntheticRidge) {
  ironkit::testing::RidgeSpec ridge;
  const ironkit::Scan scene = ironkit::testing::MakeBoardScene({ridge}, 0.003, 0.0005);
  ironkit::PlyMesh mesh;
  mesh.points = scene.points;
  mesh.colors = scene.colors;
  ironkit::WritePly(Path("ridge.ply"), mesh);
  const RunResult r = RunIronkit("perceive " + Path("ridge.ply") + " -o " + Path("out") + " --detector wild");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"result.json", "garment.ply", "wild.tif", "mask.png", "wrinkles.png", "skeleton.png", "path.csv"})
    EXPECT_TRUE(fs::exists(Path("out/") + f)) << f;
  std::ifstream in(Path("out/result.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_GT(j["path_scan"].size(), 5u);
  EXPECT_EQ(j["options"]["region"]["lower_threshold"], 0.4);
  EXPECT_GT(j["timings_s"]["total"].get<double>(), 0.0);
  const ironkit::Scan garment = ironkit::ReadScan(Path("out/garment.ply"));
  ASSERT_NE(garment.property("index"), nullptr);
  ASSERT_NE(garment.property("wild"), nullptr);
  ASSERT_NE(garment.property("wrinkle"), nullptr);
  EXPECT_EQ(garment.size(), j["garment_points"].get<std::size_t>());
}

TEST_F(Cli, RealSensorCloudsGetAClearStatus) {
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    const std::string file = std::string(IRONKIT_SHARED_DIR) + "/data/real/" + name;
    if (!fs::exists(file)) GTEST_SKIP() << "shared data not present";
    for (const std::string up : {"", " --up 0,-1,-1"}) {
      const RunResult r = RunIronkit("perceive " + file + " -o " + Path("real") + up);
      EXPECT_FALSE(r.signaled);
      std::ifstream in(Path("real/result.json"));
      const nlohmann::json j = nlohmann::json::parse(in);
      const std::string status = j["status"];
      if (status == "no_plane" || status == "no_garment") {
        // Nothing to iron: exit 4 with one error line naming the file and the status.
        EXPECT_EQ(r.exit_code, 4) << r.output;
        EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(status), std::string::npos) << r.output;
      } else {
        EXPECT_TRUE(status == "ok" || status == "no_wrinkles") << status;
        EXPECT_EQ(r.exit_code, 0) << r.output;
      }
    }
  }
}

// A coarse KinectFusion scan (5 mm voxel, ~4 mm vertex spacing): the paper's fixed 5 mm
// Euclidean tolerance no longer links neighbouring vertices; the spacing-scaled tolerance
// keeps the garment. The up axis comes from the synth dataset.json beside the scan.
TEST_F(Cli, CoarseScanKeepsItsGarmentWithTheSpacingScaledTolerance) {
  ASSERT_EQ(RunIronkit("synth " + Path("coarse") + " --preset paper10 --count 1 --voxel 0.005 -q").exit_code, 0);
  const std::string scan = Path("coarse") + "/paper10_00.ply";
  const auto status = [&](const std::string& extra) {
    const RunResult r = RunIronkit("perceive " + scan + " -o " + Path("out") + " -q" + extra);
    EXPECT_EQ(r.exit_code, extra.empty() ? 0 : 4) << r.output;  // 4: no garment
    std::ifstream in(Path("out") + "/result.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    return std::make_pair(j.at("status").get<std::string>(), j.at("garment_points").get<std::size_t>());
  };
  const ironkit::Scan truth = ironkit::ReadPly(scan);
  std::size_t garment = 0;
  for (double g : *truth.property("garment")) garment += g > 0.5 ? 1 : 0;
  const auto adaptive = status("");
  EXPECT_EQ(adaptive.first, "ok");
  EXPECT_NEAR(static_cast<double>(adaptive.second), static_cast<double>(garment), 0.1 * garment);
  EXPECT_EQ(status(" --set segmentation.cluster_tolerance_spacing_factor=0").first, "no_garment");
}

// `iron --scan` takes the scan's up axis and robot frame from the dataset.json beside it; a
// flat garment is nothing to iron (exit 0), a scan without any frame is a clear error.
TEST_F(Cli, IronOnAStoredScanUsesItsDatasetFrames) {
  const std::string data = std::string(IRONKIT_SOURCE_DIR) + "/datasets/";
  const RunResult wrinkled = RunIronkit("iron --arm mock --scan " + data + "paper10/paper10_01.ply -o " + Path("a"));
  EXPECT_EQ(wrinkled.exit_code, 0) << wrinkled.output;
  EXPECT_NE(wrinkled.output.find("completed"), std::string::npos) << wrinkled.output;
  const RunResult flat = RunIronkit("iron --arm mock --scan " + data + "tune/tune_00.ply -o " + Path("b"));
  EXPECT_EQ(flat.exit_code, 0) << flat.output;
  EXPECT_NE(flat.output.find("nothing to iron"), std::string::npos) << flat.output;
  fs::copy_file(data + "paper10/paper10_01.ply", Path("lone.ply"));
  const RunResult lone = RunIronkit("iron --arm mock --scan " + Path("lone.ply") + " -o " + Path("c"));
  EXPECT_EQ(lone.exit_code, 1) << lone.output;
  EXPECT_NE(lone.output.find("--robot-from-scan"), std::string::npos) << lone.output;
}

}  // namespace
