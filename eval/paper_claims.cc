#include "eval/paper_claims.h"

#include <cstdio>
#include <sstream>

#include "eval/policy.h"
#include "perception/detectors.h"

namespace ironkit::eval {

namespace {
std::string F(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
constexpr const PaperTable1& kT = kPaperTable1;
}  // namespace

const std::vector<PaperClaim>& PaperClaims() {
  static const std::vector<PaperClaim> kClaims = {
      {"accuracy", "WiLD's mean JSI over 25 % better than RSD's",
       "relative reading: WiLD / RSD mean JSI > " + F("%.2f", kT.accuracy_ratio) + " (absolute reading, > " +
           F("%+.0f", 100 * kT.accuracy_points) + " points, shown too)",
       kT.wild_jsi, kT.rsd_jsi},
      {"speed", "WiLD more than 40 % faster than RSD",
       "speed ratio: RSD time / WiLD time > " + F("%.2f", kT.speed_ratio), kT.wild_time_s, kT.rsd_time_s},
  };
  return kClaims;
}

bool AccuracyRelative(double wild_jsi, double rsd_jsi) { return wild_jsi > kT.accuracy_ratio * rsd_jsi; }
bool AccuracyAbsolute(double wild_jsi, double rsd_jsi) { return wild_jsi - rsd_jsi > kT.accuracy_points; }
bool SpeedClaim(double wild_time_s, double rsd_time_s) {
  return wild_time_s > 0 ? rsd_time_s / wild_time_s > kT.speed_ratio : rsd_time_s > 0;
}

namespace {
ClaimVerdict Accuracy(const std::string& run, const DescriptorSummary& w, const DescriptorSummary* rsd) {
  const std::string name = RunDisplayName(run);
  ClaimVerdict v{"accuracy", run, std::nullopt, std::nullopt, std::nullopt, ""};
  if (!rsd) {
    v.text = "Accuracy claim (" + PaperClaims()[0].statement + ") not tested for " + name +
             ": run rsd too (--descriptors wild,rsd).";
  } else if (w.partial() || rsd->partial()) {
    v.text = "Accuracy claim not tested for " + name + ": the means are partial (" + name + " n=" +
             std::to_string(w.scored_scans) + " of " + std::to_string(w.expected_scans) + ", RSD n=" +
             std::to_string(rsd->scored_scans) + " of " + std::to_string(rsd->expected_scans) + ").";
  } else if (!w.mean_jsi || !rsd->mean_jsi) {
    v.text = "Accuracy claim not testable for " + name + ": a run has no scored scan.";
  } else {
    const double a = *w.mean_jsi, b = *rsd->mean_jsi;
    v.wild = a;
    v.rsd = b;
    const bool rel = AccuracyRelative(a, b), abs = AccuracyAbsolute(a, b);
    v.reproduced = rel;
    std::ostringstream os;
    os << "Accuracy claim (" << PaperClaims()[0].statement << "; paper " << F("%.2f", 100 * kT.wild_jsi)
       << " % vs " << F("%.2f", 100 * kT.rsd_jsi) << " %, ratio " << F("%.2f", kT.wild_jsi / kT.rsd_jsi) << ", "
       << F("%+.2f", 100 * (kT.wild_jsi - kT.rsd_jsi)) << " points), " << name << ": "
       << (rel ? "REPRODUCED" : "NOT REPRODUCED") << ": " << F("%.2f", 100 * a) << " % vs RSD "
       << F("%.2f", 100 * b) << " %, " << (b > 0 ? "ratio " + F("%.2f", a / b) : std::string("RSD at 0")) << ", "
       << F("%+.2f", 100 * (a - b)) << " points (rule: ratio > " << F("%.2f", kT.accuracy_ratio)
       << "; absolute reading > " << F("%+.0f", 100 * kT.accuracy_points) << " points: " << (abs ? "yes" : "no")
       << ").";
    v.text = os.str();
  }
  return v;
}

// One speed pair: a verdict when like_for_like, else the ratio for information only.
ClaimVerdict Speed(const std::string& pair, const std::string& pair_text, std::optional<double> wild_s,
                   std::optional<double> rsd_s, bool like_for_like, const std::string& why_not) {
  ClaimVerdict v{"speed", pair, std::nullopt, wild_s, rsd_s, ""};
  const std::string head = "Speed claim (" + PaperClaims()[1].statement + "; paper " + F("%.2f", kT.wild_time_s) +
                           " s vs " + F("%.2f", kT.rsd_time_s) + " s, speed ratio " +
                           F("%.2f", kT.rsd_time_s / kT.wild_time_s) + "), " + pair_text;
  if (!wild_s || !rsd_s) {
    v.text = head + ": not tested (" + (why_not.empty() ? std::string("no time measured") : why_not) + ").";
    return v;
  }
  const double a = *wild_s, b = *rsd_s;
  const std::string numbers = F("%.3f", a) + " s vs RSD " + F("%.3f", b) + " s, speed ratio " +
                              (a > 0 ? F("%.2f", b / a) : std::string("inf"));
  if (!like_for_like) {
    v.text = head + ": NO VERDICT, not like for like (" + why_not + "): " + numbers + ".";
    return v;
  }
  v.reproduced = SpeedClaim(a, b);
  v.text = head + ": " + (*v.reproduced ? "REPRODUCED" : "NOT REPRODUCED") + ": " + numbers + " (rule: > " + F("%.2f", kT.speed_ratio) + ").";
  return v;
}
}  // namespace

std::vector<ClaimVerdict> CheckPaperClaims(const std::map<std::string, DescriptorSummary>& summary,
                                           const PclWaySummary& pcl_way) {
  std::vector<ClaimVerdict> out;
  const auto rsd_it = summary.find("rsd");
  const DescriptorSummary* rsd = rsd_it == summary.end() ? nullptr : &rsd_it->second;
  for (const char* run : {"wild", kWildTunedRun, kPaperRun}) {
    const auto w = summary.find(run);
    if (w != summary.end()) out.push_back(Accuracy(run, w->second, rsd));
  }
  const auto wild = summary.find("wild");
  if (wild == summary.end() || !rsd) return out;
  const bool partial = wild->second.partial() || rsd->partial();
  std::string timed_on = std::to_string(pcl_way.scans) + " scans";
  if (pcl_way.scans < pcl_way.of_scans) {  // a subset (eval --pcl-way-scans): name it
    timed_on = std::to_string(pcl_way.scans) + " of " + std::to_string(pcl_way.of_scans) + " scans";
    for (std::size_t i = 0; i < pcl_way.scan_names.size(); ++i)
      timed_on += (i ? ", " : ": ") + pcl_way.scan_names[i];
  }
  out.push_back(Speed("pcl", "pair PCL way (PCL normals + the PCL-way WiLD vs the same PCL normals + PCL's RSD, " +
                                 timed_on + ")",
                      partial ? std::nullopt : pcl_way.mean_wild_s, partial ? std::nullopt : pcl_way.mean_rsd_s,
                      true, partial ? "the means are partial" : "no PCL-way times in this run"));
  const DetectorInfo* rsd_info = FindDetector("rsd");
  const bool own_rsd = rsd_info && rsd_info->implementation == "ironkit";
  out.push_back(Speed("ironkit",
                      "pair ironkit (ironkit's fast normals + WiLD vs the rsd run: " +
                          (rsd_info ? rsd_info->implementation : std::string("?")) + " RSD on ironkit's normals)",
                      partial ? std::nullopt : wild->second.mean_descriptor_time_s,
                      partial ? std::nullopt : rsd->mean_descriptor_time_s, own_rsd,
                      partial ? "the means are partial"
                              : "not like for like: the rsd run is not ironkit's own RSD"));
  return out;
}

}  // namespace ironkit::eval
