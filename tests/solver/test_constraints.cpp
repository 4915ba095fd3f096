// Essential boundary conditions by Lagrange multipliers on the physical values (docs/solver.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "analysis.hpp"
#include "constraints.hpp"
#include "shape_functions.hpp"
#include "shiprk/error.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

Material steel() {
  Material m;
  m.name = "steel";
  m.youngsModulus = 2.1e11;
  m.poissonRatio = 0.3;
  m.density = 7850.0;
  return m;
}

/// A plate model with its particle shape functions, a lumped mass m = ρ h A and J = m h²/12.
struct Fixture {
  ParticleModel model;
  ShapeFunctionTable G;
  std::vector<double> mass, inertia;
  explicit Fixture(ParticleModel m) : model(std::move(m)), G(particleShapeFunctions(model, 2.0)) {
    const double h = model.components[0].thickness, rho = model.materials[0].density;
    for (std::size_t i = 0; i < model.numParticles(); ++i) {
      mass.push_back(rho * h * model.area[i]);
      inertia.push_back(mass.back() * h * h / 12.0);
    }
  }
  std::size_t n() const { return model.numParticles(); }
};

std::vector<double> randomVector(std::size_t n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> v(n);
  for (double& x : v) x = scale * (2.0 * rng() / double(std::mt19937::max()) - 1.0);
  return v;
}

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// Particles outside the support of every constrained particle: their rows of M⁻¹Gᵀ are zero.
std::set<int> touched(const Fixture& f, const EssentialConstraints& c) {
  std::set<int> t;
  for (const EssentialConstraint& r : c.rows())
    for (int k = f.G.offset[r.particle]; k < f.G.offset[r.particle + 1]; ++k)
      t.insert(f.G.particle[k]);
  return t;
}

TEST(EssentialConstraints, ClampedEdgeHoldsPhysicalAccelerations) {
  Fixture f(makePlateModel(13, 11, 1.2, 1.0, 0.01, steel(), 0.3, 21));
  std::vector<EssentialConstraint> cs;
  for (int p : f.model.particleSets.at("edge_x0"))
    for (int dof = 0; dof < 6; ++dof) cs.push_back(EssentialConstraint::fromDof(p, dof));
  EssentialConstraints c(cs, f.G, f.mass, f.inertia);
  ASSERT_EQ(c.size(), cs.size());
  EXPECT_EQ(c.numDropped(), 0u);

  const std::size_t n3 = 3 * f.n();
  const std::vector<double> force = randomVector(n3, 100.0, 1), moment = randomVector(n3, 5.0, 2);
  std::vector<double> a(n3), alpha(n3);
  std::vector<double> phys(c.size());

  // ā = 0 and ā ≠ 0 (a prescribed motion of the edge).
  for (const bool prescribed : {false, true}) {
    const std::vector<double> abar =
        prescribed ? randomVector(c.size(), 50.0, 3) : std::vector<double>(c.size(), 0.0);
    c.apply(force, moment, a, alpha,
            prescribed ? std::span<const double>(abar) : std::span<const double>());
    c.physicalValues(a, alpha, phys);
    // Scale: the unconstrained accelerations f/m.
    std::vector<double> a0(n3), al0(n3);
    for (std::size_t j = 0; j < f.n(); ++j)
      for (int d = 0; d < 3; ++d) {
        a0[3 * j + d] = force[3 * j + d] / f.mass[j];
        al0[3 * j + d] = moment[3 * j + d] / f.inertia[j];
      }
    double worstT = 0.0, worstR = 0.0;
    for (std::size_t r = 0; r < c.size(); ++r)
      (c.rows()[r].rotation ? worstR : worstT) =
          std::max(c.rows()[r].rotation ? worstR : worstT, std::abs(phys[r] - abar[r]));
    std::printf(
        "[ clamped, prescribed %d ] max |G a − ā| / max|f/m|: translations %.1e, rotations %.1e\n",
        prescribed, worstT / maxAbs(a0), worstR / maxAbs(al0));
    EXPECT_LT(worstT, 1e-10 * maxAbs(a0)) << "translations, prescribed " << prescribed;
    EXPECT_LT(worstR, 1e-10 * maxAbs(al0)) << "rotations, prescribed " << prescribed;

    // Particles beyond the reach of the constrained rows keep a = f/m exactly.
    const std::set<int> t = touched(f, c);
    int untouched = 0;
    for (std::size_t j = 0; j < f.n(); ++j) {
      if (t.count(static_cast<int>(j))) continue;
      ++untouched;
      for (int d = 0; d < 3; ++d) {
        ASSERT_DOUBLE_EQ(a[3 * j + d], a0[3 * j + d]);  // f·(1/m) vs f/m: ulps
        ASSERT_DOUBLE_EQ(alpha[3 * j + d], al0[3 * j + d]);
      }
    }
    EXPECT_GT(untouched, static_cast<int>(f.n() / 2));
    // And the constrained edge's neighbourhood did change.
    EXPECT_NE(a[3 * f.model.particleSets.at("edge_x0")[5]],
              a0[3 * f.model.particleSets.at("edge_x0")[5]]);
  }
}

