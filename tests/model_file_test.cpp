// TOML model files: derivations, overrides and every validation path (message names file:line and key).
#include "geardyn/model_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geardyn/error.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

const char* kBase = R"(
[model]
name = "t"
[[rotor]]
name = "a"
inertia = "1 kg*m^2"
[[rotor]]
name = "b"
inertia = 2.0
[[shaft]]
name = "s"
from = "a"
to = "b"
stiffness = "100 N*m/rad"
damping_ratio = 0.01
)";

std::string error_of(const std::string& text, const std::vector<Override>& o = {}) {
  try {
    load_model_string(text, "f.toml", o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ModelFile, ReadsUnitsAndDerivesDamping) {
  const Model m = load_model_string(kBase, "f.toml");
  EXPECT_EQ(m.name, "t");
  EXPECT_EQ(m.rotors[1].inertia, 2.0);
  EXPECT_EQ(m.shafts[0].stiffness, 100.0);
  EXPECT_NEAR(m.shafts[0].damping, 2 * 0.01 * std::sqrt(100.0 / (1.0 + 0.5)), 1e-15);
}

TEST(ModelFile, MaxStepTakesATimeOrAuto) {
  EXPECT_EQ(load_model_string(kBase, "f.toml").simulation.max_step, 0.0);  // default: no limit
  EXPECT_DOUBLE_EQ(load_model_string(std::string(kBase) + "[simulation]\nmax_step = \"20 us\"\n", "f.toml").simulation.max_step, 2e-5);
  EXPECT_LT(load_model_string(std::string(kBase) + "[simulation]\nmax_step = \"auto\"\n", "f.toml").simulation.max_step, 0.0);
  EXPECT_LT(load_model_string(kBase, "f.toml", {parse_override("simulation.max_step=auto")}).simulation.max_step, 0.0);
}

TEST(ModelFile, ShaftFromGeometry) {
  const Model m = load_model_string(std::string(kBase).replace(std::string(kBase).find("stiffness = \"100 N*m/rad\""),
                                                               25, "diameter = \"14 mm\"\nlength = \"400 mm\"\nshear_modulus = \"81 GPa\""),
                                    "f.toml");
  EXPECT_NEAR(m.shafts[0].stiffness, 81e9 * kPi * std::pow(0.014, 4) / 32 / 0.4, 1e-9);
}

TEST(ModelFile, MeshFromTeethAndStiffnessModel) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  EXPECT_NEAR(m.meshes[0].base_radius_pinion, 18 * 0.003 * std::cos(20 * kPi / 180) / 2, 1e-15);
  EXPECT_NEAR(m.meshes[0].base_radius_wheel, 34 * 0.003 * std::cos(20 * kPi / 180) / 2, 1e-15);
  EXPECT_EQ(m.torques.size(), 2u);
  EXPECT_EQ(m.torques[0].schedule.size(), 3u);
  EXPECT_EQ(m.torques[0].schedule[1].first, 2.0);
  EXPECT_EQ(m.torques[1].value, -70.58756);
  EXPECT_EQ(m.simulation.dt, 1e-4);
}

TEST(ModelFile, SetOverridesOneElementOrAll) {
  const std::string p = kData + "/paper2022.toml";
  const Model base = load_model_file(p);
  const Model one = load_model_file(p, {parse_override("mesh.main.damping_ratio=0.05")});
  EXPECT_NEAR(one.meshes[0].damping, base.meshes[0].damping / 2, 1e-12);
  const Model all = load_model_file(p, {parse_override("shaft.*.damping_ratio=0.003")});
  EXPECT_NEAR(all.shafts[0].damping, base.shafts[0].damping / 2, 1e-15);
  EXPECT_NEAR(all.shafts[1].damping, base.shafts[1].damping / 2, 1e-15);
  // A derived value set directly replaces its derivation.
  const Model k = load_model_file(p, {parse_override("shaft.I.stiffness=5 N*mm/rad")});
  EXPECT_EQ(k.shafts[0].stiffness, 5e-3);
  const Model d = load_model_file(p, {parse_override("shaft.I.diameter=28 mm")});
  EXPECT_NEAR(d.shafts[0].stiffness, 16 * base.shafts[0].stiffness, 1e-9);
  const Model r = load_model_file(p, {parse_override("rotor.load.inertia=1 kg*m^2"), parse_override("simulation.t_end=2 s"),
                                      parse_override("torque.1.value=-10"), parse_override("mesh.main.stiffness=1e9"),
                                      parse_override("simulation.initial_state=quasi-static")});
  EXPECT_EQ(r.rotors[3].inertia, 1.0);
  EXPECT_EQ(r.simulation.t_end, 2.0);
  EXPECT_EQ(r.torques[1].value, -10.0);
  EXPECT_EQ(r.meshes[0].stiffness, 1e9);
  EXPECT_EQ(r.simulation.initial_state, InitialState::QuasiStatic);
  const Model sp = load_model_file(p, {parse_override("simulation.initial_speed.motor=100 rpm")});
  EXPECT_NEAR(sp.simulation.initial_speed.at("motor"), 100 * 2 * kPi / 60, 1e-12);
  const Model arr = load_model_file(p, {parse_override("torque.0.schedule=[[0, 10], [1, 0]]")});
  EXPECT_EQ(arr.torques[0].schedule.size(), 2u);
  // An array element by its 0-based position: the schedule's second point's torque.
  const Model el = load_model_file(p, {parse_override("torque.0.schedule.1.1=12 N*m")});
  ASSERT_EQ(el.torques[0].schedule.size(), base.torques[0].schedule.size());
  EXPECT_EQ(el.torques[0].schedule[1].second, 12.0);
  EXPECT_EQ(el.torques[0].schedule[0], base.torques[0].schedule[0]);
}

TEST(ModelFile, SetErrorsNameTheOption) {
  const std::string p = kData + "/paper2022.toml";
  auto err = [&](const std::string& s) {
    try {
      load_model_file(p, {parse_override(s)});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(err("shaft.III.stiffness=1").find("no shaft named 'III'"), std::string::npos);
  EXPECT_NE(err("gear.main.stiffness=1").find("unknown kind 'gear'"), std::string::npos);
  EXPECT_NE(err("torque.7.value=1").find("no torque number 7"), std::string::npos);
  EXPECT_NE(err("ground.*.stiffness=1").find("no ground"), std::string::npos);
  EXPECT_NE(err("shaft.I.stifness=1").find("--set shaft.I.stifness=1: unknown key 'shaft.I.stifness' (did you mean 'stiffness'?)"),
            std::string::npos) << err("shaft.I.stifness=1");
  EXPECT_NE(err("shaft.I.stiffness=5 N*m").find("--set shaft.I.stiffness=5 N*m: shaft.I.stiffness = \"5 N*m\""),
            std::string::npos) << err("shaft.I.stiffness=5 N*m");
  EXPECT_NE(err("torque.0.schedule.9.1=1").find("position 9 is past the end of an array of"), std::string::npos);
  EXPECT_NE(err("torque.0.schedule.x.1=1").find("'x' must be a 0-based position"), std::string::npos);
  EXPECT_NE(err("torque.0.schedule.0.1.2=1").find("'1' is not a table or array"), std::string::npos) << err("torque.0.schedule.0.1.2=1");
  EXPECT_THROW(parse_override("novalue"), InputError);
  EXPECT_THROW(parse_override("=3"), InputError);
}

struct BadCase {
  const char* what;
  std::string text;
  const char* expect;  // substring of the message
};

std::string with(const std::string& extra) { return std::string(kBase) + extra; }
std::string replace(std::string s, const std::string& a, const std::string& b) {
  s.replace(s.find(a), a.size(), b);
  return s;
}

TEST(ModelFile, EveryValidationErrorNamesFileLineAndKey) {
  const std::vector<BadCase> cases = {
      {"syntax", "[[rotor]\nname=1", "f.toml:1: TOML syntax error"},
      {"unknown table", with("[extra]\nx = 1\n"), "unknown key 'extra'"},
      {"unknown key", replace(kBase, "damping_ratio", "damping_ration"), "f.toml:15: unknown key 'shaft.s.damping_ration' (did you mean 'damping_ratio'?)"},
      {"missing inertia", replace(kBase, "inertia = 2.0", ""), "rotor.b.inertia = (missing)"},
      {"wrong unit", replace(kBase, "\"100 N*m/rad\"", "\"100 N*m\""), "f.toml:14: shaft.s.stiffness = \"100 N*m\": unit 'N*m'"},
      {"unknown unit", replace(kBase, "\"1 kg*m^2\"", "\"1 kg*ft^2\""), "f.toml:6: rotor.a.inertia = \"1 kg*ft^2\": unknown unit 'ft'"},
      {"negative inertia", replace(kBase, "inertia = 2.0", "inertia = -2.0"), "f.toml:9: rotor.b.inertia = -2: must be > 0"},
      {"zero inertia", replace(kBase, "inertia = 2.0", "inertia = 0"), "rotor.b.inertia = 0: must be > 0"},
      {"nan", replace(kBase, "inertia = 2.0", "inertia = nan"), "rotor.b.inertia = nan: must be finite"},
      {"inf", replace(kBase, "inertia = 2.0", "inertia = inf"), "must be finite"},
      {"string not number", replace(kBase, "inertia = 2.0", "inertia = \"two\""), "is not a number"},
      {"boolean", replace(kBase, "inertia = 2.0", "inertia = true"), "expected a number"},
      {"duplicate rotor", replace(kBase, "name = \"b\"", "name = \"a\""), "f.toml:8: rotor[1].name = \"a\": duplicate rotor name"},
      {"unknown rotor", replace(kBase, "to = \"b\"", "to = \"c\""), "f.toml:13: shaft.s.to = \"c\": no rotor named 'c' (rotors: a, b)"},
      {"shaft to itself", replace(kBase, "to = \"b\"", "to = \"a\""), "a shaft must connect two different rotors"},
      {"both stiffness and geometry", with("diameter = 0.01\n"), "give either stiffness or (diameter, length, shear_modulus)"},
      {"no stiffness", replace(kBase, "stiffness = \"100 N*m/rad\"", ""), "shaft.s.stiffness = (missing)"},
      {"damping and ratio", with("damping = 0.1\n"), "give either damping or damping_ratio"},
      {"negative ratio", replace(kBase, "damping_ratio = 0.01", "damping_ratio = -0.01"), "must be >= 0"},
      {"disconnected", with("[[rotor]]\nname = \"c\"\ninertia = 1\n"), "f.toml: rotor 'c' is not connected"},
      {"mesh to itself", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"a\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness = 1e8\n"),
       "a mesh must connect two different rotors"},
      {"mesh no radius", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nstiffness = 1e8\n"), "mesh.g.base_radius_pinion = (missing)"},
      {"mesh no pressure angle", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nteeth_pinion = 10\nteeth_wheel = 20\nmodule = \"2 mm\"\nstiffness = 1e8\n"),
       "tooth geometry needs the pressure angle"},
      {"fractional teeth", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nteeth_pinion = 10.5\nteeth_wheel = 20\nmodule = \"2 mm\"\npressure_angle = \"20 deg\"\nstiffness = 1e8\n"),
       "mesh.g.teeth_pinion = 10.5: expected an integer"},
      {"unknown stiffness model", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness_model = \"iso\"\n"),
       "unknown model (known: acta2022)"},
      {"stiffness-model key with direct stiffness", with("[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness = 1e8\nratio = 2\n"),
       "only used with stiffness_model"},
      {"torque unknown rotor", with("[[torque]]\nrotor = \"z\"\nvalue = 1\n"), "torque.0.rotor = \"z\": no rotor named 'z'"},
      {"torque nothing", with("[[torque]]\nrotor = \"a\"\n"), "torque.0.value = (missing)"},
      {"schedule unsorted", with("[[torque]]\nrotor = \"a\"\nschedule = [[1, 5], [0.5, 0]]\n"), "times must be strictly increasing"},
      {"schedule duplicate", with("[[torque]]\nrotor = \"a\"\nschedule = [[1, 5], [1, 0]]\n"), "times must be strictly increasing"},
      {"schedule negative time", with("[[torque]]\nrotor = \"a\"\nschedule = [[-1, 5]]\n"), "is negative"},
      {"schedule not pairs", with("[[torque]]\nrotor = \"a\"\nschedule = [1, 5]\n"), "is not a [time, torque] pair"},
      {"schedule wrong unit", with("[[torque]]\nrotor = \"a\"\nschedule = [[\"1 m\", 5]]\n"), "torque.0.schedule[0][0] = \"1 m\": unit 'm' is m, but a time needs s"},
      {"harmonic no frequency", with("[[torque]]\nrotor = \"a\"\namplitude = 1\n"), "torque.0.frequency = (missing)"},
      {"t_end zero", with("[simulation]\nt_end = 0\n"), "simulation.t_end = 0: must be > 0"},
      {"dt > t_end", with("[simulation]\nt_end = 1\ndt = 2\n"), "must not exceed t_end"},
      {"rtol >= 1", with("[simulation]\nrtol = 1\n"), "simulation.rtol = 1: must be in [1e-14, 1)"},
      {"rtol <= 0", with("[simulation]\nrtol = -1e-6\n"), "simulation.rtol = -1e-06: must be in"},
      {"atol", with("[simulation]\natol = 0\n"), "simulation.atol = 0: must be in (0, 1) rad"},
      {"too many samples", with("[simulation]\nt_end = 100\ndt = 1e-9\n"), "more than simulation.max_samples"},
      {"bad method", with("[simulation]\nmethod = \"rk4\"\n"), "unknown method"},
      {"max_step negative", with("[simulation]\nmax_step = -1e-5\n"), "simulation.max_step = -1e-05: must be >= 0"},
      {"max_step word", with("[simulation]\nmax_step = \"fast\"\n"), "simulation.max_step = \"fast\": expected a time (e.g. \"20 us\"), 0 (no limit) or \"auto\""},
      {"max_step unit", with("[simulation]\nmax_step = \"20 mm\"\n"), "simulation.max_step = \"20 mm\": unit 'mm'"},
      {"max_step above t_end", with("[simulation]\nt_end = 1\nmax_step = 2\n"), "simulation.max_step = 2: must not exceed t_end = 1 s"},
      {"bad initial state", with("[simulation]\ninitial_state = \"moving\"\n"), "must be \"rest\", \"quasi-static\" or \"deflections\""},
      {"initial speed unknown rotor", with("[simulation.initial_speed]\nx = 1\n"), "no rotor named 'x'"},
      {"ground twice", with("[[ground]]\nrotor = \"a\"\nstiffness = 1\n[[ground]]\nrotor = \"a\"\nstiffness = 2\n"), "already has a [[ground]]"},
      {"ground nothing", with("[[ground]]\nrotor = \"a\"\n"), "a ground needs stiffness or damping > 0"},
      {"rotor not array", "rotor = 5\n", "f.toml:1: 'rotor' must be written as [[rotor]] tables"},
      {"no rotors", "[model]\nname = \"x\"\n", "no [[rotor]]"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(c.text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.what << ": got \"" << msg << "\"";
    EXPECT_EQ(msg.find('\n'), std::string::npos) << c.what << ": message is not one line";
  }
}

TEST(ModelFile, MissingEmptyOrDirectoryFiles) {
  EXPECT_THROW(load_model_file("/nonexistent/x.toml"), InputError);
  EXPECT_THROW(load_model_file(kData), InputError);
}

}  // namespace
}  // namespace geardyn

