#include "eval/report.h"

#include <sys/utsname.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/check.h"
#include "eval/paper_claims.h"
#include "eval/policy.h"
#include "eval/results_log.h"
#include "perception/detectors.h"
#include "perception/options_json.h"

namespace ironkit::eval {
namespace fs = std::filesystem;
using nlohmann::json;

const PaperNumbers* PaperNumbersFor(const std::string& descriptor) {
  // Table I of the paper (paper_claims.h, the one place its numbers live).
  static const PaperNumbers kWild{kPaperTable1.wild_jsi, kPaperTable1.wild_time_s};
  static const PaperNumbers kRsd{kPaperTable1.rsd_jsi, kPaperTable1.rsd_time_s};
  if (descriptor == "wild" || descriptor == kWildTunedRun || descriptor == kPaperRun) return &kWild;
  if (descriptor == "rsd") return &kRsd;
  return nullptr;
}

MachineInfo DetectMachine() {
  MachineInfo m;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) {
        m.cpu_model = line.substr(colon + 1);
        m.cpu_model.erase(0, m.cpu_model.find_first_not_of(" \t"));
      }
      break;
    }
  }
  if (m.cpu_model.empty()) m.cpu_model = "unknown CPU";
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release;
  return m;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "cannot open for writing");
  out << text;
  if (!out) throw FileError(path, "write failed");
}

