// The ParaView series: read back through VTK's own reader, the .pvd parsed as text.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "post_fixtures.hpp"
#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk {
namespace {

namespace fs = std::filesystem;

vtkSmartPointer<vtkUnstructuredGrid> readVtu(const std::string& path) {
  auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  return r->GetOutput();
}

struct PvdRow {
  double time;
  int part;
  std::string name, file;
};

std::vector<PvdRow> parsePvd(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("<VTKFile type=\"Collection\""), std::string::npos);
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
  const std::regex row(
      "<DataSet timestep=\"([^\"]+)\" group=\"\" part=\"([0-9]+)\" name=\"([^\"]*)\" "
      "file=\"([^\"]+)\"/>");
  std::vector<PvdRow> rows;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), row); it != std::sregex_iterator();
       ++it)
    rows.push_back({std::stod((*it)[1]), std::stoi((*it)[2]), (*it)[3], (*it)[4]});
  return rows;
}

class VtkSeries : public ::testing::Test {
 protected:
  void SetUp() override {
    model = test::makePlate(11, 6, 2.0, 1.0, 0.01, test::steel(), /*triangles=*/true);
    for (int k = 0; k < 3; ++k) frames.push_back(test::makeFrame(model, 0.01 * k, 0.02 * k));
    history = test::makeHistory(model, 20, 1e-3, 0.02, 300.0);
    options.outDir = test::freshDir("out");
    options.writePictures = false;
    options.writeThickShell = true;
    options.stem = "plate";
    summary = postProcess(model, frames, history, options);
  }
  ParticleModel model;
  std::vector<Frame> frames;
  History history;
  PostOptions options;
  PostSummary summary;
};

TEST_F(VtkSeries, PvdListsEveryFrameAndPartAndNoTemporaryIsLeft) {
  const std::string pvd = options.outDir + "/plate.pvd";
  ASSERT_TRUE(fs::exists(pvd));
  const auto rows = parsePvd(pvd);
  ASSERT_EQ(rows.size(), 9u);  // 3 frames × (shell, particles, thick shell)
  for (std::size_t r = 0; r < rows.size(); ++r) {
    EXPECT_DOUBLE_EQ(rows[r].time, frames[r / 3].time);
    EXPECT_EQ(rows[r].part, static_cast<int>(r % 3));
    EXPECT_TRUE(fs::exists(fs::path(options.outDir) / rows[r].file)) << rows[r].file;
  }
  EXPECT_EQ(rows[0].name, "shell");
  EXPECT_EQ(rows[1].name, "particles");
  EXPECT_EQ(rows[2].name, "thick_shell");
  for (const auto& e : fs::recursive_directory_iterator(options.outDir))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  for (const std::string& f : summary.files) EXPECT_TRUE(fs::exists(f)) << f;
}

TEST_F(VtkSeries, EveryFileCarriesItsTimeValueAndTheComponentNames) {
  const auto rows = parsePvd(options.outDir + "/plate.pvd");
  ASSERT_EQ(rows.size(), 9u);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    auto g = readVtu((fs::path(options.outDir) / rows[r].file).string());
    vtkDataArray* t = g->GetFieldData()->GetArray("TimeValue");
    ASSERT_NE(t, nullptr) << rows[r].file;
    ASSERT_EQ(t->GetNumberOfTuples(), 1) << rows[r].file;
    EXPECT_EQ(t->GetTuple1(0), frames[r / 3].time) << rows[r].file;
    EXPECT_EQ(post::readNameTable(g->GetFieldData()->GetArray("component_names")),
              std::vector<std::string>{"plate"})
        << rows[r].file;
    EXPECT_EQ(post::readNameTable(g->GetFieldData()->GetArray("material_names")),
              std::vector<std::string>{model.materials[0].name})
        << rows[r].file;
  }
}

TEST(VtkOutput, ComponentNameTableRowIsTheComponentId) {
  ParticleModel m = test::makePlate(5, 3, 1.0, 1.0, 0.01);
  m.components[0].name = "bottom plating";
  m.components.push_back({"longitudinal girder", "web", 0.012, 0});
  m.components.push_back({"kølsvin", "web", 0.012, 0});  // UTF-8, longer in bytes than letters
  m.cellComponent[3] = 2;
  m.cellComponent[5] = 1;
  const Frame f = test::makeFrame(m, 0.0125, 0.01);
  const std::string path = test::freshDir("names") + "/shell.vtu";
  post::writeVtu(post::shellGrid(m, f), path);
  auto g = readVtu(path);
  vtkDataArray* table = g->GetFieldData()->GetArray("component_names");
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->GetNumberOfTuples(), 3);
  const std::vector<std::string> names = post::readNameTable(table);
  ASSERT_EQ(names.size(), 3u);
  vtkDataArray* id = g->GetCellData()->GetArray("component_id");
  ASSERT_NE(id, nullptr);
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
    EXPECT_EQ(names.at(static_cast<std::size_t>(id->GetTuple1(c))),
              m.components[m.cellComponent[c]].name)
        << "cell " << c;
  EXPECT_EQ(names[2], "kølsvin");
  EXPECT_EQ(g->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 0.0125);
}

