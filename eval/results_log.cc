#include "eval/results_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/check.h"

namespace ironkit::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// nlohmann's message without its "[json.exception.type_error.302] " prefix.
std::string JsonProblem(const json::exception& e) {
  const std::string what = e.what();
  const std::size_t end = what.rfind("] ", what.find(' ') == std::string::npos ? 0 : what.find(' '));
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

std::uint64_t Fnv1a64(const char* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

bool ParseInt(const std::string& s, long long* out) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  *out = std::stoll(s);
  return true;
}

json OrNull(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> OptDouble(const json& j, const char* key) {
  const json& v = j.at(key);
  if (v.is_null()) return std::nullopt;
  return v.get<double>();
}

double DoubleOrNan(const json& v) {
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

json ScoresToJson(const Scores& s) {
  return {{"detected", s.detected},   {"labelled", s.labelled}, {"intersection", s.intersection},
          {"union", s.union_size},    {"jsi", OrNull(s.jsi)},   {"precision", OrNull(s.precision)},
          {"recall", OrNull(s.recall)}, {"f1", OrNull(s.f1)}};
}

Scores ScoresFromJson(const json& j) {
  Scores s;
  s.detected = j.at("detected").get<std::size_t>();
  s.labelled = j.at("labelled").get<std::size_t>();
  s.intersection = j.at("intersection").get<std::size_t>();
  s.union_size = j.at("union").get<std::size_t>();
  s.correct_nothing = s.union_size == 0;
  s.jsi = OptDouble(j, "jsi");
  s.precision = OptDouble(j, "precision");
  s.recall = OptDouble(j, "recall");
  s.f1 = OptDouble(j, "f1");
  return s;
}

std::string ShortDump(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

void Differences(const json& a, const json& b, const std::string& path,
                 std::vector<std::string>* out, std::size_t max_lines) {
  if (out->size() >= max_lines) return;
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
      const std::string p = path.empty() ? k : path + "." + k;
      if (!a.contains(k)) out->push_back(p + ": (absent) vs " + ShortDump(b[k]));
      else if (!b.contains(k)) out->push_back(p + ": " + ShortDump(a[k]) + " vs (absent)");
      else Differences(a[k], b[k], p, out, max_lines);
      if (out->size() >= max_lines) return;
    }
    return;
  }
  if (a != b) out->push_back((path.empty() ? "(value)" : path) + ": " + ShortDump(a) + " vs " + ShortDump(b));
}

}  // namespace

std::string ShardSpec::Label() const { return std::to_string(index) + "/" + std::to_string(count); }

std::string ShardSpec::FileStem() const {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "shard-%02d-of-%02d", index, count);
  return buf;
}

ShardSpec ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  long long i = 0, n = 0;
  if (slash == std::string::npos || !ParseInt(text.substr(0, slash), &i) ||
      !ParseInt(text.substr(slash + 1), &n))
    throw Error("--shard '" + text + "': expected I/N, e.g. 3/8");
  if (n < 1 || n > 100000 || i < 1 || i > n)
    throw Error("--shard '" + text + "': need 1 <= I <= N <= 100000");
  return {static_cast<int>(i), static_cast<int>(n)};
}

int ShardOf(const std::string& scan_name, int count) {
  IRONKIT_CHECK(count >= 1, "shard count must be >= 1");
  const std::uint64_t h = SplitMix64(Fnv1a64(scan_name.data(), scan_name.size()));
  return static_cast<int>(h % static_cast<std::uint64_t>(count)) + 1;
}

