#include "cli/eval_slurm.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/check.h"
#include "core/log.h"
#include "eval/dataset.h"
#include "eval/results_log.h"

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string Quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=/.,:@%") ==
                        std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string QuoteAll(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += (s.empty() ? "" : " ") + Quote(a);
  return s;
}

// Runs a command, returns its stdout; exit status in *status.
std::string Capture(const std::string& command, int* status) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) {
    *status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  *status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

void WriteScript(const std::string& path, const std::string& body) {
  std::ofstream out(path);
  if (!out) throw FileError(path, "cannot write");
  out << "#!/bin/sh\n# written by ironkit eval --slurm\n" << body << "\n";
  out.close();
  if (!out) throw FileError(path, "write failed");
  fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
}

struct Submission {
  json j;
  std::string path;
  std::string Dir() const { return j.at("slurm_dir").get<std::string>(); }
};

Submission LoadSubmission(const std::string& outdir) {
  Submission s;
  s.path = (fs::path(outdir) / "slurm" / "submission.json").string();
  std::ifstream in(s.path);
  if (!in) throw FileError(s.path, "cannot open (not an output folder of `ironkit eval --slurm`?)");
  s.j = json::parse(in, nullptr, false);
  if (s.j.is_discarded() || !s.j.is_object()) throw FileError(s.path, "malformed");
  return s;
}

void SaveSubmission(const Submission& s) {
  std::ofstream out(s.path);
  out << s.j.dump(2) << "\n";
  if (!out) throw FileError(s.path, "write failed");
}

// sbatch --parsable ... SCRIPT -> job id. @throws Error with sbatch's message.
std::string Sbatch(const Submission& s, const std::string& what, const std::vector<std::string>& args,
                   const std::string& script) {
  std::vector<std::string> cmd{"sbatch", "--parsable", "--job-name=ironkit-" + what,
                               "--chdir=" + s.j.at("cwd").get<std::string>()};
  for (const json& a : s.j.at("sbatch_args")) cmd.push_back(a.get<std::string>());
  for (const std::string& a : args) cmd.push_back(a);
  cmd.push_back(script);
  int status = 0;
  const std::string out = Capture(QuoteAll(cmd), &status);
  std::string id = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
  id = id.substr(0, id.find(';'));
  if (status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error("sbatch failed for the " + what + " job (" + QuoteAll(cmd) + "): " + out);
  return id;
}

std::string Log(const Submission& s, const std::string& name) {
  return "--output=" + (fs::path(s.Dir()) / "logs" / name).string();
}

void Record(Submission& s, const std::string& what, const std::string& id, const std::string& detail) {
  s.j["jobs"].push_back({{"what", what}, {"id", id}, {"detail", detail}});
  std::ofstream(fs::path(s.Dir()) / "jobs.txt", std::ios::app) << what << " " << id << " " << detail << "\n";
  std::printf("%s job %s%s%s\n", what.c_str(), id.c_str(), detail.empty() ? "" : ": ", detail.c_str());
}

// Submits the array of `tasks` ("1-8" or "2,5"), its merge job (afterok) and watch job (afterany).
void SubmitRound(Submission& s, const std::string& tasks, const std::string& after) {
  std::vector<std::string> array_args{"--array=" + tasks, Log(s, "shard-%A_%a.out")};
  if (!after.empty()) array_args.push_back("--dependency=afterok:" + after);
  if (!after.empty()) array_args.push_back("--kill-on-invalid-dep=yes");
  const std::string dir = s.Dir();
  const std::string array = Sbatch(s, "shards", array_args, (fs::path(dir) / "shard.sh").string());
  Record(s, "shards", array, "array " + tasks + " of " + std::to_string(s.j.at("shards").get<int>()));
  const std::string merge = Sbatch(s, "merge",
                                   {"--dependency=afterok:" + array, "--kill-on-invalid-dep=yes", Log(s, "merge-%j.out")},
                                   (fs::path(dir) / "merge.sh").string());
  Record(s, "merge", merge, "after the array succeeds: " + s.j.at("out").get<std::string>() + "/report.html");
  const std::string watch = Sbatch(s, "watch", {"--dependency=afterany:" + array, Log(s, "watch-%j.out")},
                                   (fs::path(dir) / "watch.sh").string());
  Record(s, "watch", watch, "after the array ends: resubmits shards that did not complete");
  s.j["merge_job"] = merge;
}

// The tuning array of `tasks` and its tune-merge job (afterok). Returns the tune-merge job id.
std::string SubmitTuning(Submission& s, const std::string& tasks) {
  const fs::path dir = s.Dir();
  const std::string array = Sbatch(s, "tune", {"--array=" + tasks, Log(s, "tune-%A_%a.out")}, (dir / "tune.sh").string());
  Record(s, "tune", array,
         "array " + tasks + " of " + std::to_string(s.j.at("tune_shards").get<int>()) +
             " tuning shards: --tune-only --shard -> " + s.j.at("out").get<std::string>() + "/tune-shards/");
  const std::string merge = Sbatch(s, "tune-merge",
                                   {"--dependency=afterok:" + array, "--kill-on-invalid-dep=yes", Log(s, "tune-merge-%j.out")},
                                   (dir / "tune-merge.sh").string());
  Record(s, "tune-merge", merge, "after the tuning array succeeds: --tune-merge -> " + s.j.at("thresholds").get<std::string>());
  return merge;
}

// Shards 1..n of which a log (logs_of(i)) is missing or incomplete.
template <typename LogsOf>
std::vector<int> IncompleteShards(int n, const LogsOf& logs_of) {
  std::vector<int> incomplete;
  for (int i = 1; i <= n; ++i) {
    bool done = true;
    for (const std::string& log : logs_of(i)) {
      std::error_code ec;
      if (!fs::exists(log, ec)) {
        done = false;
        continue;
      }
      try {
        if (!eval::ReadResultsLog(log).complete) done = false;
      } catch (const Error&) {
        done = false;
      }
    }
    if (!done) incomplete.push_back(i);
  }
  return incomplete;
}

std::string TaskList(const std::vector<int>& tasks) {
  std::string s;
  for (int i : tasks) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

}  // namespace

std::vector<std::string> ArgsWithoutSlurm(int argc, char** argv) {
  static const std::set<std::string> kFlags{"--slurm"};
  static const std::set<std::string> kWithValue{"--partition", "--array-size", "--sbatch-arg",
                                                "--max-resubmits", "--tune-array-size"};
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string key = a.substr(0, a.find('='));
    if (kFlags.count(a)) continue;
    if (kWithValue.count(key)) {
      if (a.find('=') == std::string::npos) ++i;  // its value is the next word
      continue;
    }
    out.push_back(a);
  }
  return out;
}

int TuningShardCount(const std::string& tune, const SlurmOptions& options) {
  if (tune.empty()) return 0;
  const int scans = static_cast<int>(eval::ReadDataset(tune).scans.size());
  const int asked = options.tune_array_size > 0 ? options.tune_array_size : options.array_size;
  return std::max(1, std::min(asked, scans));
}

int SubmitEvalToSlurm(const std::string& outdir, const std::vector<std::string>& out_dirs,
                      const std::vector<std::string>& eval_args, bool has_thresholds_file, int tune_shards,
                      bool has_threads, const SlurmOptions& options) {
  std::error_code ec;
  const fs::path out = fs::absolute(outdir).lexically_normal();
  const fs::path dir = out / "slurm";
  fs::create_directories(dir / "logs", ec);
  if (ec) throw FileError(dir.string(), "cannot create: " + ec.message());
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec || exe.empty()) throw Error("cannot find the ironkit executable (/proc/self/exe)");
  {
    int status = 0;
    Capture("command -v sbatch", &status);
    if (status != 0) {
      std::fprintf(stderr, "ironkit eval --slurm: sbatch not found on PATH (is this a Slurm login node?)\n");
      return 1;
    }
  }
  const int n = options.array_size;
  const std::string thresholds = (out / "thresholds.json").string();
  const std::string threads = has_threads ? "" : " --threads \"${SLURM_CPUS_PER_TASK:-1}\"";
  const std::string base = Quote(exe) + " eval " + QuoteAll(eval_args);
  if (!has_thresholds_file && tune_shards > 0) {
    WriteScript((dir / "tune.sh").string(),
                "# one array task = one tuning shard (its tuning scans with their threshold sweeps);\n"
                "# --resume: a resubmitted task redoes only its unfinished scans\n"
                "exec " + base + " --tune-only --resume --shard \"${SLURM_ARRAY_TASK_ID}/" +
                    std::to_string(tune_shards) + "\"" + threads);
    WriteScript((dir / "tune-merge.sh").string(), "exec " + Quote(exe) + " eval --tune-merge " + Quote(out.string()));
  } else if (!has_thresholds_file) {
    WriteScript((dir / "tune.sh").string(), "exec " + base + " --tune-only" + threads);
  }
  WriteScript((dir / "shard.sh").string(),
              "# one array task = one shard; --resume: a resubmitted task redoes only its unfinished scans\n"
              "exec " + base + (has_thresholds_file ? "" : " --thresholds " + Quote(thresholds)) +
                  " --resume --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(n) + "\"" + threads);
  WriteScript((dir / "merge.sh").string(), "exec " + Quote(exe) + " eval --merge " + Quote(out.string()));
  WriteScript((dir / "watch.sh").string(), "exec " + Quote(exe) + " eval --slurm-watch " + Quote(out.string()));

  Submission s;
  s.path = (dir / "submission.json").string();
  std::vector<std::string> sbatch_args;
  if (!options.partition.empty()) sbatch_args.push_back("--partition=" + options.partition);
  for (const std::string& a : options.sbatch_args) sbatch_args.push_back(a);
  std::vector<std::string> abs_dirs;
  for (const std::string& d : out_dirs) abs_dirs.push_back(fs::absolute(d).lexically_normal().string());
  s.j = {{"out", out.string()},
         {"slurm_dir", dir.string()},
         {"out_dirs", abs_dirs},
         {"shards", n},
         {"tune_shards", has_thresholds_file ? 0 : tune_shards},
         {"cwd", fs::current_path().string()},
         {"sbatch_args", sbatch_args},
         {"resubmits_left", options.max_resubmits},
         {"thresholds", has_thresholds_file ? "" : thresholds},
         {"jobs", json::array()}};
  std::ofstream(dir / "jobs.txt", std::ios::trunc);
  try {
    std::string after;
    if (!has_thresholds_file && tune_shards > 0) {
      after = SubmitTuning(s, "1-" + std::to_string(tune_shards));
    } else if (!has_thresholds_file) {
      after = Sbatch(s, "tune", {Log(s, "tune-%j.out")}, (dir / "tune.sh").string());
      Record(s, "tune", after, "--tune-only -> " + thresholds);
    }
    SubmitRound(s, "1-" + std::to_string(n), after);
  } catch (const Error& e) {
    SaveSubmission(s);
    std::fprintf(stderr, "ironkit eval --slurm: %s\n", e.what());
    return 1;
  }
  SaveSubmission(s);
  std::printf("submitted; scripts, job ids and logs in %s; the report will be %s/report.html\n",
              dir.string().c_str(), out.string().c_str());
  return 0;
}

