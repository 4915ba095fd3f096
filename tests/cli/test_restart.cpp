// Long runs survive faults (docs/reliability.md), through the `shiprk` binary: SIGKILL at a
// random step then --restart, SIGTERM (clean stop, checkpoint, restart), a disk that fills up
// mid-run (the SHIPRK_FAIL_WRITE_AFTER_BYTES hook), and OUT/run.log with -q. Each continued
// run must give results identical to the bit to an uninterrupted one.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_shiprk.hpp"
#include "shiprk/results.hpp"

extern char** environ;

namespace fs = std::filesystem;
using shiprk::testing::freshDir;
using shiprk::testing::runShiprk;
using shiprk::testing::runShiprkStdout;

namespace {

// The CLI test plate run ten times longer (2 613 steps, ~1–3 s), a checkpoint every 200 steps.
const char* kScene = R"(title: restart test plate
materials:
  al: {E: 69e9, nu: 0.3, density: 2700, yield_stress: 2.068e8}
geometry:
  - {type: plate, name: plate, size: [0.254, 0.254], thickness: 6.35e-3, material: al}
resolution: {spacing: 0.03175}
boundary_conditions:
  - {type: simply_supported, set: plate.edges}
loads:
  - {type: pressure, magnitude: 2.07e6, curve: step, components: [plate]}
output:
  interval: 2e-4
  gauges: [{name: centre, position: [0.127, 0.127, 0]}, {name: side, position: [0.06, 0.127, 0]}]
solver: {end_time: 3e-3, checkpoint_steps: 200}
)";

/// kScene run 10 times longer (26 129 steps, about 1 s on an idle core): the signal tests need the
/// run still going when the signal arrives, some time after the first checkpoint appeared, also
/// on a loaded machine (on kScene the loop after step 200 lasts about 0.1 s).
std::string longScene() {
  std::string text = kScene;
  text.replace(text.find("interval: 2e-4"), 14, "interval: 2e-3");
  text.replace(text.find("end_time: 3e-3"), 14, "end_time: 3e-2");
  return text;
}

/// A running `shiprk` with stdout and stderr in a file.
struct Child {
  pid_t pid = -1;
  fs::path log;
};

Child spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& extraEnv = {}) {
  return {shiprk::testing::spawnShiprk(args, log, extraEnv), log};
}

/// Exit status, or 128 + signal for a process killed by a signal.
int wait(const Child& c) { return shiprk::testing::waitShiprk(c.pid); }

bool exited(const Child& c, int& status) {
  int st = 0;
  if (waitpid(c.pid, &st, WNOHANG) != c.pid) return false;
  status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return true;
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Waits (up to 120 s) until `path` exists or the child ends; true if it exists.
bool waitFor(const fs::path& path, const Child& c, int& status, bool& ended) {
  ended = false;
  for (int i = 0; i < 12000; ++i) {
    if (fs::exists(path)) return true;
    if (exited(c, status)) {
      ended = true;
      return fs::exists(path);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

/// Frames (every field) and histories (energies, gauges) identical to the bit.
void expectSameResults(const fs::path& pa, const fs::path& pb) {
  shiprk::ResultsReader a(pa.string()), b(pb.string());
  ASSERT_EQ(a.numFrames(), b.numFrames());
  EXPECT_EQ(a.numFrames(), 16u);
  for (std::size_t i = 0; i < a.numFrames(); ++i) {
    const shiprk::Frame fa = a.frame(i), fb = b.frame(i);
    EXPECT_EQ(fa.time, fb.time) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.displacement, fb.displacement)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.velocity, fb.velocity)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.fiber, fb.fiber)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.plasticStrainMax, fb.plasticStrainMax)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.misesMax, fb.misesMax)) << "frame " << i;
  }
  const shiprk::History &ha = a.history(), &hb = b.history();
  EXPECT_GT(ha.time.size(), 400u);
  EXPECT_TRUE(sameBits(ha.time, hb.time));
  EXPECT_TRUE(sameBits(ha.kineticEnergy, hb.kineticEnergy));
  EXPECT_TRUE(sameBits(ha.internalEnergy, hb.internalEnergy));
  EXPECT_TRUE(sameBits(ha.plasticDissipation, hb.plasticDissipation));
  EXPECT_TRUE(sameBits(ha.externalWork, hb.externalWork));
  EXPECT_TRUE(sameBits(ha.timeStep, hb.timeStep));
  EXPECT_TRUE(sameBits(ha.hourglassEnergy, hb.hourglassEnergy));
  EXPECT_TRUE(sameBits(ha.rotationalKineticEnergy, hb.rotationalKineticEnergy));
  ASSERT_EQ(ha.gaugeDisplacement.size(), 2u);
  for (std::size_t g = 0; g < ha.gaugeDisplacement.size(); ++g) {
    EXPECT_TRUE(sameBits(ha.gaugeDisplacement[g], hb.gaugeDisplacement[g])) << "gauge " << g;
    EXPECT_TRUE(sameBits(ha.gaugeVelocity[g], hb.gaugeVelocity[g])) << "gauge " << g;
  }
  EXPECT_EQ(a.info().energyImbalance, b.info().energyImbalance);
  EXPECT_EQ(b.info().status, "complete");
}

