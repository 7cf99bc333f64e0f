// Evaluation of detectors on a labelled dataset: one perception run per scan and descriptor,
// scored against the labels over the input vertices (eval/metrics.h). Scans run in parallel
// (`jobs` in flight, each scan read, run and dropped by one worker), so memory is bounded by
// the scans in flight; only scores are kept.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/scan.h"
#include "eval/dataset.h"
#include "eval/metrics.h"
#include "eval/sweep.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit::eval {

struct DescriptorEval {
  // "ok", "no_plane", "no_garment", "no_wrinkles" (the perception's status), "error"
  // (the perception threw), or the scan's label status when it was not run.
  std::string status = "not_run";
  std::string message;
  Scores scores;
  double wrinkleness = 0.0;
  // The detector's own work (paper's "time"): the "normals" (when it uses them),
  // "descriptor" and "detector_region" (its own region stage, when it has one) stages.
  std::optional<double> descriptor_time_s;
  std::optional<double> total_time_s;       // whole RunPerception
  ThresholdPair thresholds;                 // the region thresholds this run used
  std::size_t garment_points = 0;
  RegionScores regions;       // per labelled region and false area (eval/metrics.h)
  std::vector<Scores> sweep;  // per EvalOptions::sweep_grid pair, when a sweep was asked for
  // With a sweep: whether re-thresholding the result's normalised image at this run's own
  // thresholds reproduces its region (false for detectors whose own region stage is not a
  // band on the image they show: their sweep means nothing and they are not tuned).
  bool sweep_reproduces_run = true;
};

// Speed like for like (issue 23 item 2): the paper compares WiLD and RSD on the same machinery.
// Per scan, on the garment the evaluation segmented: PCL's normals once (pcl::NormalEstimationOMP,
// the authors' way), then the PCL-way WiLD (perception/wild.h ComputeWildPcl) and PCL's RSD
// (pcl::RSDEstimation) on those same normals, each timed. Both sides include the normals time.
// Timed alone: no other scan's run or figure goes on meanwhile (with jobs > 1 they wait), and
// with every thread (DefaultThreads()), as one job in flight would have.
struct PclWayTimes {
  double normals_s = 0.0;
  double wild_s = 0.0;  // ComputeWildPcl alone
  double rsd_s = 0.0;   // pcl::RSDEstimation alone
  std::size_t garment_points = 0;
};

struct ScanEval {
  DatasetScan entry;
  // "ok"; "unreadable" (the reader failed); a LabelStatus ("no_labels",
  // "labels_wrong_length", "labels_unreadable"); or "no_plane"/"no_garment" when every
  // descriptor's perception reported it.
  std::string status = "ok";
  std::string message;
  std::size_t points = 0;           // input vertices
  std::size_t garment_points = 0;   // of the first descriptor run (segmentation is shared)
  std::size_t labelled_points = 0;  // |B|
  std::string label_source;
  std::string label_provenance;  // how the labels were made (Labels::provenance), "" = unknown
  // JSI of the segmented garment against the `garment` vertex property, when present.
  std::optional<double> segmentation_jsi;
  std::map<std::string, DescriptorEval> descriptors;
  std::vector<std::string> figures;  // files from EvalOptions::figures
  std::optional<PclWayTimes> pcl_way;  // EvalOptions::pcl_way_times, when wild and rsd both ran
  bool evaluated = false;  // read and labelled, so the descriptors were run and scored
};

// Means over the evaluated scans, each with the count of scans behind it (printed beside
// every mean in every report). JSI and F1 are defined whenever A u B is non-empty, so a
// labelled scan with nothing detected counts with 0. Precision is undefined without a
// detection (|A| = 0): its mean is over the scans with a detection (precision_scans), which
// can be fewer; recall over the scans with labels.
// Region scores over the evaluated scans (eval/metrics.h RegionScores), each mean with its n.
struct RegionSummary {
  int scans = 0;          // scans with region scores: the false area's n
  int region_scans = 0;   // of those, with >= 1 labelled region: the region recall's n
  int flat_scans = 0;     // of those, with no labelled region (labelled flat)
  int regions = 0, found = 0;  // totals over the scans
  std::optional<double> mean_region_recall;        // over region_scans
  std::optional<double> mean_false_area_cm2;       // over scans
  std::optional<double> mean_false_area_flat_cm2;  // over flat_scans: on a flat scan all detection is false
};
RegionSummary SummarizeRegions(const std::vector<ScanEval>& scans, const std::string& descriptor);

// Scored = the scan was read and labelled and the detector's run did not fail ("error"); a
// no-plane / no-garment / no-wrinkle result is scored (nothing detected). An evaluation is
// complete when every scan is scored by every detector (issue 23 item 3); otherwise its means
// are partial: over scored_scans of expected_scans (MissingScores names the others).
struct DescriptorSummary {
  RegionSummary regions;  // region recall and false area (SummarizeRegions)
  std::optional<double> mean_jsi, mean_precision, mean_recall, mean_f1;
  std::optional<double> mean_descriptor_time_s, mean_total_time_s;
  int scans = 0;         // scans with labels on which the descriptor was run
  int scored_scans = 0;  // of those, scored (every scored scan has a JSI): the JSI mean's count
  int expected_scans = 0;  // N: every scan of the run
  bool partial() const { return scored_scans < expected_scans; }
  int precision_scans = 0;  // the count behind mean_precision (scans with |A| > 0)
  int recall_scans = 0;     // behind mean_recall (|B| > 0)
  int f1_scans = 0;         // behind mean_f1 (A u B non-empty; equals scored_scans)
  int time_scans = 0;       // behind mean_descriptor_time_s
  int total_time_scans = 0;  // behind mean_total_time_s
};

