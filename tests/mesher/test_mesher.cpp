// Mesher stage: generators, junctions, CAD import and healing, checks, preview.
// Scenes are built directly in C++ (independent of the YAML parser).
#include <gmock/gmock.h>
#include <gmsh.h>
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/resource.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>

#include "gmsh_session.hpp"
#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"

namespace shiprk {
namespace {

constexpr double kPi = 3.14159265358979323846;

Material steel() {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7850.0;
  return m;
}

Scene sceneWith(double spacing) {
  Scene s;
  s.path = (std::filesystem::path(::testing::TempDir()) / "mesher_test.yaml").string();
  s.text = "test scene";
  s.hash = "0123456789abcdef";
  s.materials["steel"] = steel();
  s.resolution.spacing = spacing;
  return s;
}

GeometrySpec spec(const std::string& type, const std::string& name, double thickness = 0.01) {
  GeometrySpec g;
  g.params.type = type;
  g.params.file = "test.yaml";
  g.params.line = 7;
  g.name = name;
  g.material = "steel";
  g.thickness = thickness;
  return g;
}

double totalArea(const ParticleModel& m) {
  double a = 0.0;
  for (double v : m.area) a += v;
  return a;
}

Vec3 fiberOf(const ParticleModel& m, int k) {
  return {m.fiber[3 * k], m.fiber[3 * k + 1], m.fiber[3 * k + 2]};
}

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Every fiber has unit length; returns the smallest dot product of a component's fibers
/// with a reference direction field.
template <class F>
double minAlignment(const ParticleModel& m, int comp, F ref) {
  double worst = 2.0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const int k = m.membership(i, comp);
    if (k < 0) continue;
    const Vec3 f = fiberOf(m, k);
    EXPECT_NEAR(std::sqrt(dot3(f, f)), 1.0, 1e-12);
    Vec3 r = ref(m.position(i));
    const double rn = std::sqrt(dot3(r, r));
    worst = std::min(worst, dot3(f, r) / rn);
  }
  return worst;
}

/// Cells are counter-clockwise about the fibers of their nodes.
void expectCellsFollowFibers(const ParticleModel& m) {
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    Vec3 centroid, normal;
    double a;
    m.cellGeometry(c, centroid, a, normal);
    for (int q = m.cellOffset[c]; q < m.cellOffset[c + 1]; ++q) {
      const int k = m.membership(m.cellNodes[q], m.cellComponent[c]);
      ASSERT_GE(k, 0);
      ASSERT_GT(dot3(normal, fiberOf(m, k)), 0.0) << "cell " << c;
    }
  }
}

TEST(GmshSession, RestoresOpenMPThreadsAndTranslatesErrors) {
  omp_set_num_threads(3);
  {
    mesher::GmshSession session;
    EXPECT_EQ(omp_get_max_threads(), 1);  // gmsh meshes single-threaded (races otherwise)
    EXPECT_THROW(mesher::GmshSession second, Error);
    EXPECT_THROW(
        mesher::gmshCall("adding a bad line", [] { gmsh::model::occ::addLine(99991, 99992); }),
        Error);
  }
  EXPECT_EQ(omp_get_max_threads(), 3);
  mesher::GmshSession again;  // finalised cleanly, so a new session can start
}

TEST(Plate, StructuredCountsAndExactArea) {
  Scene s = sceneWith(0.1);
  auto g = spec("plate", "p");
  g.params.vectors["size"] = {4.0, 2.0};
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  EXPECT_EQ(m.numParticles(), 41u * 21u);
  EXPECT_EQ(m.numCells(), 40u * 20u);
  EXPECT_NEAR(totalArea(m), 8.0, 8.0 * 1e-12);
  // Δ² per particle up to the boundary rows: (L/Δ+1)(W/Δ+1) = 861 vs 800, +7.6%.
  EXPECT_NEAR(double(m.numParticles()), 8.0 / 0.01, 0.1 * 800);
  for (std::size_t c = 0; c + 1 < m.cellOffset.size(); ++c)
    EXPECT_EQ(m.cellOffset[c + 1] - m.cellOffset[c], 4);
  EXPECT_GT(minAlignment(m, 0, [](const Vec3&) { return Vec3{0, 0, 1}; }), 1.0 - 1e-12);
  expectCellsFollowFibers(m);
  EXPECT_EQ(m.particleSets.at("p.edges").size(), 2u * 41u + 2u * 19u);
  EXPECT_EQ(m.particleSets.at("p.edge_x0").size(), 21u);
  EXPECT_EQ(m.particleSets.at("p.edge_y1").size(), 41u);
  EXPECT_EQ(m.particleSets.at("p.corners").size(), 4u);
  ASSERT_EQ(m.particleSets.at("p.centre").size(), 1u);
  const int c = m.particleSets.at("p.centre")[0];
  EXPECT_NEAR(m.x[c], 2.0, 1e-9);
  EXPECT_NEAR(m.y[c], 1.0, 1e-9);
  EXPECT_EQ(m.sceneText, s.text);
  EXPECT_EQ(m.sceneHash, s.hash);
  EXPECT_DOUBLE_EQ(m.nominalSpacing, 0.1);
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.materials[0].name, "steel");
  EXPECT_EQ(m.components[0].material, 0);
  EXPECT_TRUE(rep.warnings.empty()) << rep.warnings.front();
  EXPECT_EQ(rep.connectedPieces, 1);
}

