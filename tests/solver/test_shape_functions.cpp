// RKPM shape functions (docs/solver.md): reproducing conditions to round-off on regular, scattered
// and curved clouds, derivatives against finite differences, support-domain cutting, and the error
// for a too-small support.
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "neighbours.hpp"
#include "shape_functions.hpp"
#include "shiprk/error.hpp"
#include "solver/test_helpers.hpp"
#include "stress_points.hpp"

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

/// Worst deviations of the reproducing conditions over all points of a table, each made
/// dimensionless with the point's support a (offsets are divided by a, derivatives times a).
struct Reproduction {
  double sumN = 0, sumNxi = 0, sumNeta = 0, sumNxieta = 0;  // |ΣN−1|, |ΣNξ|/a, ...
  double sumDx = 0, sumDxXi = 0, sumDxEta = 0, sumDxXiEta = 0;
  double sumDy = 0, sumDyXi = 0, sumDyEta = 0, sumDyXiEta = 0;
  double worst() const {
    return std::max({sumN, sumNxi, sumNeta, sumNxieta, sumDx, sumDxXi, sumDxEta, sumDxXiEta, sumDy,
                     sumDyXi, sumDyEta, sumDyXiEta});
  }
};

Reproduction checkReproduction(const ParticleModel& model, const StressPoints& sp,
                               const ShapeFunctionTable& t, const std::vector<double>& support) {
  Reproduction r;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    const double a = support[s];
    double n0 = 0, n1 = 0, n2 = 0, n3 = 0, x0 = 0, x1 = 0, x2 = 0, x3 = 0, y0 = 0, y1 = 0, y2 = 0,
           y3 = 0;
    for (int k = t.offset[s]; k < t.offset[s + 1]; ++k) {
      const int I = t.particle[k];
      const double d[3] = {model.x[I] - sp.x[s], model.y[I] - sp.y[s], model.z[I] - sp.z[s]};
      double xi = 0, eta = 0;
      for (int c = 0; c < 3; ++c) {
        xi += d[c] * sp.e1[3 * s + c];
        eta += d[c] * sp.e2[3 * s + c];
      }
      xi /= a;
      eta /= a;
      const double N = t.N[k], dx = t.dNdXi[k] * a, dy = t.dNdEta[k] * a;
      n0 += N;
      n1 += N * xi;
      n2 += N * eta;
      n3 += N * xi * eta;
      x0 += dx;
      x1 += dx * xi;
      x2 += dx * eta;
      x3 += dx * xi * eta;
      y0 += dy;
      y1 += dy * xi;
      y2 += dy * eta;
      y3 += dy * xi * eta;
    }
    auto upd = [](double& worst, double v) { worst = std::max(worst, std::abs(v)); };
    upd(r.sumN, n0 - 1.0);
    upd(r.sumNxi, n1);
    upd(r.sumNeta, n2);
    upd(r.sumNxieta, n3);
    upd(r.sumDx, x0);
    upd(r.sumDxXi, x1 - 1.0);  // Σ ∂N/∂ξ ξ = 1
    upd(r.sumDxEta, x2);
    upd(r.sumDxXiEta, x3);  // = η of the evaluation point = 0
    upd(r.sumDy, y0);
    upd(r.sumDyXi, y1);
    upd(r.sumDyEta, y2 - 1.0);
    upd(r.sumDyXiEta, y3);
  }
  return r;
}

void expectReproduces(const ParticleModel& model, double supportFactor, const char* what) {
  const StressPoints sp = makeStressPoints(model);
  const ShapeFunctionTable t = stressPointShapeFunctions(model, sp, supportFactor);
  ASSERT_EQ(t.numPoints(), sp.size());
  ASSERT_EQ(t.dNdXi.size(), t.N.size());
  std::vector<double> a = stressPointSupportSpacing(model, sp);
  for (double& v : a) v *= supportFactor;
  const Reproduction r = checkReproduction(model, sp, t, a);
  std::printf("[ %s ] worst reproducing-condition error %.2e (values %.1e, derivatives %.1e)\n",
              what, r.worst(), std::max({r.sumN, r.sumNxi, r.sumNeta, r.sumNxieta}),
              std::max({r.sumDx, r.sumDxXi, r.sumDxEta, r.sumDxXiEta, r.sumDy, r.sumDyXi,
                        r.sumDyEta, r.sumDyXiEta}));
  // Round-off: the sums have ~12–20 terms of size O(1) after scaling by a.
  constexpr double tol = 1e-12;
  EXPECT_LT(r.sumN, tol);
  EXPECT_LT(r.sumNxi, tol);
  EXPECT_LT(r.sumNeta, tol);
  EXPECT_LT(r.sumNxieta, tol);
  EXPECT_LT(r.sumDx, tol);
  EXPECT_LT(r.sumDxXi, tol);
  EXPECT_LT(r.sumDxEta, tol);
  EXPECT_LT(r.sumDxXiEta, tol);
  EXPECT_LT(r.sumDy, tol);
  EXPECT_LT(r.sumDyXi, tol);
  EXPECT_LT(r.sumDyEta, tol);
  EXPECT_LT(r.sumDyXiEta, tol);
}

