// Issue 23 item 9: a generated dataset states its role in dataset.json; `synth --role` sets it,
// the default is "tuning" for the tune preset and "development" otherwise, and a held-out set is
// named explicitly (its command records --role and the seed).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "synth/dataset.h"

namespace ironkit::synth {
namespace {

TEST(SynthRole, DefaultsFromThePresetAndChecked) {
  DatasetOptions o;
  o.preset = "paper10";
  EXPECT_EQ(o.ResolvedRole(), "development");
  o.preset = "tune";
  EXPECT_EQ(o.ResolvedRole(), "tuning");
  o.role = "held-out";
  EXPECT_EQ(o.ResolvedRole(), "held-out");
  EXPECT_NO_THROW(o.Check());
  o.role = "evaluation";
  EXPECT_THROW(o.Check(), Error);
}

TEST(SynthRole, TheCommandWritesIt) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ironkit_synth_role_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string cmd = std::string(IRONKIT_BINARY) + " synth " + dir.string() +
                          " --preset paper10 --seed 8128 --count 1 --role held-out -q";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir / "dataset.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("role"), "held-out");
  EXPECT_NE(j.at("command").get<std::string>().find("--seed 8128"), std::string::npos);
  EXPECT_NE(j.at("command").get<std::string>().find("--role held-out"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ironkit::synth
