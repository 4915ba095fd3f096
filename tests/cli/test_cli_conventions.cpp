// The `shiprk` command's conventions (docs/cli.md): one process per output folder, the exit-code
// table, refusals before anything is written, thread counts, messages for what is given.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "cli/run_shiprk.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"

namespace fs = std::filesystem;
using shiprk::testing::freshDir;
using shiprk::testing::runShiprk;
using shiprk::testing::spawnShiprk;
using shiprk::testing::waitShiprk;

namespace {

const std::string kSmall = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";

std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The small plate with `from` replaced by `to` (the text must hold `from`).
std::string smallWith(const std::string& from, const std::string& to) {
  std::string text = readFile(kSmall);
  const auto at = text.find(from);
  if (at == std::string::npos) return "";
  return text.replace(at, from.size(), to);
}

/// Two plates that differ in everything a mix-up would show: title, gauges, load, and length
/// (a few seconds each on a loaded machine, so that the second starts while the first runs).
std::string sceneA() {
  std::string t = smallWith("solver: {end_time: 3e-4}", "solver: {end_time: 3e-2}");
  return t.replace(t.find("interval: 1e-4"), 14, "interval: 3e-3");
}
std::string sceneB() {
  std::string t = sceneA();
  t.replace(t.find("title: CLI test plate"), 21, "title: the other plate");
  t.replace(t.find("magnitude: 2.07e6"), 17, "magnitude: 1.5e6");
  return t.replace(t.find("name: centre"), 12, "name: other_gauge");
}

/// Waits (up to 120 s) until OUT/.lock names `pid`.
bool lockHeldBy(const fs::path& out, pid_t pid) {
  for (int i = 0; i < 12000; ++i) {
    std::string s = readFile(out / ".lock");
    if (s == std::to_string(pid) + "\n") return true;
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return false;  // ended without locking
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

// Two runs of different scenes into one folder, in both orders: the second is refused at once
// (exit 6, naming the first's PID) and so are mesh and post into that folder; the first
// finishes with its own results, scene copy and log.
TEST(CliLock, TwoScenesIntoOneFolderNeverMix) {
  const fs::path d = freshDir("lock_" + std::to_string(::getpid()));
  std::ofstream(d / "a.yaml") << sceneA();
  std::ofstream(d / "b.yaml") << sceneB();
  // Results of a third run, for a `post` into the busy folder.
  const auto small = runShiprk("run " + kSmall + " -o " + (d / "small").string() + " -j 1 -q");
  ASSERT_EQ(small.status, 0) << small.output;
  for (const auto& [first, second] : {std::pair{"a.yaml", "b.yaml"}, {"b.yaml", "a.yaml"}}) {
    SCOPED_TRACE(std::string(first) + " then " + second);
    const fs::path out = d / (std::string("out_") + first);
    const std::string firstPath = (d / first).string(), secondPath = (d / second).string();
    const pid_t pid = spawnShiprk({"run", firstPath, "-o", out.string(), "-j", "1", "-q"},
                                  d / (std::string(first) + ".log"));
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(lockHeldBy(out, pid)) << readFile(d / (std::string(first) + ".log"));
    // Held still while the others try: the first cannot end in between.
    ::kill(pid, SIGSTOP);
    const auto run2 = runShiprk("run " + secondPath + " -o " + out.string() + " -j 1 -q");
    const auto mesh2 = runShiprk("mesh " + secondPath + " -o " + out.string() + " -q");
    const auto post2 =
        runShiprk("post " + (d / "small" / "results.h5").string() + " -o " + out.string());
    ::kill(pid, SIGCONT);
    const int status = waitShiprk(pid);
    for (const auto* o : {&run2, &mesh2, &post2}) {
      EXPECT_EQ(o->status, 6) << o->output;
      EXPECT_NE(
          o->output.find("in use by another shiprk process (PID " + std::to_string(pid) + ")"),
          std::string::npos)
          << o->output;
    }
    ASSERT_EQ(status, 0) << readFile(d / (std::string(first) + ".log"));
    const shiprk::Scene own = shiprk::parseScene(firstPath);
    shiprk::ResultsReader r((out / "results.h5").string());
    EXPECT_EQ(r.info().status, "complete");
    EXPECT_EQ(r.info().sceneHash, own.hash);
    EXPECT_EQ(r.model().sceneHash, own.hash);
    ASSERT_EQ(r.history().gaugeNames.size(), own.output.gauges.size());
    EXPECT_EQ(r.history().gaugeNames[0], own.output.gauges[0].name);
    EXPECT_EQ(readFile(out / "scene.yaml"), own.text);
    EXPECT_EQ(readFile(out / "run.log").find(secondPath), std::string::npos);
    EXPECT_FALSE(fs::exists(out / "checkpoint.h5"));
  }
}

// The lock dies with its holder, however it ends: a killed run's folder is usable at once.
TEST(CliLock, AKilledHoldersLockIsGone) {
  const fs::path d = freshDir("lock_killed_" + std::to_string(::getpid()));
  std::ofstream(d / "a.yaml") << sceneA();
  const fs::path out = d / "out";
  const pid_t pid =
      spawnShiprk({"run", (d / "a.yaml").string(), "-o", out.string(), "-j", "1"}, d / "a.log");
  ASSERT_TRUE(lockHeldBy(out, pid)) << readFile(d / "a.log");
  ::kill(pid, SIGKILL);
  EXPECT_EQ(waitShiprk(pid), 128 + SIGKILL);
  const auto m = runShiprk("mesh " + kSmall + " -o " + out.string() + " -q");
  EXPECT_EQ(m.status, 0) << m.output;
  EXPECT_TRUE(fs::exists(out / "model.h5"));
}

// Every status of docs/cli.md's table that a command line can produce quickly (3 and 4: the
// Restart tests; 6: CliLock).
TEST(CliExitCodes, EachCodeOfTheTable) {
  const fs::path d = freshDir("codes_" + std::to_string(::getpid()));
  EXPECT_EQ(runShiprk("--help").status, 0);
  EXPECT_EQ(runShiprk("--version").status, 0);
  EXPECT_EQ(runShiprk("run --help").status, 0);
  // 1: an input file missing or wrong, whichever command reads it.
  for (const std::string& cmd :
       {"info " + (d / "nosuch").string(), "post " + (d / "nosuch").string() + " -o " + d.string(),
        "run " + (d / "nosuch.yaml").string() + " -o " + d.string()}) {
    const auto o = runShiprk(cmd);
    EXPECT_EQ(o.status, 1) << cmd << ": " << o.output;
    EXPECT_NE(o.output.find("nosuch"), std::string::npos) << o.output;
  }
  // 2: the command line (CLI11's parse errors included).
  for (const std::string& cmd : {std::string(""), std::string("run"), std::string("run --bogus x"),
                                 std::string("nosuch"), "info --threads abc " + kSmall,
                                 "run " + kSmall + " -j 100000", "run " + kSmall + " -j -3"}) {
    const auto o = runShiprk(cmd);
    EXPECT_EQ(o.status, 2) << "'" << cmd << "': " << o.output;
  }
  // 5: the analysis blew up (a forced step above the stable one).
  std::ofstream(d / "blow.yaml") << smallWith(
      "solver: {end_time: 3e-4}",
      "solver: {end_time: 3e-4, time_step: 3e-6, allow_unstable_step: true}");
  const auto blow =
      runShiprk("run " + (d / "blow.yaml").string() + " -o " + (d / "blow").string() + " -j 1 -q");
  EXPECT_EQ(blow.status, 5) << blow.output;
  EXPECT_NE(blow.output.find("run stopped: the kinetic energy"), std::string::npos) << blow.output;
}

TEST(CliUsage, AMistypedCommandGetsASuggestion) {
  const auto o = runShiprk("rnu scene.yaml");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.output.find("unknown command 'rnu', did you mean 'run'?"), std::string::npos)
      << o.output;
  const auto far = runShiprk("frobnicate");
  EXPECT_EQ(far.status, 2);
  EXPECT_EQ(far.output.find("did you mean"), std::string::npos) << far.output;
  EXPECT_NE(far.output.find("unknown command 'frobnicate'"), std::string::npos) << far.output;
}

// -j defaults to OMP_NUM_THREADS, and -j beats it; a count far beyond the cores is refused
// with a message instead of libgomp's failure to create threads.
TEST(CliThreads, DefaultFromOmpNumThreadsAndASaneLimit) {
  const fs::path d = freshDir("threads_" + std::to_string(::getpid()));
  const std::string check = "run --check " + kSmall + " -o " + (d / "o").string();
  const auto env2 = runShiprk(check, "OMP_NUM_THREADS=2");
  ASSERT_EQ(env2.status, 0) << env2.output;
  EXPECT_NE(env2.output.find(", 2 threads"), std::string::npos) << env2.output;
  const auto j1 = runShiprk(check + " -j 1", "OMP_NUM_THREADS=2");
  ASSERT_EQ(j1.status, 0) << j1.output;
  EXPECT_NE(j1.output.find(", 1 threads"), std::string::npos) << j1.output;
  const auto envHuge = runShiprk(check, "OMP_NUM_THREADS=100000");
  EXPECT_EQ(envHuge.status, 2) << envHuge.output;
  EXPECT_NE(envHuge.output.find("OMP_NUM_THREADS=100000: more than"), std::string::npos)
      << envHuge.output;
  const auto huge = runShiprk(check + " -j 100000");
  EXPECT_EQ(huge.status, 2);
  EXPECT_NE(huge.output.find("--threads 100000: more than 4 threads per core"), std::string::npos)
      << huge.output;
  EXPECT_EQ(huge.output.find("libgomp"), std::string::npos) << huge.output;
}

// `run --check` prints its times with significant digits, not six decimals ("0.000001 s").
TEST(CliMessages, CheckPrintsTimesWithSignificantDigits) {
  const fs::path d = freshDir("check_" + std::to_string(::getpid()));
  const auto o = runShiprk("run --check " + kSmall + " -o " + d.string() + " -j 1");
  ASSERT_EQ(o.status, 0) << o.output;
  EXPECT_TRUE(std::regex_search(
      o.output, std::regex(R"(check: stable time step \d\.\d\de-06 s, using \d\.\d\de-06 s)")))
      << o.output;
}

TEST(CliMessages, ADirectoryOrADeviceAsTheSceneSaysWhatItIs) {
  const fs::path d = freshDir("notafile_" + std::to_string(::getpid()));
  const auto dir = runShiprk("mesh " + d.string() + " -o " + (d / "o").string());
  EXPECT_EQ(dir.status, 1);
  EXPECT_NE(dir.output.find(d.string() + ": is a directory, expected a scene file (YAML)"),
            std::string::npos)
      << dir.output;
  const auto dev = runShiprk("run /dev/null -o " + (d / "o").string());
  EXPECT_EQ(dev.status, 1);
  EXPECT_NE(dev.output.find("/dev/null: is a device, expected a scene file (YAML)"),
            std::string::npos)
      << dev.output;
  const auto info = runShiprk("info " + d.string());
  EXPECT_EQ(info.status, 1);
  EXPECT_NE(info.output.find("is a directory"), std::string::npos) << info.output;
}

// Gauge names become HDF5 groups of the results: one that cannot be is refused at its scene
// line, before any meshing or step, not reported as a full disk at the end of the run.
TEST(CliScene, AGaugeNameThatCannotBeStoredIsRefusedAtItsLine) {
  const fs::path d = freshDir("gauge_" + std::to_string(::getpid()));
  for (const char* name : {"a/b", "."}) {
    const std::string text = smallWith("name: centre", std::string("name: \"") + name + "\"");
    ASSERT_FALSE(text.empty());
    std::ofstream(d / "g.yaml") << text;
    int line = 1;
    for (std::size_t i = 0; i < text.find("gauges:"); ++i) line += text[i] == '\n';
    const auto o = runShiprk("run " + (d / "g.yaml").string() + " -o " + (d / "o").string());
    EXPECT_EQ(o.status, 1) << o.output;
    EXPECT_NE(o.output.find((d / "g.yaml").string() + ":" + std::to_string(line) +
                            ": output.gauges[0].name: gauge name '" + name + "'"),
              std::string::npos)
        << o.output;
    EXPECT_EQ(o.output.find("disk full"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(d / "o" / "model.h5"));
  }
}

TEST(CliExampleScene, WritesToAFileOrIntoAFolder) {
  const fs::path d = freshDir("example_" + std::to_string(::getpid()));
  const auto printed = runShiprk("example-scene");
  ASSERT_EQ(printed.status, 0);
  const auto file = runShiprk("example-scene -o " + (d / "my.yaml").string());
  ASSERT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(readFile(d / "my.yaml"), printed.output);
  EXPECT_EQ(shiprk::parseScene((d / "my.yaml").string()).title,
            shiprk::parseSceneText(printed.output, "x.yaml").title);
  const auto dir = runShiprk("example-scene -q -o " + (d / "sub").string() + "/");
  ASSERT_EQ(dir.status, 0) << dir.output;
  EXPECT_EQ(dir.output, "");
  EXPECT_EQ(readFile(d / "sub" / "example-scene.yaml"), printed.output);
  // Never over a file that is there (it may be the user's edited scene).
  std::ofstream(d / "mine.yaml") << "edited";
  const auto again = runShiprk("example-scene -o " + (d / "mine.yaml").string());
  EXPECT_EQ(again.status, 2) << again.output;
  EXPECT_EQ(readFile(d / "mine.yaml"), "edited");
  EXPECT_FALSE(fs::exists(d / "mine.yaml.tmp"));
}

// --model with a model meshed from another structure warns; another load case of the same
// structure (a different end time) does not.
TEST(CliModel, AModelOfAnotherSceneIsWarnedAbout) {
  const fs::path d = freshDir("model_" + std::to_string(::getpid()));
  ASSERT_EQ(runShiprk("mesh " + kSmall + " -o " + (d / "m").string() + " -q").status, 0);
  const std::string model = (d / "m" / "model.h5").string();
  std::ofstream(d / "finer.yaml") << smallWith("spacing: 0.03175", "spacing: 0.0254");
  std::ofstream(d / "longer.yaml") << smallWith("end_time: 3e-4", "end_time: 4e-4");
  const auto other = runShiprk("run --check " + (d / "finer.yaml").string() + " --model " + model +
                               " -o " + (d / "o1").string() + " -j 1 -q");
  EXPECT_EQ(other.status, 0) << other.output;
  EXPECT_NE(other.output.find("warning: the model " + model + " was meshed from another scene"),
            std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("resolution.spacing: 0.0318 m against 0.0254 m"), std::string::npos)
      << other.output;
  const auto same = runShiprk("run --check " + (d / "longer.yaml").string() + " --model " + model +
                              " -o " + (d / "o2").string() + " -j 1 -q");
  EXPECT_EQ(same.status, 0) << same.output;
  EXPECT_EQ(same.output.find("warning"), std::string::npos) << same.output;
}

// OpenCASCADE's CAD readers print colour-coded lines on standard output ("Total number of
// loaded entities"): none of it reaches a pipe, with -q or without.
TEST(CliMesh, CadImportPrintsNothingOfGmshsOwnIntoAPipe) {
  const fs::path d = freshDir("cadquiet_" + std::to_string(::getpid()));
  std::ofstream(d / "hull.yaml")
      << "title: coarse hull\ngeometry:\n  - {type: cad, name: hull, file: " << SHIPRK_SOURCE_DIR
      << "/ship-models/geometry/dtmb5415/ship_5415.igs, units: mm, scale: 24.83, mirror: y, "
         "thickness: 0.012, material: low_alloy_steel}\nresolution: {spacing: 2.0}\n"
         "solver: {end_time: 1e-3}\n";
  const auto stdoutOf = [&](const std::string& args) {
    const std::string cmd = std::string(SHIPRK_BINARY) + " " + args + " 2>/dev/null";
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return std::string("popen failed");
    char buf[4096];
    for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int rc = pclose(p);
    if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0) out += "[exit status " + std::to_string(rc) + "]";
    return out;
  };
  const std::string scene = (d / "hull.yaml").string();
  EXPECT_EQ(stdoutOf("mesh -q " + scene + " -o " + (d / "q").string()), "");
  const std::string loud = stdoutOf("mesh " + scene + " -o " + (d / "loud").string());
  EXPECT_EQ(loud.find('\x1b'), std::string::npos) << loud;
  EXPECT_EQ(loud.find("loaded entities"), std::string::npos) << loud;
  EXPECT_EQ(loud.rfind("mesh: ", 0), 0u) << loud;  // shiprk's own lines are still there
}
