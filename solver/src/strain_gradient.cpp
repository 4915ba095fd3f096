// Strain-gradient stabilisation of the one-point shell integration; see strain_gradient.hpp.
#include "strain_gradient.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace shiprk {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

double implicitSecondDerivatives(const ParticleModel& model, const Vec3& x, const Vec3& e1,
                                 const Vec3& e2, double support, std::span<const int> neighbours,
                                 std::span<double> Nxx, std::span<double> Nxy,
                                 std::span<double> Nyy) {
  const std::size_t n = neighbours.size();
  const double ia = 1.0 / support;
  // Basis in the support-scaled tangent offsets (s, t) = (ξ, η)/a of X_I − x, window φ_I.
  auto terms = [&](int I, Vec6& p) {
    const double dx = model.x[I] - x[0], dy = model.y[I] - x[1], dz = model.z[I] - x[2];
    const double s = (dx * e1[0] + dy * e1[1] + dz * e1[2]) * ia;
    const double t = (dx * e2[0] + dy * e2[1] + dz * e2[2]) * ia;
    p << 1.0, s, t, s * s, s * t, t * t;
    return cubicSplineWindow(std::sqrt(dx * dx + dy * dy + dz * dz) * ia) * model.area[I];
  };
  Mat6 M = Mat6::Zero();
  int active = 0;
  Vec6 p;
  for (std::size_t k = 0; k < n; ++k) {
    const double phi = terms(neighbours[k], p);
    if (phi <= 0.0) continue;
    ++active;
    M.noalias() += phi * p * p.transpose();
  }
  if (active < 6) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(M);
  if (eig.info() != Eigen::Success) return 0.0;
  const Vec6 lam = eig.eigenvalues();
  if (!(lam(5) > 0.0)) return 0.0;
  const double rcond = lam(0) / lam(5);
  if (!(rcond >= kMinMomentRcond)) return std::max(rcond, 0.0);
  const Mat6 Minv =
      eig.eigenvectors() * lam.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  // Σ_I Ψ_I p(X_I − x) = H: the Taylor coefficients of f in (s, t) are (f, a f,ξ, a f,η,
  // a² f,ξξ/2, a² f,ξη, a² f,ηη/2), so H picks 2/a², 1/a², 2/a² of the quadratic ones.
  const Vec6 bxx = Minv.col(3) * (2.0 * ia * ia);
  const Vec6 bxy = Minv.col(4) * (ia * ia);
  const Vec6 byy = Minv.col(5) * (2.0 * ia * ia);
  for (std::size_t k = 0; k < n; ++k) {
    const double phi = terms(neighbours[k], p);
    if (phi <= 0.0) {
      Nxx[k] = Nxy[k] = Nyy[k] = 0.0;
      continue;
    }
    Nxx[k] = bxx.dot(p) * phi;
    Nxy[k] = bxy.dot(p) * phi;
    Nyy[k] = byy.dot(p) * phi;
  }
  return rcond;
}

void cellSecondMoments(const ParticleModel& model, const StressPoints& points, std::size_t s,
                       double M[3]) {
  M[0] = M[1] = M[2] = 0.0;
  const int k0 = model.cellOffset[s], k1 = model.cellOffset[s + 1];
  const int nk = k1 - k0;
  if (nk < 3) return;
  const double* e1 = &points.e1[3 * s];
  const double* e2 = &points.e2[3 * s];
  auto local = [&](int k, double& u, double& w) {
    const int p = model.cellNodes[k0 + (k % nk)];
    const double d[3] = {model.x[p] - points.x[s], model.y[p] - points.y[s],
                         model.z[p] - points.z[s]};
    u = dot(d, e1);
    w = dot(d, e2);
  };
  // The polygon's moments by its edges (Green's theorem), about the stress point.
  double area2 = 0.0, ixx = 0.0, ixy = 0.0, iyy = 0.0;
  for (int k = 0; k < nk; ++k) {
    double x0, y0, x1, y1;
    local(k, x0, y0);
    local(k + 1, x1, y1);
    const double c = x0 * y1 - x1 * y0;
    area2 += c;
    ixx += c * (x0 * x0 + x0 * x1 + x1 * x1);
    iyy += c * (y0 * y0 + y0 * y1 + y1 * y1);
    ixy += c * (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0);
  }
  if (!(std::fabs(area2) > 0.0)) return;
  // Signed sums / the signed area: orientation-free; scaled to the stress point's weight.
  const double scale = points.weight[s] / (0.5 * area2);
  M[0] = scale * ixx / 12.0;
  M[1] = scale * ixy / 24.0;
  M[2] = scale * iyy / 12.0;
}

