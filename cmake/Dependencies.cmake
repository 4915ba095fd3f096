# Every dependency comes from Debian 12's packages (scripts/setup installs them).
# The traps of the Debian gmsh/VTK/HDF5 packages this file works around are noted where they are.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)

# The default build uses Debian's serial HDF5; SHIPRK_MPI=ON the Open MPI flavour
# (libhdf5-openmpi-dev: /usr/lib/x86_64-linux-gnu/hdf5/openmpi, found through its h5pcc wrapper).
if(SHIPRK_MPI)
  find_package(MPI REQUIRED COMPONENTS C CXX)
  set(HDF5_PREFER_PARALLEL TRUE)
  find_program(SHIPRK_H5PCC NAMES h5pcc.openmpi h5pcc)
  if(SHIPRK_H5PCC AND NOT HDF5_C_COMPILER_EXECUTABLE)
    set(HDF5_C_COMPILER_EXECUTABLE ${SHIPRK_H5PCC})
  endif()
else()
  set(HDF5_PREFER_PARALLEL FALSE)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
if(SHIPRK_MPI)
  if(NOT HDF5_IS_PARALLEL)
    message(FATAL_ERROR "SHIPRK_MPI=ON needs the parallel HDF5 (Debian: libhdf5-openmpi-dev); "
                        "found a serial one: ${HDF5_C_LIBRARIES}")
  endif()
  # The parallel hdf5.h includes mpi.h; FindHDF5's target does not say so.
  set_property(TARGET HDF5::HDF5 APPEND PROPERTY INTERFACE_LINK_LIBRARIES MPI::MPI_C)
endif()

find_package(VTK 9 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor IOXML IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingContextOpenGL2
  InteractionStyle ChartsCore ViewsContext2D FiltersCore FiltersGeometry
  RenderingAnnotation)  # RenderingAnnotation: vtkScalarBarActor for post's contour pictures

find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# gmsh ships neither a CMake config nor a pkg-config file.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
add_library(gmsh::gmsh UNKNOWN IMPORTED)
set_target_properties(gmsh::gmsh PROPERTIES IMPORTED_LOCATION "${GMSH_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")
