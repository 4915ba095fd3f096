// Ship models: the hull generator (Wigley, DTMB 5415), the warship and cabin scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {
namespace {

Material steel() {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7800.0;
  return m;
}

Scene sceneWith(double spacing) {
  Scene s;
  s.path = (std::filesystem::path(::testing::TempDir()) / "ships_test.yaml").string();
  s.text = "test scene";
  s.hash = "0123456789abcdef";
  s.materials["steel"] = steel();
  s.resolution.spacing = spacing;
  return s;
}

GeometrySpec hullSpec(const std::string& form) {
  GeometrySpec g;
  g.params.type = "hull";
  g.params.file = "test.yaml";
  g.params.line = 3;
  g.params.strings["form"] = form;
  g.name = "hull";
  g.material = "steel";
  g.thickness = 0.012;
  return g;
}

/// The Wigley hull of most tests: L = 100 m, B = 10 m, T = 6.25 m; depth [m] when given.
GeometrySpec wigleySpec(double depth = 0.0) {
  GeometrySpec g = hullSpec("wigley");
  g.params.numbers["length"] = 100.0;
  g.params.numbers["breadth"] = 10.0;
  g.params.numbers["draught"] = 6.25;
  if (depth > 0.0) g.params.numbers["depth"] = depth;
  return g;
}

double totalArea(const ParticleModel& m) {
  double a = 0.0;
  for (double v : m.area) a += v;
  return a;
}

/// The components a reference names (scene grammar): "hull.shell" is the starboard and port
/// sides and the transom.
std::vector<int> named(const ParticleModel& m, const std::string& ref) {
  std::vector<int> out;
  for (std::size_t c = 0; c < m.components.size(); ++c)
    if (componentNameMatches(ref, m.components[c].name)) out.push_back(static_cast<int>(c));
  return out;
}

bool inSet(const std::vector<int>& comps, int c) {
  return std::find(comps.begin(), comps.end(), c) != comps.end();
}

/// Index of particle i's membership in the first of comps it belongs to, or -1.
int memberK(const ParticleModel& m, std::size_t i, const std::vector<int>& comps) {
  for (int c : comps)
    if (const int k = m.membership(i, c); k >= 0) return k;
  return -1;
}

double componentArea(const ParticleModel& m, const std::vector<int>& comps) {
  double a = 0.0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    if (!inSet(comps, m.cellComponent[c])) continue;
    Vec3 centroid, normal;
    double area;
    m.cellGeometry(c, centroid, area, normal);
    a += area;
  }
  return a;
}
double componentArea(const ParticleModel& m, int comp) {
  return componentArea(m, std::vector<int>{comp});
}

/// Edges of the components' cells used by a single cell (free edges), as particle pairs.
std::vector<std::pair<int, int>> freeEdges(const ParticleModel& m, const std::vector<int>& comps) {
  std::map<std::pair<int, int>, int> count;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    if (!inSet(comps, m.cellComponent[c])) continue;
    const int b = m.cellOffset[c], e = m.cellOffset[c + 1];
    for (int q = b; q < e; ++q) {
      int i = m.cellNodes[q], j = m.cellNodes[q + 1 < e ? q + 1 : b];
      ++count[{std::min(i, j), std::max(i, j)}];
    }
  }
  std::vector<std::pair<int, int>> out;
  for (const auto& [edge, n] : count)
    if (n == 1) out.push_back(edge);
  return out;
}
std::vector<std::pair<int, int>> freeEdges(const ParticleModel& m, int comp) {
  return freeEdges(m, std::vector<int>{comp});
}

/// Pieces of the components connected through their own cells.
int pieces(const ParticleModel& m, const std::vector<int>& comps) {
  std::vector<int> parent(m.numParticles());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::set<int> used;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    if (!inSet(comps, m.cellComponent[c])) continue;
    for (int q = m.cellOffset[c]; q < m.cellOffset[c + 1]; ++q) {
      used.insert(m.cellNodes[q]);
      parent[find(m.cellNodes[q])] = find(m.cellNodes[m.cellOffset[c]]);
    }
  }
  std::set<int> roots;
  for (int i : used) roots.insert(find(i));
  return static_cast<int>(roots.size());
}
int pieces(const ParticleModel& m, int comp) { return pieces(m, std::vector<int>{comp}); }

/// Wigley half-breadth and its surface area ∫∫ √(1 + y_x² + y_z²) dx dz over both sides,
/// by the midpoint rule on a 2000 × 2000 grid (error far below 1e-5 relative).
double wigleyArea(double L, double B, double T, double x0, double x1) {
  const int n = 2000;
  double a = 0.0;
  const double dx = (x1 - x0) / n;
  for (int i = 0; i < n; ++i) {
    const double x = x0 + (i + 0.5) * dx, xi = 2.0 * x / L - 1.0;
    for (int k = 0; k < n; ++k) {
      const double z = (k + 0.5) * T / n, q = (T - z) / T;
      const double yx = 0.5 * B * (-2.0 * xi * 2.0 / L) * (1.0 - q * q);
      const double yz = 0.5 * B * (1.0 - xi * xi) * (2.0 * q / T);
      a += std::sqrt(1.0 + yx * yx + yz * yz);
    }
  }
  return 2.0 * a * dx * (T / n);
}
double wigleyArea(double L, double B, double T) { return wigleyArea(L, B, T, 0.0, L); }

