# The Python module `geardyn` (README "From Python"): a pybind11 extension geardyn._core and the
# package around it (python/geardyn/), staged in BUILD/python so that `PYTHONPATH=BUILD/python`
# imports the build tree's module, installed into the interpreter's site-packages folder.

# The interpreter whose numpy we build against: -DPython3_EXECUTABLE=... if given, else the first
# python3 on PATH that imports numpy, else the distribution's own (a pyenv or venv python3 on PATH
# often has no numpy, while Debian's python3-numpy belongs to /usr/bin/python3).
if(NOT Python3_EXECUTABLE)
  find_program(_geardyn_path_python3 python3)
  foreach(c IN ITEMS ${_geardyn_path_python3} /usr/bin/python3)
    execute_process(COMMAND ${c} -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(Python3_EXECUTABLE ${c} CACHE FILEPATH "Python interpreter for the geardyn module")
      break()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)

if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(GEARDYN_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "GEARDYN_PYTHON=ON needs pybind11-dev, python3-dev and python3-numpy")
  endif()
  message(STATUS "geardyn: no Python module (needs pybind11-dev, python3-dev, python3-numpy)")
  set(GEARDYN_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "geardyn: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")
set(GEARDYN_PYTHON_BUILT ON PARENT_SCOPE)
math(EXPR _next_minor "${Python3_VERSION_MINOR} + 1")
set(GEARDYN_PYTHON_ABI_DEPENDS   # the Debian package's Depends (cmake/packaging.cmake)
    "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}~), python3 (<< ${Python3_VERSION_MAJOR}.${_next_minor}), python3-numpy"
    PARENT_SCOPE)

# NO_EXTRAS: no link-time optimisation of the bindings (it doubles their build and the solvers are
# in the library, compiled as usual); hidden symbols as pybind11 recommends.
pybind11_add_module(geardyn_python NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  src/py_model.cpp
  src/py_simulate.cpp
  src/py_sweep.cpp
  src/py_studies.cpp
  src/py_linear.cpp
)
target_include_directories(geardyn_python PRIVATE src)
target_link_libraries(geardyn_python PRIVATE geardyn geardyn_warnings)
set(_stage ${CMAKE_BINARY_DIR}/python/geardyn)
set_target_properties(geardyn_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_stage}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python part and the type stubs, copied next to the extension whenever they change.
set(_py_files __init__.py __init__.pyi py.typed)
set(_staged)
foreach(f IN LISTS _py_files)
  add_custom_command(OUTPUT ${_stage}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/geardyn/${f} ${_stage}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/geardyn/${f} VERBATIM)
  list(APPEND _staged ${_stage}/${f})
endforeach()
add_custom_target(geardyn_python_files ALL DEPENDS ${_staged})
add_dependencies(geardyn_python geardyn_python_files)

# Install: into the folder that interpreter searches for packages of the install prefix, decided
# at install time (`cmake --install --prefix P` gives P only then) by python/install_dir.py: for
# /usr Debian's /usr/lib/python3/dist-packages (the Debian package), for /usr/local its
# lib/python3.X/dist-packages, for the user base (~/.local, $PYTHONUSERBASE) the user's
# site-packages; a prefix it does not search gets lib/python3.X/site-packages and a note. CPack
# installs into <build>/_CPack_Packages/<system>/<generator>/<package>/<packaging prefix>: the
# folder is decided for the packaging prefix. -DGEARDYN_PYTHON_INSTALL_DIR=... (relative to the
# prefix) fixes the folder at configure time instead.
set(GEARDYN_PYTHON_INSTALL_DIR "" CACHE STRING
    "Where geardyn's Python package is installed, relative to the prefix (empty: decided at install time)")
get_property(_help CACHE GEARDYN_PYTHON_INSTALL_DIR PROPERTY HELPSTRING)
if(_help STREQUAL "Where geardyn's Python package is installed, relative to the prefix")
  # A build tree configured before the folder was decided at install time holds the interpreter's
  # folder for /usr under the old help string: decide at install time from now on.
  set_property(CACHE GEARDYN_PYTHON_INSTALL_DIR PROPERTY VALUE "")
  set_property(CACHE GEARDYN_PYTHON_INSTALL_DIR PROPERTY HELPSTRING
               "Where geardyn's Python package is installed, relative to the prefix (empty: decided at install time)")
  set(GEARDYN_PYTHON_INSTALL_DIR "")
