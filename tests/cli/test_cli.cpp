// End-to-end tests of the `shiprk` command: exit codes, messages, and the whole
// mesh → run → post → info chain on a small scene.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "cli/run_shiprk.hpp"

namespace fs = std::filesystem;

using shiprk::testing::freshDir;
using shiprk::testing::Outcome;

using shiprk::testing::runShiprk;
using shiprk::testing::runShiprkStdout;

TEST(Cli, VersionAndHelp) {
  const auto v = runShiprk("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.output.find("shiprk 0."), std::string::npos) << v.output;
  for (const char* sub : {"mesh", "run", "post", "info"}) {
    const auto h = runShiprk(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.output.find("--out"), std::string::npos) << sub << ": " << h.output;
    EXPECT_NE(h.output.find("--threads"), std::string::npos) << sub;
  }
}

TEST(Cli, NoSubcommandFails) {
  const auto o = runShiprk("");
  EXPECT_NE(o.status, 0);
}

TEST(Cli, MissingSceneIsOneClearMessage) {
  const auto d = freshDir("missing");
  const auto o = runShiprk("mesh " + (d / "nope.yaml").string() + " -o " + d.string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.output.find("nope.yaml"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("shiprk: error:"), std::string::npos) << o.output;
}

TEST(Cli, InfoRefusesAFileThatIsNotOurs) {
  const auto d = freshDir("notours");
  const auto f = d / "junk.h5";
  std::ofstream(f) << "this is not an HDF5 file";
  const auto o = runShiprk("info " + f.string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.output.find("junk.h5"), std::string::npos) << o.output;
}

// The main job in small: mesh → run → post → info, each through the command.
TEST(Cli, MeshRunPostInfoChain) {
  const auto d = freshDir("chain");
  const std::string scene = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  const std::string out = " -o " + d.string() + " -j 1";

  const auto m = runShiprk("mesh " + scene + out);
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_TRUE(fs::exists(d / "model.h5"));
  EXPECT_TRUE(fs::exists(d / "model-preview.vtu"));
  EXPECT_NE(m.output.find("81 particles"), std::string::npos) << m.output;

  const auto r = runShiprk("run " + scene + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(d / "results.h5"));
  EXPECT_FALSE(fs::exists(d / "results.h5.tmp"));

  const auto info = runShiprk("info --json " + (d / "results.h5").string());
  ASSERT_EQ(info.status, 0) << info.output;
  const auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["kind"], "shiprk-results");
  EXPECT_EQ(j["model"]["particles"], 81);
  EXPECT_EQ(j["model"]["stress_points"], 64);
  EXPECT_EQ(j["run"]["status"], "complete");
  EXPECT_GT(j["peak"]["displacement_m"].get<double>(), 1e-4);  // the plate did move
  EXPECT_GE(j["frame_times_s"].size(), 3u);

  const auto p = runShiprk("post " + (d / "results.h5").string() + " -o " + (d / "post").string());
  ASSERT_EQ(p.status, 0) << p.output;
  EXPECT_NE(p.output.find(".pvd"), std::string::npos) << p.output;
  const auto pj = runShiprkStdout("post --json " + (d / "results.h5").string() + " -o " +
                                  (d / "post2").string());
  ASSERT_EQ(pj.status, 0) << pj.output;
  nlohmann::json pjson;
  EXPECT_NO_THROW(pjson = nlohmann::json::parse(pj.output)) << pj.output;
  EXPECT_TRUE(pjson.is_object()) << pj.output;
}

TEST(Cli, BadSceneGivesFileLineKey) {
  const auto d = freshDir("badscene");
  const auto f = d / "bad.yaml";
  std::ofstream(f) << "geometry:\n  - {type: plate, name: p, size: [1, 1], thickness: -0.01, "
                      "material: steel}\nresolution: {spacing: 0.1}\nsolver: {end_time: 1e-3}\n"
                      "materials:\n  steel: {base: normal_steel}\n";
  const auto o = runShiprk("mesh " + f.string() + " -o " + d.string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.output.find("bad.yaml:2:"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("thickness"), std::string::npos) << o.output;
}

std::string warshipScene(const std::string& file) {
  return std::string(SHIPRK_SOURCE_DIR) + "/ship-models/warship/" + file;
}

// The reduced warship (1.5 m spacing, 5 ms) runs end to end: before the shell was split into
// port and starboard at the keel and stem, its stiffness was not positive (no stable step).
TEST(ShipModels, ReducedWarshipRunsAndTheBottomIsDepressedAmidships) {
  const fs::path d = freshDir("reduced_warship");
  const std::string scene = warshipScene("warship-reduced.yaml");
  const auto r = runShiprk("run " + scene + " -o " + d.string() + " -j 2 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto info = runShiprk("info --json " + (d / "results.h5").string());
  ASSERT_EQ(info.status, 0) << info.output;
  const auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["run"]["status"], "complete");
  // The step follows the translational limit (rotational inertia scaling), not the 7 mm
  // plating's fiber rotation (about 1.4e-6 s).
  EXPECT_GT(j["run"]["stable_time_step_s"].get<double>(), 1e-5);
  EXPECT_LT(j["run"]["energy_imbalance"].get<double>(), 0.01);
  // 100 kg TNT 2.5 m below the keel: the keel amidships is pushed in by decimetres, and the
  // bottom yields and tears (the seed's warship tore a 5.0 m × 2.67 m hole).
  ASSERT_EQ(j["gauges"].size(), 1u);
  const double keel = j["gauges"][0]["peak_displacement_m"].get<double>();
  EXPECT_GT(keel, 0.05);
  EXPECT_LT(keel, 5.0);
  EXPECT_GT(j["peak"]["plastic_strain"].get<double>(), 0.01);
  // The plating tears (failure strain 0.06, docs/erosion.md): the largest damage region of the
  // post stage (plastic strain beyond the failure strain) is the bottom amidships.
  const auto p = runShiprkStdout("post --json " + (d / "results.h5").string() + " -o " +
                                 (d / "post").string());
  ASSERT_EQ(p.status, 0) << p.output;
  const auto pj = nlohmann::json::parse(p.output);
  ASSERT_GE(pj["damage"].size(), 1u) << p.output;
  const auto& hole = pj["damage"][0];
  EXPECT_NEAR(hole["centroid_m"][0].get<double>(), 71.0, 10.0);
  EXPECT_LT(hole["centroid_m"][2].get<double>(), 3.0);
  EXPECT_GT(hole["area_m2"].get<double>(), 1.0);
}

// The midship block of the warship (x_range between the bulkheads at 56 and 87 m) meshes and
// sets up: its cut sets are found (clamped), and its forced step (the whole ship's) scales the
// rotational inertia only as far as that step needs, so the run does not warn about it.
TEST(ShipModels, MidshipBlockSetsUpAtTheShipsStep) {
  const fs::path d = freshDir("midship_block");
  const std::string scene = warshipScene("warship-block.yaml");
  const auto m = runShiprk("mesh " + scene + " -o " + d.string() + " -v");
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_NE(m.output.find("block x = 56 … 87 m"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("4 of 13 bulkheads"), std::string::npos) << m.output;
  const auto r = runShiprk("run " + scene + " --model " + (d / "model.h5").string() + " -o " +
                           d.string() + " -j 2 --check");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("× the forced one / safety_factor"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("WARNING"), std::string::npos) << r.output;
  // Both cut rings clamped, 6 rows per particle (measured 3 228 rows).
  std::smatch rows;
  ASSERT_TRUE(std::regex_search(r.output, rows, std::regex("(\\d+) constraint rows"))) << r.output;
  EXPECT_GT(std::stol(rows[1].str()), 1000) << r.output;
}

// An FE deck as the geometry, through the command: mesh, then a checked run with a boundary
// condition on one of the deck's node sets.
TEST(Cli, ImportedFeDeckMeshesAndChecks) {
  const auto d = freshDir("fe_import");
  const std::string scene = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/fe/panel_dyna.yaml";
  const std::string out = " -o " + d.string() + " -j 1";
  const auto m = runShiprk("mesh " + scene + out);
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_TRUE(fs::exists(d / "model.h5"));
  EXPECT_NE(m.output.find("20 particles"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("*BOUNDARY_SPC_SET on set 1 ignored"), std::string::npos) << m.output;
  const auto r = runShiprk("run " + scene + out + " --check");
  ASSERT_EQ(r.status, 0) << r.output;
}
