# shiprk_materials: the material models and failure criteria (one file each) and their registry
# (registry.cpp). It needs only common's headers (shiprk/material_model.hpp, model.hpp,
# error.hpp), so that shiprk_common (scene parser, model file, estimate) can read the materials'
# descriptions while the solver runs their stress updates.
file(GLOB SHIPRK_MATERIAL_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(shiprk_materials ${SHIPRK_MATERIAL_SOURCES})
target_include_directories(shiprk_materials PUBLIC ${PROJECT_SOURCE_DIR}/common/include
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shiprk_materials PRIVATE shiprk_warnings)
