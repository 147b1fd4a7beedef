// geardyn — the non-linear gear mesh law (mesh_law.hpp).
#include "geardyn/units.hpp"
#include "geardyn/mesh_law.hpp"

#include <algorithm>
#include <cmath>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {


int floor_div(int a, int b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0)) ? 1 : 0); }
int floor_mod(int a, int b) { return a - b * floor_div(a, b); }

}  // namespace

int GearMeshLaw::contact(int mode) {
  const int c = contact_state(mode);
  return c == kDrive ? 1 : c == kApart ? 0 : -1;
}
int GearMeshLaw::contact_state(int mode) { return floor_mod(mode, 3); }

const char* GearMeshLaw::contact_name(int c) {
  switch (c) {
    case kDrive: return "drive";
    case kApart: return "apart";
    case kBack: return "back";
    default: return "?";
  }
}

GearMeshLaw::GearMeshLaw(MeshLawSpec spec) : spec_(std::move(spec)) {
  const MeshLawSpec& p = spec_;
  if (!(std::isfinite(p.stiffness) && p.stiffness > 0.0)) throw InputError("mesh law: stiffness must be finite and > 0");
  if (!(std::isfinite(p.damping) && p.damping >= 0.0)) throw InputError("mesh law: damping must be finite and >= 0");
  if (!(std::isfinite(p.backlash) && p.backlash >= 0.0)) throw InputError("mesh law: backlash must be finite and >= 0");
  if (p.needs_phase()) {
    if (p.phase == MeshLawSpec::Phase::Angle && p.teeth_pinion <= 0)
      throw InputError("mesh law: angle phase needs the pinion's tooth count");
    if (p.phase == MeshLawSpec::Phase::Frequency && !(std::isfinite(p.mesh_frequency_hz) && p.mesh_frequency_hz > 0.0))
      throw InputError("mesh law: frequency phase needs a mesh frequency > 0");
  }
  if (rectangular() && !(p.contact_ratio > 1.0 && p.contact_ratio <= 2.0 && p.amplitude >= 0.0 && p.amplitude < 1.0))
    throw InputError("mesh law: rectangular stiffness needs 1 < contact_ratio <= 2 and 0 <= amplitude < 1");
  if (p.variation == MeshLawSpec::Stiffness::Fourier && !(fourier_minimum(p.stiffness_harmonics).first > 0.0))
    throw InputError("mesh law: the Fourier stiffness is <= 0 somewhere in the mesh cycle");
  b_ = 0.5 * p.backlash;
  two_pi_f_ = p.phase == MeshLawSpec::Phase::Frequency ? kTwoPi * p.mesh_frequency_hz : 0.0;
}

namespace {
MeshLawSpec backlash_spec(double k, double c, double backlash, bool in_clearance) {
  MeshLawSpec s;
  s.stiffness = k;
  s.damping = c;
  s.clearance = true;
  s.backlash = backlash;
  s.damping_in_clearance = in_clearance;
  return s;
}
}  // namespace

GearMeshLaw::GearMeshLaw(double stiffness, double damping, double backlash, bool damping_in_clearance)
    : GearMeshLaw(backlash_spec(stiffness, damping, backlash, damping_in_clearance)) {}

std::string GearMeshLaw::name() const {
  std::string n = spec_.clearance ? "backlash" : "";
  if (spec_.variation != MeshLawSpec::Stiffness::Constant) n += std::string(n.empty() ? "" : "+") + "varying stiffness";
  if (!spec_.transmission_error.empty()) n += std::string(n.empty() ? "" : "+") + "transmission error";
  return n.empty() ? "mesh" : n;
}

int GearMeshLaw::stiffness_state(int mode) const { return rectangular() ? floor_mod(floor_div(mode, 3), 2) : kDouble; }
int GearMeshLaw::cycle(int mode) const { return rectangular() ? floor_div(floor_div(mode, 3), 2) : 0; }
int GearMeshLaw::make_mode(int cyc, int st, int c) const { return ((rectangular() ? cyc * 2 + st : 0) * 3) + c; }