namespace {

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
std::string Pct(const std::optional<double>& v) { return v ? Fmt("%.2f", 100.0 * *v) : "n/a"; }
std::string Num(const std::optional<double>& v, const char* f = "%.3f") {
  return v ? Fmt(f, *v) : "n/a";
}
json OrNull(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
std::string CsvNum(const std::optional<double>& v) { return v ? Fmt("%.6g", *v) : ""; }
std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
// A mean with the count of scans behind it: "57.45 (n=10)".
std::string WithCount(const std::string& mean, int n) {
  return mean + " (n=" + std::to_string(n) + ")";
}
// A mean of a detector's summary: "57.45 (n=10)", or "63.73 (n=9 of 10, PARTIAL)" when a scan
// of the run was not scored (issue 23 item 3: a partial mean never looks like a whole one).
std::string MeanCell(const std::string& mean, int n, const DescriptorSummary& s) {
  if (!s.partial()) return WithCount(mean, n);
  return mean + " (n=" + std::to_string(n) + " of " + std::to_string(s.expected_scans) + ", PARTIAL)";
}
std::string DisplayName(const std::string& d) { return RunDisplayName(d); }

// --- a small document model rendered both as Markdown and as HTML ---
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
struct Block {
  enum class Kind { kHeading, kText, kTable, kCode, kFigures };
  explicit Block(Kind k) : kind(k) {}
  Kind kind;
  int level = 2;
  std::string text;
  Table table;
  std::vector<std::pair<std::string, std::string>> figures;  // caption, path
};

Block Heading(int level, std::string text) {
  Block b(Block::Kind::kHeading);
  b.level = level;
  b.text = std::move(text);
  return b;
}
Block Text(std::string text) {
  Block b(Block::Kind::kText);
  b.text = std::move(text);
  return b;
}
Block Code(std::string text) {
  Block b(Block::Kind::kCode);
  b.text = std::move(text);
  return b;
}
Block TableBlock(Table t) {
  Block b(Block::Kind::kTable);
  b.table = std::move(t);
  return b;
}

// The scalar entries of a scan's dataset.json metadata ("garment=tshirt wrinkles=2 ..."):
// matrices and lists stay in dataset.json.
std::string MetadataSummary(const std::string& metadata_json) {
  const json j = json::parse(metadata_json, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return "";
  std::string out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "file" || it.value().is_structured() || it.value().is_null()) continue;
    const std::string v = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    out += (out.empty() ? "" : " ") + it.key() + "=" + v;
  }
  return out;
}

// Where the dataset's labels come from, as its dataset.json states it: "labels" (e.g.
// "synthetic, rule: ..." or "hand labels by ..."), else the older synthetic "label_rule".
std::string LabelsLine(const std::string& manifest_json) {
  const json j = json::parse(manifest_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_object() && j.contains("labels") && j["labels"].is_string()) return "Labels: " + j["labels"].get<std::string>() + ".";
  if (j.is_object() && j.contains("label_rule") && j["label_rule"].is_string())
    return "Labels: synthetic, rule: " + j["label_rule"].get<std::string>() + ".";
  return "Labels: not stated (the dataset has no dataset.json \"labels\" entry).";
}

std::vector<std::string> ClaimStatements(const DatasetEval& eval) {
  std::vector<std::string> out;
  for (const ClaimVerdict& v : CheckPaperClaims(eval.summary, SummarizePclWay(eval.scans)))
    out.push_back(v.text);
  if (out.empty())
    out.push_back("The paper's claims (WiLD vs RSD) were not tested: run both (--descriptors wild,rsd).");
  return out;
}

// The rule text of a run from the options it used (issue 23 item 7).
std::string RuleOf(const std::string& run, const ReportInputs& in) {
  if (!IsKnownRun(run)) return "";
  const DetectorInfo* info = FindDetector(DetectorOfRun(run));
  if (!info) return "";
  PerceptionOptions p = DefaultOptionsFor(info->name);
  if (in.options.contains(run)) {
    try {
      p = FromJson(in.options.at(run), p);
    } catch (const std::exception&) {
      return DescribeDetector(*info, p) + " (defaults: the run's options could not be read)";
    }
  }
  return DescribeDetector(*info, p);
}

// Which partial means the run has, one line ("" when complete).
std::string PartialNote(const DatasetEval& eval) {
  std::string out;
  for (const std::string& d : eval.descriptors) {
    const DescriptorSummary& s = eval.summary.at(d);
    if (s.partial())
      out += (out.empty() ? "" : ", ") + DisplayName(d) + " " + std::to_string(s.scored_scans) + " of " +
             std::to_string(s.expected_scans);
  }
  if (out.empty()) return "";
  return "PARTIAL EVALUATION (--allow-missing): not every scan was scored by every detector (" + out +
         " scans scored); every mean below is over its n only, no claim verdict is given and every "
         "gate fails. The scans not scored and why are listed under the per-scan results.";
}

// Region recall and false area (issue 22: metrics that suit hand labels) and the labels'
// provenance: one table per scan and descriptor, the means with their n.
void AppendRegionSection(const DatasetEval& eval, std::vector<Block>& doc) {
  doc.push_back(Heading(2, "Region recall and false area"));
  doc.push_back(Text(
      "Per labelled region (a traced crease's id, else a connected region of the labels on the top-view "
      "grid): found when >= 50 % of its pixels have a detection within 1 cm. False area = detected area "
      "farther than 2 cm from every label (on a scan labelled without wrinkles, all detected area). "
      "Recall's mean is over the scans with >= 1 region, the false area's over all scored scans; n beside each."));
  Table rs;
  rs.header = {"Descriptor", "Regions found", "Mean region recall (%)", "Mean false area (cm²)",
               "Mean false area, scans without labels (cm²)"};
  for (const std::string& d : eval.descriptors) {
    const RegionSummary& r = eval.summary.at(d).regions;
    rs.rows.push_back({DisplayName(d), std::to_string(r.found) + " / " + std::to_string(r.regions),
                       WithCount(Pct(r.mean_region_recall), r.region_scans),
                       WithCount(Num(r.mean_false_area_cm2, "%.1f"), r.scans),
                       WithCount(Num(r.mean_false_area_flat_cm2, "%.1f"), r.flat_scans)});
  }
  doc.push_back(TableBlock(rs));
  Table per;
  per.header = {"Scan", "Label provenance"};
  for (const std::string& d : eval.descriptors) {
    per.header.push_back(DisplayName(d) + " found");
    per.header.push_back(DisplayName(d) + " false (cm²)");
  }
  for (const ScanEval& s : eval.scans) {
    std::vector<std::string> row{s.entry.name, s.label_provenance.empty() ? "unknown" : s.label_provenance};
    for (const std::string& d : eval.descriptors) {
      auto it = s.descriptors.find(d);
      const bool ok = s.evaluated && it != s.descriptors.end() && it->second.regions.scored;
      const RegionScores* r = ok ? &it->second.regions : nullptr;
      row.push_back(r ? std::to_string(r->found) + " / " + std::to_string(r->regions) : "-");
      row.push_back(r ? Fmt("%.1f", r->false_area_cm2) : "-");
    }
    per.rows.push_back(row);
  }
  doc.push_back(TableBlock(per));
}

json RegionSummaryJson(const RegionSummary& r) {
  return {{"mean_region_recall", OrNull(r.mean_region_recall)},
          {"region_scans", r.region_scans},
          {"mean_false_area_cm2", OrNull(r.mean_false_area_cm2)},
          {"scans", r.scans},
          {"mean_false_area_flat_cm2", OrNull(r.mean_false_area_flat_cm2)},
          {"flat_scans", r.flat_scans},
          {"regions", r.regions},
          {"found", r.found}};
}

std::string RegionCsv(const RegionScores& r) {
  if (!r.scored) return ",,,,";
  return std::to_string(r.regions) + ',' + std::to_string(r.found) + ',' + CsvNum(r.region_recall) + ',' +
         CsvNum(r.false_area_cm2) + ',' + CsvNum(r.detected_area_cm2);
}

std::vector<Block> BuildDocument(const DatasetEval& eval, const ReportInputs& in) {
  std::vector<Block> doc;
  doc.push_back(Heading(1, "ironkit evaluation: " + eval.dataset.name));
  doc.push_back(Text("Dataset: " + eval.dataset.root + " (" + std::to_string(eval.scans.size()) +
                     " scans). Role: " + DatasetRoleLine(eval.dataset) + ". Command:"));
  doc.push_back(Code(in.command_line));
  if (const std::string partial = PartialNote(eval); !partial.empty()) doc.push_back(Text(partial));
  doc.push_back(Text(LabelsLine(eval.dataset.manifest_json)));
  for (const std::string& n : in.notes) doc.push_back(Text(n));

  // Table I layout.
  doc.push_back(Heading(2, "Table I: JSI and descriptor time per experiment"));
  Table t1;
  t1.header = {"Descriptor", "Metric"};
  for (std::size_t i = 0; i < eval.scans.size(); ++i)
    t1.header.push_back("#" + std::to_string(i + 1));
  t1.header.push_back("Mean");
  for (const std::string& d : eval.descriptors) {
    std::vector<std::string> jsi{DisplayName(d), "JSI (%)"}, time{"", "Time (s)"};
    for (const ScanEval& s : eval.scans) {
      auto it = s.descriptors.find(d);
      const DescriptorEval* e = it == s.descriptors.end() ? nullptr : &it->second;
      jsi.push_back(e && s.evaluated ? Pct(e->scores.jsi) : "-");
      time.push_back(e && s.evaluated ? Num(e->descriptor_time_s) : "-");
    }
    const DescriptorSummary& sum = eval.summary.at(d);
    jsi.push_back(MeanCell(Pct(sum.mean_jsi), sum.scored_scans, sum));
    time.push_back(MeanCell(Num(sum.mean_descriptor_time_s), sum.time_scans, sum));
    t1.rows.push_back(jsi);
    t1.rows.push_back(time);
  }
  doc.push_back(TableBlock(t1));
  doc.push_back(Text("JSI = |A n B| / |A u B| over the scan's input vertices: A = vertices whose "
                     "top-view pixel is in the wrinkle region (all blobs), B = labelled vertices; "
                     "1 when both are empty (a scan labelled flat where nothing was detected: a "
                     "correct answer, scored as a success; eval/metrics.h, the same score in the "
                     "threshold sweep). Time = the "
                     "detector's own work (normals only for detectors that use them, the "
                     "descriptor and, for a detector with its own region stage, that stage), "
                     "as the paper's time, wall clock on the machine below "
                     "(" + std::to_string(in.jobs) + " scan(s) in flight, " +
                     std::to_string(in.threads_per_run) + " thread(s) each). A scan where the "
                     "perception found no plane, no garment or no wrinkle scores as \"nothing "
                     "detected\" (JSI 0 when labelled) and stays in the mean; a run that failed "
                     "is not scored (the evaluation fails unless --allow-missing, and its means "
                     "are then marked PARTIAL). n = the scans behind each mean."));
  if (eval.summary.count("wild") || eval.summary.count(kWildTunedRun) || eval.summary.count(kPaperRun))
    doc.push_back(Text("WiLD (paper thresholds) = the paper's descriptor and thresholds " + PaperBandText() +
                       " inside ironkit's pipeline (with the fixes of the README's deviations table: "
                       "relief gate, span floor, minimum blob area, overhang crop, colour-height "
                       "segmentation, ...). WiLD (tuned like the baselines) = the same run with its "
                       "thresholds chosen on the tuning split by the one protocol every baseline's "
                       "are (the best mean JSI there). \"WiLD, paper preset\" = exactly the paper's "
                       "pipeline with the paper's parameters (--preset paper: every deviation at its "
                       "paper value; --config and --set do not apply to it)."));
  Table legend;
  legend.header = {"#", "Scan", "Status", "Labelled vertices", "Label source", "Metadata"};
  for (std::size_t i = 0; i < eval.scans.size(); ++i) {
    const ScanEval& s = eval.scans[i];
    legend.rows.push_back({"#" + std::to_string(i + 1), s.entry.name, s.status,
                           s.evaluated ? std::to_string(s.labelled_points) : "-", s.label_source,
                           MetadataSummary(s.entry.metadata_json)});
  }
  doc.push_back(TableBlock(legend));

  // Measured vs paper.
  doc.push_back(Heading(2, "Summary: measured vs the paper"));
  Table sum;
  sum.header = {"Descriptor", "Mean JSI (%)", "Paper JSI (%)", "Mean time (s)", "Paper time (s)",
                "Precision (%)", "Recall (%)", "F1 (%)", "Scans"};
  for (const std::string& d : eval.descriptors) {
    const DescriptorSummary& s = eval.summary.at(d);
    const PaperNumbers* p = PaperNumbersFor(d);
    sum.rows.push_back({DisplayName(d), MeanCell(Pct(s.mean_jsi), s.scored_scans, s),
                        p ? Pct(p->mean_jsi) : "-",
                        MeanCell(Num(s.mean_descriptor_time_s), s.time_scans, s),
                        p ? Fmt("%.3f", p->mean_descriptor_time_s) : "-",
                        MeanCell(Pct(s.mean_precision), s.precision_scans, s),
                        MeanCell(Pct(s.mean_recall), s.recall_scans, s),
                        MeanCell(Pct(s.mean_f1), s.f1_scans, s), std::to_string(s.scans)});
  }
  doc.push_back(TableBlock(sum));
  doc.push_back(Text(
      "Each mean is over the n scans shown beside it. JSI and F1 = 2|A n B| / (|A| + |B|): a "
      "labelled scan with nothing detected counts with 0, a flat scan with nothing detected "
      "with 1. Precision |A n B| / |A| is undefined when nothing was detected: its mean is over "
      "the scans with a detection only (its n can be smaller; such a scan still counts in JSI, "
      "recall and F1). Recall is over the scans with labels."));
  {
    const GarmentSummary g = SummarizeGarment(eval.scans);
    doc.push_back(Text(
        g.mean_iou ? "Garment IoU (the segmented garment against the dataset's garment ground truth, per "
                     "input vertex): mean " + Pct(g.mean_iou) + " % (n=" + std::to_string(g.scans) + " of " +
                         std::to_string(g.evaluated) + " scans; per scan in the table below)."
                   : "Garment IoU: no scan of this dataset records which vertices are garment (vertex "
                     "property garment or part), so the segmentation is not scored."));
  }
  doc.push_back(Heading(2, "The paper's claims"));
  for (const std::string& c : ClaimStatements(eval)) doc.push_back(Text(c));
  {
    const PclWaySummary pcl = SummarizePclWay(eval.scans);
    if (pcl.scans > 0 && eval.summary.count("wild") && eval.summary.count("rsd")) {
      Table sp;
      sp.header = {"Speed pair", "WiLD time (s)", "RSD time (s)", "Speed ratio", "Like for like"};
      const DetectorInfo* rsd_info = FindDetector("rsd");
      const bool own = rsd_info && rsd_info->implementation == "ironkit";
      auto ratio = [](std::optional<double> w, std::optional<double> r) {
        return w && r && *w > 0 ? Fmt("%.2f", *r / *w) : std::string("n/a");
      };
      sp.rows.push_back({"PCL way: PCL normals + PCL-way WiLD vs PCL normals + PCL RSD (same normals)",
                         WithCount(Num(pcl.mean_wild_s), pcl.scans), WithCount(Num(pcl.mean_rsd_s), pcl.scans),
                         ratio(pcl.mean_wild_s, pcl.mean_rsd_s), "yes"});
      const DescriptorSummary& w = eval.summary.at("wild");
      const DescriptorSummary& r = eval.summary.at("rsd");
      sp.rows.push_back({"ironkit: fast normals + WiLD vs the rsd run (" +
                             (rsd_info ? rsd_info->implementation : std::string("?")) + ")",
                         WithCount(Num(w.mean_descriptor_time_s), w.time_scans),
                         WithCount(Num(r.mean_descriptor_time_s), r.time_scans),
                         ratio(w.mean_descriptor_time_s, r.mean_descriptor_time_s),
                         own ? "yes" : "no: the rsd run is not ironkit's own RSD"});
      doc.push_back(TableBlock(sp));
    }
  }
  doc.push_back(Text("The paper's times were measured on an Intel Core i7-4790 @ 3.60GHz with "
                     "PCL 1.7 on real KinectFusion scans; times here are on " +
                     in.machine.cpu_model + " and are not comparable one to one."));

  // Thresholds.
  doc.push_back(Heading(2, "Thresholds and detectors"));
  Table th;
  th.header = {"Descriptor", "Lower", "Upper", "Source", "Rule"};
  for (const std::string& d : eval.descriptors) {
    auto it = in.thresholds.find(d);
    const DetectorInfo* info = IsKnownRun(d) ? FindDetector(DetectorOfRun(d)) : nullptr;
    const bool band = it != in.thresholds.end() && (!info || info->uses_thresholds);
    th.rows.push_back({DisplayName(d), band ? Fmt("%.2f", it->second.thresholds.lower) : "-",
                       band ? Fmt("%.2f", it->second.thresholds.upper) : "-",
                       it == in.thresholds.end() ? "-" : it->second.source, RuleOf(d, in)});
  }
  doc.push_back(TableBlock(th));
  std::string tuning =
      "Every detector's per-point value is projected onto the same top-view grid (z-buffer), "
      "normalised min-max over the inner mask, and the wrinkle region is the set of inner-mask "
      "pixels with lower < v < upper, blobs below the minimum area removed (paper eq. 6). ";
  if (!in.tuning_split.empty()) {
    tuning += "One protocol for every detector with a band: its thresholds were chosen on the tuning "
              "split " + in.tuning_split + " (" + std::to_string(in.tuning_scans) + " scans) as the pair with "
              "the highest mean JSI there, never on the evaluated scans. This holds for every baseline and "
              "for WiLD (tuned like the baselines); WiLD (paper thresholds) and WiLD, paper preset keep the "
              "paper's " + PaperBandText() + " to show the paper's method as published";
    if (!in.sweep_csv.empty()) tuning += "; the whole sweep is in " + in.sweep_csv;
    tuning += ".";
  } else {
    tuning += "No tuning split was used: the baselines ran with their registered default "
              "thresholds.";
  }
  doc.push_back(Text(tuning));

  AppendRegionSection(eval, doc);

  // Per-scan details.
  doc.push_back(Heading(2, "Per-scan results"));
  Table ps;
  ps.header = {"Scan", "Status", "Vertices", "Garment pts", "Labelled", "Garment IoU (%)"};
  for (const std::string& d : eval.descriptors) {
    const std::string n = DisplayName(d);
    for (const char* f : {" status", " JSI (%)", " P (%)", " R (%)", " wrinkleness"})
      ps.header.push_back(n + f);
  }
  std::vector<std::string> notes;
  for (const ScanEval& s : eval.scans) {
    std::vector<std::string> row{s.entry.name, s.status, std::to_string(s.points),
                                 std::to_string(s.garment_points),
                                 s.evaluated ? std::to_string(s.labelled_points) : "-",
                                 Pct(s.segmentation_jsi)};
    if (!s.message.empty()) notes.push_back(s.entry.name + ": " + s.status + ": " + s.message);
    for (const std::string& d : eval.descriptors) {
      auto it = s.descriptors.find(d);
      if (it == s.descriptors.end() || !s.evaluated) {
        row.insert(row.end(), {it == s.descriptors.end() ? "-" : it->second.status, "-", "-", "-", "-"});
        continue;
      }
      const DescriptorEval& e = it->second;
      row.insert(row.end(), {e.status, Pct(e.scores.jsi), Pct(e.scores.precision),
                             Pct(e.scores.recall), Fmt("%.4f", e.wrinkleness)});
      if (e.status == "error") notes.push_back(s.entry.name + " / " + d + ": error: " + e.message);
    }
    ps.rows.push_back(row);
  }
  doc.push_back(TableBlock(ps));
  for (const std::string& n : notes) doc.push_back(Text(n));
  for (const std::string& m : MissingScores(eval)) doc.push_back(Text("Not scored: " + m));

  if (!in.gates.empty()) {
    doc.push_back(Heading(2, "Gates"));
    for (const std::string& g : in.gates) doc.push_back(Text(g));
  }

  doc.push_back(Heading(2, "Machine"));
  doc.push_back(Text("CPU: " + in.machine.cpu_model + ", " + std::to_string(in.machine.cores) +
                     " hardware threads; " + in.machine.os + ". Runs: " +
                     std::to_string(in.jobs) + " scan(s) in flight, " +
                     std::to_string(in.threads_per_run) + " thread(s) per run."));

  const bool any_figures = !in.figures.global.empty() || !in.figures.per_scan.empty();
  if (any_figures) {
    doc.push_back(Heading(2, "Figures"));
    if (!in.figures.global.empty()) {
      Block f(Block::Kind::kFigures);
      for (const std::string& p : in.figures.global) f.figures.push_back({fs::path(p).stem().string(), p});
      doc.push_back(f);
    }
    for (const ScanEval& s : eval.scans) {
      auto it = in.figures.per_scan.find(s.entry.name);
      if (it == in.figures.per_scan.end() || it->second.empty()) continue;
      doc.push_back(Heading(3, s.entry.name));
      Block f(Block::Kind::kFigures);
      for (const std::string& p : it->second) f.figures.push_back({fs::path(p).stem().string(), p});
      doc.push_back(f);
    }
  }

  doc.push_back(Heading(2, "Options"));
  doc.push_back(Text("Perception options of each descriptor's runs (reproduce with --config):"));
  doc.push_back(Code(in.options.dump(2)));
  return doc;
}

std::string MdCell(std::string s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : c == '\n' ? std::string(" ") : std::string(1, c);
  return out;
}

std::string RenderMarkdown(const std::vector<Block>& doc, const std::string& out_dir) {
  std::ostringstream md;
  for (const Block& b : doc) {
    switch (b.kind) {
      case Block::Kind::kHeading: md << std::string(b.level, '#') << ' ' << b.text << "\n\n"; break;
      case Block::Kind::kText: md << b.text << "\n\n"; break;
      case Block::Kind::kCode: md << "```\n" << b.text << "\n```\n\n"; break;
      case Block::Kind::kTable: {
        md << '|';
        for (const std::string& h : b.table.header) md << ' ' << MdCell(h) << " |";
        md << "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) md << (i < 2 ? " --- |" : " ---: |");
        md << '\n';
        for (const auto& row : b.table.rows) {
          md << '|';
          for (const std::string& c : row) md << ' ' << MdCell(c) << " |";
          md << '\n';
        }
        md << '\n';
        break;
      }
      case Block::Kind::kFigures:
        for (const auto& [caption, path] : b.figures) {
          std::string rel = fs::path(path).lexically_relative(out_dir).string();
          if (rel.empty() || rel.rfind("..", 0) == 0) rel = path;
          md << "![" << caption << "](" << rel << ")\n";
        }
        md << '\n';
        break;
    }
  }
  return md.str();
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {kAlphabet[v >> 18], kAlphabet[(v >> 12) & 63], kAlphabet[(v >> 6) & 63], kAlphabet[v & 63]};
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string RenderHtml(const std::vector<Block>& doc) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>"
    << Html(doc.empty() ? "ironkit evaluation" : doc.front().text) << "</title>\n<style>"
    << "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
    << "th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}"
    << "th{background:#eee}td:first-child,td:nth-child(2){text-align:left}"
    << "pre{background:#f6f6f6;padding:0.8em;overflow-x:auto}"
    << "figure{display:inline-block;margin:0.5em}figure img{max-width:640px}"
    << "</style></head><body>\n";
  for (const Block& b : doc) {
    switch (b.kind) {
      case Block::Kind::kHeading:
        h << "<h" << b.level << '>' << Html(b.text) << "</h" << b.level << ">\n";
        break;
      case Block::Kind::kText: h << "<p>" << Html(b.text) << "</p>\n"; break;
      case Block::Kind::kCode: h << "<pre>" << Html(b.text) << "</pre>\n"; break;
      case Block::Kind::kTable:
        h << "<table><tr>";
        for (const std::string& c : b.table.header) h << "<th>" << Html(c) << "</th>";
        h << "</tr>\n";
        for (const auto& row : b.table.rows) {
          h << "<tr>";
          for (const std::string& c : row) h << "<td>" << Html(c) << "</td>";
          h << "</tr>\n";
        }
        h << "</table>\n";
        break;
      case Block::Kind::kFigures:
        for (const auto& [caption, path] : b.figures) {
          std::ifstream in(path, std::ios::binary);
          std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
          h << "<figure>";
          if (bytes.empty()) h << "<p>(missing figure " << Html(path) << ")</p>";
          else h << "<img alt=\"" << Html(caption) << "\" src=\"data:image/png;base64," << Base64(bytes) << "\">";
          h << "<figcaption>" << Html(caption) << "</figcaption></figure>\n";
        }
        break;
    }
  }
  h << "</body></html>\n";
  return h.str();
}

json ScoresJson(const DescriptorEval& d) {
  return {{"jsi", OrNull(d.scores.jsi)},
          {"precision", OrNull(d.scores.precision)},
          {"recall", OrNull(d.scores.recall)},
          {"f1", OrNull(d.scores.f1)},
          {"wrinkleness", d.wrinkleness},
          {"descriptor_time_s", OrNull(d.descriptor_time_s)},
          {"total_time_s", OrNull(d.total_time_s)},
          {"status", d.status},
          {"message", d.message},
          {"detected_points", d.scores.detected},
          {"lower_threshold", d.thresholds.lower},
          {"upper_threshold", d.thresholds.upper},
          {"regions", RegionScoresToJson(d.regions)}};
}

}  // namespace

