// Pictures rendered off-screen with VTK: contours on the deformed shell, XY plots of histories.
//
// Debian's VTK 9.1 is built for X only (VTK_USE_X; no EGL or OSMesa render window), so an X
// server must exist even off-screen: display.cpp finds or starts one.
// Units in picture titles are in parentheses: VTK's built-in font draws '[' and '{' as '('.
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDataSetMapper.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkPointData.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkThreshold.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk::post {

namespace {

void requireDisplay(const std::string& what) {
  if (!canRender()) throw Error(what + ": cannot render: " + renderDisplay().reason);
}

void checkSize(int width, int height, const std::string& what) {
  if (width < 16 || height < 16 || width > 16384 || height > 16384)
    throw Error(what + ": image size " + std::to_string(width) + " x " + std::to_string(height) +
                " pixels, expected 16 to 16384 each");
}

void savePng(vtkRenderWindow* window, const std::string& path) {
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();  // off-screen: the picture is in the back buffer
  grab->Update();
  const std::string tmp = path + ".tmp";
  auto png = vtkSmartPointer<vtkPNGWriter>::New();
  png->SetFileName(tmp.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  writeWithVtk(
      png,
      [&] {
        png->Write();
        return true;
      },
      tmp, path);
}

/// What to colour by: an array of the shell grid, its association, and the scalar bar title.
struct Coloring {
  std::string array;
  bool cell = true;
  std::string title;
};

vtkSmartPointer<vtkDoubleArray> scaled(vtkDataArray* a, const char* name, double factor) {
  auto s = vtkSmartPointer<vtkDoubleArray>::New();
  s->SetName(name);
  s->SetNumberOfTuples(a->GetNumberOfTuples());
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) s->SetValue(i, factor * a->GetTuple1(i));
  return s;
}

vtkSmartPointer<vtkDoubleArray> magnitude(vtkDataArray* a, const char* name) {
  auto s = vtkSmartPointer<vtkDoubleArray>::New();
  s->SetName(name);
  s->SetNumberOfTuples(a->GetNumberOfTuples());
  const int nc = a->GetNumberOfComponents();
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) {
    double sum = 0.0;
    for (int c = 0; c < nc; ++c) sum += a->GetComponent(i, c) * a->GetComponent(i, c);
    s->SetValue(i, std::sqrt(sum));
  }
  return s;
}

/// A field name's title in a picture: the unit suffix (docs/post.md) written as "(unit)", in
/// parentheses since VTK's font draws brackets as parentheses.
std::string labelOf(const std::string& name, const std::string& what = "") {
  const std::pair<const char*, const char*> units[] = {
      {"_m_s", "m/s"}, {"_m2", "m^2"}, {"_Pa", "Pa"}, {"_m", "m"}};
  for (const auto& [suffix, unit] : units) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.ends_with(s))
      return name.substr(0, name.size() - s.size()) + what + " (" + unit + ")";
  }
  return name + what + " (-)";
}

/// Adds derived arrays to the grid where the field needs one (MPa, magnitudes).
Coloring chooseColoring(vtkUnstructuredGrid* grid, const std::string& field) {
  vtkCellData* cd = grid->GetCellData();
  vtkPointData* pd = grid->GetPointData();
  auto missing = [&](const char* needs) {
    return Error("contour field '" + field + "': the frame has no " + needs);
  };
  if (field == "plastic_strain") {
    if (cd->GetArray(fieldname::kPlasticStrainMax))
      return {fieldname::kPlasticStrainMax, true,
              "equivalent plastic strain, max over thickness (-)"};
    if (pd->GetArray(fieldname::kPlasticStrainMax))
      return {fieldname::kPlasticStrainMax, false,
              "equivalent plastic strain, max over thickness (-)"};
    throw missing("plastic strain");
  }
  if (field == "mises") {
    vtkDataArray* a = cd->GetArray(fieldname::kMisesMax);
    if (!a) throw missing("von Mises stress (misesMax)");
    cd->AddArray(scaled(a, "mises_max_MPa", 1e-6));
    return {"mises_max_MPa", true, "von Mises stress, max over thickness (MPa)"};
  }
  if (field == "displacement") {
    vtkDataArray* a = pd->GetArray(fieldname::kDisplacement);
    if (!a) throw missing("displacement");
    pd->AddArray(magnitude(a, "displacement_magnitude_m"));
    return {"displacement_magnitude_m", false, "displacement magnitude (m)"};
  }
  for (int pass = 0; pass < 2; ++pass) {
    vtkDataSetAttributes* attr = pass == 0 ? static_cast<vtkDataSetAttributes*>(cd) : pd;
    vtkDataArray* a = attr->GetArray(field.c_str());
    if (!a) continue;
    if (a->GetNumberOfComponents() == 1) return {field, pass == 0, labelOf(field)};
    const std::string name = field + "_magnitude";
    attr->AddArray(magnitude(a, name.c_str()));
    return {name, pass == 0, labelOf(field, " magnitude")};
  }
  throw Error(
      "contour field '" + field +
      "' is unknown: expected plastic_strain, mises, displacement or a field name of "
      "the shell output (e.g. plastic_strain_mid, mises_mid_Pa, thickness_strain, velocity_m_s)");
}

