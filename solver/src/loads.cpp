// External loads (docs/solver.md) and their registry.
#include "loads.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "blast.hpp"
#include "erosion.hpp"
#include "shiprk/error.hpp"
#include "shiprk/load_field.hpp"

namespace shiprk {

namespace {

std::string fmtNum(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

Error specError(const LoadSpec& spec, const std::string& key, const std::string& what) {
  return Error(spec.params.file, key.empty() ? spec.line : spec.params.lineOf(key),
               "loads." + spec.type + (key.empty() ? "" : "." + key), what);
}

Vec3 vec3Param(const LoadSpec& spec, const std::string& key, std::optional<Vec3> fallback) {
  if (!spec.params.vectors.count(key)) {
    if (fallback) return *fallback;
    throw specError(spec, key, "missing, expected a vector [x, y, z]");
  }
  const auto v = spec.params.vectors.at(key);
  if (v.size() != 3)
    throw specError(spec, key, "expected 3 components, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

bool boolParam(const LoadSpec& spec, const std::string& key, bool fallback) {
  if (spec.params.numbers.count(key)) return spec.params.numbers.at(key) != 0.0;
  if (spec.params.strings.count(key)) {
    const std::string s = spec.params.strings.at(key);
    if (s == "true" || s == "yes" || s == "on" || s == "1") return true;
    if (s == "false" || s == "no" || s == "off" || s == "0") return false;
    throw specError(spec, key, "'" + s + "' is not a boolean, expected true or false");
  }
  return fallback;
}

/// A load on the stress points (cells) of a region: f_I += N_I(s) p n a.
class SurfaceLoad : public Load {
 public:
  SurfaceLoad(const LoadSpec& spec, const LoadContext& ctx) : spec_(spec), ctx_(ctx) {
    // The mask is per cell; a cell's stress points (one, or its Gauss points) take its load.
    const std::vector<char> mask = spec.region.cellMask(ctx.model);
    for (std::size_t s = 0; s < ctx.points.size(); ++s)
      if (mask[ctx.points.cellOf(s)]) cells_.push_back(static_cast<int>(s));
    if (cells_.empty()) throw specError(spec, "", "the region selects no cells to load");
  }
  void add(double t, const ShellState& state, std::vector<double>& force,
           std::vector<double>&) const override {
    const auto& tab = ctx_.stressTable;
    for (const int s : cells_) {
      double na[3], p;
      if (!cellLoad(t, state, s, na, p)) continue;
      for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j)
        for (int d = 0; d < 3; ++d) force[3 * tab.particle[j] + d] += tab.N[j] * p * na[d];
    }
  }
  bool onCells() const override { return true; }
  void cellContributions(double t, const ShellState& state, std::size_t s0, std::size_t s1,
                         double* out, std::size_t stride) const override {
    // cells_ ascends (the region's mask in point order), as the owner's sums assume.
    const auto& tab = ctx_.stressTable;
    const int base = tab.offset[s0];
    for (auto it = std::lower_bound(cells_.begin(), cells_.end(), static_cast<int>(s0));
         it != cells_.end() && static_cast<std::size_t>(*it) < s1; ++it) {
      const int s = *it;
      double na[3], p;
      if (!cellLoad(t, state, s, na, p)) continue;
      for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j)
        for (int d = 0; d < 3; ++d)
          out[stride * static_cast<std::size_t>(j - base) + d] = tab.N[j] * p * na[d];
    }
  }

 private:
  /// The area vector na and pressure p of cell s; false where add() loads nothing (a torn cell,
  /// a zero pressure).
  bool cellLoad(double t, const ShellState& state, int s, double na[3], double& p) const {
    const auto& tab = ctx_.stressTable;
    // A torn (eroded) cell takes no pressure: the plating there is gone and the water goes
    // through. Its particles are no longer held together by it, so its "current area" (from
    // the particles' positions) can grow without bound as they fly apart.
    if (!state.material.empty() && ctx_.forces.isEroded(state, s)) return false;
    double t1[3], t2[3], xs[3] = {0, 0, 0};
    ctx_.forces.tangents(state.x, s, t1, t2);
    for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j)
      for (int d = 0; d < 3; ++d) xs[d] += tab.N[j] * state.x[3 * tab.particle[j] + d];
    // Area vector a n: the lamina coordinates are lengths in the reference cell, so
    // |x,ξ × x,η| w_s is the current area of the cell.
    const double w = ctx_.points.weight[s];
    if (follower_) {
      na[0] = w * (t1[1] * t2[2] - t1[2] * t2[1]);
      na[1] = w * (t1[2] * t2[0] - t1[0] * t2[2]);
      na[2] = w * (t1[0] * t2[1] - t1[1] * t2[0]);
    } else {
      for (int d = 0; d < 3; ++d) na[d] = w * ctx_.points.e3[3 * s + d];
    }
    p = pressure(t, s, state, xs, na);
    return p != 0.0;
  }

 protected:
  /// Pressure [Pa] at stress point s, current position xs, in the state (x^n, v^{n−1/2}); may
  /// flip the area vector na.
  virtual double pressure(double t, int s, const ShellState& state, const double xs[3],
                          double na[3]) const = 0;
  const LoadSpec spec_;
  const LoadContext ctx_;
  std::vector<int> cells_;
  bool follower_ = true;
};

/// p(X, t) = magnitude · g(X, t) · curve(t), g = 1, an expression or a table (docs/loads.md
/// §2.1), X the reference centroid of the stress point (the field moves with the material).
class PressureLoad : public SurfaceLoad {
 public:
  PressureLoad(const LoadSpec& spec, const LoadContext& ctx) : SurfaceLoad(spec, ctx) {
    const auto& prm = spec.params;
    const bool hasExpression = prm.strings.count("expression") > 0;
    const bool hasTable = prm.strings.count("table") > 0;
    if (hasExpression && hasTable)
      throw specError(spec, "table", "give either expression or table, not both");
    magnitude_ = hasExpression || hasTable ? prm.number("magnitude", 1.0) : prm.number("magnitude");
    follower_ = boolParam(spec, "follower", true);
    if (!hasExpression && !hasTable) return;
    const auto& pts = ctx.points;
    factor_.assign(pts.size(), 1.0);
    std::size_t outside = 0;
    int firstOutside = -1;
    if (hasExpression) {
      expression_ = Expression::parse(prm.strings.at("expression"), prm.file,
                                      prm.lineOf("expression"), "loads.pressure.expression");
      timeDependent_ = expression_.usesTime();
    } else {
      const std::string axes = prm.string("table_axes", "");
      if (!checkTableAxes(axes).empty())
        throw specError(spec, "table_axes", "'" + axes + "': " + checkTableAxes(axes));
      table_ = GridTable::read(prm.strings.at("table"), axes);
    }
    for (const int s : cells_) {
      const double X = pts.x[s], Y = pts.y[s], Z = pts.z[s];
      const double g = hasExpression ? expression_(X, Y, Z, 0.0) : table_(X, Y, Z);
      if (!std::isfinite(g))
        throw specError(spec, hasExpression ? "expression" : "table",
                        "the field is " + fmtNum(g) + " at stress point " + std::to_string(s) +
                            " (" + fmtNum(X) + ", " + fmtNum(Y) + ", " + fmtNum(Z) + ") m" +
                            (timeDependent_ ? " at t = 0" : "") +
                            ", expected a finite value on every loaded cell");
      factor_[s] = g;
      if (hasTable && table_.outside(X, Y, Z) && outside++ == 0) firstOutside = s;
    }
    if (outside > 0)
      warning_ = Error::format(
          prm.file, prm.lineOf("table"), "loads.pressure.table",
          "warning: " + std::to_string(outside) + " of " + std::to_string(cells_.size()) +
              " loaded cells lie outside the table's range (first: stress point " +
              std::to_string(firstOutside) + " at (" + fmtNum(pts.x[firstOutside]) + ", " +
              fmtNum(pts.y[firstOutside]) + ", " + fmtNum(pts.z[firstOutside]) +
              ") m); they take the value at the nearest edge of the table");
  }
  std::string warning() const override { return warning_; }

