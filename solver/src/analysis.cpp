// runAnalysis: the set-up in its fixed order (stress points → shape functions → mass → loads;
// stable step → inertia scaling → constraints → step plan), then one of the analyses; the
// explicit one is the central-difference stepper with its hooks (stepper.hpp, run_hooks.hpp;
// docs/solver.md "The time loop"). Also the model's constraints, energies and output.
#include "analysis.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

#include "checkpoint.hpp"
#include "erosion.hpp"
#include "integration_correction.hpp"
#include "j2.hpp"
#include "parallel/chunked_sum.hpp"
#include "parallel/communicator.hpp"
#include "parallel/distributed_forces.hpp"
#include "parallel/distributed_step.hpp"
#include "parallel/partition.hpp"
#include "run_hooks.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "stepper.hpp"

#ifndef SHIPRK_VERSION
#define SHIPRK_VERSION "unknown"
#endif
#ifndef SHIPRK_BUILD_FLAGS
#define SHIPRK_BUILD_FLAGS "unknown"
#endif

namespace shiprk {

namespace {
/// A gauge farther than this many local spacings from its nearest particle is reported.
constexpr double kGaugeOffStructure = 3.0;
/// The fewest stress points a model may have (2 × 2 cells).
constexpr std::size_t kMinStressPoints = 4;
}  // namespace

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

/// "particle P at (x, y, z) m (component 'C')" for messages; C is the first membership's.
std::string particleWhere(const ParticleModel& model, std::size_t p) {
  const int c = model.memberComponent[model.memberOffset[p]];
  char b[256];
  std::snprintf(b, sizeof b, "particle %zu at (%.6g, %.6g, %.6g) m (component '%s')", p, model.x[p],
                model.y[p], model.z[p], model.components[c].name.c_str());
  return b;
}

namespace {

double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
Vec3 unit(const Vec3& a) {
  const double n = norm(a);
  return {a[0] / n, a[1] / n, a[2] / n};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// Two unit vectors spanning the plane normal to n.
void inPlaneAxes(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::fabs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  t1 = unit(cross(a, n));
  t2 = cross(n, t1);
}

}  // namespace

// --- ShellModel ------------------------------------------------------------------------------

ShellModel::ShellModel(const Scene& sc, const ParticleModel& m) : scene(sc), model(m) {
  const SolverControls& ctl = scene.solver;
  points = makeStressPoints(model, ctl.stressPointsPerCell);
  // With the Gauss rule (several points per cell) the cell is fully integrated: no zero-energy
  // modes to control, so no hourglass control (docs/solver.md, "Gauss points per cell").
  const bool gaussRule = ctl.stressPointsPerCell > 1;
  if (gaussRule && ctl.stabilisation == "strain_gradient")
    throw Error(
        "solver.stress_points_per_cell: 4 does not combine with stabilisation: strain_gradient "
        "(the Gauss rule needs no stabilisation)");
  stressTable = stressPointShapeFunctions(model, points, ctl.supportFactor,
                                          ctl.shapeFunctionBasis == "quadratic");
  if (ctl.integrationCorrection)
    applyVariationalConsistency(model, points, stressTable, ctl.supportFactor);
  particleTable = particleShapeFunctions(model, ctl.supportFactor);
  mass = lumpedMass(model, points, stressTable);
  // solver.stabilisation: strain_gradient replaces the hourglass control (no coefficient).
  const bool strainGradient = ctl.stabilisation == "strain_gradient";
  forces = std::make_unique<ShellForces>(
      model, points, stressTable, ctl.thicknessPoints,
      strainGradient || gaussRule ? 0.0 : ctl.hourglassCoefficient, HourglassVector::kReproducing,
      ctl.hourglassStiffness == "tangent",
      HourglassOptions{strainGradient || gaussRule ? 0.0 : ctl.membraneHourglassCoefficient,
                       ctl.hourglassBasis == "quadratic", ctl.membraneHourglassCurvature});
  if (strainGradient) {
    StrainGradientTable sg = strainGradientTable(model, points, stressTable, ctl.supportFactor);
    sg.terms = ctl.strainGradientTerms == "full" ? StrainGradientTerms::kFull
                                                 : StrainGradientTerms::kDirectional;
    forces->enableStrainGradient(std::move(sg), ctl.hourglassStiffness == "tangent");
  }
  if (ctl.membraneStrain == "projected") {
    MembranePatches patches = membranePatches(points);
    couplingTable = membraneCouplingTable(stressTable, patches);
    forces->enableMembraneProjection(std::move(patches));
  }
  loads = std::make_unique<ExternalLoads>(
      scene.loads, LoadContext{model, points, stressTable, particleTable, *forces, mass});
  constraints = std::make_unique<EssentialConstraints>();
}

void ShellModel::buildConstraints() {
  const std::size_t n = model.numParticles();
  std::vector<EssentialConstraint> driven, fixed;
  prescribedSpec.assign(n, -1);
  for (std::size_t b = 0; b < scene.boundaries.size(); ++b) {
    const BoundarySpec& spec = scene.boundaries[b];
    const std::vector<char> mask = spec.region.particleMask(model);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!mask[i]) continue;
      any = true;
      const int p = static_cast<int>(i);
      if (spec.type == "simply_supported") {
        // The physical translation along each fiber: a junction particle on a supported edge
        // gets one row per component; dependent rows are dropped by EssentialConstraints.
        for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
          const Vec3 y = {model.fiber[3 * k], model.fiber[3 * k + 1], model.fiber[3 * k + 2]};
          fixed.push_back(EssentialConstraint::translation(p, y));
          if (spec.edgeDirection) {
            // Hard: the fiber may turn about the edge only. Holding the rotation about the
            // edge normal alone is not enough: with the rotation about the fiber (no stiffness)
            // free, finite rotations about the edge and the fiber compose into the held one,
            // and dynamic relaxation creeps through that second-order mechanism (7² plate:
            // 607 335 iterations to an answer 7.7 % too soft; with the fiber held, 659).
            const Vec3 ne = cross(*spec.edgeDirection, y);
            if (norm(ne) < 1e-6)
              throw Error(scene.path, spec.line, "boundary_conditions.edge_direction",
                          "the edge direction is along the fiber at " + particleWhere(model, i) +
                              ": expected the direction of the supported edge, in the shell's "
                              "surface");
            fixed.push_back(EssentialConstraint::rotationAbout(p, unit(ne)));
            fixed.push_back(EssentialConstraint::rotationAbout(p, y));
          }
        }
      } else if (spec.type == "clamped") {
        for (int d = 0; d < 6; ++d) fixed.push_back(EssentialConstraint::fromDof(p, d));
      } else if (spec.type == "symmetry") {
        const double nn =
            std::sqrt(spec.normal[0] * spec.normal[0] + spec.normal[1] * spec.normal[1] +
                      spec.normal[2] * spec.normal[2]);
        if (!(nn > 0.0))
          throw Error(scene.path, spec.line, "boundaries.normal",
                      "a symmetry plane needs a non-zero normal [nx, ny, nz]");
        const Vec3 nrm = unit(spec.normal);
        Vec3 t1, t2;
        inPlaneAxes(nrm, t1, t2);
        fixed.push_back(EssentialConstraint::translation(p, nrm));
        fixed.push_back(EssentialConstraint::rotationAbout(p, t1));
        fixed.push_back(EssentialConstraint::rotationAbout(p, t2));
      } else if (spec.type == "fix") {
        for (int d = 0; d < 6; ++d)
          if (spec.dofs[d]) fixed.push_back(EssentialConstraint::fromDof(p, d));
      } else if (spec.type == "prescribed_velocity") {
        prescribedSpec[i] = static_cast<int>(b);
        for (int d = 0; d < 3; ++d) driven.push_back(EssentialConstraint::fromDof(p, d));
      } else {
        throw Error(scene.path, spec.line, "boundaries.type",
                    "unknown boundary type '" + spec.type +
                        "', expected simply_supported, clamped, symmetry, fix or "
                        "prescribed_velocity");
      }
    }
    if (!any)
      throw Error(scene.path, spec.line, "boundaries",
                  "the region of this '" + spec.type + "' boundary selects no particles");
  }
  // Driven rows first: where a particle is both driven and fixed, the drive wins.
  driven.insert(driven.end(), fixed.begin(), fixed.end());
  if (driven.empty()) {
    constraints = std::make_unique<EssentialConstraints>();
    return;
  }
  constraints =
      std::make_unique<EssentialConstraints>(driven, particleTable, mass.mass, mass.inertia);
}

