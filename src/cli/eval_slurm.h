// `ironkit eval ... --slurm`: the evaluation as Slurm jobs. One tuning job (`--tune-only`,
// writes OUT/thresholds.json), a job array of shards (`--shard I/N --resume --thresholds
// OUT/thresholds.json`) after it, a merge job (`--merge OUT`) after the array (afterok), and a
// watch job after the array (afterany) that resubmits the shards whose results log is not
// complete (each redoes only its unfinished scans) with a new merge and watch job, at most
// --max-resubmits times. Job scripts, ids and logs live in OUT/slurm/.
#pragma once

#include <string>
#include <vector>

namespace ironkit::cli {

struct SlurmOptions {
  int array_size = 4;     // shards = array tasks
  std::string partition;  // "" = the cluster's default
  std::vector<std::string> sbatch_args;  // passed to every sbatch, e.g. --time=30
  int max_resubmits = 2;  // rounds of resubmitting failed shards
};

// eval_args: the eval command line (without "eval" and the Slurm options); out_dirs: the
// output folder of each dataset (one: outdir). Prints the job ids. Returns the exit code.
int SubmitEvalToSlurm(const std::string& outdir, const std::vector<std::string>& out_dirs,
                      const std::vector<std::string>& eval_args, bool has_thresholds_file,
                      bool has_threads, const SlurmOptions& options);

// `ironkit eval --slurm-watch OUT` (the watch job): resubmits incomplete shards, or a merge
// job when every shard is complete but the merge job was cancelled. Returns the exit code.
int WatchSlurmEval(const std::string& outdir);

}  // namespace ironkit::cli