std::array<double, 2> GearMeshLaw::rectangular_levels() const {
  const double cr = spec_.contact_ratio, e = spec_.amplitude, k = spec_.stiffness;
  return {k * (1.0 + e * (2.0 - cr)), k * (1.0 - e * (cr - 1.0))};
}

double GearMeshLaw::phase(const ElementState& s) const {
  if (spec_.phase == MeshLawSpec::Phase::Frequency) return two_pi_f_ * s.t + spec_.phase_offset;
  return spec_.teeth_pinion * s.phase + spec_.phase_offset;
}
double GearMeshLaw::phase_rate(const ElementState& s) const {
  return spec_.phase == MeshLawSpec::Phase::Frequency ? two_pi_f_ : spec_.teeth_pinion * s.phase_rate;
}

double GearMeshLaw::stiffness(int mode, double phi) const {
  switch (spec_.variation) {
    case MeshLawSpec::Stiffness::Rectangular: return rectangular_levels()[static_cast<std::size_t>(stiffness_state(mode))];
    case MeshLawSpec::Stiffness::Fourier: {
      double v = 1.0;
      for (const MeshHarmonic& h : spec_.stiffness_harmonics) v += h.amplitude * std::cos(h.n * phi + h.phase);
      return spec_.stiffness * v;
    }
    default: return spec_.stiffness;
  }
}

double GearMeshLaw::transmission_error(double phi, int derivative) const {
  double v = 0.0;
  for (const MeshHarmonic& h : spec_.transmission_error) {
    const double a = h.n * phi + h.phase, n = h.n;
    switch (derivative) {
      case 0: v += h.amplitude * std::cos(a); break;
      case 1: v -= h.amplitude * n * std::sin(a); break;
      default: v -= h.amplitude * n * n * std::cos(a); break;
    }
  }
  return v;
}

namespace {
// ∂k/∂φ of a Fourier stiffness (0 otherwise), N/m per rad.
double stiffness_slope(const MeshLawSpec& p, double phi) {
  if (p.variation != MeshLawSpec::Stiffness::Fourier) return 0.0;
  double v = 0.0;
  for (const MeshHarmonic& h : p.stiffness_harmonics) v -= h.amplitude * h.n * std::sin(h.n * phi + h.phase);
  return p.stiffness * v;
}
}  // namespace

double GearMeshLaw::load(const ElementState& s) const {
  const double phi = phase(s), te = spec_.transmission_error.empty() ? 0.0 : transmission_error(phi);
  const double x = s.deflection - te;
  const double xd = spec_.transmission_error.empty() ? s.rate : s.rate - transmission_error(phi, 1) * phase_rate(s);
  const int c = contact_state(s.mode);
  if (c == kApart) return spec_.damping_in_clearance ? spec_.damping * xd : 0.0;
  return stiffness(s.mode, phi) * (c == kDrive ? x - b_ : x + b_) + spec_.damping * xd;
}

Tangent GearMeshLaw::tangent(const ElementState& s) const {
  const int c = contact_state(s.mode);
  const bool touching = c != kApart, damper = touching || spec_.damping_in_clearance;
  const double phi = phase(s), phid = phase_rate(s);
  Tangent d;
  const double k = stiffness(s.mode, phi);
  d.d_deflection = touching ? k : 0.0;
  d.d_rate = damper ? spec_.damping : 0.0;
  if (!spec_.needs_phase()) return d;
  const bool te = !spec_.transmission_error.empty();
  const double e = te ? transmission_error(phi) : 0.0, e1 = te ? transmission_error(phi, 1) : 0.0,
               e2 = te ? transmission_error(phi, 2) : 0.0;
  const double pen = touching ? (s.deflection - e) + (c == kDrive ? -b_ : b_) : 0.0;
  // ∂F/∂φ at fixed δ, δ̇, φ̇ and ∂F/∂φ̇ (x = δ − e(φ), ẋ = δ̇ − e'(φ) φ̇).
  const double dF_dphi = (touching ? stiffness_slope(spec_, phi) * pen - k * e1 : 0.0) - (damper ? spec_.damping * e2 * phid : 0.0);
  const double dF_dphid = damper ? -spec_.damping * e1 : 0.0;
  if (spec_.phase == MeshLawSpec::Phase::Frequency) {
    d.d_time = dF_dphi * two_pi_f_;  // φ̇ = 2πf is constant
  } else {
    d.d_phase = dF_dphi * spec_.teeth_pinion;
    d.d_phase_rate = dF_dphid * spec_.teeth_pinion;
  }
  return d;
}