TEST(Hull, WigleyAreaMatchesTheAnalyticSurface) {
  Scene s = sceneWith(0.5);
  auto g = wigleySpec();
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  for (const auto& w : rep.warnings) std::cout << "[ warning ] " << w << "\n";
  const double exact = wigleyArea(100.0, 10.0, 6.25);
  const auto shell = named(m, "hull.shell");
  ASSERT_FALSE(shell.empty());
  const double cells = componentArea(m, shell), shares = totalArea(m);
  std::cout << "[ wigley ] " << m.numParticles() << " particles, cell area " << cells
            << " m², particle shares " << shares << " m², analytic " << exact << " m² ("
            << 100.0 * (cells / exact - 1.0) << " %), " << rep.seconds << " s\n";
  EXPECT_NEAR(cells, exact, 0.005 * exact);
  EXPECT_NEAR(shares, exact, 0.005 * exact);
  // One connected piece; the only free edges are on the deck edge z = depth.
  EXPECT_EQ(pieces(m, shell), 1);
  EXPECT_EQ(rep.connectedPieces, 1);
  const auto free = freeEdges(m, shell);
  EXPECT_GT(free.size(), 0u);
  std::size_t off = 0;
  for (const auto& [i, j] : free)
    off += std::abs(m.z[i] - 6.25) > 1e-6 || std::abs(m.z[j] - 6.25) > 1e-6;
  EXPECT_EQ(off, 0u) << off << " of " << free.size() << " free edges are not on the deck edge";
}

/// Particles of component a that also belong to component b.
std::size_t shared(const ParticleModel& m, const std::vector<int>& a, const std::vector<int>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    n += memberK(m, i, a) >= 0 && memberK(m, i, b) >= 0;
  return n;
}
std::size_t shared(const ParticleModel& m, int a, const std::vector<int>& b) {
  return shared(m, std::vector<int>{a}, b);
}
std::size_t shared(const ParticleModel& m, int a, int b) {
  return shared(m, std::vector<int>{a}, std::vector<int>{b});
}

TEST(Hull, WigleyDecksBulkheadsGirdersShareJunctionParticles) {
  Scene s = sceneWith(0.5);
  auto g = wigleySpec(8.0);
  g.params.vectors["deck_heights"] = {4.0, 8.0};
  g.params.vectors["bulkhead_positions"] = {30.0, 50.0, 70.0};
  g.params.vectors["girder_positions"] = {0.0, 1.5};
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& w : rep.warnings) std::cout << "[ warning ] " << w << "\n";
  std::cout << "[ wigley ] " << m.numParticles() << " particles, " << m.components.size()
            << " components, " << rep.seconds << " s\n";
  EXPECT_EQ(rep.connectedPieces, 1);
  const auto shell = named(m, "hull.shell");
  const int deck1 = m.componentIndex("hull.deck_1"), deck2 = m.componentIndex("hull.deck_2");
  const int bulk = m.componentIndex("hull.bulkhead_2"), centre = m.componentIndex("hull.girder_1");
  const int side = m.componentIndex("hull.girder_2");
  ASSERT_FALSE(shell.empty());
  ASSERT_GE(deck1, 0);
  ASSERT_GE(deck2, 0);
  ASSERT_GE(bulk, 0);
  ASSERT_GE(centre, 0);
  ASSERT_GE(side, 0);
  EXPECT_EQ(pieces(m, shell), 1);
  // Every free edge of the main deck lies on the shell: its particles are shell particles.
  for (const auto& [i, j] : freeEdges(m, deck2)) {
    EXPECT_GE(memberK(m, i, shell), 0) << "deck particle " << i << " not on the shell";
    EXPECT_GE(memberK(m, j, shell), 0);
  }
  // The shell's only free edges are on the deck edge, and the main deck joins them there.
  std::size_t offDeck = 0;
  const auto freeShell = freeEdges(m, shell);
  for (const auto& [i, j] : freeShell)
    offDeck += std::abs(m.z[i] - 8.0) > 1e-6 || std::abs(m.z[j] - 8.0) > 1e-6 ||
               m.membership(i, deck2) < 0 || m.membership(j, deck2) < 0;
  EXPECT_GT(freeShell.size(), 0u);
  EXPECT_EQ(offDeck, 0u);
  // Junction lines: deck–shell, bulkhead–shell, bulkhead–deck, girder–shell, girder–deck.
  EXPECT_GT(shared(m, deck1, shell), 100u);
  EXPECT_GT(shared(m, bulk, shell), 20u);
  EXPECT_GT(shared(m, bulk, deck1), 10u);
  EXPECT_GT(shared(m, centre, shell), 100u);
  EXPECT_GT(shared(m, side, deck1), 100u);
  EXPECT_GT(shared(m, side, bulk), 4u);
  // Main deck area: 2 ∫ B/2 (1 − (2ξ/L)²) dx = 2/3 L B.
  EXPECT_NEAR(componentArea(m, deck2), 2.0 / 3.0 * 100.0 * 10.0, 0.005 * 2.0 / 3.0 * 1000.0);
  // Outward fibers on the side shell.
  int out = 0, n = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const int k = memberK(m, i, shell);
    if (k < 0 || std::abs(m.y[i]) < 1.0 || m.z[i] < 1.0) continue;
    ++n;
    out += m.fiber[3 * k + 1] * m.y[i] > 0.0;
  }
  EXPECT_EQ(out, n);
}

/// Lowest z-extent of a component's cells [m].
double lowestCell(const ParticleModel& m, int comp) {
  double lowest = 1e9;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    if (m.cellComponent[c] != comp) continue;
    double zlo = 1e9, zhi = -1e9;
    for (int q = m.cellOffset[c]; q < m.cellOffset[c + 1]; ++q)
      zlo = std::min(zlo, m.z[m.cellNodes[q]]), zhi = std::max(zhi, m.z[m.cellNodes[q]]);
    lowest = std::min(lowest, zhi - zlo);
  }
  return lowest;
}