namespace geardyn {
namespace {

// A law the test registers: model files name it with `law` and give its numbers in
// `law_parameters` (SI); the reader hands it the element's linear part as the file gives it.
class ScaledLaw final : public ElementLaw {
 public:
  ScaledLaw(LinearPart lin, double factor) : lin_(lin), factor_(factor) {}
  std::string name() const override { return "test_scaled"; }
  LinearPart linear() const override { return lin_; }
  double load(const ElementState& s) const override { return factor_ * LinearLaw::load(lin_, s.deflection, s.rate); }
  Tangent tangent(const ElementState&) const override { return {factor_ * lin_.stiffness, factor_ * lin_.damping, 0.0}; }
  double factor() const { return factor_; }

 private:
  LinearPart lin_;
  double factor_;
};

TEST(ModelFile, AnElementNamesARegisteredLawWithItsParameters) {
  register_element_law("test_scaled", [](const LawArgs& a) -> LawPtr {
    const auto f = a.parameters.find("factor");
    if (f == a.parameters.end()) throw InputError(a.element + ": law 'test_scaled' needs law_parameters.factor");
    return std::make_shared<ScaledLaw>(a.linear, f->second);
  });
  const Model m = load_model_string(std::string(kBase) + "law = \"test_scaled\"\nlaw_parameters = { factor = 2.5 }\n", "f.toml");
  ASSERT_TRUE(m.shafts[0].law);
  EXPECT_EQ(m.shafts[0].law->name(), "test_scaled");
  EXPECT_EQ(dynamic_cast<const ScaledLaw&>(*m.shafts[0].law).factor(), 2.5);
  EXPECT_EQ(m.shafts[0].law->linear().stiffness, 100.0);
  EXPECT_EQ(m.shafts[0].law->linear().damping, m.shafts[0].damping);
  // Without `law` an element is linear (no law object: LinearLaw of its stiffness and damping).
  EXPECT_FALSE(load_model_string(kBase, "f.toml").shafts[0].law);
  // By --set too.
  EXPECT_EQ(load_model_string(kBase, "f.toml", {parse_override("shaft.s.law=linear")}).shafts[0].law->name(), "linear");

  const std::string unknown = error_of(std::string(kBase) + "law = \"nope\"\n");
  EXPECT_EQ(unknown.rfind("f.toml:16: shaft.s.law = \"nope\": shaft 's': unknown element law 'nope' (known: ", 0), 0u) << unknown;
  const std::string missing = error_of(std::string(kBase) + "law = \"test_scaled\"\n");
  EXPECT_NE(missing.find("needs law_parameters.factor"), std::string::npos) << missing;
  const std::string orphan = error_of(std::string(kBase) + "law_parameters = { factor = 2 }\n");
  EXPECT_NE(orphan.find("shaft.s.law_parameters = "), std::string::npos) << orphan;
  EXPECT_NE(orphan.find("given without a law"), std::string::npos) << orphan;
  const std::string text = error_of(std::string(kBase) + "law = \"test_scaled\"\nlaw_parameters = { factor = \"x\" }\n");
  EXPECT_NE(text.find("expected a finite number (SI)"), std::string::npos) << text;
}

// The mesh keys build the law "gear_mesh" through the law registry (the reader never names
// GearMeshLaw): the same law as law = "gear_mesh" with those keys' values (SI) as its parameters.
TEST(ModelFile, MeshKeysNameTheGearMeshLawOfTheRegistry) {
  const std::string mesh = std::string(kBase) +
                           "[[rotor]]\nname = \"c\"\ninertia = 3.0\n"
                           "[[mesh]]\nname = \"g\"\npinion = \"b\"\nwheel = \"c\"\nbase_radius_pinion = 0.05\n"
                           "base_radius_wheel = 0.1\nstiffness = 1e8\ndamping = 100\n";
  const std::vector<std::string> names = element_law_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "gear_mesh"), names.end());
  const Model keys = load_model_string(mesh + "backlash = \"100 um\"\ndamping_in_clearance = true\nmesh_phase = \"frequency\"\n"
                                              "mesh_frequency = 500\n[mesh.transmission_error]\nharmonics = [[1, 2e-6, 0.5], [3, 1e-6, 0]]\n",
                                       "f.toml");
  const Model named = load_model_string(mesh + "law = \"gear_mesh\"\nlaw_parameters = { backlash = 1e-4, damping_in_clearance = 1, "
                                               "mesh_frequency = 500, \"transmission_error.harmonics.0.n\" = 1, "
                                               "\"transmission_error.harmonics.0.amplitude\" = 2e-6, "
                                               "\"transmission_error.harmonics.0.phase\" = 0.5, \"transmission_error.harmonics.1.n\" = 3, "
                                               "\"transmission_error.harmonics.1.amplitude\" = 1e-6, "
                                               "\"transmission_error.harmonics.1.phase\" = 0 }\n",
                                        "f.toml");
  for (const Model* m : {&keys, &named}) {
    const auto* law = dynamic_cast<const GearMeshLaw*>(m->meshes.at(0).law.get());
    ASSERT_TRUE(law) << m->meshes.at(0).law->name();
    EXPECT_DOUBLE_EQ(law->backlash(), 1e-4);
    EXPECT_TRUE(law->damping_in_clearance());
    EXPECT_EQ(law->spec().phase, MeshLawSpec::Phase::Frequency);
    EXPECT_EQ(law->spec().mesh_frequency_hz, 500.0);
    ASSERT_EQ(law->spec().transmission_error.size(), 2u);
    EXPECT_EQ(law->spec().transmission_error[1].n, 3);
    EXPECT_EQ(law->spec().transmission_error[0].phase, 0.5);
    EXPECT_EQ(law->linear().stiffness, 1e8);
  }
  const std::string bogus = error_of(mesh + "law = \"gear_mesh\"\nlaw_parameters = { backlash = 1e-4, bogus = 1 }\n");
  EXPECT_EQ(bogus, "f.toml:27: mesh.g.law = \"gear_mesh\": mesh 'g': law 'gear_mesh' takes no parameter 'bogus'") << bogus;
}

}  // namespace
}  // namespace geardyn
