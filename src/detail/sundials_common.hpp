// Private helpers shared by the SUNDIALS drivers (cvode_solver.cpp, arkode_solver.cpp).
// Not installed; public headers expose no SUNDIALS types.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

namespace geardyn::detail {

// RAII for the SUNDIALS handles. In a driver, declare them in the order context, vectors, matrix,
// linear solver, integrator memory: destruction runs in reverse (the memory refers to the others).
struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;

/// A double with all 17 significant digits, for messages.
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace geardyn::detail
