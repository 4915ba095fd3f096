// `shiprk study` on a real (tiny) scene: three coarse spacings of the CLI test plate, a few
// hundred steps each, through the built binary.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_shiprk.hpp"

namespace fs = std::filesystem;

namespace {

using shiprk::testing::Outcome;

Outcome shiprkStudy(const std::string& args) { return shiprk::testing::runShiprk("study " + args); }

std::vector<std::vector<std::string>> readCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(cell);
    if (!line.empty() && line.back() == ',') row.push_back("");
    rows.push_back(row);
  }
  return rows;
}

const std::string kScene = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";

TEST(CliStudy, ThreeCoarseSpacingsGiveTheDocumentedTable) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study";
  fs::remove_all(d);
  // 5 x 5, 7 x 7 and 9 x 9 particles on the 0.254 m plate.
  const auto r =
      shiprkStudy(kScene + " --values 0.0635,0.04233333,0.03175 --output " +
                  "centre:peak,centre:final,energy --tolerance 50% -j 1 -o " + d.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("recommended:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("centre:peak"), std::string::npos) << r.output;

  const auto rows = readCsv(d / "study.csv");
  ASSERT_EQ(rows.size(), 4u) << "header and three runs";
  const std::vector<std::string> header = {"resolution.spacing_m",
                                           "particles",
                                           "stress_points",
                                           "steps",
                                           "wall_s",
                                           "mesh_s",
                                           "centre_peak_m",
                                           "centre_peak_time_s",
                                           "centre_peak_error_pct",
                                           "centre_final_m",
                                           "centre_final_error_pct",
                                           "energy_imbalance_pct",
                                           "energy_imbalance_error_pct",
                                           "max_error_pct",
                                           "pareto",
                                           "recommended",
                                           "status",
                                           "message"};
  EXPECT_EQ(rows[0], header);
  const std::vector<long> particles = {25, 49, 81};
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), header.size()) << "row " << i;
    EXPECT_EQ(std::stol(rows[i][1]), particles[i - 1]) << "row " << i;
    EXPECT_GT(std::stol(rows[i][3]), 10) << "steps";
    EXPECT_GT(std::stod(rows[i][4]), 0.0) << "wall time";
    EXPECT_GT(std::stod(rows[i][6]), 1e-4) << "the plate moves";
  }
  EXPECT_TRUE(rows[3][8].empty()) << "the finest run is the reference: no error of its own";
  EXPECT_FALSE(rows[1][8].empty());
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_TRUE(fs::exists(d / ("run-" + std::to_string(i)) / "results.h5"));
  // The picture needs an X server (this VTK renders through X only): without a display the
  // command starts a private Xvfb; where none is installed it says so and still succeeds.
  const bool xvfb = std::system("command -v Xvfb >/dev/null 2>&1") == 0;
  if (xvfb) {
    EXPECT_TRUE(fs::exists(d / "study.png")) << r.output;
  }
  if (fs::exists(d / "study.png")) {
    EXPECT_GT(fs::file_size(d / "study.png"), 5000u) << "a blank 1000 x 700 PNG is about 3 kB";
  } else {
    EXPECT_NE(r.output.find("not drawn"), std::string::npos) << r.output;
  }
}

// The tearing and plastic-work outputs (the rotational-inertia study of docs/solver.md uses
// them): the plate yields (2.07 MPa on 6.35 mm of aluminium) and has no failure strain, so its
// plastic work is positive and it tears nowhere.
TEST(CliStudy, PlasticWorkAndTornAreaOutputs) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study_plastic";
  fs::remove_all(d);
  const auto r = shiprkStudy(
      kScene + " --values 0.0635,0.04233333 --output plastic,holes -j 1 -o " + d.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("plastic MJ"), std::string::npos) << r.output;
  const auto rows = readCsv(d / "study.csv");
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_GE(rows[0].size(), 10u);
  EXPECT_EQ(rows[0][6], "plastic_work_J");
  EXPECT_EQ(rows[0][8], "torn_area_m2");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_GT(std::stod(rows[i][6]), 0.0) << "the plate yields";
    EXPECT_EQ(std::stod(rows[i][8]), 0.0) << "no failure strain, no hole";
  }
}

TEST(CliStudy, BadKeyAndBadValueAreClearErrors) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study_bad";
  fs::remove_all(d);
  const auto a = shiprkStudy(kScene + " --key title.x --values 1,2 -o " + d.string());
  EXPECT_EQ(a.status, 2) << "a key the scene does not have is a usage error\n" << a.output;
  EXPECT_NE(a.output.find("title"), std::string::npos) << a.output;
  const auto e = shiprkStudy(kScene + " --key loads[5].magnitude --values 1,2 -o " + d.string());
  EXPECT_EQ(e.status, 2) << e.output;
  EXPECT_NE(e.output.find("loads[5].magnitude"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("1 items"), std::string::npos) << "what exists there\n" << e.output;
  // 4 thickness points are refused: that case fails, the other runs, the status says so.
  const auto b =
      shiprkStudy(kScene + " --key solver.thickness_points --values 3,4 -j 1 -o " + d.string());
  EXPECT_EQ(b.status, 5) << b.output;
  EXPECT_NE(b.output.find("thickness_points"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("1 of 2 cases failed"), std::string::npos) << b.output;
  const auto rows = readCsv(d / "study.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][rows[0].size() - 2], "ok");
  EXPECT_EQ(rows[2][rows[0].size() - 2], "failed");
  const auto c = shiprkStudy(kScene + " --output nowhere:peak -o " + d.string());
  EXPECT_EQ(c.status, 1) << c.output;
  EXPECT_NE(c.output.find("nowhere"), std::string::npos) << c.output;
}

// The documented default, `shiprk study ship-models/plate/plate.yaml`, on the default plate:
// the spacing x 2, 1.5, 1, 0.75 (14², 18², 27², 36² particles). Its 'nearest' mid-side fixes
// select a particle at every spacing (a box fell between particles at 13 and 17 spacings).
// Only the end time is shortened, to a few steps.
TEST(CliStudy, TheDefaultStudyOfTheDefaultPlateCompletes) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study_default";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ifstream in(std::string(SHIPRK_SOURCE_DIR) + "/ship-models/plate/plate.yaml");
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  const auto at = text.find("end_time: 5e-3");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "end_time: 5e-6");
  const fs::path scene = d / "plate.yaml";
  std::ofstream(scene) << text;
  const auto r = shiprkStudy(scene.string() + " -j 2 -o " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = readCsv(d / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 5u) << r.output;
  const std::vector<long> particles = {196, 324, 729, 1296};
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(std::stol(rows[i][1]), particles[i - 1]) << "row " << i;
    EXPECT_EQ(rows[i][rows[0].size() - 2], "ok") << "row " << i;
  }
}

