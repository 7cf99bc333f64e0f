// `ironkit eval ... --slurm`: the evaluation as Slurm jobs. A tuning array (`--tune-only
// --resume --shard I/T`, each task writes OUT/tune-shards/shard-II-of-TT.jsonl) and a
// tune-merge job after it (afterok; `--tune-merge OUT` writes OUT/thresholds.json); without a
// tuning split one `--tune-only` job instead. Then a job array of shards (`--shard I/N --resume
// --thresholds OUT/thresholds.json`) after the tuning, a merge job (`--merge OUT`) after the
// array (afterok), and a watch job after the array (afterany) that resubmits the shards (or
// the tuning shards, when the thresholds are missing) whose results log is not complete (each
// redoes only its unfinished scans) with the jobs after them, at most --max-resubmits times.
// Job scripts, ids and logs live in OUT/slurm/.
#pragma once

#include <string>
#include <vector>

namespace ironkit::cli {

struct SlurmOptions {
  int array_size = 4;     // shards = array tasks
  int tune_array_size = 0;  // tuning shards; 0 = array_size (the caller caps it by the tuning scans)
  std::string partition;  // "" = the cluster's default
  std::vector<std::string> sbatch_args;  // passed to every sbatch, e.g. --time=30
  int max_resubmits = 2;  // rounds of resubmitting failed shards
};

// The eval command line without "eval" and the Slurm options (for the job scripts).
std::vector<std::string> ArgsWithoutSlurm(int argc, char** argv);

// Tasks of the tuning array: --tune-array-size (0: --array-size), at most one per scan of the
// tuning split `tune` (a shard without scans would be a wasted job); 0 without a split.
int TuningShardCount(const std::string& tune, const SlurmOptions& options);

// eval_args: the eval command line (without "eval" and the Slurm options); out_dirs: the
// output folder of each dataset (one: outdir); tune_shards: tasks of the tuning array (0: one
// --tune-only job, e.g. without a tuning split; unused with a thresholds file). Prints the job
// ids. Returns the exit code.
int SubmitEvalToSlurm(const std::string& outdir, const std::vector<std::string>& out_dirs,
                      const std::vector<std::string>& eval_args, bool has_thresholds_file,
                      int tune_shards, bool has_threads, const SlurmOptions& options);

// `ironkit eval --slurm-watch OUT` (the watch job): resubmits incomplete shards, or a merge
// job when every shard is complete but the merge job was cancelled. Returns the exit code.
int WatchSlurmEval(const std::string& outdir);

}  // namespace ironkit::cli
