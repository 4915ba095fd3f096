// runAnalysis: setup (stress points → shape functions → mass → stable step → constraints →
// loads), the central-difference loop with its energy watch, and output (docs/solver.md).
#include "analysis.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

#include "checkpoint.hpp"
#include "erosion.hpp"
#include "integration_correction.hpp"
#include "integrator.hpp"
#include "j2.hpp"
#include "shiprk/error.hpp"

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

std::string clock(double s) {
  char b[32];
  if (s < 120.0)
    std::snprintf(b, sizeof b, "%.1fs", s);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return b;
}

}  // namespace

// --- ShellModel ------------------------------------------------------------------------------

ShellModel::ShellModel(const Scene& sc, const ParticleModel& m) : scene(sc), model(m) {
  const SolverControls& ctl = scene.solver;
  points = makeStressPoints(model);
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
      strainGradient ? 0.0 : ctl.hourglassCoefficient, HourglassVector::kReproducing,
      ctl.hourglassStiffness == "tangent",
      HourglassOptions{strainGradient ? 0.0 : ctl.membraneHourglassCoefficient,
                       ctl.hourglassBasis == "quadratic", ctl.membraneHourglassCurvature});
  if (strainGradient) {
    StrainGradientTable sg = strainGradientTable(model, points, stressTable, ctl.supportFactor);
    sg.terms = ctl.strainGradientTerms == "full" ? StrainGradientTerms::kFull
                                                 : StrainGradientTerms::kDirectional;
    forces->enableStrainGradient(std::move(sg), ctl.hourglassStiffness == "tangent");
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
  constexpr int kChunks = 64;
  double partial[kChunks], partialRot[kChunks];
  const std::size_t n = mass.mass.size();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < kChunks; ++c) {
    double e = 0.0, er = 0.0;
    for (std::size_t i = n * c / kChunks; i < n * (c + 1) / kChunks; ++i) {
      double t = 0.0, r = 0.0;
      for (int d = 0; d < 3; ++d) {
        const double v = 0.5 * (va[3 * i + d] + vb[3 * i + d]);
        const double w = 0.5 * (wa[3 * i + d] + wb[3 * i + d]);
        t += v * v;
        r += w * w;
      }
      e += 0.5 * (mass.mass[i] * t + mass.inertia[i] * r);
      er += 0.5 * mass.inertia[i] * r;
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

/// What the deformed state shows at a blow-up, for the report: the most distorted cell (signed
/// area of its current corner polygon, oriented by its current fibers, over its reference area:
/// ≤ 0 inverted, < 0.1 collapsed) and the largest equivalent plastic strain if above 100%.
/// Empty if neither is remarkable.
std::string deformedStateFindings(const ShellModel& shell, const ShellState& state) {
  const ParticleModel& m = shell.model;
  std::string out;
  double minRatio = std::numeric_limits<double>::infinity();
  std::size_t worstCell = 0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    const int b = m.cellOffset[c], e = m.cellOffset[c + 1], comp = m.cellComponent[c];
    double a[3] = {0, 0, 0}, a0[3] = {0, 0, 0}, f[3] = {0, 0, 0};
    for (int k = b; k < e; ++k) {
      const int i = m.cellNodes[k], j = m.cellNodes[k + 1 < e ? k + 1 : b];
      const double* p = &state.x[3 * i];
      const double* q = &state.x[3 * j];
      a[0] += p[1] * q[2] - p[2] * q[1];
      a[1] += p[2] * q[0] - p[0] * q[2];
      a[2] += p[0] * q[1] - p[1] * q[0];
      a0[0] += m.y[i] * m.z[j] - m.z[i] * m.y[j];
      a0[1] += m.z[i] * m.x[j] - m.x[i] * m.z[j];
      a0[2] += m.x[i] * m.y[j] - m.y[i] * m.x[j];
      const int mk = m.membership(static_cast<std::size_t>(i), comp);
      if (mk >= 0)
        for (int d = 0; d < 3; ++d) f[d] += state.fiber[3 * mk + d];
    }
    const double ref = std::sqrt(a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2]);
    const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(ref > 0.0) || !(fn > 0.0)) continue;
    const double ratio = (a[0] * f[0] + a[1] * f[1] + a[2] * f[2]) / (fn * ref);
    if (ratio < minRatio || !std::isfinite(ratio)) {
      minRatio = ratio;
      worstCell = c;
      if (!std::isfinite(ratio)) break;
    }
  }
  char b[512];
  if (minRatio < 0.1) {
    Vec3 centroid, normal;
    double area = 0.0;
    m.cellGeometry(worstCell, centroid, area, normal);
    std::snprintf(b, sizeof b,
                  "cell %zu (reference centroid (%.6g, %.6g, %.6g) m) is %s (signed area %.3g of "
                  "its reference area)",
                  worstCell, centroid[0], centroid[1], centroid[2],
                  minRatio <= 0.0 ? "inverted" : "collapsed", minRatio);
    out = b;
  }
  const int nz = shell.forces->thicknessPoints();
  double rmax = 0.0;
  std::size_t rs = 0;
  for (std::size_t s = 0; s < shell.points.size(); ++s)
    for (int g = 0; g < nz; ++g) {
      const double r = state.material.plasticStrain(s * nz + g);
      if (r > rmax || !std::isfinite(r)) {
        rmax = r;
        rs = s;
        if (!std::isfinite(r)) break;
      }
    }
  if (rmax > 1.0 || !std::isfinite(rmax)) {
    const Material& mat = shell.forces->material(rs);
    std::snprintf(b, sizeof b,
                  "stress point %zu at (%.6g, %.6g, %.6g) m has an equivalent plastic strain of "
                  "%.3g%s",
                  rs, shell.points.x[rs], shell.points.y[rs], shell.points.z[rs], rmax,
                  mat.failureStrain > 0.0 && rmax > mat.failureStrain
                      ? (", beyond the material's failure strain " + num(mat.failureStrain) +
                         " (fracture is not modelled)")
                            .c_str()
                      : "");
    out += (out.empty() ? "" : "; ") + std::string(b);
  }
  if (!out.empty())
    out = "the deformed state shows: " + out +
          " — the deformation is beyond what the particle spacing can follow there (refine "
          "it) or the load beyond what the structure carries without fracture; ";
  return out;
}

