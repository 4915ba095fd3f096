// Speed against accuracy study (shiprk study): sweep a scene key, run, measure, compare.
#include "shiprk/study.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "post_internal.hpp"
#include "shiprk/error.hpp"
#include "shiprk/post.hpp"
#include "shiprk/results.hpp"

namespace shiprk {

namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream s(text);
  while (std::getline(s, part, sep)) {
    const auto a = part.find_first_not_of(" \t");
    const auto b = part.find_last_not_of(" \t");
    parts.push_back(a == std::string::npos ? "" : part.substr(a, b - a + 1));
  }
  return parts;
}

std::string number(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

bool isSpacingKey(const std::string& key) { return key.ends_with("spacing"); }

/// Unit suffix of the swept key's CSV column.
std::string keyUnit(const std::string& key) {
  const std::string leaf = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  if (isSpacingKey(key) || leaf.ends_with("thickness") || leaf.starts_with("charge_position") ||
      leaf.starts_with("position") || leaf.starts_with("origin"))
    return "_m";
  if (leaf == "charge_mass") return "_kg";
  if (key.ends_with("time") || key.ends_with("time_step") || key.ends_with("interval")) return "_s";
  return "";
}

/// Unit suffix of an output's value column.
std::string outputUnit(const StudyOutput& o) {
  if (o.kind == "energy") return "_pct";
  if (o.kind == "damage" || o.kind == "holes") return "_m2";
  if (o.kind == "plastic") return "_J";
  return "_m";
}

std::string columnStem(const StudyOutput& o) {
  if (o.kind == "energy") return "energy_imbalance";
  if (o.kind == "damage") return "damage_area";
  if (o.kind == "holes") return "torn_area";
  if (o.kind == "plastic") return "plastic_work";
  return post::fileSafe(o.gauge) + "_" + o.kind;
}

/// Gauge history component with the largest excursion: the direction the gauge moves in.
int dominantComponent(const std::vector<double>& u) {
  double best[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i + 2 < u.size(); i += 3)
    for (int c = 0; c < 3; ++c) best[c] = std::max(best[c], std::abs(u[i + c]));
  return int(std::max_element(best, best + 3) - best);
}

/// Linear interpolation of a curve at t (held constant outside its range).
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t j = std::size_t(it - t.begin());
  const double w = (at - t[j - 1]) / (t[j] - t[j - 1]);
  return v[j - 1] + w * (v[j] - v[j - 1]);
}

std::string caseLabel(const std::vector<std::string>& keys, const std::vector<std::string>& v);

void drawPicture(const StudyReport& report, int width, int height, const std::string& path) {
  std::vector<post::Curve> curves;
  std::vector<double> cost, error;
  std::vector<std::size_t> drawn;
  for (std::size_t i = 0; i < report.points.size(); ++i) {
    const auto& p = report.points[i];
    if (!(std::isfinite(p.maxErrorPct) && p.maxErrorPct > 0.0 && p.wallSeconds > 0.0)) continue;
    post::Curve c;
    c.name = caseLabel(report.keys, p.values) + (p.pareto ? " *" : "");
    c.t = {p.wallSeconds};
    c.v = {p.maxErrorPct};
    c.markers = true;
    curves.push_back(c);
    cost.push_back(p.wallSeconds);
    error.push_back(p.maxErrorPct);
    drawn.push_back(i);
  }
  if (curves.empty()) throw Error(path + ": no run has a positive, known error to draw");
  post::Curve front;
  front.name = "Pareto front (*)";
  front.reference = true;
  for (std::size_t k : paretoFront(cost, error)) {
    front.t.push_back(cost[k]);
    front.v.push_back(error[k]);
  }
  if (front.t.size() >= 2) curves.push_back(front);  // a single point is marked by its '*'
  const bool omitted = drawn.size() < report.points.size();
  post::plotCurves(curves,
                   std::string("error against cost") +
                       (omitted ? " (runs of unknown or zero error not drawn)" : ""),
                   "solver wall time (s)", "max error (%)", width, height, path,
                   /*logX=*/true, /*logY=*/true);
}

/// The picture a sweep of a load or a structural key asks for: what each output measured
/// against the swept value (error against cost is only meaningful for resolution keys). One
/// picture per output, so that each keeps its own unit. Returns the files written.
std::vector<std::string> drawResponses(const StudyReport& report, int width, int height,
                                       const std::string& dir) {
  std::vector<std::string> written;
  if (report.keys.size() != 1 || isSpacingKey(report.keys[0])) return written;
  const std::string unit = keyUnit(report.keys[0]);
  const std::string xTitle = report.keys[0] + (unit.empty() ? "" : " (" + unit.substr(1) + ")");
  for (std::size_t k = 0; k < report.outputs.size(); ++k) {
    post::Curve c;
    c.name = report.outputs[k].label();
    c.markers = true;
    std::vector<std::pair<double, double>> xy;
    for (const auto& p : report.points)
      if (p.status == "ok" && std::isfinite(p.value) && k < p.measured.size() &&
          std::isfinite(p.measured[k]))
        xy.emplace_back(p.value, p.measured[k]);
    if (xy.size() < 2) continue;
    std::sort(xy.begin(), xy.end());
    for (const auto& [x, y] : xy) c.t.push_back(x), c.v.push_back(y);
    const std::string yUnit = outputUnit(report.outputs[k]).substr(1);
    const std::string png =
        (fs::path(dir) / ("study_" + post::fileSafe(report.outputs[k].label()) + ".png")).string();
    post::plotCurves({c}, c.name + " against " + report.keys[0], xTitle,
                     c.name + " (" + (yUnit == "pct" ? "%" : yUnit) + ")", width, height, png);
    written.push_back(png);
  }
  return written;
}

}  // namespace