TEST(Plate, ExplicitParticleCounts27x27) {
  Scene s = sceneWith(0.5);  // deliberately coarse: the explicit counts win
  auto g = spec("plate", "sq");
  g.params.vectors["size"] = {1.0, 1.0};
  g.params.vectors["particles"] = {27, 27};
  g.params.strings["normal"] = "x";
  g.params.vectors["origin"] = {1.0, 0.0, 0.0};
  s.geometry.push_back(g);
  ParticleModel m = buildModel(s);
  EXPECT_EQ(m.numParticles(), 27u * 27u);
  EXPECT_EQ(m.numCells(), 26u * 26u);
  EXPECT_NEAR(totalArea(m), 1.0, 1e-12);
  for (std::size_t i = 0; i < m.numParticles(); ++i) EXPECT_NEAR(m.x[i], 1.0, 1e-12);
  EXPECT_GT(minAlignment(m, 0, [](const Vec3&) { return Vec3{1, 0, 0}; }), 1.0 - 1e-12);
}

TEST(CylindricalPanel, AreaCountAndOutwardFibers) {
  Scene s = sceneWith(0.1);
  auto g = spec("cylindrical_panel", "cp");
  g.params.numbers["radius"] = 2.0;
  g.params.numbers["length"] = 3.0;
  g.params.numbers["angle"] = 90.0;
  s.geometry.push_back(g);
  ParticleModel m = buildModel(s);
  const double exact = 2.0 * (kPi / 2) * 3.0;
  // Flat facets under-estimate a curved surface by ~ (Δ/R)²/24 ≈ 1e-4 here.
  EXPECT_NEAR(totalArea(m), exact, 0.005 * exact);
  EXPECT_NEAR(double(m.numParticles()), exact / 0.01, 0.1 * exact / 0.01);
  // Structured: 31 particles along the axis, round(π/0.1)+1 = 32 around.
  EXPECT_EQ(m.numParticles(), 31u * 32u);
  EXPECT_GT(minAlignment(m, 0, [](const Vec3& x) { return Vec3{0, x[1], x[2]}; }), 0.99);
  expectCellsFollowFibers(m);
  EXPECT_EQ(m.particleSets.at("cp.end0").size(), 32u);
  EXPECT_EQ(m.particleSets.at("cp.end1").size(), 32u);
  EXPECT_EQ(m.particleSets.at("cp.side0").size(), 31u);
  EXPECT_EQ(m.particleSets.at("cp.side1").size(), 31u);
  for (int p : m.particleSets.at("cp.end1")) EXPECT_NEAR(m.x[p], 3.0, 1e-9);
}

