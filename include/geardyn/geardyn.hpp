// geardyn — umbrella header: every public header of the library. Units are SI throughout
// (README "Model and conventions"); nothing here exposes a SUNDIALS type.
#pragma once

#include "geardyn/arkode_solver.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/data_dir.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/golden.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/plot.hpp"
#include "geardyn/response.hpp"
#include "geardyn/sweep.hpp"
#include "geardyn/units.hpp"