namespace {

struct PathStep {
  std::string text;
  bool index = false;  ///< written [i] or a bare number
};

std::vector<PathStep> parseKeyPath(const std::string& key) {
  const std::string expected =
      "--key '" + key +
      "': expected a scene path like resolution.spacing, loads[0].charge_mass, "
      "loads[0].charge_position[2] or geometry.NAME.thickness";
  std::vector<PathStep> steps;
  for (const auto& part : split(key, '.')) {
    if (part.empty()) throw StudyKeyError(expected);
    const auto open = part.find('[');
    const std::string head = part.substr(0, open);
    if (!head.empty()) {
      const bool digits = std::all_of(head.begin(), head.end(), ::isdigit);
      steps.push_back({head, digits});
    } else if (open != 0) {
      throw StudyKeyError(expected);
    }
    for (std::size_t at = open; at != std::string::npos;) {
      const auto close = part.find(']', at);
      const std::string idx = close == std::string::npos ? "" : part.substr(at + 1, close - at - 1);
      if (idx.empty() || !std::all_of(idx.begin(), idx.end(), ::isdigit))
        throw StudyKeyError(expected);
      steps.push_back({idx, true});
      at = close + 1 < part.size() ? close + 1 : std::string::npos;
      if (at != std::string::npos && part[at] != '[') throw StudyKeyError(expected);
    }
  }
  if (steps.empty()) throw StudyKeyError(expected);
  return steps;
}

/// What a map or list holds, for "what exists there".
std::string whatIsThere(const YAML::Node& n) {
  std::string s;
  if (n.IsMap()) {
    for (const auto& kv : n) s += (s.empty() ? "" : ", ") + kv.first.as<std::string>();
    return "the keys " + (s.empty() ? std::string("(none)") : s);
  }
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      if (n[i].IsMap() && n[i]["name"] && n[i]["name"].IsScalar())
        s += (s.empty() ? "" : ", ") + n[i]["name"].as<std::string>();
    return std::to_string(n.size()) + " items, [0] to [" + std::to_string(n.size()) + " - 1]" +
           (s.empty() ? std::string() : ", named " + s);
  }
  return "a single value";
}

}  // namespace

std::string overrideSceneKey(const std::string& yamlText, const std::string& key,
                             const std::string& value, bool* created) {
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw Error("scene text: not YAML (" + std::string(e.what()) + "), cannot set " + key);
  }
  const auto steps = parseKeyPath(key);
  if (!root.IsMap()) throw Error("scene text: expected a map at the top, cannot set " + key);
  if (created) *created = false;
  YAML::Node node = root;  // reset(), not '=': assigning a yaml-cpp node overwrites its content
  std::string walked;
  auto refuse = [&](const std::string& what) {
    throw StudyKeyError("--key " + key + ": " + (walked.empty() ? "the scene" : walked) + " " +
                        what + "; it holds " + whatIsThere(node));
  };
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const PathStep& st = steps[i];
    const bool last = i + 1 == steps.size();
    YAML::Node next;
    std::string here;
    if (node.IsSequence()) {
      if (st.index) {
        const std::size_t k = std::stoul(st.text);
        if (k >= node.size()) refuse("has no item [" + st.text + "]");
        next.reset(node[k]);
      } else {
        bool found = false;
        for (std::size_t k = 0; k < node.size() && !found; ++k)
          if (node[k].IsMap() && node[k]["name"] && node[k]["name"].IsScalar() &&
              node[k]["name"].as<std::string>() == st.text) {
            next.reset(node[k]);
            found = true;
          }
        if (!found) refuse("has no entry named '" + st.text + "'");
      }
      here = walked + (st.index ? "[" + st.text + "]" : "." + st.text);
    } else if (node.IsMap()) {
      if (st.index && !node[st.text]) refuse("is a map, not a list: no item [" + st.text + "]");
      here = walked + (walked.empty() ? "" : ".") + st.text;
      if (last) {
        const YAML::Node leaf = node[st.text];
        if (leaf && (leaf.IsMap() || leaf.IsSequence())) {
          walked = here;
          node.reset(leaf);
          refuse("holds a " + std::string(leaf.IsMap() ? "map" : "list") +
                 ", expected a single value to replace");
        }
        if (!leaf && created) *created = true;
        node[st.text] = value;
        break;
      }
      YAML::Node child = node[st.text];
      if (!child || child.IsNull()) {
        if (steps[i + 1].index) refuse("has no list '" + st.text + "'");
        node[st.text] = YAML::Node(YAML::NodeType::Map);
        if (created) *created = true;
      }
      next.reset(node[st.text]);
    } else {
      refuse("is a single value, cannot set " + key + " under it");
    }
    if (last) {  // a list item
      if (next.IsMap() || next.IsSequence()) {
        walked = here;
        node.reset(next);
        refuse("holds a " + std::string(next.IsMap() ? "map" : "list") +
               ", expected a single value to replace");
      }
      if (st.index)
        node[std::stoul(st.text)] = value;
      else
        next = value;
      break;
    }
    walked = here;
    node.reset(next);
  }
  YAML::Emitter out;
  out << root;
  if (!out.good()) throw Error("scene text: cannot write it back after setting " + key);
  return std::string(out.c_str()) + "\n";
}

