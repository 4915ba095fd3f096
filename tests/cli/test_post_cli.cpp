// `shiprk post` on the machines it meets: no X display (batch and cluster nodes), a resetting
// virtual display (plain `xvfb-run -a`), no Xvfb at all, a full disk; its command-line checks
// and what it prints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "cli/run_shiprk.hpp"

namespace fs = std::filesystem;

using shiprk::testing::freshDir;
using shiprk::testing::Outcome;
using shiprk::testing::runShiprk;

namespace {

/// Results of the small CLI plate (81 particles, 4 frames), made once per test process: ctest
/// runs each test in a process of its own, side by side, so the folder is the process's own.
const std::string& smallResults() {
  static const std::string path = [] {
    const fs::path d = freshDir("post_results_" + std::to_string(::getpid()));
    const std::string scene = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
    const Outcome r = runShiprk("run " + scene + " -o " + d.string() + " -j 1 -q");
    return r.status == 0 ? (d / "results.h5").string() : std::string();
  }();
  return path;
}

bool onPath(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

std::vector<fs::path> pngsIn(const fs::path& dir) {
  std::vector<fs::path> found;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") found.push_back(e.path());
  return found;
}

}  // namespace

// 50 calls with no display at all and 50 under plain `xvfb-run -a`, whose Xvfb resets when its
// last client leaves: every call exits 0 with its pictures and no warning. Before, the first
// wrote no pictures (the reason only in the JSON) and the second failed about one call in four
// (exit 1, SIGABRT "bad X server connection", or SIGSEGV). The calls without a display run two
// at a time: two private servers started together must not share a display. One frame, small
// pictures: a call is then mostly the process and its three pictures (about 1 s).
TEST(PostDisplay, PicturesEveryTimeWithoutDisplayAndUnderResettingXvfb) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  if (!onPath("Xvfb")) GTEST_SKIP() << "no Xvfb installed";
  const fs::path d = freshDir("post_display");
  struct Mode {
    const char* name;
    std::string prefix;
    int together;
  };
  std::vector<Mode> modes = {{"no DISPLAY", "env -u DISPLAY ", 2}};
  if (onPath("xvfb-run")) modes.push_back({"xvfb-run -a", "env -u DISPLAY xvfb-run -a ", 1});
  for (const Mode& mode : modes) {
    int failures = 0, harness = 0, done = 0;
    std::string first;
    while (done < 50) {
      const int batch = std::min(mode.together, 50 - done);
      std::vector<FILE*> pipes;
      std::vector<fs::path> outs;
      for (int k = 0; k < batch; ++k) {
        const fs::path out = outs.emplace_back(d / std::to_string(done + k));
        fs::remove_all(out);
        const std::string cmd = mode.prefix + std::string(SHIPRK_BINARY) + " post " +
                                smallResults() + " -o " + out.string() +
                                " --times 1 --width 200 --height 150 2>&1";
        pipes.push_back(popen(cmd.c_str(), "r"));
        ASSERT_NE(pipes.back(), nullptr);
      }
      for (int k = 0; k < batch; ++k) {  // each prints a few lines: no pipe fills up
        const fs::path& out = outs[k];
        Outcome o;
        std::array<char, 4096> buf{};
        while (fgets(buf.data(), buf.size(), pipes[k])) o.output += buf.data();
        const int rc = pclose(pipes[k]);
        o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
        // xvfb-run's own failure to start its server (another process took the display
        // number it chose) is not shiprk's: that call is made again.
        if (o.output.find("xvfb-run: error:") != std::string::npos && harness < 5) {
          ++harness;
          continue;
        }
        const auto pngs = pngsIn(out);
        const fs::path contour = out / "results_plastic_strain.png";
        const bool ok = o.status == 0 && pngs.size() == 3 &&
                        o.output.find("WARNING") == std::string::npos && fs::exists(contour) &&
                        fs::file_size(contour) > 1000;
        if (!ok) {
          ++failures;
          if (first.empty())
            first = "exit " + std::to_string(o.status) + ", " + std::to_string(pngs.size()) +
                    " pictures:\n" + o.output;
        }
        fs::remove_all(out);
        ++done;
      }
    }
    EXPECT_EQ(failures, 0) << mode.name << ": " << first;
  }
}

