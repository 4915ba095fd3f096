// Off-screen pictures. This VTK renders through X only: without a display the post stage starts
// a private Xvfb (display.cpp); where none is installed these tests skip and say why.
#include <gtest/gtest.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "post_fixtures.hpp"
#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk {
namespace {

struct Picture {
  int width = 0, height = 0;
  double variance = 0.0;  ///< of the grey level (0…255)²
  int reddish = 0, bluish = 0;
  int yellow = 0;  ///< the top of viridis (shaded)
  int purple = 0;  ///< the bottom of viridis (shaded)
  int grey = 0;    ///< mid-grey pixels (neither white background nor black text)
};

/// The top tenth of viridis ((173, 220, 48) to (253, 231, 37)), shaded down to 60 %.
bool isViridisTop(double r, double g, double b) { return r > 100 && g > 130 && b < 0.45 * g; }
/// The torn cells' grey, shaded.
bool isTornGrey(double r, double g, double b) {
  return std::abs(r - g) < 6 && std::abs(g - b) < 6 && r > 70 && r < 200;
}

/// Counts the colours of a picture, leaving out the orientation triad's corner (its axes are
/// red, green, yellow and blue).
Picture readPng(const std::string& path) {
  auto r = vtkSmartPointer<vtkPNGReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  vtkImageData* img = r->GetOutput();
  Picture p;
  int dims[3];
  img->GetDimensions(dims);
  p.width = dims[0];
  p.height = dims[1];
  vtkDataArray* px = img->GetPointData()->GetScalars();
  if (!px) return p;
  const int nc = px->GetNumberOfComponents();
  double sum = 0.0, sum2 = 0.0;
  const vtkIdType n = px->GetNumberOfTuples();
  for (vtkIdType i = 0; i < n; ++i) {
    if (i % p.width < 0.17 * p.width && i / p.width < 0.22 * p.height) continue;
    const double r0 = px->GetComponent(i, 0), g = px->GetComponent(i, nc > 1 ? 1 : 0),
                 b = px->GetComponent(i, nc > 2 ? 2 : 0);
    const double grey = (r0 + g + b) / 3.0;
    sum += grey;
    sum2 += grey * grey;
    p.reddish += r0 > 150 && g < 90 && b < 90;
    p.bluish += b > 150 && r0 < 90 && g < 150;
    p.yellow += isViridisTop(r0, g, b);
    p.purple += r0 > 30 && r0 < 90 && g < 50 && b > 50 && b > r0;
    p.grey += std::abs(r0 - g) < 8 && std::abs(g - b) < 8 && r0 > 80 && r0 < 220;
  }
  p.variance = sum2 / n - (sum / n) * (sum / n);
  return p;
}

// A blank (one-colour) picture has variance 0; a white background with a coloured plate, axes or
// text has hundreds. 50 (a grey-level spread of about 7) separates the two with a wide margin.
constexpr double kMinVariance = 50.0;

class Pictures : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!post::canRender()) GTEST_SKIP() << post::renderDisplay().reason;
    model = test::makePlate(21, 11, 2.0, 1.0, 0.01);
    frame = test::makeFrame(model, 0.05, 0.1);
    dir = test::freshDir("png");
  }
  ParticleModel model;
  Frame frame;
  std::string dir;
};

TEST_F(Pictures, ContourHasTheRequestedSizeAndTheColourScale) {
  for (const char* field : {"plastic_strain", "mises", "displacement"}) {
    const std::string png = dir + "/" + field + ".png";
    post::renderContour(model, frame, field, 640, 400, {}, png);
    ASSERT_TRUE(std::filesystem::exists(png)) << field;
    const Picture p = readPng(png);
    EXPECT_EQ(p.width, 640) << field;
    EXPECT_EQ(p.height, 400) << field;
    EXPECT_GT(p.variance, kMinVariance) << field;
    // Viridis: the bump's peak is yellow, its rim purple, and the scalar bar has both.
    EXPECT_GT(p.yellow, 100) << field;
    EXPECT_GT(p.purple, 100) << field;
    EXPECT_EQ(p.reddish, 0) << field;  // no rainbow
  }
  // The old map on request.
  post::ContourStyle rainbow;
  rainbow.colorMap = "rainbow";
  post::renderContour(model, frame, "mises", 640, 400, {}, dir + "/rainbow.png", rainbow);
  const Picture r = readPng(dir + "/rainbow.png");
  EXPECT_GT(r.reddish, 100);
  EXPECT_GT(r.bluish, 100);
  rainbow.colorMap = "jet";
  EXPECT_THROW(post::renderContour(model, frame, "mises", 64, 64, {}, dir + "/x.png", rainbow),
               Error);
}

