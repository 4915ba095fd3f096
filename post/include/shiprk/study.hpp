// Speed against accuracy: sweep one scene key (usually resolution.spacing), run each setting,
// measure chosen outputs and the cost, and say which setting is the cheapest that is accurate
// enough (docs/accuracy-vs-cost.md). The meshing and running is injected (StudyRunner), so
// that this post-stage piece does not depend on the mesher or the solver; `shiprk study` wires
// them in.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

/// A --key that names nothing in the scene (a list index out of range, an entry name the list
/// does not hold, a step under a single value): a usage error, not a scene error.
class StudyKeyError : public Error {
 public:
  using Error::Error;
};

/// Sets the scene path `key` of a YAML scene text to `value` (YAML scalar text) and re-emits the
/// text with yaml-cpp (comments are lost; every other key is kept). Path grammar: map keys
/// joined by '.', list items by index (`loads[0].charge_mass`, `loads.0.charge_mass`, a vector
/// component `loads[0].charge_position[2]`) or by the entry's `name` (`geometry.plate.thickness`).
/// A missing last map key, and missing maps on the way, are created; `*created` says so.
/// Throws StudyKeyError, naming the path and what exists there, when a step finds nothing (or a
/// map or list where the value goes), and shiprk::Error when the text is not YAML.
std::string overrideSceneKey(const std::string& yamlText, const std::string& key,
                             const std::string& value, bool* created = nullptr);

/// One measured output of a run. Kinds: "peak" (peak |u| along the gauge's dominant component
/// [m], and its time [s]), "final" (|u| along that component at the last sample [m]), "energy"
/// (the run's energy imbalance [%], its own error), "damage" (area of the largest damage
/// region at the last frame [m²]).
struct StudyOutput {
  std::string gauge;  ///< for peak / final
  std::string kind;
  std::string label() const { return gauge.empty() ? kind : gauge + ":" + kind; }
};
/// Parses "centre:peak,centre:final,energy,damage,holes,plastic". Throws shiprk::Error on an
/// unknown kind.
std::vector<StudyOutput> parseStudyOutputs(const std::string& spec);

/// What one setting cost and gave.
struct StudyPoint {
  double value = 0.0;               ///< the first key's value (NaN when it is not a number)
  std::vector<std::string> values;  ///< every key's value, as given
  std::string status = "ok";        ///< "ok", or "failed": the run (or its scene) failed
  std::string message;              ///< why it failed (one line); empty when ok
  bool resumed = false;             ///< taken from a finished earlier run (--resume)
  long particles = 0, stressPoints = 0, steps = 0;
  double wallSeconds = 0.0;      ///< solver wall time [s] (the cost)
  double meshSeconds = 0.0;      ///< [s]
  std::vector<double> measured;  ///< one per output (units per StudyOutput)
  std::vector<double> peakTime;  ///< [s], for "peak" outputs, else NaN
  std::vector<double> errorPct;  ///< 100 (x − x_ref)/|x_ref|; NaN for the reference run itself
  double maxErrorPct = 0.0;      ///< max |errorPct| over outputs (NaN-free); governs
  bool pareto = false;
  std::string resultsPath;
};

/// Reads a results file and measures the outputs (peakTime filled for "peak").
void measureOutputs(const std::string& resultsPath, const std::vector<StudyOutput>& outputs,
                    StudyPoint& point);

/// Indices of the points not dominated in (cost, error): no other point is at most as costly
/// and at most as wrong, and better in one. Sorted by cost.
std::vector<std::size_t> paretoFront(const std::vector<double>& cost,
                                     const std::vector<double>& error);

/// Observed order of convergence from three resolutions h1 > h2 > h3 with values f1, f2, f3,
/// assuming f = f∞ + C h^p: p = ln(|f1 − f2| / |f2 − f3|) / ln r for a constant ratio r, else
/// the p solving (f1−f2)/(f2−f3) = r23^p (r12^p − 1)/(r23^p − 1). Empty when the differences
/// change sign, do not shrink as the model requires, or vanish ("not in the asymptotic range").
std::optional<double> observedOrder(double h1, double h2, double h3, double f1, double f2,
                                    double f3);

