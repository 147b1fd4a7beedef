// geardyn — the torsional network model.
//
// Units: SI throughout (kg·m², N·m/rad, N·m·s/rad, N/m, N·s/m, N·m, m, s, rad, rad/s).
//
// Degrees of freedom: one absolute rotation angle θ_i [rad] per rotor, in the order the rotors are
// listed in the model file (Model::rotors). This order is the "dofs" order of every output.
//
// Sign convention (the seed paper's equations (27)): every rotor's positive rotation is its own
// driven direction. Elements connect rotors and each has a scalar deflection that is linear in θ:
//   shaft  a→b:          twist      φ = θ_a − θ_b                          [rad]
//   mesh   pinion→wheel: deflection δ = rb_p·θ_p − rb_w·θ_w                [m]
//   ground on rotor r:   twist      φ = θ_r                                [rad]
// and carries an elastic + viscous load  F = k·(deflection) + c·(deflection rate)  (shaft and ground:
// torque in N·m; mesh: force along the line of action in N). With the deflection written g·θ
// (g the element's "deflection row"), K = Σ k gᵀg and C = Σ c gᵀg.
//
// Worked example (the paper's traction pair): pinion z = 18, wheel z = 34, module 3 mm, α = 20°:
// rb_p = 18·3·cos20°/2 = 25.373 mm, rb_w = 47.927 mm. When the pinion turns +1 rad with the wheel
// held, δ = +25.373 mm (teeth pressed together: positive mesh force pushes the wheel forward). A
// rigid mesh (δ ≡ 0) turns the wheel +rb_p/rb_w = +18/34 = +0.5294 rad: both positive, unlike
// tools (e.g. Chrono's ChShaftsGear, ratio −0.5294) that measure both gears in one frame.
//
// External torques act on rotors; positive torque accelerates the rotor in its positive direction.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "geardyn/element_law.hpp"
#include "geardyn/settings.hpp"

