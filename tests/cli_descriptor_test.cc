// ironkit descriptor and ironkit bench end to end: file format, NaN for dropped vertices,
// agreement fields of the bench JSON, one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/scan_io.h"

namespace {

namespace fs = std::filesystem;

// Runs the ironkit binary; returns the exit code and fills `out` with stdout (+ stderr when
// merge_stderr).
int RunIronkitCli(const std::string& args, std::string* out, bool merge_stderr = true) {
  const std::string cmd =
      std::string(IRONKIT_BINARY) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  out->clear();
  while (fgets(buf.data(), buf.size(), p)) *out += buf.data();
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class DescriptorCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ironkit_descriptor_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(DescriptorCli, WritesOneLittleEndianFloatPerInputVertexWithNaNForDropped) {
  ironkit::PlyMesh mesh;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) mesh.points.emplace_back(0.003f * i, 0.003f * j, 0.9f);
  const std::size_t dropped = 17;
  mesh.points[dropped] = ironkit::Vec3f(std::nanf(""), 0.f, 0.f);
  ironkit::WritePly(Path("plane.ply"), mesh);
  std::string out;
  ASSERT_EQ(RunIronkitCli("descriptor " + Path("plane.ply") + " --descriptor wild --out " + Path("w.f32") +
                    " --threads 2",
                &out),
            0)
      << out;
  std::ifstream f(Path("w.f32"), std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), {});
  ASSERT_EQ(bytes.size(), 4 * mesh.points.size());
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    std::uint32_t u = 0;
    for (int b = 0; b < 4; ++b) u |= static_cast<std::uint32_t>(bytes[4 * i + b]) << (8 * b);
    float v;
    std::memcpy(&v, &u, 4);
    if (i == dropped) {
      EXPECT_TRUE(std::isnan(v));
    } else {
      EXPECT_NEAR(v, 1.0f, 1e-6) << i;  // a plane
    }
  }
}

TEST_F(DescriptorCli, BenchReferenceAgreesAndReportsMemory) {
  std::string out;
  ASSERT_EQ(RunIronkitCli("bench --dense 3000 --threads 2 --reference --json", &out, false), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["points"].get<int>(), 3000);
  EXPECT_LE(j["diff"]["wild"]["max"].get<double>(), 1e-4);
  EXPECT_LE(j["diff"]["normal_component"]["max"].get<double>(), 1e-4);
  EXPECT_EQ(j["diff"]["wild"]["nan_mismatch"].get<int>(), 0);
  EXPECT_EQ(j["diff"]["wild"]["compared"].get<int>(), 3000);
  EXPECT_GT(j["ratio"]["normals_plus_wild"].get<double>(), 0.0);
  EXPECT_GT(j["peak_memory_mib"].get<double>(), 1.0);
}

TEST_F(DescriptorCli, BadInputsGiveOneLineErrors) {
  std::string out;
  EXPECT_EQ(RunIronkitCli("descriptor " + Path("missing.ply") + " --out " + Path("x.f32"), &out), 1);
  EXPECT_NE(out.find("missing.ply"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(RunIronkitCli("descriptor a.ply --descriptor nonsense --out x.f32", &out), 2);
  EXPECT_EQ(RunIronkitCli("bench", &out), 2);
  EXPECT_EQ(RunIronkitCli("bench --dense 100 --wild-radius -1", &out), 1);
  EXPECT_NE(out.find("WildOptions.radius"), std::string::npos) << out;
  EXPECT_EQ(RunIronkitCli("bench --dense 100 --simd neon", &out), 1);
  EXPECT_NE(out.find("simd"), std::string::npos) << out;
}

TEST_F(DescriptorCli, BenchNamesTheKernelVariantItRan) {
  std::string out;
  ASSERT_EQ(RunIronkitCli("bench --dense 3000 --threads 2 --simd sse2 --json", &out, false), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out)["simd"], "sse2");
  ASSERT_EQ(RunIronkitCli("bench --dense 3000 --threads 2 --json", &out, false), 0) << out;
  EXPECT_NE(nlohmann::json::parse(out)["simd"], "auto");  // auto is resolved to a level
}

}  // namespace
