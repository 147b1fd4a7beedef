// CVODE solver (cvode_solver.hpp) against independent oracles: closed forms, rigid-body mechanics,
// a quasi-static steady state, the energy balance, convergence, breakpoints between samples, and
// clean failures. Every oracle is derived here from the model's parameters (not from Coordinates),
// so a wrong stiffness or damping anywhere in the solver path makes it fail. Mutation check (done
// once by hand, see the issue-3 note): with the mesh stiffness halved or the mesh damping dropped
// inside the solver, every physics test below fails, except that the quasi-static test cannot see
// damping (in steady acceleration every deflection rate is 0, so no damper carries load).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "geardyn/cvode_solver.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// Tolerances (relative = max |error| over the grid / max |oracle|).
constexpr double kClosedFormRel = 1e-7;       // step response at rtol 1e-10
constexpr double kRigidRel = 1e-9;            // rigid-pair acceleration, force, deflection
constexpr double kQuasiStaticRel = 1e-9;      // issue 3: quasi-static start stays put
constexpr double kEnergyRel = 1e-6;           // issue 3: energy balance, relative to the work
constexpr double kPeakRel = 1e-8;             // located peak vs the closed-form peak
constexpr double kConvergenceSlack = 1.5;     // an rtol step may not raise the error by more
constexpr double kConvergenceFall = 1e4;      // error(rtol 1e-4) / error(rtol 1e-11) at least
constexpr double kConvergenceTightRel = 1e-8; // error at rtol 1e-11

// ---------------------------------------------------------------------------------------------
// Two rotors coupled by a damped mesh:
//
//     T →  [J1] pinion (rb1) ══ mesh k, c ══ (rb2) wheel [J2]
//
// δ = rb1 θ1 − rb2 θ2, F = k δ + c δ̇;  J1 θ̈1 = T − rb1 F,  J2 θ̈2 = rb2 F.
// Then μ δ̈ + c δ̇ + k δ = μ rb1 T / J1 with 1/μ = rb1²/J1 + rb2²/J2: a damped oscillator with
// ωn = √(k/μ), ζ = c / (2√(kμ)), static deflection δs = μ rb1 T / (J1 k). From rest:
//     δ(t) = δs [1 − e^{−ζωn t}(cos ωd t + ζ/√(1−ζ²) sin ωd t)],  δ̇ = δs ωn/√(1−ζ²) e^{−ζωn t} sin ωd t.
// Momentum: J1 θ̇1 + r J2 θ̇2 = T t (r = rb1/rb2), so θ̇1 = (T t + r J2 δ̇/rb2)/(J1 + r² J2) and
// θ̇2 = r θ̇1 − δ̇/rb2.
struct GearPair {
  double j1 = 1e-3, j2 = 5e-3;      // kg·m²
  double rb1 = 0.02, rb2 = 0.04;    // m
  double k = 1e8;                   // N/m
  double zeta = 0.05;               // mesh damping ratio
  double c() const { return mesh_damping_from_ratio(zeta, k, rb1, j1, rb2, j2); }
  double mu() const { return 1.0 / (rb1 * rb1 / j1 + rb2 * rb2 / j2); }

  Model model(double torque) const {
    Model m;
    m.name = "gear_pair";
    m.rotors = {{"pinion", j1}, {"wheel", j2}};
    m.meshes = {{"main", 0, 1, rb1, rb2, k, c()}};
    TorqueLoad t;
    t.rotor = 0;
    t.value = torque;
    m.torques = {t};
    return m;
  }

  struct State {
    double delta, delta_dot, force, omega1, omega2;
  };
  // Response to a torque step of size T applied at t = 0 (zero for t < 0).
  State step(double T, double t) const {
    if (t <= 0.0) return {0, 0, 0, 0, 0};
    const double m = mu(), wn = std::sqrt(k / m), z = c() / (2.0 * std::sqrt(k * m));
    const double wd = wn * std::sqrt(1.0 - z * z), ds = m * rb1 * T / (j1 * k), e = std::exp(-z * wn * t);
    State s;
    s.delta = ds * (1.0 - e * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t)));
    s.delta_dot = ds * wn / std::sqrt(1.0 - z * z) * e * std::sin(wd * t);
    s.force = k * s.delta + c() * s.delta_dot;
    const double r = rb1 / rb2;
    s.omega1 = (T * t + r * j2 * s.delta_dot / rb2) / (j1 + r * r * j2);
    s.omega2 = r * s.omega1 - s.delta_dot / rb2;
    return s;
  }
};

