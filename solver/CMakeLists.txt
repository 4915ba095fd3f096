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

# UMFPACK (SuiteSparse, libsuitesparse-dev) for the static analyses' sparse LU, where found
# (src/sparse_direct.cpp; docs/solver.md "Linear solvers"). Without it Eigen's SparseLU.
find_path(SHIPRK_UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse)
find_library(SHIPRK_UMFPACK_LIBRARY umfpack)
find_library(SHIPRK_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
if(SHIPRK_UMFPACK_INCLUDE_DIR AND SHIPRK_UMFPACK_LIBRARY AND SHIPRK_SUITESPARSECONFIG_LIBRARY)
  target_include_directories(shiprk_solver SYSTEM PRIVATE ${SHIPRK_UMFPACK_INCLUDE_DIR})
  target_link_libraries(shiprk_solver PRIVATE ${SHIPRK_UMFPACK_LIBRARY}
                        ${SHIPRK_SUITESPARSECONFIG_LIBRARY} ${CMAKE_DL_LIBS})
  target_compile_definitions(shiprk_solver PRIVATE SHIPRK_HAVE_UMFPACK=1)
  message(STATUS "shiprk: UMFPACK found (${SHIPRK_UMFPACK_LIBRARY}): the static analyses can use it")
else()
  target_link_libraries(shiprk_solver PRIVATE ${CMAKE_DL_LIBS})
  message(STATUS "shiprk: UMFPACK not found (libsuitesparse-dev): the static analyses use Eigen's SparseLU")
endif()