std::vector<StudyOutput> parseStudyOutputs(const std::string& spec) {
  std::vector<StudyOutput> outputs;
  for (const auto& item : split(spec, ',')) {
    if (item.empty()) continue;
    StudyOutput o;
    const auto colon = item.find(':');
    if (colon == std::string::npos) {
      o.kind = item;
      if (o.kind != "energy" && o.kind != "damage" && o.kind != "holes" && o.kind != "plastic")
        throw Error("--output '" + item +
                    "': expected GAUGE:peak, GAUGE:final, energy, damage, holes or plastic");
    } else {
      o.gauge = item.substr(0, colon);
      o.kind = item.substr(colon + 1);
      if (o.gauge.empty() || (o.kind != "peak" && o.kind != "final"))
        throw Error("--output '" + item + "': expected GAUGE:peak or GAUGE:final");
    }
    outputs.push_back(o);
  }
  if (outputs.empty()) throw Error("--output '" + spec + "': names no output");
  return outputs;
}

void measureOutputs(const std::string& resultsPath, const std::vector<StudyOutput>& outputs,
                    StudyPoint& point) {
  ResultsReader reader(resultsPath);
  const History& h = reader.history();
  point.measured.assign(outputs.size(), kNaN);
  point.peakTime.assign(outputs.size(), kNaN);
  std::optional<Frame> last;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const StudyOutput& o = outputs[k];
    if (o.kind == "energy") {
      point.measured[k] = 100.0 * reader.info().energyImbalance;
    } else if (o.kind == "damage") {
      if (reader.numFrames() == 0) throw Error(resultsPath + ": no frames, cannot measure damage");
      if (!last) last = reader.frame(reader.numFrames() - 1);
      const auto regions = findDamageRegions(reader.model(), *last, 0.0);
      point.measured[k] = regions.empty() ? 0.0 : regions.front().area;
    } else if (o.kind == "holes") {  // every torn region: tears merge differently run to run
      if (reader.numFrames() == 0) throw Error(resultsPath + ": no frames, cannot measure holes");
      if (!last) last = reader.frame(reader.numFrames() - 1);
      double torn = 0.0;
      for (const auto& hole : findHoles(reader.model(), *last)) torn += hole.area;
      point.measured[k] = torn;
    } else if (o.kind == "plastic") {
      if (h.plasticDissipation.empty()) throw Error(resultsPath + ": no history samples");
      point.measured[k] = h.plasticDissipation.back();
    } else {
      const auto it = std::find(h.gaugeNames.begin(), h.gaugeNames.end(), o.gauge);
      if (it == h.gaugeNames.end()) {
        std::string names;
        for (const auto& n : h.gaugeNames) names += (names.empty() ? "" : ", ") + n;
        throw Error(resultsPath + ": no gauge '" + o.gauge + "'; the scene's gauges: " +
                    (names.empty() ? "none (add output.gauges)" : names));
      }
      const auto& u = h.gaugeDisplacement[std::size_t(it - h.gaugeNames.begin())];
      if (u.size() < 3) throw Error(resultsPath + ": gauge '" + o.gauge + "' has no samples");
      const int c = dominantComponent(u);
      if (o.kind == "final") {
        point.measured[k] = std::abs(u[u.size() - 3 + c]);
      } else {
        double peak = -1.0, at = 0.0;
        for (std::size_t i = 0; i + 2 < u.size(); i += 3)
          if (std::abs(u[i + c]) > peak) {
            peak = std::abs(u[i + c]);
            at = i / 3 < h.time.size() ? h.time[i / 3] : kNaN;
          }
        point.measured[k] = peak;
        point.peakTime[k] = at;
      }
    }
  }
}

std::vector<std::size_t> paretoFront(const std::vector<double>& cost,
                                     const std::vector<double>& error) {
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < cost.size(); ++i) {
    bool dominated = false;
    for (std::size_t j = 0; j < cost.size() && !dominated; ++j)
      dominated = j != i && cost[j] <= cost[i] && error[j] <= error[i] &&
                  (cost[j] < cost[i] || error[j] < error[i]);
    if (!dominated) front.push_back(i);
  }
  std::sort(front.begin(), front.end(),
            [&](std::size_t a, std::size_t b) { return cost[a] < cost[b]; });
  return front;
}