int WatchSlurmEval(const std::string& outdir) {
  Submission s = LoadSubmission(outdir);
  const int n = s.j.at("shards").get<int>();
  const std::vector<int> incomplete = IncompleteShards(n, [&](int i) {
    std::vector<std::string> logs;
    for (const json& d : s.j.at("out_dirs")) logs.push_back(eval::ResultsLogPath(d.get<std::string>(), {i, n}));
    return logs;
  });
  const std::string merge = s.j.value("merge_job", "");
  int status = 0;
  const std::string state = merge.empty() ? "" : Capture("squeue -h -j " + merge + " -o '%T %r'", &status);
  const std::string thresholds = s.j.value("thresholds", "");
  std::error_code ec;
  try {
    if (!thresholds.empty() && !fs::exists(thresholds, ec)) {
      if (!merge.empty()) Capture("scancel " + merge, &status);
      // A tuning array: resubmit its incomplete tasks (--resume), the tune merge and every shard.
      const int t = s.j.value("tune_shards", 0);
      const std::vector<int> tune_incomplete = t == 0 ? std::vector<int>{} : IncompleteShards(t, [&](int i) {
        return std::vector<std::string>{eval::TuneShardLogPath(s.j.at("out").get<std::string>(), {i, t})};
      });
      const int left = s.j.value("resubmits_left", 0);
      if (tune_incomplete.empty() || left <= 0) {
        std::fprintf(stderr, "ironkit eval --slurm-watch: %s is missing: the tuning %s failed (see %s/logs); "
                             "nothing resubmitted\n", thresholds.c_str(),
                     t == 0 ? "job" : tune_incomplete.empty() ? "merge job" : "array (no resubmits left)",
                     s.Dir().c_str());
        return 1;
      }
      s.j["resubmits_left"] = left - 1;
      std::printf("tuning shard(s) %s of %d did not complete: resubmitting them with --resume, then the tune "
                  "merge and every shard (%d resubmit(s) left)\n", TaskList(tune_incomplete).c_str(), t, left - 1);
      SubmitRound(s, "1-" + std::to_string(n), SubmitTuning(s, TaskList(tune_incomplete)));
      SaveSubmission(s);
      return 0;
    }
    if (incomplete.empty()) {
      const bool merge_waiting = state.find("PENDING") != std::string::npos ||
                                 state.find("RUNNING") != std::string::npos ||
                                 state.find("CONFIGURING") != std::string::npos;
      if (merge_waiting && state.find("DependencyNeverSatisfied") == std::string::npos) {
        std::printf("every shard is complete; merge job %s will write the report\n", merge.c_str());
        return 0;
      }
      std::error_code e2;
      const fs::path report = fs::path(s.j.at("out").get<std::string>()) / "results.json";
      if (!merge_waiting && fs::exists(report, e2)) {
        std::printf("every shard is complete and merged\n");
        return 0;
      }
      if (!merge.empty()) Capture("scancel " + merge, &status);
      const std::string id = Sbatch(s, "merge", {Log(s, "merge-%j.out")}, (fs::path(s.Dir()) / "merge.sh").string());
      Record(s, "merge", id, "every shard complete; the earlier merge job could not run");
      s.j["merge_job"] = id;
      SaveSubmission(s);
      return 0;
    }
    const std::string tasks = TaskList(incomplete);
    if (!merge.empty()) Capture("scancel " + merge, &status);  // its dependency failed
    const int left = s.j.value("resubmits_left", 0);
    if (left <= 0) {
      SaveSubmission(s);
      std::fprintf(stderr, "ironkit eval --slurm-watch: shard(s) %s of %d did not complete and no resubmits "
                           "are left (see %s/logs); resubmit by hand: sbatch --array=%s %s/shard.sh\n",
                   tasks.c_str(), n, s.Dir().c_str(), tasks.c_str(), s.Dir().c_str());
      return 1;
    }
    s.j["resubmits_left"] = left - 1;
    std::printf("shard(s) %s of %d did not complete: resubmitting them with --resume (%d resubmit(s) left)\n",
                tasks.c_str(), n, left - 1);
    SubmitRound(s, tasks, "");
  } catch (const Error& e) {
    SaveSubmission(s);
    std::fprintf(stderr, "ironkit eval --slurm-watch: %s\n", e.what());
    return 1;
  }
  SaveSubmission(s);
  return 0;
}

}  // namespace ironkit::cli
