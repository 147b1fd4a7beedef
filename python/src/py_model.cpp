#include "py_model.hpp"

namespace geardyn::py {

PyModel::PyModel(std::string text, std::string source) : text_(std::move(text)), source_(std::move(source)) {
  model_ = load_model_string(text_, source_);
}

PyModel PyModel::from_file(const std::string& path) { return PyModel(read_model_text(path), path); }

PyModel PyModel::from_string(const std::string& text, const std::string& source) { return PyModel(text, source); }

void PyModel::set(const std::string& key, const std::string& value) {
  std::vector<Override> next = overrides_;
  next.push_back(parse_override(key + "=" + value));
  Model m = load_model_string(text_, source_, next);
  overrides_ = std::move(next);
  model_ = std::move(m);
}

Model PyModel::load_with(const std::vector<Override>& extra) const {
  if (extra.empty()) return model_;
  std::vector<Override> all = overrides_;
  all.insert(all.end(), extra.begin(), extra.end());
  return load_model_string(text_, source_, all);
}

Override shortcut(const std::string& option, const std::string& key, const std::string& value) {
  return Override("simulation." + key, value, "--" + option + " " + value);
}

}  // namespace geardyn::py