std::optional<double> observedOrder(double h1, double h2, double h3, double f1, double f2,
                                    double f3) {
  const double d12 = f1 - f2, d23 = f2 - f3;
  if (!(h1 > h2 && h2 > h3 && h3 > 0.0)) return std::nullopt;
  if (d12 == 0.0 || d23 == 0.0 || (d12 > 0.0) != (d23 > 0.0)) return std::nullopt;
  const double ratio = d12 / d23;
  const double r12 = h1 / h2, r23 = h2 / h3;
  if (std::abs(r12 / r23 - 1.0) < 1e-9) {
    // Differences that do not shrink measurably (round-off aside) give no order.
    if (ratio <= 1.0 + 1e-6) return std::nullopt;
    return std::log(ratio) / std::log(r12);
  }
  // model(p) = r23^p (r12^p − 1) / (r23^p − 1) rises from ln r12 / ln r23 (p → 0) to ∞.
  auto model = [&](double p) {
    return std::pow(r23, p) * (std::pow(r12, p) - 1.0) / (std::pow(r23, p) - 1.0);
  };
  double lo = 1e-3, hi = 30.0;  // below p = 0.001 the differences do not shrink measurably
  if (ratio <= model(lo) || ratio >= model(hi)) return std::nullopt;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (model(mid) < ratio ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::optional<std::size_t> recommend(const std::vector<StudyPoint>& points, double tolerancePct,
                                     std::optional<std::size_t> exclude) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (exclude && *exclude == i) continue;
    const auto& p = points[i];
    if (!std::isfinite(p.maxErrorPct) || p.maxErrorPct > tolerancePct) continue;
    if (!best || p.wallSeconds < points[*best].wallSeconds) best = i;
  }
  return best;
}

double parseTolerancePct(const std::string& text) {
  std::string t = text;
  if (!t.empty() && t.back() == '%') t.pop_back();
  std::size_t used = 0;
  double v = kNaN;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != t.size() || !(v > 0.0))
    throw Error("--tolerance '" + text + "': expected a positive percentage such as 2% or 0.5");
  return v;
}

namespace {

/// A CSV cell: quoted when it holds a comma or a quote; newlines become "; ".
std::string csvCell(std::string text) {
  for (std::size_t at; (at = text.find('\n')) != std::string::npos;) text.replace(at, 1, "; ");
  if (text.find_first_of(",\"") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

double numberOr(const std::string& text, double fallback) {
  std::size_t used = 0;
  try {
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  return fallback;
}

/// The last part of a key, for the table's column head: loads[0].charge_position[2] ->
/// charge_position[2].
std::string shortKey(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::string caseLabel(const std::vector<std::string>& keys, const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t k = 0; k < keys.size(); ++k)
    s += (s.empty() ? "" : ", ") + shortKey(keys[k]) + " " + v[k];
  return s;
}

/// FNV-1a of a scene text: a finished run is kept by --resume only for the same text.
std::string textHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

/// run-K/case.txt: written (atomically) when a run has finished, read back by --resume.
void writeCaseRecord(const std::string& path, const std::string& hash, const StudyPoint& p) {
  post::writeFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(17) << "scene_hash " << hash << "\nstatus " << p.status
        << "\nparticles " << p.particles << "\nstress_points " << p.stressPoints << "\nsteps "
        << p.steps << "\nwall_s " << p.wallSeconds << "\nmesh_s " << p.meshSeconds << "\n";
  });
}

std::optional<StudyPoint> readCaseRecord(const std::string& path, const std::string& hash) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string name, status, h;
  StudyPoint p;
  while (in >> name) {
    if (name == "scene_hash")
      in >> h;
    else if (name == "status")
      in >> status;
    else if (name == "particles")
      in >> p.particles;
    else if (name == "stress_points")
      in >> p.stressPoints;
    else if (name == "steps")
      in >> p.steps;
    else if (name == "wall_s")
      in >> p.wallSeconds;
    else if (name == "mesh_s")
      in >> p.meshSeconds;
  }
  if (h != hash || status != "ok") return std::nullopt;
  return p;
}

}  // namespace

