# libFuzzer targets (opt-in: -DGEARDYN_BUILD_FUZZERS=ON with clang). See README "Fuzzing" and fuzz/run.sh.
#
# The library sources each target needs are compiled here directly, instrumented, with toml++ in
# header-only mode (TOML_HEADER_ONLY=1): Debian's shared libtomlplusplus is not instrumented, so
# linking it would hide the parser from the fuzzer's coverage and from ASan.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GEARDYN_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
# Line tables only: the reports still give file and line, and clang compiles 30 % faster (ASan +
# UBSan on src/solvers/sundials/cvode_solver.cpp: 50 s at -g, 35 s at -gline-tables-only).
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -gline-tables-only -O1)

add_library(geardyn_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/src/model/units.cpp
  ${PROJECT_SOURCE_DIR}/src/model/settings.cpp
  ${PROJECT_SOURCE_DIR}/src/model/element_law.cpp
  ${PROJECT_SOURCE_DIR}/src/model/harmonics.cpp
  ${PROJECT_SOURCE_DIR}/src/laws/mesh_law.cpp
  ${PROJECT_SOURCE_DIR}/src/laws/mesh_law_factory.cpp
  ${PROJECT_SOURCE_DIR}/src/model/contact_state.cpp
  ${PROJECT_SOURCE_DIR}/src/model/solver_registry.cpp
  ${PROJECT_SOURCE_DIR}/src/model/damping.cpp
  ${PROJECT_SOURCE_DIR}/src/model/model.cpp
  ${PROJECT_SOURCE_DIR}/src/model/model_file.cpp
  ${PROJECT_SOURCE_DIR}/src/support/suggest.cpp
  ${PROJECT_SOURCE_DIR}/src/model/loads.cpp
  ${PROJECT_SOURCE_DIR}/src/modal/modal.cpp
  ${PROJECT_SOURCE_DIR}/src/modal/coordinates.cpp
)
target_include_directories(geardyn_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(geardyn_fuzz_core PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(geardyn_fuzz_core SYSTEM PRIVATE ${_toml_include})
target_compile_definitions(geardyn_fuzz_core PUBLIC TOML_HEADER_ONLY=1 GEARDYN_VERSION="${PROJECT_VERSION}")
# The library objects get the sanitizers and fuzzer coverage instrumentation, but not libFuzzer's main.
target_compile_options(geardyn_fuzz_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=all -fno-omit-frame-pointer -gline-tables-only -O1)
target_link_libraries(geardyn_fuzz_core PUBLIC Eigen3::Eigen)
target_link_options(geardyn_fuzz_core INTERFACE "LINKER:--undefined=geardyn_gear_mesh_law_registered")

foreach(f IN ITEMS fuzz_model_file fuzz_units)
  add_executable(${f} ${f}.cpp)
  target_compile_options(${f} PRIVATE ${_fuzz_flags})
  target_link_options(${f} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${f} PRIVATE geardyn_fuzz_core)
endforeach()
