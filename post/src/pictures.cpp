// Pictures rendered off-screen with VTK: contours on the deformed shell, XY plots of histories.
//
// Debian's VTK 9.1 is built for X only (VTK_USE_X; no EGL or OSMesa render window), so an X
// server must exist even off-screen: display.cpp finds or starts one.
// Units in picture titles are in parentheses: VTK's built-in font draws '[' and '{' as '('.
#include <vtkActor2D.h>
#include <vtkAxesActor.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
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
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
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
#include <optional>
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

namespace {

/// Viridis (matplotlib's perceptually uniform map) at nine evenly spaced stops; linear in
/// between, which stays within a few levels of the 256-entry original.
constexpr unsigned char kViridis[9][3] = {{68, 1, 84},    {71, 45, 123},  {59, 82, 139},
                                          {44, 114, 142}, {33, 145, 140}, {40, 174, 128},
                                          {94, 201, 98},  {173, 220, 48}, {253, 231, 37}};

vtkSmartPointer<vtkLookupTable> colourTable(const std::string& map, const double range[2]) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetTableRange(range);
  if (map == "rainbow") {
    lut->SetHueRange(0.667, 0.0);  // blue (low) to red (high)
    lut->Build();
    return lut;
  }
  lut->Build();
  for (int i = 0; i < 256; ++i) {
    const double x = 8.0 * i / 255.0;
    const int k = std::min(7, static_cast<int>(x));
    const double f = x - k;
    double rgb[3];
    for (int c = 0; c < 3; ++c)
      rgb[c] = ((1.0 - f) * kViridis[k][c] + f * kViridis[k + 1][c]) / 255.0;
    lut->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  return lut;
}

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 add(const V3& a, const V3& b, double s = 1.0) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 unit(const V3& a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0.0 ? V3{a[0] / n, a[1] / n, a[2] / n} : V3{0.0, 0.0, 0.0};
}

/// The damaged spot in the reference configuration: the given one, else the particle of the
/// largest plastic strain, else the one of the largest displacement.
std::size_t focusParticle(const ParticleModel& model, const Frame& frame,
                          const std::optional<Vec3>& focus) {
  const std::size_t n = model.numParticles();
  std::size_t best = 0;
  if (focus) {
    double d2 = HUGE_VAL;
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = model.x[i] - (*focus)[0], dy = model.y[i] - (*focus)[1],
                   dz = model.z[i] - (*focus)[2];
      if (dx * dx + dy * dy + dz * dz < d2) d2 = dx * dx + dy * dy + dz * dz, best = i;
    }
    return best;
  }
  std::vector<double> score;
  try {
    score = particlePlasticStrain(model, frame);
  } catch (const Error&) {
  }
  if (score.size() != n || *std::max_element(score.begin(), score.end()) <= 0.0) {
    score.assign(n, 0.0);
    if (frame.displacement.size() == 3 * n)
      for (std::size_t i = 0; i < n; ++i)
        score[i] = dot({frame.displacement[3 * i], frame.displacement[3 * i + 1],
                        frame.displacement[3 * i + 2]},
                       {frame.displacement[3 * i], frame.displacement[3 * i + 1],
                        frame.displacement[3 * i + 2]});
  }
  return static_cast<std::size_t>(std::max_element(score.begin(), score.end()) - score.begin());
}

/// Where the default camera looks from (unit vector, focal point to camera). The load pushes the
/// damaged spot along its mean displacement û, so it came from −û: that side first, tilted
/// towards the old isometric direction so that the deformed shape shows; the other side where
/// less of the structure stands in front of the spot (a blast inside a closed cabin, seen
/// from inside, would show the opposite wall).
V3 viewDirection(vtkUnstructuredGrid* grid, const V3& spot, const V3& u, double radius) {
  // Mostly from starboard (−y), a little aft: a ship (x forward, z up) keeps its length across
  // the picture whether it is seen from above, below or the side.
  const V3 iso = unit({0.4, -1.0, 0.7});
  if (dot(u, u) <= 0.0) return iso;
  V3 p = sub(iso, add({0, 0, 0}, u, dot(iso, u)));
  if (dot(p, p) < 1e-6) p = cross(u, {0.0, 0.0, 1.0});
  if (dot(p, p) < 1e-6) p = cross(u, {1.0, 0.0, 0.0});
  p = unit(p);
  const V3 candidates[4] = {unit(add(add({0, 0, 0}, u, -1.0), p, 0.75)),
                            unit(add({0, 0, 0}, u, -1.0)), unit(add(u, p, 0.75)), u};
  V3 best = candidates[0];
  long fewest = -1;
  vtkPoints* pts = grid->GetPoints();
  for (const V3& v : candidates) {
    long inFront = 0;
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
      double x[3];
      pts->GetPoint(i, x);
      const V3 d = sub({x[0], x[1], x[2]}, spot);
      const double depth = dot(d, v);
      const V3 lateral = add(d, v, -depth);
      const double off = std::sqrt(dot(lateral, lateral));
      // In front and across the line of sight, not the spot's own surface seen obliquely
      // (up to 45°, where depth grows no faster than the distance across).
      inFront += off < radius && depth > off + 0.25 * radius;
    }
    if (fewest < 0 || inFront < fewest) fewest = inFront, best = v;
  }
  return best;
}

