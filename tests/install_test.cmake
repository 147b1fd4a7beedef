# Install test (cmake -P, run by ctest as install.find_package_example): installs the build tree to
# a temporary prefix, builds examples/ against it with find_package(geardyn), runs the example and
# the installed CLI, and checks their output. Also checks that the installed CLI finds its data in
# its own prefix, including after the prefix has been copied elsewhere (data_dir() rule 2).
#
# Variables: BUILD_DIR (the geardyn build tree, already built), SOURCE_DIR, WORK_DIR (scratch,
# wiped), GENERATOR, CXX_COMPILER, BUILD_TYPE, SANITIZER_FLAGS (the build's -fsanitize=..., if any:
# the example is compiled and linked with them too. The instrumented static library needs the
# sanitizer runtimes, and Eigen's allocator differs under __SANITIZE_ADDRESS__: mixing an ASan
# library with an uninstrumented consumer frees Eigen memory with the wrong function).
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_test.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

function(expect_substring text sub what)
  string(FIND "${text}" "${sub}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what}: output does not contain '${sub}':\n${text}")
  endif()
endfunction()

function(expect text regex what)
  if(NOT text MATCHES "${regex}")
    message(FATAL_ERROR "${what}: output does not match '${regex}':\n${text}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
unset(ENV{GEARDYN_DATA_DIR})

run("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}" --config "${BUILD_TYPE}")
foreach(f include/geardyn/geardyn.hpp include/geardyn/data_dir.hpp share/geardyn/paper2022.toml bin/geardyn)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
file(GLOB_RECURSE config "${prefix}/*/geardynConfig.cmake")
if(NOT config)
  message(FATAL_ERROR "geardynConfig.cmake not installed under ${prefix}")
endif()

# The example, built against the installed package only.
run("configure examples/" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples" -B "${WORK_DIR}/examples" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
    "-DCMAKE_CXX_FLAGS=${SANITIZER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZER_FLAGS}")
run("build examples/" "${CMAKE_COMMAND}" --build "${WORK_DIR}/examples" --config "${BUILD_TYPE}")
find_program(example modes_and_solvers PATHS "${WORK_DIR}/examples" PATH_SUFFIXES "${BUILD_TYPE}" NO_DEFAULT_PATH REQUIRED)
run("modes_and_solvers" "${example}")
message(STATUS "modes_and_solvers:\n${out}")
expect("${out}" "mode 1: 0\\.00 Hz \\(rigid\\)\nmode 2: 123\\.03 Hz\nmode 3: 204\\.74 Hz\nmode 4: 8315\\.71 Hz\n" "modes_and_solvers")
# Mesh force peaks at ~5.6 kN; CVODE at the default tolerances is within ~4e-8 of it (2e-4 N).
# The difference is printed as d.dde-XX: an exponent of -03 or below means < 1e-2 N.
expect("${out}" "max mesh-force difference [0-9]\\.[0-9]+e-(0[3-9]|[1-9][0-9]) N" "modes_and_solvers (difference < 1e-2 N)")

# The installed CLI takes its data from its own prefix, also after the prefix is copied elsewhere.
file(COPY "${prefix}" DESTINATION "${WORK_DIR}/copied")
foreach(p IN ITEMS "${prefix}" "${WORK_DIR}/copied/prefix")
  file(REAL_PATH "${p}" p)  # data_dir() resolves symbolic links
  run("${p}/bin/geardyn modes" "${p}/bin/geardyn" modes)
  expect_substring("${out}" "model: paper2022 (${p}/share/geardyn/paper2022.toml)" "${p}/bin/geardyn modes")
  expect_substring("${out}" " 8315.70733 " "${p}/bin/geardyn modes")
endforeach()
message(STATUS "install test passed")