void ShellModel::prescribedVelocities(double t, std::vector<double>& out) const {
  const auto& rows = constraints->rows();
  out.resize(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int b = prescribedSpec.empty() ? -1 : prescribedSpec[rows[r].particle];
    if (rows[r].rotation || b < 0) {
      out[r] = 0.0;
      continue;
    }
    const BoundarySpec& s = scene.boundaries[b];
    const double c = s.curve(t);
    out[r] = c * (s.velocity[0] * rows[r].direction[0] + s.velocity[1] * rows[r].direction[1] +
                  s.velocity[2] * rows[r].direction[2]);
  }
}

void ShellModel::initialVelocities(ShellState& state, double t0) {
  for (const InitialCondition& ic : scene.initial) {
    if (ic.type != "velocity")
      throw Error(scene.path, ic.line, "initial.type",
                  "unknown initial condition '" + ic.type + "', expected velocity");
    const std::vector<char> mask = ic.region.particleMask(model);
    for (std::size_t i = 0; i < model.numParticles(); ++i) {
      if (!mask[i]) continue;
      const int k = model.memberOffset[i];
      for (int d = 0; d < 3; ++d)
        state.v[3 * i + d] =
            ic.normalSpeed != 0.0 ? ic.normalSpeed * model.fiber[3 * k + d] : ic.velocity[d];
    }
  }
  if (constraints->size() > 0) {
    std::vector<double> pv;
    prescribedVelocities(t0, pv);
    constraints->project(state.v, state.omega, pv);
  }
}

// --- energies and fields -----------------------------------------------------------------------

double remainingSeconds(double done, double doneAtStart, double stepSeconds) {
  const double rate = (done - doneAtStart) / std::max(stepSeconds, 1e-9);
  return rate > 0.0 ? (1.0 - done) / rate : 0.0;
}

std::string hourglassEnergyWarning(const Energies& e, double time) {
  const double putIn = e.initialKinetic + std::fabs(e.external);
  if (!(putIn > 0.0)) return {};
  if (e.hourglass < -0.01 * putIn)
    return "the hourglass control has done negative work (" + num(e.hourglass) + " J, " +
           num(100.0 * e.hourglass / putIn) + " % of the energy put in) by t = " + num(time) +
           " s: it is driving the motion, results from here on are not to be trusted "
           "(docs/solver.md, known limitations)";
  if (e.hourglass > 0.1 * putIn)
    return "the hourglass energy (" + num(e.hourglass) + " J) is " +
           num(100.0 * e.hourglass / putIn) + " % of the energy put in at t = " + num(time) +
           " s (more than 10 %): the particle spacing is too coarse for the deformation, or "
           "solver.hourglass_coefficient is too large";
  return {};
}

double kineticEnergy(const LumpedMass& mass, const std::vector<double>& va,
                     const std::vector<double>& wa, const std::vector<double>& vb,
                     const std::vector<double>& wb, double* rotational) {
  // A fixed split into kChunks particle ranges, each summed in order, the partial sums added
  // in order: parallel, and the same bits for any thread count (no allocation).
  constexpr int kChunks = static_cast<int>(parallel::kKineticEnergyChunks);
  double partial[kChunks], partialRot[kChunks];
  const std::size_t n = mass.mass.size();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < kChunks; ++c) {
    double e = 0.0, er = 0.0;
    for (std::size_t i = n * c / kChunks; i < n * (c + 1) / kChunks; ++i) {
      double t[2];
      kineticEnergyTerms(mass, va, wa, vb, wb, i, t);
      e += t[0];
      er += t[1];
    }
    partial[c] = e;
    partialRot[c] = er;
  }
  double e = 0.0, er = 0.0;
  for (int c = 0; c < kChunks; ++c) e += partial[c], er += partialRot[c];
  if (rotational) *rotational = er;
  return e;
}

