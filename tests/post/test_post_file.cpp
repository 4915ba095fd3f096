// End to end: a synthetic results file written with ResultsWriter, post-processed from disk.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <vtkCellData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUtilities.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "post_fixtures.hpp"
#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk {
namespace {

namespace fs = std::filesystem;

TEST(PostFile, ResultsFileToSeriesTablesAndSummary) {
  const std::string dir = test::freshDir("e2e");
  const std::string path = dir + "/plate_run.h5";
  const ParticleModel m = test::makePlate(21, 11, 2.0, 1.0, 0.01, test::steel(0.1));
  History h = test::makeHistory(m, 40, 5e-4, 0.02, 150.0);
  h.gaugeNames[1] = "edge";  // HDF5 group names may not hold '/'
  std::vector<Frame> frames;
  for (int k = 0; k < 3; ++k) frames.push_back(test::makeFrame(m, 0.01 * k, 3.0 * k));
  {
    ResultsWriter w(path, m);
    for (const Frame& f : frames) w.appendFrame(f);
    RunInfo info;
    info.version = "test";
    info.endTime = 0.02;
    info.steps = 1000;
    w.close(h, info);
  }
  PostOptions opt;
  opt.outDir = dir + "/post";
  opt.imageWidth = 400;
  opt.imageHeight = 300;
  const PostSummary s = postProcess(path, opt);
  for (const std::string& f : s.files) EXPECT_TRUE(fs::exists(f)) << f;
  // The stem defaults to the results file's.
  EXPECT_TRUE(fs::exists(opt.outDir + "/plate_run.pvd"));
  EXPECT_TRUE(fs::exists(opt.outDir + "/plate_run_damage.csv"));
  EXPECT_TRUE(fs::exists(opt.outDir + "/plate_run_gauge_edge.csv"));

  auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  const std::string shell = opt.outDir + "/plate_run_vtk/shell_000002.vtu";
  r->SetFileName(shell.c_str());
  r->Update();
  ASSERT_EQ(r->GetOutput()->GetNumberOfCells(), static_cast<vtkIdType>(m.numCells()));
  vtkDataArray* mises = r->GetOutput()->GetCellData()->GetArray("mises_max_Pa");
  ASSERT_NE(mises, nullptr);
  EXPECT_DOUBLE_EQ(mises->GetTuple1(17), frames[2].misesMax[17]);

  // Last frame: peak plastic strain 0.05·6 = 0.3 in the middle, above the material's 0.1.
  ASSERT_GE(s.damage.size(), 1u);
  EXPECT_NEAR(s.damage[0].centroid[0], 1.0, 1e-9);
  EXPECT_NEAR(s.damage[0].centroid[1], 0.5, 1e-9);
  const nlohmann::json j = nlohmann::json::parse(s.json);
  EXPECT_EQ(j["source"].get<std::string>(), path);
  EXPECT_EQ(j["frames"].get<int>(), 3);
  EXPECT_EQ(j["run"]["steps"].get<long>(), 1000);
  EXPECT_EQ(j["gauges"][1]["name"].get<std::string>(), "edge");
}

/// The dimensions and type class of a dataset of an HDF5 file (the shiprk header is an HDF5
/// user block: HDF5 finds the superblock behind it).
struct H5Dataset {
  std::vector<hsize_t> dims;
  bool integer = false;
  std::vector<double> values;  ///< every value, as double
};
H5Dataset readH5(const std::string& file, const std::string& path) {
  H5Dataset out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return out;
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << file << ":" << path;
  if (d >= 0) {
    const hid_t space = H5Dget_space(d), type = H5Dget_type(d);
    out.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, out.dims.data(), nullptr);
    out.integer = H5Tget_class(type) == H5T_INTEGER;
    out.values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data());
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
  return out;
}

std::vector<vtkXMLDataElement*> children(vtkXMLDataElement* e, const std::string& name) {
  std::vector<vtkXMLDataElement*> out;
  for (int i = 0; i < e->GetNumberOfNestedElements(); ++i)
    if (name == e->GetNestedElement(i)->GetName()) out.push_back(e->GetNestedElement(i));
  return out;
}