// A side girder far out (y = 3 m; 0.7 m tall amidships) under a low deck (z = 3 m): towards the
// ends the Wigley bilge rises into the deck and the girder shrinks to nothing. It is built only
// where it is at least half a spacing tall and half a spacing inboard of the shell, so no
// sliver cells are left (they set the warship's stable step: docs/ship-models.md).
TEST(Hull, SideGirderEndsBeforeItBecomesASliver) {
  Scene s = sceneWith(0.5);
  auto g = wigleySpec(8.0);
  g.params.vectors["deck_heights"] = {3.0, 8.0};
  g.params.vectors["girder_positions"] = {3.0};
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  const int side = m.componentIndex("hull.girder");
  ASSERT_GE(side, 0);
  const double lowest = lowestCell(m, side);
  std::cout << "[ wigley ] lowest side-girder cell " << lowest << " m (spacing 0.5 m)\n";
  // Measured: 0.093 m with the rule, 0.021 m without it.
  EXPECT_GT(lowest, 0.1 * 0.5);
  EXPECT_EQ(rep.connectedPieces, 1);
}

TEST(Hull, WigleyFramesAndLongitudinalsShareJunctionParticles) {
  Scene s = sceneWith(0.5);
  auto g = wigleySpec(8.0);
  g.params.vectors["deck_heights"] = {4.0, 8.0};
  g.params.vectors["bulkhead_positions"] = {30.0, 50.0, 70.0};
  g.params.vectors["girder_positions"] = {0.0, 1.5};
  g.params.numbers["frame_spacing"] = 10.0;
  g.params.numbers["frame_web_height"] = 0.6;
  g.params.vectors["longitudinal_positions"] = {0.8};
  g.params.vectors["stringer_heights"] = {6.0};
  g.params.numbers["web_height"] = 0.3;
  g.thicknessOf["frame"] = 0.009;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  std::cout << "[ wigley stiffened ] " << m.numParticles() << " particles, " << m.components.size()
            << " components, " << rep.warnings.size() << " warnings, " << rep.seconds << " s\n";
  EXPECT_EQ(rep.connectedPieces, 1);
  const auto shell = named(m, "hull.shell");
  const int deck1 = m.componentIndex("hull.deck_1"), deck2 = m.componentIndex("hull.deck_2");
  const int bulk = m.componentIndex("hull.bulkhead_2"), centre = m.componentIndex("hull.girder_1");
  const int side = m.componentIndex("hull.girder_2");
  const int lon = m.componentIndex("hull.longitudinal"), str = m.componentIndex("hull.stringer");
  ASSERT_FALSE(shell.empty());
  for (int c : {deck1, deck2, bulk, centre, side, lon, str}) ASSERT_GE(c, 0);
  // Frames at x = 10, 20, 40, 60, 80, 90 (30, 50, 70 are bulkheads); each its own component.
  const auto frames = named(m, "hull.frame_*");
  ASSERT_GE(frames.size(), 4u);
  int frame40 = -1;
  for (int f : frames) {
    EXPECT_EQ(m.components[f].kind, "web");
    EXPECT_DOUBLE_EQ(m.components[f].thickness, 0.009);
    EXPECT_EQ(pieces(m, f), 1) << m.components[f].name;
    double xlo = 1e9, xhi = -1e9;
    for (std::size_t i = 0; i < m.numParticles(); ++i)
      if (m.membership(i, f) >= 0) xlo = std::min(xlo, m.x[i]), xhi = std::max(xhi, m.x[i]);
    EXPECT_LT(xhi - xlo, 1e-9) << m.components[f].name << " is not in one plane x = const";
    if (std::abs(xlo - 40.0) < 1e-6) frame40 = f;
    // Fibers along ±x, one sense per frame (+x).
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      const int k = m.membership(i, f);
      if (k < 0) continue;
      EXPECT_GT(m.fiber[3 * k], 0.99) << m.components[f].name;
    }
  }
  ASSERT_GE(frame40, 0) << "no frame at x = 40 m";
  // The ring at x = 40 shares its particles with every member it meets.
  EXPECT_GT(shared(m, frame40, shell), 30u);  // the section, both sides
  EXPECT_GE(shared(m, frame40, deck1), 4u);   // two radial lines on the lower deck
  EXPECT_GE(shared(m, frame40, deck2), 4u);   // and on the main deck
  EXPECT_GE(shared(m, frame40, centre), 2u);  // keel radial line on the centre girder
  EXPECT_GE(shared(m, frame40, side), 4u);
  EXPECT_GE(shared(m, frame40, lon), 4u);  // foot and top of the longitudinal, both sides
  EXPECT_GE(shared(m, frame40, str), 4u);
  // Longitudinal stiffeners run along the shell and through the bulkheads (embedded edges).
  EXPECT_GT(shared(m, lon, shell), 100u);
  EXPECT_GT(shared(m, str, shell), 200u);
  EXPECT_GE(shared(m, lon, bulk), 4u);
  EXPECT_GE(shared(m, str, bulk), 4u);
  // Web heights: longitudinal tops 0.3 m above the shell, stringers 0.3 m inboard.
  double strIn = 1e9;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    if (m.membership(i, lon) >= 0) {
      EXPECT_NEAR(std::abs(m.y[i]), 0.8, 1e-9);
    }
    if (m.membership(i, str) >= 0) {
      EXPECT_NEAR(m.z[i], 6.0, 1e-9);
      if (memberK(m, i, shell) < 0) strIn = std::min(strIn, std::abs(m.y[i]));
    }
  }
  EXPECT_LT(strIn, 5.0 - 0.25);
  // The shell's only free edges are still on the deck edge.
  std::size_t offDeck = 0;
  for (const auto& [i, j] : freeEdges(m, shell))
    offDeck += std::abs(m.z[i] - 8.0) > 1e-6 || std::abs(m.z[j] - 8.0) > 1e-6;
  EXPECT_EQ(offDeck, 0u);
  // 0.6 m frames and 0.3 m webs at 0.5 m spacing: fewer than 5 particles across, warned.
  int thin = 0;
  for (const auto& w : rep.warnings) thin += w.find("particles across") != std::string::npos;
  EXPECT_EQ(thin, static_cast<int>(frames.size()) + 2);
  // Frames near the ends where a 0.6 m web does not fit are reported, not built.
  bool framesNoted = false;
  for (const auto& h : rep.healed)
    framesNoted = framesNoted || h.find("frames") != std::string::npos;
  EXPECT_TRUE(framesNoted);
}

