# Man pages and bash completion, generated at build time from the built CLI (included by
# CMakeLists.txt after geardyn_cli). The source of truth is the CLI itself: `geardyn --list-commands`
# (the command table in cli/main.cpp), `geardyn COMMAND --help` and `geardyn COMMAND --list-options`
# (cli/common.cpp). Installed to share/man/man1 and share/bash-completion/completions.
#
#   GEARDYN_BUILD_MANPAGES    AUTO (default): when help2man is found; ON: help2man is required; OFF
#   GEARDYN_BUILD_COMPLETION  ON (default): the bash completion (needs bash only)
set(GEARDYN_BUILD_MANPAGES AUTO CACHE STRING "Man pages from the help texts with help2man: AUTO (if help2man is found), ON or OFF")
set_property(CACHE GEARDYN_BUILD_MANPAGES PROPERTY STRINGS AUTO ON OFF)
option(GEARDYN_BUILD_COMPLETION "Generate and install the bash completion of geardyn" ON)

find_program(GEARDYN_BASH bash)
find_program(GEARDYN_HELP2MAN help2man)
find_program(GEARDYN_GZIP gzip)

# Both run the freshly built geardyn, which a cross build cannot.
set(_geardyn_docs_blocker "")
if(CMAKE_CROSSCOMPILING)
  set(_geardyn_docs_blocker "cross-compiling (the build runs the built geardyn)")
elseif(NOT GEARDYN_BASH)
  set(_geardyn_docs_blocker "bash not found")
endif()

string(TOUPPER "${GEARDYN_BUILD_MANPAGES}" _geardyn_man)
if(NOT _geardyn_man MATCHES "^(AUTO|ON|OFF|TRUE|FALSE|YES|NO|1|0)$")
  message(FATAL_ERROR "GEARDYN_BUILD_MANPAGES=${GEARDYN_BUILD_MANPAGES}: expected AUTO, ON or OFF")
endif()
set(GEARDYN_MANPAGES OFF)
if(NOT _geardyn_man MATCHES "^(OFF|FALSE|NO|0)$")
  set(_geardyn_missing "${_geardyn_docs_blocker}")
  if(NOT _geardyn_missing AND NOT GEARDYN_HELP2MAN)
    set(_geardyn_missing "help2man not found (Debian package help2man)")
  elseif(NOT _geardyn_missing AND NOT GEARDYN_GZIP)
    set(_geardyn_missing "gzip not found")
  endif()
  if(NOT _geardyn_missing)
    set(GEARDYN_MANPAGES ON)
  elseif(_geardyn_man STREQUAL "AUTO")
    message(STATUS "geardyn: no man pages: ${_geardyn_missing}; install it and reconfigure to build, install and package them")
  else()
    message(FATAL_ERROR "GEARDYN_BUILD_MANPAGES=${GEARDYN_BUILD_MANPAGES} but ${_geardyn_missing}")
  endif()
endif()

if(GEARDYN_MANPAGES)
  # Every page is rewritten together; geardyn.1.gz stands for them all.
  set(GEARDYN_MAN_DIR ${CMAKE_BINARY_DIR}/man)
  add_custom_command(OUTPUT ${GEARDYN_MAN_DIR}/man1/geardyn.1.gz
    COMMAND ${GEARDYN_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/gen_manpages.sh $<TARGET_FILE:geardyn_cli>
            ${GEARDYN_HELP2MAN} ${GEARDYN_MAN_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/geardyn.h2m
    DEPENDS geardyn_cli ${CMAKE_CURRENT_SOURCE_DIR}/cmake/gen_manpages.sh ${CMAKE_CURRENT_SOURCE_DIR}/cmake/geardyn.h2m
    COMMENT "Man pages from the help texts (help2man): man/*.1"
    VERBATIM)
  add_custom_target(geardyn_manpages ALL DEPENDS ${GEARDYN_MAN_DIR}/man1/geardyn.1.gz)
  install(DIRECTORY ${GEARDYN_MAN_DIR}/man1/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  message(STATUS "geardyn: man pages with ${GEARDYN_HELP2MAN}")
endif()

set(GEARDYN_COMPLETION OFF)
if(GEARDYN_BUILD_COMPLETION)
  if(_geardyn_docs_blocker)
    message(STATUS "geardyn: no bash completion: ${_geardyn_docs_blocker}")
  else()
    set(GEARDYN_COMPLETION ON)
    set(GEARDYN_COMPLETION_FILE ${CMAKE_BINARY_DIR}/completion/geardyn)
    add_custom_command(OUTPUT ${GEARDYN_COMPLETION_FILE}
      COMMAND ${GEARDYN_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/gen_completion.sh $<TARGET_FILE:geardyn_cli>
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/geardyn-completion.bash.in ${GEARDYN_COMPLETION_FILE}
      DEPENDS geardyn_cli ${CMAKE_CURRENT_SOURCE_DIR}/cmake/gen_completion.sh
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/geardyn-completion.bash.in
      COMMENT "Bash completion from the command table and options: completion/geardyn"
      VERBATIM)
    add_custom_target(geardyn_completion ALL DEPENDS ${GEARDYN_COMPLETION_FILE})
    install(FILES ${GEARDYN_COMPLETION_FILE} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
  endif()
endif()
