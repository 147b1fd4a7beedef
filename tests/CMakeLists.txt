find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per library concept (tests mirror src/). Add new ones to this list.
set(GEARDYN_TESTS
  units_test
  model_test
  model_file_test
  loads_test
  modal_test
  paper_test
  cli_test
  sweep_test
  sweep_journal_test
  plot_test
  io_test
  exact_solver_test
  modal_solver_test
  frf_test
  bad_input_test
  fuzz_regression_test
  robustness_test
  golden_test
  exact_vs_cvode_test
  cvode_solver_test
  arkode_solver_test
  alloc_test
  solver_test
  element_law_test
  backlash_test
  mesh_law_test
  exact_events_test
  periodic_test
  frc_test
  data_dir_test
  damping_test
  damping_report_test
  fit_test
)

foreach(t IN LISTS GEARDYN_TESTS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE geardyn GTest::gtest_main geardyn_warnings)
  target_compile_definitions(${t} PRIVATE
    GEARDYN_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    GEARDYN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    GEARDYN_CLI="$<TARGET_FILE:geardyn_cli>")
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()

# cli_test runs the real executable: it must be built first.
add_dependencies(cli_test geardyn_cli)
add_dependencies(bad_input_test geardyn_cli)
add_dependencies(fit_test geardyn_cli)
add_dependencies(sweep_journal_test geardyn_cli)

# The installed package: install this build to a scratch prefix, build examples/ against it with
# find_package(geardyn), run it and the installed CLI (tests/install_test.cmake). In sanitizer
# builds the example is compiled and linked with the same -fsanitize (see the script for why).
set(_install_test_sanitizer_flags "")
if(GEARDYN_SANITIZE)
  set(_install_test_sanitizer_flags "-fsanitize=address,undefined")
elseif(GEARDYN_SANITIZE_THREAD)
  set(_install_test_sanitizer_flags "-fsanitize=thread")
endif()
add_test(NAME install.find_package_example
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=$<CONFIG> -DSANITIZER_FLAGS=${_install_test_sanitizer_flags}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.find_package_example PROPERTIES TIMEOUT 600 LABELS install)

# include/geardyn/geardyn.hpp includes every public header.
add_test(NAME install.umbrella_header_complete
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -P ${CMAKE_CURRENT_SOURCE_DIR}/umbrella_header_test.cmake)
