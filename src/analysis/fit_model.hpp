// Private: the fit's model evaluation (fit.hpp) — the model rebuilt from its text at given values
// of the fitted keys, solved on the measurement's grid, and its weighted residuals.
#pragma once

#include <string>
#include <vector>

#include "geardyn/fit.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn::detail {

class FitModel {
 public:
  /// `base`: the --set overrides, applied first; `keys`: the fitted keys, set after them (and
  /// after the grid) at each evaluation. `rotor` (FRF): the input rotor, "" = the first.
  FitModel(std::string text, std::string source, const Measurement& data, std::vector<Override> base,
           std::vector<std::string> keys, std::string rotor);

  /// The model at `values` (SI, one per key), as every evaluation builds it (FRF: linearised).
  Model model(const double* values) const;
  /// Its response on the data's grid, in the data's columns (`out` is reshaped to the data's).
  /// The first call checks the columns against the model's outputs (InputError "FILE:LINE:
  /// unknown column …"). Throws InputError or SolverError when the model cannot be solved.
  void response(const double* values, Measurement& out) const;
  /// (model − data)/σ per column: time column c, sample i at c·rows + i; FRF re and im at
  /// 2(c·rows + i) and 2(c·rows + i) + 1.
  void residuals(const double* values, double* r) const;

  void set_sigma(std::vector<double> sigma) { sigma_ = std::move(sigma); }
  long residual_count() const;
  long solves() const { return solves_; }
  const Measurement& data() const { return data_; }
  /// What evaluating said once (an FRF linearised about contact).
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  void bind_time_columns(const Response& r) const;
  void bind_frf_columns(const Model& m) const;

  std::string text_, source_;
  const Measurement& data_;
  std::vector<Override> base_;
  std::vector<std::string> keys_;
  std::string rotor_;
  std::vector<double> sigma_;
  mutable std::vector<std::string> notes_;
  mutable std::vector<int> column_;  ///< time: a column of the response's flat list; FRF: an output; empty until bound
  mutable long solves_ = 0;
  mutable Measurement scratch_;
};

}  // namespace geardyn::detail