/// Display position (pixels from the bottom left) of world point x under the picture's camera.
std::array<double, 2> toDisplay(const post::ContourView& v, int width, int height,
                                const std::array<double, 3>& x) {
  auto cam = vtkSmartPointer<vtkCamera>::New();
  cam->ParallelProjectionOn();
  cam->SetPosition(v.position.data());
  cam->SetFocalPoint(v.focal.data());
  cam->SetViewUp(v.up.data());
  cam->SetParallelScale(v.parallelScale);
  vtkMatrix4x4* m = cam->GetCompositeProjectionTransformMatrix(double(width) / height, -1, 1);
  const double in[4] = {x[0], x[1], x[2], 1.0};
  double out[4];
  m->MultiplyPoint(in, out);
  return {0.5 * (out[0] / out[3] + 1.0) * width, 0.5 * (out[1] / out[3] + 1.0) * height};
}

// A plate with a damaged patch off-centre, its core torn: the default camera finds it, the
// picture shows it (top of the colour map around a grey core) where the camera projects it,
// and the colour range reaches the damage table's peak, which only the torn cells hold.
TEST_F(Pictures, DamagedPatchIsInThePictureWhereItProjects) {
  ParticleModel m = test::makePlate(41, 21, 2.0, 1.0, 0.01, test::steel(0.2));
  Frame f = test::makeFrame(m, 0.01, 0.1);
  const std::size_t nc = m.numCells();
  std::vector<std::size_t> patch;
  for (std::size_t c = 0; c < nc; ++c) {
    double cx = 0.0, cy = 0.0;
    const int n = m.cellOffset[c + 1] - m.cellOffset[c];
    for (int k = m.cellOffset[c]; k < m.cellOffset[c + 1]; ++k)
      cx += m.x[m.cellNodes[k]] / n, cy += m.y[m.cellNodes[k]] / n;
    f.plasticStrainMid[c] = f.plasticStrainMax[c] = 0.01;
    f.misesMax[c] = f.misesMid[c] = 2e8;
    if (cx > 1.35 && cx < 1.75 && cy > 0.15 && cy < 0.45) {
      patch.push_back(c);
      f.plasticStrainMid[c] = f.plasticStrainMax[c] = 0.29;  // carries stress: not torn
      if (cx > 1.5 && cx < 1.6 && cy > 0.25 && cy < 0.35)    // torn core
        f.plasticStrainMid[c] = f.plasticStrainMax[c] = 0.3, f.misesMax[c] = f.misesMid[c] = 0.0;
    }
  }
  f.particlePlasticStrainMax.clear();
  const std::vector<char> eroded = post::erodedCells(m, f);
  ASSERT_GT(std::count(eroded.begin(), eroded.end(), 1), 0);
  const std::vector<DamageRegion> damage = findDamageRegions(m, f, 0.1);
  ASSERT_EQ(damage.size(), 1u);
  EXPECT_NEAR(damage[0].peakPlasticStrain, 0.3, 1e-12);

  post::ContourStyle style;
  style.focus = damage[0].centroid;
  style.peak = damage[0].peakPlasticStrain;
  const int w = 800, h = 500;
  const std::string png = dir + "/patch.png";
  const post::ContourView view = post::renderContour(m, f, "plastic_strain", w, h, {}, png, style);
  ASSERT_TRUE(view.colourable);
  EXPECT_GE(view.range[1], damage[0].peakPlasticStrain);
  // Without the style too: the torn cells' values set the range.
  EXPECT_GE(post::renderContour(m, f, "plastic_strain", w, h, {}, dir + "/p2.png").range[1], 0.3);
  EXPECT_GT(view.scaleBar, 0.0);

  // The patch's projected box (deformed positions), inside the picture, above the colour bar.
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (std::size_t c : patch)
    for (int k = m.cellOffset[c]; k < m.cellOffset[c + 1]; ++k) {
      const int p = m.cellNodes[k];
      const auto d = toDisplay(view, w, h,
                               {m.x[p] + f.displacement[3 * p], m.y[p] + f.displacement[3 * p + 1],
                                m.z[p] + f.displacement[3 * p + 2]});
      for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], d[a]), hi[a] = std::max(hi[a], d[a]);
    }
  EXPECT_GT(lo[0], 0.0);
  EXPECT_LT(hi[0], w);
  EXPECT_GT(lo[1], 0.2 * h);   // clear of the colour bar, triad and scale bar
  EXPECT_LT(hi[1], 0.92 * h);  // and of the time
  // The whole plate is in the model's band too: nothing cropped, nothing under the bar.
  for (std::size_t p = 0; p < m.numParticles(); ++p) {
    const auto d = toDisplay(view, w, h,
                             {m.x[p] + f.displacement[3 * p], m.y[p] + f.displacement[3 * p + 1],
                              m.z[p] + f.displacement[3 * p + 2]});
    ASSERT_GT(d[0], 0.0) << p;
    ASSERT_LT(d[0], w) << p;
    ASSERT_GT(d[1], 0.2 * h) << p;
    ASSERT_LT(d[1], 0.92 * h) << p;
  }

  // Yellow and grey pixels between the bottom band and the time (whose anti-aliased text is
  // grey): in the patch's projected box.
  auto r = vtkSmartPointer<vtkPNGReader>::New();
  r->SetFileName(png.c_str());
  r->Update();
  vtkDataArray* px = r->GetOutput()->GetPointData()->GetScalars();
  int inside = 0, outside = 0, grey = 0;
  const double margin = 4.0;
  for (int y = static_cast<int>(0.21 * h); y < 0.92 * h; ++y)
    for (int x = 0; x < w; ++x) {
      const vtkIdType i = static_cast<vtkIdType>(y) * w + x;
      auto greyAt = [&](vtkIdType j) {
        return isTornGrey(px->GetComponent(j, 0), px->GetComponent(j, 1), px->GetComponent(j, 2));
      };
      const bool top =
          isViridisTop(px->GetComponent(i, 0), px->GetComponent(i, 1), px->GetComponent(i, 2));
      // Grey inside a grey area: the anti-aliased outline of the plate is grey too, but one
      // pixel wide.
      const bool torn = x >= 2 && x + 2 < w && greyAt(i) && greyAt(i - 2) && greyAt(i + 2) &&
                        greyAt(i - 2 * w) && greyAt(i + 2 * w);
      if (!top && !torn) continue;
      const bool in =
          x > lo[0] - margin && x < hi[0] + margin && y > lo[1] - margin && y < hi[1] + margin;
      (in ? inside : outside) += 1;

      grey += torn && in;
    }
  const double boxArea = (hi[0] - lo[0]) * (hi[1] - lo[1]);
  EXPECT_GT(inside, 0.3 * boxArea)
      << "box " << lo[0] << " " << lo[1] << " " << hi[0] << " " << hi[1];
  EXPECT_GT(grey, 20);
  EXPECT_LT(outside, 0.05 * inside);
}

