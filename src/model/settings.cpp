// geardyn — run settings (settings.hpp).
#include "geardyn/settings.hpp"

#include <cmath>
#include <cstdio>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

}  // namespace

CvodeMethod parse_cvode_method(const std::string& name) {
  if (name == "bdf") return CvodeMethod::Bdf;
  if (name == "adams") return CvodeMethod::Adams;
  throw InputError("method = '" + name + "': expected 'bdf' or 'adams'");
}

const char* cvode_method_name(CvodeMethod m) { return m == CvodeMethod::Adams ? "adams" : "bdf"; }

double output_sample_count(double t_end, double dt) {
  const double steps = std::floor(t_end / dt * (1.0 + 1e-12));
  const bool tail = t_end - steps * dt > 1e-12 * t_end;
  return steps + 1.0 + (tail ? 1.0 : 0.0);
}

void validate_settings(const SimulationSettings& o, const std::string& who) {
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) throw InputError(who + " settings: " + what);
  };
  require(std::isfinite(o.t_end) && o.t_end > 0.0, "t_end = " + num(o.t_end) + " s must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0.0 && o.dt <= o.t_end,
          "dt = " + num(o.dt) + " s must satisfy 0 < dt <= t_end = " + num(o.t_end));
  require(std::isfinite(o.rtol) && o.rtol > 0.0 && o.rtol < 1.0, "rtol = " + num(o.rtol) + " must satisfy 0 < rtol < 1");
  require(std::isfinite(o.atol) && o.atol > 0.0, "atol = " + num(o.atol) + " rad must be > 0");
  require(o.max_steps > 0, "max_steps = " + std::to_string(o.max_steps) + " must be > 0");
  const int top = o.method == CvodeMethod::Bdf ? 5 : 12;
  require(o.max_order >= 0 && o.max_order <= top,
          "max_order = " + std::to_string(o.max_order) + " must be 0 (default) or 1.." + std::to_string(top) +
              (o.method == CvodeMethod::Bdf ? " for BDF" : " for Adams"));
  require(std::isfinite(o.max_step), "max_step = " + num(o.max_step) + " s must be finite");
  require(std::isfinite(o.wall_budget) && o.wall_budget >= 0.0, "wall_budget = " + num(o.wall_budget) + " s must be >= 0");
  require(o.max_samples > 0, "max_samples = " + std::to_string(o.max_samples) + " must be > 0");
}

}  // namespace geardyn
