// The scenes the documentation shows mesh to what their keys say: the stiffened panel of
// docs/scene-format.md in detail, and every complete scene example of docs/*.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/scene.hpp"

namespace fs = std::filesystem;

namespace {

/// A fenced ```yaml block of a doc: its text, padded with empty lines so that the parser's
/// line numbers are the doc's, and where it starts.
struct DocBlock {
  fs::path file;
  int line = 0;  ///< doc line of the block's first YAML line
  std::string text;
};

std::vector<DocBlock> yamlBlocks(const fs::path& doc) {
  std::vector<DocBlock> blocks;
  std::ifstream in(doc);
  std::string line;
  int number = 0;
  DocBlock* open = nullptr;
  std::string indent;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(' ');
    const std::string body = first == std::string::npos ? "" : line.substr(first);
    if (!open) {
      if (body == "```yaml" || body == "```yml") {
        blocks.push_back({doc, number + 1, std::string(number, '\n')});
        open = &blocks.back();
        indent = line.substr(0, first);  // a block indented inside a list item
      }
      continue;
    }
    if (body.rfind("```", 0) == 0) {
      open = nullptr;
      continue;
    }
    open->text += (line.compare(0, indent.size(), indent) == 0 ? line.substr(indent.size()) : line);
    open->text += '\n';
  }
  return blocks;
}

/// A block is a complete scene when it has a top-level `geometry:` key; the others are
/// fragments (a loads: list, a material) shown to explain one section, and are skipped.
bool isCompleteScene(const std::string& text) {
  return std::regex_search(text, std::regex("(^|\n)geometry:"));
}

std::string where(const DocBlock& b) { return b.file.string() + ":" + std::to_string(b.line); }

double totalArea(const shiprk::ParticleModel& m) {
  double a = 0.0;
  for (double v : m.area) a += v;
  return a;
}

std::size_t shared(const shiprk::ParticleModel& m, int a, int b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    n += m.membership(i, a) >= 0 && m.membership(i, b) >= 0;
  return n;
}

const DocBlock& sceneFormatExample() {
  static const std::vector<DocBlock> blocks =
      yamlBlocks(fs::path(SHIPRK_SOURCE_DIR) / "docs" / "scene-format.md");
  for (const auto& b : blocks)
    if (isCompleteScene(b.text)) return b;
  throw shiprk::Error("docs/scene-format.md has no complete scene example");
}

}  // namespace

