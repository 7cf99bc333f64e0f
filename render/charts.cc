// Line and bar charts with VTK's chart classes (vtkChartXY on a vtkContextView), rendered
// into the off-screen window.
#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkColor.h>
#include <vtkColorSeries.h>
#include <vtkContextScene.h>
#include <vtkContextActor.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "render/figures.h"
#include "render/internal.h"
#include "render/offscreen_context.h"

namespace ironkit::render {
namespace {

using render_internal::FontSize;

void StyleText(vtkTextProperty* p, int size, bool bold = false) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0, 0, 0);
  p->SetBold(bold);
}

void StyleChart(vtkChartXY* chart, const std::string& title, const std::string& x_label,
                const std::string& y_label, const FigureOptions& o) {
  chart->SetTitle(title);
  StyleText(chart->GetTitleProperties(), FontSize(o, 28), true);
  const std::pair<int, std::string> axes[2] = {{vtkAxis::BOTTOM, x_label}, {vtkAxis::LEFT, y_label}};
  for (const auto& [which, label] : axes) {
    vtkAxis* axis = chart->GetAxis(which);
    axis->SetTitle(label);
    StyleText(axis->GetTitleProperties(), FontSize(o, 22), true);
    StyleText(axis->GetLabelProperties(), FontSize(o, 18));
    axis->GetPen()->SetWidth(1.5f);
  }
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  StyleText(chart->GetLegend()->GetLabelProperties(), FontSize(o, 18));
}

vtkColor3ub PaletteColor(int i) {
  vtkNew<vtkColorSeries> series;
  series->SetColorScheme(vtkColorSeries::BREWER_QUALITATIVE_DARK2);
  return series->GetColorRepeating(i);
}

// Upper end of a value axis that starts at 0: 10 % headroom above the largest value.
double UpperLimit(double max_value) { return max_value > 0.0 ? 1.1 * max_value : 1.0; }

cv::Mat RenderChart(vtkChartXY* chart, const FigureOptions& options) {
  render_internal::OffscreenWindow offscreen(options.width, options.height);
  // What vtkContextView does inside, on our window: a context actor whose scene holds the
  // chart, in one white renderer.
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkContextActor> actor;
  actor->GetScene()->AddItem(chart);
  actor->GetScene()->SetRenderer(renderer);
  renderer->AddActor(actor);
  offscreen.window()->AddRenderer(renderer);
  return offscreen.Capture();
}

}  // namespace

cv::Mat RenderLineChart(const LineChart& chart, const FigureOptions& options) {
  options.Check();
  CheckChart(chart);
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  bool integral_x = true;
  for (const Series& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      xmin = std::min(xmin, s.x[i]), xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, s.y[i]), ymax = std::max(ymax, s.y[i]);
      integral_x = integral_x && s.x[i] == std::round(s.x[i]);
    }
  }
  vtkNew<vtkChartXY> plot_chart;
  StyleChart(plot_chart, chart.title, chart.x_label, chart.y_label, options);
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const Series& s = chart.series[k];
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x, y;
    x->SetName(chart.x_label.empty() ? "x" : chart.x_label.c_str());
    y->SetName(s.name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(s.x.size()));
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      table->SetValue(static_cast<vtkIdType>(i), 0, s.x[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, s.y[i]);
    }
    vtkPlot* line = plot_chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    const vtkColor3ub c = PaletteColor(static_cast<int>(k));
    line->SetColor(c.GetRed(), c.GetGreen(), c.GetBlue(), 255);
    line->SetWidth(static_cast<float>(std::max(2.0, 3.0 * options.height / 960.0)));
    if (auto* points = vtkPlotPoints::SafeDownCast(line)) {
      points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
      points->SetMarkerSize(static_cast<float>(std::max(6.0, 10.0 * options.height / 960.0)));
    }
  }
  vtkAxis* bottom = plot_chart->GetAxis(vtkAxis::BOTTOM);
  if (integral_x && xmax - xmin <= 30) {  // iterations: one tick per integer
    vtkNew<vtkDoubleArray> ticks;
    for (double v = xmin; v <= xmax; v += 1.0) ticks->InsertNextValue(v);
    bottom->SetCustomTickPositions(ticks);
  }
  const double pad = xmax > xmin ? 0.03 * (xmax - xmin) : 0.5;
  bottom->SetBehavior(vtkAxis::FIXED);
  bottom->SetRange(xmin - pad, xmax + pad);
  vtkAxis* left = plot_chart->GetAxis(vtkAxis::LEFT);
  left->SetBehavior(vtkAxis::FIXED);
  left->SetRange(std::min(0.0, ymin), UpperLimit(ymax));
  return RenderChart(plot_chart, options);
}

cv::Mat RenderBarChart(const BarChart& chart, const FigureOptions& options) {
  options.Check();
  CheckChart(chart);
  const auto n = static_cast<vtkIdType>(chart.categories.size());
  double ymin = 0.0, ymax = 0.0;
  for (const BarSeries& s : chart.series) {
    for (double v : s.values) {
      ymin = std::min(ymin, v), ymax = std::max(ymax, v);
    }
  }
  vtkNew<vtkChartXY> plot_chart;
  StyleChart(plot_chart, chart.title, chart.x_label, chart.y_label, options);
  plot_chart->SetBarWidthFraction(0.8f);
  plot_chart->SetShowLegend(chart.series.size() > 1 || !chart.series[0].name.empty());
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x, y;
    x->SetName("category");
    y->SetName(chart.series[k].name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(n);
    for (vtkIdType i = 0; i < n; ++i) {
      table->SetValue(i, 0, static_cast<double>(i));
      table->SetValue(i, 1, chart.series[k].values[i]);
    }
    vtkPlot* bars = plot_chart->AddPlot(vtkChart::BAR);
    bars->SetInputData(table, 0, 1);
    const vtkColor3ub c = PaletteColor(static_cast<int>(k));
    bars->SetColor(c.GetRed(), c.GetGreen(), c.GetBlue(), 255);
  }
  vtkAxis* bottom = plot_chart->GetAxis(vtkAxis::BOTTOM);
  vtkNew<vtkDoubleArray> positions;
  vtkNew<vtkStringArray> labels;
  for (vtkIdType i = 0; i < n; ++i) {
    positions->InsertNextValue(static_cast<double>(i));
    labels->InsertNextValue(chart.categories[i]);
  }
  bottom->SetCustomTickPositions(positions, labels);
  bottom->SetBehavior(vtkAxis::FIXED);
  bottom->SetRange(-0.6, n - 0.4);
  bottom->SetGridVisible(false);
  vtkAxis* left = plot_chart->GetAxis(vtkAxis::LEFT);
  left->SetBehavior(vtkAxis::FIXED);
  left->SetRange(ymin, UpperLimit(ymax));
  return RenderChart(plot_chart, options);
}

}  // namespace ironkit::render