// The half hull (mirror: none) shifted by origin: the stiffeners move with it, and the
// longitudinal's end edges embedded in the bulkhead still join it.
TEST(Hull, StiffenedHalfHullWithOriginKeepsItsJunctions) {
  Scene s = sceneWith(1.0);
  auto g = hullSpec("wigley");
  g.params.strings["mirror"] = "none";
  g.params.vectors["origin"] = {10.0, 0.0, -2.0};
  g.params.numbers["depth"] = 8.0;
  g.params.vectors["deck_heights"] = {4.0, 8.0};
  g.params.vectors["bulkhead_positions"] = {50.0};
  g.params.vectors["frame_positions"] = {40.0, 60.0};
  g.params.numbers["frame_web_height"] = 1.2;
  g.params.vectors["longitudinal_positions"] = {1.5};
  g.params.vectors["stringer_heights"] = {6.0};
  g.params.numbers["web_height"] = 0.5;
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  EXPECT_EQ(rep.connectedPieces, 1);
  const auto shell = named(m, "hull.shell");
  const int bulk = m.componentIndex("hull.bulkhead");
  ASSERT_FALSE(shell.empty());
  const int lon = m.componentIndex("hull.longitudinal"), str = m.componentIndex("hull.stringer");
  const auto frames = named(m, "hull.frame_*");
  ASSERT_EQ(frames.size(), 2u);
  for (int c : {bulk, lon, str}) ASSERT_GE(c, 0);
  EXPECT_GE(shared(m, lon, bulk), 2u);
  EXPECT_GE(shared(m, str, bulk), 2u);
  for (int f : frames) {
    EXPECT_GT(shared(m, f, shell), 10u);
    EXPECT_GE(shared(m, f, lon), 2u);
    EXPECT_GE(shared(m, f, str), 2u);
  }
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    EXPECT_GE(m.y[i], -1e-9);  // one side only
    EXPECT_GE(m.z[i], -2.0 - 1e-9);
    if (m.membership(i, frames[0]) < 0) continue;
    EXPECT_NEAR(m.x[i], 50.0, 1e-9);  // 40 + origin
  }
}

