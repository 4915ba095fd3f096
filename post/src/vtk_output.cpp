// ParaView output: deformed shell surface, particles and the shell drawn with its thickness
// as .vtu files, indexed by a .pvd collection.
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk::post {

namespace {

/// A frame field must be empty (left out) or have `expected` values.
bool present(const std::vector<double>& v, std::size_t expected, const char* name) {
  if (v.empty()) return false;
  if (v.size() != expected)
    throw Error("frame field " + std::string(name) + " has " + std::to_string(v.size()) +
                " values, expected " + std::to_string(expected) + " (or none)");
  return true;
}

vtkSmartPointer<vtkDoubleArray> makeArray(const char* name, int components, vtkIdType tuples,
                                          const double* data) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  for (vtkIdType i = 0; i < tuples * components; ++i) a->SetValue(i, data[i]);
  return a;
}

vtkSmartPointer<vtkIntArray> makeIntArray(const char* name, const std::vector<int>& data) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(data.size()));
  for (std::size_t i = 0; i < data.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), data[i]);
  return a;
}

vtkSmartPointer<vtkPoints> deformedPoints(const ParticleModel& model, const Frame& frame) {
  const std::size_t n = model.numParticles();
  const bool hasU = present(frame.displacement, 3 * n, "displacement");
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double p[3] = {model.x[i], model.y[i], model.z[i]};
    if (hasU)
      for (int d = 0; d < 3; ++d) p[d] += frame.displacement[3 * i + d];
    pts->SetPoint(static_cast<vtkIdType>(i), p);
  }
  return pts;
}

void addPointFields(vtkDataSetAttributes* pd, const ParticleModel& model, const Frame& frame) {
  const auto n = static_cast<vtkIdType>(model.numParticles());
  if (present(frame.displacement, 3 * model.numParticles(), "displacement"))
    pd->AddArray(makeArray(fieldname::kDisplacement, 3, n, frame.displacement.data()));
  if (present(frame.velocity, 3 * model.numParticles(), "velocity"))
    pd->AddArray(makeArray(fieldname::kVelocity, 3, n, frame.velocity.data()));
  if (!frame.particlePlasticStrainMax.empty() || !frame.plasticStrainMax.empty()) {
    const std::vector<double> eps = particlePlasticStrain(model, frame);
    pd->AddArray(makeArray(fieldname::kPlasticStrainMax, 1, n, eps.data()));
  }
}

/// Cell fields, one value per model cell: the surface and the solid grids have the same cells.
void addCellFields(vtkDataSetAttributes* cd, const ParticleModel& model, const Frame& frame) {
  const std::size_t m = model.numCells();
  const auto mm = static_cast<vtkIdType>(m);
  if (const std::vector<char> torn = erodedCells(model, frame); !torn.empty()) {
    const std::vector<double> v(torn.begin(), torn.end());
    cd->AddArray(makeArray(fieldname::kEroded, 1, mm, v.data()));
  }
  struct Field {
    const std::vector<double>* v;
    const char* name;
  };
  const Field fields[] = {{&frame.plasticStrainMid, fieldname::kPlasticStrainMid},
                          {&frame.plasticStrainMax, fieldname::kPlasticStrainMax},
                          {&frame.misesMid, fieldname::kMisesMid},
                          {&frame.misesMax, fieldname::kMisesMax},
                          {&frame.thicknessStrain, fieldname::kThicknessStrain}};
  for (const Field& f : fields)
    if (present(*f.v, m, f.name)) cd->AddArray(makeArray(f.name, 1, mm, f.v->data()));

  std::vector<int> material(m);
  std::vector<double> thickness(m);
  for (std::size_t c = 0; c < m; ++c) {
    const Component& comp = model.components.at(model.cellComponent[c]);
    material[c] = comp.material;
    double h = comp.thickness;
    if (!(h > 0.0)) {  // components may leave h to the memberships (graded plating)
      double sum = 0.0;
      int cnt = 0;
      for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q) {
        const int k = model.membership(model.cellNodes[q], model.cellComponent[c]);
        if (k >= 0) {
          sum += model.memberThickness[k];
          ++cnt;
        }
      }
      h = cnt > 0 ? sum / cnt : 0.0;
    }
    thickness[c] = h;
  }
  cd->AddArray(makeIntArray(fieldname::kComponentId, model.cellComponent));
  cd->AddArray(makeIntArray(fieldname::kMaterialId, material));
  cd->AddArray(makeArray(fieldname::kThickness, 1, mm, thickness.data()));
}

