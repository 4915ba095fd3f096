cmake_minimum_required(VERSION 3.22)
project(shiprk VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHIPRK_NATIVE "Optimise for this machine's CPU (-march=native); off = portable x86-64" OFF)
option(SHIPRK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHIPRK_WERROR "Treat warnings in our code as errors" OFF)
option(SHIPRK_MPI "Build the MPI pieces (Open MPI, parallel HDF5; docs/parallel.md) and their tests (ctest -L mpi)" OFF)
option(SHIPRK_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; see docs/reliability.md)" OFF)

# Before the dependencies: CGAL's config declares BUILD_TESTING with default OFF.
include(CTest)
include(cmake/Dependencies.cmake)

# Warnings for our own targets only (dependencies are included as SYSTEM).
add_library(shiprk_warnings INTERFACE)
target_compile_options(shiprk_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-unknown-pragmas)
if(SHIPRK_WERROR)
  target_compile_options(shiprk_warnings INTERFACE -Werror)
endif()
if(SHIPRK_NATIVE)
  add_compile_options(-march=native)
endif()
if(SHIPRK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
set(SHIPRK_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE}} native=${SHIPRK_NATIVE} sanitize=${SHIPRK_SANITIZE}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(SHIPRK_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_${_bt}} native=${SHIPRK_NATIVE} sanitize=${SHIPRK_SANITIZE}")

add_subdirectory(common)
add_subdirectory(mesher)
add_subdirectory(solver)
add_subdirectory(post)
add_subdirectory(apps)

if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()