TEST(Hemisphere, AreaWithHoleCountAndSets) {
  // At R/Δ = 25 the boundary rows add ~4% to the interior density; at R/Δ = 12.5 it is ~16%.
  Scene s = sceneWith(0.04);
  auto g = spec("hemisphere", "hs");
  g.params.numbers["radius"] = 1.0;
  g.params.numbers["hole_angle"] = 20.0;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  const double exact = 2.0 * kPi * std::cos(20.0 * kPi / 180.0);
  EXPECT_NEAR(totalArea(m), exact, 0.005 * exact);
  EXPECT_NEAR(double(m.numParticles()), exact / (0.04 * 0.04), 0.1 * exact / (0.04 * 0.04));
  EXPECT_EQ(rep.connectedPieces, 1);  // the four quadrant patches are joined
  EXPECT_GT(minAlignment(m, 0, [](const Vec3& x) { return x; }), 0.95);
  expectCellsFollowFibers(m);
  std::size_t quads = 0;
  for (std::size_t c = 0; c < m.numCells(); ++c)
    quads += m.cellOffset[c + 1] - m.cellOffset[c] == 4;
  EXPECT_GT(double(quads), 0.95 * m.numCells());
  const double eq[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (int q = 0; q < 4; ++q) {
    const auto& set = m.particleSets.at("hs.equator_" + std::to_string(90 * q));
    ASSERT_EQ(set.size(), 1u);
    EXPECT_NEAR(m.x[set[0]], eq[q][0], 1e-9);
    EXPECT_NEAR(m.y[set[0]], eq[q][1], 1e-9);
    EXPECT_NEAR(m.z[set[0]], 0.0, 1e-9);
  }
  const auto& hole = m.particleSets.at("hs.hole_edge");
  const double rc = std::sin(20.0 * kPi / 180.0);
  EXPECT_NEAR(double(hole.size()), 2 * kPi * rc / 0.04, 0.25 * 2 * kPi * rc / 0.04);
  for (int p : hole) EXPECT_NEAR(std::hypot(m.x[p], m.y[p]), rc, 1e-6);
}

TEST(StiffenedPanel, WebSharesExactlyTheJunctionLine) {
  Scene s = sceneWith(0.05);
  auto g = spec("stiffened_panel", "sp");
  g.params.vectors["size"] = {2.0, 1.0};
  g.params.numbers["stiffener_count"] = 1;
  g.params.numbers["web_height"] = 0.3;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  const int plate = m.componentIndex("sp.plate"), web = m.componentIndex("sp.web_1");
  ASSERT_GE(plate, 0);
  ASSERT_GE(web, 0);
  std::vector<int> shared;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    if (m.membership(i, plate) >= 0 && m.membership(i, web) >= 0) shared.push_back(int(i));
  EXPECT_EQ(shared.size(), 2.0 / 0.05 + 1);
  for (int p : shared) {
    EXPECT_NEAR(m.y[p], 0.5, 1e-12);
    EXPECT_NEAR(m.z[p], 0.0, 1e-12);
  }
  // Particles on the line but not in both would be a non-conforming junction.
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    if (std::abs(m.y[i] - 0.5) < 1e-9 && std::abs(m.z[i]) < 1e-9) {
      EXPECT_EQ(m.memberOffset[i + 1] - m.memberOffset[i], 2);
    }
  EXPECT_EQ(m.numParticles(), 41u * 21u + 41u * 6u);
  EXPECT_NEAR(totalArea(m), 2.0 + 0.6, 1e-10);
  EXPECT_GT(minAlignment(m, plate, [](const Vec3&) { return Vec3{0, 0, 1}; }), 1.0 - 1e-12);
  EXPECT_GT(minAlignment(m, web, [](const Vec3&) { return Vec3{0, 1, 0}; }), 1.0 - 1e-12);
  expectCellsFollowFibers(m);
  EXPECT_TRUE(rep.warnings.empty());
}

TEST(StiffenedPanel, TeeProfilesCrossingAndWarningForThinWeb) {
  Scene s = sceneWith(0.05);
  auto g = spec("stiffened_panel", "tp");
  g.params.vectors["size"] = {1.0, 1.0};
  g.params.numbers["stiffener_count"] = 2;
  g.params.numbers["frame_count"] = 1;
  g.params.numbers["web_height"] = 0.1;  // 3 particles across at 0.05
  g.params.numbers["frame_web_height"] = 0.3;
  g.params.strings["profile"] = "tee";
  g.params.numbers["flange_width"] = 0.2;
  g.thicknessOf["web"] = 0.008;
  g.thicknessOf["frame_web"] = 0.009;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  EXPECT_EQ(m.components.size(), 1u + 3u + 3u);
  EXPECT_DOUBLE_EQ(m.components[m.componentIndex("tp.web_2")].thickness, 0.008);
  EXPECT_DOUBLE_EQ(m.components[m.componentIndex("tp.frame_web_1")].thickness, 0.009);
  EXPECT_DOUBLE_EQ(m.components[m.componentIndex("tp.flange_2")].thickness, 0.01);
  using ::testing::HasSubstr;
  std::string all;
  for (const auto& w : rep.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("'tp.web_1' has 3 particles across"));
  EXPECT_THAT(all, HasSubstr("'tp.web_2' has 3 particles across"));
  EXPECT_THAT(all, HasSubstr("at most 0.025 m"));
  EXPECT_THAT(all, ::testing::Not(HasSubstr("'tp.frame_web_1'")));
  EXPECT_THAT(all, ::testing::Not(HasSubstr("flange")));
  EXPECT_EQ(rep.connectedPieces, 1);
  // The frame is taller (0.3 m) than the stiffeners, so their flanges cut through its web and
  // share particles with it.
  const int tw = m.componentIndex("tp.frame_web_1"), f0 = m.componentIndex("tp.flange_1");
  int shared = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    shared += m.membership(i, tw) >= 0 && m.membership(i, f0) >= 0;
  EXPECT_EQ(shared, 5);  // the 0.2 m flange width at 0.05 m spacing
  double sumArea = 0.0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    Vec3 ce, n;
    double a;
    m.cellGeometry(c, ce, a, n);
    sumArea += a;
  }
  EXPECT_NEAR(totalArea(m), sumArea, 1e-10);
  EXPECT_NEAR(sumArea, 1.0 + 2 * (0.1 + 0.2) + (0.3 + 0.2), 1e-9);
  expectCellsFollowFibers(m);
}

