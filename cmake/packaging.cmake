# Packages (CPack), included at the end of CMakeLists.txt when geardyn is the top-level project.
# All packaging settings live here. `cpack -G DEB` in the build folder writes geardyn_VERSION_ARCH.deb:
# one package with everything install() puts under the prefix (/usr) — the CLI, the static library,
# the headers, the CMake package, share/geardyn, the man pages and the bash completion — so a part
# added later (e.g. a Python module) is packaged once it has its install() rules.
# README "Debian package, man pages and shell completion"; scripts/ci-package.sh checks the package.
set(GEARDYN_PACKAGE_MAINTAINER "geardyn maintainers <maintainers@geardyn.invalid>"
    CACHE STRING "Maintainer field of the packages, \"NAME <EMAIL>\"")
set(GEARDYN_PACKAGE_HOMEPAGE "" CACHE STRING "Homepage field of the packages (none if empty)")

set(CPACK_PACKAGE_NAME geardyn)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "geardyn")
set(CPACK_PACKAGE_CONTACT "${GEARDYN_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
"geardyn reads a torsional network (rotors, shafts, gear meshes with backlash and time-varying
stiffness, ground springs, torque loads) from a TOML file with units, computes its modes and
modal damping, and integrates the full damped system with SUNDIALS CVODE and ARKODE, cross-checked
against an exact matrix-exponential solution and modal superposition. It computes frequency
responses, periodic orbits with Floquet stability, frequency-response curves by continuation,
parameter sweeps and damping fits, and draws figures with gnuplot.

This package has the geardyn command with man pages and bash completion, the bundled models
(/usr/share/geardyn), the Python module geardyn (import geardyn) and the C++ library: static library, headers and the CMake package
geardyn::geardyn (find_package(geardyn)).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The CLI finds share/geardyn relative to itself wherever it is installed, but a program linking
# the static library elsewhere falls back to the configured CMAKE_INSTALL_PREFIX/share/geardyn
# (src/support/data_dir.cpp): a package to hand out is best built with -DCMAKE_INSTALL_PREFIX=/usr.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL CPACK_PACKAGING_INSTALL_PREFIX)
  message(STATUS "geardyn: the Debian package installs to /usr, this build is configured for ${CMAKE_INSTALL_PREFIX}: "
                 "programs linking the packaged library would look for the data there (-DCMAKE_INSTALL_PREFIX=/usr for packages)")
endif()
set(CPACK_PACKAGE_FILE_NAME "${CPACK_PACKAGE_NAME}-${CPACK_PACKAGE_VERSION}")
set(CPACK_GENERATOR DEB)
# Strips the CLI (install(TARGETS) strips executables and shared libraries, never archives).
set(CPACK_STRIP_FILES ON)

# Debian.
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # geardyn_0.1.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${GEARDYN_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
if(GEARDYN_PACKAGE_HOMEPAGE)
  set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${GEARDYN_PACKAGE_HOMEPAGE}")
endif()
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# Depends: the shared libraries of the CLI (SUNDIALS, Boost.Program_options, toml++, Ceres' glog
# and SuiteSparse, libstdc++, ...) as dpkg-shlibdeps finds them (Debian package dpkg-dev; the
# library itself is static). cmake/packaging_checks.cmake stops cpack when it is missing.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(GEARDYN_PYTHON_BUILT)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${GEARDYN_PYTHON_ABI_DEPENDS}")  # the Python module: its ABI, numpy
endif()
# Recommends: what find_package(geardyn) needs to build against the library (the headers use
# Eigen; the static library's config finds SUNDIALS, toml++ and Ceres, cmake/geardynConfig.cmake.in)
# and gnuplot for `geardyn plot`. The CLI runs without them: apt install --no-install-recommends.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libeigen3-dev (>= 3.4), libsundials-dev, libtomlplusplus-dev, libceres-dev, gnuplot-nox | gnuplot")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, bash-completion")

# Checks at cpack time (the tools the DEB generator needs).
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_SOURCE_DIR}/cmake/packaging_checks.cmake)

include(CPack)