/// Names as a table of bytes, one row per name, zero-padded to the longest (at least one byte
/// wide, so that an empty table or empty names still make a valid array).
vtkSmartPointer<vtkUnsignedCharArray> makeNameTable(const char* name,
                                                    const std::vector<std::string>& names) {
  std::size_t width = 1;
  for (const std::string& s : names) width = std::max(width, s.size());
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(static_cast<int>(width));
  a->SetNumberOfTuples(static_cast<vtkIdType>(names.size()));
  for (std::size_t r = 0; r < names.size(); ++r)
    for (std::size_t c = 0; c < width; ++c)
      a->SetTypedComponent(static_cast<vtkIdType>(r), static_cast<int>(c),
                           c < names[r].size() ? static_cast<unsigned char>(names[r][c]) : 0);
  return a;
}

/// What every file of the series carries once: its time and the name tables.
void addFieldData(vtkDataObject* grid, const ParticleModel& model, const Frame& frame) {
  auto fd = vtkSmartPointer<vtkFieldData>::New();
  fd->AddArray(makeArray(fieldname::kTimeValue, 1, 1, &frame.time));
  std::vector<std::string> names;
  for (const Component& c : model.components) names.push_back(c.name);
  fd->AddArray(makeNameTable(fieldname::kComponentNames, names));
  names.clear();
  for (const Material& m : model.materials) names.push_back(m.name);
  fd->AddArray(makeNameTable(fieldname::kMaterialNames, names));
  grid->SetFieldData(fd);
}

void checkModel(const ParticleModel& model) {
  if (model.cellOffset.size() != model.numCells() + 1)
    throw Error("particle model: cellOffset must have one entry per cell plus one");
}

}  // namespace

std::vector<std::string> readNameTable(vtkDataArray* table) {
  std::vector<std::string> names;
  if (!table) return names;
  for (vtkIdType r = 0; r < table->GetNumberOfTuples(); ++r) {
    std::string s;
    for (int c = 0; c < table->GetNumberOfComponents(); ++c) {
      const auto byte = static_cast<char>(table->GetComponent(r, c));
      if (byte == '\0') break;
      s.push_back(byte);
    }
    names.push_back(std::move(s));
  }
  return names;
}

std::vector<char> erodedCells(const ParticleModel& model, const Frame& frame) {
  const std::size_t m = model.numCells();
  bool canFail = false;
  for (const auto& mat : model.materials) canFail = canFail || mat.failureStrain > 0.0;
  if (!canFail || frame.misesMax.size() != m || frame.plasticStrainMid.size() != m) return {};
  std::vector<char> torn(m, 0);
  for (std::size_t c = 0; c < m; ++c) {
    const double ef =
        model.materials.at(model.components.at(model.cellComponent[c]).material).failureStrain;
    torn[c] = ef > 0.0 && frame.plasticStrainMid[c] >= ef && frame.misesMax[c] == 0.0;
  }
  return torn;
}

