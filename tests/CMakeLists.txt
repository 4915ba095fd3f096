# One GoogleTest executable per stage; ctest labels: unit (default), validation, slow.
# Tests find scenes, hull files and reference curves in the checkout through SHIPRK_SOURCE_DIR:
# the project reads nothing outside its own tree.
include(GoogleTest)

function(shiprk_test_suite name dir label timeout)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} shiprk_warnings GTest::gtest GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/solver/src
                             ${PROJECT_SOURCE_DIR}/mesher/src ${PROJECT_SOURCE_DIR}/post/src
                             ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE SHIPRK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             SHIPRK_BINARY="$<TARGET_FILE:shiprk>")
  # One OpenMP thread per test: ctest already runs tests side by side, and a test's spinning
  # barriers on more threads than free cores turn a small model's 30 000 steps from a second
  # into minutes (seen in CI). Tests of thread counts set them themselves.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                       ENVIRONMENT "OMP_NUM_THREADS=1" DISCOVERY_TIMEOUT 60)
endfunction()

shiprk_test_suite(test_common common unit 120 shiprk_common yaml-cpp HDF5::HDF5)
# Estimate.MemoryMatchesThePeakOfARunCheck measures the built `shiprk`.
if(TARGET test_common)
  add_dependencies(test_common shiprk)
