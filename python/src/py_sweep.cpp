// geardyn._core: sweep (geardyn sweep).
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <sstream>

#include "analyses.hpp"
#include "geardyn/io.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/solver.hpp"
#include "geardyn/sweep.hpp"
#include "py_model.hpp"

namespace geardyn::py {
namespace {

/// One run of `geardyn sweep`.
struct SweepRun {
  SweepGrid grid;
  SweepOptions options;
  SweepResult result;
  std::string model_path;
};

std::shared_ptr<SweepRun> sweep(const PyModel& model, const std::vector<std::string>& params, const std::optional<std::string>& points_csv,
                                const std::optional<std::string>& damping_models, const std::string& solvers, unsigned threads,
                                const std::string& shard, const std::string& journal, bool timings,
                                const pb::object& progress) {
  const PyModel snapshot = model;
  auto s = std::make_shared<SweepRun>();
  pb::gil_scoped_release nogil;
  SweepOptions& o = s->options;
  // Called on this thread about ten times a second: Ctrl-C (a pending KeyboardInterrupt) or an
  // exception of the callback stops the sweep once the points in progress are done (and journaled).
  o.progress = [&progress](std::size_t done, std::size_t total) {
    pb::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pb::error_already_set();
    if (!progress.is_none()) progress(done, total);
  };
  o.base_overrides = snapshot.overrides();
  if (!solvers.empty()) o.solvers = parse_sweep_solvers(solvers);
  o.threads = threads;
  o.timings = timings;
  if (!shard.empty()) parse_sweep_shard(shard, o);
  if (!journal.empty()) {
    o.journal = journal;
    check_writable(o.journal);
  }
  s->grid = sweep_grid(params, points_csv, damping_models);
  s->model_path = snapshot.source();
  s->result = run_sweep(snapshot.text(), snapshot.source(), s->grid, o);
  return s;
}

std::string csv_text(const SweepRun& s) {
  std::ostringstream os;
  write_sweep_csv(os, s.grid, s.result, s.options);
  return os.str();
}

}  // namespace

void bind_sweep(pb::module_& m) {
  pb::class_<SweepRun, std::shared_ptr<SweepRun>>(m, "SweepRun", "One run of geardyn sweep.")
      .def_property_readonly("csv", &csv_text)
      .def_property_readonly("report", [](const SweepRun& s) { return to_python(sweep_json(s.result, s.grid, s.options, s.model_path, "")); })
      .def("write_csv", [](const SweepRun& s, const std::string& path) {
        pb::gil_scoped_release nogil;
        write_file_atomically(path, [&](std::ostream& os) { write_sweep_csv(os, s.grid, s.result, s.options); });
      });
  m.def("sweep", &sweep, pb::arg("model"), pb::arg("params"), pb::arg("points_csv"), pb::arg("damping_models"),
        pb::arg("solvers"), pb::arg("threads"), pb::arg("shard"), pb::arg("journal"), pb::arg("timings"),
        pb::arg("progress"));
  m.def("merge", [](const std::vector<std::string>& shards) {
    pb::gil_scoped_release nogil;
    std::ostringstream os;
    merge_shards(shards, os);
    return os.str();
  }, pb::arg("shards"));
}

}  // namespace geardyn::py