class Restart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One directory per process: ctest runs each test in a process of its own, in parallel.
    base_ = freshDir("restart_" + std::to_string(::getpid()));
    std::ofstream(base_ / "scene.yaml") << kScene;
    std::ofstream(base_ / "long.yaml") << longScene();
    ref_ = base_ / "ref";
    refRun_ = runShiprk("run " + scene() + " -o " + ref_.string() + " -j 1 -q");
  }
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(base_);  // else: evidence
  }
  static std::string scene() { return (base_ / "scene.yaml").string(); }
  static std::string longScenePath() { return (base_ / "long.yaml").string(); }
  static std::vector<std::string> runArgs(const fs::path& out) {
    return {"run", scene(), "-o", out.string(), "-j", "1", "-q"};
  }
  static std::vector<std::string> longRunArgs(const fs::path& out) {
    return {"run", longScenePath(), "-o", out.string(), "-j", "1", "-q"};
  }
  void SetUp() override {
    ASSERT_EQ(refRun_.status, 0) << refRun_.output;
    ASSERT_TRUE(fs::exists(ref_ / "results.h5"));
  }
  static fs::path base_, ref_;
  static shiprk::testing::Outcome refRun_;
};
fs::path Restart::base_, Restart::ref_;
shiprk::testing::Outcome Restart::refRun_;