namespace geardyn {

struct Rotor {
  std::string name;
  double inertia = 0.0;  ///< polar moment of inertia J, kg·m² (> 0)
};

struct Shaft {
  std::string name;
  std::size_t from = 0;    ///< rotor index a
  std::size_t to = 0;      ///< rotor index b
  double stiffness = 0.0;  ///< K, N·m/rad (> 0)
  double damping = 0.0;    ///< C, N·m·s/rad (≥ 0)
  LawPtr law = nullptr;    ///< element law (element_law.hpp); null = LinearLaw(stiffness, damping)
};

struct Mesh {
  std::string name;
  std::size_t pinion = 0;            ///< rotor index of the pinion (gear 1 of δ)
  std::size_t wheel = 0;             ///< rotor index of the wheel (gear 2 of δ)
  double base_radius_pinion = 0.0;   ///< rb_p, m (> 0)
  double base_radius_wheel = 0.0;    ///< rb_w, m (> 0)
  double stiffness = 0.0;            ///< Ka, N/m along the line of action (> 0)
  double damping = 0.0;              ///< Ca, N·s/m (≥ 0)
  LawPtr law = nullptr;              ///< element law; null = LinearLaw(stiffness, damping)
};

/// A spring/damper from a rotor to the fixed frame.
struct Ground {
  std::string name;        ///< defaults to the rotor's name
  std::size_t rotor = 0;
  double stiffness = 0.0;  ///< N·m/rad (≥ 0)
  double damping = 0.0;    ///< N·m·s/rad (≥ 0)
  LawPtr law = nullptr;    ///< element law; null = LinearLaw(stiffness, damping)
};

/// (time s, value) pairs, strictly increasing in time.
using TimeSeries = std::vector<std::pair<double, double>>;

/// An external torque on one rotor: the sum of every part that is given.
///   constant:  value                                        for all t ≥ 0
///   schedule:  piecewise constant; 0 before the first time, the last value after the last;
///              right-continuous (at a listed time the new value applies)
///   ramp:      piecewise linear between the listed points; 0 before the first time (a jump if
///              the first value is not 0), the last value after the last
///   harmonic:  amplitude·sin(2π·frequency·t + phase)        for all t ≥ 0
/// Several [[torque]] entries on one rotor add up.
struct TorqueLoad {
  std::size_t rotor = 0;
  double value = 0.0;         ///< N·m
  TimeSeries schedule;        ///< (s, N·m)
  TimeSeries ramp;            ///< (s, N·m)
  double amplitude = 0.0;     ///< N·m
  double frequency_hz = 0.0;  ///< Hz
  double phase = 0.0;         ///< rad
};

/// Where the damping matrix C comes from. By default (Model::damping_model null) C is the sum of
/// the element dampers, Σ c_e g_eᵀ g_e. A model-level damping model (damping.hpp: Rayleigh, modal
/// ratios, classical, hysteretic; or one written in code) replaces that sum in the equations of
/// motion; assemble() asks it, and nothing else builds C. It also says which damper each element
/// reports in its load k·δ + c·δ̇ (element_damping) and, for hysteretic damping, each element's
/// loss factor, from which the frequency response builds the complex stiffness (coordinates.hpp Ĥ).
struct Matrices;

class DampingModel {
 public:
  virtual ~DampingModel() = default;
  virtual std::string name() const = 0;
  /// One line for the tools' headers ("rayleigh: alpha = 1.96 1/s, beta = 5.69e-06 s"); default name().
  virtual std::string describe() const { return name(); }
  /// C (N·m·s/rad, symmetric, positive semi-definite) from the matrices of the elements as given:
  /// M (kg·m²), K (N·m/rad) and its factor Kf, and in place of C the sum of the element dampers
  /// (N·m·s/rad). Modes of (M, K) come from undamped_modes(given, …) (modal.hpp).
  virtual Eigen::MatrixXd damping_matrix(const Matrices& given) const = 0;
  /// The damper an element with stiffness k and damper c (its law's linear part) reports in its
  /// load (N·m·s/rad or N·s/m). Default: its own c.
  virtual double element_damping(double /*k*/, double c, const std::string& /*kind*/, const std::string& /*name*/) const {
    return c;
  }
  /// The element's loss factor η (frequency response: load k(1 + iη)·δ); default 0.
  virtual double element_loss_factor(const std::string& /*kind*/, const std::string& /*name*/) const { return 0.0; }
  /// True when C is the sum of the dampers element_damping attributes (hysteretic damping's
  /// equivalent viscous dampers): assemble() builds it so, and damping_matrix is not asked.
  /// (When any element has a loss factor, the frequency response uses the complex stiffness
  /// K + iH in place of iωC altogether: frf.hpp.)
  virtual bool element_dampers_only() const { return false; }
  /// True when C is diagonal in the undamped modes by construction (Rayleigh, modal ratios,
  /// classical): coordinates.cpp then keeps only the diagonal of ΦᵀCΦ, whose off-diagonal entries
  /// are round-off that a ~1e4 rad/s rigid-body rate would feed into the elastic modes.
  virtual bool diagonal_in_modes() const { return false; }
  /// False when C is built on the elastic modes only (C·φ_rigid = 0 by construction): its rigid-mode
  /// entries are then round-off and are dropped like the element dampers' (coordinates.cpp).
  virtual bool damps_rigid_modes() const { return true; }
  /// "" when the time-domain tools can use damping_matrix as it is, else why not (a hysteretic
  /// model without the frequency of its equivalent viscous dampers).
  virtual std::string time_domain_problem() const { return ""; }
};

struct Model {
  std::string name;
  std::string description;
  std::string source;  ///< file the model was read from ("" if built in code)
  std::vector<Rotor> rotors;
  std::vector<Shaft> shafts;
  std::vector<Mesh> meshes;
  std::vector<Ground> grounds;
  std::vector<TorqueLoad> torques;
  SimulationSettings simulation;
  /// null: C = the element dampers' sum (see DampingModel).
  std::shared_ptr<const DampingModel> damping_model;

