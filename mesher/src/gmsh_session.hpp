// RAII ownership of gmsh's process-wide state, and translation of gmsh's std::string
// exceptions into shiprk::Error.
#pragma once

#include <string>
#include <utility>

#include "shiprk/error.hpp"

namespace shiprk::mesher {

/// Initialises gmsh on construction and finalises it on destruction. gmsh keeps one global
/// model, so only one session may exist at a time; a second throws shiprk::Error.
/// gmsh::initialize() sets the OpenMP thread count of the whole process to 1 (and finalize
/// does not undo it), which would silently serialise the solver after meshing: the count
/// seen before initialising is restored on destruction. While the session lives, gmsh runs
/// single-threaded on purpose: its multithreaded 2-D meshing races on curves shared by faces
/// (full-quad recombination rewrites them), giving non-conforming junctions at random.
class GmshSession {
 public:
  /// verbose = false silences gmsh's terminal output (General.Terminal = 0) and, while the
  /// session lives, the process's standard output: OpenCASCADE's STEP/IGES readers print
  /// colour-coded lines straight to std::cout, past every gmsh option, also into a pipe.
  explicit GmshSession(bool verbose = false, const std::string& modelName = "shiprk");
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  /// Sets a numeric gmsh option, turning a gmsh failure into shiprk::Error.
  static void option(const std::string& name, double value);

 private:
  int ompThreads_ = 1;
  int savedStdout_ = -1;  ///< descriptor 1 as it was, while it points at /dev/null
};

/// Runs f(), rethrowing gmsh's std::string exceptions as shiprk::Error("<what>: <gmsh msg>").
template <class F>
decltype(auto) gmshCall(const std::string& what, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const std::string& message) {
    throw Error(what + ": gmsh: " + message);
  } catch (const char* message) {
    throw Error(what + ": gmsh: " + std::string(message));
  }
}

}  // namespace shiprk::mesher