vtkSmartPointer<vtkUnstructuredGrid> shellGrid(const ParticleModel& model, const Frame& frame) {
  checkModel(model);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(deformedPoints(model, frame));
  const std::size_t m = model.numCells();
  grid->Allocate(static_cast<vtkIdType>(m));
  vtkIdType ids[4];
  for (std::size_t c = 0; c < m; ++c) {
    const int b = model.cellOffset[c], cnt = model.cellOffset[c + 1] - b;
    if (cnt != 3 && cnt != 4)
      throw Error("particle model: cell " + std::to_string(c) + " has " + std::to_string(cnt) +
                  " nodes, expected 3 or 4");
    for (int q = 0; q < cnt; ++q) ids[q] = model.cellNodes[b + q];
    grid->InsertNextCell(cnt == 4 ? VTK_QUAD : VTK_TRIANGLE, cnt, ids);
  }
  addPointFields(grid->GetPointData(), model, frame);
  addCellFields(grid->GetCellData(), model, frame);
  addFieldData(grid, model, frame);
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> particleGrid(const ParticleModel& model, const Frame& frame) {
  const std::size_t n = model.numParticles();
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(deformedPoints(model, frame));
  grid->Allocate(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const vtkIdType id = static_cast<vtkIdType>(i);
    grid->InsertNextCell(VTK_VERTEX, 1, &id);
  }
  auto* pd = grid->GetPointData();
  addPointFields(pd, model, frame);
  std::vector<int> component(n, -1);
  std::vector<double> thickness(n, 0.0);
  const bool hasMembers = model.memberOffset.size() == n + 1;
  for (std::size_t i = 0; hasMembers && i < n; ++i) {
    const int k = model.memberOffset[i];
    if (k < model.memberOffset[i + 1]) {
      component[i] = model.memberComponent[k];
      thickness[i] = model.memberThickness[k];
    }
  }
  if (model.area.size() == n)
    pd->AddArray(makeArray(fieldname::kArea, 1, static_cast<vtkIdType>(n), model.area.data()));
  pd->AddArray(makeIntArray(fieldname::kComponentId, component));
  pd->AddArray(makeArray(fieldname::kThickness, 1, static_cast<vtkIdType>(n), thickness.data()));
  addFieldData(grid, model, frame);
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> thickShellGrid(const ParticleModel& model,
                                                    const Frame& frame) {
  checkModel(model);
  const std::size_t n = model.numParticles(), k = model.numMemberships();
  const bool hasU = present(frame.displacement, 3 * n, "displacement");
  const bool currentFiber = present(frame.fiber, 3 * k, "fiber");
  const std::vector<double>& fiber = currentFiber ? frame.fiber : model.fiber;
  // Two points per membership (bottom 2k, top 2k+1): a junction particle gets one pair per
  // component it belongs to, since each component has its own fiber and thickness.
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(2 * k));
  for (std::size_t i = 0; i < n; ++i)
    for (int j = model.memberOffset[i]; j < model.memberOffset[i + 1]; ++j) {
      const double half = 0.5 * model.memberThickness[j];
      double mid[3] = {model.x[i], model.y[i], model.z[i]};
      if (hasU)
        for (int d = 0; d < 3; ++d) mid[d] += frame.displacement[3 * i + d];
      double lo[3], hi[3];
      for (int d = 0; d < 3; ++d) {
        lo[d] = mid[d] - half * fiber[3 * j + d];
        hi[d] = mid[d] + half * fiber[3 * j + d];
      }
      pts->SetPoint(2 * j, lo);
      pts->SetPoint(2 * j + 1, hi);
    }
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(pts);
  const std::size_t m = model.numCells();
  grid->Allocate(static_cast<vtkIdType>(m));
  vtkIdType ids[8];
  for (std::size_t c = 0; c < m; ++c) {
    const int b = model.cellOffset[c], cnt = model.cellOffset[c + 1] - b;
    for (int q = 0; q < cnt; ++q) {
      const int j = model.membership(model.cellNodes[b + q], model.cellComponent[c]);
      if (j < 0)
        throw Error("particle model: cell " + std::to_string(c) + " uses particle " +
                    std::to_string(model.cellNodes[b + q]) +
                    " which is not a member of the cell's component");
      ids[q] = 2 * j;
      ids[q + cnt] = 2 * j + 1;
    }
    grid->InsertNextCell(cnt == 4 ? VTK_HEXAHEDRON : VTK_WEDGE, 2 * cnt, ids);
  }
  addCellFields(grid->GetCellData(), model, frame);
  addFieldData(grid, model, frame);
  return grid;
}

void writeVtu(const vtkSmartPointer<vtkUnstructuredGrid>& grid, const std::string& path) {
  const std::string tmp = path + ".tmp";
  auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  writeWithVtk(
      writer, [&] { return writer->Write() == 1; }, tmp, path);
}

void writePvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "  <Collection>\n";
    for (const PvdEntry& e : entries)
      out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"" << e.part
          << "\" name=\"" << e.name << "\" file=\"" << e.file << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
  });
}

}  // namespace shiprk::post
