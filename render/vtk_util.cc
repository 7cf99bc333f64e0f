#include "render/vtk_util.h"

#include <algorithm>

#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

namespace ironkit::render_internal {

void ToUnit(const Rgb& color, double out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = color[k] / 255.0;
}

namespace {
void StyleText(vtkTextProperty* p, int size) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0, 0, 0);
  p->ShadowOff();
}
}  // namespace

vtkSmartPointer<vtkTextActor> MakeTitle(const std::string& text, const FigureOptions& options) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  StyleText(actor->GetTextProperty(), FontSize(options, 28));
  actor->GetTextProperty()->BoldOn();
  actor->GetTextProperty()->SetJustificationToCentered();
  actor->GetTextProperty()->SetVerticalJustificationToTop();
  actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  actor->GetPositionCoordinate()->SetValue(0.5, 0.985);
  return actor;
}

vtkSmartPointer<vtkTextActor> MakeCaption(const std::string& text, double x, double y,
                                          double size_at_960, const FigureOptions& options) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  StyleText(actor->GetTextProperty(), FontSize(options, size_at_960));
  actor->GetTextProperty()->SetJustificationToLeft();
  actor->GetTextProperty()->SetVerticalJustificationToTop();
  actor->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
  actor->GetPositionCoordinate()->SetValue(x, options.height - y);
  return actor;
}

namespace {
// A filled rectangle in display coordinates (origin bottom-left).
vtkSmartPointer<vtkActor2D> Rectangle(double x0, double y0, double x1, double y1, const double rgb[3],
                                      double opacity) {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(x0, y0, 0);
  points->InsertNextPoint(x1, y0, 0);
  points->InsertNextPoint(x1, y1, 0);
  points->InsertNextPoint(x0, y1, 0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType quad[4] = {0, 1, 2, 3};
  polys->InsertNextCell(4, quad);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetOpacity(opacity);
  return actor;
}
}  // namespace

void AddLegend(vtkRenderer* panel_renderer, vtkRenderer* renderer,
               const std::vector<LegendEntry>& entries, double x, double y,
               const FigureOptions& options) {
  const int font = FontSize(options, 18);
  const double line = 1.6 * font;  // px per entry
  const double swatch = 0.9 * font;
  std::size_t longest = 0;
  for (const LegendEntry& e : entries) longest = std::max(longest, e.text.size());
  // Arial averages ~0.55 em per character; the panel only needs to be roughly right.
  const double width = swatch + 0.6 * font + 0.56 * font * static_cast<double>(longest) + 0.8 * font;
  const double height = line * static_cast<double>(entries.size()) + 0.4 * font;
  const double top = options.height - y;  // display y of the panel's top edge
  const double white[3] = {1, 1, 1};
  panel_renderer->AddActor2D(Rectangle(x, top - height, x + width, top, white, 1.0));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double cy = top - 0.2 * font - (static_cast<double>(i) + 0.5) * line;  // entry centre
    double rgb[3];
    ToUnit(entries[i].color, rgb);
    const double x0 = x + 0.4 * font;
    renderer->AddActor2D(Rectangle(x0, cy - 0.5 * swatch, x0 + swatch, cy + 0.5 * swatch, rgb, 1.0));
    auto text = vtkSmartPointer<vtkTextActor>::New();
    text->SetInput(entries[i].text.c_str());
    StyleText(text->GetTextProperty(), font);
    text->GetTextProperty()->SetJustificationToLeft();
    text->GetTextProperty()->SetVerticalJustificationToCentered();
    text->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
    text->GetPositionCoordinate()->SetValue(x0 + swatch + 0.5 * font, cy);
    renderer->AddActor2D(text);
  }
}

vtkSmartPointer<vtkLookupTable> ViridisLookupTable(double lo, double hi) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  const auto& table = Viridis();
  for (int i = 0; i < 256; ++i)
    lut->SetTableValue(i, table[i][0] / 255.0, table[i][1] / 255.0, table[i][2] / 255.0, 1.0);
  lut->SetTableRange(lo, hi);
  return lut;
}

vtkSmartPointer<vtkScalarBarActor> MakeScalarBar(const std::string& title, double lo, double hi,
                                                 const FigureOptions& options, double x, double y,
                                                 double height) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(ViridisLookupTable(lo, hi));
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(6);
  bar->SetLabelFormat("%.2f");
  bar->SetMaximumNumberOfColors(256);
  bar->UnconstrainedFontSizeOn();
  StyleText(bar->GetTitleTextProperty(), FontSize(options, 20));
  bar->GetTitleTextProperty()->BoldOn();
  StyleText(bar->GetLabelTextProperty(), FontSize(options, 17));
  bar->GetLabelTextProperty()->ItalicOff();
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(x, y);
  bar->SetWidth(0.12);
  bar->SetHeight(height);
  bar->SetBarRatio(0.3);
  return bar;
}

}  // namespace ironkit::render_internal
