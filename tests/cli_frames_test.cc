// End-to-end runs of `ironkit dataset`, `label` and `perceive` on depth frames: exit codes,
// one line per problem, the CloPeMa frames with the Kinect-like default intrinsics.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/image_io.h"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

RunResult RunIk(const std::string& args, const fs::path& dir) {
  RunResult r;
  const std::string err_file = (dir / "stderr.txt").string();
  const std::string cmd = std::string(IRONKIT_BINARY) + " " + args + " 2> " + err_file;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class CliFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ironkit_cli_frames_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string Tune(const std::string& file) { return std::string(IRONKIT_SOURCE_DIR) + "/datasets/tune/" + file; }

TEST_F(CliFrames, DatasetInitGuessesTheUpAxisAndCheckListsProblems) {
  // init copies the scans in and guesses the up axis: the synth camera looks 45 deg down,
  // recorded up (0, -0.707, -0.707).
  const RunResult init = RunIk("dataset init " + Path("ds") + " " + Tune("tune_02.ply") + " " + Tune("tune_01.ply"), dir_);
  ASSERT_EQ(init.exit_code, 0) << init.out << init.err;
  nlohmann::json j;
  std::ifstream(Path("ds/dataset.json")) >> j;
  ASSERT_TRUE(j.contains("up_axis")) << j.dump();
  EXPECT_NEAR(j["up_axis"][1].get<double>(), -0.707, 0.03);
  EXPECT_NEAR(j["up_axis"][2].get<double>(), -0.707, 0.03);
  ASSERT_EQ(j["scans"].size(), 2u);
  EXPECT_NE(j["scans"][0]["sensor"].get<std::string>().find("camera frame"), std::string::npos);
  EXPECT_EQ(RunIk("dataset init " + Path("ds"), dir_).exit_code, 1);  // exists: --force

  // The bundled scans carry their labels: nothing to report.
  const RunResult ok = RunIk("dataset check " + Path("ds"), dir_);
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_EQ(ok.out, "");

  // Three problems, one line each: labels of the wrong length, an unreadable scan, an entry
  // naming no file.
  std::ofstream(Path("ds/tune_01.labels.txt")) << "0 1 0\n";
  std::ofstream(Path("ds/broken.ply")) << "ply\nformat ascii 1.0\nelement vertex 5\n";
  j["scans"].push_back({{"file", "missing.ply"}});
  std::ofstream(Path("ds/dataset.json")) << j.dump();
  const RunResult bad = RunIk("dataset check " + Path("ds"), dir_);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(Lines(bad.out), 3) << bad.out;
  EXPECT_NE(bad.out.find("tune_01.labels.txt: 3 labels"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("broken.ply"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("'missing.ply' names no scan"), std::string::npos) << bad.out;
}

TEST_F(CliFrames, LabelWritesTheGridAndImportRejectsAMaskOfAnotherGrid) {
  fs::create_directories(Path("ds"));
  fs::copy_file(Tune("tune_02.ply"), Path("ds/tune_02.ply"));
  std::ofstream(Path("ds/dataset.json")) << "{\"up_axis\": [0, -0.707106781, -0.707106781]}";
  const RunResult r = RunIk("label " + Path("ds/tune_02.ply") + " -o " + Path("lab") + " -q", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json grid;
  std::ifstream(Path("lab/tune_02.result.json")) >> grid;
  const int cols = grid["grid"]["cols"], rows = grid["grid"]["rows"];
  const cv::Mat top = ironkit::ReadImage(Path("lab/tune_02.top.png"), true);
  EXPECT_EQ(top.cols, cols);
  EXPECT_EQ(top.rows, rows);
  std::ifstream html(Path("lab/label.html"));
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);

  // The detection as the "painted" mask: the import labels the vertices eval would.
  fs::copy_file(Path("lab/tune_02.detection.png"), Path("tune_02.labels.png"));
  const RunResult imp = RunIk("label --import " + Path("tune_02.labels.png") + " " + Path("lab"), dir_);
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  std::ifstream labels(Path("ds/tune_02.labels.txt"));
  std::string line;
  std::size_t n = 0, ones = 0, comments = 0;
  while (std::getline(labels, line)) {  // '#' header lines (what, how the labelling started), then one value a line
    if (!line.empty() && line[0] == '#') {
      ++comments;
      continue;
    }
    ++n;
    ones += std::stoi(line) != 0;
  }
  EXPECT_EQ(comments, 2u);  // what the file is, and how the labelling started (issue 23 item 6)
  EXPECT_GT(n, 10000u);
  EXPECT_GT(ones, 0u);

  // A mask of another grid: exit 1, one line naming the mask and both sizes.
  ironkit::WriteImage(Path("small.labels.png"), cv::Mat(5, 7, CV_8U, cv::Scalar(255)));
  const RunResult wrong = RunIk("label --import " + Path("small.labels.png") + " " + Path("lab"), dir_);
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_EQ(Lines(wrong.err), 1) << wrong.err;
  EXPECT_NE(wrong.err.find(Path("small.labels.png")), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("7x5"), std::string::npos) << wrong.err;
}

TEST_F(CliFrames, BadFramesGetOneLineNamingTheFile) {
  ironkit::WriteImage(Path("f.depth.png"), cv::Mat(6, 8, CV_8U, cv::Scalar(50)));
  std::ofstream(Path("f.intrinsics.json")) << "{\"fx\": 10, \"fy\": 10, \"cx\": 4, \"cy\": 3, \"width\": 8, \"height\": 6}";
  const RunResult r = RunIk("perceive " + Path("f.depth.png") + " -o " + Path("out"), dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(Path("f.depth.png") + ": depth image must be 16-bit"), std::string::npos) << r.err;
  std::ofstream(Path("f.intrinsics.json")) << "{\"fx\": 10, \"fy\": 10, \"cx\": 4, \"width\": 8, \"height\": 6}";
  const RunResult k = RunIk("descriptor " + Path("f.depth.png") + " --out " + Path("d.f32"), dir_);
  EXPECT_EQ(k.exit_code, 1);
  EXPECT_NE(k.err.find(Path("f.intrinsics.json") + ": missing field \"cy\""), std::string::npos) << k.err;
}

// A plain depth PNG without intrinsics (as CloPeMa's): init with --intrinsics default copies it
// in as NAME.depth.png (a folder lists frames by that name) and records "intrinsics": "default",
// which check, perceive and label then read from dataset.json.
TEST_F(CliFrames, InitTakesAPlainDepthImageAndRecordsItsIntrinsics) {
  cv::Mat depth(480, 640, CV_16U, cv::Scalar(1000));              // a table 1 m away
  depth(cv::Rect(220, 160, 200, 150)).setTo(cv::Scalar(990));     // a 1 cm thick cloth on it
  fs::create_directories(Path("raw"));
  ironkit::WriteImage(Path("raw/shot7.png"), depth);
  const RunResult init = RunIk("dataset init " + Path("ds") + " " + Path("raw/shot7.png") + " --intrinsics default", dir_);
  ASSERT_EQ(init.exit_code, 0) << init.out << init.err;
  EXPECT_TRUE(fs::exists(Path("ds/shot7.depth.png"))) << init.out;
  nlohmann::json j;
  std::ifstream(Path("ds/dataset.json")) >> j;
  EXPECT_EQ(j["intrinsics"], "default") << j.dump();
  EXPECT_EQ(j["scans"][0]["file"], "shot7.depth.png") << j.dump();

  const RunResult check = RunIk("dataset check " + Path("ds"), dir_);
  EXPECT_EQ(check.exit_code, 1);  // no labels yet: the one problem
  EXPECT_EQ(Lines(check.out), 1) << check.out;
  EXPECT_NE(check.out.find("shot7.depth.png: no labels"), std::string::npos) << check.out << check.err;

  const RunResult perceive = RunIk("perceive " + Path("ds/shot7.depth.png") + " -q -o " + Path("out"), dir_);
  EXPECT_TRUE(perceive.exit_code == 0 || perceive.exit_code == 4) << perceive.err;
  nlohmann::json result;
  std::ifstream(Path("out/result.json")) >> result;
  ASSERT_TRUE(result.contains("frame")) << perceive.err;
  EXPECT_EQ(result["frame"]["intrinsics"], "default");
  EXPECT_EQ(result["frame"]["width"], 640);
}

std::string SharedDir() {
  const char* env = std::getenv("IRONKIT_SHARED_DIR");
  return env ? env : IRONKIT_SHARED_DIR;
}

// Done-when of issue 14: perceive answers on the three CloPeMa frames with the default
// intrinsics (a garment found; status ok or no_wrinkles).
TEST_F(CliFrames, ClopemaFramesPerceiveWithDefaultIntrinsics) {
  const std::string dir = SharedDir() + "/data/real/clopema";
  if (!fs::exists(dir + "/cloD01158.png")) GTEST_SKIP() << dir << " is absent (CloPeMa frames not available)";
  for (const char* name : {"cloD00023", "cloD01158", "cloD02321"}) {
    const std::string out = Path(name);
    const RunResult r = RunIk("perceive " + dir + "/" + name + ".png --intrinsics default -q -o " + out, dir_);
    nlohmann::json j;
    std::ifstream(out + "/result.json") >> j;
    const std::string status = j.value("status", "");
    EXPECT_TRUE(status == "ok" || status == "no_wrinkles") << name << ": " << status << " " << r.err;
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_GT(j.value("garment_points", 0), 10000) << name;
    EXPECT_EQ(j["frame"]["intrinsics"], "default") << name;
    EXPECT_EQ(j["frame"]["width"], 640) << name;
  }
}

}  // namespace
