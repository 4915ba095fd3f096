# `import shiprk`: the scene parser, mesher, solver, results reader and post stage for Python,
# with models and results as numpy arrays (docs/python.md). Built for Debian's own python3, the
# interpreter whose packages (numpy, matplotlib) scripts/setup installs, when it is there.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python module is not built (scripts/setup installs it)")
  return()
endif()
message(STATUS "Python module: build/python/ for ${PYTHON_EXECUTABLE}")
# The module is a shared object: the static stage libraries linked into it must be PIC.
set_target_properties(shiprk_materials shiprk_common shiprk_mesher shiprk_solver shiprk_post
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
# NO_EXTRAS: no LTO (its serial link prints a warning and adds a minute on a small machine).
pybind11_add_module(shiprk_python NO_EXTRAS shiprk_python.cpp)
set_target_properties(shiprk_python PROPERTIES OUTPUT_NAME shiprk
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(shiprk_python PRIVATE shiprk_mesher shiprk_solver shiprk_post
                      shiprk_warnings OpenMP::OpenMP_CXX)
target_compile_definitions(shiprk_python PRIVATE SHIPRK_VERSION="${PROJECT_VERSION}")
# The interpreter, for scripts/build (the .pth) and the tests.
set(SHIPRK_PYTHON_EXECUTABLE ${PYTHON_EXECUTABLE} CACHE INTERNAL "python3 of the module")