TEST(Hull, StiffenerKeysAreCheckedClearly) {
  auto expectError = [](GeometrySpec g, const std::string& key) {
    Scene s = sceneWith(0.5);
    s.geometry.push_back(std::move(g));
    try {
      buildModel(s);
      ADD_FAILURE() << "accepted " << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  auto base = [] {
    auto g = hullSpec("wigley");
    g.params.vectors["deck_heights"] = {6.25};
    return g;
  };
  auto g = base();
  g.params.numbers["frame_spacing"] = 10.0;  // no frame_web_height
  expectError(g, "frame_web_height");
  g = base();
  g.params.vectors["stringer_heights"] = {3.0};  // no web_height
  expectError(g, "web_height");
  g = base();
  g.params.numbers["stiffener_spacing"] = 0.6;
  expectError(g, "stiffener_spacing");
  g = base();
  g.params.numbers["web_height"] = 0.3;
  g.params.numbers["flange_width"] = 0.1;
  expectError(g, "flange_width");
  g = base();
  g.params.numbers["web_height"] = 0.3;
  g.params.vectors["longitudinal_positions"] = {0.1};  // on the centre plane
  expectError(g, "longitudinal_positions");
}

// A block of the hull (x_range, the midship-block economy of docs/ship-models.md): only the
// stations between the cuts are built; the bulkheads and frames inside keep their places (and
// the bulkheads their names in bulkhead_positions); a bulkhead standing at a cut closes it, the
// other cut stays open; the cut sets hold the edge particles of every member but the closing
// bulkhead's plating.
TEST(Hull, BlockBetweenTwoCutsKeepsOnlyItsMembers) {
  Scene s = sceneWith(0.5);
  auto g = wigleySpec();
  g.params.vectors["deck_heights"] = {3.0, 6.25};
  g.params.vectors["bulkhead_positions"] = {20.0, 30.0, 50.0, 70.0};
  g.params.vectors["girder_positions"] = {0.0, 1.5};
  g.params.vectors["frame_positions"] = {25.0, 40.0, 60.0};
  g.params.numbers["frame_web_height"] = 0.5;
  g.params.vectors["x_range"] = {30.0, 62.0};
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  EXPECT_EQ(rep.connectedPieces, 1);
  double xmin = 1e9, xmax = -1e9;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    xmin = std::min(xmin, m.x[i]), xmax = std::max(xmax, m.x[i]);
  EXPECT_NEAR(xmin, 30.0, 1e-9);
  EXPECT_NEAR(xmax, 62.0, 1e-9);
  EXPECT_LT(m.componentIndex("hull.bulkhead_1"), 0);  // x = 20 m: outside
  const int closing = m.componentIndex("hull.bulkhead_2");
  ASSERT_GE(closing, 0);
  EXPECT_GE(m.componentIndex("hull.bulkhead_3"), 0);
  EXPECT_LT(m.componentIndex("hull.bulkhead_4"), 0);     // x = 70 m: outside
  EXPECT_LT(m.componentIndex("hull.shell.transom"), 0);  // the aft cut is not the transom
  EXPECT_GE(m.componentIndex("hull.frame_1"), 0);        // x = 40 and 60 m
  EXPECT_GE(m.componentIndex("hull.frame_2"), 0);
  EXPECT_LT(m.componentIndex("hull.frame_3"), 0);
  for (const auto& c : m.components)
    if (c.name.find("frame") != std::string::npos) {
      double fx = 0.0;
      int n = 0;
      const int ci = m.componentIndex(c.name);
      for (std::size_t i = 0; i < m.numParticles(); ++i)
        if (m.membership(i, ci) >= 0) fx += m.x[i], ++n;
      ASSERT_GT(n, 0);
      EXPECT_TRUE(std::abs(fx / n - 40.0) < 1e-6 || std::abs(fx / n - 60.0) < 1e-6) << fx / n;
    }
  // The shell is the Wigley surface between the cuts.
  const auto shell = named(m, "hull.shell");
  const double exact = wigleyArea(100.0, 10.0, 6.25, 30.0, 62.0);
  const double cells = componentArea(m, shell);
  std::cout << "[ block ] " << m.numParticles() << " particles, shell " << cells << " m², analytic "
            << exact << " m² (" << 100.0 * (cells / exact - 1.0) << " %)\n";
  EXPECT_NEAR(cells, exact, 0.005 * exact);
  // Closed aft: every shell particle in the cut is on the bulkhead's edge. Open forward: the
  // shell's free edges off the deck edge all lie in the cut.
  const auto& aft = m.particleSets.at("hull.aft_cut");
  const auto& fwd = m.particleSets.at("hull.fwd_cut");
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    if (memberK(m, i, shell) >= 0 && std::abs(m.x[i] - 30.0) < 1e-9) {
      EXPECT_GE(m.membership(i, closing), 0) << "shell particle " << i << " in the aft cut";
    }
  std::size_t freeOff = 0, freeInCut = 0;
  const std::set<int> fwdSet(fwd.begin(), fwd.end());
  for (const auto& [i, j] : freeEdges(m, shell)) {
    if (std::abs(m.z[i] - 6.25) < 1e-6 && std::abs(m.z[j] - 6.25) < 1e-6) continue;
    if (fwdSet.count(i) && fwdSet.count(j))
      ++freeInCut;
    else if (std::abs(m.x[i] - 30.0) > 1e-9 || std::abs(m.x[j] - 30.0) > 1e-9)
      ++freeOff;
  }
  EXPECT_GT(freeInCut, 20u);
  EXPECT_EQ(freeOff, 0u);
  // The cut sets: in their planes; the closing bulkhead's plating is left out of the aft one
  // (its edge, shared with the shell, decks and girders, is in).
  ASSERT_FALSE(aft.empty());
  ASSERT_FALSE(fwd.empty());
  std::size_t edge = 0;
  for (int i : aft) {
    EXPECT_NEAR(m.x[i], 30.0, 1e-9);
    bool other = false;
    for (std::size_t c = 0; c < m.components.size(); ++c)
      other = other || (static_cast<int>(c) != closing && m.membership(i, c) >= 0);
    EXPECT_TRUE(other) << "aft_cut particle " << i << " is only on the closing bulkhead";
    edge += m.membership(i, closing) >= 0;
  }
  EXPECT_EQ(edge, aft.size());  // the cut is closed: all its member edges are on the bulkhead
  for (int i : fwd) EXPECT_NEAR(m.x[i], 62.0, 1e-9);
  std::size_t closingParticles = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    closingParticles += m.membership(i, closing) >= 0;
  EXPECT_LT(aft.size(), closingParticles / 2);
}

TEST(Hull, BlockKeysAreCheckedClearly) {
  auto expectError = [](const std::vector<double>& range, const std::string& what) {
    Scene s = sceneWith(0.5);
    auto g = wigleySpec();
    g.params.vectors["deck_heights"] = {6.25};
    g.params.vectors["x_range"] = range;
    s.geometry.push_back(g);
    try {
      buildModel(s);
      ADD_FAILURE() << "accepted x_range " << range.front() << " … " << range.back();
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("x_range"), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  expectError({62.0, 30.0}, "x_aft < x_fwd");
  expectError({30.0, 30.5}, "less than two spacings");
  expectError({120.0, 150.0}, "misses the hull");
}

/// Writes the Wigley form (L 100, B 10, T 6.25 m, wall-sided up to 8 m) as an offsets table:
/// 21 stations × 12 waterlines (z = 0, 0.625, …, 6.25 and 8), in the documented CSV format.
std::string writeWigleyOffsets(const std::string& name, bool withGap = false) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream f(path);
  f << "# Wigley hull, half-breadths [m]\nx \\ z";
  std::vector<double> zs;
  for (int k = 0; k <= 10; ++k) zs.push_back(0.625 * k);
  zs.push_back(8.0);
  for (double z : zs) f << ", " << z;
  f << "\n";
  for (int i = 0; i <= 20; ++i) {
    const double x = 5.0 * i, xi = 2.0 * x / 100.0 - 1.0;
    f << x;
    for (std::size_t k = 0; k < zs.size(); ++k) {
      const double q = (6.25 - std::min(zs[k], 6.25)) / 6.25;
      f << ", ";
      if (withGap && i == 7 && k == 4) continue;  // an empty cell inside the station
      f << 5.0 * (1.0 - xi * xi) * (1.0 - q * q);
    }
    f << "\n";
  }
  return path.string();
}

TEST(Hull, OffsetsTableRebuildsTheWigleyHull) {
  Scene s = sceneWith(0.5);
  auto g = hullSpec("");
  g.params.strings["offsets"] = writeWigleyOffsets("wigley_offsets.csv");
  g.params.numbers["depth"] = 8.0;
  g.params.vectors["deck_heights"] = {4.0, 8.0};
  g.params.vectors["bulkhead_positions"] = {50.0};
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  const auto shell = named(m, "hull.shell");
  ASSERT_FALSE(shell.empty());
  // Analytic: the Wigley surface below T plus the wall-sided strip T … 8 m,
  // 2 (8 − T) ∫ √(1 + y_x²) dx at z ≥ T.
  double wall = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) * 100.0 / n, xi = 2.0 * x / 100.0 - 1.0;
    const double yx = 5.0 * (-2.0 * xi * 2.0 / 100.0);
    wall += std::sqrt(1.0 + yx * yx) * 100.0 / n;
  }
  const double exact = wigleyArea(100.0, 10.0, 6.25) + 2.0 * (8.0 - 6.25) * wall;
  const double area = componentArea(m, shell);
  std::cout << "[ offsets ] " << m.numParticles() << " particles, shell " << area
            << " m², analytic " << exact << " m² (" << 100.0 * (area / exact - 1.0) << " %)\n";
  EXPECT_NEAR(area, exact, 0.005 * exact);
  EXPECT_EQ(rep.connectedPieces, 1);
  EXPECT_EQ(pieces(m, shell), 1);
  // Main deck: 2/3 L B; members share the shell's particles.
  EXPECT_NEAR(componentArea(m, m.componentIndex("hull.deck_2")), 2.0 / 3.0 * 1000.0,
              0.005 * 2.0 / 3.0 * 1000.0);
  EXPECT_GT(shared(m, m.componentIndex("hull.bulkhead"), shell), 20u);
  bool noted = false;
  for (const auto& h : rep.healed) noted = noted || h.find("offsets table") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(Hull, OffsetsTableErrorsNameTheLine) {
  Scene s = sceneWith(0.5);
  auto g = hullSpec("");
  g.params.strings["offsets"] = writeWigleyOffsets("wigley_gap.csv", true);
  g.params.numbers["depth"] = 8.0;
  s.geometry.push_back(g);
  try {
    buildModel(s);
    FAIL() << "a table with a gap was accepted";
  } catch (const Error& e) {
    // Header on line 2, station i = 7 on line 10.
    EXPECT_NE(std::string(e.what()).find("wigley_gap.csv:10"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gap"), std::string::npos) << e.what();
  }
  g.params.strings["offsets"] = writeWigleyOffsets("wigley_ok.csv");
  g.params.numbers["depth"] = 9.0;  // above the highest waterline
  s.geometry = {g};
  try {
    buildModel(s);
    FAIL() << "a deck above the table was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("highest waterline"), std::string::npos) << e.what();
  }
}

std::string dtmbFile() {
  return std::string(SHIPRK_SOURCE_DIR) + "/ship-models/geometry/dtmb5415/ship_5415.igs";
}

TEST(Hull, Dtmb5415RebuiltAtFullScale) {
  Scene s = sceneWith(1.0);
  auto g = hullSpec("dtmb5415");
  g.params.strings["file"] = dtmbFile();
  s.geometry.push_back(g);
  MeshReport rep;
  ParticleModel m = buildModel(s, &rep);
  for (const auto& h : rep.healed) std::cout << "[ healed ] " << h << "\n";
  for (const auto& w : rep.warnings) std::cout << "[ warning ] " << w << "\n";
  const auto shell = named(m, "hull.shell");
  ASSERT_FALSE(shell.empty());
  // Length and breadth at the design waterline T = 6.15 m (LPP 142 m, B_WL 19.06 m).
  double xlo = 1e9, xhi = -1e9, ylo = 1e9, yhi = -1e9;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    if (std::abs(m.z[i] - 6.15) > 0.5) continue;
    xlo = std::min(xlo, m.x[i]), xhi = std::max(xhi, m.x[i]);
    ylo = std::min(ylo, m.y[i]), yhi = std::max(yhi, m.y[i]);
  }
  std::cout << "[ dtmb5415 ] " << m.numParticles() << " particles, " << componentArea(m, shell)
            << " m² shell, waterline length " << xhi - xlo << " m (x " << xlo << " … " << xhi
            << "), breadth " << yhi - ylo << " m, " << rep.seconds << " s\n";
  EXPECT_NEAR(xhi - xlo, 142.0, 0.01 * 142.0);
  EXPECT_NEAR(yhi - ylo, 19.06, 0.03 * 19.06);
  EXPECT_EQ(pieces(m, shell), 1);
  EXPECT_EQ(rep.connectedPieces, 1);
  std::size_t off = 0;
  const auto free = freeEdges(m, shell);
  for (const auto& [i, j] : free) {
    const bool bad = std::abs(m.z[i] - 10.0) > 1e-6 || std::abs(m.z[j] - 10.0) > 1e-6;
    off += bad;
    if (bad && off < 40)
      std::cout << "  free edge at " << m.x[i] << " " << m.y[i] << " " << m.z[i] << "\n";
  }
  EXPECT_EQ(off, 0u) << off << " of " << free.size()
                     << " free shell edges are not on the deck edge";
  EXPECT_FALSE(rep.healed.empty());
}

std::string model(const std::string& rel) {
  return std::string(SHIPRK_SOURCE_DIR) + "/ship-models/" + rel;
}

TEST(ShipScenes, AllParse) {
  for (const char* f :
       {"warship/warship.yaml", "warship/warship-reduced.yaml", "warship/warship-fsi.yaml",
        "warship/warship-refined.yaml", "warship/warship-no-frames.yaml",
        "warship/warship-block.yaml", "cabin/cabin.yaml", "cabin/cabin-20mm.yaml",
        "cabin/cabin-15mm.yaml", "cabin/cabin-10mm.yaml", "cabin/cabin-8mm.yaml"}) {
    Scene s;
    ASSERT_NO_THROW(s = parseScene(model(f))) << f;
    ASSERT_EQ(s.geometry.size(), 1u) << f;
    for (const auto& w : s.warnings) std::cout << "[ warning ] " << f << ": " << w << "\n";
  }
}

TEST(ShipScenes, ReducedWarshipMeshesFastWithOutwardHullFibers) {
  const Scene s = parseScene(model("warship/warship-reduced.yaml"));
  MeshReport rep;
  const auto t0 = std::chrono::steady_clock::now();
  ParticleModel m = buildModel(s, &rep);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& w : rep.warnings) std::cout << "[ warning ] " << w << "\n";
  std::cout << "[ reduced warship ] " << m.numParticles() << " particles, " << m.numCells()
            << " cells, " << m.components.size() << " components, " << wall << " s\n";
  EXPECT_GT(m.numParticles(), 2000u);
  EXPECT_LT(m.numParticles(), 12000u);  // 7 839 measured
  EXPECT_LT(wall, 30.0);  // "a few seconds" on an idle machine; generous for a loaded one
  EXPECT_EQ(rep.connectedPieces, 1);
  const auto shell = named(m, "ship.shell");
  ASSERT_FALSE(shell.empty());
  // Side shell: fiber · (direction from the centre plane) > 0 everywhere.
  const int starboard = m.componentIndex("ship.shell.starboard"),
            port = m.componentIndex("ship.shell.port"),
            transomComp = m.componentIndex("ship.shell.transom");
  ASSERT_GE(starboard, 0);
  ASSERT_GE(port, 0);
  ASSERT_GE(transomComp, 0);
  int out = 0, n = 0, transom = 0, aft = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    for (int c : {starboard, port}) {
      const int k = m.membership(i, c);
      if (k < 0 || std::abs(m.y[i]) < 3.0 || m.z[i] < 2.0) continue;
      ++n;
      out += m.fiber[3 * k + 1] * m.y[i] > 0.0;
    }
    // The flat transom is its own component: outward is aft.
    if (const int k = m.membership(i, transomComp); k >= 0) {
      ++transom;
      aft += m.fiber[3 * k] < -0.999;
    }
  }
  EXPECT_GT(n, 100);
  EXPECT_EQ(out, n);
  EXPECT_GT(transom, 0);
  EXPECT_EQ(aft, transom);
  // No cell of a side faces inboard (against its side's y direction); bottom cells face down.
  // At the bow, where the two sides come within 0.1 m of each other, cells facing inboard were
  // the defect that made the stiffness indefinite (docs/ship-models.md).
  double worst = 1.0, worstX = 0.0;
  int bowCells = 0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    const int comp = m.cellComponent[c];
    if (comp != starboard && comp != port) continue;
    Vec3 centroid, normal;
    double area;
    m.cellGeometry(c, centroid, area, normal);
    const double outboard = (comp == starboard ? 1.0 : -1.0) * normal[1];
    if (outboard < worst) worst = outboard, worstX = centroid[0];
    bowCells += centroid[0] > 135.0;
  }
  std::cout << "[ reduced warship ] worst outboard normal component of a side cell " << worst
            << " at x = " << worstX << " m; " << bowCells << " cells forward of x = 135 m\n";
  EXPECT_GT(bowCells, 10);
  EXPECT_GT(worst, -0.05);
  // Bottom amidships: fibers point down (out of the hull, towards the charge).
  int down = 0, bottom = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const int k = memberK(m, i, shell);
    if (k < 0 || m.z[i] > 0.05 || std::abs(m.x[i] - 71.0) > 20.0) continue;
    ++bottom;
    down += m.fiber[3 * k + 2] < -0.9;
  }
  EXPECT_GT(bottom, 10);
  EXPECT_EQ(down, bottom);
  // The members join the shell.
  EXPECT_GT(shared(m, m.componentIndex("ship.bulkhead_2"), shell), 10u);
  EXPECT_GT(shared(m, m.componentIndex("ship.deck_1"), shell), 50u);
  EXPECT_GT(shared(m, m.componentIndex("ship.girder"), shell), 50u);
  // The web frames, each its own component, joined to the shell. (The 0.4 m longitudinals and
  // stringers are left out of this 1.5 m model: see the scene.)
  const auto frames = named(m, "ship.frame*");
  EXPECT_GE(frames.size(), 2u);
  for (int f : frames) EXPECT_GT(shared(m, f, shell), 10u) << m.components[f].name;
}

