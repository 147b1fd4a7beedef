// geardyn Python module — the analyses bound in _core, one bind_* per group of commands. Each
// computes what the CLI command of the same name computes, through the same library calls.
#pragma once

#include "convert.hpp"

namespace geardyn::py {

void bind_simulate(pb::module_& m);  ///< simulate: py_simulate.cpp
void bind_sweep(pb::module_& m);     ///< sweep: py_sweep.cpp
void bind_studies(pb::module_& m);   ///< frc, damping, fit: py_studies.cpp
void bind_linear(pb::module_& m);    ///< modes, frf, compare, periodic: py_linear.cpp

}  // namespace geardyn::py