TEST_F(Pictures, ContourWithAGivenCamera) {
  const std::string png = dir + "/top.png";
  post::renderContour(model, frame, "plastic_strain", 300, 200,
                      {1.0, 0.5, 5.0, 1.0, 0.5, 0.0, 0.0, 1.0, 0.0}, png);
  const Picture p = readPng(png);
  EXPECT_EQ(p.width, 300);
  EXPECT_EQ(p.height, 200);
  EXPECT_GT(p.variance, kMinVariance);
}

TEST_F(Pictures, BadRequestsAreErrors) {
  EXPECT_THROW(post::renderContour(model, frame, "colour", 300, 200, {}, dir + "/x.png"), Error);
  EXPECT_THROW(post::renderContour(model, frame, "mises", 300, 200, {1, 2, 3}, dir + "/x.png"),
               Error);
  EXPECT_THROW(post::renderContour(model, frame, "mises", 0, 200, {}, dir + "/x.png"), Error);
}

TEST_F(Pictures, HistoryPlotWithReferenceCurve) {
  std::vector<post::Curve> curves(2);
  curves[0].name = "uz";
  curves[1].name = "reference";
  curves[1].reference = true;
  for (int s = 0; s <= 100; ++s) {
    const double t = 1e-4 * s;
    curves[0].t.push_back(t);
    curves[0].v.push_back(0.01 * std::sin(300.0 * t));
    curves[1].t.push_back(t + 5e-5);
    curves[1].v.push_back(0.011 * std::sin(300.0 * t));
  }
  const std::string png = dir + "/gauge.png";
  const post::PlotLayout layout =
      post::plotCurves(curves, "gauge centre", "time (s)", "displacement (m)", 500, 350, png);
  // The legend stands right of the plot area, clear of the curves, inside the picture.
  EXPECT_GT(layout.plot[2] - layout.plot[0], 200.0);
  EXPECT_GE(layout.legend[0], layout.plot[2]);
  EXPECT_LE(layout.legend[2], 500.0);
  EXPECT_GT(layout.legend[3] - layout.legend[1], 10.0);
  const Picture p = readPng(png);
  EXPECT_EQ(p.width, 500);
  EXPECT_EQ(p.height, 350);
  EXPECT_GT(p.variance, kMinVariance);
  EXPECT_THROW(post::plotCurves({}, "empty", "t", "v", 500, 350, dir + "/empty.png"), Error);
}