json ResultsJson(const DatasetEval& eval, const ReportInputs& in) {
  json j;
  j["dataset"] = eval.dataset.root;
  j["options"] = in.options;
  json thresholds = json::object();
  for (const auto& [d, t] : in.thresholds)
    thresholds[d] = {{"lower", t.thresholds.lower}, {"upper", t.thresholds.upper}, {"source", t.source}};
  j["thresholds"] = thresholds;
  j["tuning_split"] = in.tuning_split.empty() ? json(nullptr) : json(in.tuning_split);
  j["machine"] = {{"cpu", in.machine.cpu_model}, {"cores", in.machine.cores}, {"os", in.machine.os},
                  {"jobs", in.jobs}, {"threads_per_run", in.threads_per_run}};
  j["command"] = in.command_line;
  j["notes"] = in.notes;
  json scans = json::array();
  for (const ScanEval& s : eval.scans) {
    json js = {{"scan", s.entry.name},
               {"file", fs::path(s.entry.path).filename().string()},
               {"status", s.status},
               {"message", s.message},
               {"points", s.points},
               {"garment_points", s.garment_points},
               {"labelled_points", s.evaluated ? json(s.labelled_points) : json(nullptr)},
               {"label_source", s.label_source},
               {"label_provenance", s.label_provenance},
               {"segmentation_jsi", OrNull(s.segmentation_jsi)}};
    json ds = json::object();
    for (const auto& [name, d] : s.descriptors) ds[name] = ScoresJson(d);
    js["descriptors"] = ds;
    js["figures"] = s.figures;
    scans.push_back(js);
  }
  j["scans"] = scans;
  json summary = json::object();
  for (const auto& [name, s] : eval.summary) {
    summary[name] = {{"mean_jsi", OrNull(s.mean_jsi)},
                     {"mean_precision", OrNull(s.mean_precision)},
                     {"mean_recall", OrNull(s.mean_recall)},
                     {"mean_f1", OrNull(s.mean_f1)},
                     {"mean_descriptor_time_s", OrNull(s.mean_descriptor_time_s)},
                     {"mean_total_time_s", OrNull(s.mean_total_time_s)},
                     {"scans", s.scans},
                     {"scored_scans", s.scored_scans},
                     {"expected_scans", s.expected_scans},
                     {"partial", s.partial()},
                     {"precision_scans", s.precision_scans},
                     {"recall_scans", s.recall_scans},
                     {"f1_scans", s.f1_scans},
                     {"time_scans", s.time_scans},
                     {"total_time_scans", s.total_time_scans}};
    summary[name]["regions"] = RegionSummaryJson(s.regions);
  }
  j["summary"] = summary;
  const GarmentSummary garment = SummarizeGarment(eval.scans);
  j["garment_iou"] = {{"mean", OrNull(garment.mean_iou)}, {"scans", garment.scans}, {"of", garment.evaluated}};
  j["gates"] = in.gates;
  j["dataset_role"] = eval.dataset.role.empty() ? json(nullptr) : json(eval.dataset.role);
  j["missing_scores"] = MissingScores(eval);
  json claims = json::array();
  for (const ClaimVerdict& v : CheckPaperClaims(eval.summary, SummarizePclWay(eval.scans)))
    claims.push_back({{"claim", v.claim}, {"run", v.wild_run},
                      {"reproduced", v.reproduced ? json(*v.reproduced) : json(nullptr)},
                      {"wild", OrNull(v.wild)}, {"rsd", OrNull(v.rsd)}, {"text", v.text}});
  j["claims"] = claims;
  json rules = json::object();
  for (const std::string& d : eval.descriptors) rules[d] = RuleOf(d, in);
  j["rules"] = rules;
  return j;
}

