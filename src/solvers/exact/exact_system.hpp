// Private: the augmented system z = [x; w] of the exact solver, in its internal scaling
// (exact_solver.hpp describes the method).
//
//   Exosystem           which exosystem states w exist and where they sit in z;
//   SegmentLoad         the load expression of one segment (its polynomial part);
//   AugmentedSystem<S>  the scaled state matrix A_aug, the output map Cy and the element-load map R
//                       (and its τ-derivative Rd = R·A_aug) on z, and the exosystem state for a time.
//
// Scaling: time in units of 1/ω_ref (ω_ref = the highest natural frequency), rates q̇/ω_ref, torques
// over U so that the exosystem's coupling B·U/ω_ref² into the rates is O(1).
//
// Not installed. Instantiated for double and long double in exact_system.cpp.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/element_law.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/model.hpp"

namespace geardyn::detail {

using Eigen::Index;
template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

/// The load expression of one segment: u(t) = p0 + s·(t − t0) + Σ harmonics (loads.hpp).
struct SegmentLoad {
  double t0 = 0.0;
  Eigen::VectorXd p0, s;  ///< per rotor
};

/// Exosystem layout, w = [p_r…, s_r…, (a sin, a cos)_h…, 1, (sin, cos)_l…]: ṗ = s, ṡ = 0,
/// harmonic pairs rotate. Only rotors that carry a polynomial load get p states, only rotors with
/// a ramp get s states. The unit state and the law pairs exist only for piecewise-affine laws
/// (LawTerms): the constants of their modes and their time harmonics (a transmission error).
struct Exosystem {
  std::vector<Index> prot;     ///< rotors with a p state, ascending
  std::vector<Index> srot;     ///< rotors with an s state, ascending
  std::vector<Harmonic> harm;  ///< one (sin, cos) pair each
  std::vector<double> law_omega;  ///< one (sin ωt, cos ωt) pair each, rad/s
  Index p_off = 0, s_off = 0, h_off = 0;  ///< offsets in z of the three groups
  Index u_off = -1, l_off = 0;  ///< the unit state (−1: none) and the law pairs
};

/// The piecewise-affine elements of a model in one linear state (the exact event-driven solver):
/// each listed element's load is its mode's affine map instead of its linear part.
struct LawTerms {
  std::vector<std::size_t> elems;   ///< rows of co.elems
  std::vector<ModeAffine> affine;   ///< per entry of elems: the load in this state's mode
  std::vector<double> omegas;       ///< the distinct frequencies of every mode's harmonics, rad/s
};

template <class S>
class AugmentedSystem {
 public:
  /// `Cy` is the output map on x = [q, q̇]; `dt` (s) sets the time scale when nothing oscillates.
  AugmentedSystem(const Model& m, const Coordinates& co, const LoadSet& loads, const Eigen::MatrixXd& Cy,
                  double dt);
  /// The same in one linear state of a piecewise-affine model: `law` replaces the listed
  /// elements' linear parts (R then holds their mode's loads). Every state of a model has the
  /// same z layout and scaling.
  AugmentedSystem(const Model& m, const Coordinates& co, const LoadSet& loads, const Eigen::MatrixXd& Cy,
                  double dt, const LawTerms& law);

  Index n() const { return n_; }    ///< modes
  Index nx() const { return nx_; }  ///< 2n: x = [q, q̇/ω_ref]
  Index nz() const { return nz_; }  ///< x plus the exosystem
  Index ny() const { return ny_; }  ///< outputs (rows of Cy)
  Index nl() const { return nl_; }  ///< element loads, shafts then meshes
  S wref() const { return wref_; }        ///< ω_ref, rad/s
  double weff() const { return weff_; }   ///< highest frequency of the response or the load, rad/s
  const Mat<S>& A() const { return A_; }  ///< A_aug in scaled time τ = ω_ref·t
  const Mat<S>& Cy() const { return Cy_; }
  const Mat<S>& R() const { return R_; }
  const Mat<S>& Rd() const { return Rd_; }  ///< dR·z/dτ = R·A_aug·z
  const Exosystem& exosystem() const { return w_; }

  /// x in the internal scaling from a modal state x0 = [q, q̇] (rad, rad/s).
  Vec<S> scaled_state(const Eigen::VectorXd& x0) const;
  /// A sensitivity ∂x/∂x0 of scaled states as one of modal states [q, q̇]: D Φ D⁻¹, D = diag(1, ω_ref).
  Eigen::MatrixXd modal_sensitivity(const Mat<S>& phi) const {
    Eigen::MatrixXd out(nx_, nx_);
    for (Index i = 0; i < nx_; ++i)
      for (Index j = 0; j < nx_; ++j) {
        const S di = i < n_ ? S(1) : wref_, dj = j < n_ ? S(1) : wref_;
        out(i, j) = static_cast<double>(phi(i, j) * di / dj);
      }
    return out;
  }
  /// The inverse: the modal state [q, q̇] of a scaled x (or of z's head).
  template <class V>
  Eigen::VectorXd modal_state(const V& x) const {
    Eigen::VectorXd m(2 * n_);
    for (Index i = 0; i < n_; ++i) {
      m[i] = static_cast<double>(x[i]);
      m[n_ + i] = static_cast<double>(x[n_ + i] * wref_);
    }
    return m;
  }
  /// Fills the exosystem part of z for time t (s) on segment `sl`.
  void exo(const SegmentLoad& sl, S t, S* z) const;
  /// z = [x; w(t)].
  Vec<S> augment(const Vec<S>& x, const SegmentLoad& sl, S t) const;

 private:
  void layout(const Model& m, const LoadSet& loads);
  void scale(const Coordinates& co, double dt);
  void assemble(const Coordinates& co);
  void assemble_law(const Coordinates& co);
  void output_maps(const Coordinates& co, const Eigen::MatrixXd& Cy);
  /// Row e of R (element load) of element `row` of co.elems.
  void load_row(const Coordinates& co, std::size_t row, Index e);

  const LawTerms* law_ = nullptr;  ///< during construction only
  Index n_ = 0, nx_ = 0, nz_ = 0, ny_ = 0, nl_ = 0;
  Exosystem w_;
  S wref_ = 1, U_ = 1;
  double weff_ = 1.0;
  Mat<S> A_, Cy_, R_, Rd_;
};

extern template class AugmentedSystem<double>;
extern template class AugmentedSystem<long double>;

}  // namespace geardyn::detail
