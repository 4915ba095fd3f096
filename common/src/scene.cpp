// Scene parser: YAML (yaml-cpp 0.7) → shiprk::Scene, with every key declared once (type, unit,
// default) and every problem reported as "FILE:LINE: key: what is wrong, what is expected".
// The format is documented in docs/scene-format.md; keep the two in step (a test parses the
// documentation's example).
//
// Problems are collected per entry (one material, one geometry entry, ...) so that a user sees
// all of them at once, the way a starter pass should; within one entry the first problem stops
// that entry, because later checks would only echo it.
#include "shiprk/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/load_field.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {

namespace {

namespace fs = std::filesystem;
using YAML::Node;

/// An Error that remembers its line, so that collected problems can be sorted.
struct LocatedError : Error {
  int line;
  LocatedError(const std::string& file, int line_, const std::string& key, const std::string& what)
      : Error(file, line_, key, what), line(line_) {}
};

/// The largest thickness accepted for a shell part [m].
constexpr double kMaxShellThickness = 10.0;

int lineOf(const Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? 0 : m.line + 1;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub =
          prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// "did you mean 'x'? " when one option is close (typo distance), else "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& options) {
  std::string best;
  std::size_t bestD = std::numeric_limits<std::size_t>::max();
  for (const auto& o : options) {
    const std::size_t d = editDistance(word, o);
    if (d < bestD) bestD = d, best = o;
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (!best.empty() && bestD <= limit) return "did you mean '" + best + "'? ";
  // An abbreviation ("safety" for "safety_factor") is as telling as a typo.
  if (word.size() >= 4)
    for (const auto& o : options)
      if (o.compare(0, word.size(), word) == 0) return "did you mean '" + o + "'? ";
  return "";
}

std::string describe(const Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "the text '" + n.Scalar() + "'";
  if (n.IsSequence()) return n.size() == 0 ? "an empty list" : "a list";
  return n.size() == 0 ? "an empty map" : "a map";
}

bool isIdentifier(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// ---------------------------------------------------------------------------------------------
// Declarations of the keys of type-dependent entries: kind, unit and whether required.

enum class Kind {
  Number,       // any finite number
  Positive,     // > 0
  NonNegative,  // >= 0
  Count,        // integer >= 1
  Bool,
  Text,  // string; options restrict it
  Vec2,  // two numbers
  Vec3,  // three numbers
  List,  // any count of numbers
  File,  // path relative to the scene's folder, must exist
};

struct KeySpec {
  std::string name;
  Kind kind;
  std::string unit;  // "m", "Pa", "deg", "" ...
  bool required = false;
  std::vector<std::string> options = {};  // allowed texts / file extensions
  std::vector<double> fallback = {};      // default written into the ParamSet (empty: none)
};

struct GeometryType {
  std::string type;
  std::vector<KeySpec> keys;
  /// Parts it makes, named NAME.PART or NAME.PART_K. Empty and !open: a single component NAME.
  std::vector<std::string> parts;
  bool open = false;  ///< parts named by the file (CAD, .geo): any NAME.X is accepted
};

const std::vector<std::string> kProfiles = {"flat", "tee", "angle"};

std::vector<KeySpec> stiffenerKeys(const std::string& prefix = "") {
  return {{prefix + "stiffener_count", Kind::Count, ""},
          {prefix + "stiffener_spacing", Kind::Positive, "m"},
          {prefix + "web_height", Kind::Positive, "m"},
          {prefix + "flange_width", Kind::NonNegative, "m"},
          {prefix + "profile", Kind::Text, "", false, kProfiles}};
}

std::vector<KeySpec> frameKeys() {
  return {{"frame_count", Kind::Count, ""},
          {"frame_spacing", Kind::Positive, "m"},
          {"frame_web_height", Kind::Positive, "m"},
          {"frame_flange_width", Kind::NonNegative, "m"}};
}

template <class... V>
std::vector<KeySpec> concat(std::vector<KeySpec> a, const V&... rest) {
  (a.insert(a.end(), rest.begin(), rest.end()), ...);
  return a;
}

const std::vector<GeometryType>& geometryTypes() {
  static const std::vector<GeometryType> types = [] {
    const std::vector<std::string> axes = {"x", "y"};
    const std::vector<std::string> mirrors = {"none", "x", "y", "z"};
    const std::vector<std::string> cadExt = {".igs", ".iges", ".step", ".stp", ".brep"};
    std::vector<GeometryType> t;
    t.push_back({"plate",
                 {{"size", Kind::Vec2, "m", true},
                  {"origin", Kind::Vec3, "m"},
                  {"normal", Kind::Vec3, ""},
                  {"x_axis", Kind::Vec3, ""}},
                 {}});
    t.push_back({"cylindrical_panel",
                 {{"radius", Kind::Positive, "m", true},
                  {"length", Kind::Positive, "m", true},
                  {"angle_deg", Kind::Positive, "deg", true},
                  {"origin", Kind::Vec3, "m"},
                  {"axis", Kind::Vec3, ""},
                  {"crown", Kind::Vec3, ""}},
                 {}});
    t.push_back({"hemisphere",
                 {{"radius", Kind::Positive, "m", true},
                  {"hole_angle_deg", Kind::NonNegative, "deg"},
                  {"sector_deg", Kind::Positive, "deg"},
                  {"origin", Kind::Vec3, "m"},
                  {"axis", Kind::Vec3, ""}},
                 {}});
    t.push_back({"stiffened_panel",
                 concat({{"size", Kind::Vec2, "m", true},
                         {"origin", Kind::Vec3, "m"},
                         {"normal", Kind::Vec3, ""},
                         {"x_axis", Kind::Vec3, ""},
                         {"stiffener_direction", Kind::Text, "", false, axes},
                         {"stiffener_side", Kind::Text, "", false, {"above", "below"}}},
                        stiffenerKeys(), frameKeys()),
                 {"plate", "web", "flange", "frame_web", "frame_flange"}});
    t.push_back(
        {"box_girder",
         concat({{"length", Kind::Positive, "m", true},
                 {"breadth", Kind::Positive, "m", true},
                 {"depth", Kind::Positive, "m", true},
                 {"origin", Kind::Vec3, "m"}},
                stiffenerKeys(), frameKeys()),
         {"deck", "bottom", "side", "web", "flange", "frame", "frame_web", "frame_flange"}});
    t.push_back({"cabin",
                 concat({{"length", Kind::Positive, "m", true},
                         {"breadth", Kind::Positive, "m", true},
                         {"height", Kind::Positive, "m", true},
                         {"origin", Kind::Vec3, "m"},
                         {"defensive_bulkhead_offset", Kind::Positive, "m"},
                         {"watertight_bulkhead_offset", Kind::Positive, "m"},
                         {"deck_height", Kind::Positive, "m"}},
                        stiffenerKeys(), frameKeys()),
                 {"shell", "defensive_bulkhead", "watertight_bulkhead", "deck", "bottom",
                  "end_bulkhead", "web", "flange", "frame", "frame_web", "frame_flange"}});
    t.push_back(
        {"hull",
         concat(
             {{"form", Kind::Text, "", false, {"wigley", "series60", "dtmb5415", "kcs", "kvlcc2"}},
              {"file", Kind::File, "", false, cadExt},
              {"length", Kind::Positive, "m"},
              {"breadth", Kind::Positive, "m"},
              {"draught", Kind::Positive, "m"},
              {"depth", Kind::Positive, "m"},
              {"scale", Kind::Positive, ""},
              {"mirror", Kind::Text, "", false, mirrors},
              {"origin", Kind::Vec3, "m"},
              {"deck_heights", Kind::List, "m"},
              {"bulkhead_positions", Kind::List, "m"},
              {"girder_positions", Kind::List, "m"},
              {"offsets", Kind::File, "", false, {".csv"}},
              {"frame_positions", Kind::List, "m"},
              {"longitudinal_positions", Kind::List, "m"},
              {"stringer_heights", Kind::List, "m"},
              {"x_range", Kind::Vec2, "m"},
              {"heal", Kind::Bool, ""}},
             stiffenerKeys(), frameKeys()),
         {"shell", "bottom", "deck", "bulkhead", "frame", "girder", "stringer", "longitudinal",
          "web", "flange", "frame_web", "frame_flange"}});
    t.push_back({"geo",
                 {{"file", Kind::File, "", true, {".geo"}},
                  {"scale", Kind::Positive, ""},
                  {"translate", Kind::Vec3, "m"}},
                 {},
                 true});
    t.push_back({"cad",
                 {{"file", Kind::File, "", true, cadExt},
                  {"scale", Kind::Positive, ""},
                  {"units", Kind::Text, "", false, {"mm", "m"}},
                  {"mirror", Kind::Text, "", false, mirrors},
                  {"translate", Kind::Vec3, "m"},
                  {"heal", Kind::Bool, ""},
                  {"merge_tolerance", Kind::Positive, "m"}},
                 {},
                 true});
    // An FE shell deck: its parts name the components, its thicknesses and materials are
    // used unless the scene gives them by part (mesher/src/fe_mesh.cpp).
    t.push_back({"fe_mesh",
                 {{"file",
                   Kind::File,
                   "",
                   true,
                   {".k", ".key", ".dyn", ".inp", ".bdf", ".dat", ".nas", ".blk", ".msh"}},
                  {"format", Kind::Text, "", false, {"dyna", "abaqus", "nastran", "gmsh"}},
                  {"units",
                   Kind::Text,
                   "",
                   true,
                   {"m", "m-kg-s", "mm", "mm-t-s", "mm-kg-ms", "mm-g-ms", "mm-kg-s", "in-lbf-s"}}},
                 {},
                 true});
    return t;
  }();
  return types;
}

const GeometryType* findGeometryType(const std::string& type) {
  for (const auto& g : geometryTypes())
    if (g.type == type) return &g;
  return nullptr;
}

const std::vector<std::string> kRegionKeys = {"set", "components", "box"};

struct EntryType {
  std::string type;
  std::vector<KeySpec> keys;
  bool region = true;  ///< accepts set / components / box
  bool curve = false;  ///< accepts curve
};

const std::vector<EntryType>& boundaryTypes() {
  static const std::vector<EntryType> t = {
      {"simply_supported", {{"edge_direction", Kind::Vec3, ""}}},
      {"clamped", {}},
      {"symmetry", {{"normal", Kind::Vec3, "", true}}},
      {"fix", {}},  // dofs is parsed on its own (a list of names)
      {"prescribed_velocity", {{"velocity", Kind::Vec3, "m/s", true}}, true, true},
  };
  return t;
}

const std::vector<EntryType>& loadTypes() {
  static const std::vector<EntryType> t = {
      // p = magnitude · g(X, t) · curve(t); g an expression or a CSV table (docs/loads.md §2.1).
      // magnitude is required unless expression or table is given (then it defaults to 1).
      {"pressure",
       {{"magnitude", Kind::Number, "Pa"},
        {"follower", Kind::Bool, "", false, {}, {1.0}},
        {"expression", Kind::Text, ""},
        {"table", Kind::File, "", false, {".csv"}},
        {"table_axes", Kind::Text, "", false, {"x", "y", "z", "xy", "xz", "yx", "yz", "zx", "zy"}}},
       true,
       true},
      {"point_force",
       {{"position", Kind::Vec3, "m", true}, {"force", Kind::Vec3, "N", true}},
       false,
       true},
      {"gravity",
       {{"acceleration", Kind::Vec3, "m/s^2", false, {}, {0.0, 0.0, -9.81}}},
       true,
       true},
      // Seed Eq. 70: p = peak · exp(−t/decay) · (W^{1/3}/|x − x_c|)^exponent.
      {"cabin_blast",
       {{"charge_position", Kind::Vec3, "m", false, {}, {0.7, 0.25, 0.75}},
        {"charge_mass", Kind::Positive, "kg", false, {}, {0.02}},
        {"peak_pressure", Kind::Positive, "Pa", false, {}, {44.1e6}},
        {"decay_time", Kind::Positive, "s", false, {}, {2.84e-5}},
        {"exponent", Kind::Positive, "", false, {}, {1.51}}}},
      {"underwater_shock",
       {{"charge_mass", Kind::Positive, "kg", true},
        {"charge_position", Kind::Vec3, "m", true},
        {"waterline", Kind::Number, "m"},
        {"fsi", Kind::Bool, "", false, {}, {0.0}},
        {"cavitation", Kind::Bool, "", false, {}, {1.0}},
        {"sound_speed", Kind::Positive, "m/s", false, {}, {1500.0}},
        {"water_density", Kind::Positive, "kg/m^3", false, {}, {1025.0}},
        {"charge_density", Kind::Positive, "kg/m^3", false, {}, {1600.0}},
        {"near_field", Kind::Text, "", false, {"extend"}}}},
  };
  return t;
}

const std::vector<std::string> kFields = {"displacement",   "velocity", "fiber",
                                          "plastic_strain", "mises",    "thickness_strain"};
const std::vector<std::string> kDofs = {"ux", "uy", "uz", "rx", "ry", "rz"};

std::vector<std::string> typeNames(const std::vector<EntryType>& t) {
  std::vector<std::string> v;
  for (const auto& e : t) v.push_back(e.type);
  return v;
}

const EntryType* findType(const std::vector<EntryType>& t, const std::string& type) {
  for (const auto& e : t)
    if (e.type == type) return &e;
  return nullptr;
}

std::vector<std::string> builtinNames() {
  return {"normal_steel", "low_alloy_steel", "aluminium_6061_t6"};
}

// ---------------------------------------------------------------------------------------------

struct Entry {
  std::string key;
  Node value;
  int line;
};

/// The keys of one YAML map, checked for duplicates and unknown keys.
struct MapView {
  std::string path;  ///< dotted path of the map, for messages ("materials.al")
  int line = 0;
  std::vector<Entry> entries;

  const Entry* find(const std::string& k) const {
    for (const auto& e : entries)
      if (e.key == k) return &e;
    return nullptr;
  }
  std::string keyPath(const std::string& k) const { return path.empty() ? k : path + "." + k; }
};

class Parser {
 public:
  Parser(const std::string& file, Scene& scene, const std::string& fileDir = {})
      : file_(file), scene_(scene) {
    dir_ = !fileDir.empty() ? fs::path(fileDir)
           : file.empty()   ? fs::current_path()
                            : fs::path(file).parent_path();
  }

  void parse(const Node& root);

 private:
  std::string file_;
  fs::path dir_;
  Scene& scene_;
  std::vector<std::pair<int, std::string>> problems_;
  std::set<std::string> brokenMaterials_;  // defined, but with an error already reported
  std::set<std::string> brokenGeometry_;
  std::map<std::string, const GeometryType*> geometryNames_;
  std::map<std::string, int> geometryLines_;

  [[noreturn]] void fail(int line, const std::string& key, const std::string& what) const {
    throw LocatedError(file_, line, key, what);
  }
  void warn(int line, const std::string& key, const std::string& what) {
    scene_.warnings.push_back(Error::format(file_, line, key, "warning: " + what));
  }
  template <class F>
  void guard(F&& f) {
    try {
      f();
    } catch (const LocatedError& e) {
      problems_.emplace_back(e.line, e.what());
    } catch (const Error& e) {
      problems_.emplace_back(std::numeric_limits<int>::max(), e.what());
    }
  }

  MapView view(const Node& n, int line, const std::string& path,
               const std::vector<std::string>& allowed, const std::string& what,
               const std::string& duplicateWhat = "duplicate key") const;

  // --- values -------------------------------------------------------------------------------
  double number(const Node& v, int line, const std::string& key, const std::string& unit) const;
  double number(const Entry& e, const MapView& m, const std::string& unit = "") const {
    return number(e.value, e.line, m.keyPath(e.key), unit);
  }
  double positive(const Entry& e, const MapView& m, const std::string& unit = "") const {
    const double x = number(e, m, unit);
    if (!(x > 0.0))
      fail(e.line, m.keyPath(e.key), "must be positive, got " + fmt(x) + unitText(unit));
    return x;
  }
  double nonNegative(const Entry& e, const MapView& m, const std::string& unit = "") const {
    const double x = number(e, m, unit);
    if (x < 0.0)
      fail(e.line, m.keyPath(e.key), "must not be negative, got " + fmt(x) + unitText(unit));
    return x;
  }
  int integer(const Entry& e, const MapView& m) const {
    const double x = number(e, m);
    if (x != std::floor(x) || std::abs(x) > 1e9)
      fail(e.line, m.keyPath(e.key), "expected a whole number, got " + fmt(x));
    return static_cast<int>(x);
  }
  bool boolean(const Entry& e, const MapView& m) const;
  std::string text(const Node& v, int line, const std::string& key) const;
  std::string text(const Entry& e, const MapView& m) const {
    return text(e.value, e.line, m.keyPath(e.key));
  }
  std::vector<double> numbers(const Node& v, int line, const std::string& key, std::size_t n,
                              const std::string& unit) const;
  Vec3 vec3(const Node& v, int line, const std::string& key, const std::string& unit) const {
    const auto x = numbers(v, line, key, 3, unit);
    return {x[0], x[1], x[2]};
  }
  Vec3 vec3(const Entry& e, const MapView& m, const std::string& unit = "") const {
    return vec3(e.value, e.line, m.keyPath(e.key), unit);
  }
  Vec3 direction(const Entry& e, const MapView& m) const {
    Vec3 d = vec3(e, m);
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.0)) fail(e.line, m.keyPath(e.key), "is the zero vector, expected a direction");
    for (double& c : d) c /= len;
    return d;
  }
  static std::string fmt(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }
  static std::string unitText(const std::string& unit) { return unit.empty() ? "" : " " + unit; }

  void readParam(const KeySpec& spec, const Entry& e, const MapView& m, ParamSet& p) const;
  void fillParams(const std::vector<KeySpec>& specs, const MapView& m, ParamSet& p) const;
  std::string resolveFile(const Entry& e, const MapView& m,
                          const std::vector<std::string>& extensions) const;

  // --- sections ------------------------------------------------------------------------------
  void parseMaterials(const Entry& section);
  Material parseMaterial(const std::string& name, const Node& n, int line);
  void readMaterialKey(const MaterialKey& k, const Entry& e, const MapView& m, Material& mat,
                       bool failureKey);
  void parseFailure(Material& mat, const MapView& m);
  void checkMaterialUnits(const Material& m, const MapView& v);
  std::string materialReference(const Node& v, int line, const std::string& key);
  void parseGeometry(const Entry& section);
  void parseGeometryEntry(const Node& n, std::size_t index);
  void componentReference(const std::string& ref, int line, const std::string& key) const;
  Region parseRegion(const MapView& m) const;
  TimeCurve parseCurve(const Entry& e, const MapView& m) const;
  void parseResolution(const Entry& section);
  void parseBoundaries(const Entry& section);
  void parseLoads(const Entry& section);
  void checkPressureField(const MapView& m, ParamSet& p) const;
  void parseInitial(const Entry& section);
  void parseOutput(const Entry& section);
  void parseSolver(const Entry& section);
  void crossChecks();

  std::vector<Node> list(const Entry& section, const std::string& what) const {
    if (section.value.IsNull()) return {};
    if (!section.value.IsSequence())
      fail(section.line, section.key,
           "expected a list of " + what + " (lines starting with '- '), got " +
               describe(section.value));
    std::vector<Node> v;
    for (const auto& x : section.value) v.push_back(x);
    return v;
  }
};

MapView Parser::view(const Node& n, int line, const std::string& path,
                     const std::vector<std::string>& allowed, const std::string& what,
                     const std::string& duplicateWhat) const {
  MapView m;
  m.path = path;
  m.line = lineOf(n) > 0 ? lineOf(n) : line;
  if (!n.IsMap())
    fail(m.line, path, "expected " + what + " (a map of key: value), got " + describe(n));
  for (auto it = n.begin(); it != n.end(); ++it) {
    const int kl = lineOf(it->first);
    if (!it->first.IsScalar())
      fail(kl, path, "a key must be a plain name, got " + describe(it->first));
    const std::string key = it->first.Scalar();
    if (const Entry* first = m.find(key))
      fail(kl, m.keyPath(key),
           duplicateWhat + " (first given on line " + std::to_string(first->line) +
               "), expected each name once");
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      fail(kl, m.keyPath(key),
           "unknown key, " + didYouMean(key, allowed) + "expected one of: " + join(allowed));
    m.entries.push_back({key, it->second, kl});
  }
  return m;
}

double Parser::number(const Node& v, int line, const std::string& key,
                      const std::string& unit) const {
  const std::string expected = "expected a number" + (unit.empty() ? "" : " in " + unit);
  if (!v.IsScalar()) fail(line, key, expected + ", got " + describe(v));
  const std::string& s = v.Scalar();
  double x = 0.0;
  bool ok = true;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    ok = false;
  }
  if (!ok) {
    // "210GPa", "6.35 mm": a number followed by a unit the parser will not convert.
    std::size_t used = 0;
    bool leadingNumber = false;
    try {
      std::stod(s, &used);
      leadingNumber = used > 0 && used < s.size();
    } catch (const std::exception&) {
    }
    if (leadingNumber)
      fail(line, key,
           "units cannot be written after the value ('" + s + "'), " + expected +
               " (SI units, e.g. 210e9 for 210 GPa)");
    fail(line, key, expected + ", got " + describe(v));
  }
  if (!std::isfinite(x)) fail(line, key, expected + " that is finite, got '" + s + "'");
  return x;
}