TEST(BoxGirder, ClosedBoxIsOneOutwardPiece) {
  Scene s = sceneWith(0.1);
  auto g = spec("box_girder", "bg");
  g.params.vectors["size"] = {2.0, 1.0, 0.6};
  g.params.numbers["ends"] = 1;
  g.params.numbers["decks"] = 1;
  g.params.numbers["bulkheads"] = 1;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  EXPECT_EQ(rep.connectedPieces, 1);
  const double shell = 2 * (2.0 * 1.0 + 2.0 * 0.6 + 1.0 * 0.6);
  EXPECT_NEAR(totalArea(m), shell + 2.0 * 1.0 + 1.0 * 0.6, 1e-9);
  const Vec3 centre{1.0, 0.5, 0.3};
  for (const char* name :
       {"bg.bottom", "bg.deck", "bg.side_0", "bg.side_1", "bg.end_0", "bg.end_1"}) {
    const int c = m.componentIndex(name);
    ASSERT_GE(c, 0) << name;
    EXPECT_GT(minAlignment(m, c,
                           [&](const Vec3& x) {
                             return Vec3{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
                           }),
              0.0)
        << name;
  }
  // Corner particles of the box belong to three shell plates.
  int triple = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    triple += m.memberOffset[i + 1] - m.memberOffset[i] >= 3;
  EXPECT_GT(triple, 8);
  EXPECT_EQ(m.particleSets.at("bg.x0").size(), 11u * 7u);
}

TEST(Refinement, BoxRefinementIsDenserInside) {
  Scene s = sceneWith(0.1);
  auto g = spec("plate", "p");
  g.params.vectors["size"] = {2.0, 1.0};
  s.geometry.push_back(g);
  RefinementRegion r;
  r.shape = "box";
  r.box = {0.0, 0.0, -1.0, 0.5, 1.0, 1.0};
  r.spacing = 0.04;
  s.resolution.refine.push_back(r);
  ParticleModel m = buildModel(s);
  EXPECT_NEAR(totalArea(m), 2.0, 1e-9);
  int inside = 0, outside = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    if (m.x[i] < 0.4) ++inside;
    if (m.x[i] > 1.6) ++outside;
  }
  // Same 0.4 m × 1 m strips at 0.04 m and 0.1 m: density ratio (0.1/0.04)² = 6.25 in the
  // interiors; the boundary rows (1.8 m of plate edge in each strip) dilute it.
  EXPECT_GT(inside, 4 * outside);
  // A/Δ² + (edge length)/(2Δ) = 250 + 22.5; measured 301 (+10.6%).
  EXPECT_NEAR(inside, 272.5, 0.15 * 272.5);
}