void writeStudyCsv(const StudyReport& report, const std::string& path) {
  post::writeFileAtomically(path, [&](std::ostream& out) {
    for (const auto& key : report.keys) out << post::fileSafe(key) << keyUnit(key) << ",";
    out << "particles,stress_points,steps,wall_s,mesh_s";
    for (const auto& o : report.outputs) {
      const std::string stem = columnStem(o);
      out << "," << stem << outputUnit(o);
      if (o.kind == "peak") out << "," << stem << "_time_s";
      out << "," << stem << "_error_pct";
    }
    out << ",max_error_pct,pareto,recommended,status,message\n";
    out << std::setprecision(10);
    for (std::size_t i = 0; i < report.points.size(); ++i) {
      const auto& p = report.points[i];
      for (std::size_t k = 0; k < report.keys.size(); ++k)
        out << csvCell(k < p.values.size() ? p.values[k]
                       : k == 0            ? number(p.value, 10)
                                           : std::string())
            << ",";
      out << p.particles << "," << p.stressPoints << "," << p.steps << "," << p.wallSeconds << ","
          << p.meshSeconds;
      for (std::size_t k = 0; k < report.outputs.size(); ++k) {
        const double m = k < p.measured.size() ? p.measured[k] : kNaN;
        out << ",";
        if (std::isfinite(m)) out << m;
        if (report.outputs[k].kind == "peak") {
          out << ",";
          if (k < p.peakTime.size() && std::isfinite(p.peakTime[k])) out << p.peakTime[k];
        }
        out << ",";
        if (k < p.errorPct.size() && std::isfinite(p.errorPct[k])) out << p.errorPct[k];
      }
      out << ",";
      if (std::isfinite(p.maxErrorPct)) out << p.maxErrorPct;
      out << "," << int(p.pareto) << "," << int(report.recommended && *report.recommended == i)
          << "," << p.status << "," << csvCell(p.message) << "\n";
    }
  });
}

std::vector<std::vector<std::string>> studyCases(const StudyOptions& opt,
                                                 std::vector<std::string>& keys,
                                                 double sceneSpacing) {
  std::vector<std::vector<std::string>> cases;
  if (!opt.casesCsv.empty()) {
    if (!opt.keys.empty() || !opt.values.empty())
      throw StudyKeyError("--cases " + opt.casesCsv +
                          ": give the keys and values either in the CSV or as --key/--values, "
                          "not both");
    std::ifstream in(opt.casesCsv);
    if (!in) throw Error(opt.casesCsv + ": cannot open the cases file");
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
      ++lineNo;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
      const auto cells = split(line, ',');
      if (keys.empty()) {
        keys = cells;
        for (const auto& k : keys)
          if (k.empty())
            throw Error(opt.casesCsv, lineNo, "header",
                        "an empty key, expected scene paths such as resolution.spacing");
        continue;
      }
      if (cells.size() != keys.size() ||
          std::any_of(cells.begin(), cells.end(), [](const std::string& c) { return c.empty(); }))
        throw Error(opt.casesCsv, lineNo, "",
                    "" + std::to_string(cells.size()) + " values, expected one for each of the " +
                        std::to_string(keys.size()) + " keys of the header");
      cases.push_back(cells);
    }
    if (keys.empty()) throw Error(opt.casesCsv + ": empty, expected a header of keys and cases");
    if (cases.empty()) throw Error(opt.casesCsv + ": a header and no case, expected case rows");
    return cases;
  }
  keys = opt.keys;
  std::vector<std::vector<std::string>> values = opt.values;
  if (keys.empty()) keys = {"resolution.spacing"};
  if (values.size() > keys.size())
    throw StudyKeyError("--values: " + std::to_string(values.size()) + " lists for " +
                        std::to_string(keys.size()) +
                        " keys, expected one --values after each --key");
  values.resize(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j)
      if (keys[j] == keys[k]) throw StudyKeyError("--key " + keys[k] + ": given twice");
    if (values[k].empty()) {
      if (keys[k] != "resolution.spacing")
        throw StudyKeyError("--values: required for --key " + keys[k] +
                            " (only resolution.spacing has a default sweep)");
      for (double f : {2.0, 1.5, 1.0, 0.75}) values[k].push_back(number(sceneSpacing * f, 12));
    }
    for (const auto& v : values[k])
      if (v.empty()) throw StudyKeyError("--values for " + keys[k] + ": an empty value");
  }
  cases.push_back({});
  for (const auto& list : values) {
    std::vector<std::vector<std::string>> grown;
    for (const auto& c : cases)
      for (const auto& v : list) {
        grown.push_back(c);
        grown.back().push_back(v);
      }
    cases = std::move(grown);
  }
  if (cases.size() < 2) throw StudyKeyError("--values: give at least two settings to compare");
  return cases;
}

