// The paper's claims, rules and verdicts (issue 12 item 4): every rule must pass the paper's
// own Table I numbers (the old speed test "WiLD time < 0.6 x RSD time" failed them: 35.68 s
// vs 30.73 s), and the verdicts follow the rules.
#include <gtest/gtest.h>

#include "eval/paper_claims.h"

namespace ironkit::eval {
namespace {

TEST(EvalPaperClaims, EveryRulePassesThePapersOwnNumbers) {
  for (const PaperClaim& c : PaperClaims()) {
    if (c.id == "accuracy") {
      EXPECT_TRUE(AccuracyRelative(c.paper_wild, c.paper_rsd));
      EXPECT_TRUE(AccuracyAbsolute(c.paper_wild, c.paper_rsd));
    } else if (c.id == "speed") {
      EXPECT_TRUE(SpeedClaim(c.paper_wild, c.paper_rsd)) << c.paper_rsd / c.paper_wild;
      EXPECT_FALSE(c.paper_wild < 0.6 * c.paper_rsd);  // the wrong reading the issue found
    } else {
      ADD_FAILURE() << "claim without a rule test: " << c.id;
    }
  }
}

TEST(EvalPaperClaims, RulesAtTheirBounds) {
  EXPECT_FALSE(AccuracyRelative(0.50, 0.40));  // ratio exactly 1.25 is not "over"
  EXPECT_TRUE(AccuracyRelative(0.51, 0.40));
  EXPECT_FALSE(AccuracyAbsolute(0.60, 0.36));
  EXPECT_FALSE(SpeedClaim(1.0, 1.40));
  EXPECT_TRUE(SpeedClaim(1.0, 1.41));
}

TEST(EvalPaperClaims, VerdictsPerWildRun) {
  std::map<std::string, DescriptorSummary> s;
  s["wild"].mean_jsi = 0.36;
  s["wild"].mean_descriptor_time_s = 0.06;
  s["paper"].mean_jsi = 0.70;
  s["paper"].mean_descriptor_time_s = 0.06;
  s["rsd"].mean_jsi = 0.57;
  s["rsd"].mean_descriptor_time_s = 2.5;
  PclWaySummary pcl;
  pcl.mean_wild_s = 1.0;
  pcl.mean_rsd_s = 1.5;
  pcl.scans = 10;
  const std::vector<ClaimVerdict> v = CheckPaperClaims(s, pcl);
  // Accuracy per WiLD run (wild, paper), then speed per pair (pcl, ironkit).
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].claim, "accuracy");
  EXPECT_EQ(v[0].wild_run, "wild");
  EXPECT_EQ(v[0].reproduced, false);
  EXPECT_NE(v[0].text.find("NOT REPRODUCED"), std::string::npos) << v[0].text;
  EXPECT_EQ(v[1].wild_run, "paper");
  EXPECT_EQ(v[1].reproduced, false);  // 0.70 / 0.57 = 1.23 < 1.25
  EXPECT_EQ(v[2].claim, "speed");
  EXPECT_EQ(v[2].wild_run, "pcl");
  EXPECT_EQ(v[2].reproduced, true);  // 1.5 / 1.0 > 1.40
  // Without rsd nothing is testable.
  s.erase("rsd");
  for (const ClaimVerdict& c : CheckPaperClaims(s)) EXPECT_FALSE(c.reproduced.has_value()) << c.text;
}

}  // namespace
}  // namespace ironkit::eval
