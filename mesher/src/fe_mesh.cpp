// fe_mesh: an FE shell deck (LS-DYNA, Abaqus, Nastran, gmsh .msh) as a geometry source. The
// deck is already a mesh, so gmsh does not mesh it: its nodes become particles, its shell
// elements the integration cells, its parts components and its node and element sets particle
// sets; parts that share nodes share particles (the junctions).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <unordered_map>

#include "fe_deck.hpp"
#include "gmsh_session.hpp"
#include "mesh_assembly.hpp"
#include "shiprk/error.hpp"
#include "shiprk/estimate.hpp"
#include "vec_math.hpp"

namespace shiprk::mesher {

namespace fs = std::filesystem;

// --- line helpers ------------------------------------------------------------------------------

std::vector<DeckLine> readDeckLines(const std::string& path, const std::string& fromFile,
                                    int fromLine) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(fromFile.empty() ? path : fromFile, fromLine, "file",
                "cannot open the FE deck '" + path + "', expected a readable file");
  std::vector<DeckLine> lines;
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
    lines.push_back({s, ++n, path});
  }
  return lines;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool parseDeckNumber(const std::string& field, double& value) {
  std::string f = upper(trim(field));
  if (f.empty()) return false;
  for (char& c : f)
    if (c == 'D') c = 'E';
  // Nastran's exponent without E: 1.5-3, 7.+5 (a sign after the first digit or point).
  if (f.find('E') == std::string::npos) {
    for (std::size_t k = 1; k < f.size(); ++k)
      if ((f[k] == '-' || f[k] == '+') &&
          (std::isdigit(static_cast<unsigned char>(f[k - 1])) || f[k - 1] == '.')) {
        f.insert(k, "E");
        break;
      }
  }
  char* end = nullptr;
  value = std::strtod(f.c_str(), &end);
  return end && *end == '\0' && end != f.c_str() && std::isfinite(value);
}

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

std::vector<std::string> splitFixed(const std::string& s, int width, int count) {
  std::vector<std::string> out;
  for (int k = 0; k < count; ++k) {
    const std::size_t b = static_cast<std::size_t>(k * width);
    out.push_back(b < s.size() ? trim(s.substr(b, static_cast<std::size_t>(width))) : "");
  }
  return out;
}

void deckError(const DeckLine& l, const std::string& card, const std::string& what) {
  throw Error(l.file, l.line, card, what);
}

// --- formats and units ---------------------------------------------------------------------

std::string feFormatOf(const GeometrySpec& g, const std::string& path) {
  const std::string given = g.params.string("format", "");
  if (!given.empty()) return given;
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  if (e == ".k" || e == ".key" || e == ".dyn") return "dyna";
  if (e == ".inp") return "abaqus";
  if (e == ".bdf" || e == ".dat" || e == ".nas" || e == ".blk") return "nastran";
  if (e == ".msh") return "gmsh";
  throw Error(g.params.file, g.params.lineOf("file"), "format",
              "cannot tell the format of '" + path + "' from its extension '" + e +
                  "', expected format: dyna | abaqus | nastran | gmsh or an extension .k, .key, "
                  ".inp, .bdf, .dat, .nas, .msh");
}

FeDeck readFeDeck(const GeometrySpec& g, const std::string& path) {
  const std::string format = feFormatOf(g, path);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error(g.params.file, g.params.lineOf("file"), "file",
                "FE deck '" + path + "' does not exist or is not a file");
  if (format == "dyna") return readDynaDeck(path);
  if (format == "abaqus") return readAbaqusDeck(path);
  if (format == "nastran") return readNastranDeck(path);
  if (format == "gmsh") return readGmshDeck(path);
  throw Error(g.params.file, g.params.lineOf("format"), "format",
              "unknown FE deck format '" + format + "', expected dyna, abaqus, nastran or gmsh");
}