/// The cells of `grid` that are torn (eroded = 1) or not.
vtkSmartPointer<vtkUnstructuredGrid> erodedOrNot(vtkUnstructuredGrid* grid, bool eroded) {
  auto keep = vtkSmartPointer<vtkThreshold>::New();
  keep->SetInputData(grid);
  keep->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, fieldname::kEroded);
  keep->SetThresholdFunction(vtkThreshold::THRESHOLD_BETWEEN);
  keep->SetLowerThreshold(eroded ? 0.5 : -0.5);
  keep->SetUpperThreshold(eroded ? 1.5 : 0.5);
  keep->Update();
  return keep->GetOutput();
}

}  // namespace

void renderContour(const ParticleModel& model, const Frame& frame, const std::string& field,
                   int width, int height, const std::vector<double>& camera,
                   const std::string& pngPath) {
  checkSize(width, height, pngPath);
  if (!camera.empty() && camera.size() != 9)
    throw Error(pngPath + ": camera has " + std::to_string(camera.size()) +
                " values, expected 9: position (3), focal point (3), view up (3) [m]");
  requireDisplay(pngPath);
  vtkSmartPointer<vtkUnstructuredGrid> whole = shellGrid(model, frame);
  const Coloring color = chooseColoring(whole, field);  // adds derived arrays to every cell
  // Torn cells are left out, so that holes show as holes.
  vtkSmartPointer<vtkUnstructuredGrid> grid = whole, torn;
  if (whole->GetCellData()->GetArray(fieldname::kEroded)) {
    grid = erodedOrNot(whole, false);
    torn = erodedOrNot(whole, true);
  }

  // Nothing left to colour (every stress point torn, or no finite value): VTK's range of no
  // values is its sentinel (1e299, −1e299), which must not become the colour scale.
  vtkDataArray* values = color.cell ? grid->GetCellData()->GetArray(color.array.c_str())
                                    : grid->GetPointData()->GetArray(color.array.c_str());
  double range[2] = {0.0, 1.0};
  bool colourable =
      grid->GetNumberOfCells() > 0 && values != nullptr && values->GetNumberOfTuples() > 0;
  if (colourable) {
    values->GetRange(range);
    colourable = std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] <= range[1];
  }
  if (colourable && !(range[1] > range[0]))
    range[1] = range[0] + std::max(1e-12, 1e-6 * std::abs(range[0]));

  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetHueRange(0.667, 0.0);  // blue (low) to red (high), the convention of FE post tools
  lut->SetNumberOfTableValues(256);
  lut->SetTableRange(range);
  lut->Build();

  const bool edges = model.numCells() <= 5000;  // cell edges help on coarse models, smear on fine
  auto withEdges = [&](vtkActor* a) {
    if (!edges) return;
    a->GetProperty()->EdgeVisibilityOn();
    a->GetProperty()->SetEdgeColor(0.25, 0.25, 0.25);
    a->GetProperty()->SetLineWidth(0.5);
  };
  auto mapper = vtkSmartPointer<vtkDataSetMapper>::New();
  mapper->SetInputData(grid);
  mapper->ScalarVisibilityOn();
  mapper->SetColorModeToMapScalars();
  if (color.cell)
    mapper->SetScalarModeToUseCellFieldData();
  else
    mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray(color.array.c_str());
  mapper->SetLookupTable(lut);
  mapper->SetScalarRange(range);
  mapper->UseLookupTableScalarRangeOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  withEdges(actor);

  // With nothing to colour, the torn cells are drawn grey so that the picture still shows
  // where the structure was.
  vtkSmartPointer<vtkActor> tornActor;
  if (!colourable && torn && torn->GetNumberOfCells() > 0) {
    auto tornMapper = vtkSmartPointer<vtkDataSetMapper>::New();
    tornMapper->SetInputData(torn);
    tornMapper->ScalarVisibilityOff();
    tornActor = vtkSmartPointer<vtkActor>::New();
    tornActor->SetMapper(tornMapper);
    tornActor->GetProperty()->SetColor(0.7, 0.7, 0.7);
    tornActor->GetProperty()->SetAmbient(0.4);  // light grey from any side of the plate
    tornActor->GetProperty()->SetDiffuse(0.6);
    withEdges(tornActor);
  }

  // Labels below the bar and the title as a text above it: vtkScalarBarActor's own title
  // overlaps the labels of a horizontal bar at small picture sizes.
  const int fontSize = std::max(10, height / 45);
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle("");
  bar->SetOrientationToHorizontal();
  bar->SetTextPositionToPrecedeScalarBar();
  bar->SetPosition(0.15, 0.02);
  bar->SetWidth(0.7);
  bar->SetHeight(0.14);
  bar->SetBarRatio(0.45);
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%-#8.3g");
  bar->UnconstrainedFontSizeOn();
  vtkTextProperty* labels = bar->GetLabelTextProperty();
  labels->SetColor(0.0, 0.0, 0.0);
  labels->ItalicOff();
  labels->ShadowOff();
  labels->BoldOff();
  labels->SetFontSize(fontSize);
  auto barTitle = vtkSmartPointer<vtkTextActor>::New();
  std::string titleText = color.title;
  if (!colourable) {
    const vtkIdType nTorn = torn ? torn->GetNumberOfCells() : 0;
    titleText = nTorn > 0 && nTorn == whole->GetNumberOfCells()
                    ? "all " + std::to_string(nTorn) + " stress points torn (grey): no " +
                          color.title + " left to show"
                    : "no values of " + color.title + " to show";
  }
  barTitle->SetInput(titleText.c_str());
  barTitle->GetTextProperty()->SetColor(0.0, 0.0, 0.0);
  barTitle->GetTextProperty()->SetFontSize(fontSize);
  barTitle->GetTextProperty()->SetJustificationToCentered();
  barTitle->GetTextProperty()->SetVerticalJustificationToBottom();
  barTitle->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  barTitle->SetPosition(0.5, colourable ? 0.17 : 0.08);

  auto label = vtkSmartPointer<vtkTextActor>::New();
  std::ostringstream text;
  text << "t = " << std::setprecision(6) << frame.time << " s";
  label->SetInput(text.str().c_str());
  label->GetTextProperty()->SetColor(0.0, 0.0, 0.0);
  label->GetTextProperty()->SetFontSize(std::max(12, height / 40));
  label->SetDisplayPosition(10, height - 10 - std::max(12, height / 40));

  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(1.0, 1.0, 1.0);
  if (colourable) {
    renderer->AddActor(actor);
    renderer->AddActor2D(bar);
  }
  if (tornActor) renderer->AddActor(tornActor);
  renderer->AddActor2D(barTitle);
  renderer->AddActor2D(label);
  vtkCamera* cam = renderer->GetActiveCamera();
  if (camera.empty()) {
    double b[6];
    whole->GetBounds(b);  // torn cells too: what is left may be nothing
    const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
    // Isometric from (+x, −y, +z): for a ship (x forward, z up) from starboard, aft, above.
    cam->SetFocalPoint(c);
    cam->SetPosition(c[0] + 1.0, c[1] - 1.0, c[2] + 1.0);
    cam->SetViewUp(0.0, 0.0, 1.0);
    cam->ParallelProjectionOn();
    renderer->ResetCamera();
    cam->SetWindowCenter(0.0, -0.25);  // lift the model clear of the colour bar at the bottom
  } else {
    cam->SetPosition(camera[0], camera[1], camera[2]);
    cam->SetFocalPoint(camera[3], camera[4], camera[5]);
    cam->SetViewUp(camera[6], camera[7], camera[8]);
    renderer->ResetCameraClippingRange();
  }

  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  useDisplay(window);
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->AddRenderer(renderer);
  window->Render();
  savePng(window, pngPath);
}