CvodeOptions options(double t_end, double dt, double rtol, double atol) {
  CvodeOptions o;
  o.t_end = t_end;
  o.dt = dt;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

double rel_max(const Eigen::VectorXd& a, const Eigen::VectorXd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

struct PairErrors {
  double force, delta, omega1, omega2;
  double worst() const { return std::max({force, delta, omega1, omega2}); }
};

PairErrors pair_errors(const GearPair& p, const Response& r, double T) {
  const Eigen::Index n = r.t.size();
  Eigen::VectorXd f(n), d(n), w1(n), w2(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = p.step(T, r.t[i]);
    f[i] = s.force;
    d[i] = s.delta;
    w1[i] = s.omega1;
    w2[i] = s.omega2;
  }
  return {rel_max(r.mesh_force.col(0), f), rel_max(r.mesh_deflection.col(0), d), rel_max(r.omega.col(0), w1),
          rel_max(r.omega.col(1), w2)};
}

TEST(CvodeSolver, DampedTwoRotorStepResponseMatchesClosedForm) {
  const GearPair p;
  const double T = 10.0;  // N·m
  const Model m = p.model(T);
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_cvode(m, co, options(0.02, 1e-5, 1e-10, 1e-14));
  const PairErrors e = pair_errors(p, r, T);
  EXPECT_LE(e.force, kClosedFormRel);
  EXPECT_LE(e.delta, kClosedFormRel);
  EXPECT_LE(e.omega1, kClosedFormRel);
  EXPECT_LE(e.omega2, kClosedFormRel);
  EXPECT_EQ(r.solver, "cvode");
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_EQ(r.stats.restarts, 0);
  EXPECT_GT(r.solve_seconds, 0.0);
}

TEST(CvodeSolver, EveryMethodOptionMatchesTheClosedForm) {
  const GearPair p;
  const double T = 10.0;
  const Model m = p.model(T);
  const Coordinates co = Coordinates::from_model(m);
  struct Case {
    const char* name;
    CvodeMethod method;
    int max_order;
    bool stab_lim_det, record_steps;
    double max_step;
  };
  const Case cases[] = {{"bdf", CvodeMethod::Bdf, 0, false, true, 0.0},
                        {"bdf stab_lim_det", CvodeMethod::Bdf, 0, true, true, 0.0},
                        {"bdf max_order 2", CvodeMethod::Bdf, 2, false, true, 0.0},
                        {"bdf auto max_step", CvodeMethod::Bdf, 0, false, true, -1.0},
                        {"bdf CV_NORMAL", CvodeMethod::Bdf, 0, false, false, 0.0},
                        {"adams", CvodeMethod::Adams, 0, false, true, 0.0}};
  for (const Case& c : cases) {
    CvodeOptions o = options(0.01, 1e-5, 1e-10, 1e-14);
    o.method = c.method;
    o.max_order = c.max_order;
    o.stab_lim_det = c.stab_lim_det;
    o.record_steps = c.record_steps;
    o.max_step = c.max_step;
    const Response r = solve_cvode(m, co, o);
    EXPECT_LE(pair_errors(p, r, T).worst(), 10 * kClosedFormRel) << c.name;
    EXPECT_EQ(r.extra_t.size() > 1, c.record_steps) << c.name;  // CV_NORMAL: only the t = 0 loads
  }
}

// A very stiff gear pair moves as one rigid body: θ̈1 = T / (J1 + J2 r²), r = rb1/rb2 (virtual work
// of the constraint rb1 θ1 = rb2 θ2). The wheel needs J2 θ̈2 = rb2 F, so F = J2 r T / (rb2 (J1 + J2 r²)),
// and the deflection carrying it is δ = F / k. The mesh transient (ωn ≈ 8.5e5 rad/s, ζ = 0.3) is gone
// long before the first check time.
TEST(CvodeSolver, RigidGearPairAcceleratesAsOneBody) {
  GearPair p;
  p.k = 1e12;
  p.zeta = 0.3;
  const double T = 5.0;
  const Model m = p.model(T);
  const Coordinates co = Coordinates::from_model(m);
  // The mesh coordinate is only ~5e-9 rad here (δ = F/k ≈ 1e-10 m), so atol must be far below it.
  const Response r = solve_cvode(m, co, options(0.05, 1e-4, 1e-10, 1e-19));
  const double r_ = p.rb1 / p.rb2, alpha = T / (p.j1 + p.j2 * r_ * r_);
  const double force = p.j2 * r_ * T / (p.rb2 * (p.j1 + p.j2 * r_ * r_));
  constexpr double kSettled = 1e-3;  // s, well after the mesh transient
  double e_w = 0, e_f = 0, e_d = 0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < kSettled) continue;
    e_w = std::max(e_w, std::abs(r.omega(i, 0) - alpha * r.t[i]) / (alpha * r.t[r.t.size() - 1]));
    e_f = std::max(e_f, std::abs(r.mesh_force(i, 0) - force) / force);
    e_d = std::max(e_d, std::abs(r.mesh_deflection(i, 0) - force / p.k) / (force / p.k));
  }
  EXPECT_LE(e_w, kRigidRel);
  EXPECT_LE(e_f, kRigidRel);
  EXPECT_LE(e_d, kRigidRel);
}

