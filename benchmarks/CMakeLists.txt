# geardyn benchmarks (opt-in: -DGEARDYN_BUILD_BENCHMARKS=ON). Not part of the test suite.
# benchmarks/run.sh builds them in Release, runs everything and writes benchmarks/results/.
find_package(benchmark REQUIRED)
find_package(Boost REQUIRED)  # header-only Odeint and uBLAS

add_library(geardyn_bench_problem STATIC
  problem.cpp
  integrators.cpp
  methods.cpp
  backlash_problem.cpp
  shooting_problem.cpp
)
target_include_directories(geardyn_bench_problem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(geardyn_bench_problem PRIVATE
  GEARDYN_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(geardyn_bench_problem
  PUBLIC geardyn::geardyn
  PRIVATE Boost::boost geardyn_warnings)

add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE geardyn_bench_problem benchmark::benchmark geardyn_warnings)

add_executable(bench_sweep bench_sweep.cpp)
target_link_libraries(bench_sweep PRIVATE geardyn_bench_problem benchmark::benchmark geardyn_warnings)

add_executable(work_precision work_precision.cpp)
target_link_libraries(work_precision PRIVATE geardyn_bench_problem geardyn_warnings)

add_executable(backlash_precision backlash_precision.cpp)
target_link_libraries(backlash_precision PRIVATE geardyn_bench_problem geardyn_warnings)

add_executable(bench_periodic bench_periodic.cpp)
target_link_libraries(bench_periodic PRIVATE geardyn_bench_problem benchmark::benchmark geardyn_warnings)
target_compile_definitions(bench_periodic PRIVATE GEARDYN_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(bench_damping bench_damping.cpp)
target_link_libraries(bench_damping PRIVATE geardyn::geardyn benchmark::benchmark geardyn_warnings)
target_compile_definitions(bench_damping PRIVATE GEARDYN_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