std::string ResultsCsv(const DatasetEval& eval) {
  std::ostringstream csv;
  csv << "scan,file,scan_status,points,garment_points,garment_iou,labelled_points,descriptor,status,jsi,"
         "precision,recall,f1,wrinkleness,descriptor_time_s,total_time_s,lower_threshold,"
         "upper_threshold,regions,regions_found,region_recall,false_area_cm2,detected_area_cm2,"
         "label_provenance\n";
  for (const ScanEval& s : eval.scans) {
    for (const std::string& d : eval.descriptors) {
      auto it = s.descriptors.find(d);
      if (it == s.descriptors.end()) continue;
      const DescriptorEval& e = it->second;
      csv << CsvText(s.entry.name) << ',' << CsvText(fs::path(s.entry.path).filename().string())
          << ',' << s.status << ',' << s.points << ',' << s.garment_points << ','
          << CsvNum(s.segmentation_jsi) << ',' << (s.evaluated ? std::to_string(s.labelled_points) : "") << ',' << d << ','
          << e.status << ',' << CsvNum(e.scores.jsi) << ',' << CsvNum(e.scores.precision) << ','
          << CsvNum(e.scores.recall) << ',' << CsvNum(e.scores.f1) << ','
          << CsvNum(e.wrinkleness) << ',' << CsvNum(e.descriptor_time_s) << ','
          << CsvNum(e.total_time_s) << ',' << CsvNum(e.thresholds.lower) << ','
          << CsvNum(e.thresholds.upper) << ',' << RegionCsv(e.regions) << ',' << CsvText(s.label_provenance) << '\n';
    }
  }
  // One "mean" row per descriptor: its status says complete or "partial n of N".
  for (const std::string& d : eval.descriptors) {
    const auto it = eval.summary.find(d);
    if (it == eval.summary.end()) continue;
    const DescriptorSummary& m = it->second;
    const std::string n = std::to_string(m.scored_scans) + " of " + std::to_string(m.expected_scans);
    csv << "mean,," << (m.partial() ? "partial " + n : "complete " + n) << ",,,,," << d << ",n=" << n << ','
        << CsvNum(m.mean_jsi) << ',' << CsvNum(m.mean_precision) << ',' << CsvNum(m.mean_recall) << ','
        << CsvNum(m.mean_f1) << ",," << CsvNum(m.mean_descriptor_time_s) << ','
        << CsvNum(m.mean_total_time_s) << ",,,,,,,,\n";  // + the region and provenance columns
  }
  return csv.str();
}