void physicalField(const ShapeFunctionTable& tab, const std::vector<double>& u,
                   std::vector<double>& out) {
  const std::size_t n = tab.numPoints();
  out.assign(3 * n, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    for (int j = tab.offset[i]; j < tab.offset[i + 1]; ++j)
      for (int d = 0; d < 3; ++d) out[3 * i + d] += tab.N[j] * u[3 * tab.particle[j] + d];
}

// --- output -----------------------------------------------------------------------------------

void guardWrite(const std::function<void()>& write, const std::string& after) {
  try {
    write();
  } catch (const WriteError&) {
    throw;
  } catch (const Error& e) {
    throw WriteError("write failed: " + std::string(e.what()) + after);
  }
}

RunOutput::RunOutput(const ShellModel& shell, const RunOptions& options, std::string spoolDir)
    : shell_(shell), options_(options), spool_(std::move(spoolDir)) {
  if (options.resultsPath.empty()) spool_.clear();
  if (!options.resultsPath.empty() && spool_.empty())
    guardWrite(
        [&] { writer_ = std::make_unique<ResultsWriter>(options.resultsPath, shell.model); });
  for (const Gauge& g : shell.scene.output.gauges) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < shell.model.numParticles(); ++i) {
      const double d =
          std::hypot(shell.model.x[i] - g.position[0], shell.model.y[i] - g.position[1],
                     shell.model.z[i] - g.position[2]);
      if (d < bd) bd = d, best = static_cast<int>(i);
    }
    // A gauge is meant to sit on the structure; one far off it (a typo, a length in mm) still
    // records the nearest particle, which the user must know to read its history right.
    const double localSpacing =
        shell.model.area.empty() ? 0.0 : std::sqrt(std::max(shell.model.area[best], 0.0));
    if (localSpacing > 0.0 && bd > kGaugeOffStructure * localSpacing)
      progress("WARNING: gauge '" + g.name + "' is " + num(bd) +
               " m from the structure (the local spacing is " + num(localSpacing) +
               " m); it records the nearest particle, #" + std::to_string(best) + " at (" +
               num(shell.model.x[best]) + ", " + num(shell.model.y[best]) + ", " +
               num(shell.model.z[best]) + ") m: check output.gauges[].position");
    history.gaugeNames.push_back(g.name);
    history.gaugeParticle.push_back(best);
    history.gaugePosition.push_back(g.position);
    history.gaugeDisplacement.emplace_back();
    history.gaugeVelocity.emplace_back();
  }
}

void RunOutput::progress(const std::string& line) const {
  if (options_.quiet) return;
  if (options_.progress)
    options_.progress(line);
  else
    std::cerr << line << '\n';
}

std::string RunOutput::spoolPath(std::size_t i) const {
  char name[32];
  std::snprintf(name, sizeof name, "frame-%06zu.h5", i);
  return (std::filesystem::path(spool_) / name).string();
}

void RunOutput::startSpool() {
  if (spool_.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(spool_, ec);
  guardWrite([&] {
    std::filesystem::create_directories(spool_, ec);
    if (ec) throw Error(spool_ + ": cannot create the frame directory: " + ec.message());
  });
}

void RunOutput::restore(double maxEnergy, std::size_t frames) {
  maxEnergy_ = maxEnergy;
  frames_ = frames;
  if (spool_.empty()) return;
  for (std::size_t i = 0; i < frames_; ++i)
    if (!std::filesystem::exists(spoolPath(i)))
      throw Error(spoolPath(i) + ": missing: the checkpoint needs the first " +
                  std::to_string(frames_) + " frames of its run in " + spool_);
}

void RunOutput::frame(const ShellState& state, const std::vector<double>& velocity) {
  const std::size_t index = frames_++;
  if (!writer_ && spool_.empty()) return;
  const ParticleModel& m = shell_.model;
  const std::size_t n = m.numParticles(), ns = shell_.points.size();
  const int nz = shell_.forces->thicknessPoints();
  Frame f;
  f.time = state.time;
  work_.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    work_[3 * i] = state.x[3 * i] - m.x[i];
    work_[3 * i + 1] = state.x[3 * i + 1] - m.y[i];
    work_[3 * i + 2] = state.x[3 * i + 2] - m.z[i];
  }
  physicalField(shell_.particleTable, work_, f.displacement);
  physicalField(shell_.particleTable, velocity, f.velocity);
  f.fiber = state.fiber;
  f.plasticStrainMid.resize(ns);
  f.plasticStrainMax.resize(ns);
  f.misesMid.resize(ns);
  f.misesMax.resize(ns);
  f.thicknessStrain.resize(ns);
  // Mid-surface point: ζ = 0 for odd n_z; for even n_z the larger of the two nearest.
  const int g0 = (nz - 1) / 2, g1 = nz / 2;
  for (std::size_t s = 0; s < ns; ++s) {
    const auto ms = [&](int g) { return state.material[s * nz + g]; };
    const Material& mat = shell_.forces->material(s);
    double pmax = 0.0, smax = 0.0;
    for (int g = 0; g < nz; ++g) {
      pmax = std::max(pmax, ms(g).plasticStrain);
      smax = std::max(smax, misesStress(ms(g).stress));
    }
    f.plasticStrainMax[s] = pmax;
    f.plasticStrainMid[s] = std::max(ms(g0).plasticStrain, ms(g1).plasticStrain);
    // A torn (eroded) point carries no stress; its stored stress is the last before tearing.
    if (shell_.forces->isEroded(state, s)) {
      f.misesMax[s] = f.misesMid[s] = f.thicknessStrain[s] = 0.0;
      continue;
    }
    f.misesMax[s] = smax;
    f.misesMid[s] = std::max(misesStress(ms(g0).stress), misesStress(ms(g1).stress));
    // Elastic estimate with σ33 = 0: ε33 = −ν/(1−ν)(ε11+ε22) = −ν(σ11+σ22)/E.
    const double s11 = 0.5 * (ms(g0).stress[0] + ms(g1).stress[0]);
    const double s22 = 0.5 * (ms(g0).stress[1] + ms(g1).stress[1]);
    f.thicknessStrain[s] = -mat.poissonRatio * (s11 + s22) / mat.youngsModulus;
  }
  if (shell_.points.multiplePerCell()) {
    // The file holds cell fields: with several stress points per cell, the largest plastic
    // strain and stress of the cell's points and the area-weighted mean thickness strain.
    const StressPoints& sp = shell_.points;
    for (std::size_t c = 0; c < m.numCells(); ++c) {
      double pm = 0.0, px = 0.0, sm = 0.0, sx = 0.0, ts = 0.0, w = 0.0;
      for (int s = sp.cellPoint[c]; s < sp.cellPoint[c + 1]; ++s) {
        pm = std::max(pm, f.plasticStrainMid[s]);
        px = std::max(px, f.plasticStrainMax[s]);
        sm = std::max(sm, f.misesMid[s]);
        sx = std::max(sx, f.misesMax[s]);
        ts += sp.weight[s] * f.thicknessStrain[s];
        w += sp.weight[s];
      }
      f.plasticStrainMid[c] = pm;
      f.plasticStrainMax[c] = px;
      f.misesMid[c] = sm;
      f.misesMax[c] = sx;
      f.thicknessStrain[c] = w > 0.0 ? ts / w : 0.0;
    }
    for (std::vector<double>* v :
         {&f.plasticStrainMid, &f.plasticStrainMax, &f.misesMid, &f.misesMax, &f.thicknessStrain})
      v->resize(m.numCells());
  }
  f.particlePlasticStrainMax.assign(n, 0.0);
  for (std::size_t c = 0; c < m.numCells(); ++c)
    for (int k = m.cellOffset[c]; k < m.cellOffset[c + 1]; ++k) {
      double& p = f.particlePlasticStrainMax[m.cellNodes[k]];
      p = std::max(p, f.plasticStrainMax[c]);
    }
  if (writer_)
    guardWrite([&] { writer_->appendFrame(f); });
  else
    guardWrite([&] { writeFrameFile(spoolPath(index), f); });
}