TEST_F(Restart, SigkillAtARandomStepThenRestartGivesTheSameBits) {
  std::random_device rd;
  const unsigned seed = rd();
  std::mt19937 rng(seed);
  // Time of the loop after the first checkpoint, from the reference run's log.
  const std::string refLog = readFile(ref_ / "run.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(refLog, m, std::regex(R"(done: 2613 steps in ([0-9.]+)s)")))
      << refLog;
  const double loopSeconds = std::stod(m[1]);
  double fraction = std::uniform_real_distribution<double>(0.05, 0.8)(rng);
  for (int attempt = 0; attempt < 4; ++attempt, fraction *= 0.3) {
    const fs::path out = base_ / ("kill" + std::to_string(attempt));
    fs::remove_all(out);
    fs::create_directories(out);
    const Child c = spawn(runArgs(out), base_ / ("kill" + std::to_string(attempt) + ".txt"));
    ASSERT_GT(c.pid, 0);
    int status = -1;
    bool ended = false;
    ASSERT_TRUE(waitFor(out / "checkpoint.h5", c, status, ended)) << readFile(c.log);
    if (ended) continue;  // finished between checkpoint and kill: try earlier
    const auto delay = std::chrono::microseconds(static_cast<long>(fraction * loopSeconds * 1e6));
    std::this_thread::sleep_for(delay);
    ::kill(c.pid, SIGKILL);
    status = wait(c);
    if (status != 128 + SIGKILL) continue;  // it finished before the kill
    SCOPED_TRACE("seed " + std::to_string(seed) + ", killed " +
                 std::to_string(delay.count() / 1000) + " ms after the first checkpoint");
    std::printf("killed %ld ms after the first checkpoint (seed %u)\n",
                static_cast<long>(delay.count() / 1000), seed);
    EXPECT_FALSE(fs::exists(out / "results.h5"));
    ASSERT_TRUE(fs::exists(out / "checkpoint.h5"));
    const auto rest = runShiprk("run " + scene() + " -o " + out.string() + " -j 1 -q --restart");
    ASSERT_EQ(rest.status, 0) << rest.output;
    const std::string log = readFile(out / "run.log");
    std::smatch at;
    ASSERT_TRUE(std::regex_search(
        log, at, std::regex(R"(restart: continuing from .* at step (\d+) of 2613)")))
        << log;
    std::printf("continued from the checkpoint at step %s of 2613\n", at[1].str().c_str());
    EXPECT_FALSE(fs::exists(out / "checkpoint.h5"));
    EXPECT_FALSE(fs::exists(out / "checkpoint-frames"));
    expectSameResults(ref_ / "results.h5", out / "results.h5");
    return;
  }
  FAIL() << "the run finished before every kill: make the test scene longer";
}

TEST_F(Restart, SigtermStopsAfterACheckpointAndRestartFinishesIdentically) {
  const fs::path out = base_ / "term";
  fs::remove_all(out);
  fs::create_directories(out);
  const Child c = spawn(longRunArgs(out), base_ / "term.txt");
  ASSERT_GT(c.pid, 0);
  int status = -1;
  bool ended = false;
  ASSERT_TRUE(waitFor(out / "checkpoint.h5", c, status, ended)) << readFile(c.log);
  ASSERT_FALSE(ended) << "finished before SIGTERM: " << readFile(c.log);
  ::kill(c.pid, SIGTERM);
  status = wait(c);
  const std::string said = readFile(c.log);
  ASSERT_EQ(status, 3) << said;  // documented: stopped by a signal after a checkpoint
  EXPECT_NE(said.find("stopped: SIGTERM at step"), std::string::npos) << said;
  EXPECT_NE(said.find("continue it with: shiprk run"), std::string::npos) << said;
  EXPECT_NE(said.find("--restart"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(out / "results.h5"));
  EXPECT_FALSE(fs::exists(out / "results.h5.tmp"));
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_EQ(shiprk::fileKind((out / "checkpoint.h5").string()), "shiprk-checkpoint");
  const std::string log = readFile(out / "run.log");
  EXPECT_NE(log.find("stopped by SIGTERM at step"), std::string::npos) << log;

  // The frames so far can be looked at before the run is continued: post on the checkpoint.
  const auto partial = runShiprkStdout("post --json " + (out / "checkpoint.h5").string() + " -o " +
                                       (base_ / "term-partial").string());
  ASSERT_EQ(partial.status, 0) << partial.output;
  const auto pj = nlohmann::json::parse(partial.output);
  // Its warning (no time histories yet) is in the document and on stderr.
  EXPECT_NE(partial.errors.find("WARNING: "), std::string::npos) << partial.errors;
  EXPECT_GE(pj["frames"].get<int>(), 1) << partial.output;
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));  // untouched: the run can still continue

  // Starting again without --restart would throw the checkpoint away: refused.
  const auto again = runShiprk("run " + longScenePath() + " -o " + out.string() + " -j 1 -q");
  EXPECT_EQ(again.status, 1) << again.output;
  EXPECT_NE(again.output.find("a checkpoint of an unfinished run is here"), std::string::npos)
      << again.output;

  const auto rest =
      runShiprk("run " + longScenePath() + " -o " + out.string() + " -j 1 -q --restart");
  ASSERT_EQ(rest.status, 0) << rest.output;
  const fs::path ref = base_ / "long-ref";
  const auto refRun = runShiprk("run " + longScenePath() + " -o " + ref.string() + " -j 1 -q");
  ASSERT_EQ(refRun.status, 0) << refRun.output;
  expectSameResults(ref / "results.h5", out / "results.h5");

  // The finished run removed its checkpoint: nothing to continue.
  const auto none =
      runShiprk("run " + longScenePath() + " -o " + out.string() + " -j 1 -q --restart");
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.output.find("no checkpoint to restart from"), std::string::npos) << none.output;
}