FeUnits feUnits(const GeometrySpec& g) {
  const std::string u = g.params.string("units", "");
  // Consistent systems (length, mass, time): stress = force / length², density = mass / length³.
  if (u == "m" || u == "m-kg-s") return {1.0, 1.0, 1.0};
  if (u == "mm" || u == "mm-t-s") return {1e-3, 1e6, 1e12};          // N, MPa, t/mm³
  if (u == "mm-kg-ms") return {1e-3, 1e9, 1e9};                      // kN, GPa, kg/mm³
  if (u == "mm-g-ms") return {1e-3, 1e6, 1e6};                       // N, MPa, g/mm³
  if (u == "mm-kg-s") return {1e-3, 1e3, 1e9};                       // mN, kPa, kg/mm³
  if (u == "in-lbf-s") return {0.0254, 6894.757293168, 1.068688e7};  // psi, lbf·s²/in⁴
  throw Error(g.params.file, g.params.lineOf("units"), "units",
              (u.empty() ? std::string("missing") : "unknown units '" + u + "'") +
                  ": an fe_mesh entry states the deck's unit system, expected m (m-kg-s), mm "
                  "(mm-t-s), mm-kg-ms, mm-g-ms, mm-kg-s or in-lbf-s");
}

// --- model -----------------------------------------------------------------------------------

bool isFeScene(const Scene& scene) {
  bool any = false, other = false;
  const GeometrySpec* first = nullptr;
  for (const auto& g : scene.geometry) {
    if (g.params.type == "fe_mesh") {
      any = true;
      if (!first) first = &g;
    } else {
      other = true;
    }
  }
  if (any && other)
    throw Error(first->params.file, first->params.line, "geometry",
                "an fe_mesh entry cannot be combined with generated or CAD geometry in one scene "
                "(its particles would not join the meshed ones), expected only fe_mesh entries");
  return any;
}

namespace {

std::string resolvedPath(const GeometrySpec& g, const std::string& sceneDir) {
  const std::string file = g.params.string("file", "");
  if (file.empty())
    throw Error(g.params.file, g.params.line, "file",
                "missing: an fe_mesh entry needs the deck's file name");
  fs::path p(file);
  if (p.is_relative() && !sceneDir.empty()) p = fs::path(sceneDir) / p;
  return p.string();
}

std::string sceneDirOf(const Scene& scene) {
  return scene.path.empty() ? std::string() : fs::path(scene.path).parent_path().string();
}

bool needsGmsh(const Scene& scene) {
  for (const auto& g : scene.geometry)
    if (feFormatOf(g, resolvedPath(g, sceneDirOf(scene))) == "gmsh") return true;
  return false;
}

Material toMaterial(const FeMaterial& d, const FeUnits& u) {
  Material m;
  m.name = d.name;
  m.youngsModulus = d.youngs * u.stress;
  m.poissonRatio = d.poisson;
  m.density = d.density * u.density;
  if (d.yield > 0.0) {
    m.yieldStress = d.yield * u.stress;
    // Linear hardening: the plastic modulus of a bilinear curve with tangent E_t is
    // E E_t / (E − E_t), split between isotropic and kinematic parts.
    const double et = d.tangent * u.stress, e = m.youngsModulus;
    const double ep = et > 0.0 && et < e ? e * et / (e - et) : 0.0;
    m.kinematicHardening = d.kinematic * ep;
    m.isotropicHardening = (1.0 - d.kinematic) * ep;
  }
  if (!(m.youngsModulus > 0.0) || !(m.density > 0.0) || !(m.poissonRatio >= 0.0) ||
      !(m.poissonRatio < 0.5))
    throw Error(d.file, d.line, "material",
                "deck material '" + d.name + "' has E = " + std::to_string(m.youngsModulus) +
                    " Pa, ν = " + std::to_string(m.poissonRatio) +
                    ", ρ = " + std::to_string(m.density) +
                    " kg/m³; expected E > 0, 0 ≤ ν < 0.5 and ρ > 0 (or give the part a "
                    "material in the scene)");
  return m;
}

struct Imported {
  FeDeck deck;
  FeUnits units;
  const GeometrySpec* spec = nullptr;
  std::unordered_map<long, int> nodeIndex;  ///< deck node id → index in deck.nodes
};

Imported load(const GeometrySpec& g, const std::string& sceneDir) {
  Imported im;
  im.spec = &g;
  im.units = feUnits(g);
  im.deck = readFeDeck(g, resolvedPath(g, sceneDir));
  for (std::size_t k = 0; k < im.deck.nodes.size(); ++k)
    if (!im.nodeIndex.emplace(im.deck.nodes[k].id, static_cast<int>(k)).second)
      throw Error(im.deck.file, 0, "node",
                  "node " + std::to_string(im.deck.nodes[k].id) +
                      " is defined twice, expected unique node ids");
  // Undefined nodes first: they are the deck's own error, whatever the scene gives.
  for (const FeShell& s : im.deck.shells)
    for (int q = 0; q < s.count; ++q) {
      const long id = s.nodes[static_cast<std::size_t>(q)];
      if (!im.nodeIndex.count(id))
        throw Error(s.file, s.line, s.card.empty() ? "element" : s.card,
                    "node " + std::to_string(id) + " of element " + std::to_string(s.id) +
                        " is not defined, expected a node defined in the deck");
    }
  if (im.deck.shells.empty())
    throw Error(
        g.params.file, g.params.lineOf("file"), "file",
        "FE deck '" + im.deck.file + "' has no 3- or 4-node shell elements, expected a shell mesh");
  return im;
}

}  // namespace