void RunOutput::sample(double time, const ShellState& state, const std::vector<double>& velocity,
                       const Energies& e, double dt) {
  history.time.push_back(time);
  history.kineticEnergy.push_back(e.kinetic);
  history.internalEnergy.push_back(e.internal);
  history.plasticDissipation.push_back(e.plastic);
  history.externalWork.push_back(e.external);
  history.timeStep.push_back(dt);
  history.hourglassEnergy.push_back(e.hourglass);
  history.rotationalKineticEnergy.push_back(e.rotationalKinetic);
  maxEnergy_ = std::max({maxEnergy_, e.kinetic, e.internal, std::fabs(e.external)});
  const ShapeFunctionTable& tab = shell_.particleTable;
  const ParticleModel& m = shell_.model;
  for (std::size_t g = 0; g < history.gaugeParticle.size(); ++g) {
    const int p = history.gaugeParticle[g];
    double u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    for (int j = tab.offset[p]; j < tab.offset[p + 1]; ++j) {
      const int J = tab.particle[j];
      const double X[3] = {m.x[J], m.y[J], m.z[J]};
      for (int d = 0; d < 3; ++d) {
        u[d] += tab.N[j] * (state.x[3 * J + d] - X[d]);
        v[d] += tab.N[j] * velocity[3 * J + d];
      }
    }
    for (int d = 0; d < 3; ++d) {
      history.gaugeDisplacement[g].push_back(u[d]);
      history.gaugeVelocity[g].push_back(v[d]);
    }
  }
}

void RunOutput::close(RunInfo& info, const Energies& e) {
  const double scale = std::max(
      {maxEnergy_, e.initialKinetic + std::fabs(e.external), std::numeric_limits<double>::min()});
  info.energyImbalance = std::fabs(e.error()) / scale;
  if (writer_) guardWrite([&] { writer_->close(history, info); });
  if (spool_.empty()) return;
  // The results file from the spooled frames: complete (renamed in) or absent.
  guardWrite(
      [&] { writer_ = std::make_unique<ResultsWriter>(options_.resultsPath, shell_.model); });
  for (std::size_t i = 0; i < frames_; ++i) {
    const Frame f = readFrameFile(spoolPath(i));
    guardWrite([&] { writer_->appendFrame(f); });
  }
  guardWrite([&] { writer_->close(history, info); });
  writer_.reset();
}

// --- the explicit loop -------------------------------------------------------------------------

namespace {

/// Where the hourglass work went, for the last progress line: the energy still stored in the
/// resultants (in torn stress points, which keep theirs as dissipated, and in live ones, by
/// component) and the rest, dissipated by the tangent-scaled loading. Empty without hourglass
/// work. It answers "which points hold the hourglass energy" (docs/ship-models.md, warship).
std::string hourglassBreakdown(const ShellModel& shell, const ShellState& state, double work) {
  std::vector<double> perPoint;
  const double stored = shell.forces->hourglassStoredEnergy(state, &perPoint);
  if (!(std::abs(work) > 0.0) || !(stored > 0.0)) return "";
  double eroded = 0.0;
  std::vector<std::pair<double, int>> byComp(shell.model.components.size());
  for (std::size_t c = 0; c < byComp.size(); ++c) byComp[c] = {0.0, static_cast<int>(c)};
  for (std::size_t s = 0; s < perPoint.size(); ++s) {
    if (shell.forces->isEroded(state, s))
      eroded += perPoint[s];
    else
      byComp[shell.points.component[s]].first += perPoint[s];
  }
  std::sort(byComp.rbegin(), byComp.rend());
  std::string out = "hourglass work " + num(work) + " J: stored " + num(stored) + " J (" +
                    num(eroded) + " J in torn stress points, " + num(stored - eroded) +
                    " J in live ones";
  for (std::size_t k = 0; k < byComp.size() && k < 3 && byComp[k].first > 0.0; ++k)
    out += std::string(k ? ", " : ": ") + num(100.0 * byComp[k].first / (stored - eroded)) +
           " % in '" + shell.model.components[byComp[k].second].name + "'";
  return out + "), " + num(work - stored) + " J dissipated by the tangent-scaled loading";
}

/// Scaled radius of gyration (mass-weighted RMS, in local spacings) above which a run warns:
/// set from the warship measurements of docs/solver.md "Rotational inertia scaling".
constexpr double kLargeGyration = 0.25;

}  // namespace

void checkRestart(const Scene& scene, const std::string& checkpointPath) {
  if (scene.solver.analysis == "linear_static")
    throw Error(
        "restart: a linear static run writes no checkpoints (it is one solve); run again "
        "without --restart");
  if (scene.solver.analysis == "static")
    throw Error(
        "restart: static (Newton) runs write no checkpoints, so there is nothing to continue; "
        "run again without --restart");
  if (scene.solver.analysis == "quasi_static")
    throw Error(
        "restart: quasi-static (dynamic relaxation) runs write no checkpoints, so there is "
        "nothing to continue; run again without --restart");
  if (checkpointPath.empty()) throw Error("restart: no checkpoint file given");
  if (!std::filesystem::exists(checkpointPath))
    throw Error(checkpointPath +
                ": no checkpoint to restart from (a run writes one every "
                "solver.checkpoint_interval s of wall time or checkpoint_steps steps, "
                "and when SIGINT or SIGTERM stops it; a run that finished removes it)");
  checkCheckpointScene(checkpointPath, scene);
}

