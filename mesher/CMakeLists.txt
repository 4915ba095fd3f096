# shiprk_mesher: gmsh (OpenCASCADE) geometry → particle model.
file(GLOB SHIPRK_MESHER_SOURCES CONFIGURE_DEPENDS src/*.cpp)
if(NOT SHIPRK_MESHER_SOURCES)
  set(SHIPRK_MESHER_SOURCES ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
endif()
add_library(shiprk_mesher ${SHIPRK_MESHER_SOURCES})
target_include_directories(shiprk_mesher PUBLIC include PRIVATE src)
target_compile_definitions(shiprk_mesher PRIVATE
                           SHIPRK_GEOMETRY_DIR="${PROJECT_SOURCE_DIR}/ship-models/geometry")
target_link_libraries(shiprk_mesher PUBLIC shiprk_common PRIVATE shiprk_warnings gmsh::gmsh
                      OpenMP::OpenMP_CXX ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS shiprk_mesher MODULES ${VTK_LIBRARIES})