StrainGradientTable strainGradientTable(const ParticleModel& model, const StressPoints& points,
                                        const ShapeFunctionTable& table, double supportFactor) {
  StrainGradientTable t;
  const std::size_t ns = points.size(), nslots = table.particle.size();
  t.Nxx.assign(nslots, 0.0);
  t.Nxy.assign(nslots, 0.0);
  t.Nyy.assign(nslots, 0.0);
  t.moment.assign(3 * ns, 0.0);
  const std::vector<double> spacing = stressPointSupportSpacing(model, points);
  std::size_t singular = 0;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : singular)
  for (std::size_t s = 0; s < ns; ++s) {
    const int b = table.offset[s], n = table.offset[s + 1] - b;
    const Vec3 x = {points.x[s], points.y[s], points.z[s]};
    const Vec3 e1 = {points.e1[3 * s], points.e1[3 * s + 1], points.e1[3 * s + 2]};
    const Vec3 e2 = {points.e2[3 * s], points.e2[3 * s + 1], points.e2[3 * s + 2]};
    const double rc = implicitSecondDerivatives(
        model, x, e1, e2, supportFactor * spacing[s],
        std::span<const int>(table.particle.data() + b, n), std::span<double>(t.Nxx.data() + b, n),
        std::span<double>(t.Nxy.data() + b, n), std::span<double>(t.Nyy.data() + b, n));
    if (!(rc >= kMinMomentRcond)) {
      ++singular;
      continue;
    }
    cellSecondMoments(model, points, s, &t.moment[3 * s]);
  }
  t.singular = singular;
  return t;
}

void frameDerivative(const double t1[3], const double t2[3], const double dt1[3],
                     const double dt2[3], double dq[3][3]) {
  const double n1 = std::sqrt(dot(t1, t1));
  double e1[3], de1[3];
  for (int d = 0; d < 3; ++d) e1[d] = t1[d] / n1;
  const double a = dot(e1, dt1);
  for (int d = 0; d < 3; ++d) de1[d] = (dt1[d] - a * e1[d]) / n1;
  double c[3], dc[3], u[3], w[3];
  cross(e1, t2, c);
  cross(de1, t2, u);
  cross(e1, dt2, w);
  for (int d = 0; d < 3; ++d) dc[d] = u[d] + w[d];
  const double nc = std::sqrt(dot(c, c));
  double e3[3], de3[3];
  for (int d = 0; d < 3; ++d) e3[d] = c[d] / nc;
  const double b = dot(e3, dc);
  for (int d = 0; d < 3; ++d) de3[d] = (dc[d] - b * e3[d]) / nc;
  cross(de3, e1, u);
  cross(e3, de1, w);
  for (int d = 0; d < 3; ++d) {
    dq[0][d] = de1[d];
    dq[1][d] = u[d] + w[d];
    dq[2][d] = de3[d];
  }
}

