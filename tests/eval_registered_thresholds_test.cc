// The registered bands are the evaluated ones (issue 12 item 6): every band the committed
// reference report chose on its tuning split is the detector's registered band, with its
// provenance, so `perceive --detector NAME` runs what the report scored. No registered band
// is an untuned placeholder, and a placeholder in use is warned about.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perception/detectors.h"

namespace ironkit {
namespace {

TEST(RegisteredThresholds, EqualTheBandsOfTheCommittedReport) {
  const std::string path = std::string(IRONKIT_SOURCE_DIR) + "/reports/paper10/results.json";
  std::ifstream in(path);
  if (!in) GTEST_SKIP() << path << " absent";
  const nlohmann::json j = nlohmann::json::parse(in);
  int tuned = 0;
  for (auto it = j["thresholds"].begin(); it != j["thresholds"].end(); ++it) {
    const std::string source = it.value()["source"].get<std::string>();
    if (source.rfind("tuned on", 0) != 0) continue;  // paper / own region stage
    // WiLD tuned like the baselines (issue 23): the registered "wild" band stays the paper's.
    if (it.key() == "wild_tuned") continue;
    const DetectorInfo* d = FindDetector(it.key());
    ASSERT_NE(d, nullptr) << it.key();
    ++tuned;
    EXPECT_NEAR(d->lower_threshold, it.value()["lower"].get<double>(), 1e-9)
        << it.key() << ": the report chose " << source << "; register it in perception/detectors.cc";
    EXPECT_NEAR(d->upper_threshold, it.value()["upper"].get<double>(), 1e-9) << it.key();
    EXPECT_EQ(d->tuned_split, j["tuning_split"].get<std::string>()) << it.key();
    EXPECT_FALSE(d->tuned_date.empty()) << it.key();
    EXPECT_NE(d->tuned_command.find("--tune"), std::string::npos) << it.key();
  }
  EXPECT_GE(tuned, 2);
}

TEST(RegisteredThresholds, NoPlaceholderIsRegisteredAndAPlaceholderInUseIsWarned) {
  for (const DetectorInfo& d : Detectors()) {
    EXPECT_FALSE(d.placeholder_thresholds) << d.name;
    EXPECT_EQ(ThresholdsWarning(d, DefaultOptionsFor(d.name).region), "") << d.name;
  }
  DetectorInfo guess = *FindDetector("rsd");
  guess.placeholder_thresholds = true;
  RegionOptions region;
  region.lower_threshold = guess.lower_threshold;
  region.upper_threshold = guess.upper_threshold;
  EXPECT_NE(ThresholdsWarning(guess, region).find("untuned placeholder"), std::string::npos);
  region.upper_threshold = 0.5;  // the user chose another band: no warning
  EXPECT_EQ(ThresholdsWarning(guess, region), "");
}

}  // namespace
}  // namespace ironkit
