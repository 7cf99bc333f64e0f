// End-to-end runs of the ironkit binary: exit codes, one-line errors, outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "io/scan_io.h"
#include "test_scenes.h"

namespace {

namespace fs = std::filesystem;
using ironkit::testing::RunIronkit;
using ironkit::testing::RunResult;
using Cli = ironkit::testing::TempDirTest;

// One 15 mm ridge on a board (3 mm spacing, 0.5 mm noise).
void WriteRidgeScan(const std::string& path) {
  ironkit::testing::RidgeSpec ridge;
  const ironkit::Scan scene = ironkit::testing::MakeBoardScene({ridge}, 0.003, 0.0005);
  ironkit::PlyMesh mesh;
  mesh.points = scene.points;
  mesh.colors = scene.colors;
  ironkit::WritePly(path, mesh);
}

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
  WriteRidgeScan(Path("ridge.ply"));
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

// Many scans in one process (--from-list and SCAN...): one folder per scan (stems made unique),
// the same result.json as a single-scan run, a bad scan is its own error line and the others
// carry on, summary.json counts them, exit 1 when any failed. --no-images writes no image file.
TEST_F(Cli, PerceiveManyScansInOneProcess) {
  WriteRidgeScan(Path("ridge.ply"));
  fs::create_directories(Path("again"));
  fs::copy_file(Path("ridge.ply"), Path("again/ridge.ply"));
  std::ofstream(Path("empty.ply")) << "";
  std::ofstream(Path("list.txt")) << "# scans\n" << Path("ridge.ply") << "\n\n  " << Path("empty.ply") << "  \n"
                                  << Path("again/ridge.ply") << "\n";
  const std::string flags = " --detector wild --no-images";
  const RunResult single = RunIronkit("perceive " + Path("ridge.ply") + " -o " + Path("one") + flags + " -q");
  ASSERT_EQ(single.exit_code, 0) << single.output;
  const RunResult batch = RunIronkit("perceive --from-list " + Path("list.txt") + " -o " + Path("many") + flags);
  EXPECT_EQ(batch.exit_code, 1) << batch.output;
  EXPECT_NE(batch.output.find("[2/3] " + Path("empty.ply")), std::string::npos) << batch.output;
  EXPECT_NE(batch.output.find("[3/3] " + Path("again/ridge.ply")), std::string::npos) << batch.output;
  const auto without_timings = [](const std::string& file) {
    std::ifstream in(file);
    nlohmann::json j = nlohmann::json::parse(in);
    j.erase("timings_s");
    j.erase("input");  // the scan's path
    return j;
  };
  const nlohmann::json expected = without_timings(Path("one/result.json"));
  EXPECT_EQ(expected["status"], "ok");
  for (const char* dir : {"many/ridge", "many/ridge_2"}) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(Path(dir))) files.push_back(e.path().filename().string());
    std::sort(files.begin(), files.end());
    EXPECT_EQ(files, (std::vector<std::string>{"garment.ply", "path.csv", "result.json"})) << dir;
    EXPECT_EQ(without_timings(Path(dir) + "/result.json"), expected) << dir;
  }
  EXPECT_FALSE(fs::exists(Path("many/empty")));
  std::ifstream in(Path("many/summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["counts"], (nlohmann::json{{"ok", 2}, {"error", 1}}));
  ASSERT_EQ(summary["scans"].size(), 3u);
  EXPECT_EQ(summary["scans"][1]["status"], "error");
  EXPECT_NE(summary["scans"][1]["message"].get<std::string>().find("empty.ply"), std::string::npos);
  EXPECT_EQ(summary["scans"][2]["output"], Path("many/ridge_2"));
  // Positional scans: all good, exit 0.
  EXPECT_EQ(RunIronkit("perceive " + Path("ridge.ply") + " " + Path("again/ridge.ply") + " -o " + Path("two") +
                       flags + " -q").exit_code, 0);
  EXPECT_TRUE(fs::exists(Path("two/ridge_2/result.json")));
  const RunResult no_list = RunIronkit("perceive --from-list " + Path("nope.txt") + " -o " + Path("x"));
  EXPECT_EQ(no_list.exit_code, 1);
  EXPECT_NE(no_list.output.find("nope.txt"), std::string::npos) << no_list.output;
}

// Issue 15: commands that write no image and render nothing never map OpenImageIO, VTK or
// OSMesa (opened from build/modules on first use). Issue 25: perceive's images (PNG, float
// TIFF) are written by libpng/libtiff, so they map none of them either.
// LD_DEBUG=files makes the dynamic loader name every library it maps, dlopen()ed ones too.
TEST_F(Cli, LeanCommandsMapNoImageOrRenderLibrary) {
  WriteRidgeScan(Path("ridge.ply"));
  const auto mapped = [&](const std::string& args) {
    const RunResult r = RunIronkit(args, "LD_DEBUG=files");
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output.substr(0, 2000);
    std::vector<std::string> heavy;
    for (const char* lib : {"libOpenImageIO", "libvtk", "libOSMesa", "ironkit_image_module", "ironkit_render_module"})
      if (r.output.find(lib) != std::string::npos) heavy.push_back(lib);
    return heavy;
  };
  const std::vector<std::string> none;
  EXPECT_EQ(mapped("--help"), none);
  EXPECT_EQ(mapped("perceive --help"), none);
  EXPECT_EQ(mapped("perceive " + Path("ridge.ply") + " -o " + Path("lean") + " --no-images -q"), none);
  EXPECT_EQ(mapped("descriptor " + Path("ridge.ply") + " --out " + Path("d.f32")), none);
  EXPECT_EQ(mapped("perceive " + Path("ridge.ply") + " -o " + Path("full") + " -q"), none);
  EXPECT_TRUE(fs::exists(Path("full/mask.png")));
}

// --preset paper (perceive) and --perception-preset paper (iron) share one helper: the preset
// runs WiLD, the user's --set applies on top of it, and another detector or preset is a usage error.
TEST_F(Cli, PaperPresetRunsWildUnderTheUsersSetAndRefusesAnotherDetector) {
  const std::string scan = Path("never_read.ply") + " -o " + Path("p") + " --up 0,0,1 --print-options";
  const auto options = [&](const std::string& args) {
    const RunResult r = RunIronkit("perceive " + scan + " " + args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    return nlohmann::json::parse(r.output.substr(r.output.find('{')));
  };
  const nlohmann::json wild = options("--detector wild");
  const nlohmann::json paper = options("--preset paper");
  const nlohmann::json paper_set = options("--preset paper --set region.lower_threshold=0.31");
  EXPECT_EQ(paper["detector"], "wild");
  EXPECT_NE(paper, wild);  // the preset changes some deviation of the README table
  EXPECT_EQ(paper_set["region"]["lower_threshold"], 0.31);
  nlohmann::json without_set = paper_set;
  without_set["region"]["lower_threshold"] = paper["region"]["lower_threshold"];
  EXPECT_EQ(without_set, paper);  // the user's --set changed that option only
  for (const std::string& args :
       {"perceive " + scan + " --preset foo", "perceive " + scan + " --preset paper --detector height",
        "iron -o " + Path("i") + " -q --perception-preset foo",
        "iron -o " + Path("i") + " -q --perception-preset paper --detector rsd"}) {
    const RunResult r = RunIronkit(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("preset"), std::string::npos) << r.output;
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