void plotCurves(const std::vector<Curve>& curves, const std::string& title,
                const std::string& xTitle, const std::string& yTitle, int width, int height,
                const std::string& pngPath, bool logX, bool logY) {
  checkSize(width, height, pngPath);
  requireDisplay(pngPath);
  auto view = vtkSmartPointer<vtkContextView>::New();
  useDisplay(view->GetRenderWindow());
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(width, height);
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  view->GetScene()->AddItem(chart);
  chart->SetTitle(title);
  chart->GetTitleProperties()->SetFontSize(std::max(12, height / 40));
  chart->SetShowLegend(true);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(xTitle);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(yTitle);
  chart->GetAxis(vtkAxis::BOTTOM)->SetLogScale(logX);
  chart->GetAxis(vtkAxis::LEFT)->SetLogScale(logY);

  static const unsigned char palette[][3] = {{31, 119, 180},  {214, 39, 40},  {44, 160, 44},
                                             {148, 103, 189}, {255, 127, 14}, {23, 190, 207}};
  std::vector<vtkSmartPointer<vtkTable>> tables;  // the plots keep pointers, not copies
  int colour = 0;
  for (const Curve& c : curves) {
    if (c.t.empty()) continue;
    auto table = vtkSmartPointer<vtkTable>::New();
    auto x = vtkSmartPointer<vtkDoubleArray>::New();
    x->SetName("time");
    auto y = vtkSmartPointer<vtkDoubleArray>::New();
    y->SetName(c.name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(c.t.size()));
    for (std::size_t i = 0; i < c.t.size(); ++i) {
      table->SetValue(static_cast<vtkIdType>(i), 0, c.t[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, c.v[i]);
    }
    tables.push_back(table);
    vtkPlot* line = chart->AddPlot(c.markers ? vtkChart::POINTS : vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    line->SetLabel(c.name);
    line->SetWidth(2.0);
    if (auto* points = vtkPlotPoints::SafeDownCast(line); points != nullptr && c.markers) {
      points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
      points->SetMarkerSize(12.0);
    }
    if (c.reference) {
      line->SetColor(0, 0, 0, 255);
      line->GetPen()->SetLineType(vtkPen::DASH_LINE);
    } else {
      const unsigned char* p = palette[colour++ % 6];
      line->SetColor(p[0], p[1], p[2], 255);
    }
  }
  if (tables.empty()) throw Error(pngPath + ": nothing to plot (no samples)");
  // VTK fits the axes to the data exactly, which cuts markers on the border in half: pad.
  if (std::any_of(curves.begin(), curves.end(), [](const Curve& c) { return c.markers; })) {
    auto pad = [&](int axis, bool log, bool isX) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (const Curve& c : curves)
        for (double v : isX ? c.t : c.v) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      if (log && lo > 0.0) {
        const double f = std::max(1.15, std::pow(hi / lo, 0.08));
        lo /= f;
        hi *= f;
      } else {
        const double m = hi > lo ? 0.08 * (hi - lo) : std::max(1e-12, 0.1 * std::abs(lo));
        lo -= m;
        hi += m;
      }
      chart->GetAxis(axis)->SetBehavior(vtkAxis::FIXED);
      chart->GetAxis(axis)->SetUnscaledRange(lo, hi);
    };
    pad(vtkAxis::BOTTOM, logX, true);
    pad(vtkAxis::LEFT, logY, false);
  }
  view->GetRenderWindow()->Render();
  savePng(view->GetRenderWindow(), pngPath);
}

}  // namespace shiprk::post
