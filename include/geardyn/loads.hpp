// geardyn — evaluation of the external torques of a model.
//
// The torque on rotor r is the sum of the model's TorqueLoad entries for r (see model.hpp for the
// semantics of each kind). On every open interval between consecutive breakpoints the torque is
//     u(t) = p + s·(t − t0) + Σ_h a_h·sin(Ω_h·t + φ_h)
// with constant p (value at the segment start t0, right-continuous), constant slope s and a fixed
// set of harmonics. Breakpoints are the times where a schedule jumps or a ramp's value or slope
// changes. Solvers stop exactly at each breakpoint; they never see a jump inside a step.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "geardyn/model.hpp"

namespace geardyn {

struct Harmonic {
  std::size_t rotor = 0;
  double amplitude = 0.0;  ///< N·m
  double omega = 0.0;      ///< rad/s (= 2π·frequency_hz)
  double phase = 0.0;      ///< rad
};

class LoadSet {
 public:
  explicit LoadSet(const Model& m);

  std::size_t dofs() const { return n_; }

  /// Torque on every rotor at time t [s], N·m. Right-continuous at breakpoints.
  void evaluate(double t, double* u) const;
  Eigen::VectorXd evaluate(double t) const;

  /// The piecewise-polynomial part only: value and slope (N·m/s) on the segment that starts at or
  /// contains t (right-continuous: at a breakpoint, the new segment's value and slope).
  void polynomial(double t, double* value, double* slope) const;

  /// Time derivative of the torque (N·m/s), right-continuous. Includes the harmonics.
  void derivative(double t, double* du) const;

  /// All harmonic components.
  const std::vector<Harmonic>& harmonics() const { return harmonics_; }

  /// Sorted, distinct breakpoints strictly inside (0, t_end).
  std::vector<double> breakpoints(double t_end) const;

 private:
  struct Piecewise {
    std::size_t rotor;
    bool linear;  // ramp (true) or schedule (false)
    TimeSeries points;
  };
  std::size_t n_;
  Eigen::VectorXd constant_;
  std::vector<Piecewise> piecewise_;
  std::vector<Harmonic> harmonics_;
};

}  // namespace geardyn
