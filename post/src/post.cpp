// postProcess: the whole post stage on one source of frames, in the order the user reads it:
// ParaView series, damage table, time-history tables, pictures, summary.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

namespace post {

namespace fs = std::filesystem;

std::string fileSafe(const std::string& name) {
  std::string s = name.empty() ? "unnamed" : name;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  return s;
}

namespace {

/// Indices of the frames nearest to the requested times, ascending, no repeats; all if none.
std::vector<std::size_t> selectFrames(const std::vector<double>& frameTimes,
                                      const std::vector<double>& wanted) {
  std::vector<std::size_t> idx;
  if (wanted.empty()) {
    for (std::size_t i = 0; i < frameTimes.size(); ++i) idx.push_back(i);
    return idx;
  }
  std::set<std::size_t> chosen;
  for (double t : wanted) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < frameTimes.size(); ++i)
      if (std::abs(frameTimes[i] - t) < std::abs(frameTimes[best] - t)) best = i;
    chosen.insert(best);
  }
  return {chosen.begin(), chosen.end()};
}

std::string frameName(const char* kind, std::size_t i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06zu.vtu", kind, i);
  return buf;
}

void writeText(const std::string& path, const std::string& text) {
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace

PostSummary run(const Source& src, const PostOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const ParticleModel& model = *src.model;
  const History& history = *src.history;
  checkHistory(history);
  if (src.times.empty()) throw Error(src.label + ": the results hold no frames");
  for (double t : opt.times)
    if (!std::isfinite(t)) throw Error("post: requested time is not a number");

  const fs::path out = opt.outDir.empty() ? fs::path(".") : fs::path(opt.outDir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw WriteError(out.string() + ": cannot create the output folder: " + ec.message());
  const std::string stem = fileSafe(opt.stem.empty() ? "results" : opt.stem);
  auto outPath = [&](const std::string& name) { return (out / (stem + name)).string(); };

  PostSummary summary;
  nlohmann::json warnings = nlohmann::json::array();
  const std::vector<std::size_t> selected = selectFrames(src.times, opt.times);
  summary.framesWritten = selected.size();

  // --- ParaView series: one .vtu per frame and part, the .pvd index last ---------------------
  Frame last;
  if (opt.writeVtk) {
    const std::string vtkDirName = stem + "_vtk";
    fs::create_directories(out / vtkDirName, ec);
    if (ec) throw WriteError((out / vtkDirName).string() + ": cannot create: " + ec.message());
    std::vector<PvdEntry> entries;
    for (std::size_t i : selected) {
      Frame f = src.frame(i);
      const std::string shell = vtkDirName + "/" + frameName("shell", i);
      const std::string parts = vtkDirName + "/" + frameName("particles", i);
      writeVtu(shellGrid(model, f), (out / shell).string());
      writeVtu(particleGrid(model, f), (out / parts).string());
      summary.files.push_back((out / shell).string());
      summary.files.push_back((out / parts).string());
      entries.push_back({f.time, 0, "shell", shell});
      entries.push_back({f.time, 1, "particles", parts});
      if (opt.writeThickShell) {
        const std::string thick = vtkDirName + "/" + frameName("thick_shell", i);
        writeVtu(thickShellGrid(model, f), (out / thick).string());
        summary.files.push_back((out / thick).string());
        entries.push_back({f.time, 2, "thick_shell", thick});
      }
      if (i == selected.back()) last = std::move(f);
    }
    writePvd(outPath(".pvd"), entries);
    summary.files.push_back(outPath(".pvd"));
  } else {
    last = src.frame(selected.back());
  }

  // --- XDMF index of the results file: ParaView and meshio read the HDF5 directly -------------
  if (opt.writeXdmf && src.xdmf) {
    try {
      src.xdmf(outPath(".xdmf"));
      summary.files.push_back(outPath(".xdmf"));
    } catch (const WriteError&) {
      throw;
    } catch (const Error& e) {
      warnings.push_back(std::string("no XDMF: ") + e.what());
    }
  }

  // --- damage at the last selected frame -----------------------------------------------------
  nlohmann::json damage = nlohmann::json::array();
  bool hasPlastic = true;
  try {
    summary.damage = findDamageRegions(model, last, opt.damageThreshold);
  } catch (const Error& e) {
    if (opt.damageThreshold < 0.0) throw;
    hasPlastic = false;
    warnings.push_back(std::string("no damage table: ") + e.what());
  }
  if (hasPlastic) {
    writeDamageCsv(summary.damage, outPath("_damage.csv"));
    damage = damageJson(summary.damage);
    writeText(outPath("_damage.json"), damage.dump(2) + "\n");
    summary.files.push_back(outPath("_damage.csv"));
    summary.files.push_back(outPath("_damage.json"));
  }
  // Holes where a material can tear (the frame's cell fields say which cells are torn).
  nlohmann::json holes = nlohmann::json::array();
  const bool canTear = hasPlastic && !erodedCells(model, last).empty();
  if (canTear) {
    summary.holes = findHoles(model, last);
    writeDamageCsv(summary.holes, outPath("_holes.csv"));
    holes = damageJson(summary.holes);
    writeText(outPath("_holes.json"), holes.dump(2) + "\n");
    summary.files.push_back(outPath("_holes.csv"));
    summary.files.push_back(outPath("_holes.json"));
  }

  // --- time histories --------------------------------------------------------------------------
  const bool hasHistory = !history.time.empty();
  std::vector<std::string> gaugeFile(history.gaugeNames.size());
  for (std::size_t g = 0; g < gaugeFile.size(); ++g) {
    gaugeFile[g] = "_gauge_" + fileSafe(history.gaugeNames[g]);
    for (std::size_t h = 0; h < g; ++h)  // two gauges whose names sanitise alike
      if (gaugeFile[h] == gaugeFile[g]) gaugeFile[g] += "_" + std::to_string(g);
  }
  if (hasHistory) {
    for (std::size_t g = 0; g < gaugeFile.size(); ++g) {
      writeGaugeCsv(history, g, outPath(gaugeFile[g] + ".csv"));
      summary.files.push_back(outPath(gaugeFile[g] + ".csv"));
    }
    writeEnergyCsv(history, outPath("_energies.csv"));
    summary.files.push_back(outPath("_energies.csv"));
  } else {
    warnings.push_back("no time histories: the history holds no samples");
  }

  // --- pictures ----------------------------------------------------------------------------------
  if (opt.writePictures && !canRender()) {
    warnings.push_back("pictures skipped: " + renderDisplay().reason);
  } else if (opt.writePictures) {
    const std::string contour = outPath("_" + fileSafe(opt.contourField) + ".png");
    bool contourDrawn = true;
    try {
      ContourStyle style;
      style.colorMap = opt.colorMap;
      if (!summary.damage.empty()) style.focus = summary.damage.front().centroid;
      for (const DamageRegion& r : summary.damage)
        style.peak = std::max(style.peak, r.peakPlasticStrain);
      renderContour(model, last, opt.contourField, opt.imageWidth, opt.imageHeight, opt.camera,
                    contour, style);
    } catch (const Error& e) {
      // An elastic or partial frame lacks the field: the other pictures are still worth making.
      if (std::string(e.what()).find("the frame has no") == std::string::npos) throw;
      warnings.push_back(std::string("no contour picture: ") + e.what());
      contourDrawn = false;
    }
    if (contourDrawn) summary.files.push_back(contour);
    if (hasHistory) {
      for (std::size_t g = 0; g < gaugeFile.size(); ++g) {
        const std::vector<double>& u = history.gaugeDisplacement[g];
        std::vector<Curve> curves(3);
        const char* names[3] = {"ux", "uy", "uz"};
        for (int c = 0; c < 3; ++c) {
          curves[c].name = names[c];
          curves[c].t = history.time;
          curves[c].v.resize(history.time.size());
          for (std::size_t s = 0; s < history.time.size(); ++s) curves[c].v[s] = 1e3 * u[3 * s + c];
        }
        if (g == 0 && !opt.referenceCurve.empty()) {
          Curve ref = readReferenceCurve(opt.referenceCurve);
          ref.name = "reference: " + ref.name;
          ref.reference = true;
          for (double& v : ref.v) v *= 1e3;  // m, as the gauge's CSV
          curves.push_back(std::move(ref));
        }
        std::string title = "gauge " + history.gaugeNames[g];
        if (g < history.gaugeParticle.size())
          title += " (particle " + std::to_string(history.gaugeParticle[g]) + ")";
        // Engineers read a structure's response in mm and ms.
        for (Curve& c : curves)
          for (double& t : c.t) t *= 1e3;
        plotCurves(curves, title, "time (ms)", "displacement (mm)", opt.imageWidth, opt.imageHeight,
                   outPath(gaugeFile[g] + ".png"));
        summary.files.push_back(outPath(gaugeFile[g] + ".png"));
      }
      std::vector<Curve> energies;
      const std::pair<const std::vector<double>*, const char*> series[] = {
          {&history.kineticEnergy, "kinetic"},
          {&history.internalEnergy, "internal"},
          {&history.plasticDissipation, "plastic dissipation"},
          {&history.externalWork, "external work"},
          {&history.hourglassEnergy, "hourglass (part of internal)"},
          {&history.rotationalKineticEnergy, "rotational kinetic (part of kinetic)"}};
      for (const auto& [v, name] : series)
        if (v->size() == history.time.size()) energies.push_back({name, history.time, *v, false});
      for (Curve& c : energies)
        for (double& t : c.t) t *= 1e3;
      if (!energies.empty()) {
        plotCurves(energies, "energies", "time (ms)", "energy (J)", opt.imageWidth, opt.imageHeight,
                   outPath("_energies.png"));
        summary.files.push_back(outPath("_energies.png"));
      }
    }
  }

  // --- summary -----------------------------------------------------------------------------------
  nlohmann::json j = historyJson(history);
  j["source"] = src.label;
  j["frames"] = src.times.size();
  nlohmann::json written = nlohmann::json::array();
  for (std::size_t i : selected) written.push_back(src.times[i]);
  j["frame_times_written_s"] = written;
  j["last_frame_time_s"] = last.time;
  if (opt.damageThreshold > 0.0)
    j["damage_threshold"] = opt.damageThreshold;
  else
    j["damage_threshold"] =
        "material failure strain, else " + std::to_string(kDefaultDamageThreshold);
  j["damage"] = damage;
  if (canTear) j["holes"] = holes;
  if (src.info) {
    j["run"] = {{"status", src.info->status},
                {"end_time_s", src.info->endTime},
                {"steps", src.info->steps},
                {"energy_imbalance", src.info->energyImbalance},
                {"version", src.info->version}};
  }
  j["warnings"] = warnings;
  for (const auto& w : warnings) summary.warnings.push_back(w.get<std::string>());
  summary.files.push_back(outPath("_post.json"));
  j["files"] = summary.files;
  summary.json = j.dump(2);
  writeText(outPath("_post.json"), summary.json + "\n");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace post

std::string describePost(const PostSummary& s) {
  auto count = [&](const std::string& suffix) {
    return std::count_if(s.files.begin(), s.files.end(),
                         [&](const std::string& f) { return f.ends_with(suffix); });
  };
  std::ostringstream line;
  line << "post: " << s.framesWritten << (s.framesWritten == 1 ? " frame" : " frames");
  for (const auto& f : s.files)
    if (f.ends_with(".pvd")) line << " → " << f << " (" << count(".vtu") << " .vtu)";
  if (count("_damage.csv") > 0) line << ", damage table";
  if (count("_holes.csv") > 0) line << ", hole table";
  const auto pictures = count(".png");
  line << ", " << pictures << (pictures == 1 ? " picture" : " pictures");
  line.precision(1);
  line << " in " << std::fixed << s.seconds << " s";
  return line.str();
}

PostSummary postProcess(const ParticleModel& model, const std::vector<Frame>& frames,
                        const History& history, const PostOptions& options) {
  post::Source src;
  src.model = &model;
  src.history = &history;
  for (const Frame& f : frames) src.times.push_back(f.time);
  src.frame = [&frames](std::size_t i) { return frames[i]; };
  src.label = "frames in memory";
  return post::run(src, options);
}

}  // namespace shiprk
