#include "eval/floors.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/check.h"

namespace ironkit::eval {
using nlohmann::json;

namespace {
double FloorValue(const json& v, const std::string& path, const std::string& where) {
  if (!v.is_number()) throw FileError(path, where + " is not a number");
  const double x = v.get<double>();
  if (!(x >= 0.0 && x <= 1.0)) throw FileError(path, where + " = " + v.dump() + " is outside [0, 1]");
  return x;
}
std::string F4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f", v);
  return buf;
}
}  // namespace

Floors ReadFloors(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not a floors JSON file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open (missing or unreadable)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw FileError(path, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw FileError(path, "not a JSON object");
  if (!j.contains("why") || !j["why"].is_string() || j["why"].get<std::string>().empty())
    throw FileError(path, "no \"why\" string (say why these floors are what they are)");
  if (!j.contains("descriptors") || !j["descriptors"].is_object() || j["descriptors"].empty())
    throw FileError(path, "no \"descriptors\" object");
  Floors out;
  out.source = path;
  out.why = j["why"].get<std::string>();
  if (j.contains("date") && j["date"].is_string()) out.date = j["date"].get<std::string>();
  for (auto it = j["descriptors"].begin(); it != j["descriptors"].end(); ++it) {
    const std::string d = it.key();
    if (!it.value().is_object()) throw FileError(path, "descriptors." + d + " is not an object");
    DescriptorFloors f;
    if (it.value().contains("mean_jsi"))
      f.mean_jsi = FloorValue(it.value()["mean_jsi"], path, "descriptors." + d + ".mean_jsi");
    if (it.value().contains("scans")) {
      const json& scans = it.value()["scans"];
      if (!scans.is_object()) throw FileError(path, "descriptors." + d + ".scans is not an object");
      for (auto s = scans.begin(); s != scans.end(); ++s)
        f.scans[s.key()] = FloorValue(s.value(), path, "descriptors." + d + ".scans." + s.key());
    }
    out.descriptors[d] = f;
  }
  return out;
}

FloorOutcome CheckFloors(const DatasetEval& eval, const Floors& floors) {
  FloorOutcome o;
  int held = 0;
  auto fail = [&](const std::string& line) {
    o.passed = false;
    o.failures.push_back("floor failed: " + line);
  };
  for (const auto& [d, f] : floors.descriptors) {
    const auto sum = eval.summary.find(d);
    if (sum == eval.summary.end()) {
      o.checked += (f.mean_jsi ? 1 : 0) + static_cast<int>(f.scans.size());
      fail(d + " has floors in " + floors.source + " but was not evaluated");
      continue;
    }
    if (f.mean_jsi) {
      ++o.checked;
      if (!sum->second.mean_jsi) fail(d + " mean JSI undefined (no scored scan), floor " + F4(*f.mean_jsi));
      else if (*sum->second.mean_jsi < *f.mean_jsi)
        fail(d + " mean JSI " + F4(*sum->second.mean_jsi) + " < floor " + F4(*f.mean_jsi));
      else ++held;
    }
    for (const auto& [scan, floor] : f.scans) {
      ++o.checked;
      const ScanEval* s = nullptr;
      for (const ScanEval& e : eval.scans)
        if (e.entry.name == scan) s = &e;
      if (!s) {
        fail(d + " " + scan + ": scan not in the evaluated dataset, floor " + F4(floor));
        continue;
      }
      const auto de = s->descriptors.find(d);
      if (!s->evaluated || de == s->descriptors.end() || !de->second.scores.jsi) {
        fail(d + " " + scan + ": no JSI (scan status " + s->status + "), floor " + F4(floor));
        continue;
      }
      const double v = *de->second.scores.jsi;
      if (v < floor) fail(d + " " + scan + " JSI " + F4(v) + " < floor " + F4(floor));
      else ++held;
    }
  }
  o.message = std::string(o.passed ? "floors passed: " : "floors FAILED: ") + std::to_string(held) +
              " of " + std::to_string(o.checked) + " floors held (" + floors.source +
              (floors.date.empty() ? std::string() : ", set " + floors.date) + ")";
  return o;
}

}  // namespace ironkit::eval
