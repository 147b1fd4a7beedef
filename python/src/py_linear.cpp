// geardyn._core: the linear analyses and the periodic orbit: modes (geardyn modes), frf (geardyn
// frf), compare (geardyn compare) and periodic (geardyn periodic), each through the library report
// its command prints.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>

#include "analyses.hpp"
#include "geardyn/compare.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/report_json.hpp"
#include "py_model.hpp"
#include "simulation.hpp"

namespace geardyn::py {
namespace {

pb::dict modes(const PyModel& model, const std::optional<std::string>& contact) {
  const PyModel snapshot = model;
  ModesReport r;
  nlohmann::json j;
  {
    pb::gil_scoped_release nogil;
    r = modes_report(snapshot.model(), contact.value_or("drive"), contact.has_value());
    j = modes_json(r);
  }
  const ModalAnalysis& a = r.analysis;
  pb::dict d;
  d["report"] = to_python(j);
  d["dofs"] = a.dofs;
  d["element_names"] = a.element_names;
  d["frequency_hz"] = a.frequency_hz;
  d["omega_rad_s"] = a.omega_rad_s;
  d["rigid"] = a.rigid;
  d["damping_ratio"] = a.damping_ratio;
  d["shapes"] = a.shapes;
  d["shapes_mass_normalized"] = a.shapes_mass_normalized;
  d["strain_energy_share"] = a.strain_energy_share;
  d["modal_damping"] = a.modal_damping;
  d["coupling"] = a.coupling;
  d["non_proportionality_index"] = a.non_proportionality_index;
  d["M"] = r.mats.M;
  d["C"] = r.mats.C;
  d["K"] = r.mats.K;
  return d;
}

pb::dict frf(const PyModel& model, const std::optional<std::string>& rotor, double f_min_hz, double f_max_hz, int points) {
  const PyModel snapshot = model;
  FrfReport r;
  nlohmann::json j;
  std::string csv;
  {
    pb::gil_scoped_release nogil;
    r = frf_report(snapshot.model(), rotor, f_min_hz, f_max_hz, points);
    j = frf_json(r);
    std::ostringstream os;
    write_frf_csv(os, r.result);
    csv = os.str();
  }
  pb::dict d;
  d["report"] = to_python(j);
  d["csv"] = csv;
  d["frequency_hz"] = r.result.frequency_hz;
  d["outputs"] = r.result.outputs;
  d["units"] = r.result.units;
  d["direct"] = r.result.direct;
  d["modal"] = r.result.modal;
  return d;
}

pb::object compare(const PyModel& model, const pb::dict& settings, const std::optional<double>& fail_above) {
  if (fail_above) check_fail_above(*fail_above);
  const std::vector<Override> extra = shortcut_overrides(settings);
  const PyModel snapshot = model;
  nlohmann::json j;
  {
    pb::gil_scoped_release nogil;
    j = compare_json(run_compare(snapshot.load_with(extra)), fail_above.value_or(0.0));
  }
  return to_python(j);
}

pb::dict periodic(const PyModel& model, const std::optional<std::string>& period, int subharmonic, int samples,
                  int max_iterations, const std::string& monodromy, const std::optional<std::string>& from_state) {
  const PyModel snapshot = model;
  auto s = std::make_shared<Simulation>();
  {
    pb::gil_scoped_release nogil;
    PeriodicOptions o;
    if (period) o.period = parse_periodic_period(*period);
    o.subharmonic = subharmonic;
    o.samples = samples;
    o.max_iterations = max_iterations;
    o.finite_differences = parse_periodic_monodromy(monodromy);
    const PeriodicReport r = periodic_report(snapshot.model(), o, from_state);
    s->model = r.model;
    s->co = std::make_shared<const Coordinates>(Coordinates::from_model(r.model));
    s->response = r.orbit.orbit;
    s->report = periodic_json(r);
    s->report["output"] = nullptr;
  }
  pb::dict d;
  d["orbit"] = s;
  d["report"] = to_python(s->report);
  return d;
}

}  // namespace

void bind_linear(pb::module_& m) {
  m.def("modes", &modes, pb::arg("model"), pb::arg("contact"));
  m.def("frf", &frf, pb::arg("model"), pb::arg("rotor"), pb::arg("f_min_hz"), pb::arg("f_max_hz"), pb::arg("points"));
  m.def("compare", &compare, pb::arg("model"), pb::arg("settings"), pb::arg("fail_above"));
  m.def("periodic", &periodic, pb::arg("model"), pb::arg("period"), pb::arg("subharmonic"), pb::arg("samples"),
        pb::arg("max_iterations"), pb::arg("monodromy"), pb::arg("from_state"));
}

}  // namespace geardyn::py