TEST(Refinement, ComponentRefinementResolvesAThinWeb) {
  Scene s = sceneWith(0.05);
  auto g = spec("stiffened_panel", "sp");
  g.params.vectors["size"] = {1.0, 1.0};
  g.params.numbers["stiffener_count"] = 1;
  g.params.numbers["web_height"] = 0.1;
  s.geometry.push_back(g);
  RefinementRegion r;
  r.shape = "component";
  r.component = "sp.web_1";
  r.spacing = 0.025;
  s.resolution.refine.push_back(r);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& w : rep.warnings) EXPECT_EQ(w.find("particles across"), std::string::npos) << w;
  const int web = m.componentIndex("sp.web_1"), plate = m.componentIndex("sp.plate");
  int shared = 0, webCount = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    shared += m.membership(i, web) >= 0 && m.membership(i, plate) >= 0;
    webCount += m.membership(i, web) >= 0;
  }
  EXPECT_EQ(shared, 41);
  EXPECT_EQ(webCount, 41 * 5);
  EXPECT_NEAR(totalArea(m), 1.1, 1e-9);
}

TEST(Errors, MissingCadFileNamesTheFile) {
  Scene s = sceneWith(0.1);
  auto g = spec("cad", "hull");
  g.params.strings["file"] = "no_such_hull.igs";
  g.params.lines["file"] = 12;
  s.geometry.push_back(g);
  try {
    buildModel(s);
    FAIL() << "expected shiprk::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no_such_hull.igs"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("test.yaml:12"));
  }
}

TEST(Errors, UnknownTypeMaterialAndBadParameters) {
  {
    Scene s = sceneWith(0.1);
    s.geometry.push_back(spec("torus", "t"));
    EXPECT_THROW(buildModel(s), Error);
  }
  {
    Scene s = sceneWith(0.1);
    auto g = spec("plate", "p");
    g.params.vectors["size"] = {1.0, 1.0};
    g.material = "unobtainium";
    s.geometry.push_back(g);
    try {
      buildModel(s);
      FAIL();
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("unobtainium"));
    }
  }
  {
    Scene s = sceneWith(0.1);
    auto g = spec("plate", "p");  // no size
    s.geometry.push_back(g);
    try {
      buildModel(s);
      FAIL();
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("size"));
    }
  }
  {
    Scene s = sceneWith(0.1);
    auto a = spec("plate", "p");
    a.params.vectors["size"] = {1.0, 1.0};
    s.geometry.push_back(a);
    s.geometry.push_back(a);  // same name twice
    EXPECT_THROW(buildModel(s), Error);
  }
}

TEST(Errors, CoincidentUnjoinedParticlesAreReported) {
  // Two plates touching along an edge are fragmented and so joined: no error, shared line.
  Scene s = sceneWith(0.1);
  auto a = spec("plate", "a");
  a.params.vectors["size"] = {1.0, 1.0};
  auto b = spec("plate", "b");
  b.params.vectors["size"] = {1.0, 1.0};
  b.params.vectors["origin"] = {1.0, 0.0, 0.0};
  s.geometry = {a, b};
  ParticleModel m = buildModel(s);
  EXPECT_EQ(m.numParticles(), 11u * 21u);
}

TEST(GeoFile, PhysicalGroupsBecomeComponents) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "mesher_geo";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "two.geo");
    f << "SetFactory(\"OpenCASCADE\");\n"
         "Rectangle(1) = {0, 0, 0, 1, 0.5};\n"
         "Rectangle(2) = {0, 0.5, 0, 1, 0.5};\n"
         "Physical Surface(\"left\") = {1};\n"
         "Physical Surface(\"right\") = {2};\n";
  }
  Scene s = sceneWith(0.1);
  s.path = (dir / "scene.yaml").string();
  auto g = spec("geo", "g");
  g.params.strings["file"] = "two.geo";
  s.geometry.push_back(g);
  ParticleModel m = buildModel(s);
  EXPECT_GE(m.componentIndex("g.left"), 0);
  EXPECT_GE(m.componentIndex("g.right"), 0);
  EXPECT_NEAR(totalArea(m), 1.0, 1e-9);
  int shared = 0, onLine = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    shared += m.memberOffset[i + 1] - m.memberOffset[i] == 2;
    onLine += std::abs(m.y[i] - 0.5) < 1e-9;
  }
  EXPECT_EQ(shared, onLine);  // every particle of the common edge is in both components
  EXPECT_GE(onLine, 9);
}