bool Parser::boolean(const Entry& e, const MapView& m) const {
  if (e.value.IsScalar()) {
    try {
      return e.value.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  fail(e.line, m.keyPath(e.key), "expected true or false, got " + describe(e.value));
}

std::string Parser::text(const Node& v, int line, const std::string& key) const {
  if (!v.IsScalar() || v.Scalar().empty()) fail(line, key, "expected a name, got " + describe(v));
  return v.Scalar();
}

std::vector<double> Parser::numbers(const Node& v, int line, const std::string& key, std::size_t n,
                                    const std::string& unit) const {
  const std::string expected =
      n ? "expected a list of " + std::to_string(n) + " numbers" : "expected a list of numbers";
  if (!v.IsSequence()) fail(line, key, expected + " ([a, b, ...]), got " + describe(v));
  if (n && v.size() != n) fail(line, key, expected + ", got " + std::to_string(v.size()));
  std::vector<double> x;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const int l = lineOf(v[i]) > 0 ? lineOf(v[i]) : line;
    x.push_back(number(v[i], l, key + "[" + std::to_string(i) + "]", unit));
  }
  return x;
}

void Parser::readParam(const KeySpec& spec, const Entry& e, const MapView& m, ParamSet& p) const {
  const std::string key = m.keyPath(e.key);
  p.lines[spec.name] = e.line;
  switch (spec.kind) {
    case Kind::Number:
      p.numbers[spec.name] = number(e, m, spec.unit);
      break;
    case Kind::Positive:
      p.numbers[spec.name] = positive(e, m, spec.unit);
      break;
    case Kind::NonNegative:
      p.numbers[spec.name] = nonNegative(e, m, spec.unit);
      break;
    case Kind::Count: {
      const int c = integer(e, m);
      if (c < 1) fail(e.line, key, "expected a count of at least 1, got " + std::to_string(c));
      p.numbers[spec.name] = c;
      break;
    }
    case Kind::Bool:
      p.numbers[spec.name] = boolean(e, m) ? 1.0 : 0.0;
      break;
    case Kind::Text: {
      const std::string s = text(e, m);
      if (!spec.options.empty() &&
          std::find(spec.options.begin(), spec.options.end(), s) == spec.options.end())
        fail(e.line, key,
             "unknown value '" + s + "', " + didYouMean(s, spec.options) +
                 "expected one of: " + join(spec.options));
      p.strings[spec.name] = s;
      break;
    }
    case Kind::Vec2:
    case Kind::Vec3:
    case Kind::List: {
      const std::size_t n = spec.kind == Kind::Vec2 ? 2 : spec.kind == Kind::Vec3 ? 3 : 0;
      p.vectors[spec.name] = numbers(e.value, e.line, key, n, spec.unit);
      if (spec.name == "size")
        for (double x : p.vectors[spec.name])
          if (!(x > 0.0)) fail(e.line, key, "sizes must be positive, got " + fmt(x) + " m");
      break;
    }
    case Kind::File:
      p.strings[spec.name] = resolveFile(e, m, spec.options);
      break;
  }
}

void Parser::fillParams(const std::vector<KeySpec>& specs, const MapView& m, ParamSet& p) const {
  for (const auto& spec : specs) {
    if (const Entry* e = m.find(spec.name)) {
      readParam(spec, *e, m, p);
    } else if (spec.required) {
      fail(m.line, m.keyPath(spec.name),
           "missing required key for a " + p.type + " entry, expected " +
               (spec.kind == Kind::Vec3   ? "three numbers"
                : spec.kind == Kind::Vec2 ? "two numbers"
                : spec.kind == Kind::File ? "a file name"
                                          : "a number") +
               (spec.unit.empty() ? "" : " in " + spec.unit));
    } else if (!spec.fallback.empty()) {
      // Defaults are written in so that the solver reads one resolved value.
      if (spec.kind == Kind::Vec3 || spec.kind == Kind::Vec2 || spec.kind == Kind::List)
        p.vectors[spec.name] = spec.fallback;
      else
        p.numbers[spec.name] = spec.fallback[0];
    }
  }
}

std::string Parser::resolveFile(const Entry& e, const MapView& m,
                                const std::vector<std::string>& extensions) const {
  const std::string name = text(e, m);
  fs::path p(name);
  if (p.is_relative()) p = dir_ / p;
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (!extensions.empty() &&
      std::find(extensions.begin(), extensions.end(), ext) == extensions.end())
    fail(e.line, m.keyPath(e.key),
         "'" + name + "' has an unsupported extension, expected one of: " + join(extensions));
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    fail(e.line, m.keyPath(e.key),
         "file not found: '" + name + "' (looked for " + p.lexically_normal().string() +
             "), expected a path relative to the scene file's folder");
  return fs::weakly_canonical(p, ec).string();
}

// ---------------------------------------------------------------------------------------------

void Parser::parse(const Node& root) {
  if (!root.IsDefined() || root.IsNull())
    fail(1, "", "the scene is empty, expected a map with at least geometry, resolution and solver");
  const std::vector<std::string> sections = {
      "title", "materials",          "geometry", "resolution", "boundary_conditions",
      "loads", "initial_conditions", "output",   "solver"};
  // Unknown sections are collected like every other problem, so that one misspelt section does
  // not hide the errors inside the others.
  const MapView top = view(root, 1, "", {}, "a scene", "duplicate section");
  for (const auto& e : top.entries)
    if (std::find(sections.begin(), sections.end(), e.key) == sections.end())
      guard([&] {
        fail(e.line, e.key,
             "unknown section, " + didYouMean(e.key, sections) +
                 "expected one of: " + join(sections));
      });
  if (const Entry* e = top.find("title")) guard([&] { scene_.title = text(*e, top); });
  if (const Entry* e = top.find("materials")) guard([&] { parseMaterials(*e); });
  for (const std::string req : {"geometry", "resolution", "solver"})
    if (!top.find(req))
      guard([&] {
        fail(1, req,
             "missing required section, expected " +
                 std::string(req == "geometry"     ? "a list of geometry entries"
                             : req == "resolution" ? "a map with at least spacing"
                                                   : "a map with at least end_time"));
      });
  if (const Entry* e = top.find("geometry")) guard([&] { parseGeometry(*e); });
  if (const Entry* e = top.find("resolution")) guard([&] { parseResolution(*e); });
  if (const Entry* e = top.find("boundary_conditions")) guard([&] { parseBoundaries(*e); });
  if (const Entry* e = top.find("loads")) guard([&] { parseLoads(*e); });
  if (const Entry* e = top.find("initial_conditions")) guard([&] { parseInitial(*e); });
  if (const Entry* e = top.find("output")) guard([&] { parseOutput(*e); });
  if (const Entry* e = top.find("solver")) guard([&] { parseSolver(*e); });
  if (problems_.empty()) crossChecks();

  if (!problems_.empty()) {
    std::stable_sort(problems_.begin(), problems_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string msg;
    for (const auto& [line, m] : problems_) msg += (msg.empty() ? "" : "\n") + m;
    throw Error(msg);
  }
}

// --- materials -------------------------------------------------------------------------------

void Parser::parseMaterials(const Entry& section) {
  const MapView mats = view(section.value, section.line, "materials", {},
                            "a map of materials by name", "duplicate material name");
  for (const auto& e : mats.entries) {
    guard([&] {
      if (!isIdentifier(e.key))
        fail(e.line, "materials." + e.key,
             "a material name may hold letters, digits, '_' and '-' only");
      scene_.materials[e.key] = parseMaterial(e.key, e.value, e.line);
    });
    if (!scene_.materials.count(e.key)) brokenMaterials_.insert(e.key);
  }
}

Material Parser::parseMaterial(const std::string& name, const Node& n, int line) {
  const std::string path = "materials." + name;
  // The model (type:, else the base's, else j2) decides which keys are allowed, so it is read
  // before the keys are checked.
  Material mat;
  bool based = false;
  const Node typeNode = n.IsMap() ? n["type"] : Node();
  const Node baseNode = n.IsMap() ? n["base"] : Node();
  if (baseNode) {
    const int bl = lineOf(baseNode) > 0 ? lineOf(baseNode) : line;
    const std::string base = text(baseNode, bl, path + ".base");
    if (auto b = builtinMaterial(base)) {
      mat = *b;
    } else if (scene_.materials.count(base)) {
      mat = scene_.materials.at(base);
    } else {
      std::vector<std::string> names = builtinNames();
      for (const auto& [k, v] : scene_.materials) names.push_back(k);
      names.insert(names.end(), brokenMaterials_.begin(), brokenMaterials_.end());
      fail(bl, path + ".base",
           "unknown material '" + base + "', " + didYouMean(base, names) +
               "expected a built-in material (" + join(builtinNames()) + ") or one defined above");
    }
    based = true;
  }
  std::vector<std::string> typeNames;
  for (const MaterialModel* mm : materialModels()) typeNames.push_back(mm->type());
  if (typeNode) {
    const int tl = lineOf(typeNode) > 0 ? lineOf(typeNode) : line;
    const std::string type = text(typeNode, tl, path + ".type");
    if (!findMaterialModel(type))
      fail(tl, path + ".type",
           "unknown material type '" + type + "', " + didYouMean(type, typeNames) +
               "expected one of " + join(typeNames) + " (docs/material.md)");
    if (type != mat.type) {
      mat.type = type;
      mat.parameters.clear();  // the base's model parameters belong to its own model
    }
  }
  const MaterialModel& model = *findMaterialModel(mat.type);
  std::vector<std::string> allowed = {"base",    "type",           "E",       "nu",
                                      "density", "failure_strain", "failure", "shear_correction"};
  for (const MaterialKey& k : model.keys()) allowed.push_back(k.name);
  const MapView m = view(n, line, path, allowed, "a material");
  mat.name = name;
  struct Req {
    const char* key;
    const char* what;
  };
  for (const Req r : {Req{"E", "Young's modulus E in Pa"}, Req{"nu", "Poisson's ratio nu"},
                      Req{"density", "the density in kg/m^3"}})
    if (!based && !m.find(r.key))
      fail(m.line, m.keyPath(r.key),
           std::string("missing required key, expected ") + r.what + " (or base: a built-in)");
  if (const Entry* e = m.find("E")) mat.youngsModulus = positive(*e, m, "Pa");
  if (const Entry* e = m.find("nu")) {
    mat.poissonRatio = number(*e, m);
    if (!(mat.poissonRatio > -1.0 && mat.poissonRatio < 0.5))
      fail(e->line, m.keyPath("nu"),
           "Poisson's ratio " + fmt(mat.poissonRatio) + " is outside (-1, 0.5), expected e.g. 0.3");
  }
  if (const Entry* e = m.find("density")) mat.density = positive(*e, m, "kg/m^3");
  if (const Entry* e = m.find("shear_correction")) {
    mat.shearCorrection = positive(*e, m);
    if (mat.shearCorrection > 1.0)
      fail(e->line, m.keyPath("shear_correction"),
           "must be in (0, 1], got " + fmt(mat.shearCorrection) + ", expected 5/6 = 0.8333");
  }
  // The model's own keys, as its description says (shiprk/material_model.hpp).
  for (const MaterialKey& k : model.keys()) {
    const Entry* e = m.find(k.name);
    if (!e) {
      if (k.required && !(k.member ? false : mat.parameters.count(k.name)))
        fail(m.line, m.keyPath(k.name),
             "missing required key for a '" + mat.type + "' material, expected " + k.doc);
      continue;
    }
    readMaterialKey(k, *e, m, mat, false);
  }
  parseFailure(mat, m);
  const Entry* ys = m.find("yield_stress");
  if (!mat.isElastic() && mat.yieldStress > mat.youngsModulus)
    fail(ys ? ys->line : m.line, m.keyPath("yield_stress"),
         "yield stress " + fmt(mat.yieldStress) + " Pa exceeds Young's modulus " +
             fmt(mat.youngsModulus) + " Pa, expected both in Pa (yield_stress << E)");
  checkMaterialUnits(mat, m);
  // The model's and the criterion's own checks (curve shapes, parameter ranges).
  try {
    validateMaterialModel(mat);
  } catch (const Error& err) {
    fail(m.line, path, err.what());
  }
  return mat;
}

void Parser::readMaterialKey(const MaterialKey& k, const Entry& e, const MapView& m, Material& mat,
                             bool failureKey) {
  const auto store = [&](double x) {
    if (k.member)
      mat.*k.member = x;
    else if (failureKey)
      mat.failureParameters[k.name] = x;
    else
      mat.parameters[k.name] = {x};
  };
  switch (k.kind) {
    case MaterialKeyKind::kPositive:
      store(positive(e, m, k.unit));
      break;
    case MaterialKeyKind::kNonNegative:
      store(nonNegative(e, m, k.unit));
      break;
    case MaterialKeyKind::kCowperSymonds:
      if (e.value.IsScalar() && (e.value.Scalar() == "none" || e.value.Scalar() == "off")) {
        mat.cowperSymondsC = mat.cowperSymondsP = 0.0;
      } else {
        const MapView cs = view(e.value, e.line, m.keyPath(k.name), {"C", "p"},
                                "a map {C: 1/s, p: exponent} or none");
        for (const char* c : {"C", "p"})
          if (!cs.find(c))
            fail(cs.line, cs.keyPath(c),
                 std::string("missing required key, expected ") +
                     (c[0] == 'C' ? "C in 1/s (e.g. 40.4)" : "the exponent p (e.g. 5)"));
        mat.cowperSymondsC = positive(*cs.find("C"), cs, "1/s");
        mat.cowperSymondsP = positive(*cs.find("p"), cs);
      }
      break;
    case MaterialKeyKind::kCurve: {
      const std::string key = m.keyPath(k.name);
      if (!e.value.IsSequence() || e.value.size() == 0)
        fail(e.line, key,
             "expected a list of [x, y] pairs (" + k.doc + "), got " + describe(e.value));
      std::vector<double> flat;
      for (std::size_t i = 0; i < e.value.size(); ++i) {
        const int l = lineOf(e.value[i]) > 0 ? lineOf(e.value[i]) : e.line;
        const auto xy = numbers(e.value[i], l, key + "[" + std::to_string(i) + "]", 2, k.unit);
        if (i > 0 && !(xy[0] > flat[flat.size() - 2]))
          fail(l, key + "[" + std::to_string(i) + "]",
               "x = " + fmt(xy[0]) + " does not increase, expected strictly increasing x (" +
                   k.doc + ")");
        flat.insert(flat.end(), xy.begin(), xy.end());
      }
      mat.parameters[k.name] = flat;
      break;
    }
  }
}

void Parser::parseFailure(Material& mat, const MapView& m) {
  const Entry* fs = m.find("failure_strain");
  const Entry* fb = m.find("failure");
  if (fs && fb)
    fail(fb->line, m.keyPath("failure"),
         "both failure_strain and failure are given, expected one (failure_strain: X is "
         "failure: {type: plastic_strain, strain: X})");
  if (fs) {  // today's spelling: the plastic_strain criterion (0 = none)
    mat.failureStrain = nonNegative(*fs, m);
    mat.failure.clear();
    mat.failureParameters.clear();
    return;
  }
  if (!fb) return;
  std::vector<std::string> names;
  for (const FailureCriterion* c : failureCriteria()) names.push_back(c->type());
  mat.failureParameters.clear();
  mat.failureStrain = 0.0;
  if (fb->value.IsScalar() && (fb->value.Scalar() == "none" || fb->value.Scalar() == "off")) {
    mat.failure = "none";
    return;
  }
  const Node typeNode = fb->value.IsMap() ? fb->value["type"] : Node();
  if (!typeNode)
    fail(fb->line, m.keyPath("failure"),
         "expected a map {type: " + join(names) + ", ...} or none, got " + describe(fb->value));
  const int tl = lineOf(typeNode) > 0 ? lineOf(typeNode) : fb->line;
  const std::string type = text(typeNode, tl, m.keyPath("failure") + ".type");
  const FailureCriterion* c = findFailureCriterion(type);
  if (!c)
    fail(tl, m.keyPath("failure") + ".type",
         "unknown failure type '" + type + "', " + didYouMean(type, names) + "expected one of " +
             join(names) + " (docs/material.md)");
  std::vector<std::string> allowed = {"type"};
  for (const MaterialKey& k : c->keys()) allowed.push_back(k.name);
  const MapView f = view(fb->value, fb->line, m.keyPath("failure"), allowed, "a failure criterion");
  mat.failure = type;
  for (const MaterialKey& k : c->keys()) {
    const Entry* e = f.find(k.name);
    if (!e) {
      if (k.required)
        fail(f.line, f.keyPath(k.name),
             "missing required key for failure type '" + type + "', expected " + k.doc);
      if (!k.member) mat.failureParameters[k.name] = k.defaultValue;
      continue;
    }
    readMaterialKey(k, *e, f, mat, true);
  }
  // Every failed point has reached this plastic strain: the post stage's damage threshold.
  mat.failureStrain = c->threshold(mat);
}

void Parser::checkMaterialUnits(const Material& mat, const MapView& m) {
  const Entry* eE = m.find("E");
  const Entry* eRho = m.find("density");
  const int lE = eE ? eE->line : m.line;
  if (mat.youngsModulus < 1e6 && mat.density > 100.0)
    warn(lE, m.keyPath("E"),
         "E = " + fmt(mat.youngsModulus) + " Pa is tiny for a material of density " +
             fmt(mat.density) + " kg/m^3: it looks like GPa (or MPa) were meant; E is in Pa, " +
             "e.g. 210e9 for steel");
  if (mat.density < 100.0 && mat.youngsModulus > 1e9)
    warn(eRho ? eRho->line : m.line, m.keyPath("density"),
         "density " + fmt(mat.density) + " kg/m^3 is very low for E = " + fmt(mat.youngsModulus) +
             " Pa: it looks like g/cm^3 or t/m^3 were meant; density "
             "is in kg/m^3, e.g. 7800 for steel");
  if (!mat.isElastic() && mat.yieldStress < 1e4 && mat.youngsModulus > 1e9) {
    const Entry* ys = m.find("yield_stress");
    warn(ys ? ys->line : m.line, m.keyPath("yield_stress"),
         "yield stress " + fmt(mat.yieldStress) + " Pa is tiny for E = " + fmt(mat.youngsModulus) +
             " Pa: it looks like MPa were meant; stresses are in Pa");
  }
}

std::string Parser::materialReference(const Node& v, int line, const std::string& key) {
  const std::string name = text(v, line, key);
  if (scene_.materials.count(name) || brokenMaterials_.count(name)) return name;
  if (auto b = builtinMaterial(name)) {
    scene_.materials[name] = *b;  // a built-in named directly needs no materials: entry
    return name;
  }
  std::vector<std::string> names = builtinNames();
  for (const auto& [k, m] : scene_.materials) names.push_back(k);
  names.insert(names.end(), brokenMaterials_.begin(), brokenMaterials_.end());
  fail(line, key,
       "unknown material '" + name + "', " + didYouMean(name, names) +
           "expected a name defined under materials: or a built-in (" + join(builtinNames()) + ")");
}

// --- geometry --------------------------------------------------------------------------------

void Parser::parseGeometry(const Entry& section) {
  const auto entries = list(section, "geometry entries");
  if (entries.empty())
    fail(section.line, "geometry",
         "no geometry given, expected at least one entry (- type: plate ...)");
  for (std::size_t i = 0; i < entries.size(); ++i)
    guard([&] { parseGeometryEntry(entries[i], i); });
}

void Parser::parseGeometryEntry(const Node& n, std::size_t index) {
  std::string path = "geometry[" + std::to_string(index) + "]";
  const int line = lineOf(n);
  if (!n.IsMap())
    fail(line, path, "expected a geometry entry (a map with type:), got " + describe(n));
  // Name and type first, so that later messages can say which entry.
  std::vector<std::string> typeList;
  for (const auto& g : geometryTypes()) typeList.push_back(g.type);
  std::string name, type;
  int typeLine = line;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    if (it->first.Scalar() == "name") name = text(it->second, lineOf(it->first), path + ".name");
    if (it->first.Scalar() == "type") {
      typeLine = lineOf(it->first);
      type = text(it->second, typeLine, path + ".type");
    }
  }
  if (type.empty())
    fail(line, path + ".type", "missing required key, expected one of: " + join(typeList));
  const GeometryType* g = findGeometryType(type);
  if (!g)
    fail(typeLine, path + ".type",
         "unknown geometry type '" + type + "', " + didYouMean(type, typeList) +
             "expected one of: " + join(typeList));
  if (name.empty()) name = type;
  if (!isIdentifier(name))
    fail(line, path + ".name",
         "'" + name +
             "' is not a valid name, expected letters, digits, '_' and '-' only ('.' "
             "separates the parts a generator makes)");
  if (geometryLines_.count(name))
    fail(line, path + ".name",
         "duplicate geometry name '" + name + "' (first on line " +
             std::to_string(geometryLines_.at(name)) + "), expected unique names" +
             (n["name"] ? "" : "; give this entry a name:"));
  geometryLines_[name] = line;
  geometryNames_[name] = g;
  path = "geometry." + name;

  std::vector<std::string> allowed = {"type", "name", "material", "thickness"};
  for (const auto& k : g->keys) allowed.push_back(k.name);
  const MapView m = [&] {
    try {
      return view(n, line, path, allowed, "a geometry entry");
    } catch (...) {
      brokenGeometry_.insert(name);
      throw;
    }
  }();
  brokenGeometry_.insert(name);  // until it parses completely

  GeometrySpec spec;
  spec.name = name;
  spec.params.type = type;
  spec.params.file = file_;
  spec.params.line = line;
  fillParams(g->keys, m, spec.params);
  if (type == "hull" && !m.find("form") && !m.find("file"))
    fail(m.line, path + ".form",
         "missing required key, expected form: (wigley, series60, dtmb5415, kcs, kvlcc2) or file:");

  // Part maps: "thickness: {plate: 0.01, web: 0.008}" and "material: {default: steel, web: hts}".
  std::vector<std::string> partKeys = g->parts;
  partKeys.push_back("default");
  const bool parted = !g->parts.empty() || g->open;
  auto partMap = [&](const Entry& e, const std::string& what) {
    if (!parted)
      fail(e.line, m.keyPath(e.key),
           "a " + type + " makes a single component, expected one " + what + ", got a map");
    return view(e.value, e.line, m.keyPath(e.key), g->open ? std::vector<std::string>{} : partKeys,
                "a map of " + what + " by part");
  };

  // An FE deck carries its parts' thicknesses and materials; the scene may override them.
  const bool fromDeck = type == "fe_mesh";
  const Entry* th = m.find("thickness");
  if (!th && !fromDeck)
    fail(m.line, path + ".thickness",
         "missing required key, expected the shell thickness in m" +
             std::string(parted ? " (or a map by part: default, " + join(g->parts) + ")" : ""));
  auto checkThickness = [&](double h, int l, const std::string& key) {
    if (!(h > 0.0)) fail(l, key, "thickness must be positive, got " + fmt(h) + " m");
    // A plate thicker than a few metres is not a shell at any scale of a ship; letting it through
    // only moves the failure to a later, unrelated message (the stable step or a boundary set).
    if (!(h <= kMaxShellThickness))
      fail(l, key,
           "thickness " + fmt(h) + " m is not a shell thickness, expected at most " +
               fmt(kMaxShellThickness) + " m (lengths are in m)");
    if (h >= 0.5)
      warn(l, key,
           "thickness " + fmt(h) +
               " m is very large for a shell: if millimetres were meant, "
               "write " +
               fmt(h * 1e-3) + " (lengths are in m)");
    return h;
  };
  if (th && th->value.IsMap()) {
    const MapView tm = partMap(*th, "thickness");
    for (const auto& e : tm.entries) {
      const double h = checkThickness(number(e, tm, "m"), e.line, tm.keyPath(e.key));
      if (e.key == "default")
        spec.thickness = h;
      else
        spec.thicknessOf[e.key] = h;
    }
  } else if (th) {
    spec.thickness = checkThickness(number(*th, m, "m"), th->line, path + ".thickness");
  }

  const Entry* mat = m.find("material");
  if (!mat && !fromDeck)
    fail(m.line, path + ".material",
         "missing required key, expected a material name (defined under materials: or built-in)");
  if (mat && mat->value.IsMap()) {
    const MapView mm = partMap(*mat, "material");
    for (const auto& e : mm.entries) {
      const std::string ref = materialReference(e.value, e.line, mm.keyPath(e.key));
      if (e.key == "default")
        spec.material = ref;
      else
        spec.materialOf[e.key] = ref;
    }
  } else if (mat) {
    spec.material = materialReference(mat->value, mat->line, path + ".material");
  }

  scene_.geometry.push_back(std::move(spec));
  brokenGeometry_.erase(name);
}

void Parser::componentReference(const std::string& ref, int line, const std::string& key) const {
  auto partOk = [](const GeometryType* g, const std::string& rest, bool prefix) {
    if (g->open) return true;
    for (const auto& part : g->parts) {
      if (prefix &&
          (part.compare(0, rest.size(), rest) == 0 || rest.compare(0, part.size(), part) == 0))
        return true;
      if (!prefix && rest == part) return true;
      if (!prefix && rest.size() > part.size() + 1 && rest.compare(0, part.size(), part) == 0 &&
          rest[part.size()] == '_' &&
          std::all_of(rest.begin() + part.size() + 1, rest.end(), ::isdigit))
        return true;
    }
    return false;
  };
  const bool pattern = !ref.empty() && ref.back() == '*';
  const std::string stem = pattern ? ref.substr(0, ref.size() - 1) : ref;
  for (const auto& [name, g] : geometryNames_) {
    if (brokenGeometry_.count(name) && stem.compare(0, name.size(), name) == 0) return;
    const std::string dotted = name + ".";
    if (pattern && dotted.compare(0, stem.size(), stem) == 0) return;  // "pan*", "panel.*"
    if (!pattern && ref == name) return;
    if (stem.size() > dotted.size() && stem.compare(0, dotted.size(), dotted) == 0 &&
        (!g->parts.empty() || g->open) && partOk(g, stem.substr(dotted.size()), pattern))
      return;
  }
  std::vector<std::string> names, candidates, parts;
  for (const auto& [name, g] : geometryNames_) {
    names.push_back(name);
    candidates.push_back(name);
    candidates.push_back(name + ".*");
    for (const auto& p : g->parts) {
      candidates.push_back(name + "." + p);
      candidates.push_back(name + "." + p + "_1");
      if (parts.size() < 3) parts.push_back(name + "." + p + "_K");
    }
  }
  fail(line, key,
       "unknown component '" + ref + "', " + didYouMean(ref, candidates) +
           "expected a geometry name (" + (names.empty() ? "none given" : join(names)) + ")" +
           (parts.empty() ? "" : ", one of its parts (" + join(parts) + ", ...)") +
           " or a prefix pattern ending in '*'");
}

Region Parser::parseRegion(const MapView& m) const {
  Region r;
  if (const Entry* e = m.find("set")) {
    r.set = text(*e, m);
  }
  if (const Entry* e = m.find("components")) {
    const std::string key = m.keyPath("components");
    if (e->value.IsScalar()) {
      r.components.push_back(text(*e, m));
    } else if (e->value.IsSequence() && e->value.size() > 0) {
      for (std::size_t i = 0; i < e->value.size(); ++i)
        r.components.push_back(
            text(e->value[i], lineOf(e->value[i]) ? lineOf(e->value[i]) : e->line, key));
    } else if (e->value.IsSequence()) {
      fail(e->line, key,
           "the list is empty, expected at least one component name (or leave the key out to "
           "select every component)");
    } else {
      fail(e->line, key, "expected a component name or a list of them, got " + describe(e->value));
    }
    for (const auto& c : r.components) componentReference(c, e->line, key);
  }
  if (const Entry* e = m.find("box")) {
    const auto b = numbers(e->value, e->line, m.keyPath("box"), 6, "m");
    const char* axis[] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d)
      if (b[d] > b[d + 3])
        fail(e->line, m.keyPath("box"),
             std::string("min > max on ") + axis[d] + " (" + fmt(b[d]) + " > " + fmt(b[d + 3]) +
                 "), expected [xmin, ymin, zmin, xmax, ymax, zmax] in m");
    r.box = std::array<double, 6>{b[0], b[1], b[2], b[3], b[4], b[5]};
  }
  if (const Entry* e = m.find("nearest")) {
    const auto p = numbers(e->value, e->line, m.keyPath("nearest"), 3, "m");
    r.nearest = std::array<double, 3>{p[0], p[1], p[2]};
  }
  return r;
}