TEST(EssentialConstraints, SimpleSupportAlongTheFiberOfATiltedPlate) {
  // The plate rotated by 30° about x: fibers (0, −sin 30°, cos 30°).
  ParticleModel m = makePlateModel(12, 10, 1.1, 0.9, 0.01, steel(), 0.25, 5);
  const double th = M_PI / 6.0, cs = std::cos(th), sn = std::sin(th);
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const double y = m.y[i], z = m.z[i];
    m.y[i] = cs * y - sn * z;
    m.z[i] = sn * y + cs * z;
    m.fiber[3 * i + 1] = -sn;
    m.fiber[3 * i + 2] = cs;
  }
  Fixture f(m);
  std::vector<EssentialConstraint> cons;
  for (int p : f.model.particleSets.at("edges")) {
    const int k = f.model.memberOffset[p];
    cons.push_back(EssentialConstraint::translation(
        p, {f.model.fiber[3 * k], f.model.fiber[3 * k + 1], f.model.fiber[3 * k + 2]}));
  }
  EssentialConstraints c(cons, f.G, f.mass, f.inertia);
  const std::size_t n3 = 3 * f.n();
  const std::vector<double> force = randomVector(n3, 100.0, 7), moment(n3, 0.0);
  std::vector<double> a(n3), alpha(n3);
  c.apply(force, moment, a, alpha);

  // Physical acceleration at each edge particle: normal component zero, in-plane free.
  double worstNormal = 0.0, inPlane = 0.0, scale = 0.0;
  for (std::size_t j = 0; j < f.n(); ++j)
    scale = std::max(scale, std::abs(force[3 * j]) / f.mass[j]);
  for (int p : f.model.particleSets.at("edges")) {
    double phys[3] = {0, 0, 0};
    for (int k = f.G.offset[p]; k < f.G.offset[p + 1]; ++k)
      for (int d = 0; d < 3; ++d) phys[d] += f.G.N[k] * a[3 * f.G.particle[k] + d];
    worstNormal = std::max(worstNormal, std::abs(-sn * phys[1] + cs * phys[2]));
    inPlane = std::max(inPlane, std::abs(phys[0]));
  }
  EXPECT_LT(worstNormal, 1e-10 * scale);
  EXPECT_GT(inPlane, 1e-3 * scale);  // the support constrains the normal direction only
}