namespace {

/// The analysis asked for, checked: a dynamic run needs an end time, the safety factor is in
/// (0, 1]; a restart needs its checkpoint; a fresh run with a checkpoint path refuses one left
/// by an unfinished run.
struct AnalysisKind {
  bool linearStatic = false;  ///< one sparse solve
  bool staticNewton = false;  ///< Newton on the probed tangent
  bool quasi = false;         ///< no end time, no checkpoints (also true for linear static)
};

AnalysisKind checkControls(const Scene& scene, const RunOptions& options) {
  const SolverControls& ctl = scene.solver;
  AnalysisKind k;
  // A linear static run is quasi-static as far as the set-up goes (no end time, no checkpoints).
  k.linearStatic = ctl.analysis == "linear_static";
  k.staticNewton = ctl.analysis == "static";
  k.quasi = ctl.analysis == "quasi_static" || k.linearStatic || k.staticNewton;
  if (!k.quasi && ctl.analysis != "dynamic")
    throw Error(scene.path, 0, "solver.analysis",
                "unknown analysis '" + ctl.analysis +
                    "', expected dynamic, quasi_static, static or linear_static");
  if (!k.quasi && !(ctl.endTime > 0.0))
    throw Error(scene.path, 0, "solver.end_time",
                "a dynamic analysis needs end_time > 0 s, got " + num(ctl.endTime));
  if (!(ctl.safetyFactor > 0.0 && ctl.safetyFactor <= 1.0))
    throw Error(scene.path, 0, "solver.safety_factor",
                num(ctl.safetyFactor) + " is outside (0, 1]");
  const std::string& cpPath = options.checkpointPath;
  if (options.restart && (k.quasi || cpPath.empty() || !options.checkOnly))
    checkRestart(scene, cpPath);
  if (!k.quasi && !cpPath.empty() && !options.checkOnly) {
    const bool there = std::filesystem::exists(cpPath);
    if (!options.restart && there)
      throw Error(cpPath + ": a checkpoint of an unfinished run is here (" +
                  describeCheckpoint(cpPath) +
                  "): continue it with --restart, or remove it to start again from t = 0");
  }
  return k;
}

/// Refuses a model without a stable step (the stiffness not positive, or no estimate).
void checkStableStep(const ParticleModel& model, const StableStep& st) {
  if (st.critical > 0.0 && std::isfinite(st.critical)) return;
  if (st.indefiniteParticle >= 0) {
    const std::string where = particleWhere(model, static_cast<std::size_t>(st.indefiniteParticle));
    throw Error("solver: no stable step exists: the linearised stiffness is not positive (the " +
                st.indefiniteBlock + " Lanczos estimate found the Rayleigh quotient " +
                num(st.indefiniteEigenvalue) + " 1/s² < 0), its mode concentrated at " + where +
                ". A stiffness that is not positive comes from fibers that point against the "
                "normals of the cells round them: a support domain reaching across a fold of "
                "one component (both sides of a fine bow or stern within one support radius), "
                "or normals oriented inconsistently. Refine the spacing there, split the "
                "component, or check the fibers in the mesh preview (model-preview.vtu)");
  }
  throw Error("solver: the stable step estimate failed (largest frequency " + num(st.omegaMax) +
              " rad/s); check the materials (E, ρ) and thicknesses");
}

/// The step of the run: safety × critical, or the forced solver.time_step (refused above the
/// critical step unless allowed); for dynamics the number of steps, the step then evened out
/// to land on end_time.
struct StepPlan {
  double dt = 0.0;
  long nsteps = 0;  ///< 0 for quasi-static runs
};

StepPlan planSteps(const Scene& scene, const StableStep& st, bool quasi,
                   const std::string& limitingWhere) {
  const SolverControls& ctl = scene.solver;
  StepPlan plan;
  plan.dt = ctl.safetyFactor * st.critical;
  if (ctl.timeStep) {
    plan.dt = *ctl.timeStep;
    if (!(plan.dt > 0.0))
      throw Error(scene.path, 0, "solver.time_step", "expected a positive step");
    if (plan.dt > st.critical && !ctl.allowUnstableStep)
      throw Error(scene.path, 0, "solver.time_step",
                  "the forced step " + num(plan.dt) + " s is above the estimated stable step " +
                      num(st.critical) + " s (2/ω_max, ω_max = " + num(st.omegaMax) + " rad/s)" +
                      (limitingWhere.empty() ? "" : " (limited at " + limitingWhere + ")") +
                      "; central difference would diverge. Use at most " + num(st.critical) +
                      " s, remove time_step to use " + num(ctl.safetyFactor) +
                      " × the stable step, or set allow_unstable_step: true");
  }
  if (!quasi) {
    plan.nsteps = std::max(1L, static_cast<long>(std::ceil(ctl.endTime / plan.dt - 1e-9)));
    plan.dt = ctl.endTime / static_cast<double>(plan.nsteps);  // constant step landing on end_time
  }
  return plan;
}

/// The set-up's progress lines: sizes, the stable step and where it is limited, damping, the
/// inertia scaling and its warning, the forced step, the loads' warnings.
void reportSetUp(const ShellModel& shell, const StableStep& st, double undampedCritical,
                 const StepPlan& plan, bool quasi, bool scaledForForcedStep,
                 const std::string& limitingWhere, int threads, const RunOutput& output) {
  const ParticleModel& model = shell.model;
  const SolverControls& ctl = shell.scene.solver;
  const double dt = plan.dt;
  const std::size_t slots = shell.stressTable.particle.size();
  output.progress("shiprk solver " + std::string(SHIPRK_VERSION) + ": " +
                  std::to_string(model.numParticles()) + " particles, " +
                  std::to_string(shell.points.size()) + " stress points × " +
                  std::to_string(ctl.thicknessPoints) + " thickness points, " +
                  num(static_cast<double>(slots) / std::max<std::size_t>(1, shell.points.size())) +
                  " neighbours per stress point, mass " + num(shell.mass.totalMass) + " kg, " +
                  std::to_string(shell.constraints->size()) + " constraint rows, " +
                  std::to_string(threads) + " threads");
  output.progress("stable step " + num(st.critical) + " s (ω_max " + num(st.omegaMax) +
                  " rad/s; translational " + num(st.omegaTranslational) + ", rotational " +
                  num(st.omegaRotational) + "); element bound Δ/c " + num(st.elementBound) +
                  " s; using Δt = " + num(dt) + " s" +
                  (quasi ? "" : ", " + std::to_string(plan.nsteps) + " steps"));
  if (!limitingWhere.empty())
    output.progress("the step is limited at " + limitingWhere +
                    ", where the highest mode is concentrated");
  if (const double g = shell.loads->dampingRate(); g > 0.0)
    output.progress(std::string(g * dt > 0.3 ? "WARNING: " : "") +
                    "fluid-structure damping (rate up to " + num(g) + " 1/s) lowers the " +
                    "stable step from " + num(undampedCritical) + " s to " + num(st.critical) +
                    " s; γΔt = " + num(g * dt) +
                    (g * dt > 0.3 ? " > 0.3: the radiation term is inaccurate (lagged velocity), "
                                    "lower solver.safety_factor (docs/loads.md §4.5)"
                                  : ""));
  if (st.inertiaScale > 1.0) {
    // How large the scaled rotary inertia is against the mesh: its radius of gyration
    // √(J/m) in spacings √(area). Near 1, bending waves a few spacings long carry as much
    // rotary as translational inertia, and the answer depends on the scaling (measured on the
    // warship's midship block: docs/solver.md "Rotational inertia scaling").
    // Mass-weighted RMS over the particles: a few small cells at junctions (where the ratio
    // is largest) do not carry the bending waves.
    double sumJ = 0.0, sumM = 0.0;
    for (std::size_t i = 0; i < model.numParticles(); ++i)
      if (shell.mass.mass[i] > 0.0 && model.area[i] > 0.0)
        sumJ += shell.mass.inertia[i] / model.area[i], sumM += shell.mass.mass[i];
    const double gyration = sumM > 0.0 ? std::sqrt(sumJ / sumM) : 0.0;
    output.progress(
        "rotational inertia scaled by " + num(st.inertiaScale) + " so that the rotational step " +
        (ctl.rotationalInertiaMargin > 1.0 && !quasi
             ? "is " + num(ctl.rotationalInertiaMargin) + " × the "
             : std::string("matches the ")) +
        (scaledForForcedStep ? "forced one / safety_factor" : "translational one") +
        "; radius of gyration " + num(gyration) + " × the local spacing (mass-weighted RMS)");
    if (!quasi && gyration > kLargeGyration)
      output.progress(
          "WARNING: the scaled rotary inertia is not small against the mesh: radius of "
          "gyration " +
          num(gyration) + " × the local spacing (mass-weighted RMS, above " + num(kLargeGyration) +
          "); the response of bending waves a few spacings long depends on the scaling there "
          "(docs/solver.md \"Rotational inertia scaling\"). The scaling follows the step: "
          "force a smaller solver.time_step, or lower solver.rotational_inertia_margin");
  }
  if (ctl.timeStep && dt > st.critical)
    output.progress("WARNING: forced step above the stable step (allow_unstable_step)");
  for (const auto& w : shell.loads->warnings()) output.progress("WARNING: " + w);
}

/// The partition of a distributed run, one progress line (rank 0): per rank the owned stress
/// points and particles, the ghosts and the boundary slots sent per step (smallest–largest),
/// and the cost imbalance, largest rank's stress-point cost over the mean. Collective.
void reportPartition(const ShellModel& shell, const parallel::Ownership& own,
                     const parallel::DistributedForces& forces, const parallel::Halo& halo,
                     const parallel::Communicator& comm, const RunOutput& output) {
  const std::size_t r = static_cast<std::size_t>(comm.rank());
  const std::vector<double> cost = parallel::stressPointCosts(
      shell.model, shell.points, shell.stressTable, shell.scene.solver.thicknessPoints);
  double mine = 0.0, total = 0.0;
  for (std::size_t s = 0; s < cost.size(); ++s) {
    total += cost[s];
    if (s >= own.pointStart[r] && s < own.pointStart[r + 1]) mine += cost[s];
  }
  const std::vector<std::int64_t> counts = comm.allGather(std::vector<std::int64_t>{
      static_cast<std::int64_t>(own.pointStart[r + 1] - own.pointStart[r]),
      static_cast<std::int64_t>(own.particleStart[r + 1] - own.particleStart[r]),
      static_cast<std::int64_t>(halo.ghosts.size()),
      static_cast<std::int64_t>(forces.sentSlots())});
  const double worst = comm.max(mine);
  const double ratio = total > 0.0 ? worst / (total / comm.size()) : 1.0;
  auto range = [&](int k) {
    std::int64_t lo = counts[static_cast<std::size_t>(k)], hi = lo;
    for (std::size_t q = static_cast<std::size_t>(k); q < counts.size(); q += 4)
      lo = std::min(lo, counts[q]), hi = std::max(hi, counts[q]);
    return std::to_string(lo) + "–" + std::to_string(hi);
  };
  output.progress("distributed over " + std::to_string(comm.size()) +
                  " ranks (docs/parallel.md): per rank " + range(0) + " stress points, " +
                  range(1) + " particles, " + range(2) + " ghosts, " + range(3) +
                  " boundary slots sent per step; cost imbalance " + num(ratio) +
                  " (largest / mean)");
}

/// The per-rank timings of a distributed run's steps, one progress line per rank (rank 0):
/// owned and ghost counts, compute, exchange and waiting. Returns the load imbalance, the
/// slowest rank's compute over the mean. Collective.
double reportRankTimes(const parallel::Ownership& own, const parallel::DistributedStep& step,
                       const parallel::Communicator& comm, const RunOutput& output) {
  const std::size_t r = static_cast<std::size_t>(comm.rank());
  const parallel::StepTimes& t = step.times();
  const std::vector<double> all = comm.allGather(
      std::vector<double>{static_cast<double>(own.pointStart[r + 1] - own.pointStart[r]),
                          static_cast<double>(own.particleStart[r + 1] - own.particleStart[r]),
                          static_cast<double>(step.halo().ghosts.size()), t.compute(), t.exchange,
                          t.wait, t.step, t.computeCpu(), t.waitCpu});
  constexpr std::size_t kFields = 9;
  double worst = 0.0, mean = 0.0;
  for (int q = 0; q < comm.size(); ++q) {
    const double* f = &all[kFields * static_cast<std::size_t>(q)];
    worst = std::max(worst, f[3]);
    mean += f[3] / comm.size();
    const double steps = std::max<double>(1.0, static_cast<double>(t.steps));
    auto count = [](double c) { return std::to_string(static_cast<long>(c)); };
    output.progress("rank " + std::to_string(q) + ": " + count(f[0]) + " stress points, " +
                    count(f[1]) + " particles, " + count(f[2]) + " ghosts; per step compute " +
                    num(1e6 * f[3] / steps) + " µs, exchange " + num(1e6 * f[4] / steps) +
                    " µs, waiting " + num(1e6 * f[5] / steps) + " µs (" +
                    num(100.0 * (f[4] + f[5]) / std::max(f[6], 1e-300)) +
                    "% of the step); CPU per step " + num(1e6 * f[7] / steps) +
                    " µs outside the MPI calls, " + num(1e6 * f[8] / steps) + " µs in them");
  }
  return mean > 0.0 ? worst / mean : 1.0;
}

/// The explicit dynamics: the central difference with its hooks (energy watch, output,
/// checkpoints, progress), from t = 0 or from the checkpoint; then the results file.
void runExplicit(ShellModel& shell, ShellState& state, const StableStep& st, const StepPlan& plan,
                 RunOutput& output, RunInfo& info, const RunOptions& options, const RunClock& clock,
                 const parallel::Communicator& comm) {
  const Scene& scene = shell.scene;
  const std::string& cpPath = options.checkpointPath;
  const long nsteps = plan.nsteps;
  // Over several ranks: each advances its own particles and evaluates its own stress points
  // with its ghosts (parallel/distributed_step.hpp); the state is gathered where the output
  // reads every particle or point (history samples, frames, progress and closing lines).
  std::unique_ptr<parallel::DistributedForces> distributed;
  std::unique_ptr<parallel::DistributedStep> distStep;
  parallel::Ownership own;
  if (comm.distributed()) {
    own = parallel::partitionModel(shell.model, shell.points, shell.stressTable,
                                   scene.solver.thicknessPoints, comm.size());
    distributed =
        std::make_unique<parallel::DistributedForces>(comm, *shell.forces, shell.stressTable, own);
    distStep = std::make_unique<parallel::DistributedStep>(comm, shell, own, *distributed);
  }
  auto syncPoints = [&](ShellState& s) {
    if (distributed) parallel::gatherPointStates(comm, own, s);
  };
  if (distributed) reportPartition(shell, own, *distributed, distStep->halo(), comm, output);
  CentralDifference stepper(shell, plan.dt, distributed.get(), distStep.get());
  // Everything the loop carries from step to step is in state, the stepper's external forces,
  // loop and output: exactly what a checkpoint holds (checkpoint.hpp).
  LoopState loop;
  loop.nsteps = nsteps;
  loop.dt = plan.dt;
  Energies& e = loop.energies;
  const std::string modelHash = cpPath.empty() ? std::string() : modelFingerprint(shell.model);
  if (options.restart) {
    loop = readCheckpoint(cpPath, scene, modelHash, nsteps, plan.dt, state, stepper.externalForce(),
                          stepper.externalMoment(), output);
    info.restartedFrom = loop.step;
    output.progress("restart: continuing from " + cpPath + " at step " + std::to_string(loop.step) +
                    " of " + std::to_string(nsteps) + " (t = " + num(state.time) + " s, " +
                    std::to_string(output.frames()) + " frames, " +
                    std::to_string(output.history.time.size()) + " history samples)");
  }
  const double wallBefore = loop.wallSeconds;  // compute time of earlier segments
  // The hooks, in the order they run after each step: the watch before any output of a step
  // (no NaN is written), the checkpoint after that step's output.
  EnergyWatch watch(shell, st, loop);
  CheckpointHook checkpoints(shell, options, modelHash, loop, output, info, clock, wallBefore,
                             loop.step);
  OutputHook out(shell, output, loop, checkpoints);
  ProgressHook progress(shell, output, loop, info, clock, wallBefore, watch.floor());
  StateSync sync(out);
  if (distributed) {
    progress.agreeAcross([&comm](bool due) { return comm.max(due ? 1.0 : 0.0) > 0.0; }, syncPoints);
    // The serial checkpoint's datasets in global order, so that any rank count, or the serial
    // build, continues it: written by every rank together, each its own rows (parallel HDF5,
    // which -DSHIPRK_MPI=ON builds have).
    if (checkpoints.active() && !RecordWriter::parallelAvailable())
      throw Error("checkpoints of distributed runs need the parallel HDF5 (docs/parallel.md)");
    const std::size_t r = static_cast<std::size_t>(comm.rank());
    const CheckpointPart part{comm.handle(),           distStep->particleBegin(),
                              distStep->particleEnd(), distStep->memberBegin(),
                              distStep->memberEnd(),   own.pointStart[r],
                              own.pointStart[r + 1],   shell.points.size()};
    checkpoints.agreeAcross([&comm](double v) { return comm.max(v); }, part, comm.rank() == 0);
  }
  if (!options.restart) {
    output.startSpool();
    stepper.start(state, e);
    out.setup(StepView{0, nsteps, 0.0, plan.dt, false, state, e, stepper});
    stepper.halfStep(state);
  }
  std::vector<StepHook*> hooks{&watch, &out, &checkpoints, &progress};
  if (distributed) hooks.insert(hooks.begin() + 1, &sync);  // before the output reads the state
  const long done = runSteps(stepper, state, e, loop.step + 1, nsteps, hooks);
  if (done < nsteps) return;  // stopped by a signal after its checkpoint: info says so

  std::string imbalance;  // for the closing line
  if (distStep) {
    info.loadImbalance = reportRankTimes(own, *distStep, comm, output);
    imbalance = ", load imbalance " + num(info.loadImbalance) + " (slowest rank / mean) over " +
                std::to_string(comm.size()) + " ranks";
  }
  info.steps = nsteps;
  info.status = "complete";
  info.wallSeconds = wallBefore + clock.elapsed();
  // Distributed: the last step's output gathered the state; the loads too, for writeFinal.
  if (distributed && checkpoints.active()) stepper.gatherCheckpointState(state);
  stepper.releaseWorkArrays();  // not needed to write the results (fext, mext are: a checkpoint)
  try {
    output.close(info, e);
  } catch (const WriteError& ex) {
    // Every step is done: keep them in a checkpoint, so that --restart only writes the results.
    // If that write fails too, the previous checkpoint stays (writeCheckpoint renames in).
    checkpoints.writeFinal(StepView{nsteps, nsteps, state.time, plan.dt, true, state, e, stepper});
    throw WriteError(ex.what() + checkpoints.intact());
  }
  syncPoints(state);  // the closing lines read every point
  // The results are complete: the checkpoint and frames are not needed.
  if (checkpoints.active() && checkpoints.writes()) {
    std::error_code ec;
    std::filesystem::remove(cpPath, ec);
    std::filesystem::remove(cpPath + ".tmp", ec);  // left by a run killed while writing one
    if (!output.spoolDir().empty()) std::filesystem::remove_all(output.spoolDir(), ec);
  }
  if (const std::string h = hourglassBreakdown(shell, state, e.hourglass); !h.empty())
    output.progress(h);
  const std::string eroded = progress.erodedNote(state);
  output.progress("done: " + std::to_string(nsteps) + " steps in " + clockText(info.wallSeconds) +
                  ", energy imbalance " + num(100.0 * info.energyImbalance) + "%" +
                  (eroded.empty() ? "" : ", " + eroded) + imbalance);
}

}  // namespace

