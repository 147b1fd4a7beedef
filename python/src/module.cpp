// geardyn._core: the extension behind the Python package geardyn (python/geardyn/__init__.py holds
// the public classes and their documentation). Each analysis copies its model under the GIL, then
// runs with the GIL released, so Python threads solve in parallel.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>

#include "analyses.hpp"
#include "convert.hpp"
#include "geardyn/data_dir.hpp"
#include "geardyn/sweep.hpp"
#include "py_model.hpp"

namespace geardyn::py {
namespace {

void bind_model(pb::module_& m) {
  pb::class_<PyModel>(m, "Model", "A geardyn model: its TOML text with the --set overrides given so far.")
      .def_static("from_file", &PyModel::from_file, pb::arg("path"), "Reads a model file (TOML).")
      .def_static("from_string", &PyModel::from_string, pb::arg("text"), pb::arg("source") = "<string>",
                  "Reads a model from TOML text; `source` names it in error messages.")
      .def("set", [](PyModel& self, const std::string& key, const pb::handle& value) { self.set(key, override_text(value)); },
           pb::arg("key"), pb::arg("value"), "--set KEY=VALUE, validated at once.")
      .def("copy", [](const PyModel& self) { return PyModel(self); }, "An independent copy.")
      .def_property_readonly("name", [](const PyModel& s) { return s.model().name; })
      .def_property_readonly("description", [](const PyModel& s) { return s.model().description; })
      .def_property_readonly("source", [](const PyModel& s) { return s.source(); })
      .def_property_readonly("text", [](const PyModel& s) { return s.text(); })
      .def_property_readonly("overrides", [](const PyModel& s) {
        std::vector<std::string> o;
        for (const Override& x : s.overrides()) o.push_back(x.key + "=" + x.value);
        return o;
      })
      .def_property_readonly("rotors", [](const PyModel& s) {
        std::vector<std::string> n;
        for (const auto& r : s.model().rotors) n.push_back(r.name);
        return n;
      })
      .def_property_readonly("shafts", [](const PyModel& s) {
        std::vector<std::string> n;
        for (const auto& r : s.model().shafts) n.push_back(r.name);
        return n;
      })
      .def_property_readonly("meshes", [](const PyModel& s) {
        std::vector<std::string> n;
        for (const auto& r : s.model().meshes) n.push_back(r.name);
        return n;
      });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "geardyn's C++ core; use the package geardyn.";
  m.attr("__version__") = GEARDYN_VERSION;
  register_exceptions(m);
  m.def("data_dir", &geardyn::data_dir, "The library's data_dir(): the bundled models beside the CLI or library.");
  m.attr("PACKAGE_TO_DATA") = GEARDYN_PACKAGE_TO_DATA;  // the installed models, relative to the package
  m.attr("BUILD_TREE") = GEARDYN_PY_BUILD_TREE;
  m.def("tune_heap", &geardyn::tune_heap_for_sweeps,
        "Process-wide glibc malloc tuning for parallel solves (sweep.hpp tune_heap_for_sweeps).");
  bind_model(m);
  bind_simulate(m);
  bind_sweep(m);
  bind_studies(m);
  bind_linear(m);
}

}  // namespace geardyn::py