TEST(EssentialConstraints, RepeatedAndDependentDirectionsAreDropped) {
  Fixture f(makePlateModel(8, 8, 0.7, 0.7, 0.01, steel()));
  const int p = f.model.particleSets.at("edge_y0")[3];
  const int q = f.model.particleSets.at("edge_y0")[4];
  const std::vector<EssentialConstraint> cs = {
      EssentialConstraint::fromDof(p, 0),
      EssentialConstraint::fromDof(p, 0),  // repeat
      EssentialConstraint::fromDof(p, 1),
      EssentialConstraint::translation(p, {1.0, 1.0, 0.0}),  // = ux + uy
      EssentialConstraint::fromDof(p, 3),
      EssentialConstraint::rotationAbout(p, {2.0, 0.0, 0.0}),  // = rx
      EssentialConstraint::fromDof(q, 2)};
  EssentialConstraints c(cs, f.G, f.mass, f.inertia);
  EXPECT_EQ(c.size(), 4u);
  EXPECT_EQ(c.numDropped(), 3u);
  const std::size_t n3 = 3 * f.n();
  const std::vector<double> force = randomVector(n3, 10.0, 4), moment = randomVector(n3, 1.0, 5);
  std::vector<double> a(n3), alpha(n3), phys(c.size());
  c.apply(force, moment, a, alpha);
  c.physicalValues(a, alpha, phys);
  for (double x : a) ASSERT_TRUE(std::isfinite(x));
  EXPECT_LT(maxAbs(phys), 1e-10 * maxAbs(force) / *std::min_element(f.mass.begin(), f.mass.end()));
}

TEST(EssentialConstraints, BadInputIsAClearError) {
  Fixture f(makePlateModel(5, 5, 0.4, 0.4, 0.01, steel()));
  EXPECT_THROW(EssentialConstraint::fromDof(0, 6), Error);
  EXPECT_THROW(EssentialConstraint::translation(0, {0.0, 0.0, 0.0}), Error);
  EXPECT_THROW(EssentialConstraints({EssentialConstraint::fromDof(99, 0)}, f.G, f.mass, f.inertia),
               Error);
  std::vector<double> zero = f.mass;
  zero[2] = 0.0;
  EXPECT_THROW(EssentialConstraints({EssentialConstraint::fromDof(0, 0)}, f.G, zero, f.inertia),
               Error);
}

// The scene's hard simple support: three rows per edge particle (translation along the fiber,
// rotations about the edge normal and the fiber), so the edge turns about itself only; an edge
// direction along the fiber is a clear error naming the key and the particle.
TEST(EssentialConstraints, HardSimpleSupportHoldsAllButTheRotationAboutTheEdge) {
  const ParticleModel model = makePlateModel(7, 5, 1.2, 1.0, 0.01, steel());
  Scene sc;
  sc.path = "hard.yaml";
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edge_x0";
  b.edgeDirection = Vec3{0.0, 1.0, 0.0};
  sc.boundaries.push_back(b);
  ShellModel shell(sc, model);
  shell.buildConstraints();
  const std::size_t edge = model.particleSets.at("edge_x0").size();
  ASSERT_EQ(shell.constraints->size(), 3 * edge);
  // Rotational velocities: about x (the edge normal) and z (the fiber) are removed, about y kept.
  const std::size_t n3 = 3 * model.numParticles();
  std::vector<double> a(n3, 0.0), alpha(n3, 0.0);
  const std::vector<double> force(n3, 0.0), moment = randomVector(n3, 5.0, 7);
  shell.constraints->apply(force, moment, a, alpha);
  const int i = model.particleSets.at("edge_x0")[edge / 2];
  const auto& t = shell.particleTable;
  double phys[3] = {0, 0, 0};
  for (int k = t.offset[i]; k < t.offset[i + 1]; ++k)
    for (int d = 0; d < 3; ++d) phys[d] += t.N[k] * alpha[3 * t.particle[k] + d];
  EXPECT_NEAR(phys[0], 0.0, 1e-9 * std::fabs(phys[1]));
  EXPECT_NEAR(phys[2], 0.0, 1e-9 * std::fabs(phys[1]));
  EXPECT_GT(std::fabs(phys[1]), 0.0);

  sc.boundaries[0].edgeDirection = Vec3{0.0, 0.0, 1.0};
  try {
    ShellModel bad(sc, model);
    bad.buildConstraints();
    ADD_FAILURE() << "an edge direction along the fiber was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hard.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("edge_direction"), std::string::npos) << m;
    EXPECT_NE(m.find("along the fiber"), std::string::npos) << m;
  }
}

