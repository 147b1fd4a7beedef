// Unit parsing: every unit the model-file contract lists, converted to SI by hand-computed factors.
#include "geardyn/units.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

constexpr double kRel = 1e-15;  // conversions are a product of exact-ish decimal factors

struct Case {
  const char* text;
  Quantity q;
  double si;
};

class UnitConversion : public ::testing::TestWithParam<Case> {};

// A case's test name: its text and quantity, letters and digits kept, each other run an
// underscore ("804.57 kg*mm^2" as inertia: 804_57_kg_mm_2_as_moment_of_inertia).
std::string case_name(const ::testing::TestParamInfo<Case>& i) {
  std::string name;
  for (char c : std::string(i.param.text) + " as " + quantity_name(i.param.q)) {
    if (std::isalnum(static_cast<unsigned char>(c))) name += c;
    else if (!name.empty() && name.back() != '_') name += '_';
  }
  return name;
}

TEST_P(UnitConversion, ConvertsToSi) {
  const Case& c = GetParam();
  EXPECT_NEAR(parse_quantity(c.text, c.q), c.si, kRel * std::abs(c.si) + 1e-300) << c.text;
}

INSTANTIATE_TEST_SUITE_P(
    AllListedUnits, UnitConversion,
    ::testing::Values(Case{"2 m", Quantity::Length, 2.0}, Case{"14 mm", Quantity::Length, 0.014},
                      Case{"3 cm", Quantity::Length, 0.03}, Case{"1.5 kg*m^2", Quantity::Inertia, 1.5},
                      Case{"804.57 kg*mm^2", Quantity::Inertia, 804.57e-6},
                      Case{"10 g*cm^2", Quantity::Inertia, 10 * 1e-3 * 1e-4}, Case{"75 N*m", Quantity::Torque, 75.0},
                      Case{"75000 N*mm", Quantity::Torque, 75.0},
                      Case{"763.7 N*m/rad", Quantity::TorsionalStiffness, 763.7},
                      Case{"763337.925 N*mm/rad", Quantity::TorsionalStiffness, 763.337925},
                      Case{"3e8 N/m", Quantity::LinearStiffness, 3e8},
                      Case{"374753.76 N/mm", Quantity::LinearStiffness, 374753760.0},
                      Case{"0.08 N*m*s/rad", Quantity::TorsionalDamping, 0.08},
                      Case{"80 N*mm*s/rad", Quantity::TorsionalDamping, 0.08},
                      Case{"1436.9 N*s/m", Quantity::LinearDamping, 1436.9},
                      Case{"1.4369 N*s/mm", Quantity::LinearDamping, 1436.9}, Case{"5 Pa", Quantity::Pressure, 5.0},
                      Case{"81000 MPa", Quantity::Pressure, 81e9}, Case{"210 GPa", Quantity::Pressure, 210e9},
                      Case{"180 deg", Quantity::Angle, kPi}, Case{"0.5 rad", Quantity::Angle, 0.5},
                      Case{"8 s", Quantity::Time, 8.0}, Case{"0.1 ms", Quantity::Time, 1e-4},
                      Case{"50 Hz", Quantity::Frequency, 50.0}, Case{"100 rad/s", Quantity::Frequency, 100.0 / (2 * kPi)},
                      Case{"100 rad/s", Quantity::AngularVelocity, 100.0},
                      Case{"60 rpm", Quantity::AngularVelocity, 2 * kPi}, Case{"1 Hz", Quantity::AngularVelocity, 2 * kPi},
                      Case{"7", Quantity::TorsionalStiffness, 7.0}, Case{"  -3.5e2   N*m ", Quantity::Torque, -350.0},
                      Case{"2 1/s", Quantity::Frequency, 2.0}),
    case_name);

TEST(Units, RadiansCountAsADimension) {
  // A torsional stiffness needs /rad: a torque is the wrong dimension.
  EXPECT_THROW(parse_quantity("5 N*m", Quantity::TorsionalStiffness), InputError);
  EXPECT_THROW(parse_quantity("5 N*m/rad", Quantity::Torque), InputError);
  EXPECT_THROW(parse_quantity("5 N*m*s", Quantity::TorsionalDamping), InputError);
}

TEST(Units, WrongDimensionMessageNamesBoth) {
  try {
    parse_quantity("14 kg", Quantity::Length);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'kg'"), std::string::npos) << m;
    EXPECT_NE(m.find("length"), std::string::npos) << m;
  }
}

TEST(Units, RejectsMalformedUnknownAndNonFinite) {
  for (const char* bad : {"mm", "", "5 furlong", "5 N*", "5 N//m", "5 N/m/s", "5 N^", "inf N", "nan", "1e999 m", "5 *m"})
    EXPECT_THROW(parse_quantity(bad, Quantity::Length), InputError) << bad;
}

TEST(Units, PowersAndDenominators) {
  const Unit u = parse_unit("N*mm*s/rad");
  EXPECT_NEAR(u.scale, 1e-3, 1e-18);
  EXPECT_EQ(u.dim, dimension_of(Quantity::TorsionalDamping));
  EXPECT_EQ(parse_unit("kg*m^2/s^2").dim, dimension_of(Quantity::Torque));
  EXPECT_NEAR(parse_unit("g*cm^2").scale, 1e-7, 1e-22);
}

}  // namespace
}  // namespace geardyn
