// The per-scan results log of `ironkit eval` (OUT/results.jsonl, or one log per shard under
// OUT/shards/): a header line with the run's fingerprint (options, build, thresholds), then one
// line per finished scan holding everything the report needs (all its descriptors' scores), and
// a "done" line when the run finished. Lines are appended and synced as each scan finishes, so
// an interrupted run keeps every finished scan; `--resume` reads the log back and `--merge`
// gathers the shards' logs into one report. Shards: a scan's shard is a hash of its name, so
// adding scans never moves another scan to a different shard.
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset.h"
#include "eval/evaluate.h"

namespace ironkit::eval {

// Region scores (eval/metrics.h) as JSON and back; a missing/null object reads as not scored
// (results logs written before region scores existed).
nlohmann::json RegionScoresToJson(const RegionScores& r);
RegionScores RegionScoresFromJson(const nlohmann::json& j);

// --- shards ---
struct ShardSpec {
  int index = 1;  // 1-based
  int count = 1;
  bool whole() const { return count == 1; }
  std::string Label() const;  // "3/8"
  std::string FileStem() const;  // "shard-03-of-08"
};
// "I/N" with 1 <= I <= N <= 100000. @throws Error naming the text and the bound.
ShardSpec ParseShard(const std::string& text);
// 1-based shard of a scan: splitmix64(fnv1a64(name)) mod count + 1. Depends on the name only.
int ShardOf(const std::string& scan_name, int count);

// --- what identifies a run ---
// {"version": "0.1.0", "executable_fnv1a64": "..."}: the binary that computed the results.
nlohmann::json BuildFingerprint();
// Differences between two JSON values as "path: a vs b" lines (at most max_lines).
std::vector<std::string> JsonDifferences(const nlohmann::json& a, const nlohmann::json& b,
                                         std::size_t max_lines = 6);

// --- per-scan records ---
// Everything of a ScanEval but the dataset entry (the caller supplies it when reading back);
// figure paths are stored relative to out_dir. Exact: doubles round-trip.
nlohmann::json ScanEvalToJson(const ScanEval& scan, const std::string& out_dir);
// @throws Error when a field is missing or has the wrong type.
ScanEval ScanEvalFromJson(const nlohmann::json& line, const DatasetScan& entry,
                          const std::string& out_dir);

// --- the log file ---
struct ResultsLog {
  std::vector<nlohmann::json> headers;      // every header line (a resumed run adds one)
  std::map<std::string, nlohmann::json> scans;  // scan name -> its (last) line
  bool complete = false;        // a "done" line follows the last header
  std::size_t good_bytes = 0;   // length of the file up to its last complete line
  std::vector<std::string> warnings;  // e.g. a cut last line (the scan in flight when killed)
  std::string path;                   // the file read
  std::map<std::string, int> scan_lines;  // scan name -> line number of its (last) record
  const nlohmann::json& header() const { return headers.back(); }
};
// @throws FileError when unreadable, malformed before the last line, or without a header.
ResultsLog ReadResultsLog(const std::string& path);
// ScanEvalFromJson of entry's record in `log`. @throws FileError "LOG:LINE: problem".
ScanEval ScanEvalFromLog(const ResultsLog& log, const DatasetScan& entry, const std::string& out_dir);

// Appends lines, each written whole and synced to disk before returning.
class ResultsLogWriter {
 public:
  // keep_bytes: resume (the file is cut to its last complete line, then appended to);
  // none: the file is replaced. The header line is written at once.
  // @throws FileError.
  ResultsLogWriter(const std::string& path, const nlohmann::json& header,
                   std::optional<std::size_t> keep_bytes);
  ~ResultsLogWriter();
  ResultsLogWriter(const ResultsLogWriter&) = delete;
  ResultsLogWriter& operator=(const ResultsLogWriter&) = delete;
  void Append(const nlohmann::json& line);  // @throws FileError
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// --- merging shard logs ---
struct MergedRun {
  DatasetEval eval;                 // every scan of the dataset, dataset order, summarised
  nlohmann::json header;            // the first shard's header (all agree on the fingerprint)
  std::vector<std::string> shard_files;
};
// Reads every OUT/<folder>/*.jsonl of one output folder and checks: every shard 1..N present
// once, each complete, the same fingerprint everywhere, every scan of the dataset (the
// header's dataset_path) in exactly one shard (the one its name hashes to). folder: "shards"
// (evaluation shards) or kTuneShardsFolder (tuning shards). @throws Error naming the shards
// at fault.
MergedRun MergeShardLogs(const std::string& out_dir, const std::string& folder = "shards");

// Where a shard's log lives: OUT/shards/shard-03-of-08.jsonl; a whole run: OUT/results.jsonl.
std::string ResultsLogPath(const std::string& out_dir, const ShardSpec& shard);
// A tuning shard's log (`eval --tune-only --shard I/N`): OUT/tune-shards/shard-03-of-08.jsonl,
// the same format with the tuning scans (each with its threshold sweep).
inline constexpr const char* kTuneShardsFolder = "tune-shards";
std::string TuneShardLogPath(const std::string& out_dir, const ShardSpec& shard);

}  // namespace ironkit::eval