TEST_F(VtkSeries, ShellHasDeformedPointsCellTypesAndFields) {
  const auto rows = parsePvd(options.outDir + "/plate.pvd");
  const Frame& f = frames[2];
  auto g = readVtu((fs::path(options.outDir) / rows[6].file).string());
  ASSERT_EQ(g->GetNumberOfPoints(), static_cast<vtkIdType>(model.numParticles()));
  ASSERT_EQ(g->GetNumberOfCells(), static_cast<vtkIdType>(model.numCells()));
  int quads = 0, tris = 0;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
    quads += g->GetCellType(c) == VTK_QUAD;
    tris += g->GetCellType(c) == VTK_TRIANGLE;
  }
  EXPECT_EQ(tris, 10);  // first column of 5 quads split in two
  EXPECT_EQ(quads, 45);
  for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
    double p[3];
    g->GetPoint(i, p);
    const Vec3 x = model.position(i);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(p[d], x[d] + f.displacement[3 * i + d], 1e-14);
  }
  for (const char* name : {"displacement_m", "velocity_m_s"}) {
    vtkDataArray* a = g->GetPointData()->GetArray(name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->GetNumberOfComponents(), 3);
  }
  vtkDataArray* eps = g->GetPointData()->GetArray("plastic_strain_max");
  ASSERT_NE(eps, nullptr);
  for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i)
    EXPECT_DOUBLE_EQ(eps->GetTuple1(i), f.particlePlasticStrainMax[i]);
  const std::pair<const char*, const std::vector<double>*> cellFields[] = {
      {"plastic_strain_mid", &f.plasticStrainMid},
      {"plastic_strain_max", &f.plasticStrainMax},
      {"mises_mid_Pa", &f.misesMid},
      {"mises_max_Pa", &f.misesMax},
      {"thickness_strain", &f.thicknessStrain}};
  for (const auto& [name, values] : cellFields) {
    vtkDataArray* a = g->GetCellData()->GetArray(name);
    ASSERT_NE(a, nullptr) << name;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
      EXPECT_DOUBLE_EQ(a->GetTuple1(c), (*values)[c]) << name << " cell " << c;
  }
  for (const char* name : {"component_id", "material_id", "thickness_m"})
    ASSERT_NE(g->GetCellData()->GetArray(name), nullptr) << name;
  EXPECT_DOUBLE_EQ(g->GetCellData()->GetArray("thickness_m")->GetTuple1(7), 0.01);
  EXPECT_EQ(g->GetCellData()->GetArray("component_id")->GetTuple1(7), 0.0);
}

TEST_F(VtkSeries, ParticlesAreVertexCells) {
  const auto rows = parsePvd(options.outDir + "/plate.pvd");
  auto g = readVtu((fs::path(options.outDir) / rows[7].file).string());
  ASSERT_EQ(g->GetNumberOfPoints(), static_cast<vtkIdType>(model.numParticles()));
  ASSERT_EQ(g->GetNumberOfCells(), static_cast<vtkIdType>(model.numParticles()));
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) ASSERT_EQ(g->GetCellType(c), VTK_VERTEX);
  for (const char* name : {"displacement_m", "velocity_m_s", "plastic_strain_max", "area_m2",
                           "component_id", "thickness_m"})
    EXPECT_NE(g->GetPointData()->GetArray(name), nullptr) << name;
  double area = 0.0;
  for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i)
    area += g->GetPointData()->GetArray("area_m2")->GetTuple1(i);
  EXPECT_NEAR(area, 2.0, 1e-12);  // Σ A_I = plate area
}

TEST_F(VtkSeries, ThickShellSpansTheThicknessAlongTheFibers) {
  const auto rows = parsePvd(options.outDir + "/plate.pvd");
  auto g = readVtu((fs::path(options.outDir) / rows[8].file).string());
  ASSERT_EQ(g->GetNumberOfPoints(), static_cast<vtkIdType>(2 * model.numMemberships()));
  ASSERT_EQ(g->GetNumberOfCells(), static_cast<vtkIdType>(model.numCells()));
  EXPECT_EQ(g->GetCellType(0), VTK_WEDGE);
  EXPECT_EQ(g->GetCellType(2), VTK_HEXAHEDRON);
  const Frame& f = frames[2];
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(model.numParticles()); ++i) {
    double lo[3], hi[3];
    g->GetPoint(2 * i, lo);
    g->GetPoint(2 * i + 1, hi);
    EXPECT_NEAR(hi[2] - lo[2], 0.01, 1e-14);  // fibers +z, h = 0.01 m
    EXPECT_NEAR(0.5 * (hi[2] + lo[2]), f.displacement[3 * i + 2], 1e-14);
  }
  EXPECT_NE(g->GetCellData()->GetArray("mises_max_Pa"), nullptr);
}

TEST(VtkOutput, WrongFieldLengthIsAnError) {
  const ParticleModel m = test::makePlate(4, 3, 1.0, 1.0, 0.01);
  Frame f = test::makeFrame(m, 0.0, 0.0);
  f.misesMax.pop_back();
  try {
    post::shellGrid(m, f);
    FAIL() << "expected shiprk::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mises_max"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shiprk
