// Closed-form responses used as independent oracles by the exact and modal solver tests.
//
// The single-degree-of-freedom system: one rotor J [kg·m²] tied to the frame by a ground spring k
// [N·m/rad] and damper c [N·m·s/rad], torque u(t) [N·m], from rest:
//
//        u(t) →  ┌───┐
//                │ J │──k──┤frame
//                └───┘──c──┤
//     J θ̈ + c θ̇ + k θ = u,   ω = sqrt(k/J),  ζ = c / (2 sqrt(kJ)),  σ = ζω.
//
// Roots of J r² + c r + k: r = −σ ± sqrt(σ² − ω²). These formulas are textbook results, written
// here independently of the solvers (no shared code).
#pragma once

#include <cmath>

#include "geardyn/model.hpp"

namespace geardyn::oracle {

struct Sdof {
  double J, k, c;
  double omega() const { return std::sqrt(k / J); }
  double sigma() const { return c / (2.0 * J); }
  double zeta() const { return c / (2.0 * std::sqrt(k * J)); }
};

/// Step u = F·H(t). Unit-step response s(t)/k:
///   under:    1 − e^{−σt}(cos ω_d t + (σ/ω_d) sin ω_d t),   ω_d = sqrt(ω² − σ²)
///   critical: 1 − e^{−ωt}(1 + ωt)
///   over:     1 + (r2 e^{r1 t} − r1 e^{r2 t}) / (r1 − r2),   r1,2 = −σ ± μ, μ = sqrt(σ² − ω²)
/// (each is 0 with zero slope at t = 0 and tends to 1).
inline double step(const Sdof& s, double F, double t) {
  const double w = s.omega(), sg = s.sigma(), d = w * w - sg * sg;
  if (std::abs(d) < 1e-12 * w * w) return F / s.k * (1.0 - std::exp(-w * t) * (1.0 + w * t));
  if (d > 0) {
    const double wd = std::sqrt(d);
    return F / s.k * (1.0 - std::exp(-sg * t) * (std::cos(wd * t) + sg / wd * std::sin(wd * t)));
  }
  const double mu = std::sqrt(-d), r1 = -sg + mu, r2 = -sg - mu;
  return F / s.k * (1.0 + (r2 * std::exp(r1 * t) - r1 * std::exp(r2 * t)) / (r1 - r2));
}

/// Ramp u = R·t (t ≥ 0): the time integral of the step response with F = R:
///   under:    (R/k)[t − 2ζ/ω + e^{−σt}((2ζ/ω) cos ω_d t + ((2ζ² − 1)/ω_d) sin ω_d t)]
///   critical: (R/k)[t − (2 − e^{−ωt}(2 + ωt))/ω]
///   over:     (R/k)[t + (r2 (e^{r1 t} − 1)/r1 − r1 (e^{r2 t} − 1)/r2) / (r1 − r2)]
/// Check (under): the particular part (R/k)(t − 2ζ/ω) satisfies c·R/k + k·(R/k)(t − 2ζ/ω) = R t since
/// c/k = 2ζ/ω; at t = 0 value and slope vanish.
inline double ramp(const Sdof& s, double R, double t) {
  const double w = s.omega(), sg = s.sigma(), z = s.zeta(), d = w * w - sg * sg;
  if (std::abs(d) < 1e-12 * w * w) return R / s.k * (t - (2.0 - std::exp(-w * t) * (2.0 + w * t)) / w);
  if (d > 0) {
    const double wd = std::sqrt(d);
    return R / s.k *
           (t - 2 * z / w + std::exp(-sg * t) * (2 * z / w * std::cos(wd * t) + (2 * z * z - 1) / wd * std::sin(wd * t)));
  }
  const double mu = std::sqrt(-d), r1 = -sg + mu, r2 = -sg - mu;
  return R / s.k * (t + (r2 * std::expm1(r1 * t) / r1 - r1 * std::expm1(r2 * t) / r2) / (r1 - r2));
}

/// Steady state under u = a·sin(Ωt): θ = |H| a sin(Ωt − φ), |H| = 1/sqrt((k − JΩ²)² + (cΩ)²),
/// φ = atan2(cΩ, k − JΩ²). Reached once the free response e^{−σt} has died out.
inline double harmonic_steady(const Sdof& s, double a, double W, double t) {
  const double re = s.k - s.J * W * W, im = s.c * W;
  return a / std::hypot(re, im) * std::sin(W * t - std::atan2(im, re));
}

/// A one-rotor model with a ground spring/damper and no loads.
inline Model sdof_model(const Sdof& s) {
  Model m;
  m.name = "sdof";
  m.rotors = {{"r", s.J}};
  m.grounds = {{"r", 0, s.k, s.c}};
  return m;
}

}  // namespace geardyn::oracle
