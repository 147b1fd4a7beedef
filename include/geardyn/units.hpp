// geardyn — physical units for model files.
//
// SI is used everywhere inside geardyn. Model files may give a quantity either as a bare number
// (taken as SI; for frequencies, Hz) or as a string "value unit", e.g. "14 mm", "804.57 kg*mm^2",
// "763.7 N*m/rad", "20 deg". A unit expression is a product of symbols with optional integer powers,
// separated by '*' and '/', e.g. "N*mm*s/rad", "kg*m^2", "g*cm^2". Everything after a '/' is in the
// denominator ("N*m*s/rad" = N·m·s·rad⁻¹).
//
// The angle (rad) counts as a dimension: a torsional stiffness is N·m/rad, so "5 N*m" is rejected
// where a stiffness is expected.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>

namespace geardyn {

inline constexpr double kPi = 3.141592653589793238462643383279502884;
inline constexpr double kTwoPi = 2.0 * kPi;
/// A quiet NaN: an undefined value (JSON null, an empty CSV field).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Exponents of mass (kg), length (m), time (s) and plane angle (rad).
struct Dimension {
  std::array<int, 4> exp{0, 0, 0, 0};
  bool operator==(const Dimension& o) const { return exp == o.exp; }
  bool operator!=(const Dimension& o) const { return exp != o.exp; }
};

/// A parsed unit expression: multiply a value in this unit by `scale` to get SI.
struct Unit {
  double scale = 1.0;
  Dimension dim;
};

/// The kinds of quantity a model file contains, each with its SI dimension and SI unit name.
enum class Quantity {
  Dimensionless,
  Length,               // m
  Inertia,              // kg·m²
  Torque,               // N·m
  TorsionalStiffness,   // N·m/rad
  TorsionalDamping,     // N·m·s/rad
  LinearStiffness,      // N/m
  LinearDamping,        // N·s/m
  Pressure,             // Pa (moduli)
  Angle,                // rad
  Time,                 // s
  Frequency,            // Hz; "rad/s" and "rpm" are converted to Hz
  AngularVelocity,      // rad/s; "Hz" (rev/s) and "rpm" are converted to rad/s
  Velocity,             // m/s
  InverseTime,          // 1/s (a rate constant such as Rayleigh's alpha; not a frequency: "rad/s" is refused)
};

Dimension dimension_of(Quantity q);
/// SI unit name as printed in messages, e.g. "N*m/rad".
std::string si_unit_name(Quantity q);
/// Human name, e.g. "torsional stiffness".
std::string quantity_name(Quantity q);

/// Parses a unit expression ("N*mm/rad"). Throws InputError (message without location) if unknown.
Unit parse_unit(std::string_view expr);

/// Parses "value unit" (or a bare number string) into SI for quantity q.
/// Throws InputError with a message (without file/line; the caller adds them) when the number is
/// malformed, the unit is unknown, or its dimension does not match q.
double parse_quantity(std::string_view text, Quantity q);

}  // namespace geardyn