/// A cylindrical patch of radius R about the y axis: θ ∈ [−θ0, θ0], y ∈ [0, L], fibers radial
/// (outward), quad cells counter-clockwise about the fiber, particle areas = quarter cells.
ParticleModel makeCylinderPatch(int nt, int ny, double R, double theta0, double L,
                                double jitter = 0.0) {
  ParticleModel m = makePlateModel(nt, ny, 2.0 * theta0, L, 0.01, steel(), jitter, 7);
  // makePlateModel's x is the arc parameter; wrap it onto the cylinder.
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const double th = m.x[i] - theta0;
    m.x[i] = R * std::sin(th);
    m.z[i] = R * std::cos(th);
    m.fiber[3 * i] = std::sin(th);
    m.fiber[3 * i + 1] = 0.0;
    m.fiber[3 * i + 2] = std::cos(th);
  }
  m.area.assign(m.numParticles(), 0.0);
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    Vec3 cen, nrm;
    double a = 0;
    m.cellGeometry(c, cen, a, nrm);
    for (int k = m.cellOffset[c]; k < m.cellOffset[c + 1]; ++k) m.area[m.cellNodes[k]] += 0.25 * a;
  }
  return m;
}

TEST(ShapeFunctions, WindowIsTheCubicBSpline) {
  EXPECT_DOUBLE_EQ(cubicSplineWindow(0.0), 2.0 / 3.0);
  EXPECT_NEAR(cubicSplineWindow(0.5), 1.0 / 6.0, 1e-15);  // both branches agree at ½
  EXPECT_NEAR(cubicSplineWindow(0.75), 4.0 / 3.0 - 3.0 + 2.25 - 4.0 / 3.0 * 0.421875, 1e-15);
  EXPECT_EQ(cubicSplineWindow(1.0), 0.0);
  EXPECT_EQ(cubicSplineWindow(1.5), 0.0);
}

TEST(ShapeFunctions, StressPointFramesFollowTheFibers) {
  const ParticleModel m = makePlateModel(5, 4, 1.0, 0.6, 0.01, steel());
  const StressPoints sp = makeStressPoints(m);
  ASSERT_EQ(sp.size(), 12u);
  EXPECT_NEAR(sp.x[0], 0.125, 1e-15);
  EXPECT_NEAR(sp.y[0], 0.1, 1e-15);
  EXPECT_NEAR(sp.weight[0], 0.25 * 0.2, 1e-15);
  EXPECT_NEAR(sp.spacing[0], std::sqrt(0.25 * 0.2), 1e-15);
  EXPECT_NEAR(sp.e1[0], 1.0, 1e-15);
  EXPECT_NEAR(sp.e2[1], 1.0, 1e-15);
  EXPECT_NEAR(sp.e3[2], 1.0, 1e-15);
  // The support spacing of a dx × dy rectangle is sqrt((dx² + dy²)/2).
  const std::vector<double> d = stressPointSupportSpacing(m, sp);
  EXPECT_NEAR(d[0], std::sqrt((0.25 * 0.25 + 0.2 * 0.2) / 2.0), 1e-15);
}

TEST(ShapeFunctions, ReproducesOnRegularCloud) {
  expectReproduces(makePlateModel(12, 9, 1.1, 0.8, 0.01, steel()), 2.0, "regular");
}

TEST(ShapeFunctions, ReproducesOnJitteredCloud) {
  expectReproduces(makePlateModel(14, 11, 1.3, 1.0, 0.01, steel(), 0.3, 3), 2.0, "jitter 30%");
}