// Ctrl-C is the same clean stop as SIGTERM.
TEST_F(Restart, SigintStopsAfterACheckpointToo) {
  const fs::path out = base_ / "int";
  fs::remove_all(out);
  fs::create_directories(out);
  const Child c = spawn(longRunArgs(out), base_ / "int.txt");
  ASSERT_GT(c.pid, 0);
  int status = -1;
  bool ended = false;
  ASSERT_TRUE(waitFor(out / "checkpoint.h5", c, status, ended)) << readFile(c.log);
  ASSERT_FALSE(ended) << "finished before SIGINT: " << readFile(c.log);
  ::kill(c.pid, SIGINT);
  status = wait(c);
  const std::string said = readFile(c.log);
  EXPECT_EQ(status, 3) << said;
  EXPECT_NE(said.find("stopped: SIGINT at step"), std::string::npos) << said;
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(out / "results.h5"));
}

TEST_F(Restart, RestartRefusesAChangedScene) {
  const fs::path out = base_ / "changed";
  fs::remove_all(out);
  fs::create_directories(out);
  const Child c = spawn(runArgs(out), base_ / "changed.txt");
  int status = -1;
  bool ended = false;
  ASSERT_TRUE(waitFor(out / "checkpoint.h5", c, status, ended)) << readFile(c.log);
  ::kill(c.pid, SIGKILL);
  wait(c);
  std::string text = kScene;
  text.replace(text.find("magnitude: 2.07e6"), 17, "magnitude: 2.5e6");
  const fs::path changed = base_ / "changed.yaml";
  std::ofstream(changed) << text;
  const std::string model = readFile(out / "model.h5"), copy = readFile(out / "scene.yaml"),
                    checkpoint = readFile(out / "checkpoint.h5");
  ASSERT_FALSE(model.empty());
  const auto r =
      runShiprk("run " + changed.string() + " -o " + out.string() + " -j 1 -q --restart");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("the checkpoint was written for another scene"), std::string::npos)
      << r.output;
  // Refused before anything was touched: not meshed again, the scene copy not replaced.
  EXPECT_EQ(readFile(out / "model.h5"), model);
  EXPECT_EQ(readFile(out / "scene.yaml"), copy);
  EXPECT_EQ(readFile(out / "checkpoint.h5"), checkpoint);
  // The unchanged scene still continues it.
  const auto rest = runShiprk("run " + scene() + " -o " + out.string() + " -j 1 -q --restart");
  ASSERT_EQ(rest.status, 0) << rest.output;
  expectSameResults(ref_ / "results.h5", out / "results.h5");
}