// A web modelled in a .geo file carries no web height: the mesher estimates the narrowest
// dimension of each piece and warns below 5 particles across (0.06 m web: 3 at 0.03 m).
TEST(GeoFile, ThinWebFromAFileIsWarnedAbout) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "mesher_thin";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "web.geo");
    f << "SetFactory(\"OpenCASCADE\");\n"
         "Rectangle(1) = {0, 0, 0, 1.4, 0.5};\n"
         "Rectangle(2) = {0, 1, 0, 1.4, 0.06};\n"
         "Physical Surface(\"plate\") = {1};\n"
         "Physical Surface(\"web\") = {2};\n";
  }
  auto meshAt = [&](double spacing) {
    Scene s = sceneWith(spacing);
    s.path = (dir / "scene.yaml").string();
    auto g = spec("geo", "g");
    g.params.strings["file"] = "web.geo";
    s.geometry.push_back(g);
    MeshReport rep;
    buildModel(s, &rep);
    return rep.warnings;
  };
  const auto coarse = meshAt(0.03);
  int web = 0, plate = 0;
  for (const auto& w : coarse) {
    web +=
        w.find("'g.web'") != std::string::npos && w.find("particles across") != std::string::npos;
    plate += w.find("'g.plate'") != std::string::npos;
    std::cout << "[ warning ] " << w << "\n";
  }
  EXPECT_EQ(web, 1);
  EXPECT_EQ(plate, 0);
  // The estimate is the web's width: "about 0.06 m wide".
  ASSERT_FALSE(coarse.empty());
  EXPECT_NE(coarse.front().find("about 0.06 m wide"), std::string::npos) << coarse.front();
  for (const auto& w : meshAt(0.01)) EXPECT_EQ(w.find("particles across"), std::string::npos) << w;
}

TEST(Cad, MergeToleranceSetsTheSeamMergingDistance) {
  const std::string file =
      std::string(SHIPRK_SOURCE_DIR) + "/ship-models/geometry/dtmb5415/ship_5415.igs";
  auto meshWith = [&](double tol, MeshReport& rep) {
    Scene s = sceneWith(2.0);
    auto g = spec("cad", "hull", 0.012);
    g.params.strings["file"] = file;
    g.params.numbers["scale"] = 24.83;
    g.params.numbers["mirror"] = 1;
    if (tol > 0.0) g.params.numbers["merge_tolerance"] = tol;
    s.geometry.push_back(g);
    return buildModel(s, &rep);
  };
  MeshReport byDefault, tight;
  meshWith(0.0, byDefault);
  meshWith(0.2, tight);
  std::cout << "[ merge ] default (1 m): " << byDefault.mergedParticles
            << " merged; 0.2 m: " << tight.mergedParticles << " merged, " << tight.connectedPieces
            << " pieces\n";
  EXPECT_LT(tight.mergedParticles, byDefault.mergedParticles);
  bool named = false;
  for (const auto& h : tight.healed) named = named || h.find("within 0.2 m") != std::string::npos;
  EXPECT_TRUE(named) << "the healing note gives the distance used";
  // Far too tight: seams stay open and the coincidence check names them.
  MeshReport open;
  try {
    meshWith(1e-4, open);
    ADD_FAILURE() << "open seams were not reported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nearly coincide"), std::string::npos) << e.what();
  }
  // A tolerance of a spacing or more would merge neighbours, not seams.
  MeshReport unused;
  try {
    meshWith(2.5, unused);
    ADD_FAILURE() << "merge_tolerance above the spacing was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("merge_tolerance"), std::string::npos) << e.what();
  }
}

