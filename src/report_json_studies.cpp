// The JSON of the studies (report_json.hpp): sweep, frc, damping, fit. Helpers of this file carry
// their study's name, so that a unity build can batch it with the other report_json files.
#include "geardyn/report_json.hpp"

#include <cmath>

#include "geardyn/sweep.hpp"

namespace geardyn {
namespace {

nlohmann::json studies_text_or_null(const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); }

// Per metric with a value at some ok row: the first row with its largest value.
nlohmann::json sweep_argmax_json(const SweepResult& r, const SweepGrid& grid) {
  nlohmann::json best = nlohmann::json::object();
  for (std::size_t c = 0; c < r.metric_names.size(); ++c) {
    const SweepRow* arg = nullptr;
    for (const auto& row : r.rows)
      if (row.ok && !std::isnan(row.metrics[c]) && (!arg || row.metrics[c] > arg->metrics[c])) arg = &row;
    if (!arg) continue;
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t k = 0; k < grid.keys.size(); ++k) params[grid.keys[k]] = grid.points[arg->point][k];
    best[r.metric_names[c]] = {{"point", arg->point}, {"value", arg->metrics[c]}, {"params", params}};
  }
  return best;
}

}  // namespace

nlohmann::json sweep_json(const SweepResult& r, const SweepGrid& grid, const SweepOptions& o, const std::string& model_path,
                          const std::string& output) {
  nlohmann::json j;
  j["id"] = r.id;
  j["model"] = model_path;
  j["points_total"] = r.total_points;
  j["points_run"] = r.rows.size();
  j["points_ok"] = r.rows.size() - r.failures;
  j["points_failed"] = r.failures;
  j["points_resumed"] = r.resumed_points;
  j["journal"] = studies_text_or_null(o.journal);
  j["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  j["threads"] = r.threads;
  j["wall_seconds"] = r.wall_seconds;
  j["points_per_second"] = r.wall_seconds > 0 ? static_cast<double>(r.rows.size()) / r.wall_seconds : 0.0;
  j["output"] = studies_text_or_null(output);
  nlohmann::json fails = nlohmann::json::array();
  for (const auto& row : r.rows)
    if (!row.ok) fails.push_back({{"point", row.point}, {"message", row.message}});
  j["failures"] = fails;
  j["argmax"] = sweep_argmax_json(r, grid);
  return j;
}

}  // namespace geardyn