std::string ReportMarkdown(const DatasetEval& eval, const ReportInputs& inputs,
                           const std::string& out_dir) {
  return RenderMarkdown(BuildDocument(eval, inputs), out_dir);
}

std::string ReportHtml(const DatasetEval& eval, const ReportInputs& inputs) {
  return RenderHtml(BuildDocument(eval, inputs));
}

void WriteReport(const std::string& out_dir, const DatasetEval& eval, const ReportInputs& inputs) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw FileError(out_dir, "cannot create folder: " + ec.message());
  const fs::path dir(out_dir);
  // Invalid UTF-8 in a message (bytes of a bad file) is replaced, never an error.
  WriteTextFile((dir / "results.json").string(),
                ResultsJson(eval, inputs).dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  WriteTextFile((dir / "results.csv").string(), ResultsCsv(eval));
  WriteTextFile((dir / "report.md").string(), ReportMarkdown(eval, inputs, out_dir));
  WriteTextFile((dir / "report.html").string(), ReportHtml(eval, inputs));
}

std::string SweepCsv(const std::vector<ThresholdPair>& grid,
                     const std::map<std::string, std::vector<SweepRow>>& rows,
                     const std::vector<std::string>& scan_names,
                     const std::map<std::string, std::vector<std::vector<Scores>>>& per_scan) {
  std::ostringstream csv;
  csv << "descriptor,lower,upper,mean_jsi,scored_scans";
  for (const std::string& n : scan_names) csv << ",jsi_" << CsvText(n);
  csv << '\n';
  for (const auto& [d, drows] : rows) {
    const auto ps = per_scan.find(d);
    for (std::size_t k = 0; k < grid.size() && k < drows.size(); ++k) {
      csv << d << ',' << Fmt("%.2f", grid[k].lower) << ',' << Fmt("%.2f", grid[k].upper) << ','
          << CsvNum(drows[k].mean_jsi) << ',' << drows[k].scored_scans;
      if (ps != per_scan.end())
        for (const std::vector<Scores>& scan : ps->second)
          csv << ',' << (k < scan.size() ? CsvNum(scan[k].jsi) : "");
      csv << '\n';
    }
  }
  return csv.str();
}

