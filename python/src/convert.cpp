#include "convert.hpp"

#include <charconv>

#include "geardyn/error.hpp"
#include "py_model.hpp"

namespace geardyn::py {

pb::object to_python(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::null:
    case T::discarded:
      return pb::none();
    case T::boolean:
      return pb::bool_(j.get<bool>());
    case T::number_integer:
      return pb::int_(j.get<long long>());
    case T::number_unsigned:
      return pb::int_(j.get<unsigned long long>());
    case T::number_float:
      return pb::float_(j.get<double>());
    case T::string:
      return pb::str(j.get_ref<const std::string&>());
    case T::array: {
      pb::list l;
      for (const auto& x : j) l.append(to_python(x));
      return std::move(l);
    }
    case T::object: {
      pb::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[pb::str(it.key())] = to_python(it.value());
      return std::move(d);
    }
    case T::binary:
      break;
  }
  throw std::runtime_error("unexpected JSON value");
}

std::string override_text(const pb::handle& value) {
  if (pb::isinstance<pb::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (pb::isinstance<pb::int_>(value)) return pb::str(value).cast<std::string>();
  if (pb::isinstance<pb::float_>(value)) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value.cast<double>());
    return std::string(buf, r.ptr);
  }
  if (pb::isinstance<pb::str>(value)) return value.cast<std::string>();
  throw pb::type_error("a model value is a str (it may carry a unit, '15 mm'), a number or a bool, not " +
                       pb::str(pb::type::handle_of(value).attr("__name__")).cast<std::string>());
}

std::vector<Override> shortcut_overrides(const pb::dict& settings) {
  std::vector<Override> o;
  for (const auto& [k, v] : settings) {
    if (v.is_none()) continue;
    const std::string key = k.cast<std::string>();
    std::string option = key;
    for (char& c : option)
      if (c == '_') c = '-';
    o.push_back(shortcut(option, key, override_text(v)));
  }
  return o;
}

void register_exceptions(pb::module_& m) {
  pb::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  pb::register_exception<SolverError>(m, "SolverError", PyExc_RuntimeError);
}

}  // namespace geardyn::py
