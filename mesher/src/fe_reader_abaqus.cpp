// Abaqus input-file reader (Abaqus Keywords Reference): *NODE, *ELEMENT (S3, S3R, S4, S4R,
// S4R5, STRI3 and the like), *NSET / *ELSET (lists, set names, GENERATE), *SHELL SECTION /
// *SHELL GENERAL SECTION, *MATERIAL with *ELASTIC, *PLASTIC, *DENSITY, *BOUNDARY and loads
// (reported, not applied), *INCLUDE. Keywords and parameters are case-insensitive, data lines
// comma-separated, a line ending in a comma continues on the next, ** starts a comment.
// Flat input only: one part (or none) with one untransformed instance.
#include <filesystem>
#include <set>

#include "fe_deck.hpp"
#include "shiprk/error.hpp"

namespace shiprk::mesher {

namespace {

namespace fs = std::filesystem;

/// Logical lines: comments dropped, includes expanded, continuations joined.
void expand(const std::string& path, std::vector<DeckLine>& out, int depth, const DeckLine* from) {
  if (depth > 20) deckError(*from, "*INCLUDE", "includes nest deeper than 20, expected no cycle");
  const std::vector<DeckLine> lines =
      readDeckLines(path, from ? from->file : "", from ? from->line : 0);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    DeckLine l = lines[k];
    if (l.text.rfind("**", 0) == 0 || trim(l.text).empty()) continue;
    while (!trim(l.text).empty() && trim(l.text).back() == ',' && k + 1 < lines.size() &&
           lines[k + 1].text.rfind("**", 0) != 0 &&
           (l.text[0] == '*' || lines[k + 1].text[0] != '*'))
      l.text = trim(l.text) + lines[++k].text;
    const std::string t = trim(l.text);
    if (t[0] == '*' && upper(t).rfind("*INCLUDE", 0) == 0) {
      const auto f = splitCommas(t);
      std::string input;
      for (const auto& p : f)
        if (upper(p).rfind("INPUT", 0) == 0 && p.find('=') != std::string::npos)
          input = trim(p.substr(p.find('=') + 1));
      if (input.empty()) deckError(l, "*INCLUDE", "missing INPUT=, expected the file name");
      if (input.size() > 1 && input.front() == '"') input = input.substr(1, input.size() - 2);
      fs::path inc(input);
      if (inc.is_relative()) inc = fs::path(path).parent_path() / inc;
      expand(inc.string(), out, depth + 1, &l);
      continue;
    }
    out.push_back(l);
  }
}

struct Keyword {
  std::string name;                            ///< upper case, e.g. "*SHELL SECTION"
  std::map<std::string, std::string> options;  ///< upper-case keys; values as written
};

Keyword parseKeyword(const std::string& text) {
  Keyword k;
  const auto f = splitCommas(text);
  k.name = upper(f[0]);
  for (std::size_t i = 1; i < f.size(); ++i) {
    if (f[i].empty()) continue;
    const auto eq = f[i].find('=');
    if (eq == std::string::npos)
      k.options[upper(f[i])] = "";
    else
      k.options[upper(trim(f[i].substr(0, eq)))] = trim(f[i].substr(eq + 1));
  }
  return k;
}

double num(const DeckLine& l, const std::string& card, const std::string& field, const char* what) {
  double v = 0.0;
  if (!parseDeckNumber(field, v))
    deckError(l, card, std::string(what) + " is '" + field + "', expected a number");
  return v;
}

long intId(const DeckLine& l, const std::string& card, const std::string& field, const char* what) {
  const double v = num(l, card, field, what);
  if (v != static_cast<double>(static_cast<long>(v)))
    deckError(l, card, std::string(what) + " is '" + field + "', expected an integer");
  return static_cast<long>(v);
}

/// Abaqus names are case-insensitive: sets are kept by their upper-case name.
std::string key(const std::string& name) {
  std::string n = trim(name);
  if (n.size() > 1 && n.front() == '"') n = n.substr(1, n.size() - 2);
  return upper(n);
}

}  // namespace