bool GearMeshLaw::linear_in_mode() const {
  // Within a mode F is affine in the state with a constant tangent unless k or e follow the angle,
  // or k follows time (a Fourier stiffness under frequency phase).
  if (spec_.variation == MeshLawSpec::Stiffness::Fourier) return false;
  return spec_.transmission_error.empty() || spec_.phase == MeshLawSpec::Phase::Frequency;
}

int GearMeshLaw::rectangular_state_at(double phi) const {
  const double r = phi - kTwoPi * std::floor(phi / kTwoPi);
  return r < kTwoPi * (spec_.contact_ratio - 1.0) ? kDouble : kSingle;
}

// At x = +b the teeth touch the drive flank with zero force (the "rest" initial state). The
// state's deflection comes from modal coordinates and may miss ±b by a rounding error: within the
// graze tolerance a flank counts as touched.
int GearMeshLaw::initial_mode(const ElementState& s) const {
  int c = kDrive;
  if (spec_.clearance) {
    const double phi = phase(s), x = s.deflection - (spec_.transmission_error.empty() ? 0.0 : transmission_error(phi));
    const double tol = graze_tolerance(0, 0);
    c = x >= b_ - tol ? kDrive : x <= -b_ + tol ? kBack : kApart;
  }
  if (!rectangular()) return make_mode(0, kDouble, c);
  const double phi = phase(s);
  const int cyc = spec_.phase == MeshLawSpec::Phase::Angle ? static_cast<int>(std::floor(phi / kTwoPi)) : 0;
  return make_mode(cyc, rectangular_state_at(phi), c);
}

int GearMeshLaw::contact_guards(int mode) const {
  if (!spec_.clearance) return 0;
  return contact_state(mode) == kApart ? 2 : 1;
}

int GearMeshLaw::max_guards() const {
  return (spec_.clearance ? 2 : 0) + (rectangular() && spec_.phase == MeshLawSpec::Phase::Angle ? 2 : 0);
}

int GearMeshLaw::guard_count(int mode) const {
  return contact_guards(mode) + (rectangular() && spec_.phase == MeshLawSpec::Phase::Angle ? 2 : 0);
}

double GearMeshLaw::guard(int mode, int i, const ElementState& s) const {
  const int nc = contact_guards(mode);
  const double phi = phase(s);
  if (i < nc) {
    const double x = s.deflection - (spec_.transmission_error.empty() ? 0.0 : transmission_error(phi));
    const int c = contact_state(mode);
    const bool upper = c == kDrive || (c == kApart && i == 0);
    return upper ? x - b_ : x + b_;
  }
  // Stiffness boundaries of this cycle: double on [2πk, 2πk + 2π(c_r − 1)), single up to 2π(k + 1).
  const double k0 = kTwoPi * cycle(mode), split = kTwoPi * (spec_.contact_ratio - 1.0);
  const bool dbl = stiffness_state(mode) == kDouble;
  const double up = dbl ? k0 + split : k0 + kTwoPi, down = dbl ? k0 : k0 + split;
  return i == nc ? phi - up : phi - down;
}

double GearMeshLaw::guard_rate(int mode, int i, const ElementState& s) const {
  if (i < contact_guards(mode))
    return spec_.transmission_error.empty() ? s.rate : s.rate - transmission_error(phase(s), 1) * phase_rate(s);
  return phase_rate(s);
}

