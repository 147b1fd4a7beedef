// geardyn Python module — conversions between the library's values and Python objects.
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geardyn/model_file.hpp"

namespace geardyn::py {

namespace pb = pybind11;

/// A JSON value as the Python object json.loads would give (dict, list, str, int, float, bool, None).
pb::object to_python(const nlohmann::json& j);

/// A model value given from Python as the text a --set KEY=VALUE carries: str as is (it may hold a
/// unit, "15 mm"), bool as true/false, int in decimal, float in its shortest round-trip form (as
/// repr() prints it). Anything else raises TypeError.
std::string override_text(const pb::handle& value);

/// The [simulation] settings given as keyword arguments (None = the model's own): each one the
/// override simulation.KEY as the CLI's shortcut option --KEY-WITH-DASHES gives it (py_model.hpp).
std::vector<Override> shortcut_overrides(const pb::dict& settings);

/// Registers geardyn.InputError (a ValueError) and geardyn.SolverError (a RuntimeError); their
/// message is the CLI's one-line message without the "geardyn COMMAND: error:" prefix.
void register_exceptions(pb::module_& m);

}  // namespace geardyn::py