json BuildFingerprint() {
  json j = {{"version", "0.1.0"}};
  std::ifstream in("/proc/self/exe", std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  std::vector<char> buf(1 << 20);
  bool read_any = false;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    h = Fnv1a64(buf.data(), static_cast<std::size_t>(n), h);
    read_any = true;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  j["executable_fnv1a64"] = read_any ? std::string(hex) : std::string("unknown");
  return j;
}

std::vector<std::string> JsonDifferences(const json& a, const json& b, std::size_t max_lines) {
  std::vector<std::string> out;
  Differences(a, b, "", &out, max_lines);
  return out;
}

json RegionScoresToJson(const RegionScores& r) {
  if (!r.scored) return nullptr;
  return {{"regions", r.regions},
          {"found", r.found},
          {"region_recall", r.region_recall ? json(*r.region_recall) : json(nullptr)},
          {"false_area_cm2", r.false_area_cm2},
          {"detected_area_cm2", r.detected_area_cm2},
          {"labelled_area_cm2", r.labelled_area_cm2}};
}

RegionScores RegionScoresFromJson(const json& j) {
  RegionScores r;
  if (!j.is_object()) return r;
  r.scored = true;
  r.regions = j.at("regions").get<int>();
  r.found = j.at("found").get<int>();
  if (j.contains("region_recall") && !j["region_recall"].is_null()) r.region_recall = j["region_recall"].get<double>();
  r.false_area_cm2 = j.at("false_area_cm2").get<double>();
  r.detected_area_cm2 = j.at("detected_area_cm2").get<double>();
  r.labelled_area_cm2 = j.at("labelled_area_cm2").get<double>();
  return r;
}

json ScanEvalToJson(const ScanEval& s, const std::string& out_dir) {
  json ds = json::object();
  for (const auto& [name, d] : s.descriptors) {
    ds[name] = {{"status", d.status},
                {"message", d.message},
                {"scores", ScoresToJson(d.scores)},
                {"wrinkleness", d.wrinkleness},
                {"descriptor_time_s", OrNull(d.descriptor_time_s)},
                {"total_time_s", OrNull(d.total_time_s)},
                {"lower_threshold", d.thresholds.lower},
                {"upper_threshold", d.thresholds.upper},
                {"garment_points", d.garment_points},
                {"sweep_reproduces_run", d.sweep_reproduces_run},
                {"regions", RegionScoresToJson(d.regions)}};
    if (!d.sweep.empty()) {
      json sweep = json::array();
      for (const Scores& sc : d.sweep) sweep.push_back(ScoresToJson(sc));
      ds[name]["sweep"] = sweep;
    }
  }
  json figures = json::array();
  for (const std::string& f : s.figures) {
    const std::string rel = fs::path(f).lexically_relative(out_dir).string();
    figures.push_back(rel.empty() || rel.rfind("..", 0) == 0 ? f : rel);
  }
  return {{"kind", "scan"},
          {"scan", s.entry.name},
          {"file", fs::path(s.entry.path).filename().string()},
          {"status", s.status},
          {"message", s.message},
          {"points", s.points},
          {"garment_points", s.garment_points},
          {"labelled_points", s.labelled_points},
          {"label_source", s.label_source},
          {"label_provenance", s.label_provenance},
          {"segmentation_jsi", OrNull(s.segmentation_jsi)},
          {"evaluated", s.evaluated},
          {"figures", figures},
          {"pcl_way", s.pcl_way ? json{{"normals_s", s.pcl_way->normals_s},
                                       {"wild_s", s.pcl_way->wild_s},
                                       {"rsd_s", s.pcl_way->rsd_s},
                                       {"garment_points", s.pcl_way->garment_points}}
                                 : json(nullptr)},
          {"descriptors", ds}};
}

ScanEval ScanEvalFromJson(const json& j, const DatasetScan& entry, const std::string& out_dir) {
  ScanEval s;
  s.entry = entry;
  try {
    s.status = j.at("status").get<std::string>();
    s.message = j.at("message").get<std::string>();
    s.points = j.at("points").get<std::size_t>();
    s.garment_points = j.at("garment_points").get<std::size_t>();
    s.labelled_points = j.at("labelled_points").get<std::size_t>();
    s.label_source = j.at("label_source").get<std::string>();
    s.label_provenance = j.value("label_provenance", std::string());
    s.segmentation_jsi = OptDouble(j, "segmentation_jsi");
    s.evaluated = j.at("evaluated").get<bool>();
    if (j.contains("pcl_way") && !j.at("pcl_way").is_null()) {
      const json& t = j.at("pcl_way");
      s.pcl_way = PclWayTimes{t.at("normals_s").get<double>(), t.at("wild_s").get<double>(),
                              t.at("rsd_s").get<double>(), t.at("garment_points").get<std::size_t>()};
    }
    for (const json& f : j.at("figures")) {
      const fs::path p(f.get<std::string>());
      s.figures.push_back(p.is_absolute() ? p.string() : (fs::path(out_dir) / p).string());
    }
    for (auto it = j.at("descriptors").begin(); it != j.at("descriptors").end(); ++it) {
      const json& o = it.value();
      DescriptorEval d;
      d.status = o.at("status").get<std::string>();
      d.message = o.at("message").get<std::string>();
      d.scores = ScoresFromJson(o.at("scores"));
      d.wrinkleness = DoubleOrNan(o.at("wrinkleness"));
      d.descriptor_time_s = OptDouble(o, "descriptor_time_s");
      d.total_time_s = OptDouble(o, "total_time_s");
      d.thresholds = {o.at("lower_threshold").get<double>(), o.at("upper_threshold").get<double>()};
      d.garment_points = o.at("garment_points").get<std::size_t>();
      d.sweep_reproduces_run = o.at("sweep_reproduces_run").get<bool>();
      if (o.contains("regions")) d.regions = RegionScoresFromJson(o.at("regions"));
      if (o.contains("sweep"))
        for (const json& sc : o.at("sweep")) d.sweep.push_back(ScoresFromJson(sc));
      s.descriptors[it.key()] = std::move(d);
    }
  } catch (const json::exception& e) {
    throw Error("the record of scan '" + entry.name + "' is damaged: " + JsonProblem(e));
  }
  return s;
}

ScanEval ScanEvalFromLog(const ResultsLog& log, const DatasetScan& entry, const std::string& out_dir) {
  const auto line = log.scan_lines.find(entry.name);
  const std::string where = log.path + (line == log.scan_lines.end() ? "" : ":" + std::to_string(line->second));
  try {
    return ScanEvalFromJson(log.scans.at(entry.name), entry, out_dir);
  } catch (const Error& e) {
    throw FileError(where, e.what());
  }
}

ResultsLog ReadResultsLog(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path, "is a directory, not a results log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open the results log");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ResultsLog log;
  log.path = path;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const bool last = nl == std::string::npos || nl + 1 >= text.size();
    const std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    ++line_no;
    json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (nl == std::string::npos || j.is_discarded() || !j.is_object() || !j.contains("kind")) {
      if (last) {  // cut while being written (the process was killed): drop it
        log.warnings.push_back(path + ": line " + std::to_string(line_no) +
                               " is incomplete (cut while being written); ignored");
        break;
      }
      throw FileError(path, "line " + std::to_string(line_no) + " is not a results-log record");
    }
    const std::string kind = j["kind"].is_string() ? j["kind"].get<std::string>() : "";
    if (kind == "header") {
      log.headers.push_back(j);
      log.complete = false;
    } else if (log.headers.empty()) {
      throw FileError(path, "line " + std::to_string(line_no) + ": a record before the header");
    } else if (kind == "scan") {
      if (!j.contains("scan") || !j["scan"].is_string())
        throw FileError(path, "line " + std::to_string(line_no) + ": scan record without a name");
      log.scans[j["scan"].get<std::string>()] = j;
      log.scan_lines[j["scan"].get<std::string>()] = line_no;
    } else if (kind == "done") {
      log.complete = true;
    } else {
      throw FileError(path, "line " + std::to_string(line_no) + ": unknown record kind '" + kind + "'");
    }
    pos = nl + 1;
    log.good_bytes = pos;
  }
  if (log.headers.empty()) throw FileError(path, "no header line (not an ironkit results log?)");
  for (const char* key : {"fingerprint", "dataset_path", "descriptors"})
    if (!log.header().contains(key)) throw FileError(path, std::string("header line without \"") + key + "\"");
  return log;
}