TEST(ShapeFunctions, ReproducesOnCurvedCylindricalPatch) {
  expectReproduces(makeCylinderPatch(13, 11, 1.0, 0.5, 1.0), 2.0, "cylinder");
  expectReproduces(makeCylinderPatch(13, 11, 0.5, 0.6, 0.6, 0.25), 2.0, "cylinder, jittered");
}

TEST(ShapeFunctions, ReproducesWithLargerSupport) {
  expectReproduces(makePlateModel(14, 11, 1.3, 1.0, 0.01, steel(), 0.3, 5), 3.0, "c = 3");
}

TEST(ShapeFunctions, TwelveNeighboursAtAnInteriorCellCentre) {
  const ParticleModel m = makePlateModel(11, 11, 1.0, 1.0, 0.01, steel());
  const StressPoints sp = makeStressPoints(m);
  const ShapeFunctionTable t = stressPointShapeFunctions(m, sp, 2.0);
  // Cell (i, j) of the 10 × 10 cells; cells at least two away from the edge see a full support.
  for (int j = 2; j < 8; ++j)
    for (int i = 2; i < 8; ++i) {
      const int s = j * 10 + i;
      EXPECT_EQ(t.offset[s + 1] - t.offset[s], 12) << "cell " << s;
    }
  EXPECT_NEAR(stressPointSupportSpacing(m, sp)[0], 0.1, 1e-14);  // Δ = grid spacing
}

TEST(ShapeFunctions, DerivativesMatchCentralDifferences) {
  for (const double jitter : {0.0, 0.3}) {
    for (const bool curved : {false, true}) {
      const ParticleModel m = curved ? makeCylinderPatch(11, 9, 0.8, 0.5, 0.8, jitter)
                                     : makePlateModel(11, 9, 1.0, 0.8, 0.01, steel(), jitter, 9);
      const StressPoints sp = makeStressPoints(m);
      const double c = 2.0;
      const ShapeFunctionTable t = stressPointShapeFunctions(m, sp, c);
      std::vector<double> a = stressPointSupportSpacing(m, sp);
      for (double& v : a) v *= c;
      // Candidates: a slightly larger sphere, so the displaced points see their whole support.
      std::vector<double> big = a;
      for (double& v : big) v *= 1.01;
      const ParticleSearch search(m);
      const NeighbourLists cand = search.query(sp.x, sp.y, sp.z, big, sp.component);

      double worst = 0.0, scale = 0.0;
      for (std::size_t s = 0; s < sp.size(); ++s) {
        const int n = cand.offset[s + 1] - cand.offset[s];
        const std::span<const int> nb(cand.particle.data() + cand.offset[s], n);
        const Vec3 x{sp.x[s], sp.y[s], sp.z[s]};
        const Vec3 e1{sp.e1[3 * s], sp.e1[3 * s + 1], sp.e1[3 * s + 2]};
        const Vec3 e2{sp.e2[3 * s], sp.e2[3 * s + 1], sp.e2[3 * s + 2]};
        std::vector<double> N(n), dx(n), dy(n), Np(n), Nm(n);
        ASSERT_GT(evaluateShapeFunctions(m, x, e1, e2, a[s], nb, N, dx, dy), kMinMomentRcond);
        const double h = 1e-5 * a[s];
        for (int dir = 0; dir < 2; ++dir) {
          const Vec3& e = dir == 0 ? e1 : e2;
          const Vec3 xp{x[0] + h * e[0], x[1] + h * e[1], x[2] + h * e[2]};
          const Vec3 xm{x[0] - h * e[0], x[1] - h * e[1], x[2] - h * e[2]};
          ASSERT_GT(evaluateShapeFunctions(m, xp, e1, e2, a[s], nb, Np, {}, {}), 0.0);
          ASSERT_GT(evaluateShapeFunctions(m, xm, e1, e2, a[s], nb, Nm, {}, {}), 0.0);
          for (int k = 0; k < n; ++k) {
            const double fd = (Np[k] - Nm[k]) / (2.0 * h);
            const double an = dir == 0 ? dx[k] : dy[k];
            worst = std::max(worst, std::abs(fd - an) * a[s]);
            scale = std::max(scale, std::abs(an) * a[s]);
          }
        }
        // The table built by stressPointShapeFunctions agrees with the point evaluation.
        for (int k = t.offset[s]; k < t.offset[s + 1]; ++k) {
          const int I = t.particle[k];
          for (int q = 0; q < n; ++q)
            if (nb[q] == I) {
              EXPECT_NEAR(t.N[k], N[q], 1e-14);
              EXPECT_NEAR(t.dNdXi[k] * a[s], dx[q] * a[s], 1e-13);
              EXPECT_NEAR(t.dNdEta[k] * a[s], dy[q] * a[s], 1e-13);
            }
        }
      }
      std::printf("[ jitter %.1f%s ] worst |FD − analytic| · a = %.2e (max |∂N| · a = %.2f)\n",
                  jitter, curved ? ", curved" : "", worst, scale);
      // Central differences with h = 1e-5 a: truncation ~ (h/a)² = 1e-10, round-off ~ 1e-16 a/h
      // = 1e-11, relative to |∂N| · a ≈ 1.
      EXPECT_LT(worst, 1e-8 * scale);
      EXPECT_GT(scale, 0.1);
    }
  }
}

