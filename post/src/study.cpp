// Speed against accuracy study (shiprk study): sweep a scene key, run, measure, compare.
#include "shiprk/study.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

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
  if (isSpacingKey(key)) return "_m";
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

void drawPicture(const StudyReport& report, const std::string& key, int width, int height,
                 const std::string& path) {
  std::vector<post::Curve> curves;
  std::vector<double> cost, error;
  std::vector<std::size_t> drawn;
  for (std::size_t i = 0; i < report.points.size(); ++i) {
    const auto& p = report.points[i];
    if (!(std::isfinite(p.maxErrorPct) && p.maxErrorPct > 0.0 && p.wallSeconds > 0.0)) continue;
    post::Curve c;
    c.name = key + " " + number(p.value, 4) + (p.pareto ? " *" : "");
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

}  // namespace

std::string overrideSceneKey(const std::string& yamlText, const std::string& dottedKey,
                             const std::string& value) {
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw Error("scene text: not YAML (" + std::string(e.what()) + "), cannot set " + dottedKey);
  }
  const auto path = split(dottedKey, '.');
  if (dottedKey.empty() ||
      std::any_of(path.begin(), path.end(), [](const std::string& s) { return s.empty(); }))
    throw Error("--key '" + dottedKey + "': expected a dotted key path like resolution.spacing");
  if (!root.IsMap()) throw Error("scene text: expected a map at the top, cannot set " + dottedKey);
  YAML::Node node = root;  // reset(), not '=': assigning a yaml-cpp node overwrites its content
  std::string walked;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    walked += (walked.empty() ? "" : ".") + path[i];
    YAML::Node next = node[path[i]];
    if (!next.IsDefined() || next.IsNull()) {
      next = YAML::Node(YAML::NodeType::Map);
      node[path[i]] = next;
      next.reset(node[path[i]]);
    } else if (!next.IsMap()) {
      throw Error("scene key " + walked + ": is not a map, cannot set " + dottedKey + " under it");
    }
    node.reset(next);
  }
  const YAML::Node leaf = node[path.back()];
  if (leaf.IsDefined() && (leaf.IsMap() || leaf.IsSequence()))
    throw Error("scene key " + dottedKey + ": holds a " + (leaf.IsMap() ? "map" : "list") +
                ", expected a single value to replace");
  node[path.back()] = value;
  YAML::Emitter out;
  out << root;
  if (!out.good()) throw Error("scene text: cannot write it back after setting " + dottedKey);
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

void writeStudyCsv(const StudyReport& report, const std::string& key, const std::string& path) {
  post::writeFileAtomically(path, [&](std::ostream& out) {
    out << post::fileSafe(key) << keyUnit(key) << ",particles,stress_points,steps,wall_s,mesh_s";
    for (const auto& o : report.outputs) {
      const std::string stem = columnStem(o);
      out << "," << stem << outputUnit(o);
      if (o.kind == "peak") out << "," << stem << "_time_s";
      out << "," << stem << "_error_pct";
    }
    out << ",max_error_pct,pareto,recommended\n";
    out << std::setprecision(10);
    for (std::size_t i = 0; i < report.points.size(); ++i) {
      const auto& p = report.points[i];
      out << p.value << "," << p.particles << "," << p.stressPoints << "," << p.steps << ","
          << p.wallSeconds << "," << p.meshSeconds;
      for (std::size_t k = 0; k < report.outputs.size(); ++k) {
        out << "," << p.measured[k];
        if (report.outputs[k].kind == "peak") out << "," << p.peakTime[k];
        out << ",";
        if (std::isfinite(p.errorPct[k])) out << p.errorPct[k];
      }
      out << ",";
      if (std::isfinite(p.maxErrorPct)) out << p.maxErrorPct;
      out << "," << int(p.pareto) << "," << int(report.recommended && *report.recommended == i)
          << "\n";
    }
  });
}