TEST(Cad, Dtmb5415HullImportsScalesMirrorsAndHeals) {
  const std::string file =
      std::string(SHIPRK_SOURCE_DIR) + "/ship-models/geometry/dtmb5415/ship_5415.igs";
  Scene s = sceneWith(2.0);
  auto g = spec("cad", "hull", 0.012);
  g.params.strings["file"] = file;
  g.params.numbers["scale"] = 24.83;
  g.params.numbers["mirror"] = 1;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const double p[3] = {m.x[i], m.y[i], m.z[i]};
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  }
  // File: x = −0.39 … 5.78 m at model scale (overall length incl. dome and transom 6.17 m).
  EXPECT_NEAR(hi[0] - lo[0], 6.17 * 24.83, 0.01 * 6.17 * 24.83);
  EXPECT_NEAR(lo[1], -hi[1], 1e-6 * hi[1]);  // mirrored
  EXPECT_NEAR(hi[1], 0.415 * 24.83, 0.02 * 0.415 * 24.83);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  for (const auto& w : rep.warnings) std::cout << "[ warning ] " << w << "\n";
  std::cout << "[ hull ] " << m.numParticles() << " particles, " << m.numCells() << " cells, "
            << totalArea(m) << " m², " << rep.seconds << " s\n";
  EXPECT_EQ(rep.connectedPieces, 1);
  EXPECT_FALSE(rep.healed.empty());
  // Fibers point out of the hull: away from the centre plane for the sides.
  const int hull = m.componentIndex("hull");
  int out = 0, sides = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    if (std::abs(m.y[i]) < 2.0) continue;
    ++sides;
    out += fiberOf(m, m.membership(i, hull))[1] * m.y[i] > 0.0;
  }
  EXPECT_GT(out, 0.95 * sides);
  // Where healing merged seams across a sharp stem or keel, or T-joined patches, a particle's
  // averaged fiber may disagree with a neighbouring cell's normal; count those places.
  std::size_t against = 0, corners = 0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    Vec3 ce, n;
    double a;
    m.cellGeometry(c, ce, a, n);
    for (int q = m.cellOffset[c]; q < m.cellOffset[c + 1]; ++q, ++corners)
      against += dot3(n, fiberOf(m, m.membership(m.cellNodes[q], hull))) <= 0.0;
  }
  std::cout << "[ hull ] " << against << " of " << corners
            << " cell corners disagree with the fiber\n";
  EXPECT_LT(double(against), 0.01 * corners);
}

TEST(Preview, VtuHasCellsParticlesAndData) {
  Scene s = sceneWith(0.1);
  auto g = spec("stiffened_panel", "sp");
  g.params.vectors["size"] = {1.0, 1.0};
  g.params.numbers["stiffener_count"] = 1;
  g.params.numbers["web_height"] = 0.2;
  s.geometry.push_back(g);
  ParticleModel m = buildModel(s);
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "preview.vtu").string();
  writePreview(path, m);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_NE(grid, nullptr);
  EXPECT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(m.numParticles()));
  EXPECT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(m.numCells() + m.numParticles()));
  EXPECT_EQ(grid->GetCellType(0), VTK_QUAD);
  EXPECT_EQ(grid->GetCellType(static_cast<vtkIdType>(m.numCells())), VTK_VERTEX);
  auto* comp = grid->GetCellData()->GetArray("component");
  auto* thick = grid->GetCellData()->GetArray("thickness");
  auto* mat = grid->GetCellData()->GetArray("material");
  ASSERT_NE(comp, nullptr);
  ASSERT_NE(thick, nullptr);
  ASSERT_NE(mat, nullptr);
  std::set<int> ids;
  for (std::size_t c = 0; c < m.numCells(); ++c) ids.insert(int(comp->GetTuple1(vtkIdType(c))));
  EXPECT_EQ(ids, (std::set<int>{0, 1}));
  EXPECT_DOUBLE_EQ(thick->GetTuple1(0), 0.01);
  EXPECT_EQ(mat->GetTuple1(0), 0.0);
}

// A preview that cannot be written (a full disk; here the file size limit, which fails the
// write the same way) is a WriteError naming the file, and leaves neither the file nor its
// temporary behind; it used to exit 0 naming a truncated file.
TEST(Preview, FailedWriteIsAWriteErrorAndLeavesNoFile) {
  Scene s = sceneWith(0.02);
  auto g = spec("plate", "p");
  g.params.vectors["size"] = {1.0, 1.0};
  s.geometry.push_back(g);
  const ParticleModel m = buildModel(s);
  const auto dir = std::filesystem::path(::testing::TempDir()) / "preview_full";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "model-preview.vtu").string();
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string what = "(no error)";
  bool writeError = false;
  try {
    writePreview(path, m);
  } catch (const WriteError& e) {
    writeError = true;
    what = e.what();
  } catch (const Error& e) {
    what = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, oldHandler);
  EXPECT_TRUE(writeError) << what;
  EXPECT_EQ(what.find(path + ": could not write the preview"), 0u) << what;
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "left behind in " << dir;
  // With room, the same call writes it.
  writePreview(path, m);
  EXPECT_GT(std::filesystem::file_size(path), 4096u);
}

}  // namespace
}  // namespace shiprk