// Contact guards δ − e(φ) ∓ b: 1 in the deflection, −e'(φ)·z_pinion in the pinion's angle under angle
// phase. Phase guards φ − bound: z_pinion in the angle under angle phase; under frequency phase
// they are functions of time alone (switch times), with no gradient in the state.
GuardGradient GearMeshLaw::guard_gradient(int mode, int i, const ElementState& s) const {
  GuardGradient g;
  const bool angle = spec_.phase == MeshLawSpec::Phase::Angle;
  if (i < contact_guards(mode)) {
    g.deflection = 1.0;
    if (angle && !spec_.transmission_error.empty())
      g.phase = -transmission_error(phase(s), 1) * spec_.teeth_pinion;
    return g;
  }
  if (angle) g.phase = spec_.teeth_pinion;
  return g;
}

Crossing GearMeshLaw::guard_direction(int mode, int i) const {
  const int nc = contact_guards(mode);
  if (i >= nc) return i == nc ? Crossing::Rising : Crossing::Falling;
  const int c = contact_state(mode);
  if (c == kDrive) return Crossing::Falling;
  if (c == kBack) return Crossing::Rising;
  return i == 0 ? Crossing::Rising : Crossing::Falling;
}

int GearMeshLaw::next_mode(int mode, int i) const {
  const int nc = contact_guards(mode);
  const int c = contact_state(mode), st = stiffness_state(mode), cyc = cycle(mode);
  if (i < nc) {
    const int to = c == kApart ? (i == 0 ? kDrive : kBack) : kApart;
    return make_mode(cyc, st, to);
  }
  if (i == nc) return st == kDouble ? make_mode(cyc, kSingle, c) : make_mode(cyc + 1, kDouble, c);  // forward
  return st == kSingle ? make_mode(cyc, kDouble, c) : make_mode(cyc - 1, kSingle, c);               // backward
}

double GearMeshLaw::jump(int from, int to, const ElementState& s) const {
  ElementState a = s, b = s;
  a.mode = from;
  b.mode = to;
  return load(b) - load(a);
}

double GearMeshLaw::contact_deflection(double load, double reference_angle) const {
  const double edge = load < 0.0 ? -b_ : b_;
  if (spec_.transmission_error.empty()) return edge;
  ElementState s;
  s.phase = reference_angle;
  return edge + transmission_error(phase(s));
}

namespace {
// −a·e(t) − d·ė(t) of a frequency-phase transmission error as harmonics of n·Ω (Ω = 2πf, φ0 the
// offset): e_n cos(nΩt + θ_n), θ_n = nφ0 + ψ_n, split into cos(nΩt) and sin(nΩt) parts.
void te_harmonics(const MeshLawSpec& sp, double Omega, double a, double d, std::vector<ModeAffine::Harmonic>& out) {
  for (const MeshHarmonic& h : sp.transmission_error) {
    const double th = h.n * sp.phase_offset + h.phase, w = h.n * Omega, ct = std::cos(th), st = std::sin(th);
    ModeAffine::Harmonic m;
    m.omega = w;
    m.cos = -a * h.amplitude * ct + d * h.amplitude * w * st;
    m.sin = a * h.amplitude * st + d * h.amplitude * w * ct;
    out.push_back(m);
  }
}
}  // namespace

bool GearMeshLaw::mode_affine(int mode, ModeAffine& out) const {
  if (!linear_in_mode()) return false;
  const int c = contact_state(mode);
  const bool touching = c != kApart, damper = touching || spec_.damping_in_clearance;
  const double k = touching ? stiffness(mode, 0.0) : 0.0;
  out = ModeAffine{};
  out.stiffness = k;
  out.damping = damper ? spec_.damping : 0.0;
  out.constant = touching ? (c == kDrive ? -k * b_ : k * b_) : 0.0;
  te_harmonics(spec_, two_pi_f_, out.stiffness, out.damping, out.harmonics);
  return true;
}