TimeCurve Parser::parseCurve(const Entry& e, const MapView& m) const {
  TimeCurve c;
  const std::string key = m.keyPath("curve");
  const std::string expected =
      "expected constant, step, {step: t0}, {ramp: rise, t0: ...}, {exponential: tau, t0: ...} "
      "or {table: [[t, value], ...]}";
  if (e.value.IsScalar()) {
    const std::string s = e.value.Scalar();
    if (s != "constant" && s != "step")
      fail(e.line, key,
           "unknown curve '" + s + "', " + didYouMean(s, {"constant", "step"}) + expected);
    c.kind = s;
    return c;
  }
  if (!e.value.IsMap()) fail(e.line, key, expected + ", got " + describe(e.value));
  const MapView cm =
      view(e.value, e.line, key, {"step", "ramp", "exponential", "table", "t0"}, "a curve");
  std::vector<const Entry*> kinds;
  for (const auto& x : cm.entries)
    if (x.key != "t0") kinds.push_back(&x);
  if (kinds.size() != 1)
    fail(cm.line, key, "give exactly one of step, ramp, exponential, table; " + expected);
  const Entry& k = *kinds[0];
  c.kind = k.key;
  if (const Entry* t0 = cm.find("t0")) {
    if (k.key == "step" || k.key == "table")
      fail(t0->line, cm.keyPath("t0"),
           "t0 does not apply to a " + k.key + " curve, expected it only with ramp or exponential");
    c.t0 = nonNegative(*t0, cm, "s");
  }
  if (k.key == "step") c.t0 = nonNegative(k, cm, "s");
  if (k.key == "ramp") c.rise = nonNegative(k, cm, "s");
  if (k.key == "exponential") c.tau = positive(k, cm, "s");
  if (k.key == "table") {
    const std::string tkey = cm.keyPath("table");
    if (!k.value.IsSequence() || k.value.size() == 0)
      fail(k.line, tkey, "expected a list of [time, value] pairs, got " + describe(k.value));
    for (std::size_t i = 0; i < k.value.size(); ++i) {
      const Node& row = k.value[i];
      const int l = lineOf(row) ? lineOf(row) : k.line;
      const auto tv = numbers(row, l, tkey + "[" + std::to_string(i) + "]", 2, "");
      if (!c.times.empty() && !(tv[0] > c.times.back()))
        fail(l, tkey,
             "times must increase, got " + fmt(tv[0]) + " s after " + fmt(c.times.back()) + " s");
      c.times.push_back(tv[0]);
      c.values.push_back(tv[1]);
    }
  }
  return c;
}