// The run in its fixed order: the controls checked; the model discretised (ShellModel); the
// stable step estimated under its policy and the rotational inertia scaling applied; the
// constraints built on the scaled mass; the step planned; the set-up reported; then one of the
// three analyses.
RunInfo runAnalysis(const Scene& scene, const ParticleModel& model, const RunOptions& options) {
  return runAnalysis(scene, model, options, parallel::Communicator::world());
}

RunInfo runAnalysis(const Scene& scene, const ParticleModel& model, const RunOptions& allOptions,
                    const parallel::Communicator& comm) {
  // Over several ranks rank 0 writes and reports; the others compute only.
  RunOptions quietOptions;
  if (comm.rank() != 0) {
    quietOptions = allOptions;
    quietOptions.resultsPath.clear();
    quietOptions.quiet = true;
    quietOptions.progress = nullptr;
  }
  const RunOptions& options = comm.rank() != 0 ? quietOptions : allOptions;
  if (comm.distributed()) {
    if (scene.solver.analysis != "dynamic")
      throw Error(scene.path, 0, "solver.analysis",
                  "a " + scene.solver.analysis + " analysis runs on one rank only (" +
                      std::to_string(comm.size()) +
                      " ranks here): distributed runs are explicit dynamics (docs/parallel.md)");
  }
  const RunClock clock;
  // gmsh (and others) may have reset the OpenMP thread count of the process.
  const int threads = std::max(1, options.threads);
  omp_set_num_threads(threads);
  model.validate();
  const SolverControls& ctl = scene.solver;
  const AnalysisKind kind = checkControls(scene, options);
  const bool quasi = kind.quasi;

  RunInfo info;
  info.version = SHIPRK_VERSION;
  info.buildFlags = SHIPRK_BUILD_FLAGS;
  info.sceneText = scene.text;
  info.sceneHash = scene.hash;
  info.threads = threads;
  info.endTime = ctl.endTime;

  ShellModel shell(scene, model);
  // Fewer cells than 2 × 2 cannot carry a bending field (one stress point has no neighbour to
  // balance its hourglass modes), and with every particle on a supported edge nothing is left
  // to move: such a run "completes" with an energy balance that means nothing.
  if (shell.points.size() < kMinStressPoints)
    throw Error(scene.path, 0, "resolution.spacing",
                "the model has " + std::to_string(shell.points.size()) +
                    " stress point(s), expected at least " + std::to_string(kMinStressPoints) +
                    " (2 x 2 cells): lower the spacing (now " + num(scene.resolution.spacing) +
                    " m) to at most half the smallest part's size");
  const StableStepPolicy policy = stableStepPolicy(ctl, quasi);
  StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points, policy);
  scaleRotationalInertia(shell.mass, st.inertiaScale);  // before the constraints use the mass
  const bool scaledForForcedStep = policy.referenceOmega > st.omegaTranslational;
  // Velocity-dependent loads (fsi radiation damping) lower the stable step (loads.hpp).
  const double undampedCritical = st.critical;
  if (const double g = shell.loads->dampingRate(); g > 0.0)
    st.critical = dampedCriticalStep(st.critical, g);
  shell.buildConstraints();
  info.stableTimeStep = st.critical;
  checkStableStep(model, st);
  const std::string limitingWhere =
      st.limitingParticle >= 0 ? particleWhere(model, static_cast<std::size_t>(st.limitingParticle))
                               : std::string();
  const StepPlan plan = planSteps(scene, st, quasi, limitingWhere);
  info.timeStep = plan.dt;

  std::string spool;
  if (!quasi && !options.checkpointPath.empty()) {
    std::filesystem::path sp(options.checkpointPath);
    spool = (sp.parent_path() / (sp.stem().string() + "-frames")).string();
  }
  RunOutput output(shell, options, spool);
  reportSetUp(shell, st, undampedCritical, plan, quasi, scaledForForcedStep, limitingWhere, threads,
              output);
  if (options.checkOnly) {
    info.status = "checked";
    info.wallSeconds = clock.elapsed();
    return info;
  }

  ShellState state;
  state.initialise(model, shell.points.size(), ctl.thicknessPoints);
  // The quasi-static analyses add their own time to this before they write the results file
  // (its run info is what `shiprk study` reads as the cost).
  if (quasi) info.wallSeconds = clock.elapsed();
  if (kind.linearStatic)
    runLinearStatic(shell, state, plan.dt, output, info);
  else if (kind.staticNewton)
    runStaticNewton(shell, state, plan.dt, output, info);
  else if (quasi)
    runDynamicRelaxation(shell, state, plan.dt, output, info);
  else
    runExplicit(shell, state, st, plan, output, info, options, clock, comm);
  if (quasi) info.wallSeconds = clock.elapsed();
  return info;
}

}  // namespace shiprk
