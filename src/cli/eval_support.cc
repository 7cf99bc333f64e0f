#include "cli/eval_support.h"

#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "core/log.h"
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"
#endif

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int sig) {
  if (g_stop_signal) _exit(128 + sig);
  g_stop_signal = sig;
  static const char kMsg[] = "\nironkit eval: stopping after the scans in flight (signal again to abandon them)\n";
  const ssize_t ignored = write(STDERR_FILENO, kMsg, sizeof(kMsg) - 1);
  (void)ignored;
}

}  // namespace

StopSignals::StopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

bool StopSignals::Stopped() { return g_stop_signal != 0; }
int StopSignals::ExitCode() { return 128 + g_stop_signal; }
std::string StopSignals::Name() { return g_stop_signal == SIGTERM ? "SIGTERM" : "SIGINT"; }

eval::FigureWriters RenderFigures(const std::vector<std::string>& names) {
  eval::FigureWriters writers;
#ifdef IRONKIT_HAVE_RENDER
  writers.scan = [names](const std::string& fig_dir, const eval::DatasetScan& entry, const Scan& scan,
                         const std::string& d, const PerceptionResult& result, const eval::Labels& labels) {
    render::FigureOptions fo;
    fo.width = 640;
    fo.height = 480;
    fo.title = entry.name + " " + d;
    std::vector<std::string> files;
    for (const auto& [name, path] :
         render::WriteScanFigures(scan, result, &labels.per_vertex, fig_dir, entry.name + "_" + d + "_", fo, names))
      files.push_back(path);
    return files;
  };
  writers.charts = [](const std::string& fig_dir, const eval::DatasetEval& result) -> std::vector<std::string> {
    render::BarChart jsi{"Table I: JSI per experiment", "experiment", "JSI (%)", {}, {}};
    render::BarChart time{"Table I: descriptor time per experiment", "experiment", "detector time (s)", {}, {}};
    for (std::size_t i = 0; i < result.scans.size(); ++i) {
      jsi.categories.push_back("#" + std::to_string(i + 1));
      time.categories.push_back("#" + std::to_string(i + 1));
    }
    for (const std::string& d : result.descriptors) {
      render::BarSeries js{d, {}}, ts{d, {}};
      for (const eval::ScanEval& sc : result.scans) {
        const auto it = sc.descriptors.find(d);
        const bool has = it != sc.descriptors.end();
        js.values.push_back(has && it->second.scores.jsi ? 100.0 * *it->second.scores.jsi : 0.0);
        ts.values.push_back(has && it->second.descriptor_time_s ? *it->second.descriptor_time_s : 0.0);
      }
      jsi.series.push_back(js);
      time.series.push_back(ts);
    }
    try {
      render::FigureOptions fo;
      fo.width = 1000;
      fo.height = 500;
      const std::string jsi_png = (fs::path(fig_dir) / "table1_jsi.png").string();
      const std::string time_png = (fs::path(fig_dir) / "table1_time.png").string();
      render::WriteFigure(jsi_png, render::RenderBarChart(jsi, fo));
      render::WriteFigure(time_png, render::RenderBarChart(time, fo));
      return {jsi_png, time_png};
    } catch (const std::exception& e) {
      log::Warning(std::string("charts failed: ") + e.what());
    }
    return {};
  };
#else
  (void)names;
#endif
  return writers;
}

}  // namespace ironkit::cli
