// XDMF 3 description of a results file, so that ParaView (Xdmf3 reader) and meshio
// (meshio.xdmf.TimeSeriesReader) open the HDF5 results directly, with the time series. Every
// array is a reference into the results file: the XDMF is a few kilobytes per frame whatever
// the model's size.
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk::post {

namespace {

namespace fs = std::filesystem;

std::string xmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A frame dataset and what it becomes in the XDMF.
struct FrameField {
  const char* dataset;  ///< name in /frames/NNNNNN
  const char* name;     ///< attribute name (fieldname)
  bool node;            ///< per particle (else per cell)
  bool vector;
};
constexpr FrameField kFields[] = {
    {"displacement", fieldname::kDisplacement, true, true},
    {"velocity", fieldname::kVelocity, true, true},
    {"particle_plastic_strain_max", fieldname::kPlasticStrainMax, true, false},
    {"plastic_strain_mid", fieldname::kPlasticStrainMid, false, false},
    {"plastic_strain_max", fieldname::kPlasticStrainMax, false, false},
    {"mises_mid", fieldname::kMisesMid, false, false},
    {"mises_max", fieldname::kMisesMax, false, false},
    {"thickness_strain", fieldname::kThicknessStrain, false, false},
};

}  // namespace

void writeXdmf(const ResultsReader& reader, const std::string& resultsPath,
               const std::string& xdmfPath) {
  if (!reader.hasXdmfTopology())
    throw Error(resultsPath +
                ": /model/cells/xdmf_mixed: missing (a results file of an older version), "
                "expected the cells as an XDMF topology (run the solver again for an .xdmf)");
  const ParticleModel& model = reader.model();
  const std::size_t n = model.numParticles(), m = model.numCells();
  const std::size_t mixed = m + model.cellNodes.size();
  // The results file as the XDMF file's folder sees it: both readers resolve it from there.
  std::error_code ec;
  const fs::path folder = fs::absolute(fs::path(xdmfPath)).parent_path();
  fs::path h5 = fs::relative(fs::absolute(resultsPath), folder, ec);
  if (ec || h5.empty()) h5 = fs::absolute(resultsPath);
  const std::string file = xmlEscaped(h5.generic_string());

  auto item = [&](std::ostream& out, const std::string& dims, bool integer,
                  const std::string& path) {
    out << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << (integer ? "Int" : "Float")
        << "\" Precision=\"" << (integer ? 4 : 8) << "\" Format=\"HDF\">" << file << ":" << path
        << "</DataItem>";
  };
  const std::string nodes = std::to_string(n), cells = std::to_string(m);

  nlohmann::json components = nlohmann::json::array(), materials = nlohmann::json::array();
  for (const Component& c : model.components) components.push_back(c.name);
  for (const Material& mat : model.materials) materials.push_back(mat.name);
  const std::vector<double> times = reader.frameTimes();

  writeFileAtomically(xdmfPath, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "<?xml version=\"1.0\" ?>\n"
        << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
        << "  <Domain>\n"
        // Row c names component_id c (material_id c), as in the .vtu name tables.
        << "    <Information Name=\"" << fieldname::kComponentNames << "\" Value=\""
        << xmlEscaped(components.dump()) << "\"/>\n"
        << "    <Information Name=\"" << fieldname::kMaterialNames << "\" Value=\""
        << xmlEscaped(materials.dump()) << "\"/>\n"
        << "    <Grid Name=\"shell\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t i = 0; i < times.size(); ++i) {
      const std::string group = reader.frameGroup(i);
      const std::vector<std::string> present = reader.frameDatasets(i);
      out << "      <Grid Name=\"" << group.substr(group.rfind('/') + 1)
          << "\" GridType=\"Uniform\">\n"
          << "        <Time Value=\"" << times[i] << "\"/>\n"
          << "        <Topology TopologyType=\"Mixed\" NumberOfElements=\"" << cells << "\">";
      item(out, std::to_string(mixed), true, "/model/cells/xdmf_mixed");
      out << "</Topology>\n"
          << "        <Geometry GeometryType=\"XYZ\">";
      item(out, nodes + " 3", false, "/model/particles/position");
      out << "</Geometry>\n";
      for (const FrameField& f : kFields) {
        bool has = false;
        for (const std::string& p : present) has = has || p == f.dataset;
        if (!has) continue;
        const std::string& count = f.node ? nodes : cells;
        out << "        <Attribute Name=\"" << f.name << "\" AttributeType=\""
            << (f.vector ? "Vector" : "Scalar") << "\" Center=\"" << (f.node ? "Node" : "Cell")
            << "\">";
        item(out, f.vector ? count + " 3" : count, false, group + "/" + f.dataset);
        out << "</Attribute>\n";
      }
      out << "        <Attribute Name=\"" << fieldname::kComponentId
          << "\" AttributeType=\"Scalar\" Center=\"Cell\">";
      item(out, cells, true, "/model/cells/component");
      out << "</Attribute>\n";
      if (model.area.size() == n) {
        out << "        <Attribute Name=\"" << fieldname::kArea
            << "\" AttributeType=\"Scalar\" Center=\"Node\">";
        item(out, nodes, false, "/model/particles/area");
        out << "</Attribute>\n";
      }
      out << "      </Grid>\n";
    }
    out << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  });
}

}  // namespace shiprk::post
