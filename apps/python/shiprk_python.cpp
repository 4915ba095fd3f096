// The Python module `shiprk` (docs/python.md): scenes, the mesher, the solver, results and the
// post stage, with particle models and results as numpy arrays. shiprk::Error becomes a Python
// exception (shiprk.Error, a RuntimeError) with the library's message unchanged.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/model.hpp"
#include "shiprk/post.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

using Array = py::array_t<double>;
using IntArray = py::array_t<long long>;

/// A copy of `v` as a numpy array of the given shape (its size must be the product).
template <class T, class U = T>
py::array_t<U> toArray(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<U> a(shape);
  U* out = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<U>(v[i]);
  return a;
}

template <class T, class U = T>
py::array_t<U> toArray(const std::vector<T>& v) {
  return toArray<T, U>(v, {static_cast<py::ssize_t>(v.size())});
}

/// A particle model, with its arrays as numpy (copies, made once).
struct PyModel {
  shiprk::ParticleModel model;

  Array particles() const {
    const std::size_t n = model.numParticles();
    Array a({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    auto r = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i) {
      r(i, 0) = model.x[i];
      r(i, 1) = model.y[i];
      r(i, 2) = model.z[i];
    }
    return a;
  }
  /// Cells as an M × 4 table of particle indices; triangles end in -1.
  IntArray cells() const {
    const std::size_t m = model.numCells();
    IntArray a({static_cast<py::ssize_t>(m), py::ssize_t{4}});
    auto r = a.mutable_unchecked<2>();
    for (std::size_t c = 0; c < m; ++c) {
      const int b = model.cellOffset[c], e = model.cellOffset[c + 1];
      for (int k = 0; k < 4; ++k) r(c, k) = b + k < e ? model.cellNodes[b + k] : -1;
    }
    return a;
  }
  std::vector<std::string> componentNames() const {
    std::vector<std::string> names;
    for (const auto& c : model.components) names.push_back(c.name);
    return names;
  }
  py::list components() const {
    py::list l;
    for (const auto& c : model.components) {
      py::dict d;
      d["name"] = c.name;
      d["kind"] = c.kind;
      d["thickness"] = c.thickness;
      d["material"] =
          c.material >= 0 ? model.materials[static_cast<std::size_t>(c.material)].name : "";
      l.append(d);
    }
    return l;
  }
  py::dict particleSets() const {
    py::dict d;
    for (const auto& [name, ids] : model.particleSets)
      d[py::str(name)] = toArray<int, long long>(ids);
    return d;
  }
  /// The particles that belong to component `name` (a junction particle to each of its).
  IntArray componentParticles(const std::string& name) const {
    const int c = model.componentIndex(name);
    if (c < 0) {
      std::string known;
      for (const auto& k : model.components) known += (known.empty() ? "" : ", ") + k.name;
      throw shiprk::Error("component: no component '" + name + "' in the model, expected one of " +
                          known);
    }
    std::vector<long long> ids;
    for (std::size_t i = 0; i < model.numParticles(); ++i)
      if (model.membership(i, c) >= 0) ids.push_back(static_cast<long long>(i));
    return toArray(ids);
  }
};

/// Everything a results file holds, read at once: frames stacked along the first axis.
struct PyResults {
  PyModel model;
  Array times, displacement, velocity, plasticStrain, plasticStrainMid, particlePlasticStrain,
      mises;
  py::dict energies, gauges, info;
};

/// Frames' field `get` stacked as F × n (× 3 for `width` 3); NaN where a frame lacks the field
/// (output.fields left it out).
template <class Get>
Array stack(const std::vector<shiprk::Frame>& frames, std::size_t n, int width, Get get) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(frames.size()),
                                 static_cast<py::ssize_t>(n)};
  if (width > 1) shape.push_back(width);
  Array a(shape);
  double* out = a.mutable_data();
  const std::size_t per = n * static_cast<std::size_t>(width);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::vector<double>& v = get(frames[f]);
    for (std::size_t i = 0; i < per; ++i)
      out[f * per + i] = v.size() == per ? v[i] : std::numeric_limits<double>::quiet_NaN();
  }
  return a;
}

