// geardyn — gear backlash: the dead-zone mesh law with tooth separation and back-flank impacts.
//
// The relative displacement along the line of action is the dynamic transmission error
//     x = δ = rb_p θ_p − rb_w θ_w     (m; the next issue subtracts a static transmission error)
// and b = backlash / 2 is half the total clearance. Contact is decided by displacement only
// (Kahraman & Singh 1990):
//     drive flank   x >  b:   F = k (x − b) + c ẋ
//     apart        |x| ≤ b:   F = c ẋ if damping_in_clearance, else 0
//     back flank    x < −b:   F = k (x + b) + c ẋ
// Same k and c on both flanks. With damping_in_clearance = false (the default; Modelica's
// ElastoBacklash2) the force jumps by c·ẋ where contact begins or ends, and just before a
// separation the damper may pull (F < 0 on the drive flank while x is still > b). With true
// (Kahraman–Singh) the vector field is continuous.
//
// The law's modes are the contact states, in this order: kDrive (contact +1), kApart (0), kBack
// (−1). Guards: drive: x − b falling → apart; apart: x − b rising → drive, x + b falling → back;
// back: x + b rising → apart. The guard rate ẋ lets a solver catch two crossings inside one step
// (element_law.hpp). The linear part (k, c) is the drive-flank law: M, C, K and the modes are
// those of full contact, as the linear model's. backlash = 0 reproduces the linear law.
#pragma once

#include <string>
#include <vector>

#include "geardyn/element_law.hpp"

namespace geardyn {

class BacklashLaw final : public ElementLaw {
 public:
  enum Mode : int { kDrive = 0, kApart = 1, kBack = 2 };
  /// Contact value of a mode: +1 drive flank, 0 apart, −1 back flank.
  static int contact(int mode) { return mode == kDrive ? 1 : mode == kApart ? 0 : -1; }
  /// "drive", "apart" or "back".
  static const char* mode_name(int mode);

  /// stiffness k (N/m > 0), damping c (N·s/m ≥ 0), backlash 2b (m ≥ 0).
  BacklashLaw(double stiffness, double damping, double backlash, bool damping_in_clearance);

  std::string name() const override { return "backlash"; }
  LinearPart linear() const override { return {k_, c_}; }
  double backlash() const { return 2.0 * b_; }
  double half_backlash() const { return b_; }
  bool damping_in_clearance() const { return damp_apart_; }

  double load(const ElementState& s) const override;
  Tangent tangent(const ElementState& s) const override;

  int mode_count() const override { return 3; }
  int initial_mode(const ElementState& s) const override;
  int guard_count(int mode) const override { return mode == kApart ? 2 : 1; }
  double guard(int mode, int i, const ElementState& s) const override;
  double guard_rate(int mode, int i, const ElementState& s) const override;
  Crossing guard_direction(int mode, int i) const override;
  int next_mode(int mode, int i) const override;
  double jump(int from, int to, const ElementState& s) const override;
  bool linear_in_mode() const override { return true; }
  /// ±b: the drive flank for a load ≥ 0, the back flank for a negative one.
  double contact_deflection(double load) const override { return load < 0.0 ? -b_ : b_; }
  double graze_tolerance() const override;
  std::string mode_label(int mode) const override { return mode_name(mode); }

  /// One column, "contact" (+1, 0, −1): CSV mesh_contact_NAME.
  std::vector<OutputColumn> output_columns() const override { return {{"contact", ""}}; }
  void outputs(const ElementState& s, double* out) const override { out[0] = contact(s.mode); }

 private:
  double k_, c_, b_;
  bool damp_apart_;
};

struct Response;
struct Model;

/// A contact state of every backlash mesh at once, for linear analyses (modes, FRF).
enum class ContactState { Drive, Apart };
/// "drive" or "apart" → ContactState; InputError otherwise.
ContactState parse_contact_state(const std::string& name);
/// m with every backlash mesh replaced by the linear law of one contact state: drive — the law's
/// linear part (k, c; the back flank has the same law); apart — no stiffness, and the damper c
/// only if damping_in_clearance. Other elements unchanged. The apart model has one more rigid-body
/// mode per separated mesh that cut the network in two.
Model with_contact_state(const Model& m, ContactState state);
/// True if m has a backlash mesh.
bool has_backlash(const Model& m);

/// Contact statistics of one backlash mesh over [t0, t1), from a response's initial modes and
/// events (Response::events): a separation is contact (±1) → apart; an impact apart → contact
/// (either flank); a back-side impact apart → back flank.
struct ContactStats {
  long separations = 0;
  long impacts = 0;
  long back_side_impacts = 0;
  long events = 0;                     ///< every mode switch
  long grazes = 0;
  double time_fraction_apart = 0.0;    ///< share of [t0, t1) with the teeth apart
  double max_impact_speed_m_s = 0.0;   ///< largest |ẋ| at an impact, m/s
};

/// `element` is the mesh's row of Coordinates::elems; events at t1 count only when t1 is the end
/// of the run (last = true).
ContactStats contact_stats(const Response& r, std::size_t element, double t0, double t1, bool last);

}  // namespace geardyn
