#include "eval/policy.h"

#include <cstdio>
#include <filesystem>

#include "core/check.h"
#include "perception/detectors.h"

namespace ironkit::eval {
namespace fs = std::filesystem;

namespace {
bool SamePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::equivalent(fs::path(a), fs::path(b), ec)) return true;
  // Neither exists (or one does not): compare the normalised absolute paths.
  const fs::path pa = fs::absolute(fs::path(a), ec).lexically_normal();
  const fs::path pb = fs::absolute(fs::path(b), ec).lexically_normal();
  auto strip = [](fs::path p) { return p.has_filename() ? p : p.parent_path(); };
  return strip(pa) == strip(pb);
}
}  // namespace

TuningSplitChoice ChooseTuningSplit(const TuningSplitRequest& request) {
  TuningSplitChoice out;
  if (request.no_tune) return out;
  std::string split = request.tune;
  const bool named = !split.empty();
  if (!named && !request.evaluated.empty()) {
    fs::path first = fs::path(request.evaluated.front()).lexically_normal();
    if (!first.has_filename()) first = first.parent_path();  // "datasets/paper10/"
    const fs::path sibling = first.parent_path() / "tune";
    std::error_code ec;
    if (fs::is_directory(sibling, ec)) split = sibling.string();
  }
  if (split.empty()) return out;
  for (const std::string& d : request.evaluated) {
    if (!SamePath(d, split)) continue;
    out.refusal = "the tuning split " + split + " is also an evaluated dataset (" + d + ")" +
                  (named ? "" : ", found as the sibling folder 'tune'") +
                  ": thresholds must not come from the evaluated scans; evaluate another "
                  "dataset, name another split with --tune DIR, or pass --no-tune";
    return out;
  }
  out.split = split;
  return out;
}

std::vector<std::string> AllRuns() {
  std::vector<std::string> runs;
  for (const std::string& d : RegisteredDetectors()) {
    runs.push_back(d);
    if (d == "wild") runs.push_back(kWildTunedRun);
  }
  runs.push_back(kPaperRun);
  return runs;
}

bool IsKnownRun(const std::string& run) {
  return run == kPaperRun || run == kWildTunedRun || FindDetector(run) != nullptr;
}

std::string RunDisplayName(const std::string& run) {
  if (run == "wild") return "WiLD (paper thresholds)";
  if (run == kWildTunedRun) return "WiLD (tuned like the baselines)";
  if (run == kPaperRun) return "WiLD, paper preset";
  if (run == "rsd") return "RSD";
  return run;
}

std::string PaperBandText() {
  const DetectorInfo* wild = FindDetector("wild");
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g / %g", wild ? wild->lower_threshold : 0.0, wild ? wild->upper_threshold : 0.0);
  return buf;
}

std::string DetectorOfRun(const std::string& run) {
  if (run == kPaperRun || run == kWildTunedRun) return "wild";
  IRONKIT_CHECK(FindDetector(run) != nullptr, "unknown descriptor '", run, "'");
  return run;
}

bool KeepsPaperThresholds(const std::string& run) { return run == "wild" || run == kPaperRun; }

}  // namespace ironkit::eval