/// Throws the blow-up report: the particle with the largest velocity, time, step, causes.
[[noreturn]] void reportBlowUp(const ShellModel& shell, const ShellState& state, long step,
                               double dt, const StableStep& st, const std::string& what) {
  const std::size_t n = shell.model.numParticles();
  std::size_t worst = 0;
  double vmax = -1.0;
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double* v = &state.v[3 * i];
    const double s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (!std::isfinite(s)) {
      if (!nan) worst = i;
      nan = true;
    } else if (!nan && s > vmax) {
      vmax = s, worst = i;
    }
  }
  const std::string findings = deformedStateFindings(shell, state);
  std::string cause;
  if (dt > st.critical)
    cause = "the time step " + num(dt) + " s is above the estimated stable step " +
            num(st.critical) + " s: lower solver.time_step or remove it";
  else
    cause = std::string(findings.empty() ? "likely" : "other possible") +
            " causes: a time step too large for the deformed state (lower "
            "solver.safety_factor, now giving " +
            num(dt) + " s of stable " + num(st.critical) +
            " s), a material instability (softening or a bad material law), or a strongly "
            "distorted or inverted stress point near that particle";
  char where[256];
  std::snprintf(where, sizeof where,
                "run stopped: %s at t = %.6g s (step %ld); particle %zu at (%.6g, %.6g, %.6g) m "
                "has the largest velocity (%s m/s); ",
                what.c_str(), state.time, step, worst, shell.model.x[worst], shell.model.y[worst],
                shell.model.z[worst], nan ? "NaN/Inf" : num(std::sqrt(vmax)).c_str());
  throw RunError(where + findings + cause);
}

}  // namespace