void strainRateGradient(const double L[3][3], const double inv[3][3], const double dJ[3][3],
                        const double dV[3][3], const double D[3][3], const double q[3][3],
                        const double dq[3][3], double out[5]) {
  // A = V,i − L J,i (columns), D,i = sym(A J⁻¹).
  double A[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      A[r][c] = dV[c][r] - (L[r][0] * dJ[c][0] + L[r][1] * dJ[c][1] + L[r][2] * dJ[c][2]);
  double G[3][3], Di[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      G[r][c] = A[r][0] * inv[0][c] + A[r][1] * inv[1][c] + A[r][2] * inv[2][c];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Di[r][c] = 0.5 * (G[r][c] + G[c][r]);
  // Local: q D,i qᵀ + dq D qᵀ + q D dqᵀ.
  double qDi[3][3], dqD[3][3], qD[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      qDi[r][c] = q[r][0] * Di[0][c] + q[r][1] * Di[1][c] + q[r][2] * Di[2][c];
      dqD[r][c] = dq[r][0] * D[0][c] + dq[r][1] * D[1][c] + dq[r][2] * D[2][c];
      qD[r][c] = q[r][0] * D[0][c] + q[r][1] * D[1][c] + q[r][2] * D[2][c];
    }
  double l[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      l[r][c] = qDi[r][0] * q[c][0] + qDi[r][1] * q[c][1] + qDi[r][2] * q[c][2] +
                dqD[r][0] * q[c][0] + dqD[r][1] * q[c][1] + dqD[r][2] * q[c][2] +
                qD[r][0] * dq[c][0] + qD[r][1] * dq[c][1] + qD[r][2] * dq[c][2];
  out[0] = l[0][0];
  out[1] = l[1][1];
  out[2] = l[0][1] + l[1][0];
  out[3] = l[0][2] + l[2][0];
  out[4] = l[1][2] + l[2][1];
}

void strainGradientForce(const double R[5], const double q[3][3], const double dq[3][3],
                         const double inv[3][3], const double dJ[3][3], double dv, double z,
                         double Pa[3][3], double Pb[3][3], double P2a[3][3], double P2b[3][3]) {
  const double Rh[3][3] = {{R[0], R[2], R[3]}, {R[2], R[1], R[4]}, {R[3], R[4], 0.0}};
  // S = qᵀ R q (global), T = dqᵀ R q + qᵀ R dq.
  double Rq[3][3], Rdq[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      Rq[r][c] = Rh[r][0] * q[0][c] + Rh[r][1] * q[1][c] + Rh[r][2] * q[2][c];
      Rdq[r][c] = Rh[r][0] * dq[0][c] + Rh[r][1] * dq[1][c] + Rh[r][2] * dq[2][c];
    }
  double S[3][3], T[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      S[r][c] = q[0][r] * Rq[0][c] + q[1][r] * Rq[1][c] + q[2][r] * Rq[2][c];
      T[r][c] = dq[0][r] * Rq[0][c] + dq[1][r] * Rq[1][c] + dq[2][r] * Rq[2][c] +
                q[0][r] * Rdq[0][c] + q[1][r] * Rdq[1][c] + q[2][r] * Rdq[2][c];
    }
  // G = S J⁻ᵀ dv (conjugate to V,i); K = J⁻¹ J,i; the part conjugate to V: (T J⁻ᵀ) dv − G Kᵀ.
  double G[3][3], K[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      G[r][c] = (S[r][0] * inv[c][0] + S[r][1] * inv[c][1] + S[r][2] * inv[c][2]) * dv;
      K[r][c] = inv[r][0] * dJ[c][0] + inv[r][1] * dJ[c][1] + inv[r][2] * dJ[c][2];
    }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double Pv = (T[r][0] * inv[c][0] + T[r][1] * inv[c][1] + T[r][2] * inv[c][2]) * dv -
                        (G[r][0] * K[c][0] + G[r][1] * K[c][1] + G[r][2] * K[c][2]);
      Pa[r][c] += Pv;
      Pb[r][c] += z * Pv;
      P2a[r][c] += G[r][c];
      P2b[r][c] += z * G[r][c];
    }
}

}  // namespace shiprk
