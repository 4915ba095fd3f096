// LS-DYNA keyword deck reader (LS-DYNA Keyword User's Manual, Vol. I and II): *NODE,
// *ELEMENT_SHELL, *PART, *SECTION_SHELL, *MAT_ELASTIC / _PLASTIC_KINEMATIC /
// _PIECEWISE_LINEAR_PLASTICITY, *SET_NODE/SHELL/PART_LIST, *BOUNDARY_SPC_*, *INCLUDE.
// Data cards are fixed columns (8 fields of 10; *NODE: 8 + 3 × 16 + 2 × 8; *ELEMENT_SHELL:
// 10 fields of 8) or free format with commas.
#include <filesystem>
#include <set>

#include "fe_deck.hpp"
#include "shiprk/error.hpp"

namespace shiprk::mesher {

namespace {

namespace fs = std::filesystem;

/// Data lines of the deck with *INCLUDE files expanded in place; *END ends a file.
void expand(const std::string& path, std::vector<DeckLine>& out, int depth, const DeckLine* from) {
  if (depth > 20) deckError(*from, "*INCLUDE", "includes nest deeper than 20, expected no cycle");
  const std::vector<DeckLine> lines =
      readDeckLines(path, from ? from->file : "", from ? from->line : 0);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const DeckLine& l = lines[k];
    if (!l.text.empty() && l.text[0] == '$') continue;
    const std::string key = upper(trim(l.text));
    if (key == "*END") return;
    if (key.rfind("*INCLUDE", 0) == 0 && key.find("_PATH") == std::string::npos) {
      std::size_t j = k + 1;
      while (j < lines.size() && !lines[j].text.empty() && lines[j].text[0] == '$') ++j;
      if (j >= lines.size())
        deckError(l, "*INCLUDE", "missing file name, expected it on the next line");
      fs::path inc(trim(lines[j].text));
      if (inc.is_relative()) inc = fs::path(path).parent_path() / inc;
      expand(inc.string(), out, depth + 1, &lines[j]);
      k = j;
      continue;
    }
    out.push_back(l);
  }
}

/// Fields of a data line: free format when it has a comma, else fixed widths.
std::vector<std::string> fields(const DeckLine& l, const std::vector<int>& widths) {
  if (l.text.find(',') != std::string::npos) {
    std::vector<std::string> f = splitCommas(l.text);
    f.resize(std::max(f.size(), widths.size()));
    return f;
  }
  std::vector<std::string> f;
  std::size_t b = 0;
  for (int w : widths) {
    f.push_back(b < l.text.size() ? trim(l.text.substr(b, static_cast<std::size_t>(w))) : "");
    b += static_cast<std::size_t>(w);
  }
  return f;
}

double num(const DeckLine& l, const std::string& card, const std::vector<std::string>& f,
           std::size_t k, const char* name, double fallback = 0.0) {
  if (k >= f.size() || f[k].empty()) return fallback;
  double v = 0.0;
  if (!parseDeckNumber(f[k], v))
    deckError(l, card, std::string("field ") + name + " is '" + f[k] + "', expected a number");
  return v;
}

long id(const DeckLine& l, const std::string& card, const std::vector<std::string>& f,
        std::size_t k, const char* name) {
  const double v = num(l, card, f, k, name, 0.0);
  if (v != static_cast<double>(static_cast<long>(v)))
    deckError(l, card, std::string("field ") + name + " is '" + f[k] + "', expected an integer id");
  return static_cast<long>(v);
}

const std::vector<int> kTen(8, 10);

}  // namespace

