// geardyn._core: the studies, frc (geardyn frc), damping (geardyn damping) and fit (geardyn fit):
// each run as its command runs, returning its JSON report and its CSV text.
#include <pybind11/stl.h>

#include <sstream>

#include "analyses.hpp"
#include "geardyn/damping_report.hpp"
#include "geardyn/error.hpp"
#include "geardyn/fit.hpp"
#include "geardyn/frc.hpp"
#include "geardyn/report_json.hpp"
#include "py_model.hpp"

namespace geardyn::py {
namespace {

template <class Write>
std::string text_of(Write write) {
  std::ostringstream os;
  write(os);
  return os.str();
}

/// {"report": the --json object (no output file), "csv": the CSV the command writes}.
pb::dict result(const nlohmann::json& report, const std::string& csv) {
  pb::dict d;
  d["report"] = to_python(report);
  d["csv"] = csv;
  return d;
}

pb::dict frc(const PyModel& model, const std::vector<std::string>& params, const std::string& method, unsigned threads,
             const std::string& monodromy) {
  const PyModel snapshot = model;
  nlohmann::json report;
  std::string csv;
  {
    pb::gil_scoped_release nogil;
    FrcOptions o;
    o.base_overrides = snapshot.overrides();
    const std::vector<FrcParameter> parsed = parse_frc_parameters(params);
    o.method = parse_frc_method(method);
    o.threads = threads;
    o.finite_differences = parse_frc_monodromy(monodromy);
    const FrcResult r = run_frc(snapshot.text(), snapshot.source(), parsed, o);
    report = frc_json(r, snapshot.source(), "");
    csv = text_of([&](std::ostream& os) { write_frc_csv(os, r); });
  }
  return result(report, csv);
}

pb::dict damping(const PyModel& model, const std::string& rotor, double f_min_hz, double f_max_hz, int points,
                 bool time_domain) {
  const PyModel snapshot = model;
  nlohmann::json report;
  std::string frf, peaks;
  {
    pb::gil_scoped_release nogil;
    DampingReportOptions o;
    o.rotor = rotor;
    o.f_min_hz = f_min_hz;
    o.f_max_hz = f_max_hz;
    o.points = points;
    o.time_domain = time_domain;
    check_damping_report_options(o);
    const DampingReport r = damping_report(snapshot.text(), snapshot.source(), snapshot.overrides(), o);
    report = damping_report_json(r, "");
    frf = text_of([&](std::ostream& os) { write_damping_frf_csv(os, r); });
    peaks = text_of([&](std::ostream& os) { write_damping_peaks_csv(os, r); });
  }
  pb::dict d = result(report, frf);
  d["peaks_csv"] = peaks;
  return d;
}

pb::dict fit_data(const PyModel& model, const std::string& measured, const std::vector<std::string>& params,
                  const std::vector<std::string>& sigma, const std::string& rotor, int max_iterations, bool compare_models) {
  const PyModel snapshot = model;
  nlohmann::json report;
  std::string csv;
  std::vector<std::string> notes;
  {
    pb::gil_scoped_release nogil;
    FitOptions o;
    o.overrides = snapshot.overrides();
    for (const auto& s : params) o.parameters.push_back(parse_fit_parameter(s));
    for (const auto& s : sigma) o.sigma.push_back(parse_fit_sigma(s));
    o.rotor = rotor;
    o.max_iterations = max_iterations;
    const Model m = snapshot.model();
    const Measurement data = read_measurement(measured);
    notes = data.notes;
    if (compare_models) {
      report = fit_comparison_json(m, data, compare_damping_models(snapshot.text(), snapshot.source(), data, o));
    } else {
      const FitResult r = fit(snapshot.text(), snapshot.source(), data, o);
      if (!r.converged) throw SolverError(not_converged_text(r));
      report = fit_json(m, data, r, "");
      csv = text_of([&](std::ostream& os) { write_measurement_csv(os, r.fitted); });
    }
  }
  pb::dict d = result(report, csv);
  d["notes"] = notes;
  return d;
}

}  // namespace

void bind_studies(pb::module_& m) {
  m.def("frc", &frc, pb::arg("model"), pb::arg("params"), pb::arg("method"), pb::arg("threads"), pb::arg("monodromy"));
  m.def("damping", &damping, pb::arg("model"), pb::arg("rotor"), pb::arg("f_min_hz"), pb::arg("f_max_hz"), pb::arg("points"),
        pb::arg("time_domain"));
  m.def("fit", &fit_data, pb::arg("model"), pb::arg("measured"), pb::arg("params"), pb::arg("sigma"), pb::arg("rotor"),
        pb::arg("max_iterations"), pb::arg("compare_models"));
}

}  // namespace geardyn::py
