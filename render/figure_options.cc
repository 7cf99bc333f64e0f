// The parts of figures.h that need no renderer: option checks, figure names and chart data.
// Built into ironkit_render (the module) and into ironkit_render_client (the executable), so a
// command rejects a bad figure option or name before the renderer module (VTK, OSMesa, LLVM:
// ~190 MB, ~1 s) is opened.
#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "render/figures.h"

namespace ironkit::render {

void FigureOptions::Check() const {
  IRONKIT_CHECK_OPTION(width >= 64 && width <= 16384, "FigureOptions.width", width, "in 64..16384");
  IRONKIT_CHECK_OPTION(height >= 64 && height <= 16384, "FigureOptions.height", height,
                       "in 64..16384");
  IRONKIT_CHECK_OPTION(point_size_px >= 0.0 && point_size_px <= 64.0,
                       "FigureOptions.point_size_px", point_size_px, "in [0, 64] (0 = automatic)");
  IRONKIT_CHECK_OPTION(!std::isinf(value_min), "FigureOptions.value_min", value_min,
                       "finite or NaN (automatic)");
  IRONKIT_CHECK_OPTION(!std::isinf(value_max), "FigureOptions.value_max", value_max,
                       "finite or NaN (automatic)");
  IRONKIT_CHECK_OPTION(std::isnan(value_min) || std::isnan(value_max) || value_min < value_max,
                       "FigureOptions.value_min", value_min, "< value_max");
}

const std::vector<std::string>& ScanFigureNames() {
  static const std::vector<std::string> names = {"scene",  "plane",  "garment",
                                                 "wild3d", "wild2d", "labels"};
  return names;
}

bool IsScanFigure(const std::string& name) {
  const auto& names = ScanFigureNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

void CheckScanFigureNames(const std::vector<std::string>& names, bool labels_allowed) {
  for (const std::string& name : names) {
    if (!labels_allowed && name == "labels")
      throw Error("figure 'labels' needs ground-truth labels, which this command does not read (ironkit eval and "
                  "ironkit render draw it); expected one of scene, plane, garment, wild3d, wild2d");
    if (!IsScanFigure(name))
      throw Error("unknown figure '" + name + "': expected one of scene, plane, garment, wild3d, wild2d" +
                  (labels_allowed ? ", labels" : ""));
  }
}

LineChart WrinklenessChart(const std::vector<std::vector<double>>& wrinkleness_per_trial) {
  LineChart chart;
  chart.title = "Wrinkleness per trial vs iterations";
  chart.x_label = "iteration";
  chart.y_label = "wrinkleness";
  for (std::size_t t = 0; t < wrinkleness_per_trial.size(); ++t) {
    Series s;
    s.name = "trial " + std::to_string(t + 1);
    s.y = wrinkleness_per_trial[t];
    for (std::size_t i = 0; i < s.y.size(); ++i) s.x.push_back(static_cast<double>(i));
    chart.series.push_back(std::move(s));
  }
  return chart;
}

void CheckChart(const LineChart& chart) {
  IRONKIT_CHECK(!chart.series.empty(), "the line chart has no series");
  for (const Series& s : chart.series) {
    IRONKIT_CHECK(s.x.size() == s.y.size() && !s.x.empty(), "line chart series '", s.name, "' has ",
                  s.x.size(), " x values and ", s.y.size(), " y values (need equal, > 0)");
    for (std::size_t i = 0; i < s.x.size(); ++i)
      IRONKIT_CHECK(std::isfinite(s.x[i]) && std::isfinite(s.y[i]), "line chart series '", s.name, "' point ",
                    i, " is not finite");
  }
}

void CheckChart(const BarChart& chart) {
  IRONKIT_CHECK(!chart.categories.empty() && !chart.series.empty(),
                "the bar chart needs categories and series (has ", chart.categories.size(), " and ",
                chart.series.size(), ")");
  for (const BarSeries& s : chart.series) {
    IRONKIT_CHECK(s.values.size() == chart.categories.size(), "bar chart series '", s.name, "' has ",
                  s.values.size(), " values for ", chart.categories.size(), " categories");
    for (double v : s.values)
      IRONKIT_CHECK(std::isfinite(v), "bar chart series '", s.name, "' has a non-finite value");
  }
}

}  // namespace ironkit::render