// Two keys as a grid, two cases at a time: the same results as one at a time (the runs are
// deterministic), in case order; then --resume keeps every finished case.
TEST(CliStudy, GridInParallelMatchesSerialAndResumes) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study_grid";
  fs::remove_all(d);
  const std::string sweep = kScene +
                            " --key resolution.spacing --values 0.0635,0.04233333 --key "
                            "loads[0].magnitude --values 1e6,2e6 --output centre:peak -q";
  const auto serial = shiprkStudy(sweep + " -j 1 -J 1 -o " + (d / "serial").string());
  ASSERT_EQ(serial.status, 0) << serial.output;
  const auto parallel = shiprkStudy(sweep + " -j 2 -J 2 -o " + (d / "parallel").string());
  ASSERT_EQ(parallel.status, 0) << parallel.output;
  const auto a = readCsv(d / "serial" / "study.csv");
  const auto b = readCsv(d / "parallel" / "study.csv");
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(a[0][0], "resolution.spacing_m");
  EXPECT_EQ(a[0][1], "loads_0_.magnitude");
  const std::vector<std::vector<std::string>> cases = {
      {"0.0635", "1e6"}, {"0.0635", "2e6"}, {"0.04233333", "1e6"}, {"0.04233333", "2e6"}};
  for (std::size_t i = 1; i < 5; ++i) {
    EXPECT_EQ(b[i][0], cases[i - 1][0]);
    EXPECT_EQ(b[i][1], cases[i - 1][1]);
    EXPECT_EQ(a[i][7], b[i][7]) << "peak of case " << i << ", serial and parallel";
    EXPECT_EQ(a[i][4], b[i][4]) << "steps";
  }
  EXPECT_NEAR(std::stod(a[2][7]) / std::stod(a[1][7]), 2.0, 0.1) << "twice the pressure";
  std::ifstream sceneCopy(d / "parallel" / "run-2" / "scene.yaml");
  std::stringstream sc;
  sc << sceneCopy.rdbuf();
  EXPECT_NE(sc.str().find("2e6"), std::string::npos) << sc.str();
  const auto again = shiprkStudy(sweep + " -j 2 -J 2 --resume -o " + (d / "parallel").string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("(kept)"), std::string::npos) << again.output;
  const auto c = readCsv(d / "parallel" / "study.csv");
  for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(c[i][7], b[i][7]);
}

}  // namespace

// A scene whose geometry is a .geo file beside it: each case's scene.yaml is an edited copy in
// its run folder, and its relative files are still the original scene's (they used to be
// looked for in the run folder, and every case failed).
TEST(CliStudy, CaseScenesFindTheOriginalScenesRelativeFiles) {
  const fs::path d = fs::temp_directory_path() / "shiprk_cli_study_geo";
  const fs::path src = fs::temp_directory_path() / "shiprk_cli_study_geo_scene";
  fs::remove_all(d);
  fs::remove_all(src);
  fs::create_directories(src);
  {
    std::ofstream geo(src / "square.geo");
    geo << "SetFactory(\"OpenCASCADE\");\nRectangle(1) = {0, 0, 0, 0.254, 0.254};\n"
           "Physical Surface(\"plate\") = {1};\n";
    std::ifstream in(kScene);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string from =
        "  - {type: plate, name: plate, size: [0.254, 0.254], thickness: 6.35e-3, material: al}";
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << "the CLI plate scene changed";
    s.replace(at, from.size(),
              "  - {type: geo, name: sq, file: square.geo, thickness: 6.35e-3, material: al}");
    const std::string bc = "set: plate.edges";
    const std::size_t b = s.find(bc);
    ASSERT_NE(b, std::string::npos);
    s.replace(b, bc.size(), "box: [-0.001, -0.001, -1, 0.001, 0.255, 1]");
    const std::string comp = "components: [plate]";
    const std::size_t c = s.find(comp);
    if (c != std::string::npos) s.replace(c, comp.size(), "components: [sq.plate]");
    std::ofstream(src / "plate.yaml") << s;
  }
  const auto r = shiprkStudy((src / "plate.yaml").string() +
                             " --key solver.hourglass_basis --values bilinear,quadratic -j 1 -o " +
                             d.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = readCsv(d / "study.csv");
  ASSERT_EQ(rows.size(), 3u) << r.output;
  EXPECT_EQ(r.output.find("file not found"), std::string::npos) << r.output;
}
