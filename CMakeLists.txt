cmake_minimum_required(VERSION 3.21)
project(geardyn VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Time-domain dynamics of geared torsional drivetrains")

# As a subproject (add_subdirectory) geardyn leaves the build type and the tests to the parent.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(GEARDYN_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(GEARDYN_BUILD_BENCHMARKS "Build the Google Benchmark harnesses" OFF)
option(GEARDYN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GEARDYN_SANITIZE_THREAD "Build with ThreadSanitizer (not together with GEARDYN_SANITIZE)" OFF)
option(GEARDYN_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
set(GEARDYN_PYTHON AUTO CACHE STRING "The Python module (python/): AUTO (when pybind11, Python and numpy are found), ON or OFF")
set_property(CACHE GEARDYN_PYTHON PROPERTY STRINGS AUTO ON OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)  # geardyn fit: nonlinear least squares (Debian libceres-dev)
include(GNUInstallDirs)

# Warnings for our own targets only.
add_library(geardyn_warnings INTERFACE)
target_compile_options(geardyn_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GEARDYN_SANITIZE)
  target_compile_options(geardyn_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(geardyn_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(GEARDYN_SANITIZE_THREAD)
  if(GEARDYN_SANITIZE)
    message(FATAL_ERROR "GEARDYN_SANITIZE and GEARDYN_SANITIZE_THREAD cannot be combined")
  endif()
  target_compile_options(geardyn_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(geardyn_warnings INTERFACE -fsanitize=thread)
endif()

add_library(geardyn
  src/model/units.cpp
  src/model/settings.cpp
  src/model/element_law.cpp
  src/model/harmonics.cpp
  src/model/contact_state.cpp
  src/laws/mesh_law.cpp
  src/laws/mesh_law_factory.cpp
  src/model/damping.cpp
  src/analysis/damping_report.cpp
  src/model/model.cpp
  src/model/model_file.cpp
  src/support/suggest.cpp
  src/model/loads.cpp
  src/modal/modal.cpp
  src/solvers/sundials/cvode_solver.cpp
  src/solvers/sundials/arkode_solver.cpp
  src/solvers/sundials/modal_ivp.cpp
  src/modal/coordinates.cpp
  src/modal/element_loads.cpp
  src/solvers/solver.cpp
  src/model/solver_registry.cpp
  src/report/response.cpp
  src/solvers/exact/exact_solver.cpp
  src/solvers/exact/exact_system.cpp
  src/solvers/exact/exact_expm.cpp
  src/solvers/exact/exact_peaks.cpp
  src/solvers/exact/exact_propagate.cpp
  src/solvers/exact/exact_events.cpp
  src/solvers/modal_solver.cpp
  src/analysis/frf.cpp
  src/report/golden.cpp
  src/analysis/sweep.cpp
  src/analysis/sweep_journal.cpp
  src/analysis/periodic.cpp
  src/analysis/shooting.cpp
  src/analysis/frc.cpp
  src/analysis/frc_family.cpp
  src/analysis/continuation.cpp
  src/analysis/fit.cpp
  src/analysis/fit_measurement.cpp
  src/analysis/fit_model.cpp
  src/analysis/fit_least_squares.cpp
  src/analysis/fit_compare.cpp
  src/report/plot.cpp
  src/support/data_dir.cpp
  src/support/io.cpp
  src/report/report_json.cpp
  src/report/report_json_studies.cpp
  src/report/report_json_linear.cpp
  src/analysis/compare.cpp
)
add_library(geardyn::geardyn ALIAS geardyn)
# With -DCMAKE_UNITY_BUILD=ON (the sanitizer builds of .ci/run): these files define helpers of the
# same name in their anonymous namespaces, so each is compiled on its own.
set_source_files_properties(src/solvers/sundials/arkode_solver.cpp src/model/model.cpp src/report/plot.cpp src/model/settings.cpp
  src/analysis/fit_measurement.cpp src/model/loads.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Position-independent so that a shared module (e.g. Python bindings) can link the static library.
set_target_properties(geardyn PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME geardyn)
target_compile_features(geardyn PUBLIC cxx_std_17)
# Laws register themselves in the law registry (element_law.hpp) from their own object, which
# nothing else references: every consumer of the static library links it all the same.
target_link_options(geardyn INTERFACE "LINKER:--undefined=geardyn_gear_mesh_law_registered")
# data_dir() (include/geardyn/data_dir.hpp): the source tree's data for build-tree binaries, the
# installed share/geardyn found relative to bin/ or lib/ (relocatable), the configured install path.
set(GEARDYN_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/geardyn)
file(RELATIVE_PATH _geardyn_bin_to_data ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/geardyn)
file(RELATIVE_PATH _geardyn_lib_to_data ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/geardyn)
set_source_files_properties(src/support/data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "GEARDYN_SOURCE_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\";GEARDYN_BUILD_TREE_DIR=\"${CMAKE_BINARY_DIR}\";GEARDYN_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/geardyn\";GEARDYN_BINDIR_TO_DATA=\"${_geardyn_bin_to_data}\";GEARDYN_LIBDIR_TO_DATA=\"${_geardyn_lib_to_data}\"")
target_include_directories(geardyn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The library's private headers, named by their layer: #include "solvers/exact/exact_system.hpp".
target_include_directories(geardyn PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(geardyn PUBLIC GEARDYN_VERSION="${PROJECT_VERSION}")
target_link_libraries(geardyn
  PUBLIC Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus
          SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          Ceres::ceres
          ${CMAKE_DL_LIBS}
          $<BUILD_INTERFACE:geardyn_warnings>)

add_executable(geardyn_cli
  cli/main.cpp
  cli/common.cpp
  cli/progress.cpp
  cli/cmd_modes.cpp
  cli/cmd_simulate.cpp
  cli/cmd_compare.cpp
  cli/cmd_frf.cpp
  cli/cmd_sweep.cpp
  cli/cmd_periodic.cpp
  cli/cmd_frc.cpp
  cli/cmd_damping.cpp
  cli/cmd_fit.cpp
  cli/cmd_plot.cpp
)
set_target_properties(geardyn_cli PROPERTIES OUTPUT_NAME geardyn)
target_link_libraries(geardyn_cli PRIVATE geardyn Boost::program_options
  nlohmann_json::nlohmann_json geardyn_warnings)

# Man pages (help2man) and bash completion generated from the built CLI's help texts.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/manpages_completion.cmake)

# The manual (docs/): `cmake --build build --target docs` writes build/docs/html with Sphinx,
# warnings as errors, its command reference generated from this CLI (scripts/build-docs.sh).
# Never part of the default build: only this target needs python3-sphinx and python3-myst-parser.
find_program(GEARDYN_BASH_FOR_DOCS bash)
if(GEARDYN_BASH_FOR_DOCS)
  add_custom_target(docs
    COMMAND ${GEARDYN_BASH_FOR_DOCS} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/build-docs.sh ${PROJECT_BINARY_DIR} $<TARGET_FILE:geardyn_cli>
    DEPENDS geardyn_cli
    COMMENT "Building the manual into ${PROJECT_BINARY_DIR}/docs/html"
    VERBATIM USES_TERMINAL)
endif()

# Golden regression data (data/golden/README.md): `cmake --build BUILD --target golden` rewrites
# data/golden/*.csv from the bundled models with the long-double exact solver.
add_executable(geardyn_make_golden tools/make_golden.cpp)
target_link_libraries(geardyn_make_golden PRIVATE geardyn geardyn_warnings)
set(GEARDYN_GOLDEN_MODELS paper2022 paper2022_as_computed paper2022_road_load)
set(_golden_inputs)
foreach(g IN LISTS GEARDYN_GOLDEN_MODELS)
  list(APPEND _golden_inputs ${CMAKE_CURRENT_SOURCE_DIR}/data/${g}.toml)
endforeach()
add_custom_target(golden
  COMMAND geardyn_make_golden ${CMAKE_CURRENT_SOURCE_DIR}/data/golden ${_golden_inputs}
  COMMENT "Regenerating data/golden/*.csv (exact solver, long double)"
  VERBATIM)

if(GEARDYN_BUILD_TESTS)
  enable_testing()
  include(CTest)
  add_subdirectory(tests)
endif()
# The Python module geardyn (python/, after enable_testing for its tests; README "From Python").
if(NOT GEARDYN_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()

if(GEARDYN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(GEARDYN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Install: headers, the library with its exported targets (geardyn::geardyn) and package config,
# the CLI and the bundled data. Consumers: find_package(geardyn) (README "Using geardyn as a library").
include(CMakePackageConfigHelpers)
set(GEARDYN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/geardyn)
install(TARGETS geardyn EXPORT geardynTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS geardyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/geardyn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${GEARDYN_INSTALL_DATADIR})
install(EXPORT geardynTargets NAMESPACE geardyn:: FILE geardynTargets.cmake
  DESTINATION ${GEARDYN_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/geardynConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/geardynConfig.cmake
  INSTALL_DESTINATION ${GEARDYN_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geardynConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geardynConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/geardynConfigVersion.cmake
  DESTINATION ${GEARDYN_INSTALL_CMAKEDIR})

# Debian package: cpack -G DEB (README "Debian package, man pages and shell completion").
if(PROJECT_IS_TOP_LEVEL)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/packaging.cmake)
endif()