endif()
shiprk_test_suite(test_mesher mesher unit 300 shiprk_mesher gmsh::gmsh ${VTK_LIBRARIES})
shiprk_test_suite(test_solver solver unit 300 shiprk_solver CGAL::CGAL OpenMP::OpenMP_CXX)
# The MPI pieces (solver/src/parallel) under mpirun at 1-4 ranks: ctest label mpi, built only
# with SHIPRK_MPI=ON (docs/parallel.md). --oversubscribe: more ranks than cores (CI has 2).
if(SHIPRK_MPI)
  add_executable(test_mpi parallel/test_mpi.cpp parallel/mpi_main.cpp)
  target_link_libraries(test_mpi PRIVATE shiprk_solver MPI::MPI_CXX OpenMP::OpenMP_CXX
                        shiprk_warnings GTest::gtest)
  target_include_directories(test_mpi PRIVATE ${PROJECT_SOURCE_DIR}/solver/src
                             ${PROJECT_SOURCE_DIR}/tests)
  foreach(np 1 2 3 4)
    add_test(NAME Mpi.Pieces.np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                     --allow-run-as-root ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_mpi>
                     ${MPIEXEC_POSTFLAGS})
    set_tests_properties(Mpi.Pieces.np${np} PROPERTIES LABELS mpi TIMEOUT 300
                         ENVIRONMENT "OMP_NUM_THREADS=1")
  endforeach()
  # 2 ranks x 2 OpenMP threads each; passive waiting: spinning threads of two ranks on two
  # cores take minutes instead of seconds.
  add_test(NAME Mpi.Pieces.np2.threads2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   --allow-run-as-root --bind-to none ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_mpi>
                   ${MPIEXEC_POSTFLAGS})
  set_tests_properties(Mpi.Pieces.np2.threads2 PROPERTIES LABELS mpi TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=2;OMP_WAIT_POLICY=PASSIVE")
  # The command: mpirun -np 2, 3, 4 shiprk run of the CLI plate against the serial run (h5py).
  find_program(SHIPRK_MPI_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(SHIPRK_MPI_PYTHON3 AND TARGET shiprk)
    add_test(NAME Mpi.Run.CliPlateResultsAreTheSerialBits
             COMMAND ${SHIPRK_MPI_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpirun_cli.py
                     $<TARGET_FILE:shiprk> ${MPIEXEC_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/scenes/cli_small_plate.yaml 2 3 4)
    set_tests_properties(Mpi.Run.CliPlateResultsAreTheSerialBits PROPERTIES LABELS mpi
                         TIMEOUT 300)
    # Stopped by SIGTERM to mpirun at 2 ranks (checkpoint), continued at 3 and at 1 (--restart);
    # the plate run 330 times longer (87 000 steps, about 13 s at 2 ranks on a loaded 2-core
    # machine): the signal follows the first progress line (2 s of wall time); at 30 times
    # longer the run ended before it on a less loaded machine.
    add_test(NAME Mpi.Run.CliStoppedAt2RanksContinuesAt3And1
             COMMAND ${SHIPRK_MPI_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpirun_cli.py
                     $<TARGET_FILE:shiprk> ${MPIEXEC_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/scenes/cli_small_plate.yaml --end-time 0.1 2:3
                     2:1)
    set_tests_properties(Mpi.Run.CliStoppedAt2RanksContinuesAt3And1 PROPERTIES LABELS mpi
                         TIMEOUT 300)
  endif()
endif()
shiprk_test_suite(test_post post unit 300 shiprk_post ${VTK_LIBRARIES} HDF5::HDF5)
shiprk_test_suite(test_validation validation validation 1800 shiprk_mesher shiprk_solver
                  shiprk_post OpenMP::OpenMP_CXX)
# The seed's examples at their finest resolution (tens of minutes): label slow.
shiprk_test_suite(test_validation_slow validation_slow slow 7200 shiprk_mesher shiprk_solver
                  shiprk_post OpenMP::OpenMP_CXX ${VTK_LIBRARIES})
# End-to-end tests of the `shiprk` command (they run the built binary).
shiprk_test_suite(test_cli cli unit 600 shiprk_common nlohmann_json::nlohmann_json)
if(TARGET test_cli)
  add_dependencies(test_cli shiprk)
endif()
# meshio (Debian's python3-meshio, with python3-h5py; scripts/setup) reads the .vtu series and
# the XDMF index that `shiprk post` writes. Debian's own python3, where those packages live.
find_program(SHIPRK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SHIPRK_PYTHON3 AND TARGET shiprk)
  add_test(NAME Meshio.ReadsTheSeriesAndTheXdmf
           COMMAND ${SHIPRK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/post/meshio_reads.py
                   $<TARGET_FILE:shiprk> ${CMAKE_CURRENT_SOURCE_DIR}/scenes/cli_small_plate.yaml)
  set_tests_properties(Meshio.ReadsTheSeriesAndTheXdmf PROPERTIES LABELS unit TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
# The Python module (apps/python) against the `shiprk` command: tests/python/test_shiprk.py,
# with PYTHONPATH at the module so that the tests do not depend on the .pth scripts/build writes.
if(TARGET shiprk_python AND TARGET shiprk)
  foreach(t import scene_error_names_file_and_line mesh_run_read_results_match_the_command
          progress_exception_stops_the_run standoff_sweep_coarse)
    add_test(NAME Python.${t}
             COMMAND ${SHIPRK_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_shiprk.py
                     $<TARGET_FILE:shiprk> ${PROJECT_SOURCE_DIR} test_${t})
    set_tests_properties(Python.${t} PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT
                         "OMP_NUM_THREADS=1;PYTHONPATH=$<TARGET_FILE_DIR:shiprk_python>")
  endforeach()
endif()
# The project stands on its own: no source, scene, CMake file, script or test names a folder
# beside the checkout (tests/self_contained.cmake says what it scans).
add_test(NAME SelfContained.NothingNamesAFolderBesideTheCheckout
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/self_contained.cmake)
set_tests_properties(SelfContained.NothingNamesAFolderBesideTheCheckout PROPERTIES LABELS unit)
# libFuzzer targets (clang only), built and run by scripts/fuzz; ctest label `fuzz` (and `slow`).
if(SHIPRK_FUZZ)
  add_subdirectory(fuzz)
endif()

# Known gaps: tests that assert an issue's target and do not meet it yet. They still run in the
# default test command, marked WILL_FAIL, so the suite is green while the gap is open and turns
# red the day one starts passing (then delete its line here). Each gap is described, with the
# numbers, in docs/validation.md or docs/solver.md. Included after the discovered tests exist.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_SOURCE_DIR}/known-gaps.cmake)
