// Building blocks of the post stage, shared by post.cpp and the tests. Each function works on
// data in memory (model, one frame, histories) so that it can be tested without a results file.
#pragma once

#include <vtkAlgorithm.h>
#include <vtkRenderWindow.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "shiprk/post.hpp"

namespace shiprk::post {

// --- files (files.cpp) -----------------------------------------------------------------------

/// Writes PATH through PATH.tmp and a rename, `body` writing the text. On a failed open, write
/// or rename the temporary is removed and shiprk::WriteError thrown, naming PATH.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& body);
/// Renames a finished temporary onto PATH; removes it and throws WriteError on failure.
void commitTemporary(const std::string& tmp, const std::string& path);
/// Runs `write` (a VTK writer whose file name is `tmp`), then renames tmp onto PATH. VTK's error
/// printing is held back; a failure removes tmp and throws WriteError naming PATH.
void writeWithVtk(vtkAlgorithm* writer, const std::function<bool()>& write, const std::string& tmp,
                  const std::string& path);

// --- field names -----------------------------------------------------------------------------

/// Names of the fields in the post outputs (.vtu, .xdmf, picture titles): the SI unit as a
/// suffix in the style of the CSV columns (`_m`, `_m_s`, `_Pa`, `_m2`), none for dimensionless
/// values, indices and flags. docs/post.md has the table.
namespace fieldname {
inline constexpr const char* kDisplacement = "displacement_m";
inline constexpr const char* kVelocity = "velocity_m_s";
inline constexpr const char* kPlasticStrainMid = "plastic_strain_mid";
inline constexpr const char* kPlasticStrainMax = "plastic_strain_max";
inline constexpr const char* kMisesMid = "mises_mid_Pa";
inline constexpr const char* kMisesMax = "mises_max_Pa";
inline constexpr const char* kThicknessStrain = "thickness_strain";
inline constexpr const char* kEroded = "eroded";
inline constexpr const char* kComponentId = "component_id";
inline constexpr const char* kMaterialId = "material_id";
inline constexpr const char* kThickness = "thickness_m";
inline constexpr const char* kArea = "area_m2";
/// Field data (one value per file): the frame's time, as ParaView and meshio read it.
inline constexpr const char* kTimeValue = "TimeValue";
/// Field data: the names of the components (materials), row c the name of component_id
/// (material_id) c, UTF-8 padded with zero bytes to the longest name (a UInt8 table: meshio
/// refuses VTK string arrays).
inline constexpr const char* kComponentNames = "component_names";
inline constexpr const char* kMaterialNames = "material_names";
}  // namespace fieldname

/// The rows of a name table (fieldname::kComponentNames), zero padding removed.
std::vector<std::string> readNameTable(vtkDataArray* table);

// --- VTK series (vtk_output.cpp) ------------------------------------------------------------

/// Cells whose stress point is eroded (torn, docs/erosion.md): its material has a failure
/// strain, the mid-surface plastic strain has reached it and the stress written is zero (the
/// solver writes an eroded point's Mises stress as 0; a point that flowed plastically and still
/// carries load never has exactly zero stress). Empty when no material can fail or the frame
/// lacks the fields.
std::vector<char> erodedCells(const ParticleModel& model, const Frame& frame);

/// The deformed mid-surface: points X + û, model cells as VTK_QUAD/VTK_TRIANGLE, point fields
/// displacement_m, velocity_m_s, plastic_strain_max; cell fields plastic_strain_mid,
/// plastic_strain_max, mises_mid_Pa, mises_max_Pa, thickness_strain, component_id,
/// material_id, thickness_m, eroded (1/0, where a material can fail); field data TimeValue
/// (the frame's time) and the name tables. Frame fields that are empty are left out.
vtkSmartPointer<vtkUnstructuredGrid> shellGrid(const ParticleModel& model, const Frame& frame);
/// The particles as VTK_VERTEX cells with the point fields of shellGrid plus area_m2,
/// component_id (first membership) and thickness_m; the field data of shellGrid.
vtkSmartPointer<vtkUnstructuredGrid> particleGrid(const ParticleModel& model, const Frame& frame);
/// The shell as solids between X + û ∓ h/2·fiber (current fibers where the frame has them):
/// quads become VTK_HEXAHEDRON, triangles VTK_WEDGE; the cell fields and field data of
/// shellGrid.
vtkSmartPointer<vtkUnstructuredGrid> thickShellGrid(const ParticleModel& model, const Frame& frame);

/// Writes a grid as binary .vtu (zlib), through PATH.tmp and a rename.
void writeVtu(const vtkSmartPointer<vtkUnstructuredGrid>& grid, const std::string& path);

/// One entry of a .pvd collection: file relative to the .pvd's folder.
struct PvdEntry {
  double time = 0.0;  ///< [s]
  int part = 0;
  std::string name;
  std::string file;
};
/// Writes the ParaView collection index, through PATH.tmp and a rename.
void writePvd(const std::string& path, const std::vector<PvdEntry>& entries);

// --- XDMF (xdmf.cpp) -------------------------------------------------------------------------

/// Writes an XDMF 3 file describing the results file `resultsPath` (a temporal collection of
/// its frames: reference positions, the cells of /model/cells/xdmf_mixed, the frame fields under
/// the names of `field`), every array a reference into the results file, which is named by its
/// path relative to the XDMF file's folder. Through PATH.tmp and a rename. Throws shiprk::Error
/// when the results file lacks the XDMF topology (older versions).
void writeXdmf(const ResultsReader& reader, const std::string& resultsPath,
               const std::string& xdmfPath);

// --- damage (damage.cpp) --------------------------------------------------------------------

/// Equivalent plastic strain per particle: the frame's particlePlasticStrainMax where it has
/// one value per particle, else the max over the adjacent cells' plasticStrainMax.
/// Throws shiprk::Error when the frame has neither.
std::vector<double> particlePlasticStrain(const ParticleModel& model, const Frame& frame);
/// Threshold per particle (see findDamageRegions).
std::vector<double> particleDamageThreshold(const ParticleModel& model, double threshold);
void writeDamageCsv(const std::vector<DamageRegion>& regions, const std::string& path);
nlohmann::json damageJson(const std::vector<DamageRegion>& regions);

// --- time histories (histories.cpp) ---------------------------------------------------------

/// d/dt of a 3-component series (3 values per sample) by central differences on the (possibly
/// uneven) sample times, one-sided at both ends; zero for a single sample.
std::vector<double> timeDerivative3(const std::vector<double>& time,
                                    const std::vector<double>& values);

/// A time series read from CSV: first column time [s], second value; the header line skipped.
struct Curve {
  std::string name;
  std::vector<double> t, v;
  bool reference = false;  ///< drawn dashed black beside the computed curves
  bool markers = false;    ///< drawn as points (circles) instead of a line
};
Curve readReferenceCurve(const std::string& path);

/// Writes the CSV of gauge g: time_s, ux_m, uy_m, uz_m, u_mag_m, vx_m_s, vy_m_s, vz_m_s,
/// ax_m_s2, ay_m_s2, az_m_s2. Velocity from the history, or by differences of the
/// displacement where the history has none; acceleration by central differences of velocity.
void writeGaugeCsv(const History& history, std::size_t g, const std::string& path);
/// Writes time_s, kinetic_J, internal_J, plastic_J, external_work_J, balance_J, time_step_s.
void writeEnergyCsv(const History& history, const std::string& path);
/// Gauge peaks and final values, final energies.
nlohmann::json historyJson(const History& history);
/// Throws shiprk::Error when the history's arrays disagree in length.
void checkHistory(const History& history);

// --- display (display.cpp) ------------------------------------------------------------------

/// The X display of this process's pictures: this Debian VTK renders through X only (no EGL,
/// no OSMesa). Set up on first use: DISPLAY where it is reachable and has GLX (its connection
/// kept open until exit), else a private Xvfb started for the process (stopped at exit), else
/// not usable, with the reason.
struct DisplayState {
  bool usable = false;
  bool privateServer = false;  ///< the Xvfb started for this process
  std::string name;            ///< e.g. ":99"
  std::string reason;          ///< why not usable
};
const DisplayState& renderDisplay();
/// renderDisplay().usable.
bool canRender();
/// Makes the window use the display's open connection instead of opening its own.
void useDisplay(vtkRenderWindow* window);
/// Why X display `name` cannot be rendered on (unreachable, no GLX); empty if it can. Tries
/// a connection of its own and closes it.
std::string displayProblem(const std::string& name);

// --- pictures (pictures.cpp) ----------------------------------------------------------------

/// Grey level (0…1) of torn cells in contour pictures.
inline constexpr double kTornGrey = 0.6;

/// What the post stage knows that the default contour picture uses.
struct ContourStyle {
  std::string colorMap = "viridis";  ///< "viridis" or "rainbow" (blue to red)
  /// The damaged spot to look at (reference configuration) [m]: the damage table's first
  /// region; empty: the particle of the largest plastic strain, else of the largest displacement.
  std::optional<Vec3> focus;
  /// The damage table's peak plastic strain: the colour range of "plastic_strain" reaches it.
  double peak = 0.0;
};

/// How a contour picture was drawn: the colour range and the camera (parallel projection).
struct ContourView {
  std::array<double, 2> range{};  ///< colour range, in the units of the scalar bar
  bool colourable = false;        ///< false: nothing to colour (all torn), no colour bar
  std::array<double, 3> position{}, focal{}, up{};  ///< [m]
  double parallelScale = 0.0;                       ///< half the picture's height [m]
  double scaleBar = 0.0;                            ///< length of the scale bar [m]
};

/// Contour of `field` ("plastic_strain", "mises", "displacement", or a cell/point array name
/// of shellGrid) on the deformed shell, written as PNG: scalar bar titled with name and unit,
/// torn cells grey, time (ms) top left, orientation triad bottom left, scale bar bottom right.
/// camera: position(3) focal(3) up(3), or empty for the default view (docs/post.md): the
/// damaged spot seen from the side the load came from, the whole structure fitted between the
/// time and the colour bar.
ContourView renderContour(const ParticleModel& model, const Frame& frame, const std::string& field,
                          int width, int height, const std::vector<double>& camera,
                          const std::string& pngPath, const ContourStyle& style = {});

/// XY line plot of the curves (each its own x values) with title, axis titles and a legend
/// right of the plot area;
/// logX / logY: logarithmic axes (all values of that axis must be positive).
/// Where a plot's parts landed, in pixels from the bottom left: x0, y0, x1, y1.
struct PlotLayout {
  std::array<float, 4> plot{};    ///< the plot area (inside the axes)
  std::array<float, 4> legend{};  ///< the legend's box
};
PlotLayout plotCurves(const std::vector<Curve>& curves, const std::string& title,
                      const std::string& xTitle, const std::string& yTitle, int width, int height,
                      const std::string& pngPath, bool logX = false, bool logY = false);

// --- driver (post.cpp) ----------------------------------------------------------------------

/// What postProcess needs from its input, so that a results file and frames in memory go
/// through the same code. frame(i) may read from disk.
struct Source {
  const ParticleModel* model = nullptr;
  const History* history = nullptr;
  const RunInfo* info = nullptr;  ///< may be null
  std::vector<double> times;      ///< [s], one per frame
  std::function<Frame(std::size_t)> frame;
  std::string label;  ///< where the data came from, for messages and the summary
  /// Writes the XDMF index of the source to the given path; empty where the source is no file.
  std::function<void(const std::string&)> xdmf;
};
PostSummary run(const Source& source, const PostOptions& options);

/// A name safe as part of a file name: [A-Za-z0-9_.-], others become '_'.
std::string fileSafe(const std::string& name);

}  // namespace shiprk::post