// Rigid-network oracle for any tree of shafts and meshes: unknowns θ̈ (rotors) and element loads F,
//     M θ̈ + Σ_e g_eᵀ F_e = u,   g_e θ̈ = 0  (no element deflects in steady rigid acceleration),
// with g_e the deflection row built here from the model (shaft: e_a − e_b; mesh: rb_p e_p − rb_w e_w).
Eigen::VectorXd rigid_loads(const Model& m, const Eigen::VectorXd& u) {
  const Eigen::Index n = static_cast<Eigen::Index>(m.rotors.size());
  const Eigen::Index ne = static_cast<Eigen::Index>(m.shafts.size() + m.meshes.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + ne, n + ne);
  for (Eigen::Index i = 0; i < n; ++i) A(i, i) = m.rotors[static_cast<std::size_t>(i)].inertia;
  Eigen::Index e = 0;
  auto put = [&](Eigen::RowVectorXd g) {
    A.block(0, n + e, n, 1) = g.transpose();
    A.block(n + e, 0, 1, n) = g;
    ++e;
  };
  for (const Shaft& s : m.shafts) {
    Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n);
    g[static_cast<Eigen::Index>(s.from)] = 1.0;
    g[static_cast<Eigen::Index>(s.to)] = -1.0;
    put(g);
  }
  for (const Mesh& me : m.meshes) {
    Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n);
    g[static_cast<Eigen::Index>(me.pinion)] = me.base_radius_pinion;
    g[static_cast<Eigen::Index>(me.wheel)] = -me.base_radius_wheel;
    put(g);
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + ne);
  b.head(n) = u;
  return A.fullPivLu().solve(b).tail(ne);  // shafts then meshes
}

// The paper model with constant loads, started quasi-static: it accelerates steadily from t = 0,
// so every element load equals the rigid-network value for the whole run, and the mesh deflection
// is that force over the mesh stiffness.
TEST(CvodeSolver, QuasiStaticStartOnThePaperModelStaysQuasiStatic) {
  Model m = load_model_file(kData + "/paper2022.toml");
  TorqueLoad tm, tl;
  tm.rotor = m.rotor_index("motor");
  tm.value = 75.0;
  tl.rotor = m.rotor_index("load");
  tl.value = -70.58756;
  m.torques = {tm, tl};
  m.simulation.initial_state = InitialState::QuasiStatic;
  const Coordinates co = Coordinates::from_model(m);
  CvodeOptions o = CvodeOptions::from_settings(m.simulation);
  const Response r = solve_cvode(m, co, o);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.dofs()));
  u[static_cast<Eigen::Index>(tm.rotor)] = tm.value;
  u[static_cast<Eigen::Index>(tl.rotor)] = tl.value;
  const Eigen::VectorXd qs = rigid_loads(m, u);
  const auto ns = static_cast<Eigen::Index>(m.shafts.size());
  for (Eigen::Index s = 0; s < ns; ++s)
    EXPECT_LE((r.shaft_torque.col(s).array() - qs[s]).abs().maxCoeff() / std::abs(qs[s]), kQuasiStaticRel) << s;
  const double fm = qs[ns];
  EXPECT_LE((r.mesh_force.col(0).array() - fm).abs().maxCoeff() / std::abs(fm), kQuasiStaticRel);
  const double dm = fm / m.meshes[0].stiffness;
  EXPECT_LE((r.mesh_deflection.col(0).array() - dm).abs().maxCoeff() / std::abs(dm), kQuasiStaticRel);
  EXPECT_EQ(r.t.size(), 80001);
}

