// Small model builders shared by the solver tests. Header-only on purpose: every test file
// includes it and no test library has to be linked.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

/// A flat rectangular plate in the z = 0 plane, [0, lx] × [0, ly], with nx × ny particles on a
/// regular grid and (nx−1)(ny−1) quad cells, counter-clockwise about +z. One component "plate"
/// (kind "plate", the given thickness [m]) and one material (index 0); all fibers are +z.
///
/// jitter > 0 displaces every interior particle by up to jitter × spacing in x and in y
/// (uniformly, deterministic for a given seed); boundary particles stay on the grid so that the
/// edges stay straight. Keep jitter < 0.5 so that cells stay convex.
///
/// Particle area A_I = a quarter of each adjacent cell's area (so Σ A_I = lx·ly exactly).
/// Particle sets: "edges" (the whole boundary), "edge_x0" (x = 0), "edge_x1" (x = lx),
/// "edge_y0" (y = 0), "edge_y1" (y = ly), "centre" (the one particle nearest (lx/2, ly/2)).
/// nominalSpacing = max(lx/(nx−1), ly/(ny−1)).
/// Linear-elastic structural steel: E = 210 GPa, ν (default 0.3), ρ = 7800 kg/m³.
inline Material elasticSteel(double nu = 0.3) {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = nu;
  m.density = 7800.0;
  return m;
}

/// Particle areas A_I = a quarter of each adjacent cell's area (for quad cells; again after the
/// particles have moved).
inline void quarterCellAreas(ParticleModel& m) {
  m.area.assign(m.numParticles(), 0.0);
  for (std::size_t cell = 0; cell < m.numCells(); ++cell) {
    Vec3 centroid, normal;
    double a = 0.0;
    m.cellGeometry(cell, centroid, a, normal);
    for (int k = m.cellOffset[cell]; k < m.cellOffset[cell + 1]; ++k)
      m.area[m.cellNodes[k]] += 0.25 * a;
  }
}

inline ParticleModel makePlateModel(int nx, int ny, double lx, double ly, double thickness,
                                    const Material& material, double jitter = 0.0,
                                    unsigned seed = 1) {
  if (nx < 2 || ny < 2) throw std::invalid_argument("makePlateModel: nx, ny must be >= 2");
  ParticleModel m;
  const double dx = lx / (nx - 1), dy = ly / (ny - 1);
  const int n = nx * ny;
  auto id = [nx](int i, int j) { return j * nx + i; };

  // mt19937's output is fully specified by the standard (unlike the distributions), so the
  // jittered cloud is the same on every platform.
  std::mt19937 rng(seed);
  auto unit = [&rng]() {  // uniform in [−1, 1]
    return 2.0 * (static_cast<double>(rng()) / static_cast<double>(std::mt19937::max())) - 1.0;
  };

  m.x.resize(n);
  m.y.resize(n);
  m.z.assign(n, 0.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int p = id(i, j);
      m.x[p] = i * dx;
      m.y[p] = j * dy;
      const bool interior = i > 0 && i < nx - 1 && j > 0 && j < ny - 1;
      if (jitter > 0.0 && interior) {
        m.x[p] += jitter * dx * unit();
        m.y[p] += jitter * dy * unit();
      }
    }

  m.memberOffset.resize(n + 1);
  for (int p = 0; p <= n; ++p) m.memberOffset[p] = p;
  m.memberComponent.assign(n, 0);
  m.fiber.resize(3 * n);
  for (int p = 0; p < n; ++p) {
    m.fiber[3 * p] = 0.0;
    m.fiber[3 * p + 1] = 0.0;
    m.fiber[3 * p + 2] = 1.0;
  }
  m.memberThickness.assign(n, thickness);

  m.cellOffset.push_back(0);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      m.cellNodes.insert(m.cellNodes.end(),
                         {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      m.cellOffset.push_back(static_cast<int>(m.cellNodes.size()));
      m.cellComponent.push_back(0);
    }

  Component c;
  c.name = "plate";
  c.kind = "plate";
  c.thickness = thickness;
  c.material = 0;
  m.components.push_back(c);
  m.materials.push_back(material);

  quarterCellAreas(m);

  std::vector<int> edges, x0, x1, y0, y1;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int p = id(i, j);
      if (i == 0) x0.push_back(p);
      if (i == nx - 1) x1.push_back(p);
      if (j == 0) y0.push_back(p);
      if (j == ny - 1) y1.push_back(p);
      if (i == 0 || i == nx - 1 || j == 0 || j == ny - 1) edges.push_back(p);
    }
  int centre = 0;
  double best = 1e300;
  for (int p = 0; p < n; ++p) {
    const double d = std::hypot(m.x[p] - 0.5 * lx, m.y[p] - 0.5 * ly);
    if (d < best) {
      best = d;
      centre = p;
    }
  }
  m.particleSets["edges"] = edges;
  m.particleSets["edge_x0"] = x0;
  m.particleSets["edge_x1"] = x1;
  m.particleSets["edge_y0"] = y0;
  m.particleSets["edge_y1"] = y1;
  m.particleSets["centre"] = {centre};

  m.nominalSpacing = std::max(dx, dy);
  return m;
}

/// A cylindrical patch of radius R about the y axis: the arc parameter of a plate (arc length
/// 2 θ0 R, θ ∈ [−θ0, θ0], y ∈ [0, L]) wrapped onto the cylinder, fibers radial (outward), areas
/// a quarter of each adjacent cell's.
inline ParticleModel makeCylinderPatch(int nt, int ny, double R, double theta0, double L,
                                       double jitter, const Material& mat,
                                       double thickness = 0.01) {
  ParticleModel m = makePlateModel(nt, ny, 2.0 * theta0 * R, L, thickness, mat, jitter, 7);
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const double th = m.x[i] / R - theta0;
    m.x[i] = R * std::sin(th);
    m.z[i] = R * std::cos(th);
    m.fiber[3 * i] = std::sin(th);
    m.fiber[3 * i + 1] = 0.0;
    m.fiber[3 * i + 2] = std::cos(th);
  }
  quarterCellAreas(m);
  return m;
}

/// Bends a plate of makePlateModel (centred on (0.5, 0.5)) into the elliptic paraboloid
/// z = x²/(2·2 m) + y²/(2·3 m), fibers along the surface normal: curved, unsymmetric stencils.
inline void bendIntoParaboloid(ParticleModel& model) {
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    const double x = model.x[i] - 0.5, y = model.y[i] - 0.5;
    model.z[i] = x * x / (2 * 2.0) + y * y / (2 * 3.0);
    const double nx = -x / 2.0, ny = -y / 3.0, len = std::sqrt(nx * nx + ny * ny + 1.0);
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
      model.fiber[3 * k] = nx / len;
      model.fiber[3 * k + 1] = ny / len;
      model.fiber[3 * k + 2] = 1.0 / len;
    }
  }
}

}  // namespace shiprk
