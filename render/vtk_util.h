// Internal to render/: small VTK helpers shared by the figures (text, legend symbol,
// colour bar). Included only by render/*.cc.
#pragma once

#include <vtkSmartPointer.h>

#include <string>
#include <vector>

#include "render/internal.h"

class vtkLookupTable;
class vtkRenderer;
class vtkScalarBarActor;
class vtkTextActor;

namespace ironkit::render_internal {

void ToUnit(const Rgb& color, double out[3]);
// Centred title at the top of the image.
vtkSmartPointer<vtkTextActor> MakeTitle(const std::string& text, const FigureOptions& options);
// Left-aligned caption whose top-left corner is at figure pixel (x, y) (y down from the top).
vtkSmartPointer<vtkTextActor> MakeCaption(const std::string& text, double x, double y,
                                          double size_at_960, const FigureOptions& options);
// A legend of colour swatches and labels whose top-left corner is at figure pixel (x, y)
// (y down from the top), on a white panel. The panel goes to panel_renderer, which must be
// on a lower window layer than renderer: within one renderer VTK drew the 2D panel over the
// swatches and text regardless of the order they were added.
void AddLegend(vtkRenderer* panel_renderer, vtkRenderer* renderer,
               const std::vector<LegendEntry>& entries, double x, double y,
               const FigureOptions& options);
// The viridis table over [lo, hi].
vtkSmartPointer<vtkLookupTable> ViridisLookupTable(double lo, double hi);
// Vertical colour bar at normalised (x, y) with the given height (width fixed).
vtkSmartPointer<vtkScalarBarActor> MakeScalarBar(const std::string& title, double lo, double hi,
                                                 const FigureOptions& options, double x, double y,
                                                 double height);

}  // namespace ironkit::render_internal