ResultsLogWriter::ResultsLogWriter(const std::string& path, const json& header,
                                   std::optional<std::size_t> keep_bytes)
    : path_(path) {
  std::error_code ec;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), ec);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (keep_bytes ? 0 : O_TRUNC), 0644);
  if (fd_ < 0) throw FileError(path, std::string("cannot open for writing: ") + std::strerror(errno));
  if (keep_bytes && ::ftruncate(fd_, static_cast<off_t>(*keep_bytes)) != 0)
    throw FileError(path, std::string("cannot cut to its last complete line: ") + std::strerror(errno));
  if (::lseek(fd_, 0, SEEK_END) < 0) throw FileError(path, std::string("seek: ") + std::strerror(errno));
  Append(header);
}

ResultsLogWriter::~ResultsLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void ResultsLogWriter::Append(const json& line) {
  const std::string text = line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw FileError(path_, std::string("write failed: ") + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0 && errno != EINVAL)
    throw FileError(path_, std::string("sync failed: ") + std::strerror(errno));
}

std::string ResultsLogPath(const std::string& out_dir, const ShardSpec& shard) {
  if (shard.whole()) return (fs::path(out_dir) / "results.jsonl").string();
  return (fs::path(out_dir) / "shards" / (shard.FileStem() + ".jsonl")).string();
}

std::string TuneShardLogPath(const std::string& out_dir, const ShardSpec& shard) {
  return (fs::path(out_dir) / kTuneShardsFolder / (shard.FileStem() + ".jsonl")).string();
}

