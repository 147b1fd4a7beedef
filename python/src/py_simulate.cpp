// geardyn._core: simulate (geardyn simulate).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>

#include "analyses.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/io.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"
#include "py_model.hpp"
#include "simulation.hpp"

namespace geardyn::py {
namespace {

std::shared_ptr<Simulation> simulate(const PyModel& model, const pb::dict& settings) {
  const std::vector<Override> extra = shortcut_overrides(settings);
  const PyModel snapshot = model;  // another thread may .set() the Python object meanwhile
  auto s = std::make_shared<Simulation>();
  pb::gil_scoped_release nogil;
  s->model = snapshot.load_with(extra);
  s->co = std::make_shared<const Coordinates>(Coordinates::from_model(s->model));
  const SolveRequest req = SolveRequest::make(s->model, *s->co, s->model.simulation);
  check_settings_solver(*s->co, req);  // a refusal names the key or option that chose the solver, as the CLI's
  s->response = make_solver(s->model.simulation.solver)->solve(s->model, *s->co, req);
  s->report = simulate_json(s->model, s->response, summarize(s->model, *s->co, s->response));
  return s;
}

pb::list events(const Simulation& s) {
  const EventTable t = event_table(*s.co, s.response);
  pb::list l;
  for (const EventRow& e : t.rows) {
    pb::dict d;
    d["t_s"] = e.t_s;
    d["element"] = e.element;
    d["from"] = e.from;
    d["to"] = e.to;
    d["x_m"] = e.x;
    d["xdot_m_s"] = e.xdot;
    d["graze"] = e.graze ? 1 : 0;
    if (t.has_states) {
      d["from_state"] = e.from_state;
      d["to_state"] = e.to_state;
    }
    l.append(d);
  }
  return l;
}

}  // namespace

void bind_simulate(pb::module_& m) {
  pb::class_<Simulation, std::shared_ptr<Simulation>>(m, "Simulation", "One run of geardyn simulate.")
      .def_property_readonly("columns", [](const Simulation& s) { return csv_columns(s.response); })
      .def_property_readonly("table", [](const Simulation& s) { return csv_table(s.response); })
      .def_property_readonly("report", [](const Simulation& s) { return to_python(s.report); })
      .def_property_readonly("events", &events)
      .def("write_csv",
           [](const Simulation& s, const std::string& path) {
             pb::gil_scoped_release nogil;
             write_file_atomically(path, [&](std::ostream& os) { write_csv(os, s.response); });
           })
      .def("write_events_csv", [](const Simulation& s, const std::string& path) {
        pb::gil_scoped_release nogil;
        write_file_atomically(path, [&](std::ostream& os) { write_events_csv(os, *s.co, s.response); });
      });
  m.def("simulate", &simulate, pb::arg("model"), pb::arg("settings"));
}

}  // namespace geardyn::py
