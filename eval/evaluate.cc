#include "eval/evaluate.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "core/check.h"
#include "core/threads.h"
#include "core/timer.h"
#include "eval/policy.h"
#include "io/scan_io.h"
#include "perception/normals.h"
#include "perception/pipeline.h"
#include "perception/presets.h"
#include "perception/rsd.h"
#include "perception/wild.h"

namespace ironkit::eval {

void EvalOptions::Check() const {
  IRONKIT_CHECK_OPTION(!descriptors.empty(), "EvalOptions.descriptors", "{}", "non-empty");
  IRONKIT_CHECK_OPTION(jobs >= 1, "EvalOptions.jobs", jobs, ">= 1");
  for (const auto& [name, t] : thresholds)
    IRONKIT_CHECK_OPTION(t.lower < t.upper, "EvalOptions.thresholds[" + name + "].lower",
                         t.lower, "< upper (" + std::to_string(t.upper) + ")");
  labels.Check();
  perception.Check();
  for (const auto& [name, p] : perception_for) p.Check();
}

DescriptorEval ScoreResult(const Scan& scan, const PerceptionResult& result,
                           const std::vector<std::uint8_t>& labels) {
  DescriptorEval d;
  d.status = ToString(result.status);
  d.message = result.message;
  d.scores = ScoreMasks(DetectedInputMask(scan, result), labels);
  d.wrinkleness = result.wrinkleness;
  d.garment_points = result.garment.size();
  bool has_descriptor_stage = false;
  double t = 0.0;
  for (const auto& [stage, s] : result.timings_s) {
    if (stage == "normals" || stage == "descriptor" || stage == "detector_region") {
      t += s;
      has_descriptor_stage = true;
    }
  }
  if (has_descriptor_stage) d.descriptor_time_s = t;
  for (const auto& [stage, s] : result.timings_s)
    if (stage == "total") d.total_time_s = s;
  return d;
}

PerceptionOptions OptionsFor(const std::string& descriptor, const Dataset& dataset,
                             const DatasetScan* entry, const EvalOptions& options) {
  auto base = options.perception_for.find(descriptor);
  PerceptionOptions p = base != options.perception_for.end() ? base->second
                        : descriptor == kPaperRun             ? PaperOptions(options.perception)
                                                              : options.perception;
  p.detector = DetectorOfRun(descriptor);
  const auto& up = entry ? entry->up : dataset.up;
  if (options.use_dataset_up && up) {
    p.plane.up = *up;
    p.plane.estimate_up = false;
    p.plane.up_source = "dataset.json";
  }
  const auto& robot_from_scan = entry ? entry->robot_from_scan : dataset.robot_from_scan;
  if (robot_from_scan) p.robot_from_scan = *robot_from_scan;
  auto it = options.thresholds.find(descriptor);
  if (it != options.thresholds.end()) {
    p.region.lower_threshold = it->second.lower;
    p.region.upper_threshold = it->second.upper;
  }
  return p;
}

namespace {

// The PCL-way pair is timed alone (issue 25): while it runs no other scan's detector runs or
// figures (EvaluateDataset's other jobs wait), and it gets every thread, as with one job. Runs
// share; a waiting timing goes first (no run starts while one waits).
class TimingAlone {
 public:
  void BeginRun() {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [&] { return !timing_ && timings_waiting_ == 0; });
    ++runs_;
  }
  void EndRun() {
    std::lock_guard<std::mutex> lock(mutex_);
    --runs_;
    idle_.notify_all();
  }
  void BeginTiming() {
    std::unique_lock<std::mutex> lock(mutex_);
    ++timings_waiting_;
    idle_.wait(lock, [&] { return !timing_ && runs_ == 0; });
    --timings_waiting_;
    timing_ = true;
  }
  void EndTiming() {
    std::lock_guard<std::mutex> lock(mutex_);
    timing_ = false;
    idle_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable idle_;
  int runs_ = 0, timings_waiting_ = 0;
  bool timing_ = false;
};

TimingAlone& Alone() {
  static TimingAlone alone;
  return alone;
}

// A detector run (timing = false) or a PCL-way timing (true), for the scope's life.
class AloneScope {
 public:
  explicit AloneScope(bool timing) : timing_(timing) { timing ? Alone().BeginTiming() : Alone().BeginRun(); }
  ~AloneScope() { timing_ ? Alone().EndTiming() : Alone().EndRun(); }
  AloneScope(const AloneScope&) = delete;
  AloneScope& operator=(const AloneScope&) = delete;

