# Fails if any source, scene, CMake file, script or test of the project names the reference folder
# that developers keep beside their checkout, or its environment variable: a user clones this
# repository alone, so everything a build, test or run reads must be inside it.
# Usage: cmake -DSOURCE_DIR=<checkout> -P self_contained.cmake
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "self_contained.cmake: give -DSOURCE_DIR=<checkout>")
endif()
set(patterns "*.cpp" "*.hpp" "*.h" "*.c" "*.yaml" "*.yml" "*.geo" "*.cmake" "CMakeLists.txt"
             "*.py" "*.sh")
set(files)
foreach(dir apps bench cmake common mesher post scripts ship-models solver tests .ci)
  foreach(p ${patterns})
    file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/${p}")
    list(APPEND files ${found})
  endforeach()
endforeach()
# Scripts without an extension.
file(GLOB scripts "${SOURCE_DIR}/scripts/*" "${SOURCE_DIR}/.ci/*")
list(APPEND files ${scripts} "${SOURCE_DIR}/CMakeLists.txt")
list(REMOVE_DUPLICATES files)
list(FILTER files EXCLUDE REGEX "/tests/self_contained\\.cmake$")
# The two spellings, built from pieces so that this file does not match itself.
set(dotdot "..")
set(bad1 "${dotdot}/shared")
set(bad2 "SHIPRK_SHARED_")
set(hits 0)
foreach(f ${files})
  if(IS_DIRECTORY "${f}")
    continue()
  endif()
  file(STRINGS "${f}" lines REGEX "(${dotdot}/shared|${bad2}|shared/(ship-geometry|reference-data|notes))")
  foreach(l ${lines})
    file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
    message("${rel}: ${l}")
    math(EXPR hits "${hits} + 1")
  endforeach()
endforeach()
list(LENGTH files n)
if(hits GREATER 0)
  message(FATAL_ERROR "${hits} line(s) name a folder outside the checkout; copy what is needed "
                      "into the repository (ship-models/geometry/, tests/validation/reference-data/)")
endif()
message("self-contained: ${n} files scanned, none names a folder outside the checkout")
