// Private helpers shared by the SUNDIALS drivers (cvode_solver.cpp, arkode_solver.cpp).
// Not installed; public headers expose no SUNDIALS types.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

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

/// The state vector, its dense-output scratch, the per-state absolute tolerances, the dense matrix
/// and linear solver of one integrator, created together for a system of size n. The integrator
/// memory that refers to them must be freed before create() is called again.
struct DenseHandles {
  sunindextype n = 0;
  NVectorPtr y, tmp, abstol;
  MatrixPtr A;
  LinSolPtr LS;
  void create(SUNContext ctx, sunindextype size);
};

/// A double with all 17 significant digits, for messages.
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace geardyn::detail
