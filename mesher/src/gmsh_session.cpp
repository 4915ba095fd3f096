#include "gmsh_session.hpp"

#include <fcntl.h>
#include <gmsh.h>
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <iostream>

namespace shiprk::mesher {

namespace {
std::atomic<bool> gActive{false};

/// Points descriptor 1 at /dev/null; returns the saved descriptor, -1 if it could not.
int silenceStdout() {
  std::cout.flush();
  std::fflush(stdout);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null < 0) return -1;
  const int saved = ::fcntl(1, F_DUPFD_CLOEXEC, 3);
  if (saved >= 0 && ::dup2(null, 1) < 0) {
    ::close(saved);
    ::close(null);
    return -1;
  }
  ::close(null);
  return saved;
}

void restoreStdout(int saved) {
  if (saved < 0) return;
  std::cout.flush();  // what OpenCASCADE left in the buffers goes to /dev/null too
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
}
}  // namespace

GmshSession::GmshSession(bool verbose, const std::string& modelName) {
  bool expected = false;
  if (!gActive.compare_exchange_strong(expected, true))
    throw Error("mesher: gmsh is already in use in this process (one model at a time)");
  ompThreads_ = omp_get_max_threads();
  if (!verbose) savedStdout_ = silenceStdout();
  bool initialised = false;
  try {
    gmsh::initialize(0, nullptr, false);
    initialised = true;
    gmsh::option::setNumber("General.Terminal", verbose ? 1 : 0);
    gmsh::option::setNumber("General.Verbosity", verbose ? 5 : 0);
    // Multithreaded meshing/recombination crashes at random in 4.8.4.
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::model::add(modelName);
  } catch (const std::string& message) {
    if (initialised) gmsh::finalize();
    restoreStdout(savedStdout_);
    omp_set_num_threads(ompThreads_);
    gActive = false;
    throw Error("mesher: could not initialise gmsh: " + message);
  }
}

GmshSession::~GmshSession() {
  try {
    gmsh::finalize();
  } catch (...) {
    // A destructor must not throw; gmsh state is gone either way.
  }
  restoreStdout(savedStdout_);
  omp_set_num_threads(ompThreads_);
  gActive = false;
}

void GmshSession::option(const std::string& name, double value) {
  gmshCall("setting gmsh option " + name, [&] { gmsh::option::setNumber(name, value); });
}

}  // namespace shiprk::mesher
