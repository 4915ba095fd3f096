// The post stage on a full disk: PATH.tmp made a link to /dev/full, where every write fails
// with ENOSPC as on a full disk. Each failure is a WriteError naming the file, and leaves
// neither the file nor its temporary behind; the series' index (.pvd) is not written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "post_fixtures.hpp"
#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk::post {
namespace {

namespace fs = std::filesystem;

/// The message of the WriteError that `f` throws; empty if it throws none.
template <class F>
std::string writeErrorOf(F&& f) {
  try {
    f();
  } catch (const WriteError& e) {
    return e.what();
  } catch (...) {
    return "another exception";
  }
  return "";
}

/// Files under `dir` whose name ends in `.tmp` (links too).
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") found.push_back(e.path().string());
  return found;
}

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
    dir = test::freshDir("full_disk");
    model = test::makePlate(9, 5, 1.0, 0.5, 0.01);
    for (int k = 0; k < 3; ++k) frames.push_back(test::makeFrame(model, 1e-3 * k, 0.01 * k));
  }
  /// PATH.tmp as a link to /dev/full: the write of PATH fails as on a full disk.
  void fill(const fs::path& path) {
    fs::create_directories(path.parent_path());
    fs::create_symlink("/dev/full", path.string() + ".tmp");
  }
  std::string dir;
  ParticleModel model;
  std::vector<Frame> frames;
};

TEST_F(FullDisk, EachWriterThrowsWriteErrorAndLeavesNothing) {
  const std::string vtu = dir + "/a.vtu", pvd = dir + "/a.pvd", csv = dir + "/a.csv";
  fill(vtu);
  fill(pvd);
  fill(csv);
  std::string msg = writeErrorOf([&] { writeVtu(shellGrid(model, frames[0]), vtu); });
  EXPECT_NE(msg.find(vtu), std::string::npos) << msg;
  msg = writeErrorOf([&] { writePvd(pvd, {{0.0, 0, "shell", "a.vtu"}}); });
  EXPECT_NE(msg.find(pvd), std::string::npos) << msg;
  EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
  msg = writeErrorOf([&] { writeDamageCsv({}, csv); });
  EXPECT_NE(msg.find(csv), std::string::npos) << msg;
  for (const std::string& p : {vtu, pvd, csv}) {
    EXPECT_FALSE(fs::exists(p)) << p;
    EXPECT_FALSE(fs::is_symlink(p + ".tmp")) << p;
  }
}

// The disk fills in the middle of the series: the files before are whole, the one that failed
// and the index are not there, and no temporary is left.
TEST_F(FullDisk, SeriesStopsAtTheFailedFrameWithoutIndex) {
  fill(fs::path(dir) / "results_vtk" / "shell_000001.vtu");
  PostOptions opt;
  opt.outDir = dir;
  opt.writePictures = false;
  const std::string msg = writeErrorOf(
      [&] { postProcess(model, frames, test::makeHistory(model, 5, 1e-4, 0.01, 100.0), opt); });
  EXPECT_NE(msg.find("shell_000001.vtu"), std::string::npos) << msg;
  EXPECT_TRUE(temporaries(dir).empty()) << temporaries(dir).front();
  EXPECT_TRUE(fs::exists(fs::path(dir) / "results_vtk" / "shell_000000.vtu"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "results_vtk" / "shell_000001.vtu"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "results.pvd"));
}

TEST_F(FullDisk, IndexThatCannotBeWrittenIsAWriteError) {
  fill(fs::path(dir) / "results.pvd");
  PostOptions opt;
  opt.outDir = dir;
  opt.writePictures = false;
  const std::string msg = writeErrorOf(
      [&] { postProcess(model, frames, test::makeHistory(model, 5, 1e-4, 0.01, 100.0), opt); });
  EXPECT_NE(msg.find("results.pvd"), std::string::npos) << msg;
  EXPECT_TRUE(temporaries(dir).empty()) << temporaries(dir).front();
  EXPECT_FALSE(fs::exists(fs::path(dir) / "results.pvd"));
}

TEST_F(FullDisk, PictureThatCannotBeWrittenIsAWriteError) {
  if (!canRender()) GTEST_SKIP() << renderDisplay().reason;
  const std::string png = dir + "/c.png";
  fill(png);
  const std::string msg =
      writeErrorOf([&] { renderContour(model, frames[2], "displacement", 64, 64, {}, png); });
  EXPECT_NE(msg.find(png), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(png));
  EXPECT_FALSE(fs::is_symlink(png + ".tmp"));
}

// The one line `shiprk post` prints for the series.
TEST(PostSummaryLine, CountsFramesFilesAndPictures) {
  PostSummary s;
  s.framesWritten = 2;
  s.files = {"o/r_vtk/shell_000000.vtu",
             "o/r_vtk/particles_000000.vtu",
             "o/r_vtk/shell_000001.vtu",
             "o/r_vtk/particles_000001.vtu",
             "o/r.pvd",
             "o/r_damage.csv",
             "o/r_damage.json",
             "o/r_plastic_strain.png",
             "o/r_energies.png",
             "o/r_post.json"};
  s.seconds = 3.21;
  EXPECT_EQ(describePost(s),
            "post: 2 frames → o/r.pvd (4 .vtu), damage table, 2 pictures in 3.2 s");
}

}  // namespace
}  // namespace shiprk::post
