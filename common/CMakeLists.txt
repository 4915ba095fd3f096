# shiprk_common: the data that passes between stages (model, scene, results) and its HDF5 I/O.
file(GLOB SHIPRK_COMMON_SOURCES CONFIGURE_DEPENDS src/*.cpp)
if(NOT SHIPRK_COMMON_SOURCES)
  set(SHIPRK_COMMON_SOURCES ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
endif()
add_library(shiprk_common ${SHIPRK_COMMON_SOURCES})
target_include_directories(shiprk_common PUBLIC include)
target_link_libraries(shiprk_common PUBLIC Eigen3::Eigen shiprk_materials PRIVATE shiprk_warnings yaml-cpp HDF5::HDF5
                      nlohmann_json::nlohmann_json)
target_compile_definitions(shiprk_common PRIVATE SHIPRK_VERSION="${PROJECT_VERSION}"
                           SHIPRK_BUILD_FLAGS="${SHIPRK_BUILD_FLAGS}")
