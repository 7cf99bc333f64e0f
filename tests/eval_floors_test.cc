// Committed absolute floors (issue 12 item 3): read, checked per descriptor and per scan, and
// failing when a floor is crossed or cannot be checked (a dropped scan or descriptor).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "eval/floors.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("ironkit_floors_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

DatasetEval TwoScans(double jsi_a, double jsi_b) {
  DatasetEval e;
  e.descriptors = {"wild"};
  for (auto [name, jsi] : {std::pair{"s0", jsi_a}, std::pair{"s1", jsi_b}}) {
    ScanEval s;
    s.entry.name = name;
    s.evaluated = true;
    s.descriptors["wild"].scores.jsi = jsi;
    e.scans.push_back(s);
  }
  e.summary = Summarize(e.scans, e.descriptors);
  return e;
}

const char* kFloors =
    R"({"why": "test", "descriptors": {"wild": {"mean_jsi": 0.5, "scans": {"s0": 0.4, "s1": 0.5}}}})";

TEST(EvalFloors, PassWhenEveryFloorHolds) {
  const Floors f = ReadFloors(WriteTemp("ok.json", kFloors));
  EXPECT_EQ(f.why, "test");
  const FloorOutcome o = CheckFloors(TwoScans(0.45, 0.6), f);
  EXPECT_TRUE(o.passed) << o.message;
  EXPECT_EQ(o.checked, 3);
  EXPECT_NE(o.message.find("3 of 3"), std::string::npos) << o.message;
}

TEST(EvalFloors, OneScanBelowItsFloorFailsEvenWhenTheMeanHolds) {
  const Floors f = ReadFloors(WriteTemp("scan.json", kFloors));
  // Mean 0.6 >= 0.5, but s0 0.35 < 0.4.
  const FloorOutcome o = CheckFloors(TwoScans(0.35, 0.85), f);
  EXPECT_FALSE(o.passed);
  ASSERT_EQ(o.failures.size(), 1u);
  EXPECT_NE(o.failures[0].find("wild s0 JSI 0.3500 < floor 0.4000"), std::string::npos) << o.failures[0];
}

TEST(EvalFloors, MeanBelowItsFloorFails) {
  const Floors f = ReadFloors(WriteTemp("mean.json",
      R"({"why": "t", "descriptors": {"wild": {"mean_jsi": 0.7}}})"));
  const FloorOutcome o = CheckFloors(TwoScans(0.6, 0.6), f);
  EXPECT_FALSE(o.passed);
  EXPECT_NE(o.failures.at(0).find("mean JSI 0.6000 < floor 0.7000"), std::string::npos);
}

TEST(EvalFloors, AMissingScanOrDescriptorFailsInsteadOfPassingSilently) {
  const Floors f = ReadFloors(WriteTemp("missing.json",
      R"({"why": "t", "descriptors": {"wild": {"scans": {"s0": 0.1, "gone": 0.1}}, "rsd": {"mean_jsi": 0.1}}})"));
  const FloorOutcome o = CheckFloors(TwoScans(0.9, 0.9), f);
  EXPECT_FALSE(o.passed);
  ASSERT_EQ(o.failures.size(), 2u);
  EXPECT_NE(o.failures[0].find("rsd has floors"), std::string::npos) << o.failures[0];
  EXPECT_NE(o.failures[1].find("gone: scan not in the evaluated dataset"), std::string::npos) << o.failures[1];
  // A scan that was not scored (no JSI) fails too.
  DatasetEval e = TwoScans(0.9, 0.9);
  e.scans[0].descriptors["wild"].scores.jsi.reset();
  const Floors g = ReadFloors(WriteTemp("nojsi.json", kFloors));
  EXPECT_FALSE(CheckFloors(e, g).passed);
}

TEST(EvalFloors, BadFilesAreErrorsNamingTheFile) {
  const std::string no_why = WriteTemp("nowhy.json", R"({"descriptors": {"wild": {"mean_jsi": 0.1}}})");
  try {
    ReadFloors(no_why);
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(no_why), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("why"), std::string::npos);
  }
  EXPECT_THROW(ReadFloors(WriteTemp("range.json", R"({"why": "t", "descriptors": {"wild": {"mean_jsi": 64}}})")), FileError);
  EXPECT_THROW(ReadFloors(WriteTemp("bad.json", "{")), FileError);
  EXPECT_THROW(ReadFloors("/nonexistent/floors.json"), FileError);
}

}  // namespace
}  // namespace ironkit::eval
