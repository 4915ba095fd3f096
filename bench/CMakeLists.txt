# Benchmarks are not tests: they measure and print (README "Benchmarks"). bench_*.cpp are
# Google Benchmark micro-benchmarks; the others are whole-run programs with their own main().
file(GLOB SHIPRK_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
foreach(src ${SHIPRK_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^bench_" AND NOT TARGET benchmark::benchmark)
    continue()
  endif()
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/solver/src)
  target_link_libraries(${name} PRIVATE shiprk_mesher shiprk_solver shiprk_warnings
                        OpenMP::OpenMP_CXX CGAL::CGAL)
  if(name MATCHES "^bench_")
    target_link_libraries(${name} PRIVATE benchmark::benchmark)
  endif()
endforeach()

# The benchmark command itself must keep working (README "Benchmarks"): a tiny run that prints
# the table and the target lines. It measures nothing; the numbers are in docs/performance.md.
if(TARGET shiprk_bench)
  add_test(NAME Bench.TablePrintsRowsAndTargetLines
           COMMAND shiprk_bench --sides 21,31 --threads 1,2 --steps 5 --no-vci
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Bench.TablePrintsRowsAndTargetLines PROPERTIES LABELS unit TIMEOUT 120
                       PASS_REGULAR_EXPRESSION "target plate-plastic-\\*, 2 sizes: cost per particle-step")
endif()