// Energy balance on the paper model grounded at the load (a spring and damper to the frame, so no
// rigid-body mode and kinetic, strain and dissipated energies of similar size), constant torques
// from rest:  W(t) = ∫ u·θ̇ dt = ½ θ̇ᵀMθ̇ + Σ_e ½ k_e d_e² + Σ_e ∫ c_e ḋ_e² dt  at every time, each
// term computed here from the response's θ and θ̇ and the model's parameters (composite Simpson on
// a 1 µs grid: its error on the 8.3 kHz mesh mode is ~(ωh)⁴/180 ≈ 4e-8).
TEST(CvodeSolver, EnergyBalancePerElementOnAGroundedPaperModel) {
  Model m = load_model_file(kData + "/paper2022.toml");
  const std::size_t load = m.rotor_index("load");
  const double kg = 500.0;  // N·m/rad: lowest mode ≈ 18 Hz
  m.grounds = {{"road", load, kg, 2.0 * 0.05 * std::sqrt(kg * m.rotors[load].inertia)}};
  TorqueLoad tm, tl;
  tm.rotor = m.rotor_index("motor");
  tm.value = 75.0;
  tl.rotor = load;
  tl.value = -30.0;
  m.torques = {tm, tl};
  const Coordinates co = Coordinates::from_model(m);
  constexpr double kDt = 1e-6, kEnd = 0.2;  // s; 200000 intervals (even, for Simpson)
  const Response r = solve_cvode(m, co, options(kEnd, kDt, 1e-11, 1e-15));
  const Eigen::Index n = static_cast<Eigen::Index>(m.dofs()), N = r.t.size();
  ASSERT_EQ((N - 1) % 2, 0);
  // Deflection rows, from the model.
  std::vector<Eigen::RowVectorXd> g;
  std::vector<double> k, c;
  std::vector<std::string> name;
  for (const Shaft& s : m.shafts) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
    row[static_cast<Eigen::Index>(s.from)] = 1;
    row[static_cast<Eigen::Index>(s.to)] = -1;
    g.push_back(row), k.push_back(s.stiffness), c.push_back(s.damping), name.push_back("shaft " + s.name);
  }
  for (const Mesh& me : m.meshes) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
    row[static_cast<Eigen::Index>(me.pinion)] = me.base_radius_pinion;
    row[static_cast<Eigen::Index>(me.wheel)] = -me.base_radius_wheel;
    g.push_back(row), k.push_back(me.stiffness), c.push_back(me.damping), name.push_back("mesh " + me.name);
  }
  for (const Ground& gr : m.grounds) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
    row[static_cast<Eigen::Index>(gr.rotor)] = 1;
    g.push_back(row), k.push_back(gr.stiffness), c.push_back(gr.damping), name.push_back("ground " + gr.name);
  }
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  u[static_cast<Eigen::Index>(tm.rotor)] = tm.value;
  u[static_cast<Eigen::Index>(tl.rotor)] += tl.value;
  const std::size_t ne = g.size();
  auto simpson = [&](auto&& f) {
    double s = f(0) + f(N - 1);
    for (Eigen::Index i = 1; i < N - 1; ++i) s += (i % 2 ? 4.0 : 2.0) * f(i);
    return s * kDt / 3.0;
  };
  const double work = simpson([&](Eigen::Index i) { return u.dot(r.omega.row(i).transpose()); });
  const Eigen::VectorXd wend = r.omega.row(N - 1).transpose(), thend = r.theta.row(N - 1).transpose();
  double kinetic = 0;
  for (Eigen::Index i = 0; i < n; ++i) kinetic += 0.5 * m.rotors[static_cast<std::size_t>(i)].inertia * wend[i] * wend[i];
  double total = kinetic;
  for (std::size_t e = 0; e < ne; ++e) {
    // The mesh deflection from absolute angles loses ~3 digits to cancellation; take the solver's
    // (it is G q from elastic coordinates; its rate still comes from the speeds below).
    const double d = name[e].rfind("mesh", 0) == 0 ? r.mesh_deflection(N - 1, 0) : g[e].dot(thend);
    const double strain = 0.5 * k[e] * d * d;
    const double diss = simpson([&](Eigen::Index i) {
      const double v = g[e].dot(r.omega.row(i).transpose());
      return c[e] * v * v;
    });
    EXPECT_GT(diss, 3e-5 * work) << name[e] << ": every damper must take part";
    std::printf("[ measured ] %-12s strain %.6e J  dissipated %.6e J\n", name[e].c_str(), strain, diss);
    total += strain + diss;
  }
  std::printf("[ measured ] work %.9e J, kinetic %.6e J, balance error %.2e relative\n", work, kinetic,
              std::abs(total - work) / work);
  EXPECT_LE(std::abs(total - work) / work, kEnergyRel);
}