/// A plate (component 0, in z = 0) and a web (component 1, in the plane y = yw) standing on it
/// and sharing the plate's grid line j = jw. The web's fibers are +y.
ParticleModel makePlateWithWeb(int nx, int ny, int jw, int nz) {
  const double dx = 0.1;
  ParticleModel plate = makePlateModel(nx, ny, dx * (nx - 1), dx * (ny - 1), 0.01, steel());
  const int np0 = static_cast<int>(plate.numParticles());
  const double yw = jw * dx;
  std::vector<std::vector<int>> comps(np0, std::vector<int>{0});
  std::vector<std::vector<Vec3>> fibers(np0, std::vector<Vec3>{{0, 0, 1}});
  auto webId = [&](int i, int k) { return k == 0 ? jw * nx + i : np0 + (k - 1) * nx + i; };
  for (int i = 0; i < nx; ++i) {
    comps[webId(i, 0)].push_back(1);
    fibers[webId(i, 0)].push_back({0, 1, 0});
  }
  for (int k = 1; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      plate.x.push_back(i * dx);
      plate.y.push_back(yw);
      plate.z.push_back(k * dx);
      comps.push_back({1});
      fibers.push_back({{0, 1, 0}});
    }
  plate.memberOffset.assign(1, 0);
  plate.memberComponent.clear();
  plate.fiber.clear();
  plate.memberThickness.clear();
  for (std::size_t p = 0; p < comps.size(); ++p) {
    for (std::size_t q = 0; q < comps[p].size(); ++q) {
      plate.memberComponent.push_back(comps[p][q]);
      plate.fiber.insert(plate.fiber.end(), fibers[p][q].begin(), fibers[p][q].end());
      plate.memberThickness.push_back(0.01);
    }
    plate.memberOffset.push_back(static_cast<int>(plate.memberComponent.size()));
  }
  // Web cells: counter-clockwise about +y means the order (i,k), (i,k+1), (i+1,k+1), (i+1,k).
  for (int k = 0; k + 1 < nz; ++k)
    for (int i = 0; i + 1 < nx; ++i) {
      plate.cellNodes.insert(plate.cellNodes.end(),
                             {webId(i, k), webId(i, k + 1), webId(i + 1, k + 1), webId(i + 1, k)});
      plate.cellOffset.push_back(static_cast<int>(plate.cellNodes.size()));
      plate.cellComponent.push_back(1);
    }
  Component web;
  web.name = "web";
  web.kind = "web";
  web.thickness = 0.01;
  web.material = 0;
  plate.components.push_back(web);
  plate.area.assign(plate.numParticles(), 0.0);
  for (std::size_t c = 0; c < plate.numCells(); ++c) {
    Vec3 cen, nrm;
    double a = 0;
    plate.cellGeometry(c, cen, a, nrm);
    for (int k = plate.cellOffset[c]; k < plate.cellOffset[c + 1]; ++k)
      plate.area[plate.cellNodes[k]] += 0.25 * a;
  }
  plate.validate();
  return plate;
}