/// Plating of the cabin as documented in docs/ship-models.md: shell, two longitudinal
/// bulkheads (3 × 1.4 × 1.5), deck and bottom (2 × 1.4 × 0.43), end bulkheads (2 × 0.43 × 1.5),
/// six flat bars (6 × 1.4 × 0.06).
constexpr double kCabinArea = 3 * 1.4 * 1.5 + 2 * 1.4 * 0.43 + 2 * 0.43 * 1.5 + 6 * 1.4 * 0.06;

TEST(ShipScenes, CabinAreaCountsAndStiffenerWarning) {
  const Scene s20 = parseScene(model("cabin/cabin.yaml"));
  MeshReport rep;
  ParticleModel m = buildModel(s20, &rep);
  const double area = totalArea(m);
  std::cout << "[ cabin ] 20 mm: " << m.numParticles() << " particles (seed 23 274), plating "
            << area << " m² (documented " << kCabinArea << " m²), " << m.components.size()
            << " components\n";
  EXPECT_NEAR(area, kCabinArea, 0.05 * kCabinArea);
  EXPECT_NEAR(area, kCabinArea, 1e-9 * kCabinArea);  // flat plates: exact
  EXPECT_EQ(rep.connectedPieces, 1);
  // Seed: 23 274 particles at 20 mm; the chosen cabin must be of that size (within 10 %).
  EXPECT_NEAR(double(m.numParticles()), 23274.0, 0.10 * 23274.0);
  // 60 mm webs at 20 mm: 4 particles across, under the 5 the notes ask for: one warning per web.
  int webWarnings = 0;
  for (const auto& w : rep.warnings) webWarnings += w.find("cabin.web_") != std::string::npos;
  EXPECT_EQ(webWarnings, 6);
  // At 15 mm the webs have 5 particles across: no warning.
  const Scene s15 = parseScene(model("cabin/cabin-15mm.yaml"));
  MeshReport rep15;
  ParticleModel m15 = buildModel(s15, &rep15);
  int web15 = 0;
  for (const auto& w : rep15.warnings) web15 += w.find("cabin.web_") != std::string::npos;
  EXPECT_EQ(web15, 0);
  std::cout << "[ cabin ] 15 mm: " << m15.numParticles() << " particles\n";
  // The gauge point (0.7, 0, 0.75) is a shell particle; the clamped bulkhead is y = -0.43.
  const int shell = m.componentIndex("cabin.shell");
  double best = 1e9;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    if (m.membership(i, shell) >= 0)
      best = std::min(best, std::hypot(m.x[i] - 0.7, m.y[i], m.z[i] - 0.75));
  EXPECT_LT(best, 1e-9);
  // Materials per seed Table 1 assignment.
  auto materialOf = [&](const std::string& c) {
    return m.materials[m.components[m.componentIndex(c)].material].name;
  };
  EXPECT_EQ(materialOf("cabin.defensive_bulkhead"), "low_alloy_steel");
  EXPECT_EQ(materialOf("cabin.deck"), "low_alloy_steel");
  EXPECT_EQ(materialOf("cabin.shell"), "normal_steel");
  EXPECT_EQ(materialOf("cabin.watertight_bulkhead"), "normal_steel");
}

