#include "geardyn/units.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

// Dimension exponents: {kg, m, s, rad}.
constexpr Dimension dim(int kg, int m, int s, int rad) { return Dimension{{kg, m, s, rad}}; }

struct Symbol {
  const char* name;
  double scale;
  Dimension dim;
};

// Every unit symbol geardyn understands. Prefixed forms are listed explicitly (no generic prefix
// rule): "mm" is a millimetre, never a milli-metre-squared ambiguity.
const Symbol kSymbols[] = {
    {"m", 1.0, dim(0, 1, 0, 0)},         {"mm", 1e-3, dim(0, 1, 0, 0)},
    {"cm", 1e-2, dim(0, 1, 0, 0)},       {"um", 1e-6, dim(0, 1, 0, 0)},
    {"km", 1e3, dim(0, 1, 0, 0)},        {"kg", 1.0, dim(1, 0, 0, 0)},
    {"g", 1e-3, dim(1, 0, 0, 0)},        {"t", 1e3, dim(1, 0, 0, 0)},
    {"s", 1.0, dim(0, 0, 1, 0)},         {"ms", 1e-3, dim(0, 0, 1, 0)},
    {"us", 1e-6, dim(0, 0, 1, 0)},       {"min", 60.0, dim(0, 0, 1, 0)},
    {"h", 3600.0, dim(0, 0, 1, 0)},      {"N", 1.0, dim(1, 1, -2, 0)},
    {"kN", 1e3, dim(1, 1, -2, 0)},       {"MN", 1e6, dim(1, 1, -2, 0)},
    {"Pa", 1.0, dim(1, -1, -2, 0)},      {"kPa", 1e3, dim(1, -1, -2, 0)},
    {"MPa", 1e6, dim(1, -1, -2, 0)},     {"GPa", 1e9, dim(1, -1, -2, 0)},
    {"rad", 1.0, dim(0, 0, 0, 1)},       {"deg", kPi / 180.0, dim(0, 0, 0, 1)},
    {"rev", 2.0 * kPi, dim(0, 0, 0, 1)}, {"Hz", 1.0, dim(0, 0, -1, 0)},
    {"kHz", 1e3, dim(0, 0, -1, 0)},      {"rpm", 2.0 * kPi / 60.0, dim(0, 0, -1, 1)},
    {"J", 1.0, dim(1, 2, -2, 0)},        {"W", 1.0, dim(1, 2, -3, 0)},
};

bool is_unit_char(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string dimension_text(const Dimension& d) {
  static const char* names[] = {"kg", "m", "s", "rad"};
  std::string num, den;
  for (int i = 0; i < 4; ++i) {
    int e = d.exp[static_cast<std::size_t>(i)];
    if (e == 0) continue;
    std::string& t = e > 0 ? num : den;
    if (!t.empty()) t += "*";
    t += names[i];
    if (std::abs(e) != 1) t += "^" + std::to_string(std::abs(e));
  }
  if (num.empty() && den.empty()) return "1 (dimensionless)";
  if (num.empty()) num = "1";
  return den.empty() ? num : num + "/" + den;
}

}  // namespace

Dimension dimension_of(Quantity q) {
  switch (q) {
    case Quantity::Dimensionless: return dim(0, 0, 0, 0);
    case Quantity::Length: return dim(0, 1, 0, 0);
    case Quantity::Inertia: return dim(1, 2, 0, 0);
    case Quantity::Torque: return dim(1, 2, -2, 0);
    case Quantity::TorsionalStiffness: return dim(1, 2, -2, -1);
    case Quantity::TorsionalDamping: return dim(1, 2, -1, -1);
    case Quantity::LinearStiffness: return dim(1, 0, -2, 0);
    case Quantity::LinearDamping: return dim(1, 0, -1, 0);
    case Quantity::Pressure: return dim(1, -1, -2, 0);
    case Quantity::Angle: return dim(0, 0, 0, 1);
    case Quantity::Time: return dim(0, 0, 1, 0);
    case Quantity::Frequency: return dim(0, 0, -1, 0);
    case Quantity::AngularVelocity: return dim(0, 0, -1, 1);
    case Quantity::Velocity: return dim(0, 1, -1, 0);
    case Quantity::InverseTime: return dim(0, 0, -1, 0);
  }
  return dim(0, 0, 0, 0);
}

std::string si_unit_name(Quantity q) {
  switch (q) {
    case Quantity::Dimensionless: return "1";
    case Quantity::Length: return "m";
    case Quantity::Inertia: return "kg*m^2";
    case Quantity::Torque: return "N*m";
    case Quantity::TorsionalStiffness: return "N*m/rad";
    case Quantity::TorsionalDamping: return "N*m*s/rad";
    case Quantity::LinearStiffness: return "N/m";
    case Quantity::LinearDamping: return "N*s/m";
    case Quantity::Pressure: return "Pa";
    case Quantity::Angle: return "rad";
    case Quantity::Time: return "s";
    case Quantity::Frequency: return "Hz";
    case Quantity::AngularVelocity: return "rad/s";
    case Quantity::Velocity: return "m/s";
    case Quantity::InverseTime: return "1/s";
  }
  return "?";
}