TEST(ShapeFunctions, SupportDomainsAreCutAtComponents) {
  const ParticleModel m = makePlateWithWeb(9, 9, 4, 5);
  const StressPoints sp = makeStressPoints(m);
  const ShapeFunctionTable t = stressPointShapeFunctions(m, sp, 2.0);
  std::vector<double> a = stressPointSupportSpacing(m, sp);
  for (double& v : a) v *= 2.0;
  // Without cutting, plate stress points next to the web would take web particles.
  const ParticleSearch search(m);
  const std::vector<int> any(sp.size(), -1);
  const NeighbourLists uncut = search.query(sp.x, sp.y, sp.z, a, any);
  int plateSeesWebUncut = 0, junctionShared = 0;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    for (int k = uncut.offset[s]; k < uncut.offset[s + 1]; ++k)
      if (sp.component[s] == 0 && m.membership(uncut.particle[k], 0) < 0) ++plateSeesWebUncut;
    for (int k = t.offset[s]; k < t.offset[s + 1]; ++k) {
      const int I = t.particle[k];
      EXPECT_GE(m.membership(I, sp.component[s]), 0)
          << "stress point " << s << " of component " << sp.component[s] << " takes particle " << I;
      if (m.membership(I, 0) >= 0 && m.membership(I, 1) >= 0) ++junctionShared;
    }
  }
  EXPECT_GT(plateSeesWebUncut, 0);  // the test geometry does exercise the cutting
  EXPECT_GT(junctionShared, 0);     // and both sides use the shared junction particles
  // The web's frame is its own: e3 = +y.
  EXPECT_NEAR(std::abs(sp.e3[3 * (sp.size() - 1) + 1]), 1.0, 1e-15);
  const Reproduction r = checkReproduction(m, sp, t, a);
  EXPECT_LT(r.worst(), 1e-12);
}

TEST(ShapeFunctions, TooSmallSupportIsAClearError) {
  const ParticleModel m = makePlateModel(6, 6, 0.5, 0.5, 0.01, steel());
  const StressPoints sp = makeStressPoints(m);
  // a = 0.5 Δ is less than the centroid–node distance Δ/√2: no particle in the support.
  try {
    (void)stressPointShapeFunctions(m, sp, 0.5);
    ADD_FAILURE() << "expected shiprk::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("stress point 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(0.05, 0.05, 0) m"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0 neighbour"), std::string::npos) << msg;
    EXPECT_NE(msg.find("support_factor"), std::string::npos) << msg;
  }
  EXPECT_THROW((void)particleShapeFunctions(m, 0.3), Error);
  EXPECT_THROW((void)stressPointShapeFunctions(m, sp, -1.0), Error);
  // Just above 1/√2 each cell's own four nodes are inside: regular, and still reproducing.
  expectReproduces(m, 0.75, "c = 0.75");
}

TEST(ShapeFunctions, CollinearNeighboursAreAClearError) {
  // Stress points of a 3 × 1 strip of cells, but the particles squashed onto the line y = 0:
  // every support is collinear, so the bilinear moment matrix is singular.
  const ParticleModel flat = makePlateModel(4, 2, 0.3, 0.1, 0.01, steel());
  const StressPoints sp = makeStressPoints(flat);
  ParticleModel m = flat;
  for (std::size_t i = 0; i < m.numParticles(); ++i) m.y[i] = 0.0;
  try {
    (void)stressPointShapeFunctions(m, sp, 2.0);
    ADD_FAILURE() << "expected shiprk::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("stress point 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
  }
}