FeDeck readAbaqusDeck(const std::string& path) {
  FeDeck deck;
  deck.file = path;
  std::vector<DeckLine> lines;
  expand(path, lines, 0, nullptr);
  std::map<std::string, std::vector<long>> nsets, elsets;  // upper-case name → ids
  std::map<std::string, std::string> displayName;          // upper-case → as first written
  struct Section {
    std::string elset, material;
    double thickness = 0.0;
    const DeckLine* line = nullptr;
  };
  std::vector<Section> sections;
  std::map<long, std::size_t> shellIndex;
  int partsWithNodes = 0;
  bool inPart = false, partHasNodes = false;
  std::string material;  // current *MATERIAL
  for (std::size_t k = 0; k < lines.size();) {
    const DeckLine& kl = lines[k];
    if (kl.text[0] != '*') deckError(kl, "deck", "data line outside a keyword, expected *KEYWORD");
    const Keyword kw = parseKeyword(kl.text);
    std::vector<const DeckLine*> data;
    for (++k; k < lines.size() && lines[k].text[0] != '*'; ++k) data.push_back(&lines[k]);
    const std::string& name = kw.name;
    auto opt = [&](const char* o) {
      auto it = kw.options.find(o);
      return it == kw.options.end() ? std::string() : it->second;
    };
    auto setName = [&](const std::string& n) {
      const std::string u = key(n);
      displayName.emplace(u, trim(n));
      return u;
    };
    if (name == "*PART") {
      inPart = true;
      partHasNodes = false;
    } else if (name == "*END PART") {
      inPart = false;
    } else if (name == "*INSTANCE") {
      if (!data.empty())
        deckError(kl, name,
                  "a translated or rotated instance is not supported, expected flat "
                  "input (write the input without parts and assembly)");
    } else if (name == "*NODE") {
      if (inPart && !partHasNodes) partHasNodes = true, ++partsWithNodes;
      if (partsWithNodes > 1)
        deckError(kl, name,
                  "nodes in a second *PART are not supported, expected flat input "
                  "(write the input without parts and assembly)");
      const std::string nset = opt("NSET");
      for (const DeckLine* l : data) {
        const auto f = splitCommas(l->text);
        if (f.size() < 3) deckError(*l, name, "expected node id, x, y[, z]");
        FeNode n;
        n.id = intId(*l, name, f[0], "node id");
        n.x = {num(*l, name, f[1], "x"), num(*l, name, f[2], "y"),
               f.size() > 3 && !f[3].empty() ? num(*l, name, f[3], "z") : 0.0};
        deck.nodes.push_back(n);
        if (!nset.empty()) nsets[setName(nset)].push_back(n.id);
      }
    } else if (name == "*ELEMENT") {
      const std::string type = upper(opt("TYPE"));
      // Linear 3- and 4-node shells and membranes; quadratic and other elements are skipped.
      static const std::set<std::string> quads = {"S4",    "S4R",  "S4R5", "S4RS",
                                                  "S4RSW", "M3D4", "M3D4R"};
      static const std::set<std::string> tris = {"S3", "S3R", "S3RS", "STRI3", "M3D3"};
      const int count = quads.count(type) ? 4 : tris.count(type) ? 3 : 0;
      if (count == 0) {
        deck.skipped["*ELEMENT, TYPE=" + type + " element(s)"] += static_cast<int>(data.size());
        continue;
      }
      const std::string elset = opt("ELSET");
      for (const DeckLine* l : data) {
        const auto f = splitCommas(l->text);
        std::vector<std::string> v;
        for (const auto& x : f)
          if (!x.empty()) v.push_back(x);
        if (static_cast<int>(v.size()) < count + 1)
          deckError(*l, name,
                    "element has " + std::to_string(v.size() - 1) + " nodes, expected " +
                        std::to_string(count) + " for TYPE=" + type);
        FeShell s;
        s.id = intId(*l, name, v[0], "element id");
        s.count = count;
        for (int q = 0; q < count; ++q)
          s.nodes[static_cast<std::size_t>(q)] =
              intId(*l, name, v[static_cast<std::size_t>(q + 1)], "node id");
        s.line = l->line;
        s.file = l->file;
        s.card = "*ELEMENT";
        s.part = -1;
        shellIndex[s.id] = deck.shells.size();
        deck.shells.push_back(s);
        if (!elset.empty()) elsets[setName(elset)].push_back(s.id);
      }
    } else if (name == "*NSET" || name == "*ELSET") {
      const bool isNode = name == "*NSET";
      const std::string n = opt(isNode ? "NSET" : "ELSET");
      if (n.empty()) deckError(kl, name, std::string("missing ") + (isNode ? "NSET=" : "ELSET="));
      auto& sets = isNode ? nsets : elsets;
      auto& target = sets[setName(n)];
      const bool generate = kw.options.count("GENERATE") > 0;
      for (const DeckLine* l : data) {
        const auto f = splitCommas(l->text);
        if (generate) {
          if (f.size() < 2) deckError(*l, name, "GENERATE expects first, last[, increment]");
          const long a = intId(*l, name, f[0], "first"), b = intId(*l, name, f[1], "last");
          const long inc = f.size() > 2 && !f[2].empty() ? intId(*l, name, f[2], "increment") : 1;
          if (inc <= 0) deckError(*l, name, "increment must be positive");
          for (long x = a; x <= b; x += inc) target.push_back(x);
          continue;
        }
        for (const auto& x : f) {
          if (x.empty()) continue;
          double v = 0.0;
          if (parseDeckNumber(x, v)) {
            target.push_back(static_cast<long>(v));
          } else {
            auto it = sets.find(key(x));
            if (it == sets.end())
              deckError(*l, name, "'" + x + "' is neither an id nor a set defined before");
            std::vector<long> copy = it->second;
            target.insert(target.end(), copy.begin(), copy.end());
          }
        }
      }
    } else if (name == "*SHELL SECTION" || name == "*SHELL GENERAL SECTION") {
      Section s;
      s.elset = key(opt("ELSET"));
      s.material = key(opt("MATERIAL"));
      s.line = &kl;
      if (s.elset.empty()) deckError(kl, name, "missing ELSET=, expected the elements' set");
      if (kw.options.count("COMPOSITE"))
        deckError(kl, name, "COMPOSITE sections are not supported, expected one material");
      if (data.empty()) deckError(kl, name, "missing the thickness line after the keyword");
      s.thickness = num(*data[0], name, splitCommas(data[0]->text)[0], "thickness");
      sections.push_back(s);
    } else if (name == "*MATERIAL") {
      material = key(opt("NAME"));
      if (material.empty()) deckError(kl, name, "missing NAME=");
      FeMaterial m;
      m.name = trim(opt("NAME"));
      m.line = kl.line;
      m.file = kl.file;
      deck.materials[material] = m;
    } else if (name == "*ELASTIC" || name == "*DENSITY" || name == "*PLASTIC") {
      if (material.empty() || data.empty())
        deckError(kl, name, "expected it after *MATERIAL, NAME=..., with a data line");
      FeMaterial& m = deck.materials[material];
      const auto f = splitCommas(data[0]->text);
      if (name == "*ELASTIC") {
        const std::string type = upper(opt("TYPE"));
        if (!type.empty() && type != "ISOTROPIC")
          deckError(kl, name, "TYPE=" + type + " is not supported, expected ISOTROPIC");
        if (f.size() < 2) deckError(*data[0], name, "expected E, ν");
        m.youngs = num(*data[0], name, f[0], "E");
        m.poisson = num(*data[0], name, f[1], "ν");
      } else if (name == "*DENSITY") {
        m.density = num(*data[0], name, f[0], "density");
      } else {
        const std::string hard = upper(opt("HARDENING"));
        m.yield = num(*data[0], name, f[0], "yield stress");
        // Linear hardening through the first two rows (yield stress, plastic strain): the
        // slope is the plastic modulus Ep; stored as the tangent E·Ep/(E + Ep).
        if (data.size() > 1) {
          const auto g = splitCommas(data[1]->text);
          const double s2 = num(*data[1], name, g[0], "yield stress");
          const double e2 = g.size() > 1 ? num(*data[1], name, g[1], "plastic strain") : 0.0;
          const double e1 =
              f.size() > 1 && !f[1].empty() ? num(*data[0], name, f[1], "strain") : 0.0;
          if (e2 > e1) {
            const double ep = (s2 - m.yield) / (e2 - e1);
            m.tangent = ep;  // plastic modulus for now; turned into E_t below
          }
        }
        m.kinematic = hard == "KINEMATIC" ? 1.0 : 0.0;
      }
    } else if (name == "*BOUNDARY") {
      std::set<std::string> on;
      for (const DeckLine* l : data) on.insert(splitCommas(l->text)[0]);
      std::string list;
      for (const auto& s : on) {
        const std::string shown =
            nsets.count(key(s)) ? s + " (available as NAME." + displayName[key(s)] + ")" : s;
        list += (list.empty() ? "" : ", ") + shown;
      }
      deck.ignored.push_back("*BOUNDARY on " + list +
                             " ignored: give boundary_conditions in the scene");
    } else if (name == "*CLOAD" || name == "*DLOAD" || name == "*DSLOAD" ||
               name == "*INITIAL CONDITIONS" || name == "*AMPLITUDE") {
      deck.ignored.push_back(name + " ignored: give it in the scene");
    }
  }
  // The plastic modulus read above becomes the tangent modulus E_t = E·Ep/(E + Ep).
  for (auto& [n, m] : deck.materials)
    if (m.tangent > 0.0 && m.youngs > 0.0)
      m.tangent = m.youngs * m.tangent / (m.youngs + m.tangent);
  // Sections make the parts, in the order they are given.
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const Section& sec = sections[s];
    auto it = elsets.find(sec.elset);
    if (it == elsets.end())
      deckError(*sec.line, "*SHELL SECTION", "ELSET=" + sec.elset + " is not defined");
    FePart part;
    part.name = displayName.count(sec.elset) ? displayName[sec.elset] : sec.elset;
    part.thickness = sec.thickness;
    auto mat = deck.materials.find(sec.material);
    part.material = mat != deck.materials.end() ? mat->second.name : sec.material;
    part.line = sec.line->line;
    part.file = sec.line->file;
    const long pid = static_cast<long>(s) + 1;
    deck.parts[pid] = part;
    for (long e : it->second) {
      auto sh = shellIndex.find(e);
      if (sh != shellIndex.end() && deck.shells[sh->second].part < 0)
        deck.shells[sh->second].part = pid;
    }
  }
  // Elements without a section: a part per *ELEMENT set name is not known, so one part.
  for (auto& s : deck.shells)
    if (s.part < 0) {
      s.part = 0;
      if (!deck.parts.count(0)) deck.parts[0] = FePart{"unassigned", 0.0, "", s.line, s.file};
    }
  std::map<std::string, FeMaterial> byName;
  for (const auto& [n, m] : deck.materials) byName[m.name] = m;
  deck.materials = byName;
  for (const auto& [n, ids] : nsets) deck.nodeSets[displayName[n]] = ids;
  for (const auto& [n, ids] : elsets) deck.elementSets[displayName[n]] = ids;
  return deck;
}

}  // namespace shiprk::mesher
