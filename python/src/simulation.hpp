// geardyn Python module — a time response with what its CSVs and JSON are made from: one run of
// geardyn simulate, or the orbit of geardyn periodic. Bound as _core.Simulation (py_simulate.cpp).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn::py {

struct Simulation {
  Model model;
  std::shared_ptr<const Coordinates> co;
  Response response;
  nlohmann::json report;  ///< the command's --json object (simulate_json, periodic_json)
};

}  // namespace geardyn::py
