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

# The prefix is the Python user base (PYTHONUSERBASE), a prefix the interpreter searches: the
# install puts the Python module where that interpreter looks for it (python/install_dir.py).
set(ENV{PYTHONUSERBASE} "${prefix}")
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

# The installed Python module, when the build has one: its interpreter imports it from the prefix
# (not the build tree, which is not on sys.path) and solves a bundled model. (Which models: this
# prefix lies in the build tree, where the package takes the source tree's; scripts/ci-package.sh
# checks that the packaged module reads /usr/share/geardyn.)
file(STRINGS "${BUILD_DIR}/CMakeCache.txt" python REGEX "^Python3_EXECUTABLE:[A-Z]*=")
string(REGEX REPLACE "^[^=]*=" "" python "${python}")
file(GLOB python_module "${BUILD_DIR}/python/geardyn/_core*.so")
if(python AND python_module)
  file(REAL_PATH "${prefix}" real_prefix)
  file(REAL_PATH "${BUILD_DIR}" real_build)
  unset(ENV{PYTHONPATH})
  run("import geardyn (${python}, PYTHONUSERBASE=${prefix})" "${python}" -c [=[
import os, sys
import geardyn
build = os.path.realpath(sys.argv[1])
print("build tree on sys.path:", os.path.join(build, "python") in [os.path.realpath(p) for p in sys.path if p])
print("module:", os.path.realpath(geardyn.__file__))
print("modes:", len(geardyn.Model.bundled().modes().frequency_hz))
]=] "${real_build}" WORKING_DIRECTORY "${WORK_DIR}")
  message(STATUS "installed Python module:\n${out}")
  expect_substring("${out}" "build tree on sys.path: False" "import geardyn (BUILD/python not on sys.path)")
  expect("${out}" "module: ${real_prefix}/lib[^\n]*/geardyn/__init__.py\n" "import geardyn (from the prefix)")
  expect_substring("${out}" "modes: 4\n" "geardyn.Model.bundled().modes()")
else()
  message(STATUS "skipped: the installed Python module (the build has none)")
endif()

# The installed CLI takes its data from its own prefix, also after the prefix is copied elsewhere.
file(COPY "${prefix}" DESTINATION "${WORK_DIR}/copied")
foreach(p IN ITEMS "${prefix}" "${WORK_DIR}/copied/prefix")
  file(REAL_PATH "${p}" p)  # data_dir() resolves symbolic links
  run("${p}/bin/geardyn modes" "${p}/bin/geardyn" modes)
  expect_substring("${out}" "model: paper2022 (${p}/share/geardyn/paper2022.toml)" "${p}/bin/geardyn modes")
  expect_substring("${out}" " 8315.70733 " "${p}/bin/geardyn modes")
endforeach()
message(STATUS "install test passed")