  std::size_t dofs() const { return rotors.size(); }
  /// Index of the rotor called `name`, or throws InputError.
  std::size_t rotor_index(const std::string& name) const;
};

/// One element seen uniformly: deflection = g·θ, load = law(deflection, rate, t, …).
struct Element {
  enum class Kind { Shaft, Mesh, Ground };
  Kind kind = Kind::Shaft;
  std::string name;
  std::size_t index = 0;  ///< position within its kind's vector in Model
  Eigen::VectorXd g;      ///< deflection row (length dofs()), rad per rad or m per rad
  double stiffness = 0.0; ///< the law's linear part: builds K (N·m/rad or N/m)
  double damping = 0.0;   ///< the law's linear part: builds C (N·m·s/rad or N·s/m)
  LawPtr law;             ///< never null
  std::size_t reference_rotor = 0;  ///< whose absolute angle is the law's phase (mesh: pinion)
  double loss_factor = 0.0;         ///< η of hysteretic damping (frequency response only; damping.hpp)
  /// "shaft", "mesh" or "ground".
  const char* kind_name() const;
  /// "mesh 'main'", for messages.
  std::string label() const;
  /// True for shafts and meshes: they join two rotors, so a rigid-body mode deflects them by
  /// exactly nothing. A ground joins a rotor to the frame.
  bool internal() const { return kind != Kind::Ground; }
};

/// Shafts, then meshes, then grounds, in file order. Under a model-level damping model each
/// element's damper (and linear law) is the one the model attributes to it (element_damping).
std::vector<Element> elements(const Model& m);

struct Matrices {
  Eigen::MatrixXd M;  ///< kg·m²
  Eigen::MatrixXd C;  ///< N·m·s/rad
  Eigen::MatrixXd K;  ///< N·m/rad
  /// The stiffness factor, K = Kfᵀ Kf: one row √k_e·g_eᵀ for each element that carries stiffness
  /// (k_e > 0), in model order. Its rows' directions are the deflection matrix whose null space is
  /// the rigid-body modes (modal.hpp); its singular values in mass-weighted coordinates are the ω.
  Eigen::MatrixXd Kf;
};

/// M from the rotors, K from the laws' linear stiffness, C from the damping model (default: the
/// laws' linear damping). The one place the matrices are built.
Matrices assemble(const Model& m);

/// Checks indices, positivity, finiteness and connectivity (every rotor reachable from every other
/// through elements, the frame counting as one node). Throws InputError naming what is wrong.
void validate(const Model& m);

/// Damping from a ratio: shafts C = 2ξ·sqrt(K / (1/Ja + 1/Jb)); meshes
/// Ca = 2ξ·sqrt(Ka / (rb_p²/J_p + rb_w²/J_w)); grounds C = 2ξ·sqrt(K·J).
double shaft_damping_from_ratio(double ratio, double stiffness, double inertia_a, double inertia_b);
double mesh_damping_from_ratio(double ratio, double stiffness, double rb_p, double j_p, double rb_w,
                               double j_w);

/// The seed paper's mesh stiffness formula ("acta2022"), evaluated as the paper does: d1 in mm and
/// E in MPa give N/mm, returned here in N/m. The formula is not dimensionally homogeneous.
///   Ka = 4/3 · sqrt(i·d1·cos αt·tan αtp / (2(1+i)·cos β)) / ((1−ν1²)/E1 + (1−ν2²)/E2)
/// @param pitch_diameter_pinion  d1, m     @param ratio  i (as the paper: 1.8 for 34/18)
/// @param pressure_angle  αt, rad          @param operating_pressure_angle  αtp, rad
/// @param helix_angle  β, rad              @param e_pinion, e_wheel  Pa    @param nu_pinion, nu_wheel  1
double acta2022_mesh_stiffness(double pitch_diameter_pinion, double ratio, double pressure_angle,
                               double operating_pressure_angle, double helix_angle, double e_pinion,
                               double nu_pinion, double e_wheel, double nu_wheel);

}  // namespace geardyn
