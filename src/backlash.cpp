// geardyn — the backlash mesh law (backlash.hpp).
#include "geardyn/backlash.hpp"

#include <algorithm>
#include <cmath>

#include "geardyn/error.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

const char* BacklashLaw::mode_name(int mode) {
  switch (mode) {
    case kDrive: return "drive";
    case kApart: return "apart";
    case kBack: return "back";
    default: return "?";
  }
}

BacklashLaw::BacklashLaw(double stiffness, double damping, double backlash, bool damping_in_clearance)
    : k_(stiffness), c_(damping), b_(0.5 * backlash), damp_apart_(damping_in_clearance) {
  if (!(std::isfinite(stiffness) && stiffness > 0.0)) throw InputError("backlash law: stiffness must be finite and > 0");
  if (!(std::isfinite(damping) && damping >= 0.0)) throw InputError("backlash law: damping must be finite and >= 0");
  if (!(std::isfinite(backlash) && backlash >= 0.0)) throw InputError("backlash law: backlash must be finite and >= 0");
}

double BacklashLaw::load(const ElementState& s) const {
  const double x = s.deflection, v = s.rate;
  switch (s.mode) {
    case kDrive: return k_ * (x - b_) + c_ * v;
    case kBack: return k_ * (x + b_) + c_ * v;
    default: return damp_apart_ ? c_ * v : 0.0;
  }
}

Tangent BacklashLaw::tangent(const ElementState& s) const {
  if (s.mode == kApart) return {0.0, damp_apart_ ? c_ : 0.0, 0.0};
  return {k_, c_, 0.0};
}

// At x = +b the teeth touch the drive flank with zero force (the "rest" initial state). The
// state's deflection comes from modal coordinates and may miss ±b by a rounding error: within the
// graze tolerance a flank counts as touched.
int BacklashLaw::initial_mode(const ElementState& s) const {
  if (s.deflection >= b_ - graze_tolerance()) return kDrive;
  if (s.deflection <= -b_ + graze_tolerance()) return kBack;
  return kApart;
}

double BacklashLaw::guard(int mode, int i, const ElementState& s) const {
  // drive: x − b; back: x + b; apart: guard 0 is x − b, guard 1 is x + b.
  const bool upper = mode == kDrive || (mode == kApart && i == 0);
  return upper ? s.deflection - b_ : s.deflection + b_;
}

double BacklashLaw::guard_rate(int, int, const ElementState& s) const { return s.rate; }

Crossing BacklashLaw::guard_direction(int mode, int i) const {
  if (mode == kDrive) return Crossing::Falling;
  if (mode == kBack) return Crossing::Rising;
  return i == 0 ? Crossing::Rising : Crossing::Falling;
}

int BacklashLaw::next_mode(int mode, int i) const {
  if (mode == kApart) return i == 0 ? kDrive : kBack;
  return kApart;
}

double BacklashLaw::jump(int from, int to, const ElementState& s) const {
  ElementState a = s, b = s;
  a.mode = from;
  b.mode = to;
  return load(b) - load(a);
}

// 1e-6 of the half clearance, and at least 1 fm: far below any tolerance a run can ask for.
ContactState parse_contact_state(const std::string& name) {
  if (name == "drive") return ContactState::Drive;
  if (name == "apart") return ContactState::Apart;
  throw InputError("--contact " + name + ": expected drive or apart");
}

Model with_contact_state(const Model& m, ContactState state) {
  Model out = m;
  for (Mesh& g : out.meshes) {
    const auto* bl = dynamic_cast<const BacklashLaw*>(g.law.get());
    if (!bl) continue;
    const LinearPart lin = bl->linear();
    if (state == ContactState::Drive) g.law = std::make_shared<LinearLaw>(lin.stiffness, lin.damping);
    else g.law = std::make_shared<LinearLaw>(0.0, bl->damping_in_clearance() ? lin.damping : 0.0);
  }
  return out;
}

bool has_backlash(const Model& m) {
  for (const Mesh& g : m.meshes)
    if (dynamic_cast<const BacklashLaw*>(g.law.get())) return true;
  return false;
}

ContactStats contact_stats(const Response& r, std::size_t element, double t0, double t1, bool last) {
  ContactStats c;
  if (element >= r.initial_modes.size() || !(t1 > t0)) return c;
  int mode = r.initial_modes[element];
  double t_prev = t0, apart = 0.0;
  for (const ModeEvent& e : r.events) {
    if (e.element != element) continue;
    if (e.t < t0) {
      mode = e.to;
      continue;
    }
    if (e.t > t1 || (e.t == t1 && !last)) break;
    if (mode == BacklashLaw::kApart) apart += e.t - t_prev;
    t_prev = e.t;
    if (e.graze) {
      ++c.grazes;
      continue;
    }
    ++c.events;
    if (e.from != BacklashLaw::kApart && e.to == BacklashLaw::kApart) ++c.separations;
    if (e.from == BacklashLaw::kApart && e.to != BacklashLaw::kApart) {
      ++c.impacts;
      if (e.to == BacklashLaw::kBack) ++c.back_side_impacts;
      c.max_impact_speed_m_s = std::max(c.max_impact_speed_m_s, std::abs(e.rate));
    }
    mode = e.to;
  }
  if (mode == BacklashLaw::kApart) apart += t1 - t_prev;
  c.time_fraction_apart = apart / (t1 - t0);
  return c;
}

double BacklashLaw::graze_tolerance() const { return std::max(1e-6 * b_, 1e-15); }

}  // namespace geardyn