StudyReport runStudy(const StudyOptions& opt, const StudyRunner& runner) {
  std::mutex sayMutex;
  auto say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(sayMutex);
    if (opt.say) opt.say(line);
  };
  std::ifstream in(opt.scenePath);
  if (!in) throw Error(opt.scenePath + ": cannot open the scene file");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const Scene base = parseSceneText(text, opt.scenePath);

  StudyReport report;
  std::string outputSpec = opt.outputs;
  if (outputSpec.empty()) {
    if (base.output.gauges.empty())
      outputSpec = "energy";
    else
      outputSpec = base.output.gauges.front().name + ":peak," + base.output.gauges.front().name +
                   ":final,energy";
  }
  report.outputs = parseStudyOutputs(outputSpec);
  for (const auto& o : report.outputs)
    if (!o.gauge.empty() && std::none_of(base.output.gauges.begin(), base.output.gauges.end(),
                                         [&](const Gauge& g) { return g.name == o.gauge; }))
      throw Error(opt.scenePath + ": --output names gauge '" + o.gauge +
                  "', which the scene does not have (output.gauges)");

  const auto cases = studyCases(opt, report.keys, base.resolution.spacing);
  const auto& keys = report.keys;
  const std::size_t n = cases.size();
  auto runDirOf = [&](std::size_t i) {
    return (fs::path(opt.outDir) / ("run-" + std::to_string(i + 1))).string();
  };

  // Every case is edited and validated before the first run, so that a key the scene does not
  // have fails now rather than after an hour of runs. A value the scene refuses is a failed
  // case; the scene is parsed under the run's own scene.yaml, to which its line numbers refer.
  std::vector<std::string> edited(n);
  std::vector<Scene> scenes(n);
  std::vector<StudyPoint> pts(n);
  std::string firstRefusal;
  for (std::size_t i = 0; i < n; ++i) {
    StudyPoint& p = pts[i];
    p.values = cases[i];
    p.value = numberOr(cases[i][0], kNaN);
    p.resultsPath = (fs::path(runDirOf(i)) / "results.h5").string();
    const std::string scenePath = (fs::path(runDirOf(i)) / "scene.yaml").string();
    edited[i] = text;
    std::vector<bool> created(keys.size(), false);
    for (std::size_t k = 0; k < keys.size(); ++k) {
      bool c = false;
      edited[i] = overrideSceneKey(edited[i], keys[k], cases[i][k], &c);
      created[k] = c;
    }
    try {
      // Relative files (a .geo, a pressure table) are the original scene's.
      scenes[i] =
          parseSceneText(edited[i], scenePath, fs::absolute(opt.scenePath).parent_path().string());
    } catch (const Error& e) {
      // A key that was not in the scene and that the scene refuses is a mistyped key.
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (created[k] &&
            std::string(e.what()).find(shortKey(keys[k]) + ": unknown key") != std::string::npos)
          throw StudyKeyError("--key " + keys[k] + ": not in the scene " + opt.scenePath +
                              ", and the scene refuses it: " + e.what());
      p.status = "failed";
      p.message = std::string("the scene does not validate: ") + e.what();
      if (firstRefusal.empty()) firstRefusal = caseLabel(keys, cases[i]) + ": " + e.what();
      continue;
    }
    for (const auto& w : scenes[i].warnings)
      if (std::find(report.warnings.begin(), report.warnings.end(), w) == report.warnings.end())
        report.warnings.push_back(w);
  }
  if (std::all_of(pts.begin(), pts.end(), [](const StudyPoint& p) { return p.status != "ok"; }))
    throw Error("every case of the study is refused by the scene; the first: " + firstRefusal);

  fs::create_directories(opt.outDir);
  const int jobs = std::max(1, std::min<int>(opt.jobs, int(n)));
  const int threadsEach = std::max(1, opt.threads / jobs);
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (std::size_t i; (i = next++) < n;) {
      StudyPoint& p = pts[i];
      if (p.status != "ok") continue;
      const std::string runDir = runDirOf(i);
      const std::string hash = textHash(edited[i]);
      const std::string record = (fs::path(runDir) / "case.txt").string();
      const std::string label = "run " + std::to_string(i + 1) + "/" + std::to_string(n) + ", " +
                                caseLabel(keys, cases[i]);
      if (opt.resume && fs::exists(p.resultsPath))
        if (auto done = readCaseRecord(record, hash)) {
          done->values = p.values;
          done->value = p.value;
          done->resultsPath = p.resultsPath;
          done->resumed = true;
          p = *done;
          say("study: " + label + ": finished before, kept (--resume)");
          continue;
        }
      try {
        fs::create_directories(runDir);
        std::error_code ec;
        fs::remove(record, ec);  // a rerun case is unfinished until it has finished again
        post::writeFileAtomically((fs::path(runDir) / "scene.yaml").string(),
                                  [&](std::ostream& out) { out << edited[i]; });
        say("study: " + label);
        StudyPoint got = runner(scenes[i], runDir, threadsEach);
        got.values = p.values;
        got.value = p.value;
        if (got.resultsPath.empty()) got.resultsPath = p.resultsPath;
        p = got;
        writeCaseRecord(record, hash, p);
        say("study:   " + label + ": " + std::to_string(p.particles) + " particles, " +
            std::to_string(p.steps) + " steps, " + number(p.wallSeconds, 4) + " s");
      } catch (const std::exception& e) {
        p.status = "failed";
        p.message = e.what();
        say("study:   " + label + ": failed: " + p.message);
      }
    }
  };
  if (jobs == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  // Measured here, one case after the other: the HDF5 library may not be thread-safe.
  for (auto& p : pts) {
    if (p.status != "ok") continue;
    try {
      measureOutputs(p.resultsPath, report.outputs, p);
    } catch (const Error& e) {
      p.status = "failed";
      p.message = e.what();
    }
  }
  for (auto& p : pts) {
    if (p.status == "ok") continue;
    ++report.failed;
    p.measured.assign(report.outputs.size(), kNaN);
    p.peakTime.assign(report.outputs.size(), kNaN);
  }
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < n; ++i)
    if (pts[i].status == "ok") ok.push_back(i);

  // The reference: the finest spacing (later cases on a tie), or the last case that ran.
  const auto spacingKey = std::find_if(keys.begin(), keys.end(), isSpacingKey);
  std::optional<std::size_t> finestOpt;
  for (std::size_t i : ok) {
    if (!finestOpt) {
      finestOpt = i;
      continue;
    }
    if (spacingKey == keys.end()) {
      finestOpt = i;
      continue;
    }
    const std::size_t k = std::size_t(spacingKey - keys.begin());
    if (numberOr(cases[i][k], kNaN) <= numberOr(cases[*finestOpt][k], kNaN)) finestOpt = i;
  }

  std::optional<post::Curve> refCurve;
  std::string refGauge;
  if (!opt.referenceCsv.empty()) {
    refCurve = post::readReferenceCurve(opt.referenceCsv);
    for (const auto& o : report.outputs)
      if (!o.gauge.empty()) {
        refGauge = o.gauge;
        break;
      }
    if (refGauge.empty())
      report.warnings.push_back("--reference given but no gauge output to compare it with");
  }
  const double endTime = base.solver.endTime;
  bool finestIsReference = false;
  for (std::size_t k = 0; k < report.outputs.size(); ++k) {
    const auto& o = report.outputs[k];
    for (auto& p : pts) p.errorPct.push_back(kNaN);
    if (o.kind == "energy") {
      for (std::size_t i : ok) pts[i].errorPct[k] = pts[i].measured[k];  // its own error
      continue;
    }
    double ref = kNaN;
    bool fromCsv = false;
    if (refCurve && o.gauge == refGauge) {
      fromCsv = true;
      if (o.kind == "final") {
        if (refCurve->t.back() < endTime * 0.999)
          report.warnings.push_back("reference curve ends at " + number(refCurve->t.back()) +
                                    " s, before the run's end " + number(endTime) +
                                    " s: its last value is used for 'final'");
        ref = std::abs(interpolate(refCurve->t, refCurve->v, endTime));
      } else {
        ref = 0.0;
        for (std::size_t i = 0; i < refCurve->t.size(); ++i)
          if (refCurve->t[i] <= endTime * 1.000001) ref = std::max(ref, std::abs(refCurve->v[i]));
      }
    } else {
      ref = pts[*finestOpt].measured[k];
      finestIsReference = true;
    }
    for (std::size_t i : ok) {
      double e = kNaN;
      if ((fromCsv || i != *finestOpt) && ref != 0.0)
        e = 100.0 * (pts[i].measured[k] - ref) / std::abs(ref);
      else if ((fromCsv || i != *finestOpt) && pts[i].measured[k] == 0.0)
        e = 0.0;  // both zero (e.g. no damage anywhere)
      pts[i].errorPct[k] = e;
    }
  }
  if (finestIsReference) report.reference = *finestOpt;
  for (auto& p : pts) {
    p.maxErrorPct = 0.0;
    for (double e : p.errorPct) {
      if (!std::isfinite(e)) {  // an output without a reference: the whole error is unknown
        p.maxErrorPct = kNaN;
        break;
      }
      p.maxErrorPct = std::max(p.maxErrorPct, std::abs(e));
    }
  }
  {
    std::vector<double> cost, err;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(pts[i].maxErrorPct)) {
        cost.push_back(pts[i].wallSeconds);
        err.push_back(pts[i].maxErrorPct);
        idx.push_back(i);
      }
    for (std::size_t k : paretoFront(cost, err)) pts[idx[k]].pareto = true;
  }

  // Observed orders from the three finest spacings that ran, for a sweep of the spacing alone.
  std::vector<std::size_t> byValue = ok;
  std::sort(byValue.begin(), byValue.end(),
            [&](std::size_t a, std::size_t b) { return pts[a].value > pts[b].value; });
  const std::string& key0 = keys.front();
  for (std::size_t k = 0; k < report.outputs.size(); ++k) {
    const std::string label = report.outputs[k].label();
    if (report.outputs[k].kind == "energy") {
      report.orderText.push_back(label + ": order not computed (an imbalance, not a quantity)");
    } else if (keys.size() > 1) {
      report.orderText.push_back(label + ": order not computed (several keys)");
    } else if (!isSpacingKey(key0)) {
      report.orderText.push_back(label + ": order not computed (" + key0 + " is not a spacing)");
    } else if (byValue.size() < 3) {
      report.orderText.push_back(label + ": order needs three spacings that ran");
    } else {
      const std::size_t m = byValue.size();
      const std::size_t a = byValue[m - 3], b = byValue[m - 2], c = byValue[m - 1];
      const auto p = observedOrder(pts[a].value, pts[b].value, pts[c].value, pts[a].measured[k],
                                   pts[b].measured[k], pts[c].measured[k]);
      report.orderText.push_back(
          label + ": " +
          (p ? "observed order p = " + number(*p, 3)
             : std::string("not in the asymptotic range (differences do not shrink as "
                           "f = f_inf + C h^p requires)")) +
          " from " + key0 + " = " + number(pts[a].value, 4) + ", " + number(pts[b].value, 4) +
          ", " + number(pts[c].value, 4));
    }
  }
  report.recommended = recommend(pts, opt.tolerancePct, report.reference);

  // The table.
  std::ostringstream t;
  std::vector<int> keyWidth;
  for (const auto& key : keys) {
    int w = std::max<int>(12, int(shortKey(key).size()) + 2);
    for (const auto& c : cases) w = std::max<int>(w, int(c[&key - &keys[0]].size()) + 2);
    keyWidth.push_back(w);
  }
  std::vector<int> outWidth;
  for (const auto& o : report.outputs)
    outWidth.push_back(std::max<int>(18, int(o.label().size()) + 5));
  for (std::size_t k = 0; k < keys.size(); ++k)
    t << std::left << std::setw(keyWidth[k]) << shortKey(keys[k]);
  t << std::right << std::setw(10) << "particles" << std::setw(9) << "stress" << std::setw(8)
    << "steps" << std::setw(10) << "wall s";
  for (const auto& o : report.outputs) {
    const std::string unit = o.kind == "energy"                        ? " %"
                             : o.kind == "damage" || o.kind == "holes" ? " m2"
                             : o.kind == "plastic"                     ? " MJ"
                                                                       : " mm";
    t << std::setw(outWidth[&o - &report.outputs[0]]) << (o.label() + unit) << std::setw(9)
      << "err %";
  }
  t << std::setw(9) << "max %"
    << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = pts[i];
    for (std::size_t k = 0; k < keys.size(); ++k)
      t << std::left << std::setw(keyWidth[k]) << p.values[k];
    t << std::right;
    if (p.status != "ok") {
      t << "  failed: " << split(p.message, '\n').front() << "\n";
      continue;
    }
    t << std::setw(10) << p.particles << std::setw(9) << p.stressPoints << std::setw(8) << p.steps
      << std::setw(10) << number(p.wallSeconds, 4);
    for (std::size_t k = 0; k < report.outputs.size(); ++k) {
      const std::string& kind = report.outputs[k].kind;
      const double scale = kind == "peak" || kind == "final" ? 1e3 : kind == "plastic" ? 1e-6 : 1.0;
      std::string v = number(p.measured[k] * scale, 5);
      if (report.outputs[k].kind == "peak") v += " @" + number(p.peakTime[k] * 1e3, 3) + "ms";
      t << std::setw(outWidth[k]) << v << std::setw(9)
        << (std::isfinite(p.errorPct[k]) ? number(p.errorPct[k], 3) : std::string("ref"));
    }
    t << std::setw(9) << (std::isfinite(p.maxErrorPct) ? number(p.maxErrorPct, 3) : "-")
      << (p.pareto ? " *" : "") << (p.resumed ? " (kept)" : "") << "\n";
  }
  t << "* on the Pareto front (no other run is both cheaper and more accurate)\n";
  t << "errors against "
    << (refCurve
            ? "the reference curve " + opt.referenceCsv + " (gauge " + refGauge + ")" +
                  (finestIsReference ? " and the reference run (others)" : "")
            : std::string(spacingKey != keys.end() ? "the finest run" : "the last case that ran"))
    << "\n";
  for (const auto& line : report.orderText) t << line << "\n";
  if (report.recommended) {
    const auto& p = pts[*report.recommended];
    std::string assigned;
    for (std::size_t k = 0; k < keys.size(); ++k)
      assigned += (k ? ", " : "") + keys[k] + " = " + p.values[k];
    t << "recommended: " << assigned << " (" << p.particles << " particles, "
      << number(p.wallSeconds, 4) << " s, max error " << number(p.maxErrorPct, 3) << "% within "
      << number(opt.tolerancePct, 3) << "%)\n";
  } else {
    t << "recommended: none of the settings meets the tolerance of " << number(opt.tolerancePct, 3)
      << "%" << (report.reference ? " (the reference run's own error is unknown)" : "") << "\n";
  }
  if (report.failed > 0)
    t << report.failed << " of " << n << " cases failed (status and message in study.csv)\n";
  report.points = std::move(pts);
  report.table = t.str();

  report.csvPath = (fs::path(opt.outDir) / "study.csv").string();
  writeStudyCsv(report, report.csvPath);
  if (opt.picture) {
    // plotCurves finds or starts the display itself (display.cpp) and says why it cannot.
    const std::string png = (fs::path(opt.outDir) / "study.png").string();
    try {
      drawPicture(report, opt.width, opt.height, png);
      report.pngPath = png;
    } catch (const Error& e) {  // the table and CSV stand without the picture
      report.warnings.push_back("study.png not drawn: " + std::string(e.what()));
    }
    try {
      report.responsePngPaths = drawResponses(report, opt.width, opt.height, opt.outDir);
    } catch (const Error& e) {
      report.warnings.push_back("response pictures not drawn: " + std::string(e.what()));
    }
  }
  return report;
}

}  // namespace shiprk