// Garment IoU (the segmentation against the dataset's garment ground truth, a vertex property
// `garment` or `part`: datasets/README.md): its mean over the scans that have the truth, with
// that count, beside the evaluated scans. No mean when no scan has garment truth.
struct GarmentSummary {
  std::optional<double> mean_iou;
  int scans = 0;      // scans with garment ground truth: the mean's n
  int evaluated = 0;  // all scans of the run
};
GarmentSummary SummarizeGarment(const std::vector<ScanEval>& scans);

struct DatasetEval {
  Dataset dataset;
  std::vector<std::string> descriptors;
  std::vector<ScanEval> scans;  // dataset order (only the finished ones when interrupted)
  bool interrupted = false;     // EvalOptions::should_stop stopped the run before every scan ran
  std::map<std::string, DescriptorSummary> summary;
};

struct EvalOptions {
  std::vector<std::string> descriptors{"wild", "rsd"};
  PerceptionOptions perception;  // base options; detector set per descriptor
  // Per-descriptor base options (e.g. DefaultOptionsFor(d) + --config); falls back to
  // `perception` for descriptors not listed.
  std::map<std::string, PerceptionOptions> perception_for;
  // Per-descriptor region thresholds (e.g. tuned on the tuning split); others keep
  // perception.region's.
  std::map<std::string, ThresholdPair> thresholds;
  LabelOptions labels;
  // Apply dataset.json's up axis (false when the user gave one); its robot transform is
  // applied whenever present. Same for its label_field (false when the user gave one).
  bool use_dataset_up = true;
  bool use_dataset_label_field = true;
  int jobs = 1;  // scans in flight; each run gets max(1, cores / jobs) threads
  std::vector<ThresholdPair> sweep_grid;  // non-empty: score every pair per scan (tuning)
  // Time the PCL-way pair (PclWayTimes) on each scan when a WiLD run and "rsd" both run and
  // no sweep was asked for (tuning needs no times).
  bool pcl_way_times = true;
  // ... and then only on the scans named here (none = every scan). The PCL way is most of an
  // evaluation's time (paper10: 5-15 s a scan against ~2 s for all seven detectors; issue 25),
  // so `ironkit eval` times it on the first scans of the dataset (--pcl-way-scans,
  // FirstScanNames). Only the PCL-way times depend on it, never a score.
  std::optional<std::set<std::string>> pcl_way_only;
  // Called after each scan (from the worker that finished it; calls are serialised). When it
  // throws, no further scan starts and EvaluateDataset rethrows once the scans in flight end.
  std::function<void(std::size_t done, std::size_t total, const ScanEval&)> on_scan_done;
  // Called per scan and descriptor while the scan is in memory; returns figure files to
  // list in the report (serialised calls; the render module provides figure functions).
  std::function<std::vector<std::string>(const DatasetScan&, const Scan&, const std::string&,
                                         const PerceptionResult&, const Labels&)>
      figures;
  // Polled before each scan starts: when it returns true no further scan starts, the scans in
  // flight finish, and the result holds the finished scans (DatasetEval::interrupted).
  std::function<bool()> should_stop;
  void Check() const;
};

// Scores one perception result against per-input-vertex labels (used by EvaluateDataset,
// exposed for tests).
DescriptorEval ScoreResult(const Scan& scan, const PerceptionResult& result,
                           const std::vector<std::uint8_t>& labels);

// The perception options one descriptor's run uses (entry: the scan's own dataset.json
// overrides, or nullptr).
PerceptionOptions OptionsFor(const std::string& descriptor, const Dataset& dataset,
                             const DatasetScan* entry, const EvalOptions& options);

// Evaluates one scan with every descriptor (reads it, labels it, runs, scores). Never
// throws for a bad scan file or labels: those become statuses ("unreadable", a label status,
// or "error" with the message for anything else that failed).
ScanEval EvaluateScan(const Dataset& dataset, const DatasetScan& entry, const EvalOptions& options,
                      int threads_per_run);

// The names of the first n scans of the dataset in its order (n < 0: every scan), for
// EvalOptions::pcl_way_only: the same scans whichever shard or resumed run evaluates them.
std::set<std::string> FirstScanNames(const Dataset& dataset, int n);

// @throws Error on invalid options only.
DatasetEval EvaluateDataset(const Dataset& dataset, const EvalOptions& options);

std::map<std::string, DescriptorSummary> Summarize(const std::vector<ScanEval>& scans,
                                                   const std::vector<std::string>& descriptors);

// Every (scan, detector) of the run that was not scored, with why: "paper10_04: rsd: labels
// unreadable: ..." (the scan's status and message, or the run's error). Empty = complete.
std::vector<std::string> MissingScores(const DatasetEval& eval);

// Means of the PCL-way times over the scans that have them (n with them).
struct PclWaySummary {
  std::optional<double> mean_wild_s, mean_rsd_s;  // normals + descriptor on each side
  int scans = 0;
  int of_scans = 0;                     // the scans of the run
  std::vector<std::string> scan_names;  // the scans with PCL-way times, in run order
};
PclWaySummary SummarizePclWay(const std::vector<ScanEval>& scans);

// Looks up "DESC.FIELD" in a summary (for gates); none when missing or null.
std::optional<double> SummaryValue(const std::map<std::string, DescriptorSummary>& summary,
                                   const std::string& descriptor, const std::string& field);

}  // namespace ironkit::eval