// --- resolution ------------------------------------------------------------------------------

void Parser::parseResolution(const Entry& section) {
  const MapView m = view(section.value, section.line, "resolution",
                         {"spacing", "refine", "grading"}, "the resolution");
  Resolution& r = scene_.resolution;
  const Entry* sp = m.find("spacing");
  if (!sp)
    fail(m.line, "resolution.spacing", "missing required key, expected the particle spacing in m");
  r.spacing = positive(*sp, m, "m");
  if (const Entry* e = m.find("grading")) {
    r.grading = number(*e, m);
    if (r.grading < 1.0)
      fail(e->line, "resolution.grading",
           "must be at least 1 (spacing may only grow away from refined regions), got " +
               fmt(r.grading) + ", expected e.g. 1.3");
  }
  if (const Entry* e = m.find("refine")) {
    const auto items = list(*e, "refinement regions");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = "resolution.refine[" + std::to_string(i) + "]";
      const MapView rm = view(items[i], e->line, path, {"box", "sphere", "component", "spacing"},
                              "a refinement region");
      RefinementRegion rr;
      int shapes = 0;
      if (const Entry* b = rm.find("box")) {
        ++shapes;
        rr.shape = "box";
        rr.box = numbers(b->value, b->line, rm.keyPath("box"), 6, "m");
        for (int d = 0; d < 3; ++d)
          if (rr.box[d] > rr.box[d + 3])
            fail(b->line, rm.keyPath("box"),
                 "min > max (" + fmt(rr.box[d]) + " > " + fmt(rr.box[d + 3]) +
                     "), expected [xmin, ymin, zmin, xmax, ymax, zmax] in m");
      }
      if (const Entry* s = rm.find("sphere")) {
        ++shapes;
        rr.shape = "sphere";
        const MapView sm = view(s->value, s->line, rm.keyPath("sphere"), {"centre", "radius"},
                                "a sphere {centre: [x, y, z], radius: r}");
        if (!sm.find("centre") || !sm.find("radius"))
          fail(sm.line, sm.keyPath(sm.find("centre") ? "radius" : "centre"),
               "missing required key, expected centre: [x, y, z] and radius: in m");
        rr.centre = vec3(*sm.find("centre"), sm, "m");
        rr.radius = positive(*sm.find("radius"), sm, "m");
      }
      if (const Entry* c = rm.find("component")) {
        ++shapes;
        rr.shape = "component";
        rr.component = text(*c, rm);
        componentReference(rr.component, c->line, rm.keyPath("component"));
      }
      if (shapes != 1)
        fail(rm.line, path,
             "give exactly one of box, sphere, component (got " + std::to_string(shapes) + ")");
      const Entry* s = rm.find("spacing");
      if (!s)
        fail(rm.line, rm.keyPath("spacing"),
             "missing required key, expected the spacing inside in m");
      rr.spacing = positive(*s, rm, "m");
      if (rr.spacing > r.spacing)
        warn(s->line, rm.keyPath("spacing"),
             "refined spacing " + fmt(rr.spacing) + " m is coarser than the global spacing " +
                 fmt(r.spacing) + " m; refinement only makes particles denser");
      r.refine.push_back(rr);
    }
  }
}