MeshEstimate estimateFeMesh(const Scene& scene) {
  std::unique_ptr<GmshSession> session;
  if (needsGmsh(scene)) session = std::make_unique<GmshSession>(false);
  MeshEstimate est;
  for (const auto& g : scene.geometry) {
    const Imported im = load(g, sceneDirOf(scene));
    std::set<long> used;
    for (const auto& s : im.deck.shells) used.insert(s.nodes.begin(), s.nodes.begin() + s.count);
    est.particles += static_cast<double>(used.size());
    for (const auto& s : im.deck.shells) {
      auto at = [&](int q) {
        auto it = im.nodeIndex.find(s.nodes[static_cast<std::size_t>(q)]);
        return it == im.nodeIndex.end() ? Vec3{0, 0, 0} : im.deck.nodes[it->second].x;
      };
      for (int q = 1; q + 1 < s.count; ++q)
        est.area += 0.5 * norm(cross(sub(at(q), at(0)), sub(at(q + 1), at(0)))) * im.units.length *
                    im.units.length;
    }
  }
  est.meshMemory = static_cast<std::uint64_t>(80e6 + 1500.0 * est.particles);
  est.runMemory = estimateRunOfSize(est.particles, scene).memoryBytes;
  return est;
}

ParticleModel buildFeModel(const Scene& scene, MeshReport& rep) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<GmshSession> session;
  if (needsGmsh(scene)) session = std::make_unique<GmshSession>(false);
  const std::string sceneDir = sceneDirOf(scene);

  MeshData mesh;
  ParticleModel model;
  std::vector<DirectionField> orient;
  struct SetDef {
    std::string name;
    std::vector<int> meshParticles;  ///< indices into mesh.x
  };
  std::vector<SetDef> sets;
  std::vector<std::string> ignored;
  double edgeSum = 0.0;
  std::size_t edgeCount = 0;

  for (const auto& g : scene.geometry) {
    const Imported im = load(g, sceneDir);
    const FeDeck& deck = im.deck;
    const double L = im.units.length;
    std::unordered_map<long, int> particleOf;       // deck node id → mesh particle
    std::unordered_map<long, int> componentOf;      // deck part id → global component
    std::unordered_map<long, std::size_t> shellOf;  // element id → index into deck.shells
    for (std::size_t e = 0; e < deck.shells.size(); ++e) {
      const FeShell& s = deck.shells[e];
      shellOf.emplace(s.id, e);
      auto pc = componentOf.find(s.part);
      if (pc == componentOf.end()) {
        auto pit = deck.parts.find(s.part);
        FePart part;
        if (pit != deck.parts.end()) part = pit->second;
        if (part.name.empty()) part.name = "part_" + std::to_string(s.part);
        Component comp;
        comp.name = g.name + "." + part.name;
        comp.kind = g.params.string("kind", "plate");
        auto th = g.thicknessOf.find(part.name);
        comp.thickness = th != g.thicknessOf.end() ? th->second
                         : part.thickness > 0.0    ? part.thickness * L
                                                   : g.thickness;
        if (!(comp.thickness > 0.0))
          throw Error(g.params.file, g.params.line, "thickness",
                      "part '" + part.name + "' of '" + deck.file +
                          "' has no thickness in the deck, expected thickness: {" + part.name +
                          ": …} (m) in the scene");
        // Material: the scene's by part, else the deck's (the scene's definition when it
        // defines one of that name), else the entry's default.
        Material mat;
        auto mo = g.materialOf.find(part.name);
        std::string sceneName = mo != g.materialOf.end() ? mo->second : "";
        if (sceneName.empty() && !part.material.empty()) {
          auto dm = deck.materials.find(part.material);
          if (scene.materials.count(part.material)) {
            sceneName = part.material;
          } else if (dm != deck.materials.end()) {
            mat = toMaterial(dm->second, im.units);
          } else {
            throw Error(part.file, part.line, "material",
                        "part '" + part.name + "' uses material '" + part.material +
                            "', which the deck does not define with a supported card, expected "
                            "it in the deck or material: {" +
                            part.name + ": NAME} in the scene");
          }
        }
        if (sceneName.empty() && mat.name.empty()) sceneName = g.material;
        if (!sceneName.empty()) {
          auto sm = scene.materials.find(sceneName);
          if (sm == scene.materials.end())
            throw Error(g.params.file, g.params.line, "material",
                        "part '" + part.name +
                            "' has no material (the deck gives none and the "
                            "scene's '" +
                            sceneName + "' is not defined), expected material: {" + part.name +
                            ": NAME} naming a material of the scene");
          mat = sm->second;
          mat.name = sceneName;
        }
        if (mat.name.empty())
          throw Error(g.params.file, g.params.line, "material",
                      "part '" + part.name + "' of '" + deck.file +
                          "' has no material in the deck, expected material: {" + part.name +
                          ": NAME} in the scene");
        int idx = -1;
        for (std::size_t m = 0; m < model.materials.size(); ++m)
          if (model.materials[m].name == mat.name) idx = static_cast<int>(m);
        if (idx < 0) {
          model.materials.push_back(mat);
          idx = static_cast<int>(model.materials.size()) - 1;
        }
        comp.material = idx;
        for (const auto& c : model.components)
          if (c.name == comp.name)
            throw Error(g.params.file, g.params.line, "name",
                        "component name '" + comp.name + "' is used twice");
        model.components.push_back(comp);
        orient.emplace_back();
        pc = componentOf.emplace(s.part, static_cast<int>(model.components.size()) - 1).first;
      }
      const int c = pc->second;
      Vec3 p[4];
      for (int q = 0; q < s.count; ++q) {
        const long id = s.nodes[static_cast<std::size_t>(q)];
        auto it = im.nodeIndex.find(id);
        if (it == im.nodeIndex.end())
          throw Error(s.file, s.line, s.card.empty() ? "element" : s.card,
                      "node " + std::to_string(id) + " of element " + std::to_string(s.id) +
                          " is not defined, expected a node defined in the deck");
        for (int r = 0; r < q; ++r)
          if (s.nodes[static_cast<std::size_t>(r)] == id)
            throw Error(s.file, s.line, s.card.empty() ? "element" : s.card,
                        "node " + std::to_string(id) + " appears twice in element " +
                            std::to_string(s.id) +
                            ", expected 3 or 4 distinct nodes (a triangle repeats "
                            "only its third node as the fourth)");
        auto [pi, fresh] = particleOf.emplace(id, static_cast<int>(mesh.x.size()));
        p[q] = scale(deck.nodes[it->second].x, L);
        if (fresh) {
          mesh.x.push_back(p[q][0]);
          mesh.y.push_back(p[q][1]);
          mesh.z.push_back(p[q][2]);
        }
        mesh.cellNodes.push_back(pi->second);
      }
      for (int q = 0; q < s.count; ++q) edgeSum += norm(sub(p[(q + 1) % s.count], p[q]));
      edgeCount += static_cast<std::size_t>(s.count);
      mesh.cellOffset.push_back(static_cast<int>(mesh.cellNodes.size()));
      mesh.cellComponent.push_back(c);
      mesh.cellSurface.push_back(static_cast<int>(s.part));
    }
    // Fibers follow the deck's element normals: each patch is turned to agree with the mean
    // normal of its part as the deck winds it.
    std::map<int, Vec3> meanNormal;
    for (std::size_t m = 0; m < mesh.cellComponent.size(); ++m) {
      const int b = mesh.cellOffset[m], e = mesh.cellOffset[m + 1];
      auto at = [&](int q) {
        const int i = mesh.cellNodes[static_cast<std::size_t>(q)];
        return Vec3{mesh.x[i], mesh.y[i], mesh.z[i]};
      };
      const Vec3 n = e - b == 4 ? cross(sub(at(b + 2), at(b)), sub(at(b + 3), at(b + 1)))
                                : cross(sub(at(b + 1), at(b)), sub(at(b + 2), at(b)));
      Vec3& acc = meanNormal[mesh.cellComponent[m]];
      acc = add(acc, n);
    }
    for (const auto& [c, n] : meanNormal)
      if (norm(n) > 0.0) {
        const Vec3 d = normalized(n);
        orient[static_cast<std::size_t>(c)] = [d](const Vec3&) { return d; };
      }

    auto addSet = [&](const std::string& name, const std::vector<long>& nodeIds) {
      SetDef def{g.name + "." + name, {}};
      std::set<int> members;
      for (long id : nodeIds) {
        auto it = particleOf.find(id);
        if (it != particleOf.end()) members.insert(it->second);
      }
      def.meshParticles.assign(members.begin(), members.end());
      sets.push_back(std::move(def));
    };
    for (const auto& [name, ids] : deck.nodeSets) addSet(name, ids);
    for (const auto& [name, ids] : deck.elementSets) {
      std::vector<long> nodeIds;
      for (long e : ids) {
        auto it = shellOf.find(e);
        if (it == shellOf.end()) continue;
        const FeShell& s = deck.shells[it->second];
        nodeIds.insert(nodeIds.end(), s.nodes.begin(), s.nodes.begin() + s.count);
      }
      addSet(name, nodeIds);
    }
    // The readers name the sets NAME.<set>; the entry's name is known here.
    for (std::string what : deck.ignored) {
      for (std::size_t at = what.find("NAME."); at != std::string::npos;
           at = what.find("NAME.", at + g.name.size()))
        what.replace(at, 4, g.name);
      ignored.push_back(what);
    }
    for (const auto& [what, n] : deck.skipped)
      rep.warnings.push_back("'" + deck.file + "': " + std::to_string(n) + " " + what +
                             " skipped (only 3- and 4-node shells are imported)");
  }
  if (!ignored.empty()) {
    std::string list;
    for (const auto& s : ignored) list += (list.empty() ? "" : "; ") + s;
    rep.warnings.push_back("the deck's boundary conditions and loads are not applied: " + list);
  }
  mesh.componentCount = static_cast<int>(model.components.size());
  const double h = edgeCount > 0 ? edgeSum / static_cast<double>(edgeCount) : 0.0;
  if (!(h > 0.0)) throw Error(scene.path, 0, "geometry", "the FE deck's elements have no size");

  const double given = scene.resolution.spacing;
  if (given > 0.0 && (h > 2.0 * given || h < 0.5 * given)) {
    std::ostringstream w;
    w.precision(4);
    w << "the FE deck's mean element edge is " << h << " m but resolution.spacing is " << given
      << " m: the deck's mesh is used as it is (its edge is the particle spacing); check the "
         "deck's units";
    rep.warnings.push_back(w.str());
  }
  const std::vector<char> heal(model.components.size(), 0);
  assembleModel(mesh, orient, heal, h, model, rep);

  // Sets: assembleModel renumbers the particles but keeps their positions exactly.
  std::map<std::array<double, 3>, int> byPosition;
  for (std::size_t i = 0; i < model.numParticles(); ++i)
    byPosition[{model.x[i], model.y[i], model.z[i]}] = static_cast<int>(i);
  for (const auto& def : sets) {
    std::vector<int> members;
    for (int k : def.meshParticles) {
      auto it = byPosition.find({mesh.x[k], mesh.y[k], mesh.z[k]});
      if (it != byPosition.end()) members.push_back(it->second);
    }
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
    if (members.empty())
      rep.warnings.push_back("particle set '" + def.name +
                             "' is empty (none of its nodes is on a shell element)");
    model.particleSets[def.name] = std::move(members);
  }

  rep.connectedPieces = countPieces(model);
  rep.estimatedParticles = static_cast<double>(model.numParticles());
  finishModel(scene, h, start, model, rep);
  return model;
}

}  // namespace shiprk::mesher