TEST(EssentialConstraints, VelocityProjectionPrescribesPhysicalVelocity) {
  Fixture f(makePlateModel(11, 9, 1.0, 0.8, 0.01, steel(), 0.3, 8));
  std::vector<EssentialConstraint> cs;
  for (int p : f.model.particleSets.at("edges")) {
    cs.push_back(EssentialConstraint::fromDof(p, 2));
    cs.push_back(EssentialConstraint::fromDof(p, 3));
    cs.push_back(EssentialConstraint::fromDof(p, 4));
  }
  EssentialConstraints c(cs, f.G, f.mass, f.inertia);
  const std::size_t n3 = 3 * f.n();
  std::vector<double> v = randomVector(n3, 1.0, 11), w = randomVector(n3, 2.0, 12);
  const std::vector<double> vbar = randomVector(c.size(), 0.5, 13);
  c.project(v, w, vbar);
  std::vector<double> phys(c.size());
  c.physicalValues(v, w, phys);
  double worst = 0.0;
  for (std::size_t r = 0; r < c.size(); ++r) worst = std::max(worst, std::abs(phys[r] - vbar[r]));
  EXPECT_LT(worst, 1e-10);
  // A projection: doing it again changes nothing (to round-off).
  const std::vector<double> v1 = v, w1 = w;
  c.project(v, w, vbar);
  for (std::size_t i = 0; i < n3; ++i) {
    ASSERT_NEAR(v[i], v1[i], 1e-12);
    ASSERT_NEAR(w[i], w1[i], 1e-12);
  }
}

TEST(EssentialConstraints, CorrectionIsMassOrthogonal) {
  // a − a0 = −M⁻¹Gᵀλ: the correction does no work on any admissible acceleration δa (Gδa = 0),
  // i.e. (a − a0)ᵀ M δa = 0. Take δa = the constrained a itself with ā = 0.
  Fixture f(makePlateModel(10, 10, 0.9, 0.9, 0.01, steel(), 0.2, 2));
  std::vector<EssentialConstraint> cs;
  for (int p : f.model.particleSets.at("edge_x1"))
    for (int dof : {0, 1, 2}) cs.push_back(EssentialConstraint::fromDof(p, dof));
  EssentialConstraints c(cs, f.G, f.mass, f.inertia);
  const std::size_t n3 = 3 * f.n();
  const std::vector<double> force = randomVector(n3, 10.0, 31), moment(n3, 0.0);
  std::vector<double> a(n3), alpha(n3);
  c.apply(force, moment, a, alpha);
  double work = 0.0, norm = 0.0;
  for (std::size_t j = 0; j < f.n(); ++j)
    for (int d = 0; d < 3; ++d) {
      const double da = a[3 * j + d] - force[3 * j + d] / f.mass[j];
      work += da * f.mass[j] * a[3 * j + d];
      norm += f.mass[j] * a[3 * j + d] * a[3 * j + d];
    }
  EXPECT_LT(std::abs(work), 1e-10 * norm);
}

TEST(EssentialConstraints, NoConstraintsIsPlainDivisionByMass) {
  Fixture f(makePlateModel(4, 4, 0.3, 0.3, 0.01, steel()));
  EssentialConstraints c({}, f.G, f.mass, f.inertia);
  const std::size_t n3 = 3 * f.n();
  const std::vector<double> force = randomVector(n3, 1.0, 1), moment = randomVector(n3, 1.0, 2);
  std::vector<double> a(n3), alpha(n3);
  c.apply(force, moment, a, alpha);
  for (std::size_t j = 0; j < f.n(); ++j) EXPECT_DOUBLE_EQ(a[3 * j], force[3 * j] / f.mass[j]);
}

}  // namespace
}  // namespace shiprk