PyResults readResults(const std::string& path) {
  if (!fs::exists(path))
    throw shiprk::Error(path + ": no such file, expected a results file (results.h5)");
  shiprk::ResultsReader reader(path);
  PyResults r;
  r.model.model = reader.model();
  std::vector<shiprk::Frame> frames;
  for (std::size_t f = 0; f < reader.numFrames(); ++f) frames.push_back(reader.frame(f));
  const std::size_t n = r.model.model.numParticles(), m = r.model.model.numCells();
  r.times = toArray(reader.frameTimes());
  r.displacement = stack(frames, n, 3, [](const shiprk::Frame& fr) -> const std::vector<double>& {
    return fr.displacement;
  });
  r.velocity = stack(frames, n, 3, [](const shiprk::Frame& fr) -> const std::vector<double>& {
    return fr.velocity;
  });
  r.plasticStrain = stack(frames, m, 1, [](const shiprk::Frame& fr) -> const std::vector<double>& {
    return fr.plasticStrainMax;
  });
  r.plasticStrainMid = stack(
      frames, m, 1,
      [](const shiprk::Frame& fr) -> const std::vector<double>& { return fr.plasticStrainMid; });
  r.particlePlasticStrain =
      stack(frames, n, 1, [](const shiprk::Frame& fr) -> const std::vector<double>& {
        return fr.particlePlasticStrainMax;
      });
  r.mises = stack(frames, m, 1, [](const shiprk::Frame& fr) -> const std::vector<double>& {
    return fr.misesMax;
  });
  const shiprk::History& h = reader.history();
  r.energies["time"] = toArray(h.time);
  r.energies["kinetic"] = toArray(h.kineticEnergy);
  r.energies["internal"] = toArray(h.internalEnergy);
  r.energies["plastic_dissipation"] = toArray(h.plasticDissipation);
  r.energies["external_work"] = toArray(h.externalWork);
  r.energies["time_step"] = toArray(h.timeStep);
  if (!h.hourglassEnergy.empty()) r.energies["hourglass"] = toArray(h.hourglassEnergy);
  if (!h.rotationalKineticEnergy.empty())
    r.energies["rotational_kinetic"] = toArray(h.rotationalKineticEnergy);
  for (std::size_t g = 0; g < h.gaugeNames.size(); ++g) {
    py::dict d;
    const auto samples = static_cast<py::ssize_t>(h.gaugeDisplacement[g].size() / 3);
    d["time"] = toArray(h.time);
    d["displacement"] = toArray(h.gaugeDisplacement[g], {samples, 3});
    d["velocity"] =
        toArray(h.gaugeVelocity[g], {static_cast<py::ssize_t>(h.gaugeVelocity[g].size() / 3), 3});
    d["particle"] = h.gaugeParticle[g];
    d["position"] = h.gaugePosition[g];
    r.gauges[py::str(h.gaugeNames[g])] = d;
  }
  const shiprk::RunInfo& info = reader.info();
  r.info["version"] = info.version;
  r.info["status"] = info.status;
  r.info["steps"] = info.steps;
  r.info["threads"] = info.threads;
  r.info["wall_seconds"] = info.wallSeconds;
  r.info["time_step"] = info.timeStep;
  r.info["stable_time_step"] = info.stableTimeStep;
  r.info["end_time"] = info.endTime;
  r.info["energy_imbalance"] = info.energyImbalance;
  r.info["scene_hash"] = info.sceneHash;
  return r;
}

py::dict paramsDict(const shiprk::ParamSet& p) {
  py::dict d;
  d["type"] = p.type;
  for (const auto& [k, v] : p.numbers) d[py::str(k)] = v;
  for (const auto& [k, v] : p.strings) d[py::str(k)] = v;
  for (const auto& [k, v] : p.vectors) d[py::str(k)] = v;
  d["line"] = p.line;
  return d;
}

py::dict regionDict(const shiprk::DamageRegion& r) {
  py::dict d;
  d["id"] = r.id;
  d["particles"] = r.particles;
  d["area"] = r.area;
  d["extent_major"] = r.extentMajor;
  d["extent_minor"] = r.extentMinor;
  d["centroid"] = r.centroid;
  d["major_axis"] = r.majorAxis;
  d["minor_axis"] = r.minorAxis;
  d["peak_plastic_strain"] = r.peakPlasticStrain;
  d["components"] = r.components;
  return d;
}

