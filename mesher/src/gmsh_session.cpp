#include "gmsh_session.hpp"

#include <gmsh.h>
#include <omp.h>

#include <atomic>

namespace shiprk::mesher {

namespace {
std::atomic<bool> gActive{false};
}

GmshSession::GmshSession(bool verbose, const std::string& modelName) {
  bool expected = false;
  if (!gActive.compare_exchange_strong(expected, true))
    throw Error("mesher: gmsh is already in use in this process (one model at a time)");
  ompThreads_ = omp_get_max_threads();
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
  omp_set_num_threads(ompThreads_);
  gActive = false;
}

void GmshSession::option(const std::string& name, double value) {
  gmshCall("setting gmsh option " + name, [&] { gmsh::option::setNumber(name, value); });
}

}  // namespace shiprk::mesher
