// The paper's claims about Table I, their rules and verdicts in one tested place (issue 12
// item 4). The report only formats what this returns.
//
// Claims (Estevez et al. 2017, Table I and its text):
//  - accuracy: "WiLD's mean JSI is over 25 % better than RSD's" (64.43 % vs 38.10 %). Two
//    readings: relative (ratio WiLD / RSD > 1.25; paper 1.69) and absolute (difference over
//    +25 points; paper +26.33). Reproduced when the relative reading holds.
//  - speed: "WiLD is more than 40 % faster than RSD" (35.677 s vs 51.22 s), read as a speed
//    ratio: RSD time / WiLD time > 1.40 (paper 1.44). (The reading "WiLD takes < 60 % of RSD's
//    time" fails the paper's own numbers: 35.68 > 0.6 x 51.22 = 30.73.)
// Like for like (issue 23): the accuracy verdict is given for every WiLD run, "wild" (the
// paper's thresholds), "wild_tuned" (tuned by the baselines' protocol) and "paper" (preset);
// the speed verdict for each pair on the same machinery: "pcl" (the PCL-way WiLD against PCL's
// RSD on the same PCL normals, PclWayTimes) and "ironkit" (ironkit's fast WiLD against
// ironkit's own RSD: a verdict only when the "rsd" detector is ironkit's implementation,
// DetectorInfo::implementation; otherwise the ratio is shown as not like for like).
// Every rule is checked against the paper's own numbers in the tests: a rule the paper fails
// is the wrong reading.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/evaluate.h"

namespace ironkit::eval {

// Table I of the paper and the margins its text claims: the one place the paper's numbers
// live (issue 24 item 5). The claims below and the report's "Paper" columns
// (PaperNumbersFor, report.h) read them; the texts print them.
struct PaperTable1 {
  double wild_jsi = 0.6443;     // mean JSI over the 10 experiments, fraction (64.43 %)
  double rsd_jsi = 0.3810;      // (38.10 %)
  double wild_time_s = 35.677;  // mean time, s, Intel Core i7-4790 @ 3.60GHz, PCL 1.7
  double rsd_time_s = 51.22;
  double accuracy_ratio = 1.25;   // "over 25 % better": WiLD / RSD mean JSI above this
  double accuracy_points = 0.25;  // the absolute reading: WiLD - RSD above this (fraction)
  double speed_ratio = 1.40;      // "more than 40 % faster": RSD time / WiLD time above this
};
inline constexpr PaperTable1 kPaperTable1{};

struct PaperClaim {
  std::string id;         // "accuracy", "speed"
  std::string statement;  // the paper's words
  std::string rule;       // the test applied
  double paper_wild = 0;  // the paper's numbers (fraction JSI, or seconds)
  double paper_rsd = 0;
};
const std::vector<PaperClaim>& PaperClaims();

// The rule of a claim applied to a (WiLD, RSD) pair of means.
bool AccuracyRelative(double wild_jsi, double rsd_jsi);  // wild > accuracy_ratio (1.25) rsd
bool AccuracyAbsolute(double wild_jsi, double rsd_jsi);  // wild - rsd > accuracy_points (0.25)
bool SpeedClaim(double wild_time_s, double rsd_time_s);  // rsd / wild > speed_ratio (1.40)

struct ClaimVerdict {
  std::string claim;      // PaperClaim::id
  std::string wild_run;   // accuracy: "wild", "wild_tuned" or "paper"; speed: the pair, "pcl" or "ironkit"
  std::optional<bool> reproduced;  // none: not testable (a run missing, no scored scan)
  std::optional<double> wild, rsd;  // the measured means
  std::string text;       // one sentence for the report
};

// Accuracy verdicts for each WiLD run present ("wild", "wild_tuned", "paper") against "rsd",
// then the speed verdicts of the pairs ("pcl" from pcl_way, "ironkit" from the runs' times).
// A partial summary (DescriptorSummary::partial) gives no verdict.
std::vector<ClaimVerdict> CheckPaperClaims(const std::map<std::string, DescriptorSummary>& summary,
                                           const PclWaySummary& pcl_way = {});

}  // namespace ironkit::eval