FeDeck readDynaDeck(const std::string& path) {
  FeDeck deck;
  deck.file = path;
  std::vector<DeckLine> lines;
  expand(path, lines, 0, nullptr);
  bool sawKeyword = false;
  std::map<long, std::pair<double, const DeckLine*>> sectionThickness;  // secid → T
  std::map<long, long> partSection;
  std::map<long, std::vector<long>> partSets;
  std::set<std::string> otherMaterials;
  for (std::size_t k = 0; k < lines.size();) {
    const DeckLine& kl = lines[k];
    const std::string head = upper(trim(kl.text));
    if (head.empty() || head[0] != '*') {
      if (!sawKeyword && !head.empty())
        deckError(kl, "deck", "data before the first keyword, expected *KEYWORD");
      ++k;
      continue;
    }
    sawKeyword = true;
    // Keyword and options: "*NODE", "*SET_NODE_LIST_TITLE", "*MAT_ELASTIC_TITLE"; "+" = long.
    std::string kw = head.substr(0, head.find_first_of(" \t"));
    const bool longFormat = head.find('+') != std::string::npos;
    if (!kw.empty() && kw.back() == '+') kw.pop_back();
    const bool title = kw.size() > 6 && kw.compare(kw.size() - 6, 6, "_TITLE") == 0;
    std::size_t j = k + 1;
    std::vector<const DeckLine*> data;
    while (j < lines.size() && (lines[j].text.empty() || lines[j].text[0] != '*')) {
      if (!trim(lines[j].text).empty()) data.push_back(&lines[j]);
      ++j;
    }
    k = j;
    std::size_t d = title ? 1 : 0;  // a _TITLE option's first card is the title
    auto base = [&](const std::string& b) { return kw == b || kw.rfind(b + "_", 0) == 0; };
    if (kw == "*KEYWORD") continue;
    if (kw == "*NODE") {
      const std::vector<int> w =
          longFormat ? std::vector<int>{20, 20, 20, 20} : std::vector<int>{8, 16, 16, 16};
      for (const DeckLine* l : data) {
        const auto f = fields(*l, w);
        FeNode n;
        n.id = id(*l, kw, f, 0, "NID");
        n.x = {num(*l, kw, f, 1, "X"), num(*l, kw, f, 2, "Y"), num(*l, kw, f, 3, "Z")};
        if (n.id <= 0) deckError(*l, kw, "node id '" + f[0] + "', expected a positive integer");
        deck.nodes.push_back(n);
      }
    } else if (base("*ELEMENT_SHELL")) {
      // Options with a second card per element (THICKNESS, BETA, MCID, OFFSET, DOF).
      const bool second =
          kw.find("THICKNESS") != std::string::npos || kw.find("BETA") != std::string::npos ||
          kw.find("MCID") != std::string::npos || kw.find("OFFSET") != std::string::npos;
      const std::vector<int> w = longFormat ? std::vector<int>(10, 20) : std::vector<int>(10, 8);
      for (; d < data.size(); d += second ? 2 : 1) {
        const DeckLine& l = *data[d];
        const auto f = fields(l, w);
        FeShell s;
        s.id = id(l, kw, f, 0, "EID");
        s.part = id(l, kw, f, 1, "PID");
        s.line = l.line;
        s.file = l.file;
        s.card = kw;
        for (int q = 0; q < 4; ++q)
          s.nodes[static_cast<std::size_t>(q)] = id(l, kw, f, static_cast<std::size_t>(2 + q), "N");
        if (s.nodes[0] <= 0 || s.nodes[1] <= 0 || s.nodes[2] <= 0)
          deckError(l, kw,
                    "element " + std::to_string(s.id) +
                        " has fewer than 3 nodes, expected N1 N2 N3 [N4]");
        // N4 = N3 (or blank) is a triangle.
        s.count = s.nodes[3] == 0 || s.nodes[3] == s.nodes[2] ? 3 : 4;
        deck.shells.push_back(s);
      }
    } else if (base("*PART")) {
      // Pairs of cards: heading, then PID SECID MID ...; options add cards (skipped).
      const std::size_t per = 2 + (kw.find("CONTACT") != std::string::npos ? 1 : 0) +
                              (kw.find("INERTIA") != std::string::npos ? 3 : 0);
      for (std::size_t p = 0; p + 1 < data.size(); p += per) {
        const DeckLine& l = *data[p + 1];
        const auto f = fields(l, kTen);
        const long pid = id(l, kw, f, 0, "PID");
        FePart part;
        part.name = "part_" + std::to_string(pid);
        part.line = l.line;
        part.file = l.file;
        const long mid = id(l, kw, f, 2, "MID");
        if (mid != 0) part.material = "MID_" + std::to_string(mid);
        partSection[pid] = id(l, kw, f, 1, "SECID");
        deck.parts[pid] = part;
      }
    } else if (base("*SECTION_SHELL")) {
      for (; d + 1 < data.size(); d += 2) {
        const auto f1 = fields(*data[d], kTen);
        const long secid = id(*data[d], kw, f1, 0, "SECID");
        const auto f2 = fields(*data[d + 1], kTen);
        const double t1 = num(*data[d + 1], kw, f2, 0, "T1");
        // T2..T4 default to T1; the element thickness is their mean.
        double sum = t1;
        for (std::size_t q = 1; q < 4; ++q) sum += num(*data[d + 1], kw, f2, q, "T", t1);
        sectionThickness[secid] = {0.25 * sum, data[d + 1]};
        const double icomp = num(*data[d], kw, f1, 6, "ICOMP");
        if (icomp == 1.0) {  // angle cards: 8 per line, NIP angles
          const int nip = static_cast<int>(num(*data[d], kw, f1, 3, "NIP", 2.0));
          d += static_cast<std::size_t>((nip + 7) / 8);
        }
      }
    } else if (kw == "*MAT_ELASTIC" || kw == "*MAT_001" || kw == "*MAT_ELASTIC_TITLE" ||
               kw == "*MAT_001_TITLE" || base("*MAT_PLASTIC_KINEMATIC") || base("*MAT_003") ||
               base("*MAT_PIECEWISE_LINEAR_PLASTICITY") || base("*MAT_024")) {
      if (d >= data.size()) continue;
      const DeckLine& l = *data[d];
      const auto f = fields(l, kTen);
      FeMaterial m;
      m.name = "MID_" + std::to_string(id(l, kw, f, 0, "MID"));
      m.density = num(l, kw, f, 1, "RO");
      m.youngs = num(l, kw, f, 2, "E");
      m.poisson = num(l, kw, f, 3, "PR");
      m.line = l.line;
      m.file = l.file;
      if (kw.find("ELASTIC") == std::string::npos && kw.find("001") == std::string::npos) {
        m.yield = num(l, kw, f, 4, "SIGY");
        m.tangent = num(l, kw, f, 5, "ETAN");
        // MAT_003's BETA: 0 kinematic, 1 isotropic hardening.
        if (base("*MAT_PLASTIC_KINEMATIC") || base("*MAT_003"))
          m.kinematic = 1.0 - num(l, kw, f, 6, "BETA");
        if (base("*MAT_PIECEWISE_LINEAR_PLASTICITY") || base("*MAT_024")) {
          if (d + 1 < data.size()) {
            const auto f2 = fields(*data[d + 1], kTen);
            if (num(*data[d + 1], kw, f2, 2, "LCSS") != 0.0)
              deckError(*data[d + 1], kw,
                        "a load curve for the stress-strain relation (LCSS) is not supported, "
                        "expected SIGY and ETAN (bilinear)");
          }
        }
      }
      deck.materials[m.name] = m;
    } else if (base("*SET_NODE_LIST") || base("*SET_SHELL_LIST") || base("*SET_PART_LIST") ||
               kw == "*SET_NODE" || kw == "*SET_SHELL" || kw == "*SET_PART") {
      if (d >= data.size()) continue;
      const auto f1 = fields(*data[d], kTen);
      const long sid = id(*data[d], kw, f1, 0, "SID");
      const bool generate = kw.find("GENERATE") != std::string::npos;
      std::vector<long> ids;
      for (std::size_t q = d + 1; q < data.size(); ++q) {
        const auto f = fields(*data[q], kTen);
        for (std::size_t r = 0; r < f.size(); ++r) {
          const long v = id(*data[q], kw, f, r, "ID");
          if (generate && r % 2 == 0) {
            const long e = id(*data[q], kw, f, r + 1, "ID");
            for (long x = v; v > 0 && x <= e; ++x) ids.push_back(x);
            ++r;
          } else if (v > 0) {
            ids.push_back(v);
          }
        }
      }
      if (kw.rfind("*SET_NODE", 0) == 0)
        deck.nodeSets["set_" + std::to_string(sid)] = ids;
      else if (kw.rfind("*SET_SHELL", 0) == 0)
        deck.elementSets["shell_set_" + std::to_string(sid)] = ids;
      else
        partSets[sid] = ids;
    } else if (base("*BOUNDARY_SPC_SET")) {
      for (; d < data.size(); ++d) {
        const long sid = id(*data[d], kw, fields(*data[d], kTen), 0, "NSID");
        deck.ignored.push_back(kw + " on set " + std::to_string(sid) +
                               " ignored: give boundary_conditions in the scene (the set is "
                               "available as NAME.set_" +
                               std::to_string(sid) + ")");
      }
    } else if (base("*BOUNDARY_SPC_NODE")) {
      std::string nodes;
      for (; d < data.size(); ++d) {
        if (!nodes.empty()) nodes += ' ';
        nodes += std::to_string(id(*data[d], kw, fields(*data[d], kTen), 0, "NID"));
      }
      deck.ignored.push_back(kw + " on nodes " + nodes +
                             " ignored: give boundary_conditions in the scene");
    } else if (base("*BOUNDARY") || base("*LOAD") || base("*INITIAL")) {
      deck.ignored.push_back(kw + " ignored: give it in the scene");
    } else if (base("*ELEMENT")) {
      deck.skipped[kw + " card(s)"] += static_cast<int>(data.size());
    } else if (base("*MAT")) {
      otherMaterials.insert(kw);
    }
  }
  if (!sawKeyword)
    throw Error(path, 1, "deck", "no keyword found, expected an LS-DYNA *KEYWORD deck");
  for (auto& [pid, part] : deck.parts) {
    auto s = sectionThickness.find(partSection[pid]);
    if (s != sectionThickness.end()) part.thickness = s->second.first;
  }
  for (const auto& [sid, pids] : partSets) {
    std::set<long> in(pids.begin(), pids.end());
    std::vector<long> ids;
    for (const auto& s : deck.shells)
      if (in.count(s.part)) ids.push_back(s.id);
    deck.elementSets["part_set_" + std::to_string(sid)] = ids;
  }
  for (const auto& m : otherMaterials)
    deck.skipped[m + " (unsupported material card; give the parts using it a scene material)"] += 1;
  return deck;
}

}  // namespace shiprk::mesher
