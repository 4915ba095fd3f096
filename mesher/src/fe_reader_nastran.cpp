// Nastran bulk-data reader (MSC/NX Nastran Quick Reference Guide): GRID, CQUAD4, CTRIA3,
// PSHELL, MAT1 (with MATS1 for a bilinear yield), SPC1 (its grids become a set), SPC, loads
// (reported, not applied), INCLUDE. Small field (8 columns), large field (name with '*',
// 16 columns, continuation lines starting with '*'), free field (commas); continuation lines
// start with '+' or '*' or have a blank first field. Lines before BEGIN BULK (executive and
// case control) are skipped when the deck has one; ENDDATA ends it.
#include <filesystem>
#include <set>

#include "fe_deck.hpp"
#include "shiprk/error.hpp"

namespace shiprk::mesher {

namespace {

namespace fs = std::filesystem;

void expand(const std::string& path, std::vector<DeckLine>& out, int depth, const DeckLine* from) {
  if (depth > 20) deckError(*from, "INCLUDE", "includes nest deeper than 20, expected no cycle");
  const std::vector<DeckLine> lines =
      readDeckLines(path, from ? from->file : "", from ? from->line : 0);
  for (const DeckLine& l : lines) {
    if (l.text.empty() || l.text[0] == '$' || trim(l.text).empty()) continue;
    if (upper(l.text).rfind("INCLUDE", 0) == 0) {
      std::string f = trim(l.text.substr(7));
      if (f.size() > 1 && (f.front() == '\'' || f.front() == '"')) f = f.substr(1, f.size() - 2);
      fs::path inc(f);
      if (inc.is_relative()) inc = fs::path(path).parent_path() / inc;
      expand(inc.string(), out, depth + 1, &l);
      continue;
    }
    out.push_back(l);
  }
}

struct Card {
  std::string name;                 ///< upper case, without '*'
  std::vector<std::string> fields;  ///< data fields 2, 3, ... of the card (field 1 is name)
  const DeckLine* line = nullptr;
};

bool isContinuation(const std::string& t) {
  if (t[0] == '+' || t[0] == '*' || t[0] == ',') return true;
  return t.find(',') == std::string::npos &&
         trim(t.substr(0, std::min<std::size_t>(8, t.size()))).empty();
}

/// Fields of one physical line: (name/continuation field, data fields).
std::pair<std::string, std::vector<std::string>> split(const std::string& t, bool& large) {
  if (t.find(',') != std::string::npos) {
    auto f = splitCommas(t);
    std::string first = f[0];
    f.erase(f.begin());
    if (f.size() > 8) f.resize(8);  // a 10th field is the continuation marker
    large = !first.empty() && first.back() == '*';
    return {first, f};
  }
  std::string first = trim(t.substr(0, std::min<std::size_t>(8, t.size())));
  // A large-field card's name ends with '*', its continuation lines start with '*'.
  large = !first.empty() && (first.back() == '*' || first.front() == '*');
  const int width = large ? 16 : 8, count = large ? 4 : 8;
  const std::string rest = t.size() > 8 ? t.substr(8) : "";
  return {first, splitFixed(rest, width, count)};
}

double num(const Card& c, std::size_t k, const char* what, double fallback = 0.0) {
  if (k >= c.fields.size() || c.fields[k].empty()) return fallback;
  double v = 0.0;
  if (!parseDeckNumber(c.fields[k], v))
    deckError(*c.line, c.name,
              std::string("field ") + what + " is '" + c.fields[k] + "', expected a number");
  return v;
}

long intField(const Card& c, std::size_t k, const char* what) {
  const double v = num(c, k, what);
  if (v != static_cast<double>(static_cast<long>(v)))
    deckError(*c.line, c.name,
              std::string("field ") + what + " is '" + c.fields[k] + "', expected an integer");
  return static_cast<long>(v);
}

}  // namespace

FeDeck readNastranDeck(const std::string& path) {
  FeDeck deck;
  deck.file = path;
  std::vector<DeckLine> lines;
  expand(path, lines, 0, nullptr);
  std::size_t begin = 0;
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (upper(trim(lines[k].text)).rfind("BEGIN BULK", 0) == 0) begin = k + 1;
  std::vector<Card> cards;
  for (std::size_t k = begin; k < lines.size(); ++k) {
    const DeckLine& l = lines[k];
    const std::string u = upper(trim(l.text));
    if (u.rfind("ENDDATA", 0) == 0) break;
    bool large = false;
    if (isContinuation(l.text)) {
      if (cards.empty()) deckError(l, "bulk data", "continuation line without a card");
      auto [first, f] = split(l.text, large);
      cards.back().fields.insert(cards.back().fields.end(), f.begin(), f.end());
      continue;
    }
    auto [first, f] = split(l.text, large);
    Card c;
    c.name = upper(first);
    if (!c.name.empty() && c.name.back() == '*') c.name.pop_back();
    c.fields = f;
    c.line = &l;
    cards.push_back(c);
  }
  // MATS1 yield data by material id, applied after all cards are read.
  std::map<long, std::pair<double, double>> mats1;  // MID → (H, LIMIT1)
  std::map<long, std::vector<long>> spc1;
  std::set<std::string> ignoredCards;
  for (const Card& c : cards) {
    const std::string& n = c.name;
    if (n == "GRID") {
      FeNode node;
      node.id = intField(c, 0, "ID");
      const long cp = intField(c, 1, "CP");
      if (cp != 0)
        deckError(*c.line, n,
                  "grid " + std::to_string(node.id) + " uses coordinate system CP=" +
                      std::to_string(cp) + ", expected the basic system (0 or blank)");
      node.x = {num(c, 2, "X1"), num(c, 3, "X2"), num(c, 4, "X3")};
      deck.nodes.push_back(node);
    } else if (n == "CQUAD4" || n == "CTRIA3") {
      FeShell s;
      s.count = n == "CQUAD4" ? 4 : 3;
      s.id = intField(c, 0, "EID");
      s.part = intField(c, 1, "PID");
      if (s.part == 0) s.part = s.id;  // PID defaults to EID
      for (int q = 0; q < s.count; ++q)
        s.nodes[static_cast<std::size_t>(q)] = intField(c, static_cast<std::size_t>(2 + q), "G");
      s.line = c.line->line;
      s.file = c.line->file;
      s.card = n;
      deck.shells.push_back(s);
    } else if (n == "PSHELL") {
      const long pid = intField(c, 0, "PID");
      FePart p;
      p.name = "part_" + std::to_string(pid);
      p.thickness = num(c, 2, "T");
      const long mid = intField(c, 1, "MID1");
      if (mid != 0) p.material = "MID_" + std::to_string(mid);
      p.line = c.line->line;
      p.file = c.line->file;
      deck.parts[pid] = p;
    } else if (n == "MAT1") {
      FeMaterial m;
      const long mid = intField(c, 0, "MID");
      m.name = "MID_" + std::to_string(mid);
      m.youngs = num(c, 1, "E");
      const double g = num(c, 2, "G");
      m.poisson = num(c, 3, "NU", g > 0.0 && m.youngs > 0.0 ? m.youngs / (2.0 * g) - 1.0 : 0.0);
      m.density = num(c, 4, "RHO");
      m.line = c.line->line;
      m.file = c.line->file;
      deck.materials[m.name] = m;
    } else if (n == "MATS1") {
      // MID TID TYPE H YF HR LIMIT1: H is the slope of stress against plastic strain.
      mats1[intField(c, 0, "MID")] = {num(c, 3, "H"), num(c, 6, "LIMIT1")};
      if (c.fields.size() > 1 && !c.fields[1].empty() && c.fields[1] != "0")
        deckError(*c.line, n,
                  "a stress-strain table (TID) is not supported, expected H and LIMIT1");
    } else if (n == "SPC1") {
      const long sid = intField(c, 0, "SID");
      auto& ids = spc1[sid];
      for (std::size_t k = 2; k < c.fields.size(); ++k) {
        if (upper(c.fields[k]) == "THRU" && !ids.empty() && k + 1 < c.fields.size()) {
          const long last = intField(c, k + 1, "G");
          for (long x = ids.back() + 1; x <= last; ++x) ids.push_back(x);
          ++k;
        } else if (!c.fields[k].empty()) {
          ids.push_back(intField(c, k, "G"));
        }
      }
    } else if (n == "SPC" || n == "SPCD" || n == "FORCE" || n == "MOMENT" || n == "PLOAD" ||
               n == "PLOAD2" || n == "PLOAD4" || n == "GRAV" || n == "LOAD" || n == "TLOAD1" ||
               n == "TLOAD2" || n == "TIC") {
      ignoredCards.insert(n);
    } else if (n.rfind("C", 0) == 0 && n != "CORD2R") {
      deck.skipped[n + " element(s)"] += 1;
    } else if (n == "CORD2R" || n == "CORD2C" || n == "CORD1R") {
      // Only needed when a GRID refers to it, which is refused above.
    }
  }
  for (auto& [mid, hl] : mats1) {
    auto it = deck.materials.find("MID_" + std::to_string(mid));
    if (it == deck.materials.end()) continue;
    FeMaterial& m = it->second;
    m.yield = hl.second;
    const double h = hl.first;  // plastic modulus → tangent modulus
    m.tangent = h > 0.0 && m.youngs > 0.0 ? m.youngs * h / (m.youngs + h) : 0.0;
  }
  for (const auto& [sid, ids] : spc1) {
    deck.nodeSets["spc_" + std::to_string(sid)] = ids;
    deck.ignored.push_back("SPC1 " + std::to_string(sid) +
                           " ignored: give boundary_conditions in the scene (its grids are "
                           "available as NAME.spc_" +
                           std::to_string(sid) + ")");
  }
  for (const auto& n : ignoredCards) deck.ignored.push_back(n + " ignored: give it in the scene");
  return deck;
}

}  // namespace shiprk::mesher
