// geardyn — the registry of element laws that model files can name (element_law.hpp).
#include "geardyn/element_law.hpp"

#include <mutex>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, LawFactory> factories;
  Registry() {
    factories["linear"] = [](const LawArgs& a) -> LawPtr {
      if (!a.parameters.empty())
        throw InputError(a.element + ": law 'linear' takes no law_parameters (it uses stiffness and damping)");
      return std::make_shared<LinearLaw>(a.linear.stiffness, a.linear.damping);
    };
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_element_law(const std::string& name, LawFactory factory) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> element_law_names() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> out;
  for (const auto& [name, f] : r.factories) out.push_back(name);
  return out;
}

LawPtr make_element_law(const std::string& name, const LawArgs& args) {
  LawFactory f;
  {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.factories.find(name);
    if (it != r.factories.end()) f = it->second;
  }
  if (!f) {
    std::string known;
    for (const std::string& n : element_law_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(args.element + ": unknown element law '" + name + "' (known: " + known + ")");
  }
  LawPtr law = f(args);
  if (!law) throw InputError(args.element + ": element law '" + name + "' could not be built");
  return law;
}

GuardGradient ElementLaw::guard_gradient(int mode, int i, const ElementState& /*s*/) const {
  GuardAffine a;
  if (guard_affine(mode, i, a)) return {a.deflection, a.phase, 0.0};
  throw SolverError("element law '" + name() + "' gives no gradient of its guard " + std::to_string(i) +
                    ": sensitivities cannot cross its switches");
}

std::string piecewise_affine_reason(const ElementLaw& law) {
  for (int mode = 0; mode < law.mode_count(); ++mode) {
    ModeAffine a;
    if (!law.mode_affine(mode, a))
      return "is not piecewise affine (its load is not affine within a mode: e.g. a Fourier stiffness, or a transmission error under angle phase)";
    for (int i = 0; i < law.guard_count(mode); ++i) {
      GuardAffine g;
      if (!law.guard_affine(mode, i, g)) return "has a guard that is not affine";
      if (law.guard_direction(mode, i) == Crossing::Either) return "has a guard without a crossing direction";
    }
  }
  return "";
}

}  // namespace geardyn