// --- boundary conditions, loads, initial conditions ------------------------------------------

void Parser::parseBoundaries(const Entry& section) {
  const auto items = list(section, "boundary conditions");
  for (std::size_t i = 0; i < items.size(); ++i)
    guard([&] {
      const std::string path = "boundary_conditions[" + std::to_string(i) + "]";
      const Node& n = items[i];
      const int line = lineOf(n) ? lineOf(n) : section.line;
      if (!n.IsMap() || !n["type"])
        fail(line, path + ".type",
             "missing required key, expected one of: " + join(typeNames(boundaryTypes())));
      const std::string type = text(n["type"], line, path + ".type");
      const EntryType* t = findType(boundaryTypes(), type);
      if (!t)
        fail(line, path + ".type",
             "unknown boundary condition '" + type + "', " +
                 didYouMean(type, typeNames(boundaryTypes())) +
                 "expected one of: " + join(typeNames(boundaryTypes())));
      std::vector<std::string> allowed = {"type", "set", "components", "box", "nearest"};
      for (const auto& k : t->keys) allowed.push_back(k.name);
      if (type == "fix") allowed.push_back("dofs");
      if (t->curve) allowed.push_back("curve");
      const MapView m = view(n, line, path, allowed, "a boundary condition");
      BoundarySpec b;
      b.type = type;
      b.line = m.line;
      b.region = parseRegion(m);
      if (b.region.empty())
        fail(m.line, path,
             "the condition names no region (it would hold every particle), expected at least one "
             "of set, components, box, nearest");
      if (type == "symmetry") b.normal = direction(*m.find("normal"), m);
      // Only simply_supported admits the key (boundaryTypes()).
      if (const Entry* e = m.find("edge_direction")) b.edgeDirection = direction(*e, m);
      if (!m.find("normal") && type == "symmetry")
        fail(m.line, m.keyPath("normal"),
             "missing required key, expected the plane normal [nx, ny, nz]");
      if (type == "prescribed_velocity") {
        const Entry* v = m.find("velocity");
        if (!v)
          fail(m.line, m.keyPath("velocity"), "missing required key, expected [vx, vy, vz] in m/s");
        b.velocity = vec3(*v, m, "m/s");
      }
      if (const Entry* c = m.find("curve")) b.curve = parseCurve(*c, m);
      if (type == "fix") {
        const Entry* d = m.find("dofs");
        const std::string key = m.keyPath("dofs");
        const std::string expected =
            "expected a list of ux, uy, uz, rx, ry, rz, or all, translations, rotations";
        if (!d) fail(m.line, key, "missing required key, " + expected);
        std::vector<std::pair<std::string, int>> names;
        if (d->value.IsScalar()) {
          names.emplace_back(d->value.Scalar(), d->line);
        } else if (d->value.IsSequence() && d->value.size() > 0) {
          for (const auto& x : d->value)
            names.emplace_back(text(x, d->line, key), lineOf(x) ? lineOf(x) : d->line);
        } else {
          fail(d->line, key, expected + ", got " + describe(d->value));
        }
        for (const auto& [s, l] : names) {
          if (s == "all" || s == "translations" || s == "rotations") {
            for (int k = 0; k < 6; ++k)
              if (s == "all" || (s == "translations") == (k < 3)) b.dofs[k] = true;
            continue;
          }
          const auto it = std::find(kDofs.begin(), kDofs.end(), s);
          if (it == kDofs.end())
            fail(l, key,
                 "unknown degree of freedom '" + s + "', " + didYouMean(s, kDofs) + expected);
          b.dofs[it - kDofs.begin()] = true;
        }
      }
      scene_.boundaries.push_back(b);
    });
}