 private:
  bool timing_;
};

// The PCL-way pair on the garment of a run (PclWayTimes): PCL's normals once, then both
// descriptors on them, with the options of the runs (normals and WiLD of `wild`, RSD of `rsd`).
PclWayTimes TimePclWay(const std::vector<Vec3f>& garment_board, const PerceptionOptions& wild,
                       const PerceptionOptions& rsd, int threads) {
  PclWayTimes t;
  t.garment_points = garment_board.size();
  NormalOptions no = wild.normals;
  no.threads = threads;
  Timer timer;
  const NormalsResult normals = EstimateNormalsPcl(garment_board, no);
  t.normals_s = timer.Seconds();
  WildOptions wo = wild.wild;
  wo.threads = threads;
  timer.Reset();
  (void)ComputeWildPcl(garment_board, normals.normals, wo);
  t.wild_s = timer.Seconds();
  RsdOptions ro = rsd.rsd;
  ro.threads = threads;
  timer.Reset();
  (void)ComputeRsdPcl(garment_board, normals.normals, ro);  // pcl::RSDEstimation (perception/rsd.h)
  t.rsd_s = timer.Seconds();
  return t;
}

}  // namespace

ScanEval EvaluateScan(const Dataset& dataset, const DatasetScan& entry, const EvalOptions& options,
                      int threads_per_run) {
  ScanEval out;
  out.entry = entry;
  Scan scan;
  try {
    scan = ReadScan(entry.path, entry.frame);
  } catch (const std::exception& e) {
    out.status = "unreadable";
    out.message = e.what();
    if (out.message.find(entry.path) == std::string::npos) out.message = entry.path + ": " + out.message;
    return out;
  }
  out.points = scan.input_vertex_count;
  LabelOptions label_options = options.labels;
  if (options.use_dataset_label_field && dataset.label_field) label_options.field = *dataset.label_field;
  const Labels labels = LoadLabels(scan, entry, label_options);
  out.label_source = labels.source;
  out.label_provenance = labels.provenance;
  if (labels.status != LabelStatus::kOk) {
    out.status = ToString(labels.status);
    out.message = labels.message;
    for (const std::string& d : options.descriptors) out.descriptors[d].status = out.status;
    return out;
  }
  out.evaluated = true;
  out.labelled_points = labels.count();
  std::optional<std::vector<std::uint8_t>> garment_truth;
  if (const std::vector<double>* g = scan.property("garment")) {
    if (g->size() == scan.input_vertex_count) {
      garment_truth.emplace(g->size());
      for (std::size_t i = 0; i < g->size(); ++i) (*garment_truth)[i] = (*g)[i] != 0.0;
    }
  }
  int no_scene = 0;  // descriptors whose run found no plane / no garment
  std::string no_scene_status, no_scene_message;
  const bool time_pcl_way = options.pcl_way_times && options.sweep_grid.empty() &&
                            std::count(options.descriptors.begin(), options.descriptors.end(), "rsd") &&
                            std::count(options.descriptors.begin(), options.descriptors.end(), "wild") &&
                            (!options.pcl_way_only || options.pcl_way_only->count(entry.name));
  std::vector<Vec3f> timed_garment;  // the "wild" run's garment, for the PCL-way pair
  // The detectors' runs share the scene (plane, garment) and normals where their options agree:
  // the same results, each run's timings still those of every stage it uses.
  PerceptionMemo memo;
  for (std::size_t k = 0; k < options.descriptors.size(); ++k) {
    const std::string& name = options.descriptors[k];
    PerceptionOptions p = OptionsFor(name, dataset, &entry, options);
    p.threads = threads_per_run;
    DescriptorEval d;
    d.thresholds = {p.region.lower_threshold, p.region.upper_threshold};
    const AloneScope run_share(false);
    try {
      Timer timer;
      const PerceptionResult result = RunPerception(scan, p, &memo);
      const double wall = timer.Seconds();
      d = ScoreResult(scan, result, labels.per_vertex);
      d.regions = ScoreResultRegions(scan, result, labels.per_vertex, labels.region_ids,
                                     label_options.png_min_height, label_options.png_max_height);
      d.thresholds = {p.region.lower_threshold, p.region.upper_threshold};
      if (!d.total_time_s) d.total_time_s = wall;
      if (!options.sweep_grid.empty()) {
        d.sweep = SweepScan(scan, result, labels.per_vertex, options.sweep_grid, p.region);
        const Scores own = SweepScan(scan, result, labels.per_vertex, {d.thresholds}, p.region)[0];
        d.sweep_reproduces_run =
            own.detected == d.scores.detected && own.intersection == d.scores.intersection;
      }
      if (time_pcl_way && name == "wild") timed_garment = result.garment_board;
      if (k == 0) {
        out.garment_points = result.garment.size();
        if (garment_truth)
          out.segmentation_jsi = ScoreMasks(GarmentInputMask(scan, result), *garment_truth).jsi;
      }
      if (result.status == PerceptionStatus::kNoPlane ||
          result.status == PerceptionStatus::kNoGarment) {
        // The scan's status and message are the first detector's (the default one), named:
        // the last one's was shown before, and the paper preset's segmentation says other things.
        if (no_scene++ == 0) {
          no_scene_status = d.status;
          no_scene_message = name + ": " + result.message;
        }
      }
      if (options.figures) {
        static std::mutex figure_mutex;
        std::lock_guard<std::mutex> lock(figure_mutex);
        for (std::string& f : options.figures(entry, scan, name, result, labels))
          out.figures.push_back(std::move(f));
      }
    } catch (const std::exception& e) {
      d.status = "error";
      d.message = e.what();
      // Not scored (MissingScores names it, the means leave it out and are marked partial);
      // its scores are those of "nothing detected" for the per-scan tables.
      d.scores = ScoreMasks(std::vector<std::uint8_t>(labels.per_vertex.size(), 0),
                            labels.per_vertex);
      if (!options.sweep_grid.empty()) d.sweep.assign(options.sweep_grid.size(), d.scores);
    }
    out.descriptors[name] = std::move(d);
  }
  if (no_scene == static_cast<int>(options.descriptors.size())) {
    out.status = no_scene_status;
    out.message = no_scene_message;
  }
  if (time_pcl_way && timed_garment.size() >= 3) {
    const AloneScope alone(true);
    try {
      out.pcl_way = TimePclWay(timed_garment, OptionsFor("wild", dataset, &entry, options),
                               OptionsFor("rsd", dataset, &entry, options), DefaultThreads());
    } catch (const std::exception& e) {
      out.message += (out.message.empty() ? "" : "; ") + std::string("PCL-way timing failed: ") + e.what();
    }
  }
  return out;
}

namespace {

// A scan whose evaluation threw something EvaluateScan does not turn into a status itself
// (out of memory, a reader's std::exception): the scan's status, never the run's end.
ScanEval FailedScan(const DatasetScan& entry, const EvalOptions& options, const std::string& what) {
  ScanEval s;
  s.entry = entry;
  s.status = "error";
  s.message = entry.path + ": " + what;
  for (const std::string& d : options.descriptors) {
    s.descriptors[d].status = "error";
    s.descriptors[d].message = what;
  }
  return s;
}

}  // namespace

DatasetEval EvaluateDataset(const Dataset& dataset, const EvalOptions& options) {
  options.Check();
  DatasetEval out;
  out.dataset = dataset;
  out.descriptors = options.descriptors;
  const std::size_t n = dataset.scans.size();
  std::vector<ScanEval> scans(n);
  std::vector<char> finished(n, 0);
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(n)));
  const int threads_per_run = std::max(1, DefaultThreads() / jobs);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::size_t done = 0;
  std::mutex done_mutex;
  std::exception_ptr callback_error;
  auto worker = [&] {
    while (!stop) {
      if (options.should_stop && options.should_stop()) {
        stop = true;
        break;
      }
      const std::size_t i = next++;
      if (i >= n) break;
      try {
        scans[i] = EvaluateScan(dataset, dataset.scans[i], options, threads_per_run);
      } catch (const std::exception& e) {
        scans[i] = FailedScan(dataset.scans[i], options, e.what());
      } catch (...) {
        scans[i] = FailedScan(dataset.scans[i], options, "unknown error");
      }
      std::lock_guard<std::mutex> lock(done_mutex);
      finished[i] = 1;
      ++done;
      if (!options.on_scan_done || callback_error) continue;
      try {
        options.on_scan_done(done, n, scans[i]);
      } catch (...) {
        callback_error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (callback_error) std::rethrow_exception(callback_error);
  out.interrupted = done < n;
  for (std::size_t i = 0; i < n; ++i)
    if (finished[i]) out.scans.push_back(std::move(scans[i]));
  out.summary = Summarize(out.scans, options.descriptors);
  return out;
}

GarmentSummary SummarizeGarment(const std::vector<ScanEval>& scans) {
  GarmentSummary g;
  double sum = 0;
  for (const ScanEval& s : scans) {
    ++g.evaluated;
    if (!s.segmentation_jsi) continue;
    sum += *s.segmentation_jsi;
    ++g.scans;
  }
  if (g.scans > 0) g.mean_iou = sum / g.scans;
  return g;
}

std::map<std::string, DescriptorSummary> Summarize(const std::vector<ScanEval>& scans,
                                                   const std::vector<std::string>& descriptors) {
  std::map<std::string, DescriptorSummary> summary;
  for (const std::string& name : descriptors) {
    DescriptorSummary s;
    double jsi = 0, precision = 0, recall = 0, f1 = 0, dt = 0, tt = 0;
    int n_precision = 0, n_recall = 0, n_f1 = 0, n_dt = 0, n_tt = 0;
    s.expected_scans = static_cast<int>(scans.size());
    for (const ScanEval& scan : scans) {
      if (!scan.evaluated) continue;
      auto it = scan.descriptors.find(name);
      if (it == scan.descriptors.end()) continue;
      const DescriptorEval& d = it->second;
      ++s.scans;
      if (d.status == "error") continue;  // not scored: MissingScores names it
      if (d.scores.jsi) {
        jsi += *d.scores.jsi;
        ++s.scored_scans;
      }
      if (d.scores.precision) precision += *d.scores.precision, ++n_precision;
      if (d.scores.recall) recall += *d.scores.recall, ++n_recall;
      if (d.scores.f1) f1 += *d.scores.f1, ++n_f1;
      if (d.descriptor_time_s) dt += *d.descriptor_time_s, ++n_dt;
      if (d.total_time_s) tt += *d.total_time_s, ++n_tt;
    }
    if (s.scored_scans) s.mean_jsi = jsi / s.scored_scans;
    if (n_precision) s.mean_precision = precision / n_precision;
    if (n_recall) s.mean_recall = recall / n_recall;
    if (n_f1) s.mean_f1 = f1 / n_f1;
    if (n_dt) s.mean_descriptor_time_s = dt / n_dt;
    if (n_tt) s.mean_total_time_s = tt / n_tt;
    s.precision_scans = n_precision;
    s.recall_scans = n_recall;
    s.f1_scans = n_f1;
    s.time_scans = n_dt;
    s.total_time_scans = n_tt;
    s.regions = SummarizeRegions(scans, name);
    summary[name] = s;
  }
  return summary;
}

std::vector<std::string> MissingScores(const DatasetEval& eval) {
  std::vector<std::string> out;
  for (const ScanEval& s : eval.scans) {
    for (const std::string& d : eval.descriptors) {
      auto it = s.descriptors.find(d);
      if (!s.evaluated) {
        out.push_back(s.entry.name + ": " + d + ": not scored: scan " + s.status +
                      (s.message.empty() ? "" : ": " + s.message));
      } else if (it == s.descriptors.end()) {
        out.push_back(s.entry.name + ": " + d + ": not scored: not run");
      } else if (it->second.status == "error") {
        out.push_back(s.entry.name + ": " + d + ": not scored: the run failed: " + it->second.message);
      }
    }
  }
  return out;
}

std::set<std::string> FirstScanNames(const Dataset& dataset, int n) {
  std::set<std::string> names;
  for (const DatasetScan& e : dataset.scans)
    if (n < 0 || static_cast<int>(names.size()) < n) names.insert(e.name);
  return names;
}

PclWaySummary SummarizePclWay(const std::vector<ScanEval>& scans) {
  PclWaySummary out;
  out.of_scans = static_cast<int>(scans.size());
  double w = 0, r = 0;
  for (const ScanEval& s : scans) {
    if (!s.pcl_way) continue;
    w += s.pcl_way->normals_s + s.pcl_way->wild_s;
    r += s.pcl_way->normals_s + s.pcl_way->rsd_s;
    ++out.scans;
    out.scan_names.push_back(s.entry.name);
  }
  if (out.scans) out.mean_wild_s = w / out.scans, out.mean_rsd_s = r / out.scans;
  return out;
}

std::optional<double> SummaryValue(const std::map<std::string, DescriptorSummary>& summary,
                                   const std::string& descriptor, const std::string& field) {
  auto it = summary.find(descriptor);
  if (it == summary.end()) return std::nullopt;
  const DescriptorSummary& s = it->second;
  if (field == "mean_jsi") return s.mean_jsi;
  if (field == "mean_precision") return s.mean_precision;
  if (field == "mean_recall") return s.mean_recall;
  if (field == "mean_f1") return s.mean_f1;
  if (field == "mean_descriptor_time_s") return s.mean_descriptor_time_s;
  if (field == "mean_total_time_s") return s.mean_total_time_s;
  if (field == "scans") return s.scans;
  if (field == "scored_scans") return s.scored_scans;
  if (field == "expected_scans") return s.expected_scans;
  if (field == "precision_scans") return s.precision_scans;
  if (field == "recall_scans") return s.recall_scans;
  if (field == "f1_scans") return s.f1_scans;
  if (field == "mean_region_recall") return s.regions.mean_region_recall;
  if (field == "mean_false_area_cm2") return s.regions.mean_false_area_cm2;
  if (field == "mean_false_area_flat_cm2") return s.regions.mean_false_area_flat_cm2;
  return std::nullopt;
}

RegionSummary SummarizeRegions(const std::vector<ScanEval>& scans, const std::string& descriptor) {
  RegionSummary r;
  double recall = 0, false_area = 0, false_flat = 0;
  for (const ScanEval& scan : scans) {
    if (!scan.evaluated) continue;
    auto it = scan.descriptors.find(descriptor);
    if (it == scan.descriptors.end() || !it->second.regions.scored) continue;
    const RegionScores& g = it->second.regions;
    ++r.scans;
    false_area += g.false_area_cm2;
    r.regions += g.regions;
    r.found += g.found;
    if (g.region_recall) {
      recall += *g.region_recall;
      ++r.region_scans;
    } else {
      false_flat += g.false_area_cm2;
      ++r.flat_scans;
    }
  }
  if (r.scans) r.mean_false_area_cm2 = false_area / r.scans;
  if (r.region_scans) r.mean_region_recall = recall / r.region_scans;
  if (r.flat_scans) r.mean_false_area_flat_cm2 = false_flat / r.flat_scans;
  return r;
}

}  // namespace ironkit::eval