 private:
  double pressure(double t, int s, const ShellState&, const double*, double*) const override {
    // A positive pressure pushes against the fiber, into the surface (the FE convention, and
    // what water does to hull plating whose fibers point outward).
    double g = 1.0;
    if (timeDependent_)
      g = expression_(ctx_.points.x[s], ctx_.points.y[s], ctx_.points.z[s], t);
    else if (!factor_.empty())
      g = factor_[s];
    return -magnitude_ * g * spec_.curve(t);
  }
  double magnitude_ = 0.0;
  std::vector<double> factor_;  ///< g(X_s) per stress point (time-independent fields)
  Expression expression_;
  GridTable table_;
  bool timeDependent_ = false;
  std::string warning_;
};

/// Orients na away from the charge at c; returns the distance |xs − c|.
double awayFromCharge(const double xs[3], const Vec3& c, double na[3]) {
  const double r[3] = {xs[0] - c[0], xs[1] - c[1], xs[2] - c[2]};
  if (r[0] * na[0] + r[1] * na[1] + r[2] * na[2] < 0.0)
    for (int d = 0; d < 3; ++d) na[d] = -na[d];
  return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
}

/// Seed Eq. 70 on the region's cells (blast.hpp: the law, its defaults and the charge check).
class CabinBlastLoad : public SurfaceLoad {
 public:
  CabinBlastLoad(const LoadSpec& spec, const LoadContext& ctx)
      : SurfaceLoad(spec, ctx), blast_(blast::CabinBlast::fromParams(spec.params)) {
    blast_.checkCharge(ctx.model);
  }

