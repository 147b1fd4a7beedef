# Read by cpack for each generator (CPACK_PROJECT_CONFIG_FILE, cmake/packaging.cmake): a DEB
# without the Depends that dpkg-shlibdeps computes would install and then fail to run, so cpack
# stops instead.
if(CPACK_GENERATOR STREQUAL "DEB" AND CPACK_DEBIAN_PACKAGE_SHLIBDEPS)
  find_program(GEARDYN_DPKG_SHLIBDEPS dpkg-shlibdeps)
  find_program(GEARDYN_FILE file)
  if(NOT GEARDYN_DPKG_SHLIBDEPS OR NOT GEARDYN_FILE)
    message(FATAL_ERROR "cpack -G DEB computes the package's Depends with dpkg-shlibdeps and file: "
                        "install the Debian packages dpkg-dev and file")
  endif()
endif()