TEST(PostFile, XdmfPointsIntoTheResultsFileFrameByFrame) {
  const std::string dir = test::freshDir("xdmf");
  const std::string path = dir + "/plate_run.h5";
  // Triangles in the first column of cells: a Mixed topology.
  const ParticleModel m = test::makePlate(6, 4, 2.0, 1.0, 0.01, test::steel(0.1), true);
  History h = test::makeHistory(m, 10, 1e-3, 0.02, 150.0);
  h.gaugeNames[1] = "edge";  // HDF5 group names may not hold '/'
  std::vector<Frame> frames;
  for (int k = 0; k < 3; ++k) frames.push_back(test::makeFrame(m, 0.004 * k + 0.001, 3.0 * k));
  frames[1].velocity.clear();  // a field a frame lacks is not referenced for that frame
  {
    ResultsWriter w(path, m);
    for (const Frame& f : frames) w.appendFrame(f);
    w.close(h, RunInfo{});
  }
  PostOptions opt;
  opt.outDir = dir + "/post";
  opt.writePictures = false;
  opt.times = {frames[2].time};  // the XDMF still describes every frame of the file
  const PostSummary s = postProcess(path, opt);
  const std::string xdmf = opt.outDir + "/plate_run.xdmf";
  EXPECT_NE(std::find(s.files.begin(), s.files.end(), xdmf), s.files.end());

  vtkSmartPointer<vtkXMLDataElement> root;
  root.TakeReference(vtkXMLUtilities::ReadElementFromFile(xdmf.c_str()));
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->GetName(), "Xdmf");
  EXPECT_STREQ(root->GetAttribute("Version"), "3.0");
  const auto domain = children(root, "Domain");
  ASSERT_EQ(domain.size(), 1u);
  const auto info = children(domain[0], "Information");
  ASSERT_EQ(info.size(), 2u);
  EXPECT_STREQ(info[0]->GetAttribute("Name"), "component_names");
  EXPECT_EQ(nlohmann::json::parse(info[0]->GetAttribute("Value")),
            nlohmann::json::array({"plate"}));
  const auto collection = children(domain[0], "Grid");
  ASSERT_EQ(collection.size(), 1u);
  EXPECT_STREQ(collection[0]->GetAttribute("CollectionType"), "Temporal");
  const auto steps = children(collection[0], "Grid");
  ASSERT_EQ(steps.size(), frames.size());

  // Every DataItem: HDF, a dataset of the results file whose shape is the declared one.
  auto dataItem = [&](vtkXMLDataElement* parent) {
    const auto items = children(parent, "DataItem");
    EXPECT_EQ(items.size(), 1u);
    vtkXMLDataElement* item = items.at(0);
    EXPECT_STREQ(item->GetAttribute("Format"), "HDF");
    const std::string ref = item->GetCharacterData();
    const std::size_t colon = ref.find(':');
    EXPECT_NE(colon, std::string::npos) << ref;
    const fs::path file = fs::path(opt.outDir) / ref.substr(0, colon);
    EXPECT_TRUE(fs::equivalent(file, path)) << ref;
    H5Dataset d = readH5(file.string(), ref.substr(colon + 1));
    std::string dims;
    for (hsize_t n : d.dims) {
      if (!dims.empty()) dims += ' ';
      dims += std::to_string(n);
    }
    EXPECT_EQ(item->GetAttribute("Dimensions"), dims) << ref;
    EXPECT_STREQ(item->GetAttribute("NumberType"), d.integer ? "Int" : "Float") << ref;
    return d;
  };
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto time = children(steps[k], "Time");
    ASSERT_EQ(time.size(), 1u);
    EXPECT_EQ(std::stod(time[0]->GetAttribute("Value")), frames[k].time);
    const auto topology = children(steps[k], "Topology");
    ASSERT_EQ(topology.size(), 1u);
    EXPECT_STREQ(topology[0]->GetAttribute("TopologyType"), "Mixed");
    const H5Dataset cells = dataItem(topology[0]);
    // Per cell: its XDMF type code, then the model's nodes.
    std::size_t at = 0;
    for (std::size_t c = 0; c < m.numCells(); ++c) {
      const int count = m.cellOffset[c + 1] - m.cellOffset[c];
      ASSERT_LT(at, cells.values.size());
      EXPECT_EQ(cells.values[at++], count == 4 ? 5.0 : 4.0) << "cell " << c;
      for (int q = 0; q < count; ++q)
        EXPECT_EQ(cells.values.at(at++), m.cellNodes[m.cellOffset[c] + q]) << "cell " << c;
    }
    EXPECT_EQ(at, cells.values.size());
    const H5Dataset x = dataItem(children(steps[k], "Geometry").at(0));
    EXPECT_EQ(x.values.at(3 * 7 + 0), m.x[7]);
    std::map<std::string, H5Dataset> fields;
    for (vtkXMLDataElement* a : children(steps[k], "Attribute"))
      fields[a->GetAttribute("Name") + std::string("@") + a->GetAttribute("Center")] = dataItem(a);
    EXPECT_EQ(fields.count("velocity_m_s@Node"), k == 1 ? 0u : 1u) << "frame " << k;
    ASSERT_EQ(fields.count("displacement_m@Node"), 1u);
    EXPECT_EQ(fields["displacement_m@Node"].values, frames[k].displacement);
    ASSERT_EQ(fields.count("mises_max_Pa@Cell"), 1u);
    EXPECT_EQ(fields["mises_max_Pa@Cell"].values, frames[k].misesMax);
    ASSERT_EQ(fields.count("plastic_strain_max@Node"), 1u);
    EXPECT_EQ(fields["plastic_strain_max@Node"].values, frames[k].particlePlasticStrainMax);
    EXPECT_EQ(fields.count("component_id@Cell"), 1u);
    EXPECT_EQ(fields.count("area_m2@Node"), 1u);
  }
}

TEST(PostFile, MissingFileIsAnError) {
  PostOptions opt;
  opt.outDir = test::freshDir("out");
  EXPECT_THROW(postProcess(opt.outDir + "/nothing.h5", opt), Error);
}

}  // namespace
}  // namespace shiprk
