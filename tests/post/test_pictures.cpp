// Off-screen pictures. This VTK renders through X only: without a display the post stage starts
// a private Xvfb (display.cpp); where none is installed these tests skip and say why.
#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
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
  int grey = 0;  ///< mid-grey pixels (neither white background nor black text)
};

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
    const double r0 = px->GetComponent(i, 0), g = px->GetComponent(i, nc > 1 ? 1 : 0),
                 b = px->GetComponent(i, nc > 2 ? 2 : 0);
    const double grey = (r0 + g + b) / 3.0;
    sum += grey;
    sum2 += grey * grey;
    p.reddish += r0 > 150 && g < 90 && b < 90;
    p.bluish += b > 150 && r0 < 90 && g < 150;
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
    // The blue-to-red scale: the bump's peak is red, its rim blue, and the scalar bar has both.
    EXPECT_GT(p.reddish, 100) << field;
    EXPECT_GT(p.bluish, 100) << field;
  }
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
  post::plotCurves(curves, "gauge centre", "time (s)", "displacement (m)", 500, 350, png);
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
  // Partly torn: the rest is coloured as usual, the torn cells are holes.
  f.plasticStrainMid.assign(torn.numCells(), 0.05);
  f.misesMax.assign(torn.numCells(), 2e8);
  for (std::size_t c = 0; c < torn.numCells() / 2; ++c)
    f.plasticStrainMid[c] = 0.3, f.misesMax[c] = 0;
  const std::string half = dir + "/half_torn.png";
  post::renderContour(torn, f, "mises", 640, 400, {}, half);
  const Picture h = readPng(half);
  EXPECT_GT(h.reddish + h.bluish, 100);
}

// VTK aborts the process on a DISPLAY it cannot connect to: the probe says why first.
TEST(PicturesDisplay, UnreachableDisplayIsNamed) {
  const std::string problem = post::displayProblem(":731");  // no X server listens there
  EXPECT_NE(problem.find(":731"), std::string::npos) << problem;
  EXPECT_NE(problem.find("not reachable"), std::string::npos) << problem;
}

}  // namespace
}  // namespace shiprk