/// Index of the cheapest (least wallSeconds) point whose maxErrorPct is within tolerancePct,
/// leaving out `exclude` (the reference run, which meets it trivially); empty if none does.
std::optional<std::size_t> recommend(const std::vector<StudyPoint>& points, double tolerancePct,
                                     std::optional<std::size_t> exclude);

/// Meshes and runs `scene` (also in runDir/scene.yaml) with `threads` threads, results into
/// runDir/results.h5; fills the cost, not the outputs. Throws shiprk::Error when the run fails.
/// With jobs > 1 it is called from several threads at once.
using StudyRunner =
    std::function<StudyPoint(const Scene& scene, const std::string& runDir, int threads)>;

struct StudyOptions {
  std::string scenePath;
  /// Keys to sweep, each with its values (texts, coarse to fine): the cases are every
  /// combination, the first key varying slowest. Empty: resolution.spacing at the scene's
  /// spacing × {2, 1.5, 1, 0.75}; a key with no values gets that default when it is
  /// resolution.spacing.
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
  std::string casesCsv;      ///< instead of keys/values: a header of keys, one case per row
  int jobs = 1;              ///< cases run at once
  int threads = 1;           ///< threads in all, shared among the jobs (at least 1 each)
  bool resume = false;       ///< keep the finished runs of the same scene text in outDir
  std::string outputs;       ///< empty: FIRSTGAUGE:peak,FIRSTGAUGE:final,energy
  std::string referenceCsv;  ///< CSV (time_s, value): gauge outputs compared with it
  double tolerancePct = 2.0;
  std::string outDir = "study";
  bool picture = true;
  int width = 1000, height = 700;
  std::function<void(const std::string&)> say;  ///< progress lines; may be empty
};

struct StudyReport {
  std::vector<StudyOutput> outputs;
  std::vector<std::string> keys;
  std::vector<StudyPoint> points;        ///< in case order, whatever finished first
  std::size_t failed = 0;                ///< cases whose status is "failed"
  std::optional<std::size_t> reference;  ///< index of the run used as reference (none: CSV)
  std::vector<std::string> orderText;    ///< one per output
  std::optional<std::size_t> recommended;
  std::string table;             ///< the printed table, recommendation included
  std::string csvPath, pngPath;  ///< pngPath empty when no picture was drawn
  /// For a sweep of one key that is not a spacing (a load, a thickness, ...): one picture per
  /// output of the measured value against the key's value (study_OUTPUT.png).
  std::vector<std::string> responsePngPaths;
  std::vector<std::string> warnings;
};

/// Parses a percentage: "2%" or "2" both mean 2 %. Throws shiprk::Error unless positive.
double parseTolerancePct(const std::string& text);

/// The cases of a study: every combination of the keys' values (first key slowest), or the rows
/// of opt.casesCsv. Throws StudyKeyError on a malformed command line or CSV.
std::vector<std::vector<std::string>> studyCases(const StudyOptions& options,
                                                 std::vector<std::string>& keys,
                                                 double sceneSpacing);

/// Runs the study: every case, outputs, errors, orders, Pareto front, recommendation;
/// writes OUT/study.csv and (where VTK can render) OUT/study.png. A case that fails is a row with
/// status "failed" and its message, and the others go on. Throws shiprk::Error when no case
/// can run (all refused by the scene), StudyKeyError on a key the scene does not have.
StudyReport runStudy(const StudyOptions& options, const StudyRunner& runner);

/// Writes study.csv: header with units, one row per point (docs/accuracy-vs-cost.md).
void writeStudyCsv(const StudyReport& report, const std::string& path);

}  // namespace shiprk