TEST(CvodeSolver, ErrorFallsAsRtolTightensFrom1e4To1e11) {
  const GearPair p;
  const double T = 10.0;
  const Model m = p.model(T);
  const Coordinates co = Coordinates::from_model(m);
  const double rtols[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-11};
  constexpr double kAtolPerRtol = 1e-4;  // rad: the mesh coordinate is ~1e-4 rad here
  std::vector<double> err;
  for (double rtol : rtols) {
    const Response r = solve_cvode(m, co, options(0.02, 1e-5, rtol, rtol * kAtolPerRtol));
    err.push_back(pair_errors(p, r, T).worst());
    std::printf("[ measured ] rtol %.0e: %ld steps, worst relative error %.2e\n", rtol, r.stats.steps, err.back());
  }
  for (std::size_t i = 1; i < err.size(); ++i) EXPECT_LT(err[i], kConvergenceSlack * err[i - 1]) << rtols[i];
  EXPECT_GE(err.front() / err.back(), kConvergenceFall);
  EXPECT_LE(err.back(), kConvergenceTightRel);
}

// Torque 10 N·m, then −4 N·m from tb (not on the 1 ms grid). By linearity the response is the step
// response to 10 plus the step response to −14 delayed by tb. CVODE must stop exactly at tb.
TEST(CvodeSolver, BreakpointBetweenOutputTimesIsHitExactly) {
  const GearPair p;
  Model m = p.model(0.0);
  constexpr double kTb = 0.0123456789;  // s
  m.torques[0].schedule = {{0.0, 10.0}, {kTb, -4.0}};
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_cvode(m, co, options(0.03, 1e-3, 1e-11, 1e-15));
  EXPECT_EQ(r.breakpoints, std::vector<double>{kTb});
  EXPECT_EQ(r.stats.stop_times, std::vector<double>{kTb});
  EXPECT_EQ(r.stats.restarts, 1);
  EXPECT_NE(std::find(r.extra_t.begin(), r.extra_t.end(), kTb), r.extra_t.end());
  Eigen::VectorXd f(r.t.size()), w(r.t.size());
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const auto a = p.step(10.0, r.t[i]), b = p.step(-14.0, r.t[i] - kTb);
    f[i] = a.force + b.force;
    w[i] = a.omega1 + b.omega1;
  }
  EXPECT_LE(rel_max(r.mesh_force.col(0), f), kClosedFormRel);
  EXPECT_LE(rel_max(r.omega.col(0), w), kClosedFormRel);
}