py::dict runScene(const shiprk::Scene& scene, const PyModel& model, const std::string& outDir,
                  const py::object& progress, int threads) {
  if (threads < 1)
    throw shiprk::Error("threads: " + std::to_string(threads) + ", expected 1 or more");
  fs::create_directories(outDir);
  {  // the resolved scene travels with its results, as with `shiprk run`
    std::ofstream copy(fs::path(outDir) / "scene.yaml");
    copy << scene.text;
  }
  shiprk::RunOptions opt;
  opt.resultsPath = (fs::path(outDir) / "results.h5").string();
  opt.threads = threads;
  // The solver calls this from the thread that runs its loop (outside its parallel regions),
  // with the GIL released around the whole run: take it back for each line. Ctrl-C and an
  // exception raised by the callback stop the run (the half-written results file is removed).
  opt.progress = [&progress](const std::string& line) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!progress.is_none()) progress(line);
  };
  shiprk::RunInfo info;
  {
    py::gil_scoped_release release;
    info = shiprk::runAnalysis(scene, model.model, opt);
  }
  py::dict d;
  d["results"] = opt.resultsPath;
  d["status"] = info.status;
  d["steps"] = info.steps;
  d["threads"] = info.threads;
  d["wall_seconds"] = info.wallSeconds;
  d["time_step"] = info.timeStep;
  d["stable_time_step"] = info.stableTimeStep;
  d["end_time"] = info.endTime;
  d["energy_imbalance"] = info.energyImbalance;
  return d;
}

py::dict post(const std::string& resultsPath, const std::string& outDir, bool vtk, bool pictures,
              double damageThreshold, const std::vector<double>& times) {
  if (!fs::exists(resultsPath))
    throw shiprk::Error(resultsPath + ": no such file, expected a results file (results.h5)");
  shiprk::PostOptions opt;
  opt.outDir = outDir;
  opt.writeVtk = vtk;
  opt.writeXdmf = vtk;
  opt.writePictures = pictures;
  opt.damageThreshold = damageThreshold;
  opt.times = times;
  fs::create_directories(outDir);
  shiprk::PostSummary s;
  {
    py::gil_scoped_release release;
    s = shiprk::postProcess(resultsPath, opt);
  }
  py::dict d;
  py::list damage, holes;
  for (const auto& r : s.damage) damage.append(regionDict(r));
  for (const auto& r : s.holes) holes.append(regionDict(r));
  d["damage"] = damage;
  d["holes"] = holes;
  d["files"] = s.files;
  d["warnings"] = s.warnings;
  d["frames_written"] = s.framesWritten;
  d["seconds"] = s.seconds;
  d["summary"] = py::module_::import("json").attr("loads")(s.json);
  return d;
}

}  // namespace

