// The contact hooks of element laws (element_law.hpp) and what is built on them: a model held in
// one contact state (contact_state.hpp), a response's contact statistics and event log
// (response.hpp). A law defined here, not a GearMeshLaw, declares contact: everything must go
// through the hooks, none through the concrete mesh law.
#include "geardyn/contact_state.hpp"

#include <gtest/gtest.h>

#include <string>

#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/model.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

constexpr double kK = 2.0e8;   // N/m
constexpr double kC = 800.0;   // N·s/m

// A contact law whose modes number the contact differently from GearMeshLaw's: 0 apart, 1 drive
// flank, 2 back flank. Held in a state it becomes LinearLaw(k, c) (drive), LinearLaw(0, c/2) (apart).
class ToyContactLaw final : public ElementLaw {
 public:
  std::string name() const override { return "test_contact"; }
  LinearPart linear() const override { return {kK, kC}; }
  double load(const ElementState& s) const override { return LinearLaw::load({kK, kC}, s.deflection, s.rate); }
  Tangent tangent(const ElementState&) const override { return {kK, kC, 0.0}; }
  bool has_contact() const override { return true; }
  bool has_clearance() const override { return true; }
  int contact_of(int mode) const override { return mode == 0 ? 0 : mode == 1 ? 1 : -1; }
  LawPtr linear_law_in(ContactState state) const override {
    return state == ContactState::Apart ? std::make_shared<LinearLaw>(0.0, kC / 2) : std::make_shared<LinearLaw>(kK, kC);
  }
};

Model with_toy_mesh() {
  Model m = load_model_file(kData + "/paper2022.toml");
  m.meshes.at(0).law = std::make_shared<ToyContactLaw>();
  return m;
}

TEST(ContactState, AsksEachContactLawForItsLinearLaw) {
  const Model linear = load_model_file(kData + "/paper2022.toml");
  EXPECT_FALSE(has_mesh_law(linear));
  EXPECT_FALSE(has_backlash(linear));
  EXPECT_EQ(with_contact_state(linear, ContactState::Apart).meshes[0].law, linear.meshes[0].law);  // kept

  const Model m = with_toy_mesh();
  EXPECT_TRUE(has_mesh_law(m));
  EXPECT_TRUE(has_backlash(m));
  const Model apart = with_contact_state(m, ContactState::Apart);
  ASSERT_TRUE(apart.meshes[0].law);
  EXPECT_TRUE(apart.meshes[0].law->is_linear());
  EXPECT_EQ(apart.meshes[0].law->linear().stiffness, 0.0);
  EXPECT_EQ(apart.meshes[0].law->linear().damping, kC / 2);
  EXPECT_EQ(apart.shafts[0].law, m.shafts[0].law);  // other elements unchanged
  try {
    with_contact_state(m, ContactState::Single);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--contact single: mesh 'main' has no rectangular stiffness variation");
  }
  EXPECT_THROW(parse_contact_state("touching"), InputError);
}

// GearMeshLaw's linear law per state: drive k_m, c; apart 0 (and no damper unless
// damping_in_clearance); double/single the rectangular levels k_m (1 + ε(2 − c_r)) and
// k_m (1 − ε(c_r − 1)): with k_m = 1e8 N/m, ε = 0.2, c_r = 1.6 → 1.08e8 and 0.88e8 N/m.
TEST(ContactState, GearMeshLawHeldInEachState) {
  MeshLawSpec sp;
  sp.stiffness = 1e8;
  sp.damping = 500.0;
  sp.clearance = true;
  sp.backlash = 100e-6;
  sp.phase = MeshLawSpec::Phase::Frequency;
  sp.mesh_frequency_hz = 1000.0;
  sp.variation = MeshLawSpec::Stiffness::Rectangular;
  sp.contact_ratio = 1.6;
  sp.amplitude = 0.2;
  const GearMeshLaw law(sp);
  EXPECT_TRUE(law.has_contact());
  EXPECT_TRUE(law.has_clearance());
  EXPECT_TRUE(law.has_stiffness_states());
  constexpr double kTol_N_m = 1e-6;
  EXPECT_EQ(law.linear_law_in(ContactState::Drive)->linear().stiffness, 1e8);
  EXPECT_EQ(law.linear_law_in(ContactState::Drive)->linear().damping, 500.0);
  EXPECT_EQ(law.linear_law_in(ContactState::Apart)->linear().stiffness, 0.0);
  EXPECT_EQ(law.linear_law_in(ContactState::Apart)->linear().damping, 0.0);
  EXPECT_NEAR(law.linear_law_in(ContactState::Double)->linear().stiffness, 1.08e8, kTol_N_m);
  EXPECT_NEAR(law.linear_law_in(ContactState::Single)->linear().stiffness, 0.88e8, kTol_N_m);
  EXPECT_EQ(law.contact_of(GearMeshLaw::kBack), -1);

  const GearMeshLaw in_clearance(1e8, 500.0, 100e-6, true), no_clearance(1e8, 500.0, 0.0, false);
  EXPECT_EQ(in_clearance.linear_law_in(ContactState::Apart)->linear().damping, 500.0);
  EXPECT_FALSE(in_clearance.has_stiffness_states());
  EXPECT_EQ(LinearLaw(1.0, 0.0).linear_law_in(ContactState::Apart), nullptr);
  EXPECT_FALSE(LinearLaw(1.0, 0.0).has_contact());
}

// A hand-written event history of the toy mesh on [0, 1) s: separation at 0.1, back-flank impact
// at 0.3 (ẋ = 2.5 m/s), separation at 0.5, drive-flank impact at 0.6 (ẋ = −3 m/s), a graze at
// 0.8. Apart 0.1–0.3 and 0.5–0.6: time fraction 0.3.
TEST(ContactStats, ReadTheLawsContactOfEachMode) {
  const Model m = with_toy_mesh();
  const Coordinates co = Coordinates::from_model(m);
  const std::size_t e = co.mesh_rows.at(0);
  Response r;
  r.initial_modes.assign(co.elems.size(), 0);
  r.initial_modes[e] = 1;  // drive flank
  auto ev = [&](double t, int from, int to, double rate, bool graze = false) {
    r.events.push_back({t, e, from, to, 0.0, rate, graze, 0.0});  // t, element, from, to, x, ẋ, graze, guard
  };
  ev(0.1, 1, 0, -1.0);
  ev(0.3, 0, 2, 2.5);
  ev(0.5, 2, 0, 1.0);
  ev(0.6, 0, 1, -3.0);
  ev(0.8, 1, 1, 0.0, true);
  const ContactStats c = contact_stats(co, r, e, 0.0, 1.0, true);
  EXPECT_EQ(c.separations, 2);
  EXPECT_EQ(c.impacts, 2);
  EXPECT_EQ(c.back_side_impacts, 1);
  EXPECT_EQ(c.events, 4);
  EXPECT_EQ(c.grazes, 1);
  EXPECT_EQ(c.stiffness_switches, 0);
  EXPECT_NEAR(c.time_fraction_apart, 0.3, 1e-12);
  EXPECT_EQ(c.max_impact_speed_m_s, 3.0);

  const EventTable t = event_table(co, r);
  ASSERT_EQ(t.rows.size(), 5u);
  EXPECT_FALSE(t.has_states);
  const int from[] = {1, 0, -1, 0, 1}, to[] = {0, -1, 0, 1, 1};
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.rows[i].element, "mesh_main") << i;
    EXPECT_EQ(t.rows[i].from, from[i]) << i;
    EXPECT_EQ(t.rows[i].to, to[i]) << i;
  }
}

}  // namespace
}  // namespace geardyn