// The complete example of docs/scene-format.md: a 1 m x 0.6 m plate with three tee stiffeners
// along x below it, thickness and material by part. Every documented key shapes the model.
TEST(DocScenes, StiffenedPanelExampleBuildsItsStiffeners) {
  const DocBlock& doc = sceneFormatExample();
  shiprk::Scene scene = shiprk::parseSceneText(doc.text, doc.file.string());
  shiprk::MeshReport rep;
  const shiprk::ParticleModel m = shiprk::buildModel(scene, &rep);
  std::set<std::string> names;
  for (const auto& c : m.components) names.insert(c.name);
  EXPECT_EQ(names,
            (std::set<std::string>{"panel.plate", "panel.web_1", "panel.web_2", "panel.web_3",
                                   "panel.flange_1", "panel.flange_2", "panel.flange_3", "cover"}));
  const int plate = m.componentIndex("panel.plate");
  ASSERT_GE(plate, 0);
  // Thickness and material by part.
  const auto material = [&](const std::string& c) {
    return m.materials[m.components[m.componentIndex(c)].material].name;
  };
  EXPECT_DOUBLE_EQ(m.components[plate].thickness, 0.008);
  EXPECT_EQ(material("panel.plate"), "mild");
  for (int k = 1; k <= 3; ++k) {
    const std::string web = "panel.web_" + std::to_string(k);
    const std::string flange = "panel.flange_" + std::to_string(k);
    const int w = m.componentIndex(web), f = m.componentIndex(flange);
    ASSERT_GE(w, 0);
    ASSERT_GE(f, 0);
    EXPECT_DOUBLE_EQ(m.components[w].thickness, 0.006) << web;
    EXPECT_DOUBLE_EQ(m.components[f].thickness, 0.008) << flange;
    EXPECT_EQ(material(web), "hts");
    EXPECT_EQ(material(flange), "mild");
    // Webs stand below the plate (stiffener_side: below) at y = 0.15, 0.3, 0.45 along x,
    // 0.08 m deep; the tee flange is 0.04 m wide, centred on the web at z = -0.08.
    const double y = 0.6 * k / 4.0;
    double zmin = 1e9, zmax = -1e9, xmin = 1e9, xmax = -1e9, fyMin = 1e9, fyMax = -1e9;
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      if (m.membership(i, w) >= 0) {
        EXPECT_NEAR(m.y[i], y, 1e-9) << web;
        zmin = std::min(zmin, m.z[i]), zmax = std::max(zmax, m.z[i]);
        xmin = std::min(xmin, m.x[i]), xmax = std::max(xmax, m.x[i]);
      }
      if (m.membership(i, f) >= 0) {
        EXPECT_NEAR(m.z[i], -0.08, 1e-9) << flange;
        fyMin = std::min(fyMin, m.y[i]), fyMax = std::max(fyMax, m.y[i]);
      }
    }
    EXPECT_NEAR(zmin, -0.08, 1e-9);
    EXPECT_NEAR(zmax, 0.0, 1e-9);
    EXPECT_NEAR(xmin, 0.0, 1e-9);
    EXPECT_NEAR(xmax, 1.0, 1e-9);
    EXPECT_NEAR(fyMin, y - 0.02, 1e-9);
    EXPECT_NEAR(fyMax, y + 0.02, 1e-9);
    // Junctions share particles: every particle of the web's foot line is the plate's too,
    // and the web's top line is the flange's (a line of 1 m at <= 0.02 m: at least 51).
    EXPECT_GE(shared(m, w, plate), 51u) << web;
    EXPECT_GE(shared(m, w, f), 51u) << web;
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      if (m.membership(i, w) < 0) continue;
      if (std::abs(m.z[i]) < 1e-9) {
        EXPECT_GE(m.membership(i, plate), 0) << web << " foot " << i;
      }
      if (std::abs(m.z[i] + 0.08) < 1e-9) {
        EXPECT_GE(m.membership(i, f), 0) << web << " top " << i;
      }
    }
  }
  // Area: plate 0.6, webs 3 x 0.08, flanges 3 x 0.04, cover 0.04.
  EXPECT_NEAR(totalArea(m), 0.6 + 3 * 0.08 + 3 * 0.04 + 0.04, 1e-9);
  // The component refinement panel.web_* gives 9 particles across the 0.08 m webs (the
  // 0.04 m flanges, not refined, are warned about).
  for (const auto& w : rep.warnings) EXPECT_EQ(w.find("'panel.web_"), std::string::npos) << w;
  int webParticles = 0;
  for (std::size_t i = 0; i < m.numParticles(); ++i)
    webParticles += m.membership(i, m.componentIndex("panel.web_1")) >= 0;
  EXPECT_EQ(webParticles, 101 * 9);  // 1 m x 0.08 m at 0.01 m
}