PYBIND11_MODULE(shiprk, m) {
  m.doc() =
      "shiprk: meshfree (RKPM) elasto-plastic shells of ship structures. Scenes, the mesher, "
      "the solver, results as numpy arrays and the post stage (docs/python.md).";
  m.attr("__version__") = SHIPRK_VERSION;
  // Also RunError and WriteError, which derive from it.
  py::register_exception<shiprk::Error>(m, "Error", PyExc_RuntimeError);

  py::class_<shiprk::Scene>(m, "Scene", "A parsed, validated scene (docs/scene-format.md).")
      .def_static(
          "load",
          [](const std::string& path) {
            if (!fs::exists(path))
              throw shiprk::Error(path + ": no such file, expected a scene file (YAML)");
            return shiprk::parseScene(path);
          },
          py::arg("path"), "Reads and validates a scene file.")
      .def_static(
          "from_text",
          [](const std::string& text, const std::string& path) {
            return shiprk::parseSceneText(text, path);
          },
          py::arg("text"), py::arg("path"),
          "Parses scene text; `path` names it in messages and resolves relative files.")
      .def_readonly("path", &shiprk::Scene::path)
      .def_readonly("text", &shiprk::Scene::text)
      .def_readonly("hash", &shiprk::Scene::hash)
      .def_readonly("title", &shiprk::Scene::title)
      .def_readonly("warnings", &shiprk::Scene::warnings)
      .def_property_readonly("spacing", [](const shiprk::Scene& s) { return s.resolution.spacing; })
      .def_property_readonly("end_time", [](const shiprk::Scene& s) { return s.solver.endTime; })
      .def_property_readonly("analysis", [](const shiprk::Scene& s) { return s.solver.analysis; })
      .def_property_readonly("loads",
                             [](const shiprk::Scene& s) {
                               py::list l;
                               for (const auto& ld : s.loads) {
                                 py::dict d = paramsDict(ld.params);
                                 d["type"] = ld.type;
                                 d["line"] = ld.line;
                                 l.append(d);
                               }
                               return l;
                             })
      .def("__repr__", [](const shiprk::Scene& s) {
        return "<shiprk.Scene '" + s.title + "' from " + s.path + ">";
      });

  m.def(
      "read_scene",
      [](const std::string& path) {
        if (!fs::exists(path))
          throw shiprk::Error(path + ": no such file, expected a scene file (YAML)");
        return shiprk::parseScene(path);
      },
      py::arg("path"), "Same as Scene.load(path).");

  py::class_<PyModel>(m, "Model", "A particle model (docs/file-formats.md, /model).")
      .def_property_readonly("particles", &PyModel::particles, "N × 3 reference positions [m]")
      .def_property_readonly(
          "area", [](const PyModel& p) { return toArray(p.model.area); }, "N particle areas [m²]")
      .def_property_readonly("cells", &PyModel::cells,
                             "M × 4 particle indices of the cells; triangles end in -1")
      .def_property_readonly(
          "cell_component",
          [](const PyModel& p) { return toArray<int, long long>(p.model.cellComponent); },
          "M component index of each cell")
      .def_property_readonly("component_names", &PyModel::componentNames)
      .def_property_readonly("components", &PyModel::components,
                             "list of {name, kind, thickness, material}")
      .def_property_readonly("particle_sets", &PyModel::particleSets)
      .def_property_readonly("nominal_spacing",
                             [](const PyModel& p) { return p.model.nominalSpacing; })
      .def_property_readonly("num_particles",
                             [](const PyModel& p) { return p.model.numParticles(); })
      .def_property_readonly("num_cells", [](const PyModel& p) { return p.model.numCells(); })
      .def("component_particles", &PyModel::componentParticles, py::arg("name"),
           "indices of the particles of component `name`")
      .def(
          "save",
          [](const PyModel& p, const std::string& path) { shiprk::writeModel(path, p.model); },
          py::arg("path"), "writes the model file (model.h5)")
      .def("__repr__", [](const PyModel& p) {
        return "<shiprk.Model " + std::to_string(p.model.numParticles()) + " particles, " +
               std::to_string(p.model.numCells()) + " cells, " +
               std::to_string(p.model.components.size()) + " components>";
      });

  m.def(
      "mesh",
      [](const shiprk::Scene& scene, std::size_t maxParticles) {
        shiprk::MeshLimits limits;
        limits.maxParticles = maxParticles;
        PyModel p;
        py::gil_scoped_release release;
        p.model = shiprk::buildModel(scene, nullptr, limits);
        return p;
      },
      py::arg("scene"), py::arg("max_particles") = 0,
      "Meshes the scene's geometry into a particle model (0: no limit but memory).");
  m.def(
      "read_model",
      [](const std::string& path) {
        if (!fs::exists(path))
          throw shiprk::Error(path + ": no such file, expected a model file (model.h5)");
        return PyModel{shiprk::readModel(path)};
      },
      py::arg("path"));

  m.def("run", &runScene, py::arg("scene"), py::arg("model"), py::arg("out_dir"),
        py::arg("progress") = py::none(), py::arg("threads") = 1,
        "Runs the scene on the model, writing OUT_DIR/results.h5 and OUT_DIR/scene.yaml; "
        "progress(line) receives the solver's progress lines. Returns the run's summary.");

  py::class_<PyResults>(m, "Results", "A results file read at once (docs/python.md).")
      .def_readonly("model", &PyResults::model)
      .def_readonly("times", &PyResults::times, "F frame times [s]")
      .def_readonly("displacement", &PyResults::displacement, "F × N × 3 [m]")
      .def_readonly("velocity", &PyResults::velocity, "F × N × 3 [m/s]")
      .def_readonly("plastic_strain", &PyResults::plasticStrain,
                    "F × M equivalent plastic strain, max over the thickness points")
      .def_readonly("plastic_strain_mid", &PyResults::plasticStrainMid, "F × M, mid-surface")
      .def_readonly("particle_plastic_strain", &PyResults::particlePlasticStrain,
                    "F × N, area-weighted max of the adjacent cells")
      .def_readonly("mises", &PyResults::mises, "F × M von Mises stress, max over thickness [Pa]")
      .def_readonly("energies", &PyResults::energies,
                    "histories: time, kinetic, internal, plastic_dissipation, external_work, "
                    "time_step [s, J]")
      .def_readonly("gauges", &PyResults::gauges,
                    "name → {time, displacement (S × 3), velocity, particle, position}")
      .def_readonly("info", &PyResults::info)
      .def("__repr__", [](const PyResults& r) {
        return "<shiprk.Results " + std::to_string(r.times.size()) + " frames, " +
               std::to_string(r.model.model.numParticles()) + " particles>";
      });
  m.def("read_results", &readResults, py::arg("path"));

  m.def("post", &post, py::arg("results_path"), py::arg("out_dir"), py::arg("vtk") = true,
        py::arg("pictures") = true, py::arg("damage_threshold") = 0.0,
        py::arg("times") = std::vector<double>{},
        "The post stage (docs/post.md) into OUT_DIR; returns {damage, holes (lists of dicts), "
        "files, warnings, frames_written, seconds, summary (the JSON summary)}.");
}