// No display and no Xvfb to start one: everything but the pictures, and one warning line on
// stderr that says so and why.
TEST(PostDisplay, WithoutXvfbOneWarningLineAndNoPictures) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  const fs::path d = freshDir("post_noxvfb");
  const std::string cmd = "env -u DISPLAY PATH=" + (d / "empty").string() + " " +
                          std::string(SHIPRK_BINARY) + " post " + smallResults() + " -o " +
                          (d / "post").string() + " 2>&1 >/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string err;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) err += buf.data();
  const int rc = pclose(p);
  ASSERT_TRUE(WIFEXITED(rc)) << err;
  EXPECT_EQ(WEXITSTATUS(rc), 0) << err;
  const std::regex warning("WARNING: pictures skipped: [^\n]*DISPLAY unset[^\n]*Xvfb[^\n]*\n");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(err.begin(), err.end(), warning), std::sregex_iterator()),
      1)
      << err;
  EXPECT_TRUE(pngsIn(d / "post").empty());
  EXPECT_TRUE(fs::exists(d / "post" / "results.pvd"));
}

// A DISPLAY that nothing listens on (a closed ssh -X session): VTK would abort on it; post
// starts its own server instead.
TEST(PostDisplay, UnreachableDisplayGetsAPrivateServer) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  if (!onPath("Xvfb")) GTEST_SKIP() << "no Xvfb installed";
  const fs::path d = freshDir("post_baddisplay");
  const std::string cmd = "env DISPLAY=:731 " + std::string(SHIPRK_BINARY) + " post " +
                          smallResults() + " -o " + (d / "p").string() +
                          " --width 200 --height 160 2>&1";
  const int rc = std::system((cmd + " >/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  EXPECT_TRUE(fs::exists(d / "p" / "results_plastic_strain.png"));
}

// A full disk in the middle of the series: exit 4 (write failed), the file named, no
// temporary left, no index.
TEST(PostCli, FullDiskExitsFourAndLeavesNoTemporaries) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  const fs::path d = freshDir("post_full");
  fs::create_directories(d / "results_vtk");
  fs::create_symlink("/dev/full", d / "results_vtk" / "shell_000002.vtu.tmp");
  const Outcome o = runShiprk("post " + smallResults() + " -o " + d.string());
  EXPECT_EQ(o.status, 4) << o.output;
  EXPECT_NE(o.output.find("shell_000002.vtu"), std::string::npos) << o.output;
  for (const auto& e : fs::recursive_directory_iterator(d))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  EXPECT_FALSE(fs::exists(d / "results.pvd"));
}

TEST(PostCli, ThresholdMustBeAFinitePositiveNumber) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  const fs::path d = freshDir("post_threshold");
  for (const char* bad : {"nan", "inf", "-0.1", "0"}) {
    const Outcome o =
        runShiprk("post " + smallResults() + " -o " + d.string() + " --threshold " + bad);
    EXPECT_EQ(o.status, 2) << bad << ": " << o.output;
    EXPECT_NE(o.output.find("--threshold"), std::string::npos) << bad << ": " << o.output;
    EXPECT_FALSE(fs::exists(d / "results.pvd")) << bad;
  }
  const Outcome ok = runShiprk("post " + smallResults() + " -o " + d.string() +
                               " --threshold 0.05 --width 200 --height 160");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// One line for the series instead of one per file; the files one by one with -v.
TEST(PostCli, OneSummaryLineUnlessVerbose) {
  ASSERT_FALSE(smallResults().empty()) << "the small plate did not run";
  const fs::path d = freshDir("post_summary");
  const Outcome o =
      runShiprk("post " + smallResults() + " -o " + d.string() + " --width 200 --height 160");
  ASSERT_EQ(o.status, 0) << o.output;
  EXPECT_EQ(o.output.find("wrote "), std::string::npos) << o.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      o.output, m,
      std::regex("post: (\\d+) frames → [^ ]*results\\.pvd \\((\\d+) \\.vtu\\), damage table, "
                 "(\\d+) pictures in [0-9.]+ s\n")))
      << o.output;
  EXPECT_EQ(std::stoi(m[2].str()), 2 * std::stoi(m[1].str()));  // shell and particles
  EXPECT_EQ(std::stoul(m[3].str()), pngsIn(d).size());
  const Outcome v =
      runShiprk("post " + smallResults() + " -o " + d.string() + " --width 200 --height 160 -v");
  ASSERT_EQ(v.status, 0) << v.output;
  EXPECT_NE(v.output.find("wrote "), std::string::npos) << v.output;
}