void checkRestart(const Scene& scene, const std::string& checkpointPath) {
  if (scene.solver.analysis == "linear_static")
    throw Error(
        "restart: a linear static run writes no checkpoints (it is one solve); run again "
        "without --restart");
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

RunInfo runAnalysis(const Scene& scene, const ParticleModel& model, const RunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto elapsed = [&wall0]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  // gmsh (and others) may have reset the OpenMP thread count of the process.
  const int threads = std::max(1, options.threads);
  omp_set_num_threads(threads);
  model.validate();
  const SolverControls& ctl = scene.solver;
  // A linear static run is quasi-static as far as the set-up goes (no end time, no checkpoints).
  const bool linearStatic = ctl.analysis == "linear_static";
  const bool quasi = ctl.analysis == "quasi_static" || linearStatic;
  if (!quasi && ctl.analysis != "dynamic")
    throw Error(
        scene.path, 0, "solver.analysis",
        "unknown analysis '" + ctl.analysis + "', expected dynamic, quasi_static or linear_static");
  if (!quasi && !(ctl.endTime > 0.0))
    throw Error(scene.path, 0, "solver.end_time",
                "a dynamic analysis needs end_time > 0 s, got " + num(ctl.endTime));
  if (!(ctl.safetyFactor > 0.0 && ctl.safetyFactor <= 1.0))
    throw Error(scene.path, 0, "solver.safety_factor",
                num(ctl.safetyFactor) + " is outside (0, 1]");

  const std::string& cpPath = options.checkpointPath;
  if (options.restart && (quasi || cpPath.empty() || !options.checkOnly))
    checkRestart(scene, cpPath);
  if (!quasi && !cpPath.empty() && !options.checkOnly) {
    const bool there = std::filesystem::exists(cpPath);
    if (!options.restart && there)
      throw Error(cpPath + ": a checkpoint of an unfinished run is here (" +
                  describeCheckpoint(cpPath) +
                  "): continue it with --restart, or remove it to start again from t = 0");
  }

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
  // Quasi-static runs use fictitious dynamics: scaling the rotational inertia changes nothing
  // in the converged answer and lets the step follow the translational one.
  const bool scaleJ = ctl.rotationalInertiaScaling || quasi;
  // A forced step below safety × the translational limit needs less scaling: the rotational
  // modes are scaled only as far as that step needs. Measured on the midship block of the
  // warship (docs/ship-models.md): its own step is 4.6× the whole ship's, the inertia scaled
  // 17× more, and the plastic work at 1 ms doubled; forced to the ship's step with this
  // reference, it follows the ship.
  const double forcedOmega =
      !quasi && ctl.timeStep && *ctl.timeStep > 0.0 ? 2.0 * ctl.safetyFactor / *ctl.timeStep : 0.0;
  StableStep st = estimateStableStep(
      *shell.forces, shell.mass, model, shell.points, scaleJ, 40,
      ctl.rotationalInertiaScaling ? ctl.rotationalInertiaMargin : 1.0, forcedOmega);
  const bool scaledForForcedStep = forcedOmega > st.omegaTranslational;
  // Velocity-dependent loads (fsi radiation damping) lower the stable step (loads.hpp).
  const double undampedCritical = st.critical;
  if (const double g = shell.loads->dampingRate(); g > 0.0)
    st.critical = dampedCriticalStep(st.critical, g);
  shell.buildConstraints();
  info.stableTimeStep = st.critical;
  if (!(st.critical > 0.0 && std::isfinite(st.critical))) {
    if (st.indefiniteParticle >= 0) {
      const std::string where =
          particleWhere(model, static_cast<std::size_t>(st.indefiniteParticle));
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

  double dt = ctl.safetyFactor * st.critical;
  const std::string limitingWhere =
      st.limitingParticle >= 0 ? particleWhere(model, static_cast<std::size_t>(st.limitingParticle))
                               : std::string();
  if (ctl.timeStep) {
    dt = *ctl.timeStep;
    if (!(dt > 0.0)) throw Error(scene.path, 0, "solver.time_step", "expected a positive step");
    if (dt > st.critical && !ctl.allowUnstableStep)
      throw Error(scene.path, 0, "solver.time_step",
                  "the forced step " + num(dt) + " s is above the estimated stable step " +
                      num(st.critical) + " s (2/ω_max, ω_max = " + num(st.omegaMax) + " rad/s)" +
                      (limitingWhere.empty() ? "" : " (limited at " + limitingWhere + ")") +
                      "; central difference would diverge. Use at most " + num(st.critical) +
                      " s, remove time_step to use " + num(ctl.safetyFactor) +
                      " × the stable step, or set allow_unstable_step: true");
  }
  long nsteps = 0;
  if (!quasi) {
    nsteps = std::max(1L, static_cast<long>(std::ceil(ctl.endTime / dt - 1e-9)));
    dt = ctl.endTime / static_cast<double>(nsteps);  // constant step landing on end_time
  }
  info.timeStep = dt;

  std::string spool;
  if (!quasi && !cpPath.empty()) {
    std::filesystem::path sp(cpPath);
    spool = (sp.parent_path() / (sp.stem().string() + "-frames")).string();
  }
  RunOutput output(shell, options, spool);
  {
    std::size_t slots = shell.stressTable.particle.size();
    output.progress(
        "shiprk solver " + std::string(SHIPRK_VERSION) + ": " +
        std::to_string(model.numParticles()) + " particles, " +
        std::to_string(shell.points.size()) + " stress points × " +
        std::to_string(ctl.thicknessPoints) + " thickness points, " +
        num(static_cast<double>(slots) / std::max<std::size_t>(1, shell.points.size())) +
        " neighbours per stress point, mass " + num(shell.mass.totalMass) + " kg, " +
        std::to_string(shell.constraints->size()) + " constraint rows, " + std::to_string(threads) +
        " threads");
    output.progress("stable step " + num(st.critical) + " s (ω_max " + num(st.omegaMax) +
                    " rad/s; translational " + num(st.omegaTranslational) + ", rotational " +
                    num(st.omegaRotational) + "); element bound Δ/c " + num(st.elementBound) +
                    " s; using Δt = " + num(dt) + " s" +
                    (quasi ? "" : ", " + std::to_string(nsteps) + " steps"));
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
            num(gyration) + " × the local spacing (mass-weighted RMS, above " +
            num(kLargeGyration) +
            "); the response of bending waves a few spacings long depends on the scaling there "
            "(docs/solver.md \"Rotational inertia scaling\"). The scaling follows the step: "
            "force a smaller solver.time_step, or lower solver.rotational_inertia_margin");
    }
    if (ctl.timeStep && dt > st.critical)
      output.progress("WARNING: forced step above the stable step (allow_unstable_step)");
    for (const auto& w : shell.loads->warnings()) output.progress("WARNING: " + w);
  }
  if (options.checkOnly) {
    info.status = "checked";
    info.wallSeconds = elapsed();
    return info;
  }

  ShellState state;
  state.initialise(model, shell.points.size(), ctl.thicknessPoints);
  // Eroded (torn) stress points, counted for the progress lines when a material can fail.
  const bool canFail = shell.forces->canFail();
  auto erodedNote = [&]() -> std::string {
    if (!canFail) return "";
    std::size_t n = 0;
    for (std::size_t s = 0; s < shell.points.size(); ++s) n += shell.forces->isEroded(state, s);
    return std::to_string(n) + " stress points eroded";
  };
  if (linearStatic) {
    runLinearStatic(shell, state, dt, output, info);
    info.wallSeconds = elapsed();
    return info;
  }
  if (quasi) {
    runDynamicRelaxation(shell, state, dt, output, info);
    info.wallSeconds = elapsed();
    return info;
  }

  const std::size_t n = model.numParticles();
  std::vector<double> fint(3 * n, 0.0), mint(3 * n, 0.0), fext, mext, fextOld, mextOld;
  std::vector<double> acc(3 * n), alpha(3 * n), vOld(3 * n), wOld(3 * n), vFull(3 * n);
  std::vector<double> prescribed, scratch(3 * n);
  EssentialConstraints& bc = *shell.constraints;

  // v ← v + h M⁻¹(f_ext − f_int), then the M-orthogonal projection onto the constraints sets
  // the constrained physical velocities exactly (the prescribed drive, no drift). Projecting
  // the free update equals integrating the constrained accelerations of (the
  // projection is linear), and also removes round-off drift. Returns the reactions' work
  // r·v̄ h with r = M (v − v_free)/h and v̄ the mean of the old and new velocities.
  auto stepVelocities = [&](double h, double tNew) {
    vOld = state.v;
    wOld = state.omega;
    accelerations(shell.mass, fext, mext, fint, mint, acc, alpha);
    advanceVelocities(state, h, acc, alpha);
    if (bc.size() == 0) return 0.0;
    vFull = state.v;
    scratch = state.omega;
    shell.prescribedVelocities(tNew, prescribed);
    bc.project(state.v, state.omega, prescribed);
    double wr = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        const std::size_t k = 3 * i + d;
        wr += shell.mass.mass[i] * (state.v[k] - vFull[k]) * 0.5 * (state.v[k] + vOld[k]) +
              shell.mass.inertia[i] * (state.omega[k] - scratch[k]) * 0.5 *
                  (state.omega[k] + wOld[k]);
      }
    return wr;
  };

  // Everything the loop carries from step to step is in state, fext, mext, loop and output:
  // exactly what a checkpoint holds (checkpoint.hpp).
  LoopState loop;
  loop.nsteps = nsteps;
  loop.dt = dt;
  Energies& e = loop.energies;
  double& wMax = loop.wMax;
  double& nextFrame = loop.nextFrame;
  double& nextSample = loop.nextSample;
  const double frameDt = scene.output.interval > 0.0 ? scene.output.interval : ctl.endTime / 20.0;
  const double histDt =
      scene.output.historyInterval > 0.0 ? scene.output.historyInterval : ctl.endTime / 500.0;
  const std::string modelHash = cpPath.empty() ? std::string() : modelFingerprint(model);
  long checkpointStep = 0;  // step of the last good checkpoint, 0: none
  if (options.restart) {
    loop = readCheckpoint(cpPath, scene, modelHash, nsteps, dt, state, fext, mext, output);
    checkpointStep = loop.step;
    info.restartedFrom = loop.step;
    output.progress("restart: continuing from " + cpPath + " at step " + std::to_string(loop.step) +
                    " of " + std::to_string(nsteps) + " (t = " + num(state.time) + " s, " +
                    std::to_string(output.frames()) + " frames, " +
                    std::to_string(output.history.time.size()) + " history samples)");
  } else {
    output.startSpool();
    shell.initialVelocities(state, 0.0);
    shell.loads->evaluate(0.0, state, fext, mext);
    e.initialKinetic =
        kineticEnergy(shell.mass, state.v, state.omega, state.v, state.omega, &e.rotationalKinetic);
    e.kinetic = e.initialKinetic;
    output.sample(0.0, state, state.v, e, dt);
    output.frame(state, state.v);
    nextFrame += frameDt;
    nextSample += histDt;
    // First half step: v^{1/2} = v^0 + Δt/2 a^0.
    stepVelocities(0.5 * dt, 0.5 * dt);
  }
  const double wallBefore = loop.wallSeconds;  // compute time of earlier segments
  const bool checkpoints = !cpPath.empty();
  const StopSignals signals(options.handleSignals && checkpoints);
  double lastCheckpoint = elapsed();
  // What a write failure leaves behind, for its message (built only then: no allocation here).
  auto intact = [&]() -> std::string {
    if (checkpointStep > 0)
      return "; the last checkpoint " + cpPath + " (step " + std::to_string(checkpointStep) +
             ") is intact: continue with --restart once the cause is fixed";
    return checkpoints ? "; no checkpoint was written yet" : "";
  };

  const double energyFloor = 1e-30 * shell.mass.totalMass;
  bool hourglassWarned = false;  // once per run segment
  double lastProgress = elapsed();
  const double loopStart = lastProgress;  // the ETA counts the steps' time, not the set-up's
  long step = 0;
  for (step = loop.step + 1; step <= nsteps; ++step) {
    advanceConfiguration(state, dt, shell.forces->membershipParticle());
    const double t = state.time;
    ShellEnergyIncrement de;
    try {
      de = shell.forces->update(state, dt, fint, mint);
    } catch (const Error& ex) {
      reportBlowUp(shell, state, step, dt, st,
                   std::string("the stress update failed (") + ex.what() + ")");
    }
    e.internal += de.internalWork;
    e.plastic += de.plasticWork;
    e.hourglass += de.hourglassWork;
    fextOld.swap(fext);
    mextOld.swap(mext);
    shell.loads->evaluate(t, state, fext, mext);
    double dw = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i)
      dw += 0.5 * dt *
            ((fextOld[i] + fext[i]) * state.v[i] + (mextOld[i] + mext[i]) * state.omega[i]);
    e.external += dw;
    e.external += stepVelocities(dt, t + 0.5 * dt);
    e.kinetic = kineticEnergy(shell.mass, vOld, wOld, state.v, state.omega, &e.rotationalKinetic);
    wMax = std::max(wMax, std::fabs(e.external));
    if (!std::isfinite(e.kinetic) || !std::isfinite(e.internal))
      reportBlowUp(shell, state, step, dt, st, "a velocity or stress became NaN/Inf");
    if (step > 10 && e.kinetic > 2.0 * (e.initialKinetic + wMax) + energyFloor)
      reportBlowUp(shell, state, step, dt, st,
                   "the kinetic energy (" + num(e.kinetic) +
                       " J) grew beyond twice the energy put in (" + num(e.initialKinetic + wMax) +
                       " J)");

    const bool last = step == nsteps;
    try {
      const bool sampleDue = t >= nextSample - 1e-9 * dt || last;
      const bool frameDue = t >= nextFrame - 1e-9 * dt || last;
      if (sampleDue || frameDue)  // full-step velocity, once for both outputs
        for (std::size_t i = 0; i < 3 * n; ++i) vFull[i] = 0.5 * (vOld[i] + state.v[i]);
      if (sampleDue) {
        output.sample(t, state, vFull, e, dt);
        if (!hourglassWarned)
          if (const std::string w = hourglassEnergyWarning(e, t); !w.empty()) {
            output.progress("WARNING: " + w);
            hourglassWarned = true;
          }
        while (nextSample <= t + 1e-9 * dt) nextSample += histDt;
      }
      if (frameDue) {
        output.frame(state, vFull);
        while (nextFrame <= t + 1e-9 * dt) nextFrame += frameDt;
      }
    } catch (const WriteError& ex) {
      throw WriteError(ex.what() + intact());
    }
    if (checkpoints && !last) {
      int stop = StopSignals::pending();
      if (options.stopAfterStep == step) stop = SIGTERM;
      bool due = stop != 0 || (ctl.checkpointSteps > 0 && step % ctl.checkpointSteps == 0);
      if (!due && ctl.checkpointInterval > 0.0 && (step & 15) == 0)
        due = elapsed() - lastCheckpoint >= ctl.checkpointInterval;
      if (due) {
        const double w0 = elapsed();
        loop.step = step;
        loop.wallSeconds = wallBefore + w0;
        guardWrite(
            [&] { writeCheckpoint(cpPath, scene, modelHash, state, fext, mext, loop, output); },
            intact());
        checkpointStep = step;
        lastCheckpoint = elapsed();
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(cpPath, ec);
        output.progress("checkpoint: step " + std::to_string(step) + " of " +
                        std::to_string(nsteps) + " (t = " + num(t) + " s) in " + cpPath + ", " +
                        std::to_string(ec ? 0 : bytes) + " bytes in " + clock(lastCheckpoint - w0) +
                        "; " + std::to_string(bytesWritten()) + " bytes written by this process");
        if (stop != 0) {
          info.signal = stop;
          info.steps = step;
          info.status = "stopped: " + signalName(stop) + " at step " + std::to_string(step) +
                        " of " + std::to_string(nsteps);
          info.wallSeconds = wallBefore + elapsed();
          output.progress("stopped by " + signalName(stop) + " at step " + std::to_string(step) +
                          " of " + std::to_string(nsteps) + " (t = " + num(t) +
                          " s); continue with --restart");
          return info;
        }
      }
    }
    if ((step & 15) == 0) {
      const double now = elapsed();
      if (now - lastProgress >= 2.0) {
        lastProgress = now;
        const double frac = static_cast<double>(step) / static_cast<double>(nsteps);
        const double done0 = static_cast<double>(info.restartedFrom) / static_cast<double>(nsteps);
        const double scale = std::max(e.initialKinetic + wMax, energyFloor);
        output.progress("step " + std::to_string(step) + "  t " + num(t) + " s  Δt " + num(dt) +
                        " s  energy error " + num(100.0 * e.error() / scale) + "%  " +
                        (canFail ? erodedNote() + "  " : std::string()) + num(100.0 * frac) +
                        "% done  elapsed " + clock(wallBefore + now) + "  ETA " +
                        clock(remainingSeconds(frac, done0, now - loopStart)));
      }
    }
  }
  info.steps = nsteps;
  info.status = "complete";
  info.wallSeconds = wallBefore + elapsed();
  try {
    output.close(info, e);
  } catch (const WriteError& ex) {
    // Every step is done: keep them in a checkpoint, so that --restart only writes the results.
    // If that write fails too, the previous checkpoint stays (writeCheckpoint renames in).
    if (checkpoints) try {
        loop.step = nsteps;
        loop.wallSeconds = info.wallSeconds;
        writeCheckpoint(cpPath, scene, modelHash, state, fext, mext, loop, output);
        checkpointStep = nsteps;
      } catch (const Error&) {
      }
    throw WriteError(ex.what() + intact());
  }
  if (checkpoints) {  // the results are complete: the checkpoint and its frames are not needed
    std::error_code ec;
    std::filesystem::remove(cpPath, ec);
    std::filesystem::remove(cpPath + ".tmp", ec);  // left by a run killed while writing one
    if (!output.spoolDir().empty()) std::filesystem::remove_all(output.spoolDir(), ec);
  }
  if (const std::string h = hourglassBreakdown(shell, state, e.hourglass); !h.empty())
    output.progress(h);
  output.progress("done: " + std::to_string(nsteps) + " steps in " + clock(info.wallSeconds) +
                  ", energy imbalance " + num(100.0 * info.energyImbalance) + "%" +
                  (erodedNote().empty() ? "" : ", " + erodedNote()));
  return info;
}

}  // namespace shiprk
