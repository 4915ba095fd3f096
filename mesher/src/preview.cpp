// ParaView preview of a particle model (.vtu).
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"

namespace shiprk {

void writePreview(const std::string& vtuPath, const ParticleModel& model) {
  const std::size_t n = model.numParticles(), m = model.numCells();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i)
    points->SetPoint(static_cast<vtkIdType>(i), model.x[i], model.y[i], model.z[i]);

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(static_cast<vtkIdType>(m + n));

  // Cell data: integration cells first, then one vertex cell per particle (component -1 there,
  // so that a threshold on component ≥ 0 shows the surface alone).
  vtkNew<vtkIntArray> component, material, isParticle;
  component->SetName("component");
  material->SetName("material");
  isParticle->SetName("particle");
  vtkNew<vtkDoubleArray> thickness, cellArea;
  thickness->SetName("thickness");
  cellArea->SetName("area");
  vtkNew<vtkIdList> ids;
  for (std::size_t c = 0; c < m; ++c) {
    const int b = model.cellOffset[c], e = model.cellOffset[c + 1];
    ids->Reset();
    for (int q = b; q < e; ++q) ids->InsertNextId(model.cellNodes[q]);
    grid->InsertNextCell(e - b == 4 ? VTK_QUAD : VTK_TRIANGLE, ids);
    const int comp = model.cellComponent[c];
    component->InsertNextValue(comp);
    material->InsertNextValue(model.components[comp].material);
    thickness->InsertNextValue(model.components[comp].thickness);
    isParticle->InsertNextValue(0);
    Vec3 centroid, normal;
    double a = 0.0;
    model.cellGeometry(c, centroid, a, normal);
    cellArea->InsertNextValue(a);
  }
  for (std::size_t i = 0; i < n; ++i) {
    vtkIdType id = static_cast<vtkIdType>(i);
    grid->InsertNextCell(VTK_VERTEX, 1, &id);
    const int k = model.memberOffset.size() > i + 1 ? model.memberOffset[i] : -1;
    const int comp = k >= 0 ? model.memberComponent[k] : -1;
    component->InsertNextValue(-1);
    material->InsertNextValue(comp >= 0 ? model.components[comp].material : -1);
    thickness->InsertNextValue(k >= 0 ? model.memberThickness[k] : 0.0);
    isParticle->InsertNextValue(1);
    cellArea->InsertNextValue(model.area[i]);
  }
  grid->GetCellData()->AddArray(component);
  grid->GetCellData()->AddArray(material);
  grid->GetCellData()->AddArray(thickness);
  grid->GetCellData()->AddArray(isParticle);
  grid->GetCellData()->AddArray(cellArea);

  // Point data: particle area, number of components (junctions > 1), first fiber.
  vtkNew<vtkDoubleArray> pArea, fiber;
  pArea->SetName("particle_area");
  fiber->SetName("fiber");
  fiber->SetNumberOfComponents(3);
  vtkNew<vtkIntArray> members;
  members->SetName("memberships");
  for (std::size_t i = 0; i < n; ++i) {
    pArea->InsertNextValue(model.area[i]);
    const int k = model.memberOffset[i];
    members->InsertNextValue(model.memberOffset[i + 1] - k);
    fiber->InsertNextTuple3(model.fiber[3 * k], model.fiber[3 * k + 1], model.fiber[3 * k + 2]);
  }
  grid->GetPointData()->AddArray(pArea);
  grid->GetPointData()->AddArray(fiber);
  grid->GetPointData()->AddArray(members);

  // VTK's writer does not report a short write to its file (a full disk gave exit 0 and a
  // truncated preview), so it writes into memory and the bytes go out here, every call
  // checked, to a temporary name renamed into place at the end: a reader never sees half a
  // file, and a failed write leaves none.
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  writer->WriteToOutputStringOn();
  if (writer->Write() != 1)
    throw WriteError(vtuPath + ": could not write the preview (the VTK writer failed)");
  const std::string bytes = writer->GetOutputString();
  const std::filesystem::path target(vtuPath);
  std::filesystem::path temp = target;
  temp += ".tmp";
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f)
    throw WriteError(vtuPath + ": could not write the preview: " + std::strerror(errno) +
                     " (opening " + temp.string() + ")");
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int writeErrno = errno;
  const bool flushed = written && std::fflush(f) == 0;
  const int flushErrno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!(written && flushed && closed)) {
    const int e = !written ? writeErrno : !flushed ? flushErrno : errno;
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw WriteError(vtuPath + ": could not write the preview (" + std::to_string(bytes.size()) +
                     " bytes): " + std::strerror(e) + "; nothing was written (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw WriteError(vtuPath + ": could not move the preview into place: " + ec.message());
  }
}

}  // namespace shiprk
