#include "stress_points.hpp"

#include <cmath>
#include <sstream>

#include "shiprk/error.hpp"

namespace shiprk {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

std::string where(const ParticleModel& model, std::size_t m, const Vec3& c) {
  std::ostringstream s;
  s << "cell " << m;
  const int comp = model.cellComponent[m];
  if (comp >= 0 && comp < static_cast<int>(model.components.size()))
    s << " of component '" << model.components[comp].name << "'";
  s << " at (" << c[0] << ", " << c[1] << ", " << c[2] << ") m";
  return s.str();
}

/// The lamina frame at a point of cell m with the (unnormalised) normal n: e3 = n/|n|, e1 the
/// cell's first edge projected onto the tangent plane, e2 = e3 × e1.
void laminaFrame(const ParticleModel& model, std::size_t m, const Vec3& c, Vec3 e3, Vec3& e1,
                 Vec3& e2) {
  const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
  const double n3 = std::sqrt(dot(e3, e3));
  if (!(n3 > 1e-12 * (e - b)))
    throw Error("stress points: " + where(model, m, c) +
                ": the fibers of its nodes cancel (opposite orientation within one component); "
                "fibers must be consistently oriented per component");
  for (int d = 0; d < 3; ++d) e3[d] /= n3;
  const Vec3 p0 = model.position(model.cellNodes[b]), p1 = model.position(model.cellNodes[b + 1]);
  Vec3 t{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const double tn = dot(t, e3);
  for (int d = 0; d < 3; ++d) t[d] -= tn * e3[d];
  const double n1 = std::sqrt(dot(t, t));
  if (!(n1 > 0.0))
    throw Error("stress points: " + where(model, m, c) +
                ": its first edge is parallel to the fibers; fibers must be near-normal to "
                "the surface");
  for (int d = 0; d < 3; ++d) e1[d] = t[d] / n1;
  e2 = cross(e3, e1);
}

/// The Gauss rule per cell (stress_points_per_cell: 4). A quadrilateral gets the 2 × 2 points
/// ±1/√3 of its bilinear map, weighted by the map's area element and scaled so that the cell's
/// points sum to its area; a triangle the 3-point rule at the barycentric (2/3, 1/6, 1/6)
/// points, a third of its area each (exact for quadratics); another polygon its centroid. The
/// normal at a point is the cell's fibers interpolated there (the same shape functions).
StressPoints gaussStressPoints(const ParticleModel& model) {
  const std::size_t nc = model.numCells();
  StressPoints sp;
  sp.cellPoint.assign(nc + 1, 0);
  const double g = 1.0 / std::sqrt(3.0);
  for (std::size_t m = 0; m < nc; ++m) {
    Vec3 c, normal;
    double area = 0.0;
    model.cellGeometry(m, c, area, normal);
    const int comp = model.cellComponent[m];
    if (!(area > 0.0))
      throw Error("stress points: " + where(model, m, c) +
                  " has zero area (degenerate or collinear nodes); the mesher must not emit it");
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1], nn = e - b;
    std::vector<const double*> fib(nn);
    std::vector<Vec3> X(nn);
    for (int k = 0; k < nn; ++k) {
      const int node = model.cellNodes[b + k];
      const int mem = model.membership(node, comp);
      if (mem < 0)
        throw Error("stress points: " + where(model, m, c) + ": node particle " +
                    std::to_string(node) + " is not a member of the cell's component");
      fib[k] = &model.fiber[3 * mem];
      X[k] = model.position(node);
    }
    // Per point: the nodal weights (shape functions) and the raw area weight.
    std::vector<std::vector<double>> shape;
    std::vector<double> raw;
    if (nn == 4) {
      for (int q = 0; q < 4; ++q) {
        const double r = (q == 1 || q == 2) ? g : -g, t = q >= 2 ? g : -g;
        shape.push_back({0.25 * (1 - r) * (1 - t), 0.25 * (1 + r) * (1 - t),
                         0.25 * (1 + r) * (1 + t), 0.25 * (1 - r) * (1 + t)});
        const double dr[4] = {-0.25 * (1 - t), 0.25 * (1 - t), 0.25 * (1 + t), -0.25 * (1 + t)};
        const double dt[4] = {-0.25 * (1 - r), -0.25 * (1 + r), 0.25 * (1 + r), 0.25 * (1 - r)};
        Vec3 xr{0, 0, 0}, xt{0, 0, 0};
        for (int k = 0; k < 4; ++k)
          for (int d = 0; d < 3; ++d) xr[d] += dr[k] * X[k][d], xt[d] += dt[k] * X[k][d];
        const Vec3 a = cross(xr, xt);
        raw.push_back(std::sqrt(dot(a, a)));
      }
    } else if (nn == 3) {
      for (int q = 0; q < 3; ++q) {
        std::vector<double> w(3, 1.0 / 6.0);
        w[q] = 2.0 / 3.0;
        shape.push_back(w);
        raw.push_back(1.0);
      }
    } else {
      shape.push_back(std::vector<double>(nn, 1.0 / nn));
      raw.push_back(1.0);
    }
    double rawSum = 0.0;
    for (double r : raw) rawSum += r;
    if (!(rawSum > 0.0))
      throw Error("stress points: " + where(model, m, c) +
                  " has a degenerate bilinear map (zero area element at every Gauss point)");
    for (std::size_t q = 0; q < shape.size(); ++q) {
      Vec3 p{0, 0, 0}, n3{0, 0, 0};
      if (nn == 3 || nn == 4) {
        for (int k = 0; k < nn; ++k)
          for (int d = 0; d < 3; ++d) p[d] += shape[q][k] * X[k][d];
      } else {
        p = c;
      }
      for (int k = 0; k < nn; ++k)
        for (int d = 0; d < 3; ++d) n3[d] += shape[q][k] * fib[k][d];
      Vec3 e1, e2;
      laminaFrame(model, m, p, n3, e1, e2);
      const double len = std::sqrt(dot(n3, n3));
      sp.x.push_back(p[0]);
      sp.y.push_back(p[1]);
      sp.z.push_back(p[2]);
      sp.weight.push_back(area * raw[q] / rawSum);
      sp.component.push_back(comp);
      for (int d = 0; d < 3; ++d) {
        sp.e1.push_back(e1[d]);
        sp.e2.push_back(e2[d]);
        sp.e3.push_back(n3[d] / len);
      }
      sp.spacing.push_back(std::sqrt(area));
      sp.cell.push_back(static_cast<int>(m));
    }
    sp.cellPoint[m + 1] = static_cast<int>(sp.weight.size());
  }
  return sp;
}

}  // namespace

