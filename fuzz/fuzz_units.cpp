// libFuzzer target: the unit-string parser (units.hpp). Any input must either parse or raise
// InputError; a parsed value must be finite, a parsed unit must have a finite positive scale.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "geardyn/error.hpp"
#include "geardyn/units.hpp"

namespace {
constexpr geardyn::Quantity kAll[] = {
    geardyn::Quantity::Dimensionless,    geardyn::Quantity::Length,           geardyn::Quantity::Inertia,
    geardyn::Quantity::Torque,           geardyn::Quantity::TorsionalStiffness, geardyn::Quantity::TorsionalDamping,
    geardyn::Quantity::LinearStiffness,  geardyn::Quantity::LinearDamping,    geardyn::Quantity::Pressure,
    geardyn::Quantity::Angle,            geardyn::Quantity::Time,             geardyn::Quantity::Frequency,
    geardyn::Quantity::AngularVelocity,
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return -1;  // unit strings are short; longer inputs add nothing
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const geardyn::Unit u = geardyn::parse_unit(text);
    if (!(std::isfinite(u.scale) && u.scale > 0.0)) std::abort();
  } catch (const geardyn::InputError&) {
  }
  for (geardyn::Quantity q : kAll) {
    try {
      const double v = geardyn::parse_quantity(text, q);
      if (!std::isfinite(v)) std::abort();
    } catch (const geardyn::InputError&) {
    }
  }
  return 0;
}
