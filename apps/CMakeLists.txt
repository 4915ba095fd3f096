# The thin `shiprk` command-line front end.
add_executable(shiprk shiprk.cpp)
target_link_libraries(shiprk PRIVATE shiprk_mesher shiprk_solver shiprk_post shiprk_warnings
                      CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_definitions(shiprk PRIVATE SHIPRK_VERSION="${PROJECT_VERSION}")

# The Python module `shiprk` (pybind11, Debian's pybind11-dev), built into build/python/ when
# pybind11 is there; a build without it still builds everything else.
add_subdirectory(python)