void Parser::parseLoads(const Entry& section) {
  const auto items = list(section, "loads");
  for (std::size_t i = 0; i < items.size(); ++i)
    guard([&] {
      const std::string path = "loads[" + std::to_string(i) + "]";
      const Node& n = items[i];
      const int line = lineOf(n) ? lineOf(n) : section.line;
      if (!n.IsMap() || !n["type"])
        fail(line, path + ".type",
             "missing required key, expected one of: " + join(typeNames(loadTypes())));
      const std::string type = text(n["type"], line, path + ".type");
      const EntryType* t = findType(loadTypes(), type);
      if (!t)
        fail(line, path + ".type",
             "unknown load '" + type + "', " + didYouMean(type, typeNames(loadTypes())) +
                 "expected one of: " + join(typeNames(loadTypes())));
      std::vector<std::string> allowed = {"type"};
      if (t->region) allowed.insert(allowed.end(), kRegionKeys.begin(), kRegionKeys.end());
      if (t->curve) allowed.push_back("curve");
      for (const auto& k : t->keys) allowed.push_back(k.name);
      const MapView m = view(n, line, path, allowed, "a load");
      LoadSpec l;
      l.type = type;
      l.line = m.line;
      l.params.type = type;
      l.params.file = file_;
      l.params.line = m.line;
      fillParams(t->keys, m, l.params);
      l.region = parseRegion(m);
      if (const Entry* c = m.find("curve")) l.curve = parseCurve(*c, m);
      if (type == "pressure" && !m.find("curve")) l.curve.kind = "step";
      if (type == "pressure") checkPressureField(m, l.params);
      if (type == "underwater_shock" && !l.params.strings.count("near_field"))
        l.params.strings["near_field"] = "extend";
      scene_.loads.push_back(l);
    });
}

