// Evaluation policy (issue 12 item 2): the tuning split is chosen in the library and tuning
// on an evaluated dataset is refused, whether named with --tune or found as the sibling.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/policy.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

class TuningPolicy : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("ironkit_policy_" + std::to_string(::getpid()));
    fs::create_directories(root_ / "paper");
    fs::create_directories(root_ / "tune");
    fs::create_directories(root_ / "lonely" / "set");
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string P(const std::string& rel) const { return (root_ / rel).string(); }
  fs::path root_;
};

TEST_F(TuningPolicy, SiblingTuneIsTheDefault) {
  const TuningSplitChoice c = ChooseTuningSplit({{P("paper")}, "", false});
  EXPECT_TRUE(c.refusal.empty()) << c.refusal;
  EXPECT_TRUE(fs::equivalent(c.split, P("tune")));
  // A trailing slash on the dataset folder finds the same sibling.
  EXPECT_TRUE(fs::equivalent(ChooseTuningSplit({{P("paper") + "/"}, "", false}).split, P("tune")));
}

TEST_F(TuningPolicy, NoSiblingNoTuneFlagMeansNoSplit) {
  EXPECT_EQ(ChooseTuningSplit({{P("lonely/set")}, "", false}).split, "");
  const TuningSplitChoice c = ChooseTuningSplit({{P("paper")}, P("tune"), true});
  EXPECT_EQ(c.split, "");
  EXPECT_EQ(c.refusal, "");
}

TEST_F(TuningPolicy, NamedTuningSplitThatIsEvaluatedIsRefused) {
  const TuningSplitChoice c = ChooseTuningSplit({{P("tune")}, P("tune"), false});
  EXPECT_EQ(c.split, "");
  EXPECT_NE(c.refusal.find("is also an evaluated dataset"), std::string::npos) << c.refusal;
  // Spelled differently, same folder.
  EXPECT_NE(ChooseTuningSplit({{P("paper"), P("tune")}, P("paper/../tune/"), false}).refusal, "");
}

TEST_F(TuningPolicy, SiblingRuleThatFindsAnEvaluatedDatasetIsRefusedNotDropped) {
  // `eval tune` alone: the sibling of tune is tune itself.
  const TuningSplitChoice self = ChooseTuningSplit({{P("tune")}, "", false});
  EXPECT_NE(self.refusal.find("sibling"), std::string::npos) << self.refusal;
  // `eval paper tune`: the sibling of paper is evaluated too.
  EXPECT_NE(ChooseTuningSplit({{P("paper"), P("tune")}, "", false}).refusal, "");
  // --no-tune is the explicit way to evaluate it with the registered thresholds.
  EXPECT_EQ(ChooseTuningSplit({{P("tune")}, "", true}).refusal, "");
}

// The command line exits 2 with the library's message (the reproduction).
TEST_F(TuningPolicy, CliRefusesEvaluatingTheTuningSplitWithExit2) {
  const std::string err = P("err.txt");
  const std::string cmd = std::string(IRONKIT_BINARY) + " eval " + P("tune") + " --tune " + P("tune") +
                          " --descriptors wild -o " + P("out") + " 2>" + err + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("is also an evaluated dataset"), std::string::npos) << ss.str();
  EXPECT_FALSE(fs::exists(P("out/results.json")));
}

}  // namespace
}  // namespace ironkit::eval