 private:
  double pressure(double t, int, const ShellState&, const double xs[3],
                  double na[3]) const override {
    return blast_.pressureAtStandoff(awayFromCharge(xs, blast_.charge, na), t);
  }
  blast::CabinBlast blast_;
};

/// Zamyshlyaev & Yakovlev (1973) shock wave on the wetted cells of the region that face the
/// charge (blast.hpp). By default no fluid–structure interaction: the incident pressure is applied
/// as it arrives, as the seed did. With fsi: true, Taylor's plane-wave approximation p = 2 p_inc −
/// ρ_w c_w v_n on the same cells (docs/loads.md §4.5), v_n the physical velocity of the stress
/// point along the force (away from the charge), from the lagged velocity v^{n−1/2} of the explicit
/// loop; cut at the cavitation pressure unless cavitation: false.
class UnderwaterShockLoad : public SurfaceLoad {
 public:
  UnderwaterShockLoad(const LoadSpec& spec, const LoadContext& ctx)
      : SurfaceLoad(spec, ctx), shock_(blast::UnderwaterShock::fromParams(spec.params)) {
    std::vector<char> region(ctx.points.size(), 0);
    for (const int s : cells_) region[s] = 1;
    plan_ = blast::planUnderwaterShock(shock_, ctx.points, region, ctx.model);
    cells_ = plan_.cells;  // region ∧ wet ∧ facing the charge
    slot_.assign(ctx.points.size(), -1);
    for (std::size_t k = 0; k < plan_.size(); ++k) slot_[plan_.cells[k]] = static_cast<int>(k);
    if (!shock_.fsi) return;
    impedance_ = shock_.waterDensity * shock_.soundSpeed;
    // Gershgorin bound of M⁻¹C with C = Σ_s ρc a_s (N_s ⊗ n_s)(N_s ⊗ n_s)ᵀ: (n·v)² ≤ |v|², so
    // λ_max(M⁻¹C) ≤ max_I (1/m_I) Σ_s ρc a_s |N_I(s)| Σ_J |N_J(s)|; for a uniform plate it is
    // the exact ρc/(ρ_s h).
    const auto& tab = ctx.stressTable;
    std::vector<double> c(ctx.model.numParticles(), 0.0);
    for (const int s : cells_) {
      double sum = 0.0;
      for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j) sum += std::fabs(tab.N[j]);
      for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j)
        c[tab.particle[j]] += std::fabs(tab.N[j]) * impedance_ * ctx.points.weight[s] * sum;
    }
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c[i] > 0.0) dampingRate_ = std::max(dampingRate_, c[i] / ctx.mass.mass[i]);
  }
  std::string warning() const override { return plan_.warning; }
  double dampingRate() const override { return dampingRate_; }

 private:
  double pressure(double t, int s, const ShellState& state, const double xs[3],
                  double na[3]) const override {
    awayFromCharge(xs, shock_.charge, na);  // facing cells: pushed inboard, away from the charge
    const double incident = plan_.pressure(slot_[s], t);
    if (!shock_.fsi) return incident;
    // Physical velocity of the stress point, v̂(s) = Σ_J N_J(s) v_J, along the unit normal na/|na|
    // (the direction of the force and of the wave): p = 2 p_inc − ρc v_n. Applied before the
    // wave arrives too: a moving wetted plate radiates whether or not it has been hit.
    const auto& tab = ctx_.stressTable;
    double v[3] = {0.0, 0.0, 0.0};
    for (int j = tab.offset[s]; j < tab.offset[s + 1]; ++j)
      for (int d = 0; d < 3; ++d) v[d] += tab.N[j] * state.v[3 * tab.particle[j] + d];
    const double a = std::sqrt(na[0] * na[0] + na[1] * na[1] + na[2] * na[2]);
    const double vn = a > 0.0 ? (v[0] * na[0] + v[1] * na[1] + v[2] * na[2]) / a : 0.0;
    const double p = blast::taylorPressure(incident, vn, shock_.waterDensity, shock_.soundSpeed);
    if (!shock_.cavitation) return p;
    // Cavitation: behind a plate that outruns the water the total pressure cannot fall below
    // the vapour pressure, so the radiation term stops pulling it back (the plate goes on under
    // the floor); without the cut the water carries any tension and takes back nearly all of
    // the plate's momentum (docs/loads.md §4.5).
    const double depth =
        std::isfinite(shock_.waterline) ? std::max(0.0, shock_.waterline - xs[2]) : 0.0;
    return blast::cavitationCut(p, blast::cavitationOverpressure(depth, shock_.waterDensity));
  }
  blast::UnderwaterShock shock_;
  blast::ShockCells plan_;
  std::vector<int> slot_;
  double impedance_ = 0.0;    ///< ρ_w c_w [Pa s/m]
  double dampingRate_ = 0.0;  ///< bound of λ_max(M⁻¹C) [1/s]
};

