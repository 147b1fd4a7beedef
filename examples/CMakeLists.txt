# A program that uses an installed geardyn. Configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.21)
project(geardyn_examples LANGUAGES CXX)

find_package(geardyn 0.1 REQUIRED)

add_executable(modes_and_solvers modes_and_solvers.cpp)
target_link_libraries(modes_and_solvers PRIVATE geardyn::geardyn)
