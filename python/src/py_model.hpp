// geardyn Python module — a model as Python holds it: its TOML text, where it came from and the
// --set overrides given so far. Every analysis reloads the text with those overrides (plus its own
// shortcut options), exactly as the CLI loads MODEL --set ..., so Python and the CLI see the same
// model and the same errors.
#pragma once

#include <string>
#include <vector>

#include "geardyn/model.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn::py {

class PyModel {
 public:
  static PyModel from_file(const std::string& path);
  static PyModel from_string(const std::string& text, const std::string& source);

  /// --set KEY=VALUE: validated at once (InputError with the CLI's message); the model is unchanged
  /// on error.
  void set(const std::string& key, const std::string& value);

  /// The model with the overrides given so far.
  const Model& model() const { return model_; }
  /// The model with those overrides, then `extra` (the CLI's shortcut options: --t-end, ...).
  Model load_with(const std::vector<Override>& extra) const;

  const std::string& text() const { return text_; }
  const std::string& source() const { return source_; }
  const std::vector<Override>& overrides() const { return overrides_; }

 private:
  PyModel(std::string text, std::string source);
  std::string text_, source_;
  std::vector<Override> overrides_;
  Model model_;
};

/// A CLI shortcut option given from Python: the override simulation.KEY = value, named in errors
/// as the CLI names it ("--t-end -1: ..."), so both report bad values in the same words.
Override shortcut(const std::string& option, const std::string& key, const std::string& value);

}  // namespace geardyn::py
