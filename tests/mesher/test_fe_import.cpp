// fe_mesh: FE shell decks (LS-DYNA, Abaqus, Nastran, gmsh) as a geometry source. The same
// stiffened panel (tests/scenes/fe/panel.*: a plate of 4 × 2 quads, part 1, 10 mm, and one web
// of 3 quads and 2 triangles, part 2, 8 mm, standing on the plate's middle line y = 0.1 m;
// a node set on the edge x = 0), written by hand in each format with different field layouts,
// must give the same particle model.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"

namespace shiprk {
namespace {

namespace fs = std::filesystem;

const std::string kDecks = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/fe/";

Scene feScene(const std::string& file, const std::string& units) {
  Scene s;
  s.path = (fs::path(::testing::TempDir()) / "fe_test.yaml").string();
  s.text = "fe test scene";
  s.hash = "0123456789abcdef";
  s.resolution.spacing = 0.1;
  GeometrySpec g;
  g.params.type = "fe_mesh";
  g.params.file = "fe_test.yaml";
  g.params.line = 5;
  g.params.strings["file"] = file;
  g.params.strings["units"] = units;
  g.name = "panel";
  s.geometry.push_back(g);
  return s;
}

std::string errorOf(const Scene& s) {
  try {
    buildModel(s);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::string writeDeck(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

std::vector<Vec3> sortedPositions(const ParticleModel& m, const std::vector<int>& ids) {
  std::vector<Vec3> v;
  for (int i : ids) v.push_back(m.position(static_cast<std::size_t>(i)));
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<int> all(const ParticleModel& m) {
  std::vector<int> v(m.numParticles());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<int>(i);
  return v;
}

std::vector<int> junctions(const ParticleModel& m) {
  std::vector<int> v;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    if (m.memberOffset[i + 1] - m.memberOffset[i] > 1) v.push_back(static_cast<int>(i));
  return v;
}

void expectNear(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(a[k][d], b[k][d], 1e-9) << "point " << k;
}

struct Expected {
  std::string file, units, set;
  bool deckMaterials = true;
};

TEST(FeImport, StiffenedPanelGivesTheSameModelFromEveryFormat) {
  const std::vector<Expected> decks = {{"panel.k", "mm-t-s", "panel.set_1"},
                                       {"panel.inp", "m", "panel.edge_x0"},
                                       {"panel.bdf", "m", "panel.spc_1"},
                                       {"panel.msh", "m", "panel.edge_x0", false}};
  std::vector<Vec3> firstPositions;
  for (const auto& d : decks) {
    SCOPED_TRACE(d.file);
    Scene s = feScene(kDecks + d.file, d.units);
    if (!d.deckMaterials) {  // a .msh has no sections: the scene gives them by part
      Material a;
      a.name = "steel_a";
      a.youngsModulus = 210e9, a.poissonRatio = 0.3, a.density = 7850.0, a.yieldStress = 235e6;
      Material b = a;
      b.name = "steel_b";
      b.youngsModulus = 200e9, b.density = 7800.0, b.yieldStress = 355e6;
      b.isotropicHardening = 200e9 * 1e9 / (200e9 - 1e9);
      s.materials = {{"steel_a", a}, {"steel_b", b}};
      s.geometry[0].thicknessOf = {{"part_1", 0.010}, {"part_2", 0.008}};
      s.geometry[0].materialOf = {{"part_1", "steel_a"}, {"part_2", "steel_b"}};
    }
    MeshReport rep;
    const ParticleModel m = buildModel(s, &rep);
    EXPECT_EQ(m.numParticles(), 20u);
    EXPECT_EQ(m.numCells(), 13u);
    std::size_t triangles = 0;
    for (std::size_t c = 0; c < m.numCells(); ++c)
      triangles += m.cellOffset[c + 1] - m.cellOffset[c] == 3;
    EXPECT_EQ(triangles, 2u);
    ASSERT_EQ(m.components.size(), 2u);
    const int plate = m.componentIndex("panel.part_1"), web = m.componentIndex("panel.part_2");
    ASSERT_GE(plate, 0);
    ASSERT_GE(web, 0);
    EXPECT_NEAR(m.components[plate].thickness, 0.010, 1e-12);
    EXPECT_NEAR(m.components[web].thickness, 0.008, 1e-12);
    const Material& mp = m.materials[m.components[plate].material];
    const Material& mw = m.materials[m.components[web].material];
    EXPECT_NEAR(mp.youngsModulus, 210e9, 1e-3);
    EXPECT_NEAR(mw.youngsModulus, 200e9, 1e-3);
    EXPECT_NEAR(mp.poissonRatio, 0.3, 1e-12);
    EXPECT_NEAR(mp.density, 7850.0, 1e-6);
    EXPECT_NEAR(mw.density, 7800.0, 1e-6);
    EXPECT_NEAR(mp.yieldStress, 235e6, 1e-3);
    EXPECT_NEAR(mw.yieldStress, 355e6, 1e-3);
    EXPECT_EQ(mp.isotropicHardening + mp.kinematicHardening, 0.0);
    // Bilinear web: E_t = 1000 MPa, plastic modulus E·E_t/(E − E_t).
    EXPECT_NEAR(mw.isotropicHardening + mw.kinematicHardening, 200e9 * 1e9 / 199e9, 1e3);
    if (d.deckMaterials) {
      EXPECT_EQ(mp.name, "MID_1");
      EXPECT_EQ(mw.name, "MID_2");
    }
    // The node set on the edge x = 0.
    ASSERT_TRUE(m.particleSets.count(d.set)) << d.set;
    expectNear(sortedPositions(m, m.particleSets.at(d.set)),
               {{0.0, 0.0, 0.0}, {0.0, 0.1, 0.0}, {0.0, 0.2, 0.0}});
    // Plate and web share the 5 particles of their junction line.
    const std::vector<int> shared = junctions(m);
    ASSERT_EQ(shared.size(), 5u);
    for (int i : shared) {
      EXPECT_NEAR(m.y[i], 0.1, 1e-12);
      EXPECT_NEAR(m.z[i], 0.0, 1e-12);
      EXPECT_GE(m.membership(i, plate), 0);
      EXPECT_GE(m.membership(i, web), 0);
    }
    EXPECT_EQ(rep.connectedPieces, 1);
    EXPECT_NEAR(m.nominalSpacing, 0.1, 0.02);
    const std::vector<Vec3> pos = sortedPositions(m, all(m));
    if (firstPositions.empty())
      firstPositions = pos;
    else
      expectNear(pos, firstPositions);
  }
}

TEST(FeImport, DeckBoundaryConditionsAreReportedNotApplied) {
  MeshReport rep;
  buildModel(feScene(kDecks + "panel.k", "mm"), &rep);
  std::string all;
  for (const auto& w : rep.warnings) all += w + "\n";
  EXPECT_NE(all.find("*BOUNDARY_SPC_SET on set 1 ignored"), std::string::npos) << all;
  EXPECT_NE(all.find("panel.set_1"), std::string::npos) << all;
  MeshReport nas;
  buildModel(feScene(kDecks + "panel.bdf", "m"), &nas);
  ASSERT_FALSE(nas.warnings.empty());
  EXPECT_NE(nas.warnings.back().find("SPC1 1 ignored"), std::string::npos) << nas.warnings.back();
}

TEST(FeImport, MillimetreDeckIsConvertedToMetres) {
  // The same LS-DYNA deck read as metres is 1000 times larger and keeps its numbers.
  const ParticleModel mm = buildModel(feScene(kDecks + "panel.k", "mm"));
  const ParticleModel m = buildModel(feScene(kDecks + "panel.k", "m"));
  EXPECT_NEAR(*std::max_element(mm.x.begin(), mm.x.end()), 0.4, 1e-12);
  EXPECT_NEAR(*std::max_element(m.x.begin(), m.x.end()), 400.0, 1e-9);
  const int p = mm.componentIndex("panel.part_1");
  EXPECT_NEAR(mm.components[p].thickness, 0.010, 1e-15);
  EXPECT_NEAR(mm.materials[mm.components[p].material].youngsModulus, 210e9, 1e-3);
  EXPECT_NEAR(mm.materials[mm.components[p].material].density, 7850.0, 1e-6);
  EXPECT_NEAR(mm.nominalSpacing * 1000.0, m.nominalSpacing, 1e-9);
  // mm-kg-ms: stresses in GPa, densities in kg/mm³.
  const std::string deck = writeDeck("kgms.k",
                                     "*KEYWORD\n*NODE\n1,0,0,0\n2,100,0,0\n3,100,100,0\n"
                                     "*ELEMENT_SHELL\n1,1,1,2,3,3\n*PART\np\n1,1,1\n"
                                     "*SECTION_SHELL\n1\n5.0\n*MAT_ELASTIC\n1,7.85e-6,210.,0.3\n"
                                     "*END\n");
  const ParticleModel k = buildModel(feScene(deck, "mm-kg-ms"));
  EXPECT_NEAR(k.materials[0].youngsModulus, 210e9, 1e-3);
  EXPECT_NEAR(k.materials[0].density, 7850.0, 1e-6);
  EXPECT_TRUE(k.materials[0].isElastic());
}

TEST(FeImport, SceneOverridesThicknessAndMaterialByPart) {
  Scene s = feScene(kDecks + "panel.inp", "m");
  Material al;
  al.name = "al";
  al.youngsModulus = 69e9, al.poissonRatio = 0.33, al.density = 2700.0;
  s.materials["al"] = al;
  s.geometry[0].thicknessOf = {{"part_2", 0.012}};
  s.geometry[0].materialOf = {{"part_1", "al"}};
  const ParticleModel m = buildModel(s);
  const int plate = m.componentIndex("panel.part_1"), web = m.componentIndex("panel.part_2");
  EXPECT_NEAR(m.components[web].thickness, 0.012, 1e-15);
  EXPECT_NEAR(m.components[plate].thickness, 0.010, 1e-15);
  EXPECT_EQ(m.materials[m.components[plate].material].name, "al");
  EXPECT_EQ(m.materials[m.components[web].material].name, "MID_2");
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const int k = m.membership(i, web);
    if (k >= 0) {
      EXPECT_NEAR(m.memberThickness[k], 0.012, 1e-15);
    }
  }
}

TEST(FeImport, UndefinedNodeNamesFileLineAndCard) {
  const std::string k = writeDeck("undefined.k",
                                  "*KEYWORD\n*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n*ELEMENT_SHELL\n"
                                  "1,1,1,2,3,3\n2,1,1,3,1042,1042\n*END\n");
  EXPECT_NE(errorOf(feScene(k, "m"))
                .find(k + ":8: *ELEMENT_SHELL: node 1042 of element 2 is not "
                          "defined"),
            std::string::npos)
      << errorOf(feScene(k, "m"));
  const std::string inp = writeDeck("undefined.inp",
                                    "*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n*ELEMENT,TYPE=S3,ELSET=A\n"
                                    "1,1,2,77\n*SHELL SECTION,ELSET=A,MATERIAL=M\n0.01\n");
  EXPECT_NE(errorOf(feScene(inp, "m")).find(inp + ":6: *ELEMENT: node 77"), std::string::npos)
      << errorOf(feScene(inp, "m"));
  const std::string bdf = writeDeck("undefined.bdf",
                                    "BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n"
                                    "CTRIA3,1,1,1,2,9\nENDDATA\n");
  EXPECT_NE(errorOf(feScene(bdf, "m")).find(bdf + ":4: CTRIA3: node 9"), std::string::npos)
      << errorOf(feScene(bdf, "m"));
}

TEST(FeImport, BadCardNamesFileLineAndField) {
  const std::string k = writeDeck("bad.k", "*KEYWORD\n$ comment\n*NODE\n1,0,abc,0\n*END\n");
  EXPECT_NE(errorOf(feScene(k, "m")).find(k + ":4: *NODE: field Y is 'abc', expected a number"),
            std::string::npos)
      << errorOf(feScene(k, "m"));
  const std::string bdf =
      writeDeck("bad.bdf", "BEGIN BULK\nGRID    1       3       0.      0.      0.\n");
  EXPECT_NE(errorOf(feScene(bdf, "m")).find(bdf + ":2: GRID: grid 1 uses coordinate system CP=3"),
            std::string::npos)
      << errorOf(feScene(bdf, "m"));
  const std::string inp =
      writeDeck("bad.inp", "*NODE\n1,0,0,0\n*ELEMENT,TYPE=S4R,ELSET=A\n1,1,1\n");
  EXPECT_NE(errorOf(feScene(inp, "m")).find(inp + ":4: *ELEMENT: element has 2 nodes, expected 4"),
            std::string::npos)
      << errorOf(feScene(inp, "m"));
}

TEST(FeImport, MissingFileAndUnitsAreRefused) {
  const std::string e = errorOf(feScene(kDecks + "no_such_deck.k", "m"));
  EXPECT_NE(e.find("fe_test.yaml:5: file: FE deck"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_deck.k' does not exist"), std::string::npos) << e;
  const std::string u = errorOf(feScene(kDecks + "panel.k", ""));
  EXPECT_NE(u.find("units: missing"), std::string::npos) << u;
  const std::string f = errorOf(feScene(writeDeck("deck.txt", "*KEYWORD\n"), "m"));
  EXPECT_NE(f.find("format: cannot tell the format"), std::string::npos) << f;
}

}  // namespace
}  // namespace shiprk