/// The spatial field of a pressure load: exactly one of magnitude alone, expression or table
/// (with table_axes); the expression is compiled and the table read here, so that their errors
/// come with the scene's other problems (the solver builds them again from the same keys).
void Parser::checkPressureField(const MapView& m, ParamSet& p) const {
  const Entry* ex = m.find("expression");
  const Entry* tb = m.find("table");
  const Entry* ax = m.find("table_axes");
  if (ex && tb)
    fail(tb->line, m.keyPath("table"),
         "give either expression (line " + std::to_string(ex->line) +
             ") or table, not both, expected one spatial field");
  if (!ex && !tb && !m.find("magnitude"))
    fail(m.line, m.keyPath("magnitude"),
         "missing required key for a pressure entry, expected a number in Pa (or an expression "
         "or table giving the pressure field)");
  if (ax && !tb)
    fail(ax->line, m.keyPath("table_axes"),
         "is given without table, expected it only with a table: CSV file");
  if (ex) {
    try {
      Expression::parse(p.strings.at("expression"), "", 0, "");
    } catch (const Error& e) {
      fail(ex->line, m.keyPath("expression"), e.what());
    }
  }
  if (tb) {
    if (!ax)
      fail(tb->line, m.keyPath("table_axes"),
           "missing, expected the table's axes: x, y or z (1-D), or two of them such as xy "
           "(2-D grid, rows along the first)");
    GridTable::read(p.strings.at("table"), p.strings.at("table_axes"));
  }
  if ((ex || tb) && !m.find("magnitude")) p.numbers["magnitude"] = 1.0;
}

void Parser::parseInitial(const Entry& section) {
  const auto items = list(section, "initial conditions");
  for (std::size_t i = 0; i < items.size(); ++i)
    guard([&] {
      const std::string path = "initial_conditions[" + std::to_string(i) + "]";
      const Node& n = items[i];
      const int line = lineOf(n) ? lineOf(n) : section.line;
      const MapView m =
          view(n, line, path, {"type", "velocity", "normal_speed", "set", "components", "box"},
               "an initial condition");
      InitialCondition ic;
      ic.line = m.line;
      if (const Entry* t = m.find("type")) {
        ic.type = text(*t, m);
        if (ic.type != "velocity")
          fail(t->line, m.keyPath("type"),
               "unknown initial condition '" + ic.type + "', " + didYouMean(ic.type, {"velocity"}) +
                   "expected velocity");
      }
      const Entry* v = m.find("velocity");
      const Entry* s = m.find("normal_speed");
      if ((v != nullptr) == (s != nullptr))
        fail(m.line, path + (v ? ".normal_speed" : ".velocity"),
             "give exactly one of velocity: [vx, vy, vz] or normal_speed: (m/s along the fiber)");
      if (v) ic.velocity = vec3(*v, m, "m/s");
      if (s) {
        ic.normalSpeed = number(*s, m, "m/s");
        if (ic.normalSpeed == 0.0)
          fail(s->line, m.keyPath("normal_speed"), "is zero, expected a nonzero speed in m/s");
      }
      ic.region = parseRegion(m);
      scene_.initial.push_back(ic);
    });
}

// --- output and solver -----------------------------------------------------------------------

void Parser::parseOutput(const Entry& section) {
  const MapView m = view(section.value, section.line, "output",
                         {"interval", "history_interval", "fields", "gauges"}, "the output");
  OutputSpec& o = scene_.output;
  if (const Entry* e = m.find("interval")) o.interval = nonNegative(*e, m, "s");
  if (const Entry* e = m.find("history_interval")) o.historyInterval = nonNegative(*e, m, "s");
  if (const Entry* e = m.find("fields")) {
    for (const auto& f : list(*e, "field names")) {
      const int l = lineOf(f) ? lineOf(f) : e->line;
      const std::string s = text(f, l, "output.fields");
      if (std::find(kFields.begin(), kFields.end(), s) == kFields.end())
        fail(l, "output.fields",
             "unknown field '" + s + "', " + didYouMean(s, kFields) +
                 "expected one of: " + join(kFields));
      o.fields.push_back(s);
    }
  }
  if (const Entry* e = m.find("gauges")) {
    const auto items = list(*e, "gauges");
    std::map<std::string, int> seen;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = "output.gauges[" + std::to_string(i) + "]";
      const MapView gm =
          view(items[i], e->line, path, {"name", "position"}, "a gauge {name:, position:}");
      for (const char* k : {"name", "position"})
        if (!gm.find(k))
          fail(gm.line, gm.keyPath(k),
               std::string("missing required key, expected ") +
                   (k[0] == 'n' ? "a gauge name" : "the position [x, y, z] in m"));
      Gauge g;
      g.name = text(*gm.find("name"), gm);
      // The name becomes an HDF5 group of the results: refuse here what cannot be one, not
      // after the whole run when the results are written.
      if (g.name.empty() || g.name == "." || g.name.find('/') != std::string::npos)
        fail(gm.find("name")->line, gm.keyPath("name"),
             "gauge name '" + g.name +
                 "' cannot be stored in the results, expected a non-empty name other than '.' "
                 "without '/'");
      if (seen.count(g.name))
        fail(gm.find("name")->line, gm.keyPath("name"),
             "duplicate gauge name '" + g.name + "' (first on line " +
                 std::to_string(seen[g.name]) + "), expected unique names");
      seen[g.name] = gm.find("name")->line;
      g.position = vec3(*gm.find("position"), gm, "m");
      o.gauges.push_back(g);
    }
  }
}