bool GearMeshLaw::guard_affine(int mode, int i, GuardAffine& out) const {
  if (!linear_in_mode()) return false;
  out = GuardAffine{};
  const int nc = contact_guards(mode);
  if (i < nc) {
    const int c = contact_state(mode);
    const bool upper = c == kDrive || (c == kApart && i == 0);
    out.deflection = 1.0;
    out.constant = upper ? -b_ : b_;
    te_harmonics(spec_, two_pi_f_, 1.0, 0.0, out.harmonics);  // x = δ − e(t)
    return true;
  }
  const double k0 = kTwoPi * cycle(mode), split = kTwoPi * (spec_.contact_ratio - 1.0);
  const bool dbl = stiffness_state(mode) == kDouble;
  const double bound = i == nc ? (dbl ? k0 + split : k0 + kTwoPi) : (dbl ? k0 : k0 + split);
  out.phase = spec_.teeth_pinion;
  out.constant = spec_.phase_offset - bound;
  return true;
}

// Contact guards: 1e-6 of the half clearance, at least 1 fm. Phase guards: 1e-9 rad (ulp of a
// phase of 1e5 rad is 1.5e-11).
double GearMeshLaw::graze_tolerance(int mode, int i) const {
  if (i < contact_guards(mode) || !rectangular()) return std::max(1e-6 * b_, 1e-15);
  return 1e-9;
}

std::string GearMeshLaw::mode_label(int mode) const {
  std::string s = spec_.clearance ? contact_name(contact_state(mode)) : "contact";
  if (rectangular()) s += stiffness_state(mode) == kDouble ? "/double" : "/single";
  return s;
}

void GearMeshLaw::switch_times(double t0, double t1, std::vector<double>& out) const {
  if (!rectangular() || spec_.phase != MeshLawSpec::Phase::Frequency) return;
  // φ(t) = 2πf t + φ0 crosses 2πk (→ double) and 2πk + 2π(c_r − 1) (→ single).
  const double f = spec_.mesh_frequency_hz, off = spec_.phase_offset / kTwoPi, split = spec_.contact_ratio - 1.0;
  const double c0 = std::floor(f * t0 + off) - 1.0, c1 = std::ceil(f * t1 + off) + 1.0;
  for (double k = c0; k <= c1; k += 1.0)  // in time order: 2πk before 2πk + 2π(c_r − 1)
    for (double frac : {0.0, split}) {
      const double t = (k + frac - off) / f;
      if (t > t0 && t <= t1) out.push_back(t);
    }
}

int GearMeshLaw::mode_at_time(int mode, double t) const {
  if (!rectangular() || spec_.phase != MeshLawSpec::Phase::Frequency) return mode;
  // The state just after t decides (t may be a switch time, where φ sits on a boundary to rounding).
  const double phi = two_pi_f_ * t + spec_.phase_offset;
  const double eps = 1e-9 * kTwoPi;
  return make_mode(0, rectangular_state_at(phi + eps), contact_state(mode));
}

std::vector<ElementLaw::OutputColumn> GearMeshLaw::output_columns() const {
  std::vector<OutputColumn> c;
  if (spec_.clearance) c.push_back({"contact", "", true});
  if (spec_.variation != MeshLawSpec::Stiffness::Constant) c.push_back({"stiffness", "N_m", true});
  if (!spec_.transmission_error.empty()) c.push_back({"transmission_error", "m", false});
  return c;
}

void GearMeshLaw::outputs(const ElementState& s, double* out) const {
  const double phi = phase(s);
  int i = 0;
  if (spec_.clearance) out[i++] = contact(s.mode);
  if (spec_.variation != MeshLawSpec::Stiffness::Constant) out[i++] = stiffness(s.mode, phi);
  if (!spec_.transmission_error.empty()) out[i++] = transmission_error(phi);
}

LawPtr GearMeshLaw::linear_law_in(ContactState state) const {
  double k = spec_.stiffness, c = spec_.damping;
  if (state == ContactState::Apart && has_clearance()) {
    k = 0.0;
    c = damping_in_clearance() ? c : 0.0;
  }
  if (state == ContactState::Single || state == ContactState::Double) {
    if (!rectangular()) throw Error("GearMeshLaw::linear_law_in: single/double without a rectangular stiffness");
    k = rectangular_levels()[state == ContactState::Double ? 0 : 1];
  }
  return std::make_shared<LinearLaw>(k, c);
}

}  // namespace geardyn