StudyReport runStudy(const StudyOptions& opt, const StudyRunner& runner) {
  auto say = [&](const std::string& line) {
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

  std::vector<double> values = opt.values;
  if (values.empty()) {
    if (opt.key != "resolution.spacing")
      throw Error("--values: required when the key is not resolution.spacing (" + opt.key + ")");
    for (double f : {2.0, 1.5, 1.0, 0.75}) values.push_back(base.resolution.spacing * f);
  }
  if (values.size() < 2) throw Error("--values: give at least two settings to compare");

  // Every setting is edited and validated before the first run, so that a bad value fails now
  // rather than after an hour of runs.
  std::vector<std::string> edited(values.size());
  std::vector<Scene> scenes(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string valueText = number(values[i], 12);
    edited[i] = overrideSceneKey(text, opt.key, valueText);
    try {
      scenes[i] = parseSceneText(edited[i], opt.scenePath);
    } catch (const Error& e) {
      throw Error(opt.key + " = " + valueText + ": the scene does not validate:\n" + e.what());
    }
    for (const auto& w : scenes[i].warnings)
      if (std::find(report.warnings.begin(), report.warnings.end(), w) == report.warnings.end())
        report.warnings.push_back(w);
  }
  fs::create_directories(opt.outDir);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string valueText = number(values[i], 12);
    const std::string runDir = (fs::path(opt.outDir) / ("run-" + std::to_string(i + 1))).string();
    fs::create_directories(runDir);
    {
      std::ofstream copy(fs::path(runDir) / "scene.yaml");
      copy << edited[i];
    }
    say("study: run " + std::to_string(i + 1) + "/" + std::to_string(values.size()) + ", " +
        opt.key + " = " + valueText);
    StudyPoint p;
    try {
      p = runner(scenes[i], runDir);
    } catch (const Error& e) {  // line numbers refer to the edited scene, not the user's file
      throw Error("study run " + std::to_string(i + 1) + ", " + opt.key + " = " + valueText +
                  " (edited scene " + (fs::path(runDir) / "scene.yaml").string() +
                  ", to which line numbers refer): " + e.what());
    }
    p.value = values[i];
    if (p.resultsPath.empty()) p.resultsPath = (fs::path(runDir) / "results.h5").string();
    measureOutputs(p.resultsPath, report.outputs, p);
    say("study:   " + std::to_string(p.particles) + " particles, " + std::to_string(p.steps) +
        " steps, " + number(p.wallSeconds, 4) + " s");
    report.points.push_back(std::move(p));
  }
  auto& pts = report.points;

  // The reference: the finest spacing, or for other keys the last value (listed coarse to fine).
  std::size_t finest = pts.size() - 1;
  if (isSpacingKey(opt.key))
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (pts[i].value < pts[finest].value) finest = i;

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
    double ref = kNaN;
    bool fromCsv = false;
    if (o.kind == "energy") {
      for (auto& p : pts) p.errorPct.push_back(p.measured[k]);  // the imbalance is its own error
      continue;
    }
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
      ref = pts[finest].measured[k];
      finestIsReference = true;
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      double e = kNaN;
      if ((fromCsv || i != finest) && ref != 0.0)
        e = 100.0 * (pts[i].measured[k] - ref) / std::abs(ref);
      else if ((fromCsv || i != finest) && pts[i].measured[k] == 0.0)
        e = 0.0;  // both zero (e.g. no damage anywhere)
      pts[i].errorPct.push_back(e);
    }
  }
  if (finestIsReference) report.reference = finest;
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
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (std::isfinite(pts[i].maxErrorPct)) {
        cost.push_back(pts[i].wallSeconds);
        err.push_back(pts[i].maxErrorPct);
        idx.push_back(i);
      }
    for (std::size_t k : paretoFront(cost, err)) pts[idx[k]].pareto = true;
  }

  // Observed orders from the three finest spacings.
  std::vector<std::size_t> byValue(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) byValue[i] = i;
  std::sort(byValue.begin(), byValue.end(),
            [&](std::size_t a, std::size_t b) { return pts[a].value > pts[b].value; });
  for (std::size_t k = 0; k < report.outputs.size(); ++k) {
    const std::string label = report.outputs[k].label();
    if (report.outputs[k].kind == "energy") {
      report.orderText.push_back(label + ": order not computed (an imbalance, not a quantity)");
    } else if (!isSpacingKey(opt.key)) {
      report.orderText.push_back(label + ": order not computed (" + opt.key + " is not a spacing)");
    } else if (pts.size() < 3) {
      report.orderText.push_back(label + ": order needs three spacings");
    } else {
      const std::size_t a = byValue[pts.size() - 3], b = byValue[pts.size() - 2],
                        c = byValue[pts.size() - 1];
      const auto p = observedOrder(pts[a].value, pts[b].value, pts[c].value, pts[a].measured[k],
                                   pts[b].measured[k], pts[c].measured[k]);
      report.orderText.push_back(
          label + ": " +
          (p ? "observed order p = " + number(*p, 3)
             : std::string("not in the asymptotic range (differences do not shrink as "
                           "f = f_inf + C h^p requires)")) +
          " from " + opt.key + " = " + number(pts[a].value, 4) + ", " + number(pts[b].value, 4) +
          ", " + number(pts[c].value, 4));
    }
  }
  report.recommended = recommend(pts, opt.tolerancePct, report.reference);

  // The table.
  std::ostringstream t;
  t << std::left << std::setw(12) << opt.key.substr(opt.key.rfind('.') + 1) << std::right
    << std::setw(10) << "particles" << std::setw(9) << "stress" << std::setw(8) << "steps"
    << std::setw(10) << "wall s";
  for (const auto& o : report.outputs) {
    const std::string unit = o.kind == "energy"                        ? " %"
                             : o.kind == "damage" || o.kind == "holes" ? " m2"
                             : o.kind == "plastic"                     ? " MJ"
                                                                       : " mm";
    t << std::setw(16) << (o.label() + unit) << std::setw(9) << "err %";
  }
  t << std::setw(9) << "max %"
    << "\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    t << std::left << std::setw(12) << number(p.value, 5) << std::right << std::setw(10)
      << p.particles << std::setw(9) << p.stressPoints << std::setw(8) << p.steps << std::setw(10)
      << number(p.wallSeconds, 4);
    for (std::size_t k = 0; k < report.outputs.size(); ++k) {
      const std::string& kind = report.outputs[k].kind;
      const double scale = kind == "peak" || kind == "final" ? 1e3 : kind == "plastic" ? 1e-6 : 1.0;
      std::string v = number(p.measured[k] * scale, 5);
      if (report.outputs[k].kind == "peak") v += " @" + number(p.peakTime[k] * 1e3, 3) + "ms";
      t << std::setw(16) << v << std::setw(9)
        << (std::isfinite(p.errorPct[k]) ? number(p.errorPct[k], 3) : std::string("ref"));
    }
    t << std::setw(9) << (std::isfinite(p.maxErrorPct) ? number(p.maxErrorPct, 3) : "-")
      << (p.pareto ? " *" : "") << "\n";
  }
  t << "* on the Pareto front (no other run is both cheaper and more accurate)\n";
  t << "errors against "
    << (refCurve ? "the reference curve " + opt.referenceCsv + " (gauge " + refGauge + ")" +
                       (finestIsReference ? " and the finest run (others)" : "")
                 : std::string("the finest run"))
    << "\n";
  for (const auto& line : report.orderText) t << line << "\n";
  if (report.recommended) {
    const auto& p = pts[*report.recommended];
    t << "recommended: " << opt.key << " = " << number(p.value, 6) << " (" << p.particles
      << " particles, " << number(p.wallSeconds, 4) << " s, max error " << number(p.maxErrorPct, 3)
      << "% within " << number(opt.tolerancePct, 3) << "%)\n";
  } else {
    t << "recommended: none of the settings meets the tolerance of " << number(opt.tolerancePct, 3)
      << "%"
      << (report.reference ? " (the finest run is the reference: its own error is unknown)" : "")
      << "\n";
  }
  report.table = t.str();

  report.csvPath = (fs::path(opt.outDir) / "study.csv").string();
  writeStudyCsv(report, opt.key, report.csvPath);
  if (opt.picture) {
    // plotCurves finds or starts the display itself (display.cpp) and says why it cannot.
    const std::string png = (fs::path(opt.outDir) / "study.png").string();
    try {
      drawPicture(report, opt.key, opt.width, opt.height, png);
      report.pngPath = png;
    } catch (const Error& e) {  // the table and CSV stand without the picture
      report.warnings.push_back("study.png not drawn: " + std::string(e.what()));
    }
  }
  return report;
}

}  // namespace shiprk
