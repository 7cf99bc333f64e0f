// The paper's claims, rules and verdicts (issue 12 item 4): every rule must pass the paper's
// own Table I numbers (the old speed test "WiLD time < 0.6 x RSD time" failed them: 35.68 s
// vs 30.73 s), and the verdicts follow the rules.
#include <gtest/gtest.h>

#include "eval/paper_claims.h"
#include "eval/policy.h"
#include "eval/report.h"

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

// Means of a run of wild (0.36, 0.06 s), rsd (0.57, 2.5 s) and, with `paper`, the paper preset
// (0.70, 0.06 s); PCL-way times 1.0 s vs 1.5 s over 10 scans.
std::map<std::string, DescriptorSummary> Summaries(bool paper) {
  std::map<std::string, DescriptorSummary> s;
  s["wild"].mean_jsi = 0.36;
  s["wild"].mean_descriptor_time_s = 0.06;
  if (paper) {
    s["paper"].mean_jsi = 0.70;
    s["paper"].mean_descriptor_time_s = 0.06;
  }
  s["rsd"].mean_jsi = 0.57;
  s["rsd"].mean_descriptor_time_s = 2.5;
  return s;
}
PclWaySummary PclWay() {
  PclWaySummary pcl;
  pcl.mean_wild_s = 1.0;
  pcl.mean_rsd_s = 1.5;
  pcl.scans = 10;
  return pcl;
}

TEST(EvalPaperClaims, VerdictsPerWildRun) {
  std::map<std::string, DescriptorSummary> s = Summaries(true);
  const std::vector<ClaimVerdict> v = CheckPaperClaims(s, PclWay());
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

// The paper's numbers live once (issue 24 item 5): the report's "Paper" columns and the claims
// read the same Table I, and the claim texts print it exactly as they did when the numbers were
// written out twice (report.cc and paper_claims.cc).
TEST(EvalPaperClaims, OneTableIForTheReportAndTheClaims) {
  ASSERT_NE(PaperNumbersFor("wild"), nullptr);
  ASSERT_NE(PaperNumbersFor("rsd"), nullptr);
  EXPECT_EQ(PaperNumbersFor("wild")->mean_jsi, PaperClaims()[0].paper_wild);
  EXPECT_EQ(PaperNumbersFor("rsd")->mean_jsi, PaperClaims()[0].paper_rsd);
  EXPECT_EQ(PaperNumbersFor("wild")->mean_descriptor_time_s, PaperClaims()[1].paper_wild);
  EXPECT_EQ(PaperNumbersFor("rsd")->mean_descriptor_time_s, PaperClaims()[1].paper_rsd);
  EXPECT_EQ(PaperNumbersFor(kPaperRun)->mean_jsi, kPaperTable1.wild_jsi);
  EXPECT_EQ(PaperNumbersFor("height"), nullptr);
  EXPECT_EQ(PaperClaims()[0].rule,
            "relative reading: WiLD / RSD mean JSI > 1.25 (absolute reading, > +25 points, shown too)");
  EXPECT_EQ(PaperClaims()[1].rule, "speed ratio: RSD time / WiLD time > 1.40");

  const std::vector<ClaimVerdict> v = CheckPaperClaims(Summaries(false), PclWay());
  ASSERT_GE(v.size(), 2u);
  EXPECT_EQ(v[0].text, "Accuracy claim (WiLD's mean JSI over 25 % better than RSD's; paper 64.43 % vs 38.10 %, "
                       "ratio 1.69, +26.33 points), " + RunDisplayName("wild") +
                           ": NOT REPRODUCED: 36.00 % vs RSD 57.00 %, ratio 0.63, -21.00 points (rule: ratio > "
                           "1.25; absolute reading > +25 points: no).");
  EXPECT_EQ(v[1].text, "Speed claim (WiLD more than 40 % faster than RSD; paper 35.68 s vs 51.22 s, speed ratio "
                       "1.44), pair PCL way (PCL normals + the PCL-way WiLD vs the same PCL normals + PCL's RSD, "
                       "10 scans): REPRODUCED: 1.000 s vs RSD 1.500 s, speed ratio 1.50 (rule: > 1.40).");
}

}  // namespace
}  // namespace ironkit::eval