TEST(ShipScenes, FullWarshipIsInTheBenchmark) {
  // The full scene (≈ 124 000 particles) is meshed by bench/mesh_warship, not here; this only
  // checks that it parses and names the DTMB 5415 hull at full scale.
  const Scene s = parseScene(model("warship/warship.yaml"));
  ASSERT_EQ(s.geometry.size(), 1u);
  EXPECT_EQ(s.geometry[0].params.type, "hull");
  EXPECT_EQ(s.geometry[0].params.string("form", ""), "dtmb5415");
  EXPECT_DOUBLE_EQ(s.geometry[0].params.number("scale", 0.0), 24.83);
  EXPECT_DOUBLE_EQ(s.resolution.spacing, 0.4);
}

// The warship's variants (docs/ship-models.md: the water, scene economy) are warship.yaml with
// one change each: the same hull, loads and solver otherwise.
TEST(ShipScenes, WarshipVariantsDifferFromTheFullSceneInOneChoiceEach) {
  const Scene full = parseScene(model("warship/warship.yaml"));
  const Scene fsi = parseScene(model("warship/warship-fsi.yaml"));
  const Scene refined = parseScene(model("warship/warship-refined.yaml"));
  const Scene noFrames = parseScene(model("warship/warship-no-frames.yaml"));
  ASSERT_EQ(full.loads.size(), 1u);
  EXPECT_EQ(full.loads[0].params.number("fsi", -1), 0.0);
  ASSERT_EQ(fsi.loads.size(), 1u);
  EXPECT_EQ(fsi.loads[0].params.number("fsi", -1), 1.0);
  EXPECT_EQ(fsi.loads[0].params.number("cavitation", -1), 1.0);
  EXPECT_DOUBLE_EQ(fsi.resolution.spacing, 0.4);
  EXPECT_DOUBLE_EQ(refined.resolution.spacing, 0.8);
  ASSERT_EQ(refined.resolution.refine.size(), 1u);
  EXPECT_DOUBLE_EQ(refined.resolution.refine[0].spacing, 0.4);
  EXPECT_TRUE(full.geometry[0].params.vectors.count("frame_positions"));
  EXPECT_EQ(full.geometry[0].params.vectors.at("frame_positions").size(), 7u);
  const auto it = noFrames.geometry[0].params.vectors.find("frame_positions");
  EXPECT_TRUE(it == noFrames.geometry[0].params.vectors.end() || it->second.empty());
  // The block: the full hull cut to 56 … 87 m, clamped at both cuts. Block and refined scene
  // force the full ship's step (its rotational inertia scaling); the full scene leaves it.
  const Scene block = parseScene(model("warship/warship-block.yaml"));
  ASSERT_EQ(block.geometry.size(), 1u);
  EXPECT_EQ(block.geometry[0].params.vectors.at("x_range"), (std::vector<double>{56.0, 87.0}));
  EXPECT_FALSE(full.geometry[0].params.vectors.count("x_range"));
  ASSERT_EQ(block.boundaries.size(), 2u);
  EXPECT_EQ(block.boundaries[0].type, "clamped");
  EXPECT_EQ(block.boundaries[0].region.set, "ship.aft_cut");
  EXPECT_EQ(block.boundaries[1].region.set, "ship.fwd_cut");
  EXPECT_FALSE(full.solver.timeStep.has_value());
  ASSERT_TRUE(block.solver.timeStep.has_value());
  ASSERT_TRUE(refined.solver.timeStep.has_value());
  EXPECT_DOUBLE_EQ(*block.solver.timeStep, 1.33e-5);
  EXPECT_DOUBLE_EQ(*refined.solver.timeStep, 1.33e-5);
  for (const Scene* s : {&fsi, &refined, &noFrames, &block}) {
    ASSERT_EQ(s->geometry.size(), 1u);
    EXPECT_EQ(s->geometry[0].params.string("form", ""), "dtmb5415");
    EXPECT_EQ(s->loads[0].params.number("charge_mass", 0), 100.0);
  }
}

}  // namespace
}  // namespace shiprk