std::string quantity_name(Quantity q) {
  switch (q) {
    case Quantity::Dimensionless: return "dimensionless number";
    case Quantity::Length: return "length";
    case Quantity::Inertia: return "moment of inertia";
    case Quantity::Torque: return "torque";
    case Quantity::TorsionalStiffness: return "torsional stiffness";
    case Quantity::TorsionalDamping: return "torsional damping";
    case Quantity::LinearStiffness: return "linear stiffness";
    case Quantity::LinearDamping: return "linear damping";
    case Quantity::Pressure: return "pressure or modulus";
    case Quantity::Angle: return "angle";
    case Quantity::Time: return "time";
    case Quantity::Frequency: return "frequency";
    case Quantity::AngularVelocity: return "angular velocity";
    case Quantity::Velocity: return "velocity";
    case Quantity::InverseTime: return "rate constant";
  }
  return "quantity";
}

Unit parse_unit(std::string_view expr_in) {
  const std::string expr = trim(expr_in);
  if (expr.empty()) throw InputError("empty unit");
  Unit u;
  int sign = +1;  // +1 numerator, -1 after a '/'
  std::size_t i = 0;
  bool expect_symbol = true;
  while (i < expr.size()) {
    char c = expr[i];
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (expect_symbol) {
      std::size_t b = i;
      while (i < expr.size() && is_unit_char(expr[i])) ++i;
      if (b == i) {
        if (c == '1' && sign == +1 && (i + 1 < expr.size()) && expr[i + 1] == '/') { ++i; expect_symbol = false; continue; }
        throw InputError("malformed unit '" + expr + "'");
      }
      const std::string name = expr.substr(b, i - b);
      const Symbol* sym = nullptr;
      for (const auto& s : kSymbols)
        if (name == s.name) { sym = &s; break; }
      if (!sym) throw InputError("unknown unit '" + name + "' in '" + expr + "'");
      int power = 1;
      if (i < expr.size() && expr[i] == '^') {
        ++i;
        std::size_t pb = i;
        if (i < expr.size() && (expr[i] == '-' || expr[i] == '+')) ++i;
        while (i < expr.size() && std::isdigit(static_cast<unsigned char>(expr[i]))) ++i;
        const std::string p = expr.substr(pb, i - pb);
        if (p.empty() || p == "-" || p == "+" || p.size() > 3) throw InputError("malformed power in unit '" + expr + "'");
        power = std::stoi(p);
      }
      const int e = sign * power;
      u.scale *= std::pow(sym->scale, e);
      for (std::size_t k = 0; k < 4; ++k) u.dim.exp[k] += e * sym->dim.exp[k];
      expect_symbol = false;
    } else {
      if (c == '/') {
        if (sign == -1) throw InputError("unit '" + expr + "' has two '/': write the denominator as a*b");
        sign = -1;
      } else if (c != '*') {
        throw InputError("malformed unit '" + expr + "'");
      }
      ++i;
      expect_symbol = true;
    }
  }
  if (expect_symbol) throw InputError("malformed unit '" + expr + "'");
  // Large powers ("g^622", found by fuzz/fuzz_units) under- or overflow the scale to 0 or inf.
  if (!(std::isfinite(u.scale) && u.scale > 0.0)) throw InputError("unit '" + expr + "' is out of range");
  return u;
}

double parse_quantity(std::string_view text_in, Quantity q) {
  const std::string text = trim(text_in);
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) throw InputError("'" + text + "' is not a number with a unit (expected e.g. \"1.5 " + si_unit_name(q) + "\")");
  // strtod accepts "inf" and "nan": reject them like any non-finite value.
  if (!std::isfinite(v)) throw InputError("'" + text + "' is not a finite number");
  const std::string rest = trim(std::string_view(end));
  const Dimension want = dimension_of(q);
  if (rest.empty()) return v;  // a bare number is SI (frequencies: Hz)
  const Unit u = parse_unit(rest);
  auto checked = [&](double si) {
    if (!std::isfinite(si)) throw InputError("'" + text + "' is out of range in SI units");
    return si;
  };
  if (u.dim == want) return checked(v * u.scale);
  // Frequencies and angular velocities convert into each other through 2π rad per cycle.
  const Dimension per_s = dimension_of(Quantity::Frequency);
  const Dimension rad_per_s = dimension_of(Quantity::AngularVelocity);
  if (q == Quantity::Frequency && u.dim == rad_per_s) return checked(v * u.scale / (2.0 * kPi));
  if (q == Quantity::AngularVelocity && u.dim == per_s) return checked(v * u.scale * 2.0 * kPi);
  throw InputError("unit '" + rest + "' is " + dimension_text(u.dim) + ", but a " + quantity_name(q) +
                   " needs " + dimension_text(want) + " (e.g. " + si_unit_name(q) + ")");
}

}  // namespace geardyn
