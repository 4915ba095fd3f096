// gmsh .msh reader through gmsh's own API (any version gmsh reads): linear triangles and
// quadrangles of each physical surface make a part named by the group, physical curves and
// points become node sets. Without physical surfaces all surface elements make one part.
#include <gmsh.h>

#include <set>

#include "fe_deck.hpp"
#include "gmsh_session.hpp"
#include "shiprk/error.hpp"

namespace shiprk::mesher {

FeDeck readGmshDeck(const std::string& path) {
  FeDeck deck;
  deck.file = path;
  gmshCall(path + ": msh", [&] {
    gmsh::clear();
    gmsh::merge(path);
    gmsh::option::setNumber("General.Terminal", 0);
    std::vector<std::size_t> tags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
    for (std::size_t k = 0; k < tags.size(); ++k)
      deck.nodes.push_back(
          {static_cast<long>(tags[k]), {coord[3 * k], coord[3 * k + 1], coord[3 * k + 2]}});
    auto addElements = [&](int surface, long part) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> et, en;
      gmsh::model::mesh::getElements(types, et, en, 2, surface);
      for (std::size_t t = 0; t < types.size(); ++t) {
        const int nn = types[t] == 2 ? 3 : types[t] == 3 ? 4 : 0;
        if (nn == 0) {
          deck.skipped["gmsh element(s) of type " + std::to_string(types[t])] +=
              static_cast<int>(et[t].size());
          continue;
        }
        for (std::size_t e = 0; e < et[t].size(); ++e) {
          FeShell s;
          s.id = static_cast<long>(et[t][e]);
          s.part = part;
          s.count = nn;
          for (int q = 0; q < nn; ++q)
            s.nodes[static_cast<std::size_t>(q)] = static_cast<long>(
                en[t][e * static_cast<std::size_t>(nn) + static_cast<std::size_t>(q)]);
          s.file = path;
          s.card = "msh element";
          deck.shells.push_back(s);
        }
      }
    };
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, 2);
    std::set<int> done;
    for (const auto& [dim, tag] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      FePart part;
      part.name = name.empty() ? "part_" + std::to_string(tag) : name;
      part.file = path;
      deck.parts[tag] = part;
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
      for (int s : entities)
        if (done.insert(s).second) addElements(s, tag);
    }
    if (groups.empty()) {
      deck.parts[0] = FePart{"shell", 0.0, "", 0, path};
      gmsh::vectorpair surfaces;
      gmsh::model::getEntities(surfaces, 2);
      for (const auto& dt : surfaces) addElements(dt.second, 0);
    }
    for (int dim : {0, 1}) {
      gmsh::vectorpair sets;
      gmsh::model::getPhysicalGroups(sets, dim);
      for (const auto& [d, tag] : sets) {
        std::string name;
        gmsh::model::getPhysicalName(d, tag, name);
        if (name.empty()) name = (d == 1 ? "curve_" : "point_") + std::to_string(tag);
        std::vector<std::size_t> nodeTags;
        std::vector<double> c;
        gmsh::model::mesh::getNodesForPhysicalGroup(d, tag, nodeTags, c);
        auto& ids = deck.nodeSets[name];
        for (auto t : nodeTags) ids.push_back(static_cast<long>(t));
      }
    }
    gmsh::clear();
  });
  return deck;
}

}  // namespace shiprk::mesher