// Every stress point torn: nothing is left to colour. The picture shows the torn plate in grey
// and says so, with no colour scale (VTK's range of no values is ±1e299, which the scale used
// to show).
TEST_F(Pictures, FullyTornPlateIsGreyWithoutAColourScale) {
  ParticleModel torn = test::makePlate(21, 11, 2.0, 1.0, 0.01, test::steel(0.2));
  Frame f = test::makeFrame(torn, 0.05, 0.1);
  f.plasticStrainMid.assign(torn.numCells(), 0.3);
  f.misesMax.assign(torn.numCells(), 0.0);
  const std::vector<char> eroded = post::erodedCells(torn, f);
  ASSERT_EQ(std::count(eroded.begin(), eroded.end(), 1), static_cast<long>(torn.numCells()));
  for (const char* field : {"plastic_strain", "mises", "displacement"}) {
    const std::string png = dir + "/torn_" + field + ".png";
    post::renderContour(torn, f, field, 640, 400, {}, png);
    const Picture p = readPng(png);
    EXPECT_GT(p.grey, 640 * 400 / 20) << field;  // the plate, drawn grey
    EXPECT_EQ(p.reddish, 0) << field;            // no colour scale
    EXPECT_EQ(p.bluish, 0) << field;
  }
  // Partly torn: the rest is coloured as usual, the torn cells grey.
  f.plasticStrainMid.assign(torn.numCells(), 0.05);
  f.misesMax.assign(torn.numCells(), 2e8);
  for (std::size_t c = 0; c < torn.numCells() / 2; ++c)
    f.plasticStrainMid[c] = 0.3, f.misesMax[c] = 0;
  const std::string half = dir + "/half_torn.png";
  post::renderContour(torn, f, "mises", 640, 400, {}, half);
  const Picture h = readPng(half);
  EXPECT_GT(h.yellow + h.purple, 100);
  EXPECT_GT(h.grey, 640 * 400 / 50);
}

// VTK aborts the process on a DISPLAY it cannot connect to: the probe says why first.
TEST(PicturesDisplay, UnreachableDisplayIsNamed) {
  const std::string problem = post::displayProblem(":731");  // no X server listens there
  EXPECT_NE(problem.find(":731"), std::string::npos) << problem;
  EXPECT_NE(problem.find("not reachable"), std::string::npos) << problem;
}

}  // namespace
}  // namespace shiprk