// The first overshoot of the mesh force (t ≈ π/ωd ≈ 0.37 ms) falls between 1 ms samples; the extra
// samples must contain it. Closed-form peak: dense scan plus golden-section refinement.
TEST(CvodeSolver, PeakBetweenSamplesIsLocated) {
  const GearPair p;
  const double T = 10.0;
  const Model m = p.model(T);
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_cvode(m, co, options(0.01, 1e-3, 1e-11, 1e-15));
  double t_best = 0, f_best = -1e300;
  for (double t = 0; t < 2e-3; t += 1e-7)
    if (p.step(T, t).force > f_best) f_best = p.step(T, t).force, t_best = t;
  double a = t_best - 1e-7, b = t_best + 1e-7;
  for (int i = 0; i < 100; ++i) {
    const double c1 = b - 0.618 * (b - a), c2 = a + 0.618 * (b - a);
    (p.step(T, c1).force > p.step(T, c2).force ? b : a) = (p.step(T, c1).force > p.step(T, c2).force ? c2 : c1);
  }
  const double true_peak = p.step(T, 0.5 * (a + b)).force;
  double found = r.mesh_force.col(0).maxCoeff();
  const double on_grid = found;
  const std::size_t F = m.shafts.size();  // mesh column in extra_loads
  for (std::size_t i = 0; i < r.extra_t.size(); ++i) found = std::max(found, r.extra_load(i, F));
  EXPECT_LT(on_grid, 0.99 * true_peak);  // the grid alone misses it
  EXPECT_LE(std::abs(found - true_peak) / true_peak, kPeakRel);
}

TEST(CvodeSolver, MaxStepsExceededIsACleanSolverError) {
  const GearPair p;
  const Model m = p.model(10.0);
  const Coordinates co = Coordinates::from_model(m);
  for (bool record : {true, false}) {
    CvodeOptions o = options(0.01, 1e-3, 1e-10, 1e-14);
    o.max_steps = 10;
    o.record_steps = record;
    try {
      solve_cvode(m, co, o);
      ADD_FAILURE() << "no exception";
    } catch (const SolverError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("CVode"), std::string::npos) << msg;
      EXPECT_NE(msg.find("CV_TOO_MUCH_WORK"), std::string::npos) << msg;
      EXPECT_NE(msg.find("max_steps"), std::string::npos) << msg;
      EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
    }
  }
}

TEST(CvodeSolver, WallClockBudgetIsEnforced) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  CvodeOptions o = CvodeOptions::from_settings(m.simulation);
  o.wall_budget = 1e-3;
  EXPECT_THROW(solve_cvode(m, co, o), SolverError);
}

TEST(CvodeSolver, InvalidOptionsAreInputErrors) {
  const GearPair p;
  const Model m = p.model(10.0);
  const Coordinates co = Coordinates::from_model(m);
  auto bad = [&](auto&& change) {
    CvodeOptions o = options(0.01, 1e-3, 1e-10, 1e-14);
    change(o);
    EXPECT_THROW(solve_cvode(m, co, o), InputError);
  };
  bad([](CvodeOptions& o) { o.rtol = 0; });
  bad([](CvodeOptions& o) { o.rtol = 1; });
  bad([](CvodeOptions& o) { o.atol = -1; });
  bad([](CvodeOptions& o) { o.t_end = 0; });
  bad([](CvodeOptions& o) { o.dt = 1; });
  bad([](CvodeOptions& o) { o.max_order = 6; });
  bad([](CvodeOptions& o) { o.max_steps = 0; });
  bad([](CvodeOptions& o) { o.wall_budget = -1; });
  EXPECT_THROW(parse_cvode_method("rk4"), InputError);
  EXPECT_EQ(parse_cvode_method("adams"), CvodeMethod::Adams);
}

TEST(CvodeSolver, AbsoluteToleranceMapsOntoRatesByModeFrequency) {
  const GearPair p;
  const Model m = p.model(10.0);
  const Coordinates co = Coordinates::from_model(m);  // modes: rigid, mesh
  const std::vector<double> a = cvode_absolute_tolerances(co, 1e-12);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0], 1e-12);
  EXPECT_EQ(a[1], 1e-12);
  EXPECT_DOUBLE_EQ(a[3], 1e-12 * co.omega[1]);  // elastic: atol·ω
  EXPECT_DOUBLE_EQ(a[2], 1e-12 * co.omega[1]);  // rigid: atol·(lowest elastic ω)
}