void Parser::parseSolver(const Entry& section) {
  const MapView m = view(section.value, section.line, "solver",
                         {"analysis",
                          "end_time",
                          "safety_factor",
                          "time_step",
                          "allow_unstable_step",
                          "thickness_points",
                          "support_factor",
                          "rotational_inertia_scaling",
                          "rotational_inertia_margin",
                          "load_steps",
                          "residual_tolerance",
                          "checkpoint_interval",
                          "checkpoint_steps",
                          "hourglass_coefficient",
                          "hourglass_stiffness",
                          "integration_correction",
                          "membrane_hourglass_coefficient",
                          "hourglass_basis",
                          "membrane_hourglass_curvature",
                          "stabilisation",
                          "strain_gradient_terms",
                          "shape_function_basis",
                          "membrane_strain",
                          "stress_points_per_cell",
                          "max_iterations",
                          "tangent_update",
                          "line_search",
                          "linear_solver",
                          "energy_tolerance",
                          "continuation",
                          "arc_length_steps",
                          "stop_load_factor",
                          "stop_displacement"},
                         "the solver controls");
  SolverControls& s = scene_.solver;
  if (const Entry* e = m.find("analysis")) {
    s.analysis = text(*e, m);
    const std::vector<std::string> kinds = {"dynamic", "quasi_static", "static", "linear_static"};
    if (std::find(kinds.begin(), kinds.end(), s.analysis) == kinds.end())
      fail(e->line, "solver.analysis",
           "unknown analysis '" + s.analysis + "', " + didYouMean(s.analysis, kinds) +
               "expected dynamic, quasi_static, static or linear_static");
  }
  const Entry* et = m.find("end_time");
  if (!et) fail(m.line, "solver.end_time", "missing required key, expected the end time in s");
  s.endTime = number(*et, m, "s");
  if (!(s.endTime > 0.0))
    fail(et->line, "solver.end_time", "must be positive, got " + fmt(s.endTime) + " s");
  if (const Entry* e = m.find("safety_factor")) {
    s.safetyFactor = number(*e, m);
    if (!(s.safetyFactor > 0.0 && s.safetyFactor <= 1.0))
      fail(e->line, "solver.safety_factor",
           "must be in (0, 1] (a fraction of the stable time step), got " + fmt(s.safetyFactor) +
               ", expected e.g. 0.9");
  }
  if (const Entry* e = m.find("time_step")) s.timeStep = positive(*e, m, "s");
  if (const Entry* e = m.find("allow_unstable_step")) s.allowUnstableStep = boolean(*e, m);
  if (const Entry* e = m.find("thickness_points")) {
    s.thicknessPoints = integer(*e, m);
    if (s.thicknessPoints != 2 && s.thicknessPoints != 3 && s.thicknessPoints != 5)
      fail(e->line, "solver.thickness_points",
           "got " + std::to_string(s.thicknessPoints) +
               ", expected 2, 3 or 5 Gauss points through the thickness");
  }
  if (const Entry* e = m.find("support_factor")) {
    s.supportFactor = number(*e, m);
    if (s.supportFactor < 1.2)
      fail(e->line, "solver.support_factor",
           "support radius factor " + fmt(s.supportFactor) +
               " is too small for a linear reproducing basis (too few neighbours), expected at "
               "least 1.2, typically 2");
    if (s.supportFactor > 4.0)
      warn(e->line, "solver.support_factor",
           "support radius factor " + fmt(s.supportFactor) +
               " is large: each stress point will have many neighbours (slow, diffuse); 1.5-2.5 "
               "is usual");
  }
  if (const Entry* e = m.find("rotational_inertia_scaling"))
    s.rotationalInertiaScaling = boolean(*e, m);
  if (const Entry* e = m.find("rotational_inertia_margin")) {
    s.rotationalInertiaMargin = number(*e, m);
    if (!(s.rotationalInertiaMargin >= 1.0 && s.rotationalInertiaMargin <= 10.0))
      fail(e->line, "solver.rotational_inertia_margin",
           "got " + fmt(s.rotationalInertiaMargin) +
               ", expected a factor from 1 to 10 (the rotational frequencies are put at "
               "1/margin of the translational one), e.g. 2");
    if (!s.rotationalInertiaScaling)
      warn(e->line, "solver.rotational_inertia_margin",
           "has no effect without rotational_inertia_scaling: true");
  }
  if (const Entry* e = m.find("integration_correction")) s.integrationCorrection = boolean(*e, m);
  if (const Entry* e = m.find("hourglass_coefficient")) {
    s.hourglassCoefficient = number(*e, m);
    if (!(s.hourglassCoefficient >= 0.0 && s.hourglassCoefficient <= 1.0))
      fail(e->line, "solver.hourglass_coefficient",
           "got " + fmt(s.hourglassCoefficient) +
               ", expected a number in [0, 1] (0 switches the hourglass control off; 0.05-0.15 "
               "is usual)");
  }
  if (const Entry* e = m.find("membrane_hourglass_coefficient")) {
    s.membraneHourglassCoefficient = number(*e, m);
    if (!(s.membraneHourglassCoefficient >= 0.0 && s.membraneHourglassCoefficient <= 1.0))
      fail(e->line, "solver.membrane_hourglass_coefficient",
           "got " + fmt(s.membraneHourglassCoefficient) +
               ", expected a number in [0, 1] (default: hourglass_coefficient)");
  }
  if (const Entry* e = m.find("membrane_hourglass_curvature")) {
    s.membraneHourglassCurvature = number(*e, m);
    if (!(s.membraneHourglassCurvature >= 0.0))
      fail(e->line, "solver.membrane_hourglass_curvature",
           "got " + fmt(s.membraneHourglassCurvature) +
               ", expected a number >= 0 (0: the membrane hourglass coefficient is the same on "
               "curved stencils as on flat ones)");
  }
  if (const Entry* e = m.find("hourglass_basis")) {
    s.hourglassBasis = text(*e, m);
    if (s.hourglassBasis != "quadratic" && s.hourglassBasis != "bilinear")
      fail(e->line, "solver.hourglass_basis",
           "got '" + s.hourglassBasis +
               "', expected quadratic (default: quadratic fields free of hourglass forces on any "
               "stencil) or bilinear (only the fields the RK basis reproduces)");
  }
  if (const Entry* e = m.find("hourglass_stiffness")) {
    s.hourglassStiffness = text(*e, m);
    if (s.hourglassStiffness != "elastic" && s.hourglassStiffness != "tangent")
      fail(e->line, "solver.hourglass_stiffness",
           "got '" + s.hourglassStiffness +
               "', expected elastic (robust default) or tangent (follows the material's current "
               "tangent: less stiff plastic hinges, less robust far beyond collapse)");
  }
  if (const Entry* e = m.find("stabilisation")) {
    s.stabilisation = text(*e, m);
    if (s.stabilisation != "hourglass" && s.stabilisation != "strain_gradient")
      fail(e->line, "solver.stabilisation",
           "got '" + s.stabilisation +
               "', expected hourglass (default: one stress point per cell with the hourglass "
               "control) or strain_gradient (the strain-gradient stabilisation, no coefficient)");
  }
  if (const Entry* e = m.find("strain_gradient_terms")) {
    s.strainGradientTerms = text(*e, m);
    if (s.strainGradientTerms != "directional" && s.strainGradientTerms != "full")
      fail(e->line, "solver.strain_gradient_terms",
           "got '" + s.strainGradientTerms +
               "', expected directional (default: each strain along the direction it does not "
               "differentiate) or full (every component along both directions)");
  }
  if (const Entry* e = m.find("membrane_strain")) {
    s.membraneStrain = text(*e, m);
    if (s.membraneStrain != "standard" && s.membraneStrain != "projected")
      fail(e->line, "solver.membrane_strain",
           "got '" + s.membraneStrain +
               "', expected standard (default: each stress point's own) or projected (its "
               "projection on a constant over the neighbouring stress points)");
    if (s.membraneStrain == "projected" && s.stabilisation == "strain_gradient")
      fail(e->line, "solver.membrane_strain",
           "the projected membrane strain does not combine with stabilisation: strain_gradient");
  }
  if (const Entry* e = m.find("stress_points_per_cell")) {
    s.stressPointsPerCell = integer(*e, m);
    if (s.stressPointsPerCell != 1 && s.stressPointsPerCell != 4)
      fail(e->line, "solver.stress_points_per_cell",
           "got " + std::to_string(s.stressPointsPerCell) +
               ", expected 1 (default: the cell's centroid, with the hourglass control) or 4 (the "
               "Gauss rule: 2 x 2 points on a quadrilateral, 3 on a triangle, no hourglass "
               "control)");
    if (s.stressPointsPerCell == 4 && s.stabilisation == "strain_gradient")
      fail(e->line, "solver.stress_points_per_cell",
           "4 points per cell do not combine with stabilisation: strain_gradient (the Gauss "
           "rule needs no stabilisation)");
  }
  if (const Entry* e = m.find("shape_function_basis")) {
    s.shapeFunctionBasis = text(*e, m);
    if (s.shapeFunctionBasis != "bilinear" && s.shapeFunctionBasis != "quadratic")
      fail(e->line, "solver.shape_function_basis",
           "got '" + s.shapeFunctionBasis +
               "', expected bilinear (default) or quadratic (the complete quadratic basis in the "
               "stress point's tangent coordinates; needs support_factor 2 or more)");
  }
  if (const Entry* e = m.find("load_steps")) {
    s.loadSteps = integer(*e, m);
    if (s.loadSteps < 1)
      fail(e->line, "solver.load_steps", "expected at least 1, got " + std::to_string(s.loadSteps));
  }
  if (const Entry* e = m.find("residual_tolerance")) s.residualTolerance = positive(*e, m);
  if (const Entry* e = m.find("tangent_update")) {
    s.tangentUpdate = text(*e, m);
    const std::vector<std::string> kinds = {"when_slow", "every_iteration"};
    if (std::find(kinds.begin(), kinds.end(), s.tangentUpdate) == kinds.end())
      fail(e->line, "solver.tangent_update",
           "unknown tangent update '" + s.tangentUpdate + "', " +
               didYouMean(s.tangentUpdate, kinds) + "expected when_slow or every_iteration");
  }
  if (const Entry* e = m.find("line_search")) {
    s.lineSearch = text(*e, m);
    const std::vector<std::string> kinds = {"auto", "none", "energy"};
    if (std::find(kinds.begin(), kinds.end(), s.lineSearch) == kinds.end())
      fail(e->line, "solver.line_search",
           "unknown line search '" + s.lineSearch + "', " + didYouMean(s.lineSearch, kinds) +
               "expected auto, none or energy");
  }
  if (const Entry* e = m.find("linear_solver")) {
    s.linearSolver = text(*e, m);
    const std::vector<std::string> kinds = {"auto", "umfpack", "sparse_lu"};
    if (std::find(kinds.begin(), kinds.end(), s.linearSolver) == kinds.end())
      fail(e->line, "solver.linear_solver",
           "unknown linear solver '" + s.linearSolver + "', " + didYouMean(s.linearSolver, kinds) +
               "expected auto, umfpack or sparse_lu");
  }
  if (const Entry* e = m.find("energy_tolerance")) {
    s.energyTolerance = positive(*e, m);
    if (s.energyTolerance >= 1.0)
      fail(
          e->line, "solver.energy_tolerance",
          "expected a fraction below 1 of the first iteration's energy norm (default 1e-12), got " +
              fmt(s.energyTolerance));
  }
  if (const Entry* e = m.find("continuation")) {
    s.continuation = text(*e, m);
    const std::vector<std::string> kinds = {"load_control", "arc_length"};
    if (std::find(kinds.begin(), kinds.end(), s.continuation) == kinds.end())
      fail(e->line, "solver.continuation",
           "unknown continuation '" + s.continuation + "', " + didYouMean(s.continuation, kinds) +
               "expected load_control (the load in load_steps increments) or arc_length (the "
               "load factor an unknown: follows limit points and snap-through)");
  }
  if (const Entry* e = m.find("arc_length_steps")) {
    s.arcLengthSteps = integer(*e, m);
    if (s.arcLengthSteps < 1)
      fail(e->line, "solver.arc_length_steps",
           "expected at least 1 arc-length step, got " + std::to_string(s.arcLengthSteps));
  }
  if (const Entry* e = m.find("stop_load_factor")) s.stopLoadFactor = positive(*e, m);
  if (const Entry* e = m.find("stop_displacement")) s.stopDisplacement = positive(*e, m, "m");
  for (const char* key : {"arc_length_steps", "stop_load_factor", "stop_displacement"})
    if (const Entry* e = m.find(key); e && s.continuation != "arc_length")
      warn(e->line, std::string("solver.") + key,
           "has no effect without solver.continuation: arc_length");
  if (const Entry* e = m.find("continuation"); e && s.analysis != "static")
    warn(e->line, "solver.continuation", "has no effect without solver.analysis: static");
  if (const Entry* e = m.find("max_iterations")) {
    s.maxNewtonIterations = integer(*e, m);
    if (s.maxNewtonIterations < 1)
      fail(e->line, "solver.max_iterations",
           "expected at least 1 Newton iteration per increment, got " +
               std::to_string(s.maxNewtonIterations));
  }
  if (const Entry* e = m.find("checkpoint_interval"))
    s.checkpointInterval = nonNegative(*e, m, "s");
  if (const Entry* e = m.find("checkpoint_steps")) {
    s.checkpointSteps = integer(*e, m);
    if (s.checkpointSteps < 0)
      fail(e->line, "solver.checkpoint_steps",
           "expected a whole number of steps >= 0 (0: none), got " +
               std::to_string(s.checkpointSteps));
  }
  if (s.allowUnstableStep && !s.timeStep)
    warn(m.find("allow_unstable_step")->line, "solver.allow_unstable_step",
         "has no effect without solver.time_step");
  if (s.timeStep && *s.timeStep > s.endTime)
    fail(m.find("time_step")->line, "solver.time_step",
         "time step " + fmt(*s.timeStep) + " s exceeds end_time " + fmt(s.endTime) + " s");
}

void Parser::crossChecks() {
  const double T = scene_.solver.endTime;
  if (scene_.output.interval > T)
    warn(0, "output.interval",
         "output interval " + fmt(scene_.output.interval) + " s exceeds end_time " + fmt(T) +
             " s: only the first and last frames will be written");
  bool loaded = !scene_.loads.empty() || !scene_.initial.empty();
  for (const auto& b : scene_.boundaries) loaded = loaded || b.type == "prescribed_velocity";
  if (!loaded)
    warn(0, "loads",
         "nothing loads the structure (no loads, initial velocities or prescribed motion)");
}

}  // namespace

Scene parseSceneText(const std::string& text, const std::string& path, const std::string& fileDir) {
  Scene scene;
  scene.path = path;
  scene.text = text;
  scene.hash = hashHex(text);
  Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(path, e.mark.is_null() ? 0 : e.mark.line + 1, "",
                "invalid YAML syntax: " + e.msg +
                    ", expected indented 'key: value' lines (see docs/scene-format.md)");
  }
  Parser parser(path, scene, fileDir);
  try {
    parser.parse(root);
  } catch (const LocatedError& e) {
    throw Error(e.what());
  }
  return scene;
}

Scene parseScene(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error(path, 0, "",
                "scene file not found (looked in " + fs::absolute(path, ec).string() +
                    "), expected an existing YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, 0, "", "cannot open the scene file, expected a readable file");
  std::ostringstream s;
  s << in.rdbuf();
  return parseSceneText(s.str(), path);
}

}  // namespace shiprk
