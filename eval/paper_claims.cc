#include "eval/paper_claims.h"

#include <cstdio>
#include <sstream>

#include "eval/policy.h"

namespace ironkit::eval {

const std::vector<PaperClaim>& PaperClaims() {
  static const std::vector<PaperClaim> kClaims = {
      {"accuracy", "WiLD's mean JSI over 25 % better than RSD's",
       "relative reading: WiLD / RSD mean JSI > 1.25 (absolute reading, > +25 points, shown too)",
       0.6443, 0.3810},
      {"speed", "WiLD more than 40 % faster than RSD",
       "speed ratio: RSD time / WiLD time > 1.40", 35.677, 51.22},
  };
  return kClaims;
}

bool AccuracyRelative(double wild_jsi, double rsd_jsi) { return wild_jsi > 1.25 * rsd_jsi; }
bool AccuracyAbsolute(double wild_jsi, double rsd_jsi) { return wild_jsi - rsd_jsi > 0.25; }
bool SpeedClaim(double wild_time_s, double rsd_time_s) {
  return wild_time_s > 0 ? rsd_time_s / wild_time_s > 1.40 : rsd_time_s > 0;
}

namespace {
std::string F(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
std::string RunName(const std::string& run) {
  return run == kPaperRun ? "WiLD (paper preset)" : "WiLD";
}
}  // namespace

std::vector<ClaimVerdict> CheckPaperClaims(const std::map<std::string, DescriptorSummary>& summary) {
  std::vector<ClaimVerdict> out;
  const auto rsd = summary.find("rsd");
  for (const char* run_name : {"wild", kPaperRun}) {
    const std::string run = run_name;
    const auto w = summary.find(run);
    if (w == summary.end()) continue;
    const std::string name = RunName(run);
    {
      ClaimVerdict v{"accuracy", run, std::nullopt, std::nullopt, std::nullopt, ""};
      if (rsd == summary.end()) {
        v.text = "Accuracy claim (" + PaperClaims()[0].statement + ") not tested for " + name +
                 ": run rsd too (--descriptors wild,rsd).";
      } else if (!w->second.mean_jsi || !rsd->second.mean_jsi) {
        v.text = "Accuracy claim not testable for " + name + ": a run has no scored scan.";
      } else {
        const double a = *w->second.mean_jsi, b = *rsd->second.mean_jsi;
        v.wild = a;
        v.rsd = b;
        const bool rel = AccuracyRelative(a, b), abs = AccuracyAbsolute(a, b);
        v.reproduced = rel;
        std::ostringstream os;
        os << "Accuracy claim (" << PaperClaims()[0].statement << "; paper 64.43 % vs 38.10 %, "
           << "ratio 1.69, +26.33 points), " << name << ": " << (rel ? "REPRODUCED" : "NOT REPRODUCED")
           << ": " << F("%.2f", 100 * a) << " % vs RSD " << F("%.2f", 100 * b) << " %, "
           << (b > 0 ? "ratio " + F("%.2f", a / b) : std::string("RSD at 0")) << ", "
           << F("%+.2f", 100 * (a - b)) << " points (rule: ratio > 1.25; absolute reading > +25 points: "
           << (abs ? "yes" : "no") << ").";
        v.text = os.str();
      }
      out.push_back(v);
    }
    {
      ClaimVerdict v{"speed", run, std::nullopt, std::nullopt, std::nullopt, ""};
      const auto* wt = &w->second.mean_descriptor_time_s;
      if (rsd == summary.end() || !*wt || !rsd->second.mean_descriptor_time_s) {
        v.text = "Speed claim (" + PaperClaims()[1].statement + ") not tested for " + name + ".";
      } else {
        const double a = **wt, b = *rsd->second.mean_descriptor_time_s;
        v.wild = a;
        v.rsd = b;
        v.reproduced = SpeedClaim(a, b);
        std::ostringstream os;
        os << "Speed claim (" << PaperClaims()[1].statement << "; paper 35.68 s vs 51.22 s, "
           << "speed ratio 1.44), " << name << ": " << (*v.reproduced ? "REPRODUCED" : "NOT REPRODUCED")
           << ": " << F("%.3f", a) << " s vs RSD " << F("%.3f", b) << " s, speed ratio "
           << (a > 0 ? F("%.2f", b / a) : std::string("inf")) << " (rule: > 1.40).";
        v.text = os.str();
      }
      out.push_back(v);
    }
  }
  return out;
}

}  // namespace ironkit::eval
