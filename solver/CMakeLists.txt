# Material models and failure criteria (linked by shiprk_common).
add_subdirectory(materials)

# shiprk_solver: RKPM shell dynamics. Internal headers in src/ are visible to the tests.
file(GLOB SHIPRK_SOLVER_SOURCES CONFIGURE_DEPENDS src/*.cpp)
if(NOT SHIPRK_SOLVER_SOURCES)
  set(SHIPRK_SOLVER_SOURCES ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
endif()
add_library(shiprk_solver ${SHIPRK_SOLVER_SOURCES})
target_include_directories(shiprk_solver PUBLIC include PRIVATE src)
target_link_libraries(shiprk_solver PUBLIC shiprk_common PRIVATE shiprk_warnings CGAL::CGAL
                      OpenMP::OpenMP_CXX)
target_compile_definitions(shiprk_solver PRIVATE SHIPRK_VERSION="${PROJECT_VERSION}"
                           SHIPRK_BUILD_FLAGS="${SHIPRK_BUILD_FLAGS}")
