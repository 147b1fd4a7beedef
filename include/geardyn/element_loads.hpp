// geardyn — element states and loads from the integration coordinates: the one place that turns a
// modal state x = [q, q̇] (coordinates.hpp) into each element's deflection, rate and load.
//
// Deflections come from the rows of Coordinates::G (deflection = G_e q, rate = G_e q̇). For shafts
// and meshes the rigid-body columns of G are exactly 0 (a rigid-body mode deflects no element that
// joins two rotors: the numerical trap of coordinates.hpp); a ground joins a rotor to the frame, so
// its row keeps every column and its damper sees the rigid-body speed. The load is the element's
// law (element_law.hpp) at that state. Used by the response rows and CSV (store_sample), the
// summaries, the integrators' right-hand side and step loads, the exact solver's output map, the
// FRF and the sweep.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/element_law.hpp"

namespace geardyn {

/// Deflection, rate and phase of element e (a row of co.elems / co.G) at modal state x (length 2n),
/// time t (s), in the law's mode `mode`.
ElementState element_state(const Coordinates& co, std::size_t e, double t, const double* x, int mode = 0);

/// The load of element e (N·m or N): its law at element_state().
double element_load(const Coordinates& co, std::size_t e, double t, const double* x, int mode = 0);

/// d(load)/dt along the motion, from x and ẋ = [q̇, q̈]: ∂F/∂δ·δ̇ + ∂F/∂δ̇·δ̈ + ∂F/∂t.
double element_load_rate(const Coordinates& co, std::size_t e, double t, const double* x, const double* xdot,
                         int mode = 0);

/// The load of element e as a linear map on x (length 2n, written to `row`): [k·G_e, c·G_e] with
/// the law's linear part. This is the law for closed-form solvers, so it throws InputError unless
/// the law is_linear().
void linear_load_row(const Coordinates& co, std::size_t e, double* row);

/// The first element whose law is not linear (is_linear() false), or nullptr.
const Element* first_nonlinear_element(const Coordinates& co);
/// The first element whose law has discrete modes (events), or nullptr.
const Element* first_element_with_events(const Coordinates& co);

/// Output columns the element laws add (law's column name prefixed by the element:
/// "mesh_main_" + column), in element order, and which element and column each is.
struct LawColumn {
  std::size_t element = 0;  ///< row of co.elems
  std::size_t column = 0;   ///< index into the law's output_columns()
  std::string name;
};
std::vector<LawColumn> law_output_columns(const Coordinates& co);

/// b = B gᵀ of element e: the modal accelerations q̈ per unit element load (N or N·m), with the
/// rigid-body entries of an internal element exactly 0 (it does no work on a free rotation).
Eigen::VectorXd law_force_map(const Coordinates& co, std::size_t e);

/// The generalised force that non-linear laws add to the linear modal equations,
///   q̈ = B u − Λ q − Ĉ q̇ − Σ_e b_e (F_e(x, t) − k_e δ_e − c_e δ̇_e),   b_e = B g_eᵀ,
/// and its Jacobian. Empty (no work at all) when every law is linear.
class LawForcing {
 public:
  explicit LawForcing(const Coordinates& co);
  bool empty() const { return rows_.empty(); }
  /// Adds the term above to the accelerations qdd (length n) at state x, time t, with each
  /// element's law in modes[e] (e a row of co.elems; null: every law in mode 0).
  void add(const Coordinates& co, double t, const double* x, double* qdd, const int* modes = nullptr) const;
  /// Adds its Jacobian (the tangents in the same modes) to the lower half of the column-major
  /// 2n×2n matrix J.
  void add_jacobian(const Coordinates& co, double t, const double* x, double* J, const int* modes = nullptr) const;

 private:
  std::vector<std::size_t> rows_;  ///< elements with non-linear laws
  std::vector<double> b_;          ///< b_e, n per row
};

}  // namespace geardyn