TEST(ShapeFunctions, ParticleValuesReproduceLinearFields) {
  const ParticleModel m = makePlateModel(12, 10, 1.1, 0.9, 0.01, steel(), 0.3, 11);
  const ShapeFunctionTable t = particleShapeFunctions(m, 2.0);
  ASSERT_EQ(t.numPoints(), m.numParticles());
  EXPECT_TRUE(t.dNdXi.empty());
  double worst = 0.0, worstInterp = 0.0;
  for (std::size_t I = 0; I < m.numParticles(); ++I) {
    double s0 = 0, sx = 0, sy = 0, self = 0;
    for (int k = t.offset[I]; k < t.offset[I + 1]; ++k) {
      const int J = t.particle[k];
      s0 += t.N[k];
      sx += t.N[k] * (m.x[J] - m.x[I]) / 0.1;
      sy += t.N[k] * (m.y[J] - m.y[I]) / 0.1;
      if (J == static_cast<int>(I)) self = t.N[k];
    }
    worst = std::max({worst, std::abs(s0 - 1.0), std::abs(sx), std::abs(sy)});
    worstInterp = std::max(worstInterp, std::abs(self - 1.0));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(worstInterp, 0.1);  // RK functions are not interpolating (docs/solver.md)
}

TEST(ShapeFunctions, TableDoesNotDependOnThreadCount) {
  const ParticleModel m = makePlateModel(30, 25, 2.9, 2.4, 0.01, steel(), 0.3, 17);
  const StressPoints sp = makeStressPoints(m);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const ShapeFunctionTable t1 = stressPointShapeFunctions(m, sp, 2.0);
  omp_set_num_threads(3);
  const ShapeFunctionTable t3 = stressPointShapeFunctions(m, sp, 2.0);
  omp_set_num_threads(before);
  EXPECT_EQ(t1.offset, t3.offset);
  EXPECT_EQ(t1.particle, t3.particle);
  EXPECT_EQ(t1.N, t3.N);  // bitwise: same arithmetic per point
  EXPECT_EQ(t1.dNdXi, t3.dNdXi);
}

TEST(ShapeFunctions, LargeModelIsFast) {
  // About the warship's size: 354² ≈ 125k particles and stress points.
  const ParticleModel m = makePlateModel(354, 354, 35.3, 35.3, 0.01, steel(), 0.2, 13);
  const StressPoints sp = makeStressPoints(m);
  std::vector<double> a = stressPointSupportSpacing(m, sp);
  for (double& v : a) v *= 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  const ParticleSearch search(m);
  const auto t1 = std::chrono::steady_clock::now();
  const NeighbourLists nb = search.query(sp.x, sp.y, sp.z, a, sp.component);
  const auto t2 = std::chrono::steady_clock::now();
  const ShapeFunctionTable t = stressPointShapeFunctions(m, sp, 2.0);
  const auto t3 = std::chrono::steady_clock::now();
  const ShapeFunctionTable tp = particleShapeFunctions(m, 2.0);
  const auto t4 = std::chrono::steady_clock::now();
  auto sec = [](auto d) { return std::chrono::duration<double>(d).count(); };
  std::printf(
      "[ %zu particles, %zu stress points ] kd-tree build %.3f s, %zu queries %.3f s "
      "(%.1f neighbours each), stress-point shape functions (incl. search) %.3f s, particle "
      "shape functions %.3f s\n",
      m.numParticles(), sp.size(), sec(t1 - t0), sp.size(), sec(t2 - t1),
      double(nb.particle.size()) / sp.size(), sec(t3 - t2), sec(t4 - t3));
  EXPECT_EQ(t.N.size(), nb.particle.size());
  EXPECT_EQ(tp.numPoints(), m.numParticles());
}

// solver.shape_function_basis: quadratic. On a 30 %-jittered cloud (support factor 2.5) the
// stress-point functions reproduce every quadratic of the tangent offsets, values and first
// derivatives, to round-off; the bilinear basis misses ξ², η².
TEST(ShapeFunctions, QuadraticBasisReproducesQuadraticFieldsAndTheirDerivatives) {
  const ParticleModel m = makePlateModel(11, 11, 1.0, 1.0, 0.01, steel(), 0.3, 3);
  const StressPoints sp = makeStressPoints(m);
  double worst[2] = {0.0, 0.0};
  for (const bool quadratic : {false, true}) {
    const ShapeFunctionTable t = stressPointShapeFunctions(m, sp, 2.5, quadratic);
    for (std::size_t s = 0; s < sp.size(); ++s) {
      // f = ξ² + 2 ξη − η² about the point: f = 0, f,ξ = 0, f,η = 0 there.
      double f = 0.0, fx = 0.0, fy = 0.0;
      for (int j = t.offset[s]; j < t.offset[s + 1]; ++j) {
        const int I = t.particle[j];
        const double xi = m.x[I] - sp.x[s], eta = m.y[I] - sp.y[s];
        const double v = xi * xi + 2.0 * xi * eta - eta * eta;
        f += t.N[j] * v;
        fx += t.dNdXi[j] * v;
        fy += t.dNdEta[j] * v;
      }
      const double d = 0.1;  // spacing
      worst[quadratic] = std::max(
          {worst[quadratic], std::fabs(f) / (d * d), std::fabs(fx) / d, std::fabs(fy) / d});
    }
  }
  std::printf("quadratic field: worst error bilinear %.2e, quadratic %.2e (of Δ², Δ)\n", worst[0],
              worst[1]);
  EXPECT_GT(worst[0], 1e-3);
  EXPECT_LT(worst[1], 1e-10);
}

}  // namespace
}  // namespace shiprk