/// f_J += N_J(X_P) F(t), P the particle nearest to the given position.
class PointForceLoad : public Load {
 public:
  PointForceLoad(const LoadSpec& spec, const LoadContext& ctx) : spec_(spec), ctx_(ctx) {
    const Vec3 p = vec3Param(spec, "position", std::nullopt);
    force_ = vec3Param(spec, "force", std::nullopt);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < ctx.model.numParticles(); ++i) {
      const double d =
          std::hypot(ctx.model.x[i] - p[0], ctx.model.y[i] - p[1], ctx.model.z[i] - p[2]);
      if (d < best) best = d, particle_ = static_cast<int>(i);
    }
    if (particle_ < 0) throw specError(spec, "position", "the model has no particles");
  }
  void add(double t, const ShellState&, std::vector<double>& force,
           std::vector<double>&) const override {
    const double c = spec_.curve(t);
    const auto& tab = ctx_.particleTable;
    for (int j = tab.offset[particle_]; j < tab.offset[particle_ + 1]; ++j)
      for (int d = 0; d < 3; ++d) force[3 * tab.particle[j] + d] += tab.N[j] * c * force_[d];
  }
  void addParticles(double t, const ShellState&, std::size_t p0, std::size_t p1,
                    std::vector<double>& force, std::vector<double>&) const override {
    const double c = spec_.curve(t);
    const auto& tab = ctx_.particleTable;
    for (int j = tab.offset[particle_]; j < tab.offset[particle_ + 1]; ++j) {
      const std::size_t J = static_cast<std::size_t>(tab.particle[j]);
      if (J < p0 || J >= p1) continue;
      for (int d = 0; d < 3; ++d) force[3 * J + d] += tab.N[j] * c * force_[d];
    }
  }

 private:
  const LoadSpec spec_;
  const LoadContext ctx_;
  Vec3 force_{};
  int particle_ = -1;
};

/// f_I += m_I g(t) on the particles of the region (all by default).
class GravityLoad : public Load {
 public:
  GravityLoad(const LoadSpec& spec, const LoadContext& ctx) : spec_(spec), ctx_(ctx) {
    g_ = vec3Param(spec, "acceleration", Vec3{0.0, 0.0, -9.81});
    const std::vector<char> mask = spec.region.particleMask(ctx.model);
    for (std::size_t i = 0; i < ctx.model.numParticles(); ++i)
      if (mask[i]) particles_.push_back(static_cast<int>(i));
  }
  void add(double t, const ShellState&, std::vector<double>& force,
           std::vector<double>&) const override {
    const double c = spec_.curve(t);
    for (const int i : particles_)
      for (int d = 0; d < 3; ++d) force[3 * i + d] += ctx_.mass.mass[i] * c * g_[d];
  }
  void addParticles(double t, const ShellState&, std::size_t p0, std::size_t p1,
                    std::vector<double>& force, std::vector<double>&) const override {
    const double c = spec_.curve(t);
    for (auto it = std::lower_bound(particles_.begin(), particles_.end(), static_cast<int>(p0));
         it != particles_.end() && static_cast<std::size_t>(*it) < p1; ++it)
      for (int d = 0; d < 3; ++d) force[3 * *it + d] += ctx_.mass.mass[*it] * c * g_[d];
  }

