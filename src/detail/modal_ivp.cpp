#include "modal_ivp.hpp"

#include <sunmatrix/sunmatrix_dense.h>

namespace geardyn::detail {

void DenseHandles::create(SUNContext ctx, sunindextype size) {
  LS.reset();
  A.reset();
  y.reset(N_VNew_Serial(size, ctx));
  tmp.reset(N_VNew_Serial(size, ctx));
  abstol.reset(N_VNew_Serial(size, ctx));
  if (!y || !tmp || !abstol) throw SolverError("N_VNew_Serial failed: out of memory");
  // The integrators clone their work vectors from y, operations table included.
  if (N_VEnableFusedOps_Serial(y.get(), SUNTRUE) != 0) throw SolverError("N_VEnableFusedOps_Serial failed");
  A.reset(SUNDenseMatrix(size, size, ctx));
  if (!A) throw SolverError("SUNDenseMatrix failed: out of memory");
  LS.reset(SUNLinSol_Dense(y.get(), A.get(), ctx));
  if (!LS) throw SolverError("SUNLinSol_Dense failed");
  n = size;
}

ModalOde::ModalOde(const Coordinates& co, const LoadSet& loads) : n(static_cast<int>(co.n)), coords(&co), laws(co) {
  const auto nn = static_cast<std::size_t>(n);
  omega2.resize(nn);
  chat.resize(nn * nn);
  for (std::size_t i = 0; i < nn; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    omega2[i] = co.rigid[i] ? 0.0 : co.omega2[ii];
    for (std::size_t j = 0; j < nn; ++j) chat[i * nn + j] = co.Chat(ii, static_cast<Eigen::Index>(j));
  }
  f0.assign(nn, 0.0);
  f1.assign(nn, 0.0);
  for (const Harmonic& h : loads.harmonics()) {
    h_omega.push_back(h.omega);
    h_phase.push_back(h.phase);
    for (std::size_t i = 0; i < nn; ++i)
      h_coef.push_back(co.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(h.rotor)) * h.amplitude);
  }
  u0_.assign(nn, 0.0);
  s0_.assign(nn, 0.0);
}

// u(t) = p + s·(t − t0) + harmonics on the segment that starts at t0.
void ModalOde::set_segment(const Coordinates& co, const LoadSet& loads, double t_start) {
  loads.polynomial(t_start, u0_.data(), s0_.data());
  t0 = t_start;
  for (int i = 0; i < n; ++i) {
    double a = 0.0, b = 0.0;
    for (int j = 0; j < n; ++j) {
      a += co.B(i, j) * u0_[static_cast<std::size_t>(j)];
      b += co.B(i, j) * s0_[static_cast<std::size_t>(j)];
    }
    f0[static_cast<std::size_t>(i)] = a;
    f1[static_cast<std::size_t>(i)] = b;
  }
}

void ModalOde::rhs(double t, const double* x, double* f) const {
  const double* q = x;
  const double* v = x + n;
  const double s = t - t0;
  for (int i = 0; i < n; ++i) f[i] = v[i];
  for (int i = 0; i < n; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    double a = f0[iu] + f1[iu] * s - omega2[iu] * q[i];
    const double* ci = chat.data() + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) a -= ci[j] * v[j];
    f[n + i] = a;
  }
  for (std::size_t h = 0; h < h_omega.size(); ++h) {
    const double sn = std::sin(h_omega[h] * t + h_phase[h]);
    const double* b = h_coef.data() + h * static_cast<std::size_t>(n);
    for (int i = 0; i < n; ++i) f[n + i] += b[i] * sn;
  }
  if (!laws.empty()) laws.add(*coords, t, x, f + n);
}

void ModalOde::jacobian(double t, const double* x, double* J) const {
  const auto nn = static_cast<std::size_t>(n), N = 2 * nn;
  std::fill(J, J + N * N, 0.0);
  for (std::size_t i = 0; i < nn; ++i) {
    J[(nn + i) * N + i] = 1.0;          // ∂q̇_i/∂v_i: column n+i, row i
    J[i * N + nn + i] = -omega2[i];     // column i, row n+i
    for (std::size_t j = 0; j < nn; ++j) J[(nn + j) * N + nn + i] = -chat[i * nn + j];
  }
  if (!laws.empty()) laws.add_jacobian(*coords, t, x, J);
}

void throw_solver_error(const char* function, const std::string& flag_name, double t, const ModalOde& d,
                        const char* hint) {
  std::ostringstream os;
  os.precision(17);
  os << function << " failed with " << flag_name << " at t = " << t << " s";
  if (!d.message.empty()) os << ": " << d.message;
  if (!d.rhs_error.empty()) os << " (right-hand side: " << d.rhs_error << ")";
  os << "; hint: " << hint;
  throw SolverError(os.str());
}

LoadMap::LoadMap(const Coordinates& co) {
  const int n = static_cast<int>(co.n);
  elems = co.shaft_rows;
  elems.insert(elems.end(), co.mesh_rows.begin(), co.mesh_rows.end());
  rows = static_cast<int>(elems.size());
  cols = 2 * n;
  linear = first_nonlinear_element(co) == nullptr;
  if (!linear) return;
  a.assign(static_cast<std::size_t>(rows * cols), 0.0);
  for (int r = 0; r < rows; ++r) linear_load_row(co, elems[static_cast<std::size_t>(r)], a.data() + r * cols);
}

}  // namespace geardyn::detail

using geardyn::detail::ModalOde;

namespace {

// The CVRhsFn / ARKLsJacFn contract: no exception crosses into C; what was thrown is kept for the
// solver's message and the callback returns -1.
template <class F>
int guarded(void* user_data, F&& f) noexcept {
  try {
    f(*static_cast<ModalOde*>(user_data));
    return 0;
  } catch (const std::exception& e) {
    try {
      static_cast<ModalOde*>(user_data)->rhs_error = e.what();
    } catch (...) {
    }
    return -1;
  } catch (...) {
    return -1;
  }
}

}  // namespace

extern "C" int geardyn_modal_ode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  return guarded(user_data, [&](const ModalOde& d) { d.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)); });
}

extern "C" int geardyn_modal_ode_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector,
                                     N_Vector, N_Vector) {
  // Dense, column-major.
  return guarded(user_data, [&](const ModalOde& d) { d.jacobian(t, N_VGetArrayPointer(y), SM_DATA_D(J)); });
}

#if SUNDIALS_VERSION_MAJOR < 7
extern "C" void geardyn_modal_ode_err_handler(int, const char*, const char*, char* msg, void* user_data) {
  try {
    static_cast<ModalOde*>(user_data)->message = msg ? msg : "";
  } catch (...) {
  }
}
#endif