// On the paper model the BDF4/5 stability band of the mesh mode (8.3 kHz, ζ = 0.1) starts at
// h|λ| ≈ 0.86; the automatic cap is 0.9 of that. BDF1/2 need none.
TEST(CvodeSolver, AutomaticStepCapFollowsTheMeshModeStabilityLimit) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  const double cap = cvode_auto_max_step(co, 0);
  const double w_mesh = co.omega[co.omega.size() - 1];
  EXPECT_GT(cap * w_mesh, 0.7);
  EXPECT_LT(cap * w_mesh, 0.8);
  EXPECT_EQ(cvode_auto_max_step(co, 2), 0.0);
}

// [simulation] max_step = "auto" reaches CVODE: at a loose tolerance the capped run has (almost)
// no error-test failures and follows the tolerance, the uncapped one keeps stepping into the mesh
// mode's BDF4/5 instability band (cvode_solver.hpp). The exact solver is the oracle.
TEST(CvodeSolver, StepCapFromTheModelFileRemovesTheErrorTestFailures) {
  auto run = [](const char* max_step) {
    const Model m = load_model_file(kData + "/paper2022.toml",
                                    {parse_override("simulation.rtol=1e-6"),
                                     parse_override("simulation.atol=1e-11"), parse_override(std::string("simulation.max_step=") + max_step)});
    const Coordinates co = Coordinates::from_model(m);
    const Response r = solve_cvode(m, co);
    const double err = compare_responses(r, solve_exact(m, co)).mesh_force.relative();
    std::printf("[ measured ] max_step = %s: %ld steps, %ld error-test failures, mesh-force error %.2e\n", max_step,
                r.stats.steps, r.stats.err_test_fails, err);
    return std::make_pair(r.stats.err_test_fails, err);
  };
  const auto [fails_free, err_free] = run("0");
  const auto [fails_cap, err_cap] = run("auto");
  EXPECT_GT(fails_free, 100);  // measured 614 (atol 1e-11), and 1 with the cap
  EXPECT_LT(fails_cap * 20, fails_free);
  EXPECT_LT(err_cap, err_free);
}

TEST(CvodeSolver, AReusedWorkspaceGivesTheSameResultsAsFreshOnes) {
  // A sweep re-initialises one workspace per thread (CVodeReInit). Every run must be independent of
  // what the workspace solved before: different tolerances, damping, method and a failed run.
  const Model base = load_model_file(kData + "/paper2022.toml", {parse_override("simulation.t_end=0.3"),
                                                                 parse_override("simulation.dt=1e-3")});
  Model soft = base;
  soft.meshes[0].damping *= 0.3;
  const Coordinates cb = Coordinates::from_model(base), cs = Coordinates::from_model(soft);
  CvodeOptions tight = CvodeOptions::from_settings(base.simulation), loose = tight, adams = tight, broken = tight;
  loose.rtol = 1e-6;
  adams.method = CvodeMethod::Adams;
  broken.max_steps = 10;
  CvodeWorkspace ws;
  const Response first = solve_cvode(base, cb, tight, ws);
  const Response l = solve_cvode(base, cb, loose, ws);
  EXPECT_THROW(solve_cvode(base, cb, broken, ws), SolverError);
  const Response s = solve_cvode(soft, cs, tight, ws);
  const Response a = solve_cvode(base, cb, adams, ws);
  const Response again = solve_cvode(base, cb, tight, ws);
  EXPECT_EQ(ws.solves(), 6);
  EXPECT_EQ(again.mesh_force, first.mesh_force);  // bit for bit
  EXPECT_EQ(again.omega, first.omega);
  EXPECT_EQ(again.stats.steps, first.stats.steps);
  EXPECT_EQ(l.mesh_force, solve_cvode(base, cb, loose).mesh_force);
  EXPECT_EQ(s.mesh_force, solve_cvode(soft, cs, tight).mesh_force);
  EXPECT_EQ(a.mesh_force, solve_cvode(base, cb, adams).mesh_force);
  EXPECT_NE(s.mesh_force, first.mesh_force);
}

}  // namespace
}  // namespace geardyn