// A write that fails after the last step (here results.h5.tmp cannot be created: a folder is in
// its place) reports the real cause, not a full disk, and leaves a checkpoint of the last step:
// --restart then only writes the results, identical to an uninterrupted run.
TEST_F(Restart, AWriteFailureAtTheEndLeavesACheckpointThatFinishes) {
  const fs::path out = base_ / "endfail";
  fs::remove_all(out);
  fs::create_directories(out / "results.h5.tmp");
  std::ofstream(out / "results.h5.tmp" / "keep") << "x";
  const auto r = runShiprk("run " + scene() + " -o " + out.string() + " -j 1 -q");
  EXPECT_EQ(r.status, 4) << r.output;
  EXPECT_NE(r.output.find("shiprk: error: write failed: " + (out / "results.h5.tmp").string()),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("Is a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("disk full"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(step 2613) is intact"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5"));
  fs::remove_all(out / "results.h5.tmp");
  const auto rest = runShiprk("run " + scene() + " -o " + out.string() + " -j 1 -q --restart");
  ASSERT_EQ(rest.status, 0) << rest.output;
  EXPECT_NE(
      readFile(out / "run.log")
          .find("continuing from " + (out / "checkpoint.h5").string() + " at step 2613 of 2613"),
      std::string::npos);
  expectSameResults(ref_ / "results.h5", out / "results.h5");
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5"));
}

// A disk that fills up between the first and the second checkpoint: the run stops with a clear
// message and status 4, writes no results, and the first checkpoint continues identically.
TEST_F(Restart, DiskFullMidRunStopsCleanlyAndTheLastCheckpointContinues) {
  // Bytes written by the reference run after its first and second checkpoints (the same files in
  // the same order as any run of this scene into an empty directory).
  const std::string refLog = readFile(ref_ / "run.log");
  const std::regex line(
      R"(checkpoint: step (\d+) of 2613 .*; (\d+) bytes written by this process)");
  std::vector<unsigned long long> bytes;
  for (auto it = std::sregex_iterator(refLog.begin(), refLog.end(), line);
       it != std::sregex_iterator(); ++it)
    bytes.push_back(std::stoull((*it)[2]));
  ASSERT_GE(bytes.size(), 3u) << refLog;
  const unsigned long long limit = (bytes[0] + bytes[1]) / 2;

  const fs::path out = base_ / "full";
  fs::remove_all(out);
  fs::create_directories(out);
  const Child c = spawn(runArgs(out), base_ / "full.txt",
                        {"SHIPRK_FAIL_WRITE_AFTER_BYTES=" + std::to_string(limit)});
  const int status = wait(c);
  const std::string said = readFile(c.log);
  EXPECT_EQ(status, 4) << said;  // documented: a write failed
  EXPECT_NE(said.find("shiprk: error: write failed: " + out.string()), std::string::npos) << said;
  EXPECT_NE(said.find("No space left on device"), std::string::npos) << said;
  EXPECT_NE(said.find("the last checkpoint " + (out / "checkpoint.h5").string() +
                      " (step 200) is intact: continue with --restart once the cause is fixed"),
            std::string::npos)
      << said;
  EXPECT_FALSE(fs::exists(out / "results.h5"));
  EXPECT_FALSE(fs::exists(out / "results.h5.tmp"));
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5.tmp"));
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_NE(readFile(out / "run.log").find("error: write failed"), std::string::npos);

  const auto rest = runShiprk("run " + scene() + " -o " + out.string() + " -j 1 -q --restart");
  ASSERT_EQ(rest.status, 0) << rest.output;
  EXPECT_NE(readFile(out / "run.log").find("at step 200 of 2613"), std::string::npos);
  expectSameResults(ref_ / "results.h5", out / "results.h5");
}

// -q keeps progress off the terminal; OUT/run.log has every line with a UTC timestamp.
TEST_F(Restart, RunLogRecordsProgressEvenWithQuiet) {
  for (const char* progress : {"stable step", "checkpoint: step 200", "done: 2613 steps"})
    EXPECT_EQ(refRun_.output.find(progress), std::string::npos) << refRun_.output;
  const std::string log = readFile(ref_ / "run.log");
  const std::regex stamped(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z  \S)");
  std::istringstream lines(log);
  int n = 0;
  for (std::string l; std::getline(lines, l); ++n)
    EXPECT_TRUE(std::regex_search(l, stamped)) << "line without a timestamp: " << l;
  EXPECT_GT(n, 10);
  for (const char* progress : {"shiprk 0.", "stable step", "checkpoint: step 200 of 2613",
                               "done: 2613 steps", "run: 2613 steps", "results: "})
    EXPECT_NE(log.find(progress), std::string::npos) << progress << " not in\n" << log;

  // Without -q the same progress lines reach the terminal.
  const fs::path out = base_ / "loud";
  fs::remove_all(out);
  const auto loud = runShiprk("run " + std::string(SHIPRK_SOURCE_DIR) +
                              "/tests/scenes/cli_small_plate.yaml -o " + out.string() + " -j 1");
  ASSERT_EQ(loud.status, 0) << loud.output;
  EXPECT_NE(loud.output.find("stable step"), std::string::npos) << loud.output;
  EXPECT_NE(readFile(out / "run.log").find("stable step"), std::string::npos);
}

}  // namespace