// Keys the stiffened panel cannot honour are refused, never dropped.
TEST(DocScenes, StiffenedPanelRefusesKeysThatWouldBeIgnored) {
  const auto error = [](const std::string& entry) -> std::string {
    const std::string text = "materials:\n  s: {base: normal_steel}\ngeometry:\n  - {" + entry +
                             ", type: stiffened_panel, name: p, size: [1, 1], material: s}\n"
                             "resolution: {spacing: 0.05}\nsolver: {end_time: 1e-3}\n";
    try {
      shiprk::buildModel(shiprk::parseSceneText(text, "panel.yaml"));
    } catch (const shiprk::Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  using ::testing::HasSubstr;
  EXPECT_THAT(error("thickness: 0.01, web_height: 0.1"),
              HasSubstr("panel.yaml:4: web_height: has no effect: the panel has no stiffeners"));
  EXPECT_THAT(error("thickness: 0.01, stiffener_count: 2, web_height: 0.1, flange_width: 0.05"),
              HasSubstr("flange_width: a flat bar has no flange"));
  EXPECT_THAT(error("thickness: 0.01, stiffener_count: 2, profile: tee, web_height: 0.1"),
              HasSubstr("flange_width: missing"));
  EXPECT_THAT(error("thickness: 0.01, stiffener_count: 2, stiffener_spacing: 0.3, web_height: 0.1"),
              HasSubstr("give stiffener_count or stiffener_spacing, not both"));
  EXPECT_THAT(error("thickness: {default: 0.01, flange: 0.02}, stiffener_count: 1, "
                    "web_height: 0.1"),
              HasSubstr("thickness.flange: has no effect: this panel makes no flange"));
  EXPECT_THAT(error("thickness: 0.01, stiffener_count: 1, web_height: 0.1, frame_web_height: 0.2"),
              HasSubstr("frame_web_height: has no effect: the panel has no frames"));
  EXPECT_THAT(error("thickness: 0.01, stiffener_count: 1"), HasSubstr("web_height: missing"));
}

// Spacing, frames, side, normal and x_axis: a panel in the plane x = 2 (normal +x, x_axis +y),
// stiffeners along its y axis (global z) every 0.25 m above it, two frames.
TEST(DocScenes, StiffenedPanelSpacingFramesAndOrientation) {
  const std::string text =
      "materials:\n  s: {base: normal_steel}\ngeometry:\n"
      "  - {type: stiffened_panel, name: p, size: [1, 0.8], origin: [2, 0, 0], normal: [1, 0, 0],"
      " x_axis: [0, 1, 0], stiffener_direction: y, stiffener_spacing: 0.25, web_height: 0.1,"
      " frame_count: 2, frame_web_height: 0.2, profile: angle, flange_width: 0.05,"
      " frame_flange_width: 0.1, thickness: {default: 0.01, frame_web: 0.012}, material: s}\n"
      "resolution: {spacing: 0.025}\nsolver: {end_time: 1e-3}\n";
  const auto m = shiprk::buildModel(shiprk::parseSceneText(text, "panel.yaml"));
  // Stiffeners at local x (global y) = 0.25, 0.5, 0.75; frames at local y (global z) = 0.8/3.
  ASSERT_EQ(m.components.size(), 1u + 3u * 2u + 2u * 2u);
  const int plate = m.componentIndex("p.plate");
  for (int k = 1; k <= 3; ++k) {
    const int w = m.componentIndex("p.web_" + std::to_string(k));
    ASSERT_GE(w, 0);
    for (std::size_t i = 0; i < m.numParticles(); ++i)
      if (m.membership(i, w) >= 0) {
        EXPECT_NEAR(m.y[i], 0.25 * k, 1e-9);
        EXPECT_GE(m.x[i], 2.0 - 1e-9);  // above: on the +normal side
        EXPECT_LE(m.x[i], 2.1 + 1e-9);
      }
    EXPECT_GE(shared(m, w, plate), 33u);  // the 0.8 m foot line at 0.025 m
  }
  for (int k = 1; k <= 2; ++k) {
    const int fw = m.componentIndex("p.frame_web_" + std::to_string(k));
    const int ff = m.componentIndex("p.frame_flange_" + std::to_string(k));
    ASSERT_GE(fw, 0);
    ASSERT_GE(ff, 0);
    EXPECT_DOUBLE_EQ(m.components[fw].thickness, 0.012);
    EXPECT_DOUBLE_EQ(m.components[ff].thickness, 0.01);
    double ymin = 1e9, ymax = -1e9;
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      if (m.membership(i, fw) >= 0) {
        EXPECT_NEAR(m.z[i], 0.8 * k / 3.0, 1e-9);
      }
      if (m.membership(i, ff) >= 0) {
        EXPECT_NEAR(m.x[i], 2.2, 1e-9);
        ymin = std::min(ymin, m.y[i]), ymax = std::max(ymax, m.y[i]);
      }
    }
    EXPECT_NEAR(ymin, 0.0, 1e-9);
    EXPECT_NEAR(ymax, 1.0, 1e-9);
    EXPECT_GE(shared(m, fw, plate), 41u);
    // The taller frames are crossed by the stiffeners' webs and flanges.
    EXPECT_GE(shared(m, fw, m.componentIndex("p.web_2")), 4u);
  }
  const double area = 0.8 + 3 * (0.8 * 0.1 + 0.8 * 0.05) + 2 * (1.0 * 0.2 + 1.0 * 0.1);
  EXPECT_NEAR(totalArea(m), area, 1e-9);
}

// Every complete scene shown in docs/*.md parses and meshes. A scene whose pre-mesh estimate
// is above 20 000 particles is meshed with its spacing and refinements coarsened alike (by
// sqrt(estimate / 20 000)) so that the test stays a few seconds; a failure names the doc file
// and line of the example's first YAML line (parse errors carry the doc's own line).
TEST(DocScenes, EveryCompleteSceneExampleParsesAndMeshes) {
  const fs::path docs = fs::path(SHIPRK_SOURCE_DIR) / "docs";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(docs))
    if (e.path().extension() == ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int scenes = 0;
  for (const auto& f : files)
    for (const DocBlock& b : yamlBlocks(f)) {
      if (!isCompleteScene(b.text)) continue;
      ++scenes;
      SCOPED_TRACE(where(b));
      try {
        shiprk::Scene scene = shiprk::parseSceneText(b.text, b.file.string());
        const double estimate = shiprk::estimateMesh(scene).particles;
        if (estimate > 20000.0) {
          const double k = std::sqrt(estimate / 20000.0);
          scene.resolution.spacing *= k;
          for (auto& r : scene.resolution.refine) r.spacing *= k;
        }
        const shiprk::ParticleModel m = shiprk::buildModel(scene);
        EXPECT_GT(m.numParticles(), 0u) << where(b);
      } catch (const std::exception& e) {
        ADD_FAILURE() << where(b) << ": the example does not mesh: " << e.what();
      }
    }
  EXPECT_GE(scenes, 1) << "no complete scene example found in " << docs;
}

namespace {

shiprk::Scene plateScene(double side, double spacing) {
  return shiprk::parseSceneText(
      "materials:\n  s: {base: normal_steel}\ngeometry:\n  - {type: plate, name: p, size: [" +
          std::to_string(side) + ", " + std::to_string(side) +
          "], thickness: 0.01, material: s}\nresolution: {spacing: " + std::to_string(spacing) +
          "}\nsolver: {end_time: 1e-3}\n",
      "limits.yaml");
}

std::string refusal(const shiprk::Scene& s, const shiprk::MeshLimits& limits, double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = "(no error)";
  try {
    shiprk::buildModel(s, nullptr, limits);
  } catch (const shiprk::Error& e) {
    what = e.what();
  }
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return what;
}

}  // namespace

// A spacing giving ~10^10 particles is refused before gmsh meshes (it used to mesh for half a
// minute to 8 GB and abort), with the estimate and a spacing that fits this machine.
TEST(MeshLimits, HugeParticleCountIsRefusedBeforeMeshing) {
  double seconds = 0.0;
  const std::string what = refusal(plateScene(10.0, 1e-4), {}, &seconds);
  EXPECT_LT(seconds, 1.0);
  using ::testing::HasSubstr;
  EXPECT_THAT(what, HasSubstr("limits.yaml: resolution.spacing: the mesh would have about 1e+10 "
                              "particles (100 m² of surface at spacing 0.0001 m"));
  EXPECT_THAT(what, HasSubstr("this machine has"));
  EXPECT_THAT(what, HasSubstr("use a spacing of at least"));
}

// A refinement box at 1 µm hung gmsh for minutes: refused at once, naming the region.
TEST(MeshLimits, TinyRefinementBoxIsRefusedBeforeMeshing) {
  shiprk::Scene s = plateScene(1.0, 0.02);
  shiprk::RefinementRegion r;
  r.shape = "box";
  r.box = {0.4, 0.4, -0.1, 0.6, 0.6, 0.1};
  r.spacing = 1e-6;
  s.resolution.refine.push_back(r);
  double seconds = 0.0;
  const std::string what = refusal(s, {}, &seconds);
  EXPECT_LT(seconds, 1.0);
  EXPECT_THAT(what, ::testing::HasSubstr("limits.yaml: resolution.refine[0].spacing: the mesh "
                                         "would have about 4e+10 particles"));
  EXPECT_THAT(what, ::testing::HasSubstr("in this refinement region (now 1e-06 m)"));
}

// --max-particles: the estimate is close to the mesh (a structured plate: (L/Δ + 1)² against
// (L/Δ)²), a mesh above it is refused, and the spacing the message proposes fits.
TEST(MeshLimits, MaxParticlesRefusesAndTheProposedSpacingFits) {
  const shiprk::Scene s = plateScene(1.0, 0.01);
  EXPECT_NEAR(shiprk::estimateMesh(s).particles, 101.0 * 101.0, 0.05 * 101.0 * 101.0);
  shiprk::MeshLimits limits;
  limits.maxParticles = 2000;
  double seconds = 0.0;
  const std::string what = refusal(s, limits, &seconds);
  EXPECT_THAT(what, ::testing::HasSubstr("above --max-particles 2000"));
  const auto at = what.find("use a spacing of at least ");
  ASSERT_NE(at, std::string::npos) << what;
  const double spacing = std::stod(what.substr(at + 26));
  const shiprk::ParticleModel m = shiprk::buildModel(plateScene(1.0, spacing), nullptr, limits);
  EXPECT_LE(m.numParticles(), 2000u);
  EXPECT_GT(m.numParticles(), 1000u);  // and not far below
}
