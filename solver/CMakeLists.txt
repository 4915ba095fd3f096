# Material models and failure criteria (linked by shiprk_common).
add_subdirectory(materials)

# shiprk_solver: RKPM shell dynamics. Internal headers in src/ are visible to the tests.
# src/parallel: the communicator, the chunked sums, the ownership (docs/parallel.md); without
# SHIPRK_MPI the communicator is the serial one.
file(GLOB SHIPRK_SOLVER_SOURCES CONFIGURE_DEPENDS src/*.cpp src/parallel/*.cpp)
if(NOT SHIPRK_SOLVER_SOURCES)
  set(SHIPRK_SOLVER_SOURCES ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
endif()
add_library(shiprk_solver ${SHIPRK_SOLVER_SOURCES})
target_include_directories(shiprk_solver PUBLIC include PRIVATE src)
target_link_libraries(shiprk_solver PUBLIC shiprk_common PRIVATE shiprk_warnings CGAL::CGAL
                      OpenMP::OpenMP_CXX)
target_compile_definitions(shiprk_solver PRIVATE SHIPRK_VERSION="${PROJECT_VERSION}"
                           SHIPRK_BUILD_FLAGS="${SHIPRK_BUILD_FLAGS}")
if(SHIPRK_MPI)
  target_link_libraries(shiprk_solver PRIVATE MPI::MPI_CXX)
  target_compile_definitions(shiprk_solver PRIVATE SHIPRK_HAVE_MPI=1)
endif()