StressPoints makeStressPoints(const ParticleModel& model, int pointsPerCell) {
  if (pointsPerCell != 1 && pointsPerCell != 4)
    throw Error("stress points: " + std::to_string(pointsPerCell) +
                " points per cell requested, expected 1 (the centroid) or 4 (the Gauss rule)");
  if (pointsPerCell == 4) return gaussStressPoints(model);
  const std::size_t nc = model.numCells();
  StressPoints sp;
  sp.x.resize(nc);
  sp.y.resize(nc);
  sp.z.resize(nc);
  sp.weight.resize(nc);
  sp.component.resize(nc);
  sp.e1.resize(3 * nc);
  sp.e2.resize(3 * nc);
  sp.e3.resize(3 * nc);
  sp.spacing.resize(nc);
  sp.cell.resize(nc);
  sp.cellPoint.resize(nc + 1);
  for (std::size_t m = 0; m <= nc; ++m) sp.cellPoint[m] = static_cast<int>(m);

  for (std::size_t m = 0; m < nc; ++m) {
    Vec3 c, normal;
    double area = 0.0;
    model.cellGeometry(m, c, area, normal);
    const int comp = model.cellComponent[m];
    if (!(area > 0.0))
      throw Error("stress points: " + where(model, m, c) +
                  " has zero area (degenerate or collinear nodes); the mesher must not emit it");

    // The lamina normal follows the fibers, not the cell's winding, so that the frame has the
    // orientation the component's fibers were given (and curved cells get the mean normal).
    Vec3 e3{0, 0, 0};
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
    for (int k = b; k < e; ++k) {
      const int node = model.cellNodes[k];
      const int mem = model.membership(node, comp);
      if (mem < 0)
        throw Error("stress points: " + where(model, m, c) + ": node particle " +
                    std::to_string(node) + " is not a member of the cell's component");
      for (int d = 0; d < 3; ++d) e3[d] += model.fiber[3 * mem + d];
    }
    double n3 = std::sqrt(dot(e3, e3));
    if (!(n3 > 1e-12 * (e - b)))
      throw Error("stress points: " + where(model, m, c) +
                  ": the fibers of its nodes cancel (opposite orientation within one component); "
                  "fibers must be consistently oriented per component");
    for (int d = 0; d < 3; ++d) e3[d] /= n3;

    // e1 along the first cell edge, projected onto the tangent plane.
    const Vec3 p0 = model.position(model.cellNodes[b]), p1 = model.position(model.cellNodes[b + 1]);
    Vec3 t{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const double tn = dot(t, e3);
    for (int d = 0; d < 3; ++d) t[d] -= tn * e3[d];
    const double n1 = std::sqrt(dot(t, t));
    if (!(n1 > 0.0))
      throw Error("stress points: " + where(model, m, c) +
                  ": its first edge is parallel to the fibers; fibers must be near-normal to "
                  "the surface");
    for (int d = 0; d < 3; ++d) t[d] /= n1;
    const Vec3 e2 = cross(e3, t);

    sp.x[m] = c[0];
    sp.y[m] = c[1];
    sp.z[m] = c[2];
    sp.weight[m] = area;
    sp.component[m] = comp;
    for (int d = 0; d < 3; ++d) {
      sp.e1[3 * m + d] = t[d];
      sp.e2[3 * m + d] = e2[d];
      sp.e3[3 * m + d] = e3[d];
    }
    sp.spacing[m] = std::sqrt(area);
    sp.cell[m] = static_cast<int>(m);
  }
  return sp;
}

}  // namespace shiprk