endif()
# Installed, the package finds the bundled models relative to itself (the library's data_dir()
# looks beside the CLI and the library, not beside site-packages): a path fixed at compile time,
# for a folder three levels below the prefix (lib/python3.X/site-packages, lib/python3/dist-packages),
# which the install checks.
set(_python_dir_for_data ${GEARDYN_PYTHON_INSTALL_DIR})
if(NOT _python_dir_for_data)
  set(_python_dir_for_data lib/python/site-packages)
endif()
file(RELATIVE_PATH _package_to_data ${CMAKE_INSTALL_PREFIX}/${_python_dir_for_data}/geardyn
     ${CMAKE_INSTALL_FULL_DATADIR}/geardyn)
target_compile_definitions(geardyn_python PRIVATE GEARDYN_PACKAGE_TO_DATA="${_package_to_data}"
                           GEARDYN_PY_BUILD_TREE="${CMAKE_BINARY_DIR}")
if(GEARDYN_PYTHON_INSTALL_DIR)
  install(TARGETS geardyn_python LIBRARY DESTINATION ${GEARDYN_PYTHON_INSTALL_DIR}/geardyn)
  foreach(f IN LISTS _py_files)
    install(FILES geardyn/${f} DESTINATION ${GEARDYN_PYTHON_INSTALL_DIR}/geardyn)
  endforeach()
else()
  list(TRANSFORM _py_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/geardyn/ OUTPUT_VARIABLE _py_sources)
  install(CODE "set(_geardyn_python [==[${Python3_EXECUTABLE}]==])
set(_geardyn_install_dir_py [==[${CMAKE_CURRENT_SOURCE_DIR}/install_dir.py]==])
set(_geardyn_module [==[$<TARGET_FILE:geardyn_python>]==])
set(_geardyn_files [==[${_py_sources}]==])
set(_geardyn_package_to_data [==[${_package_to_data}]==])
set(_geardyn_datadir [==[${GEARDYN_INSTALL_DATADIR}]==])")
  install(CODE [==[
set(_prefix "${CMAKE_INSTALL_PREFIX}")
if(_prefix MATCHES "/_CPack_Packages/[^/]+/[^/]+/[^/]+(/.*)$")
  set(_prefix "${CMAKE_MATCH_1}")
endif()
execute_process(COMMAND "${_geardyn_python}" "${_geardyn_install_dir_py}" "${_prefix}"
                OUTPUT_VARIABLE _dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0 OR _dir STREQUAL "")
  message(FATAL_ERROR "geardyn: ${_geardyn_python} ${_geardyn_install_dir_py} ${_prefix} failed (${_rc})")
endif()
get_filename_component(_data "${_prefix}/${_dir}/geardyn/${_geardyn_package_to_data}" ABSOLUTE)
get_filename_component(_data_expected "${_prefix}/${_geardyn_datadir}" ABSOLUTE)
if(NOT _data STREQUAL _data_expected)
  message(WARNING "geardyn: the Python package in ${_prefix}/${_dir} will not find the models in "
                  "${_data_expected} (it looks in ${_data}); set GEARDYN_DATA_DIR")
endif()
file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/${_dir}/geardyn" TYPE MODULE FILES "${_geardyn_module}"
     PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/${_dir}/geardyn" TYPE FILE FILES ${_geardyn_files})
]==])
endif()

if(GEARDYN_BUILD_TESTS)
  # The pytest suite (python/tests). It asserts results only, never a speed-up (that is
  # benchmarks/python_overhead.py's), so it runs beside the other tests.
  set(_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GEARDYN_CLI=$<TARGET_FILE:geardyn_cli>;GEARDYN_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  add_test(NAME python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900)
  # The README's example: the paper's damping ranges swept from Python, one matplotlib figure.
  add_test(NAME python.example_damping_study
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/damping_study.py
            --out ${CMAKE_CURRENT_BINARY_DIR}/damping_study.png)
  set_tests_properties(python.example_damping_study PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg;GEARDYN_DATA_DIR=${PROJECT_SOURCE_DIR}/data"
    PASS_REGULAR_EXPRESSION "figure written to" TIMEOUT 300)
endif()