 private:
  const LoadSpec spec_;
  const LoadContext ctx_;
  Vec3 g_{};
  std::vector<int> particles_;
};

template <class T>
LoadFactory factory() {
  return [](const LoadSpec& s, const LoadContext& c) { return std::make_unique<T>(s, c); };
}

}  // namespace

double dampedCriticalStep(double undampedCritical, double dampingRate) {
  if (!(dampingRate > 0.0)) return undampedCritical;
  if (!(undampedCritical > 0.0) || !std::isfinite(undampedCritical)) return 2.0 / dampingRate;
  const double omega = 2.0 / undampedCritical;
  const double xi = dampingRate / (2.0 * omega);
  // (2/ω)(sqrt(1+ξ²) − ξ) written without cancellation for large ξ: 2/(ω (sqrt(1+ξ²) + ξ)).
  return 2.0 / (omega * (std::sqrt(1.0 + xi * xi) + xi));
}

double cabinBlastPressure(double t, double distance, double peak, double tau, double scale,
                          double exponent) {
  return peak * std::exp(-t / tau) * std::pow(scale / distance, exponent);
}

const std::map<std::string, LoadFactory>& loadRegistry() {
  static const std::map<std::string, LoadFactory> registry = {
      {"pressure", factory<PressureLoad>()},
      {"point_force", factory<PointForceLoad>()},
      {"gravity", factory<GravityLoad>()},
      {"cabin_blast", factory<CabinBlastLoad>()},
      {"underwater_shock", factory<UnderwaterShockLoad>()},
  };
  return registry;
}

std::unique_ptr<Load> makeLoad(const LoadSpec& spec, const LoadContext& context) {
  const auto& reg = loadRegistry();
  const auto it = reg.find(spec.type);
  if (it == reg.end()) {
    std::string known;
    for (const auto& [name, f] : reg) known += (known.empty() ? "" : ", ") + name;
    throw Error(spec.params.file, spec.line, "loads.type",
                "unknown load type '" + spec.type + "', expected one of " + known);
  }
  return it->second(spec, context);
}

ExternalLoads::ExternalLoads(const std::vector<LoadSpec>& specs, const LoadContext& context) {
  for (const auto& s : specs) loads_.push_back(makeLoad(s, context));
}

void ExternalLoads::evaluate(double t, const ShellState& state, std::vector<double>& force,
                             std::vector<double>& moment) const {
  const std::size_t n3 = state.x.size();
  force.assign(n3, 0.0);
  moment.assign(n3, 0.0);
  for (const auto& l : loads_) l->add(t, state, force, moment);
}

double ExternalLoads::dampingRate() const {
  double g = 0.0;
  for (const auto& l : loads_) g += l->dampingRate();
  return g;
}

std::size_t ExternalLoads::cellLoads() const {
  std::size_t c = 0;
  for (const auto& l : loads_) c += l->onCells();
  return c;
}

void ExternalLoads::cellContributions(double t, const ShellState& state, std::size_t s0,
                                      std::size_t s1, double* out, std::size_t stride) const {
  std::size_t c = 0;
  for (const auto& l : loads_)
    if (l->onCells()) l->cellContributions(t, state, s0, s1, out + 3 * c++, stride);
}

void ExternalLoads::evaluateOwned(
    double t, const ShellState& state, std::size_t p0, std::size_t p1,
    const std::function<void(std::size_t, std::vector<double>&)>& addCells,
    std::vector<double>& force, std::vector<double>& moment) const {
  const std::size_t n3 = state.x.size();
  if (force.size() != n3) force.assign(n3, 0.0);  // the first step only (then swapped in turn)
  if (moment.size() != n3) moment.assign(n3, 0.0);
  std::fill(force.begin() + static_cast<std::ptrdiff_t>(3 * p0),
            force.begin() + static_cast<std::ptrdiff_t>(3 * p1), 0.0);
  std::fill(moment.begin() + static_cast<std::ptrdiff_t>(3 * p0),
            moment.begin() + static_cast<std::ptrdiff_t>(3 * p1), 0.0);
  std::size_t c = 0;
  for (const auto& l : loads_)
    if (l->onCells())
      addCells(c++, force);
    else
      l->addParticles(t, state, p0, p1, force, moment);
}

std::vector<std::string> ExternalLoads::warnings() const {
  std::vector<std::string> w;
  for (const auto& l : loads_)
    if (!l->warning().empty()) w.push_back(l->warning());
  return w;
}

}  // namespace shiprk
