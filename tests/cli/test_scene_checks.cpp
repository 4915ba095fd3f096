// What a careless scene gets from `shiprk run`: a gauge placed off the structure is reported with
// its distance, and a model too small to mean anything is refused before it runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli/run_shiprk.hpp"

namespace fs = std::filesystem;
using shiprk::testing::freshDir;
using shiprk::testing::runShiprk;

namespace {

/// The CLI test plate (9 x 9 particles) with `from` replaced by `to` in its text.
fs::path smallPlateWith(const fs::path& dir, const std::string& from, const std::string& to) {
  std::ifstream in(fs::path(SHIPRK_SOURCE_DIR) / "tests/scenes/cli_small_plate.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const fs::path scene = dir / "scene.yaml";
  std::ofstream(scene) << text;
  return scene;
}

}  // namespace

TEST(CliSceneChecks, GaugeFarFromTheStructureIsReportedWithItsDistance) {
  const fs::path d = freshDir("gauge_far");
  const fs::path far =
      smallPlateWith(d, "position: [0.127, 0.127, 0]", "position: [0.127, 0.127, 173]");
  const auto r = runShiprk("run --check " + far.string() + " -o " + (d / "out").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("WARNING: gauge 'centre' is 173 m from the structure"), std::string::npos)
      << r.output;
  // On the plate: no warning.
  const fs::path d2 = freshDir("gauge_on");
  const fs::path on =
      smallPlateWith(d2, "position: [0.127, 0.127, 0]", "position: [0.127, 0.127, 0.001]");
  const auto r2 = runShiprk("run --check " + on.string() + " -o " + (d2 / "out").string());
  EXPECT_EQ(r2.status, 0) << r2.output;
  EXPECT_EQ(r2.output.find("WARNING: gauge"), std::string::npos) << r2.output;
}

TEST(CliSceneChecks, ModelOfOneStressPointIsRefusedBeforeItRuns) {
  const fs::path d = freshDir("one_cell");
  const fs::path scene = smallPlateWith(d, "spacing: 0.03175", "spacing: 0.3");
  const auto r = runShiprk("run " + scene.string() + " -o " + (d / "out").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(
      r.output.find("resolution.spacing: the model has 1 stress point(s), expected at least 4"),
      std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out" / "results.h5"));
  // 2 x 2 cells run.
  const fs::path d2 = freshDir("four_cells");
  const fs::path four = smallPlateWith(d2, "spacing: 0.03175", "spacing: 0.127");
  const auto r2 = runShiprk("run " + four.string() + " -o " + (d2 / "out").string());
  EXPECT_EQ(r2.status, 0) << r2.output;
}