std::map<std::string, DescriptorSummary> ReadSummary(const std::string& results_json) {
  std::ifstream in(results_json);
  if (!in) throw FileError(results_json, "cannot open");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw FileError(results_json, std::string("malformed JSON: ") + e.what());
  }
  if (!j.contains("summary") || !j["summary"].is_object())
    throw FileError(results_json, "no \"summary\" object (not an ironkit eval results.json?)");
  auto opt = [](const json& o, const char* k) -> std::optional<double> {
    if (!o.contains(k) || o[k].is_null()) return std::nullopt;
    return o[k].get<double>();
  };
  std::map<std::string, DescriptorSummary> out;
  try {
    for (auto it = j["summary"].begin(); it != j["summary"].end(); ++it) {
      const json& o = it.value();
      DescriptorSummary s;
      s.mean_jsi = opt(o, "mean_jsi");
      s.mean_precision = opt(o, "mean_precision");
      s.mean_recall = opt(o, "mean_recall");
      s.mean_f1 = opt(o, "mean_f1");
      s.mean_descriptor_time_s = opt(o, "mean_descriptor_time_s");
      s.mean_total_time_s = opt(o, "mean_total_time_s");
      s.scans = o.value("scans", 0);
      s.scored_scans = o.value("scored_scans", 0);
      s.precision_scans = o.value("precision_scans", 0);
      s.recall_scans = o.value("recall_scans", 0);
      s.f1_scans = o.value("f1_scans", 0);
      s.time_scans = o.value("time_scans", 0);
      s.total_time_scans = o.value("total_time_scans", 0);
      out[it.key()] = s;
    }
  } catch (const json::exception& e) {
    throw FileError(results_json, std::string("bad summary: ") + e.what());
  }
  return out;
}

}  // namespace ironkit::eval