/// Round length (1, 2 or 5 × 10^k m) no longer than `most`.
double roundLength(double most) {
  const double decade = std::pow(10.0, std::floor(std::log10(most)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * decade <= most) return m * decade;
  return decade;
}

std::string lengthLabel(double metres) {
  std::ostringstream s;
  s << std::setprecision(3);
  if (metres >= 1.0)
    s << metres << " m";
  else
    s << metres * 1e3 << " mm";
  return s.str();
}

}  // namespace

// Layout of the default picture, in fractions of the window, so that nothing overlaps: the
// model in its band, the colour bar and its title below it, the triad bottom left, the scale
// bar bottom right, the time top left.
constexpr double kBandBottom = 0.22, kBandTop = 0.91, kBandLeft = 0.03, kBandRight = 0.97;

ContourView renderContour(const ParticleModel& model, const Frame& frame, const std::string& field,
                          int width, int height, const std::vector<double>& camera,
                          const std::string& pngPath, const ContourStyle& style) {
  checkSize(width, height, pngPath);
  if (!camera.empty() && camera.size() != 9)
    throw Error(pngPath + ": camera has " + std::to_string(camera.size()) +
                " values, expected 9: position (3), focal point (3), view up (3) [m]");
  if (style.colorMap != "viridis" && style.colorMap != "rainbow")
    throw Error(pngPath + ": colour map '" + style.colorMap + "', expected viridis or rainbow");
  requireDisplay(pngPath);
  vtkSmartPointer<vtkUnstructuredGrid> whole = shellGrid(model, frame);
  const Coloring color = chooseColoring(whole, field);  // adds derived arrays to every cell
  // Torn cells are drawn grey in place, so that a hole shows where it is and its values (the
  // largest plastic strains) still set the colour range.
  vtkSmartPointer<vtkUnstructuredGrid> grid = whole, torn;
  if (whole->GetCellData()->GetArray(fieldname::kEroded)) {
    grid = erodedOrNot(whole, false);
    torn = erodedOrNot(whole, true);
  }

  // Nothing left to colour (every stress point torn, or no finite value): VTK's range of no
  // values is its sentinel (1e299, −1e299), which must not become the colour scale.
  vtkDataArray* values = color.cell ? whole->GetCellData()->GetArray(color.array.c_str())
                                    : whole->GetPointData()->GetArray(color.array.c_str());
  ContourView view;
  double* range = view.range.data();
  range[0] = 0.0;
  range[1] = 1.0;
  bool colourable =
      grid->GetNumberOfCells() > 0 && values != nullptr && values->GetNumberOfTuples() > 0;
  if (colourable) {
    values->GetRange(range);
    colourable = std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] <= range[1];
  }
  if (colourable && field == "plastic_strain") range[1] = std::max(range[1], style.peak);
  if (colourable && !(range[1] > range[0]))
    range[1] = range[0] + std::max(1e-12, 1e-6 * std::abs(range[0]));
  view.colourable = colourable;

  vtkSmartPointer<vtkLookupTable> lut = colourTable(style.colorMap, range);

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
  actor->GetProperty()->SetAmbient(0.3);  // the colours stay readable on faces turned away
  actor->GetProperty()->SetDiffuse(0.7);
  withEdges(actor);

  vtkSmartPointer<vtkActor> tornActor;
  if (torn && torn->GetNumberOfCells() > 0) {
    auto tornMapper = vtkSmartPointer<vtkDataSetMapper>::New();
    tornMapper->SetInputData(torn);
    tornMapper->ScalarVisibilityOff();
    tornActor = vtkSmartPointer<vtkActor>::New();
    tornActor->SetMapper(tornMapper);
    tornActor->GetProperty()->SetColor(kTornGrey, kTornGrey, kTornGrey);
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
  bar->SetPosition(0.22, 0.02);
  bar->SetWidth(0.56);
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
  const vtkIdType nTorn = torn ? torn->GetNumberOfCells() : 0;
  if (!colourable) {
    titleText = nTorn > 0 && nTorn == whole->GetNumberOfCells()
                    ? "all " + std::to_string(nTorn) + " stress points torn (grey): no " +
                          color.title + " left to show"
                    : "no values of " + color.title + " to show";
  } else if (nTorn > 0) {
    titleText += ", torn cells grey";
  }
  barTitle->SetInput(titleText.c_str());
  barTitle->GetTextProperty()->SetColor(0.0, 0.0, 0.0);
  barTitle->GetTextProperty()->SetFontSize(fontSize);
  barTitle->GetTextProperty()->SetJustificationToCentered();
  barTitle->GetTextProperty()->SetVerticalJustificationToBottom();
  barTitle->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  barTitle->SetPosition(0.5, colourable ? 0.165 : 0.08);

  auto label = vtkSmartPointer<vtkTextActor>::New();
  std::ostringstream text;
  text << "t = " << std::setprecision(4) << 1e3 * frame.time << " ms";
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
  cam->ParallelProjectionOn();
  if (camera.empty()) {
    // Look at the damaged spot from the side the load came from, fit the whole structure
    // (torn cells too: what is left may be nothing) into the model band.
    double b[6];
    whole->GetBounds(b);
    const double diagonal =
        std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
                  (b[5] - b[4]) * (b[5] - b[4]));
    const std::size_t n = model.numParticles();
    const std::size_t f = focusParticle(model, frame, style.focus);
    const bool hasU = frame.displacement.size() == 3 * n;
    const V3 spot = {model.x[f] + (hasU ? frame.displacement[3 * f] : 0.0),
                     model.y[f] + (hasU ? frame.displacement[3 * f + 1] : 0.0),
                     model.z[f] + (hasU ? frame.displacement[3 * f + 2] : 0.0)};
    // û: mean displacement around the spot (a tenth of the structure's size).
    const double radius = std::max(0.1 * diagonal, 2.0 * model.nominalSpacing);
    V3 u{0.0, 0.0, 0.0};
    if (hasU)
      for (std::size_t i = 0; i < n; ++i) {
        const V3 d =
            sub({model.x[i], model.y[i], model.z[i]}, {model.x[f], model.y[f], model.z[f]});
        if (dot(d, d) < radius * radius)
          u = add(u, {frame.displacement[3 * i], frame.displacement[3 * i + 1],
                      frame.displacement[3 * i + 2]});
      }
    const V3 v = viewDirection(whole, spot, unit(u), radius);
    V3 up = std::abs(v[2]) < 0.95 ? V3{0.0, 0.0, 1.0} : V3{0.0, 1.0, 0.0};
    up = unit(add(up, v, -dot(up, v)));
    const V3 right = cross(up, v);  // the camera looks along −v: right = (−v) × up
    // Extent of the structure across the view.
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    vtkPoints* pts = whole->GetPoints();
    for (vtkIdType i = 0; i < whole->GetNumberOfPoints(); ++i) {
      double x[3];
      pts->GetPoint(i, x);
      const V3 p = {x[0], x[1], x[2]};
      const double a[2] = {dot(p, right), dot(p, up)};
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], a[k]), hi[k] = std::max(hi[k], a[k]);
    }
    const double aspect = static_cast<double>(width) / height;
    const double halfW = std::max(0.5 * (hi[0] - lo[0]), 1e-9),
                 halfH = std::max(0.5 * (hi[1] - lo[1]), 1e-9);
    // parallel scale = half the window height in m
    const double scale =
        std::max(halfH / (kBandTop - kBandBottom), halfW / (aspect * (kBandRight - kBandLeft)));
    const double centreUp = 0.5 * (lo[1] + hi[1]), centreRight = 0.5 * (lo[0] + hi[0]);
    // The band's centre lies above the window's: shift the focal point down by that much.
    const double bandShift = (kBandBottom + kBandTop - 1.0) * scale;
    const double depth = dot(spot, v);
    V3 focal = add(add(add({0, 0, 0}, right, centreRight), up, centreUp - bandShift), v, depth);
    cam->SetFocalPoint(focal.data());
    const V3 position = add(focal, v, diagonal + 1.0);
    cam->SetPosition(position.data());
    cam->SetViewUp(up.data());
    cam->SetParallelScale(scale);
    renderer->ResetCameraClippingRange(b);
  } else {
    cam->SetPosition(camera[0], camera[1], camera[2]);
    cam->SetFocalPoint(camera[3], camera[4], camera[5]);
    cam->SetViewUp(camera[6], camera[7], camera[8]);
    renderer->ResetCamera();
    cam->SetPosition(camera[0], camera[1], camera[2]);
    cam->SetFocalPoint(camera[3], camera[4], camera[5]);
    renderer->ResetCameraClippingRange();
  }
  cam->GetPosition(view.position.data());
  cam->GetFocalPoint(view.focal.data());
  cam->GetViewUp(view.up.data());
  view.parallelScale = cam->GetParallelScale();

  // Scale bar bottom right: a round length at most an eighth of the picture's width.
  const double metresPerPixel = 2.0 * view.parallelScale / height;
  const double barLength = roundLength(0.12 * width * metresPerPixel);
  const double pixels = barLength / metresPerPixel;
  const double x1 = 0.97 * width, x0 = x1 - pixels, y0 = 0.06 * height, tick = 0.012 * height;
  auto line = vtkSmartPointer<vtkPolyData>::New();
  auto linePoints = vtkSmartPointer<vtkPoints>::New();
  for (const auto& [x, y] : {std::pair{x0, y0 + tick}, {x0, y0}, {x1, y0}, {x1, y0 + tick}})
    linePoints->InsertNextPoint(x, y, 0.0);
  auto polyline = vtkSmartPointer<vtkCellArray>::New();
  polyline->InsertNextCell(4);
  for (vtkIdType i = 0; i < 4; ++i) polyline->InsertCellPoint(i);
  line->SetPoints(linePoints);
  line->SetLines(polyline);
  auto lineMapper = vtkSmartPointer<vtkPolyDataMapper2D>::New();
  lineMapper->SetInputData(line);
  auto scaleBar = vtkSmartPointer<vtkActor2D>::New();
  scaleBar->SetMapper(lineMapper);
  scaleBar->GetProperty()->SetColor(0.0, 0.0, 0.0);
  scaleBar->GetProperty()->SetLineWidth(2.0);
  auto scaleLabel = vtkSmartPointer<vtkTextActor>::New();
  scaleLabel->SetInput(lengthLabel(barLength).c_str());
  scaleLabel->GetTextProperty()->SetColor(0.0, 0.0, 0.0);
  scaleLabel->GetTextProperty()->SetFontSize(fontSize);
  scaleLabel->GetTextProperty()->SetJustificationToCentered();
  scaleLabel->GetTextProperty()->SetVerticalJustificationToBottom();
  scaleLabel->SetDisplayPosition(static_cast<int>(0.5 * (x0 + x1)),
                                 static_cast<int>(y0 + 1.5 * tick));
  renderer->AddActor2D(scaleBar);
  renderer->AddActor2D(scaleLabel);
  view.scaleBar = barLength;

  // Orientation triad bottom left, in a renderer of its own turned with the main camera.
  auto triadRenderer = vtkSmartPointer<vtkRenderer>::New();
  triadRenderer->SetLayer(1);
  triadRenderer->SetViewport(0.0, 0.0, 0.17, kBandBottom - 0.01);
  triadRenderer->InteractiveOff();
  auto axes = vtkSmartPointer<vtkAxesActor>::New();
  for (vtkCaptionActor2D* c : {axes->GetXAxisCaptionActor2D(), axes->GetYAxisCaptionActor2D(),
                               axes->GetZAxisCaptionActor2D()}) {
    c->GetCaptionTextProperty()->SetColor(0.0, 0.0, 0.0);
    c->GetCaptionTextProperty()->ShadowOff();
    c->GetCaptionTextProperty()->ItalicOff();
  }
  triadRenderer->AddActor(axes);
  vtkCamera* triadCam = triadRenderer->GetActiveCamera();
  double dop[3];
  cam->GetDirectionOfProjection(dop);
  triadCam->SetFocalPoint(0.0, 0.0, 0.0);
  triadCam->SetPosition(-5.0 * dop[0], -5.0 * dop[1], -5.0 * dop[2]);
  triadCam->SetViewUp(view.up.data());
  triadRenderer->ResetCamera();

  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  useDisplay(window);
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->SetNumberOfLayers(2);
  window->AddRenderer(renderer);
  window->AddRenderer(triadRenderer);
  window->Render();
  savePng(window, pngPath);
  return view;
}

PlotLayout plotCurves(const std::vector<Curve>& curves, const std::string& title,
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
  // Outside the plot area, right of it: a legend inside covers some curve, wherever it goes.
  chart->GetLegend()->SetInline(false);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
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
  PlotLayout layout;
  const int* p1 = chart->GetPoint1();
  const int* p2 = chart->GetPoint2();
  layout.plot = {float(p1[0]), float(p1[1]), float(p2[0]), float(p2[1])};
  const vtkRectf r = chart->GetLegend()->GetBoundingRect(view->GetContext());
  layout.legend = {r.GetX(), r.GetY(), r.GetX() + r.GetWidth(), r.GetY() + r.GetHeight()};
  return layout;
}

}  // namespace shiprk::post