MergedRun MergeShardLogs(const std::string& out_dir, const std::string& folder) {
  const fs::path dir = fs::path(out_dir) / folder;
  const bool tuning = folder == kTuneShardsFolder;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(dir.string(), std::string("no ") + folder + " folder (run `ironkit eval ... " +
                                      (tuning ? "--tune-only " : "") + "--shard I/N -o " + out_dir + "` first)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".jsonl") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw FileError(dir.string(), "no shard logs (*.jsonl)");

  struct Shard {
    std::string file;
    ResultsLog log;
    int index = 0, count = 0;
  };
  std::vector<Shard> shards;
  for (const std::string& f : files) {
    Shard s;
    s.file = f;
    s.log = ReadResultsLog(f);
    try {
      s.index = s.log.header().at("shard").at("index").get<int>();
      s.count = s.log.header().at("shard").at("count").get<int>();
    } catch (const json::exception&) {
      throw FileError(f, "header without a shard index/count");
    }
    shards.push_back(std::move(s));
  }
  const Shard& first = shards.front();
  const json& fingerprint = first.log.header().at("fingerprint");
  std::vector<std::string> problems;
  std::map<int, std::vector<std::string>> by_index;
  for (const Shard& s : shards) {
    const std::string name = fs::path(s.file).filename().string();
    by_index[s.index].push_back(name);
    if (s.count != first.count)
      problems.push_back(name + ": shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                         " but " + fs::path(first.file).filename().string() + " is of " +
                         std::to_string(first.count) + " shards");
    const std::vector<std::string> diff = JsonDifferences(fingerprint, s.log.header().at("fingerprint"));
    if (!diff.empty()) {
      std::string d;
      for (const std::string& x : diff) d += (d.empty() ? "" : "; ") + x;
      problems.push_back(name + ": different options/build/thresholds than " +
                         fs::path(first.file).filename().string() + " (" + d + ")");
    }
    if (!s.log.complete)
      problems.push_back(name + ": incomplete (" + std::to_string(s.log.scans.size()) + " of " +
                         std::to_string(s.log.header().value("scans_in_shard", 0)) +
                         " scans; rerun that shard with --resume)");
  }
  for (int i = 1; i <= first.count; ++i) {
    auto it = by_index.find(i);
    if (it == by_index.end())
      problems.push_back("shard " + std::to_string(i) + "/" + std::to_string(first.count) + " is missing (" +
                         ShardSpec{i, first.count}.FileStem() + ".jsonl)");
    else if (it->second.size() > 1) {
      std::string names;
      for (const std::string& n : it->second) names += (names.empty() ? "" : ", ") + n;
      problems.push_back("shard " + std::to_string(i) + " appears " + std::to_string(it->second.size()) +
                         " times (" + names + ")");
    }
  }
  // One line that starts with what is wrong (issue 27); several problems are joined by "; ".
  auto fail = [&] {
    std::string msg = "cannot merge: ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw FileError(dir.string(), msg);
  };
  if (!problems.empty()) fail();

  MergedRun merged;
  merged.header = first.log.header();
  merged.shard_files = files;
  const std::string root = merged.header.at("dataset_path").get<std::string>();
  merged.eval.dataset = ReadDataset(root);
  merged.eval.dataset.root = merged.header.value("dataset_root", root);  // as the shards were given it
  for (const json& d : merged.header.at("descriptors")) merged.eval.descriptors.push_back(d.get<std::string>());

  std::map<std::string, std::string> owner;  // scan -> shard file
  for (const Shard& s : shards) {
    const std::string name = fs::path(s.file).filename().string();
    for (const auto& [scan, line] : s.log.scans) {
      (void)line;
      auto [it, inserted] = owner.emplace(scan, name);
      if (!inserted) problems.push_back("scan " + scan + " is in " + it->second + " and in " + name);
      else if (ShardOf(scan, s.count) != s.index)
        problems.push_back("scan " + scan + " is in " + name + " but belongs to shard " +
                           std::to_string(ShardOf(scan, s.count)));
    }
  }
  std::set<std::string> in_dataset;
  for (const DatasetScan& e : merged.eval.dataset.scans) {
    in_dataset.insert(e.name);
    if (!owner.count(e.name))
      problems.push_back("scan " + e.name + " of " + root + " is in no shard (its shard " +
                         std::to_string(ShardOf(e.name, first.count)) + " did not evaluate it)");
  }
  for (const auto& [scan, file] : owner)
    if (!in_dataset.count(scan)) problems.push_back("scan " + scan + " in " + file + " is not in " + root);
  if (!problems.empty()) fail();

  for (const DatasetScan& e : merged.eval.dataset.scans) {
    const std::string& file = owner.at(e.name);
    for (const Shard& s : shards)
      if (fs::path(s.file).filename().string() == file)
        merged.eval.scans.push_back(ScanEvalFromLog(s.log, e, out_dir));
  }
  merged.eval.summary = Summarize(merged.eval.scans, merged.eval.descriptors);
  return merged;
}

}  // namespace ironkit::eval
