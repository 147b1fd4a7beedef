// TOML model files: parsing, --set overrides, validation, derivations. See the manual's reference/model-file.
#include "geardyn/model_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "geardyn/damping.hpp"
#include "geardyn/error.hpp"
#include "geardyn/harmonics.hpp"
#include "geardyn/solver_registry.hpp"
#include "geardyn/suggest.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

constexpr std::size_t kMaxFileBytes = 16u << 20;  // model files are small; refuse anything huge

using Keys = std::set<std::string>;

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

std::string render(const toml::node* n) {
  if (!n) return "(missing)";
  if (auto s = n->as_string()) return "\"" + s->get() + "\"";
  if (auto i = n->as_integer()) return std::to_string(i->get());
  if (auto f = n->as_floating_point()) return format_number(f->get());
  if (auto b = n->as_boolean()) return b->get() ? "true" : "false";
  std::string out;
  if (auto a = n->as_array()) {
    // Rendered here, not with toml++'s formatter: toml++ 3.3.0 converts a negative log10 to size_t
    // (UB) when it lays out arrays of floats below 1 (found by fuzz/fuzz_model_file).
    out = "[";
    for (std::size_t i = 0; i < a->size() && out.size() <= 60; ++i) out += (i ? ", " : " ") + render(a->get(i));
    out += a->empty() ? "]" : " ]";
  } else {
    out = n->is_table() ? "{table}" : "?";
  }
  if (out.size() > 60) out = out.substr(0, 57) + "...";
  return out;
}

// The did-you-mean of a key among the allowed ones (sorted: a tie suggests the first).
std::string suggestion(const std::string& key, const Keys& allowed) {
  return did_you_mean(key, std::vector<std::string>(allowed.begin(), allowed.end()));
}

// toml++ 3.3.0 (Debian 12) reaches __builtin_unreachable() in is_non_ascii_horizontal_whitespace()
// for most non-ASCII code points (U+00A1…U+0499 among them) wherever it asks "is this whitespace?"
// — outside strings, and inside multi-line basic strings after a backslash (upstream
// marzer/tomlplusplus #190, #295; found by fuzz/fuzz_model_file). TOML allows non-ASCII text only
// inside strings and comments, so a non-ASCII byte anywhere else is a syntax error anyway. This
// scanner follows TOML's lexical structure (keys, values, arrays, inline tables, headers, the four
// string kinds, comments) far enough to find such a byte before toml++ sees it. Where it loses
// track (input toml++ rejects anyway) it flags every later non-ASCII byte on that line.
// Returns the 1-based line of the first offending byte, or 0 when the text is safe.
std::size_t unsafe_non_ascii_line(const std::string& s) {
  enum class Mode { Expect, Bare, After, LineEnd, Comment, Junk, Basic, Literal, MlBasic, MlLiteral };
  Mode mode = Mode::Expect, resume = Mode::Expect;
  bool key = true;            // the current token is (part of) a key, else a value
  std::vector<char> nest;     // 'a' array, 't' inline table, 'h' table header
  bool ml_skipping = false;   // multi-line basic string: after a line-ending backslash
  std::size_t line = 1;
  const std::size_t n = s.size();
  auto high = [](char c) { return (static_cast<unsigned char>(c) & 0x80) != 0; };
  auto starts = [&](std::size_t i, const char* t) { return s.compare(i, std::char_traits<char>::length(t), t) == 0; };
  auto top = [&] { return nest.empty() ? '\0' : nest.back(); };
  auto bare_key_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  // A UTF-8 byte order mark is allowed (toml++ skips it).
  for (std::size_t i = starts(0, "\xEF\xBB\xBF") ? 3 : 0; i < n; ++i) {
    const char c = s[i];
    if (c == '\n' && mode != Mode::MlBasic && mode != Mode::MlLiteral) {
      ++line;
      if (mode == Mode::Basic || mode == Mode::Literal || top() == 't' || top() == 'h') mode = Mode::Junk;
      if (mode == Mode::Comment) mode = resume;
      if (mode == Mode::Bare) mode = Mode::After;
      if (mode == Mode::Junk || nest.empty()) {  // a new top-level line: expect a key or a header
        nest.clear();
        mode = Mode::Expect;
        key = true;
      }
      continue;  // inside an array a newline is whitespace
    }
    switch (mode) {
      case Mode::Comment:
        break;
      case Mode::Junk:
        if (high(c)) return line;
        break;
      case Mode::Basic:
        if (c == '\\') ++i;  // (a single-line string cannot hold a newline: toml++ stops there)
        else if (c == '"') mode = Mode::After;
        break;
      case Mode::Literal:
        if (c == '\'') mode = Mode::After;
        break;
      case Mode::MlBasic:
        if (c == '\n') ++line;
        if (ml_skipping) {
          if (high(c)) return line;
          if (c == ' ' || c == '\t' || c == '\r' || c == '\n') break;
          ml_skipping = false;
        }
        if (c == '\\') {
          if (i + 1 < n && high(s[i + 1])) return line;
          if (i + 1 < n && (s[i + 1] == ' ' || s[i + 1] == '\t' || s[i + 1] == '\r' || s[i + 1] == '\n')) ml_skipping = true;
          else ++i;  // an escape: the escaped character cannot close the string
        } else if (starts(i, "\"\"\"")) {
          i += 2;
          while (i + 1 < n && s[i + 1] == '"') ++i;  // up to two quotes may end the content
          mode = Mode::After;
        }
        break;
      case Mode::MlLiteral:
        if (c == '\n') ++line;
        if (starts(i, "'''")) {
          i += 2;
          while (i + 1 < n && s[i + 1] == '\'') ++i;
          mode = Mode::After;
        }
        break;
      case Mode::Bare:
        if (high(c)) return line;
        if (key ? bare_key_char(c) : !(c == ' ' || c == '\t' || c == '\r' || c == ',' || c == ']' || c == '}' || c == '#'))
          break;
        mode = Mode::After;
        --i;  // the terminator is read again as the token that follows
        break;
      case Mode::Expect:
        if (high(c)) return line;
        if (c == ' ' || c == '\t' || c == '\r') break;
        if (c == '#') { resume = mode; mode = Mode::Comment; }
        else if (starts(i, "\"\"\"")) { mode = Mode::MlBasic; ml_skipping = false; i += 2; }
        else if (starts(i, "'''")) { mode = Mode::MlLiteral; i += 2; }
        else if (c == '"') mode = Mode::Basic;
        else if (c == '\'') mode = Mode::Literal;
        else if (key && nest.empty() && c == '[') { nest.push_back('h'); if (i + 1 < n && s[i + 1] == '[') ++i; }
        else if (!key && c == '[') nest.push_back('a');
        else if (!key && c == '{') { nest.push_back('t'); key = true; }
        else if (!key && c == ']' && top() == 'a') { nest.pop_back(); mode = Mode::After; }
        else if (key && c == '}' && top() == 't') { nest.pop_back(); mode = Mode::After; key = false; }
        else mode = Mode::Bare;
        break;
      case Mode::After:
        if (high(c)) return line;
        if (c == ' ' || c == '\t' || c == '\r') break;
        if (key) {
          if (c == '.') mode = Mode::Expect;
          else if (c == '=' && top() != 'h') { mode = Mode::Expect; key = false; }
          else if (c == ']' && top() == 'h') {
            nest.pop_back();
            if (i + 1 < n && s[i + 1] == ']') ++i;
            mode = Mode::LineEnd;
          } else mode = Mode::Junk;
        } else if (c == ',' && top() == 'a') mode = Mode::Expect;
        else if (c == ',' && top() == 't') { mode = Mode::Expect; key = true; }
        else if ((c == ']' && top() == 'a') || (c == '}' && top() == 't')) nest.pop_back();
        else if (c == '#') { resume = mode; mode = Mode::Comment; }
        else mode = Mode::Junk;
        break;
      case Mode::LineEnd:
        if (high(c)) return line;
        if (c == '#') { resume = Mode::Junk; mode = Mode::Comment; }
        else if (!(c == ' ' || c == '\t' || c == '\r')) mode = Mode::Junk;
        break;
    }
  }
  return 0;
}

// Reads one file's tables into a Model, with every error naming file, line, key and value.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  // Overrides remember where they came from, so errors about them name the --set option.
  std::map<std::pair<const toml::table*, std::string>, std::string> origin;

  [[noreturn]] void fail(const toml::table& t, const std::string& key, const std::string& path,
                         const std::string& msg) const {
    throw InputError(context(t, key, path) + ": " + msg);
  }

  // "WHERE: PATH = VALUE", how every message about a value begins; WHERE is FILE:LINE or the
  // override that gave it ("--set KEY=VALUE", "--t-end 5").
  std::string context(const toml::table& t, const std::string& key, const std::string& path) const {
    const toml::node* n = t.get(key);
    std::string where;
    auto o = origin.find({&t, key});
    if (o != origin.end()) where = o->second;
    else where = location(n ? n : &t);
    return where + ": " + path + " = " + render(n);
  }

  [[noreturn]] void fail_at(const toml::node* n, const std::string& msg) const {
    throw InputError(location(n) + ": " + msg);
  }

  std::string location(const toml::node* n) const {
    if (n && n->source().begin.line > 0) return file_ + ":" + std::to_string(n->source().begin.line);
    return file_;
  }

  void check_keys(const toml::table& t, const Keys& allowed, const std::string& prefix) const {
    for (auto&& [k, v] : t) {
      const std::string key(k.str());
      if (!allowed.count(key)) {
        auto o = origin.find({&t, key});
        const std::string where = o != origin.end() ? o->second : location(&v);
        throw InputError(where + ": unknown key '" + prefix + key + "'" + suggestion(key, allowed));
      }
    }
  }

  bool has(const toml::table& t, const std::string& key) const { return t.get(key) != nullptr; }

  double quantity(const toml::table& t, const std::string& key, const std::string& path, Quantity q) const {
    const toml::node* n = t.get(key);
    if (!n) fail(t, key, path, "missing (a " + quantity_name(q) + " in " + si_unit_name(q) + ")");
    double v = 0.0;
    if (auto i = n->as_integer()) v = static_cast<double>(i->get());
    else if (auto f = n->as_floating_point()) v = f->get();
    else if (auto s = n->as_string()) {
      try {
        v = parse_quantity(s->get(), q);
      } catch (const InputError& e) {
        fail(t, key, path, e.what());
      }
    } else {
      fail(t, key, path, "expected a number or a \"value unit\" string (" + quantity_name(q) + ", " + si_unit_name(q) + ")");
    }
    if (!std::isfinite(v)) fail(t, key, path, "must be finite");
    return v;
  }

  double optional_quantity(const toml::table& t, const std::string& key, const std::string& path, Quantity q,
                           double fallback) const {
    return has(t, key) ? quantity(t, key, path, q) : fallback;
  }

  double positive(const toml::table& t, const std::string& key, const std::string& path, Quantity q) const {
    const double v = quantity(t, key, path, q);
    if (!(v > 0.0)) fail(t, key, path, "must be > 0");
    return v;
  }

  double non_negative(const toml::table& t, const std::string& key, const std::string& path, Quantity q) const {
    const double v = quantity(t, key, path, q);
    if (v < 0.0) fail(t, key, path, "must be >= 0");
    return v;
  }

  std::string string(const toml::table& t, const std::string& key, const std::string& path) const {
    const toml::node* n = t.get(key);
    if (!n) fail(t, key, path, "missing (a string)");
    if (auto s = n->as_string()) {
      if (s->get().empty()) fail(t, key, path, "must not be empty");
      return s->get();
    }
    fail(t, key, path, "expected a string");
  }

  long integer(const toml::table& t, const std::string& key, const std::string& path, long lo, long hi) const {
    const toml::node* n = t.get(key);
    if (!n) fail(t, key, path, "missing (an integer)");
    long v = 0;
    if (auto i = n->as_integer()) v = static_cast<long>(i->get());
    else if (auto f = n->as_floating_point(); f && std::isfinite(f->get()) && f->get() == std::floor(f->get()) &&
                                              std::abs(f->get()) < 9e15)
      v = static_cast<long>(f->get());
    else fail(t, key, path, "expected an integer");
    if (v < lo || v > hi) fail(t, key, path, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
    return v;
  }

  bool boolean(const toml::table& t, const std::string& key, const std::string& path) const {
    const toml::node* n = t.get(key);
    if (!n) fail(t, key, path, "missing (true or false)");
    if (auto b = n->as_boolean()) return b->get();
    if (auto s = n->as_string()) {
      if (s->get() == "true") return true;
      if (s->get() == "false") return false;
    }
    fail(t, key, path, "expected true or false");
  }

  TimeSeries series(const toml::table& t, const std::string& key, const std::string& path) const {
    const toml::node* n = t.get(key);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->empty()) fail(t, key, path, "expected a non-empty array of [time, torque] pairs");
    TimeSeries out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::array* p = (*a)[i].as_array();
      if (!p || p->size() != 2) fail(t, key, path, "entry " + std::to_string(i) + " is not a [time, torque] pair");
      toml::table pair;  // reuse the scalar readers with units on each element
      pair.insert("t", *p->get(0));
      pair.insert("value", *p->get(1));
      double tv = 0, vv = 0;
      try {
        tv = quantity(pair, "t", path + "[" + std::to_string(i) + "][0]", Quantity::Time);
        vv = quantity(pair, "value", path + "[" + std::to_string(i) + "][1]", Quantity::Torque);
      } catch (const InputError& e) {
        // Re-anchor the message at the array's own line.
        std::string m = e.what();
        fail(t, key, path, m.substr(m.find(": ") + 2));
      }
      if (tv < 0.0) fail(t, key, path, "time " + format_number(tv) + " s of entry " + std::to_string(i) + " is negative");
      if (!out.empty() && !(tv > out.back().first))
        fail(t, key, path, "times must be strictly increasing (entry " + std::to_string(i) + ": " + format_number(tv) +
                               " s after " + format_number(out.back().first) + " s)");
      out.emplace_back(tv, vv);
    }
    return out;
  }

  // [[n, amplitude, phase], …]: n an integer ≥ 1, amplitude in q (a number is SI), phase an angle.
  std::vector<MeshHarmonic> harmonics(const toml::table& t, const std::string& key, const std::string& path, Quantity q) const {
    const toml::node* n = t.get(key);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->empty()) fail(t, key, path, "expected a non-empty array of [n, amplitude, phase] triples");
    std::vector<MeshHarmonic> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::array* e = (*a)[i].as_array();
      if (!e || e->size() != 3) fail(t, key, path, "entry " + std::to_string(i) + " is not an [n, amplitude, phase] triple");
      const auto order = (*e)[0].value<std::int64_t>();
      if (!order || *order < 1 || *order > 1000 || !(*e)[0].is_integer())
        fail(t, key, path, "entry " + std::to_string(i) + ": the harmonic number n must be an integer in 1..1000");
      toml::table item;
      item.insert("a", *e->get(1));
      item.insert("phase", *e->get(2));
      MeshHarmonic h;
      h.n = static_cast<int>(*order);
      try {
        h.amplitude = quantity(item, "a", path, q);
        h.phase = quantity(item, "phase", path, Quantity::Angle);
      } catch (const InputError& ex) {
        // "FILE: PATH = VALUE: what is wrong" → what is wrong, anchored at the array's line.
        const std::string m = ex.what();
        const std::size_t eq = m.find(" = ");
        const std::size_t at = eq == std::string::npos ? m.find(": ") : m.find(": ", eq);
        fail(t, key, path, "entry " + std::to_string(i) + ": " + m.substr(at + 2));
      }
      out.push_back(h);
    }
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

const toml::array* array_of_tables(const Reader& rd, const toml::table& root, const std::string& name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) rd.fail_at(n, "'" + name + "' must be written as [[" + name + "]] tables");
  return a;
}

// Calls read(table, index) for every [[name]] table of the file, in file order.
template <class Read>
void each_table(const Reader& rd, const toml::table& root, const std::string& name, Read&& read) {
  if (const toml::array* a = array_of_tables(rd, root, name))
    for (std::size_t i = 0; i < a->size(); ++i) read(*(*a)[i].as_table(), i);
}

std::string element_path(const std::string& kind, const toml::table& t, std::size_t i) {
  const toml::node* n = t.get("name");
  if (n && n->as_string()) return kind + "." + n->as_string()->get();
  return kind + "[" + std::to_string(i) + "]";
}

std::size_t rotor_ref(const Reader& rd, const Model& m, const toml::table& t, const std::string& key,
                      const std::string& path) {
  const std::string name = rd.string(t, key, path);
  for (std::size_t i = 0; i < m.rotors.size(); ++i)
    if (m.rotors[i].name == name) return i;
  std::string known;
  for (const Rotor& r : m.rotors) known += (known.empty() ? "" : ", ") + r.name;
  rd.fail(t, key, path, "no rotor named '" + name + "' (rotors: " + known + ")");
}

// Damping given directly or as a ratio; exactly one may be present.
double damping(const Reader& rd, const toml::table& t, const std::string& p, Quantity q,
               const std::function<double(double)>& from_ratio) {
  const bool d = rd.has(t, "damping"), r = rd.has(t, "damping_ratio");
  if (d && r) rd.fail(t, "damping", p + ".damping", "give either damping or damping_ratio, not both");
  if (d) return rd.non_negative(t, "damping", p + ".damping", q);
  if (r) {
    const double xi = rd.non_negative(t, "damping_ratio", p + ".damping_ratio", Quantity::Dimensionless);
    return from_ratio(xi);
  }
  return 0.0;
}

// One reader per section below, each with the keys its tables may hold; kSections (after them)
// lists them in reading order. Unknown keys are errors, and --param keys are checked against the
// same sets (check_override_key).

// ---- [model] -------------------------------------------------------------------------------

// An element's `law = "NAME"` (element_law.hpp's registry) with its `law_parameters` table of
// numbers (SI); without `law` the element is linear (LinearLaw of its stiffness and damping).
const Keys kLawKeys{"law", "law_parameters"};

LawPtr element_law(const Reader& rd, const toml::table& t, const std::string& p, const std::string& label,
                   LinearPart linear) {
  if (!rd.has(t, "law")) {
    if (rd.has(t, "law_parameters")) rd.fail(t, "law_parameters", p + ".law_parameters", "given without a law");
    return nullptr;
  }
  LawArgs args{label, linear, {}};
  if (const toml::node* n = t.get("law_parameters")) {
    const toml::table* pt = n->as_table();
    if (!pt) rd.fail(t, "law_parameters", p + ".law_parameters", "expected a table of name = number (SI)");
    for (auto&& [k, v] : *pt) {
      const std::optional<double> x = v.value<double>();
      if (!x || !std::isfinite(*x))
        rd.fail(*pt, std::string(k.str()), p + ".law_parameters." + std::string(k.str()), "expected a finite number (SI)");
      args.parameters[std::string(k.str())] = *x;
    }
  }
  const std::string name = rd.string(t, "law", p + ".law");
  try {
    return make_element_law(name, args);
  } catch (const InputError& e) {
    rd.fail(t, "law", p + ".law", e.what());
  }
}

const Keys kModelKeys{"name", "description"};

void read_model_table(const Reader& rd, const toml::table& root, Model& m) {
  if (const toml::node* n = root.get("model")) {
    const toml::table* t = n->as_table();
    if (!t) rd.fail_at(n, "[model] must be a table");
    rd.check_keys(*t, kModelKeys, "model.");
    if (rd.has(*t, "name")) m.name = rd.string(*t, "name", "model.name");
    if (rd.has(*t, "description")) m.description = rd.string(*t, "description", "model.description");
  }
  if (m.name.empty()) {
    std::string stem = rd.file().substr(rd.file().find_last_of('/') + 1);
    m.name = stem.substr(0, stem.rfind(".toml"));
  }
}

// ---- [[rotor]] -----------------------------------------------------------------------------

const Keys kRotorKeys{"name", "inertia"};

Rotor read_rotor(const Reader& rd, const toml::table& t, std::size_t i, const Model& m) {
  const std::string p = "rotor[" + std::to_string(i) + "]";
  rd.check_keys(t, kRotorKeys, p + ".");
  Rotor r;
  r.name = rd.string(t, "name", p + ".name");
  for (const Rotor& o : m.rotors)
    if (o.name == r.name) rd.fail(t, "name", p + ".name", "duplicate rotor name");
  r.inertia = rd.positive(t, "inertia", "rotor." + r.name + ".inertia", Quantity::Inertia);
  return r;
}

void read_rotors(const Reader& rd, const toml::table& root, Model& m) {
  if (!array_of_tables(rd, root, "rotor")) throw InputError(rd.file() + ": the model has no [[rotor]] tables");
  each_table(rd, root, "rotor", [&](const toml::table& t, std::size_t i) { m.rotors.push_back(read_rotor(rd, t, i, m)); });
}

// ---- [[shaft]] -----------------------------------------------------------------------------

const Keys kShaftKeys{"name",   "from",    "to",           "stiffness", "diameter", "length", "shear_modulus",
                      "damping", "damping_ratio", "law",     "law_parameters"};
const Keys kShaftGeometry{"diameter", "length", "shear_modulus"};  // the derivation a given stiffness replaces

// Stiffness given directly or from the geometry; exactly one may be present.
double shaft_stiffness(const Reader& rd, const toml::table& t, const std::string& p) {
  const bool direct = rd.has(t, "stiffness");
  const bool geometry = rd.has(t, "diameter") || rd.has(t, "length") || rd.has(t, "shear_modulus");
  if (direct && geometry)
    rd.fail(t, "stiffness", p + ".stiffness", "give either stiffness or (diameter, length, shear_modulus), not both");
  if (direct) return rd.positive(t, "stiffness", p + ".stiffness", Quantity::TorsionalStiffness);
  if (!geometry) rd.fail(t, "stiffness", p + ".stiffness", "missing: give stiffness (N*m/rad) or diameter, length and shear_modulus");
  const double d = rd.positive(t, "diameter", p + ".diameter", Quantity::Length);
  const double l = rd.positive(t, "length", p + ".length", Quantity::Length);
  const double g = rd.positive(t, "shear_modulus", p + ".shear_modulus", Quantity::Pressure);
  const double ip = kPi * std::pow(d, 4) / 32.0;  // polar second moment of area, m⁴
  return g * ip / l;
}

Shaft read_shaft(const Reader& rd, const toml::table& t, std::size_t i, const Model& m) {
  const std::string p = element_path("shaft", t, i);
  rd.check_keys(t, kShaftKeys, p + ".");
  Shaft s;
  s.name = rd.string(t, "name", p + ".name");
  for (const Shaft& o : m.shafts)
    if (o.name == s.name) rd.fail(t, "name", p + ".name", "duplicate shaft name");
  s.from = rotor_ref(rd, m, t, "from", p + ".from");
  s.to = rotor_ref(rd, m, t, "to", p + ".to");
  if (s.from == s.to) rd.fail(t, "to", p + ".to", "a shaft must connect two different rotors");
  s.stiffness = shaft_stiffness(rd, t, p);
  const double ja = m.rotors[s.from].inertia, jb = m.rotors[s.to].inertia;
  s.damping = damping(rd, t, p, Quantity::TorsionalDamping,
                      [&](double xi) { return shaft_damping_from_ratio(xi, s.stiffness, ja, jb); });
  s.law = element_law(rd, t, p, "shaft '" + s.name + "'", {s.stiffness, s.damping});
  return s;
}

void read_shafts(const Reader& rd, const toml::table& root, Model& m) {
  each_table(rd, root, "shaft", [&](const toml::table& t, std::size_t i) { m.shafts.push_back(read_shaft(rd, t, i, m)); });
}

// ---- [[mesh]] ------------------------------------------------------------------------------

const Keys kMeshStiffnessModel{"stiffness_model", "youngs_modulus", "youngs_modulus_pinion", "youngs_modulus_wheel",
                               "poisson_ratio", "poisson_ratio_pinion", "poisson_ratio_wheel", "ratio",
                               "operating_pressure_angle", "helix_angle", "pitch_diameter_pinion"};
const Keys kMeshKeys = [] {
  Keys k{"name", "pinion", "wheel", "base_radius_pinion", "base_radius_wheel", "teeth_pinion", "teeth_wheel", "module",
         "pressure_angle", "stiffness", "damping", "damping_ratio", "backlash", "damping_in_clearance", "mesh_phase",
         "mesh_frequency", "phase_offset", "stiffness_variation", "transmission_error"};
  k.insert(kMeshStiffnessModel.begin(), kMeshStiffnessModel.end());
  k.insert(kLawKeys.begin(), kLawKeys.end());
  return k;
}();

// The tooth geometry of a mesh, as far as it is given.
struct ToothGeometry {
  bool teeth = false;      // teeth_pinion, teeth_wheel or module given (then all three are read)
  long zp = 0, zw = 0;     // tooth counts
  double module = 0.0;     // m
  double alpha = 0.0;      // pressure angle, rad (0: not given)
};

ToothGeometry read_tooth_geometry(const Reader& rd, const toml::table& t, const std::string& p) {
  ToothGeometry g;
  g.teeth = rd.has(t, "teeth_pinion") || rd.has(t, "teeth_wheel") || rd.has(t, "module");
  if (g.teeth) {
    g.zp = rd.integer(t, "teeth_pinion", p + ".teeth_pinion", 1, 100000);
    g.zw = rd.integer(t, "teeth_wheel", p + ".teeth_wheel", 1, 100000);
    g.module = rd.positive(t, "module", p + ".module", Quantity::Length);
  }
  if (rd.has(t, "pressure_angle")) {
    g.alpha = rd.quantity(t, "pressure_angle", p + ".pressure_angle", Quantity::Angle);
    if (!(g.alpha > 0.0 && g.alpha < kPi / 2)) rd.fail(t, "pressure_angle", p + ".pressure_angle", "must be between 0 and 90 deg");
  }
  return g;
}

// Base radii given directly (they take precedence over tooth geometry, which may still give the
// pitch diameter), or rb = z·m·cos α / 2.
void read_base_radii(const Reader& rd, const toml::table& t, const std::string& p, const ToothGeometry& tooth, Mesh& g) {
  if (rd.has(t, "base_radius_pinion") || rd.has(t, "base_radius_wheel")) {
    g.base_radius_pinion = rd.positive(t, "base_radius_pinion", p + ".base_radius_pinion", Quantity::Length);
    g.base_radius_wheel = rd.positive(t, "base_radius_wheel", p + ".base_radius_wheel", Quantity::Length);
  } else if (tooth.teeth) {
    if (!rd.has(t, "pressure_angle"))
      rd.fail(t, "pressure_angle", p + ".pressure_angle", "missing: tooth geometry needs the pressure angle");
    g.base_radius_pinion = static_cast<double>(tooth.zp) * tooth.module * std::cos(tooth.alpha) / 2.0;
    g.base_radius_wheel = static_cast<double>(tooth.zw) * tooth.module * std::cos(tooth.alpha) / 2.0;
  } else {
    rd.fail(t, "base_radius_pinion", p + ".base_radius_pinion",
            "missing: give base_radius_pinion and base_radius_wheel, or teeth_pinion, teeth_wheel, module and pressure_angle");
  }
}

// A material constant given once for both gears (BASE) or per gear (BASE_pinion, BASE_wheel),
// each in (lo, hi). Returns (pinion, wheel).
std::pair<double, double> gear_material(const Reader& rd, const toml::table& t, const std::string& p, const std::string& base,
                                        Quantity q, double lo, double hi) {
  const bool both = rd.has(t, base);
  const bool split = rd.has(t, base + "_pinion") || rd.has(t, base + "_wheel");
  if (both && split) rd.fail(t, base, p + "." + base, "give either " + base + " or " + base + "_pinion/_wheel");
  std::pair<double, double> v;
  if (both) v.first = v.second = rd.quantity(t, base, p + "." + base, q);
  else {
    v.first = rd.quantity(t, base + "_pinion", p + "." + base + "_pinion", q);
    v.second = rd.quantity(t, base + "_wheel", p + "." + base + "_wheel", q);
  }
  for (const auto& [key, val] : {std::pair{both ? base : base + "_pinion", v.first}, std::pair{both ? base : base + "_wheel", v.second}})
    if (!(val > lo && val < hi)) rd.fail(t, key, p + "." + key, "must be between " + format_number(lo) + " and " + format_number(hi));
  return v;
}

// stiffness_model = "acta2022": the seed paper's formula (the manual's reference/model-file).
double acta2022_stiffness(const Reader& rd, const toml::table& t, const std::string& p, const ToothGeometry& tooth) {
  const std::string sm = rd.string(t, "stiffness_model", p + ".stiffness_model");
  if (sm != "acta2022") rd.fail(t, "stiffness_model", p + ".stiffness_model", "unknown model (known: acta2022)");
  if (!rd.has(t, "pressure_angle")) rd.fail(t, "pressure_angle", p + ".pressure_angle", "missing: acta2022 needs the pressure angle");
  const auto e = gear_material(rd, t, p, "youngs_modulus", Quantity::Pressure, 0.0, 1e13);
  const auto nu = gear_material(rd, t, p, "poisson_ratio", Quantity::Dimensionless, -1.0, 0.5);
  const double ratio = rd.positive(t, "ratio", p + ".ratio", Quantity::Dimensionless);
  const double atp = rd.optional_quantity(t, "operating_pressure_angle", p + ".operating_pressure_angle", Quantity::Angle, tooth.alpha);
  if (!(atp > 0.0 && atp < kPi / 2))
    rd.fail(t, "operating_pressure_angle", p + ".operating_pressure_angle", "must be between 0 and 90 deg");
  const double beta = rd.optional_quantity(t, "helix_angle", p + ".helix_angle", Quantity::Angle, 0.0);
  if (!(beta >= 0.0 && beta < kPi / 2)) rd.fail(t, "helix_angle", p + ".helix_angle", "must be between 0 and 90 deg");
  double d1 = 0.0;
  if (rd.has(t, "pitch_diameter_pinion")) d1 = rd.positive(t, "pitch_diameter_pinion", p + ".pitch_diameter_pinion", Quantity::Length);
  else if (tooth.teeth) d1 = static_cast<double>(tooth.zp) * tooth.module;
  else rd.fail(t, "pitch_diameter_pinion", p + ".pitch_diameter_pinion", "missing: acta2022 needs the pinion pitch diameter (or teeth_pinion and module)");
  return acta2022_mesh_stiffness(d1, ratio, tooth.alpha, atp, beta, e.first, nu.first, e.second, nu.second);
}

// Stiffness given directly or by a stiffness model; exactly one may be present.
double mesh_stiffness(const Reader& rd, const toml::table& t, const std::string& p, const ToothGeometry& tooth) {
  const bool direct = rd.has(t, "stiffness"), model = rd.has(t, "stiffness_model");
  if (direct && model) rd.fail(t, "stiffness", p + ".stiffness", "give either stiffness or stiffness_model, not both");
  if (model) return acta2022_stiffness(rd, t, p, tooth);
  if (!direct) rd.fail(t, "stiffness", p + ".stiffness", "missing: give stiffness (N/m) or stiffness_model = \"acta2022\" with its parameters");
  for (const auto& k : kMeshStiffnessModel)
    if (rd.has(t, k)) rd.fail(t, k, p + "." + k, "only used with stiffness_model (stiffness is given directly)");
  return rd.positive(t, "stiffness", p + ".stiffness", Quantity::LinearStiffness);
}

// The keys that give a mesh the law "gear_mesh" (src/laws/mesh_law_factory.cpp; GearMeshLaw in
// mesh_law.hpp), named through the law registry with these keys' values as its parameters: `backlash` (m, ≥ 0, total clearance
// along the line of action; even 0), `damping_in_clearance` (bool, only with it), the mesh phase
// (`mesh_phase` = "angle" | "frequency", `mesh_frequency`, `phase_offset`), the tables
// [mesh.stiffness_variation] (kind = "rectangular" | "fourier") and [mesh.transmission_error].
const Keys kStiffnessVariationKeys{"kind", "contact_ratio", "amplitude", "addendum", "harmonics"};
const Keys kTransmissionErrorKeys{"harmonics"};

// ε_α of external spur gears at the standard centre distance with addendum coefficient h_a:
// (√(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a sin α) / (π m cos α), r_a = r + h_a m.
double geometric_contact_ratio(const ToothGeometry& g, double addendum) {
  const double m = g.module, r1 = 0.5 * g.zp * m, r2 = 0.5 * g.zw * m, a = r1 + r2;
  const double rb1 = r1 * std::cos(g.alpha), rb2 = r2 * std::cos(g.alpha);
  const double ra1 = r1 + addendum * m, ra2 = r2 + addendum * m;
  return (std::sqrt(ra1 * ra1 - rb1 * rb1) + std::sqrt(ra2 * ra2 - rb2 * rb2) - a * std::sin(g.alpha)) /
         (kPi * m * std::cos(g.alpha));
}

const toml::table& sub_table(const Reader& rd, const toml::table& t, const std::string& key, const std::string& path, const Keys& keys) {
  const toml::table* sub = t.get(key)->as_table();
  if (!sub) rd.fail(t, key, path, "expected a table");
  rd.check_keys(*sub, keys, path + ".");
  return *sub;
}

void read_stiffness_variation(const Reader& rd, const toml::table& t, const std::string& p, const ToothGeometry& tooth,
                              std::map<std::string, double>& law) {
  const std::string sp = p + ".stiffness_variation";
  const toml::table& v = sub_table(rd, t, "stiffness_variation", sp, kStiffnessVariationKeys);
  const std::string kind = rd.string(v, "kind", sp + ".kind");
  if (kind == "rectangular") {
    double contact_ratio = 0.0;
    const toml::node* cr = v.get("contact_ratio");
    if (cr && cr->as_string() && cr->as_string()->get() == "geometry") {
      if (!tooth.teeth || !(tooth.alpha > 0.0))
        rd.fail(v, "contact_ratio", sp + ".contact_ratio", "\"geometry\" needs teeth_pinion, teeth_wheel, module and pressure_angle");
      const double ha = rd.optional_quantity(v, "addendum", sp + ".addendum", Quantity::Dimensionless, 1.0);
      if (!(ha > 0.0 && ha <= 2.0)) rd.fail(v, "addendum", sp + ".addendum", "must be in (0, 2]");
      contact_ratio = geometric_contact_ratio(tooth, ha);
      if (!(contact_ratio > 1.0 && contact_ratio <= 2.0))
        rd.fail(v, "contact_ratio", sp + ".contact_ratio", "the geometry gives " + format_number(contact_ratio) + ", outside (1, 2]");
    } else {
      if (rd.has(v, "addendum")) rd.fail(v, "addendum", sp + ".addendum", "only used with contact_ratio = \"geometry\"");
      contact_ratio = rd.quantity(v, "contact_ratio", sp + ".contact_ratio", Quantity::Dimensionless);
      if (!(contact_ratio > 1.0 && contact_ratio <= 2.0))
        rd.fail(v, "contact_ratio", sp + ".contact_ratio", "must be in (1, 2] (or \"geometry\")");
    }
    const double amplitude = rd.quantity(v, "amplitude", sp + ".amplitude", Quantity::Dimensionless);
    if (!(amplitude >= 0.0 && amplitude < 1.0)) rd.fail(v, "amplitude", sp + ".amplitude", "must be in [0, 1)");
    law["stiffness_variation.contact_ratio"] = contact_ratio;
    law["stiffness_variation.amplitude"] = amplitude;
    if (rd.has(v, "harmonics")) rd.fail(v, "harmonics", sp + ".harmonics", "only used with kind = \"fourier\"");
  } else if (kind == "fourier") {
    for (const char* k : {"contact_ratio", "amplitude", "addendum"})
      if (rd.has(v, k)) rd.fail(v, k, sp + "." + k, "only used with kind = \"rectangular\"");
    const std::vector<MeshHarmonic> harmonics = rd.harmonics(v, "harmonics", sp + ".harmonics", Quantity::Dimensionless);
    const auto [lowest, where] = fourier_minimum(harmonics);
    if (!(lowest > 0.0))
      rd.fail(v, "harmonics", sp + ".harmonics",
              "the stiffness k_m (1 + sum a_n cos(n phi + phase_n)) reaches " + format_number(lowest) + " k_m <= 0 at phi = " +
                  format_number(where) + " rad");
    put_harmonics(law, "stiffness_variation.harmonics", harmonics);
  } else {
    rd.fail(v, "kind", sp + ".kind", "unknown kind (known: rectangular, fourier)");
  }
}

void read_mesh_law(const Reader& rd, const toml::table& t, const std::string& p, const ToothGeometry& tooth, Mesh& g) {
  LawArgs args{"mesh '" + g.name + "'", {g.stiffness, g.damping}, {}};
  std::map<std::string, double>& law = args.parameters;
  const bool clearance = rd.has(t, "backlash");
  if (clearance) law["backlash"] = rd.non_negative(t, "backlash", p + ".backlash", Quantity::Length);
  if (rd.has(t, "damping_in_clearance")) {
    if (!clearance) rd.fail(t, "damping_in_clearance", p + ".damping_in_clearance", "only used with backlash");
    law["damping_in_clearance"] = rd.boolean(t, "damping_in_clearance", p + ".damping_in_clearance") ? 1.0 : 0.0;
  }
  if (rd.has(t, "stiffness_variation")) read_stiffness_variation(rd, t, p, tooth, law);
  if (rd.has(t, "transmission_error")) {
    const toml::table& te = sub_table(rd, t, "transmission_error", p + ".transmission_error", kTransmissionErrorKeys);
    put_harmonics(law, "transmission_error.harmonics",
                  rd.harmonics(te, "harmonics", p + ".transmission_error.harmonics", Quantity::Length));
  }
  // The mesh phase: only for a varying stiffness or a transmission error.
  const bool needs_phase = rd.has(t, "stiffness_variation") || rd.has(t, "transmission_error");
  const std::string phase = rd.has(t, "mesh_phase") ? rd.string(t, "mesh_phase", p + ".mesh_phase") : "angle";
  if (phase != "angle" && phase != "frequency") rd.fail(t, "mesh_phase", p + ".mesh_phase", "must be \"angle\" or \"frequency\"");
  if (!needs_phase)
    for (const char* k : {"mesh_phase", "mesh_frequency", "phase_offset"})
      if (rd.has(t, k)) rd.fail(t, k, p + "." + k, "only used with stiffness_variation or transmission_error");
  const double phase_offset = rd.optional_quantity(t, "phase_offset", p + ".phase_offset", Quantity::Angle, 0.0);
  if (needs_phase) law["phase_offset"] = phase_offset;
  if (needs_phase && phase == "angle") {
    if (rd.has(t, "mesh_frequency")) rd.fail(t, "mesh_frequency", p + ".mesh_frequency", "only used with mesh_phase = \"frequency\"");
    if (!tooth.teeth)
      rd.fail(t, rd.has(t, "mesh_phase") ? "mesh_phase" : (rd.has(t, "stiffness_variation") ? "stiffness_variation" : "transmission_error"),
              p + (rd.has(t, "mesh_phase") ? ".mesh_phase" : rd.has(t, "stiffness_variation") ? ".stiffness_variation" : ".transmission_error"),
              "the angle mesh phase needs teeth_pinion (the mesh frequency is z_p times the pinion speed); give the tooth "
              "geometry or mesh_phase = \"frequency\" with mesh_frequency");
    law["teeth_pinion"] = static_cast<int>(tooth.zp);
  }
  if (needs_phase && phase == "frequency") {
    if (!rd.has(t, "mesh_frequency")) rd.fail(t, "mesh_phase", p + ".mesh_phase", "\"frequency\" needs mesh_frequency (Hz)");
    law["mesh_frequency"] = rd.positive(t, "mesh_frequency", p + ".mesh_frequency", Quantity::Frequency);
  }
  if (!clearance && !needs_phase) return;  // a linear mesh
  const char* key = clearance ? "backlash" : "stiffness_variation";
  if (g.law) rd.fail(t, key, p + "." + key, "give either law or the mesh keys backlash/stiffness_variation/transmission_error, not both");
  try {
    g.law = make_element_law("gear_mesh", args);
  } catch (const InputError& e) {
    rd.fail(t, key, p + "." + key, e.what());
  }
}

Mesh read_mesh(const Reader& rd, const toml::table& t, std::size_t i, const Model& m) {
  const std::string p = element_path("mesh", t, i);
  rd.check_keys(t, kMeshKeys, p + ".");
  Mesh g;
  g.name = rd.string(t, "name", p + ".name");
  for (const Mesh& o : m.meshes)
    if (o.name == g.name) rd.fail(t, "name", p + ".name", "duplicate mesh name");
  g.pinion = rotor_ref(rd, m, t, "pinion", p + ".pinion");
  g.wheel = rotor_ref(rd, m, t, "wheel", p + ".wheel");
  if (g.pinion == g.wheel) rd.fail(t, "wheel", p + ".wheel", "a mesh must connect two different rotors");
  const ToothGeometry tooth = read_tooth_geometry(rd, t, p);
  read_base_radii(rd, t, p, tooth, g);
  g.stiffness = mesh_stiffness(rd, t, p, tooth);
  const double jp = m.rotors[g.pinion].inertia, jw = m.rotors[g.wheel].inertia;
  g.damping = damping(rd, t, p, Quantity::LinearDamping, [&](double xi) {
    return mesh_damping_from_ratio(xi, g.stiffness, g.base_radius_pinion, jp, g.base_radius_wheel, jw);
  });
  g.law = element_law(rd, t, p, "mesh '" + g.name + "'", {g.stiffness, g.damping});
  read_mesh_law(rd, t, p, tooth, g);
  return g;
}

void read_meshes(const Reader& rd, const toml::table& root, Model& m) {
  each_table(rd, root, "mesh", [&](const toml::table& t, std::size_t i) { m.meshes.push_back(read_mesh(rd, t, i, m)); });
}

// ---- [[ground]] ----------------------------------------------------------------------------

const Keys kGroundKeys{"name", "rotor", "stiffness", "damping", "damping_ratio", "law", "law_parameters"};

Ground read_ground(const Reader& rd, const toml::table& t, std::size_t i, const Model& m) {
  std::string p = "ground[" + std::to_string(i) + "]";
  rd.check_keys(t, kGroundKeys, p + ".");
  Ground g;
  g.rotor = rotor_ref(rd, m, t, "rotor", p + ".rotor");
  p = "ground." + m.rotors[g.rotor].name;
  for (const Ground& o : m.grounds)
    if (o.rotor == g.rotor) rd.fail(t, "rotor", p + ".rotor", "this rotor already has a [[ground]]");
  g.name = rd.has(t, "name") ? rd.string(t, "name", p + ".name") : m.rotors[g.rotor].name;
  g.stiffness = rd.has(t, "stiffness") ? rd.non_negative(t, "stiffness", p + ".stiffness", Quantity::TorsionalStiffness) : 0.0;
  const double j = m.rotors[g.rotor].inertia;
  g.damping = damping(rd, t, p, Quantity::TorsionalDamping, [&](double xi) {
    if (!(g.stiffness > 0.0)) rd.fail(t, "damping_ratio", p + ".damping_ratio", "a damping ratio needs stiffness > 0");
    return 2.0 * xi * std::sqrt(g.stiffness * j);
  });
  if (!(g.stiffness > 0.0 || g.damping > 0.0)) rd.fail(t, "rotor", p + ".rotor", "a ground needs stiffness or damping > 0");
  g.law = element_law(rd, t, p, "ground '" + g.name + "'", {g.stiffness, g.damping});
  return g;
}

void read_grounds(const Reader& rd, const toml::table& root, Model& m) {
  each_table(rd, root, "ground", [&](const toml::table& t, std::size_t i) { m.grounds.push_back(read_ground(rd, t, i, m)); });
}

// ---- [[torque]] ----------------------------------------------------------------------------

const Keys kTorqueKeys{"rotor", "value", "schedule", "ramp", "amplitude", "frequency", "phase"};

TorqueLoad read_torque(const Reader& rd, const toml::table& t, std::size_t i, const Model& m) {
  const std::string p = "torque." + std::to_string(i);
  rd.check_keys(t, kTorqueKeys, p + ".");
  TorqueLoad l;
  l.rotor = rotor_ref(rd, m, t, "rotor", p + ".rotor");
  bool any = false;
  if (rd.has(t, "value")) { l.value = rd.quantity(t, "value", p + ".value", Quantity::Torque); any = true; }
  if (rd.has(t, "schedule")) { l.schedule = rd.series(t, "schedule", p + ".schedule"); any = true; }
  if (rd.has(t, "ramp")) { l.ramp = rd.series(t, "ramp", p + ".ramp"); any = true; }
  if (rd.has(t, "amplitude") || rd.has(t, "frequency") || rd.has(t, "phase")) {
    l.amplitude = rd.quantity(t, "amplitude", p + ".amplitude", Quantity::Torque);
    l.frequency_hz = rd.non_negative(t, "frequency", p + ".frequency", Quantity::Frequency);
    l.phase = rd.optional_quantity(t, "phase", p + ".phase", Quantity::Angle, 0.0);
    any = true;
  }
  if (!any) rd.fail(t, "value", p + ".value", "missing: give value, schedule, ramp or amplitude + frequency");
  return l;
}

void read_torques(const Reader& rd, const toml::table& root, Model& m) {
  each_table(rd, root, "torque", [&](const toml::table& t, std::size_t i) { m.torques.push_back(read_torque(rd, t, i, m)); });
}

// ---- [simulation] --------------------------------------------------------------------------
//
// One row per key in kSimulationRows. A number row reads its quantity (a bare number is SI), lets
// its check reject the value and stores it in its member; any other key (integer, boolean, word,
// table, "auto") has a parse of its own that reads and stores it. Rows run in table order, so a
// check may use the settings of the rows above it; `then` runs whether or not the key is given.

// The [simulation] key a row is reading.
struct SimulationField {
  const Reader& rd;
  const toml::table& t;
  const char* key;
  std::string path;  // "simulation.KEY", as messages name it
  const Model& m;    // the model read so far (rotors)
  [[noreturn]] void fail(const std::string& msg) const { rd.fail(t, key, path, msg); }
};

using SimulationCheck = std::string (*)(double v, const SimulationSettings& s);  // "" or what is wrong
using SimulationParse = void (*)(const SimulationField& f, SimulationSettings& s);
using SimulationThen = void (*)(const SimulationField& f, const SimulationSettings& s);

struct SimulationRow {
  const char* key;
  Quantity quantity;                    // number rows: the value's unit
  SimulationCheck check;                // number rows: the range
  double SimulationSettings::*member;   // number rows: where the value goes
  SimulationParse parse;                // other rows: reads and stores the value itself
  SimulationThen then;                  // optional: a check across keys, run after the row
};

constexpr SimulationRow number(const char* key, double SimulationSettings::*member, Quantity q, SimulationCheck check,
                               SimulationThen then = nullptr) {
  return {key, q, check, member, nullptr, then};
}
constexpr SimulationRow custom(const char* key, SimulationParse parse) {
  return {key, Quantity::Dimensionless, nullptr, nullptr, parse, nullptr};
}

std::string check_positive(double v, const SimulationSettings&) { return v > 0.0 ? "" : "must be > 0"; }
std::string check_non_negative(double v, const SimulationSettings&) { return v < 0.0 ? "must be >= 0" : ""; }
std::string check_rtol(double v, const SimulationSettings&) {
  return v >= 1e-14 && v < 1.0 ? "" : "must be in [1e-14, 1) (double precision cannot do better than ~1e-14)";
}
std::string check_atol(double v, const SimulationSettings&) { return v > 0.0 && v < 1.0 ? "" : "must be in (0, 1) rad"; }

void dt_within_t_end(const SimulationField& f, const SimulationSettings& s) {
  if (s.dt > s.t_end)
    f.rd.fail(f.t, f.rd.has(f.t, "dt") ? "dt" : "t_end", "simulation.dt",
              "the output step dt must not exceed t_end = " + format_number(s.t_end) + " s");
}

template <long SimulationSettings::*Member, long Lo, long Hi>
void whole_number(const SimulationField& f, SimulationSettings& s) {
  s.*Member = f.rd.integer(f.t, f.key, f.path, Lo, Hi);
}

template <bool SimulationSettings::*Member>
void flag(const SimulationField& f, SimulationSettings& s) {
  s.*Member = f.rd.boolean(f.t, f.key, f.path);
}

// A solver of the registry (solver_registry.hpp).
void read_solver(const SimulationField& f, SimulationSettings& s) {
  const std::string name = f.rd.string(f.t, f.key, f.path);
  try {
    s.solver = find_solver(name).kind;
  } catch (const InputError&) {
    f.fail("unknown solver (known: " + solver_names() + ")");
  }
  s.solver_source = f.rd.context(f.t, f.key, f.path);
}

void read_method(const SimulationField& f, SimulationSettings& s) {
  const std::string name = f.rd.string(f.t, f.key, f.path);
  if (name != "bdf" && name != "adams") f.fail("unknown method (known: bdf, adams)");
  s.method = parse_cvode_method(name);
}

void read_max_order(const SimulationField& f, SimulationSettings& s) {
  s.max_order = static_cast<int>(f.rd.integer(f.t, f.key, f.path, 0, s.method == CvodeMethod::Adams ? 12 : 5));
}

// A time, 0 (no limit) or "auto" (stored as < 0: cvode_auto_max_step).
void read_max_step(const SimulationField& f, SimulationSettings& s) {
  const auto* str = f.t.get(f.key)->as_string();
  if (str && str->get() == "auto") {
    s.max_step = -1.0;  // CvodeOptions::max_step < 0: the automatic stability cap
    return;
  }
  if (str && (str->get().empty() || !(std::isdigit(static_cast<unsigned char>(str->get()[0])) || str->get()[0] == '.')))
    f.fail("expected a time (e.g. \"20 us\"), 0 (no limit) or \"auto\"");
  s.max_step = f.rd.non_negative(f.t, f.key, f.path, Quantity::Time);
  if (s.max_step > s.t_end) f.fail("must not exceed t_end = " + format_number(s.t_end) + " s");
}

void read_initial_state(const SimulationField& f, SimulationSettings& s) {
  const std::string v = f.rd.string(f.t, f.key, f.path);
  if (v == "rest") s.initial_state = InitialState::Rest;
  else if (v == "quasi-static") s.initial_state = InitialState::QuasiStatic;
  else if (v == "deflections") s.initial_state = InitialState::Deflections;
  else f.fail("must be \"rest\", \"quasi-static\" or \"deflections\"");
}

// [simulation.initial_deflection] / [simulation.initial_deflection_rate]: tables mesh, shaft and
// ground of NAME = value (meshes m and m/s, shafts and grounds rad and rad/s). Only with
// initial_state = "deflections" (checked after the rows).
template <bool Rate>
void read_initial_deflection(const SimulationField& f, SimulationSettings& s) {
  const toml::table* top = f.t.get(f.key)->as_table();
  if (!top) f.fail("expected tables mesh, shaft and ground of NAME = value");
  for (auto&& [kk, kv] : *top) {
    const std::string kind(kk.str());
    const std::string kpath = f.path + "." + kind;
    if (kind != "mesh" && kind != "shaft" && kind != "ground")
      f.rd.fail(*top, kind, kpath, "unknown element kind (known: mesh, shaft, ground)");
    const toml::table* et = kv.as_table();
    if (!et) f.rd.fail(*top, kind, kpath, "expected a table of NAME = value");
    for (auto&& [nk, nv] : *et) {
      const std::string name(nk.str()), path = kpath + "." + name;
      bool known = false;
      if (kind == "mesh") for (const Mesh& x : f.m.meshes) known = known || x.name == name;
      if (kind == "shaft") for (const Shaft& x : f.m.shafts) known = known || x.name == name;
      if (kind == "ground") for (const Ground& x : f.m.grounds) known = known || x.name == name;
      if (!known) f.rd.fail(*et, name, path, "no " + kind + " named '" + name + "'");
      const Quantity q = kind == "mesh" ? (Rate ? Quantity::Velocity : Quantity::Length)
                                        : (Rate ? Quantity::AngularVelocity : Quantity::Angle);
      (Rate ? s.initial_deflection_rate : s.initial_deflection)[kind + "." + name] = f.rd.quantity(*et, name, path, q);
    }
  }
}

// A table rotor = speed (rad/s).
void read_initial_speed(const SimulationField& f, SimulationSettings& s) {
  const toml::table* st = f.t.get(f.key)->as_table();
  if (!st) f.fail("expected a table of rotor = speed");
  for (auto&& [k, v] : *st) {
    const std::string rotor(k.str());
    const std::string path = f.path + "." + rotor;
    bool known = false;
    for (const Rotor& r : f.m.rotors) known = known || r.name == rotor;
    if (!known) f.rd.fail(*st, rotor, path, "no rotor named '" + rotor + "'");
    s.initial_speed[rotor] = f.rd.quantity(*st, rotor, path, Quantity::AngularVelocity);
  }
}

using Sim = SimulationSettings;
constexpr SimulationRow kSimulationRows[] = {
    //     key            member           unit                     range               then
    number("t_end",       &Sim::t_end,       Quantity::Time,          check_positive),
    number("dt",          &Sim::dt,          Quantity::Time,          check_positive,     dt_within_t_end),
    number("rtol",        &Sim::rtol,        Quantity::Dimensionless, check_rtol),
    number("atol",        &Sim::atol,        Quantity::Angle,         check_atol),
    custom("solver",      read_solver),
    custom("method",      read_method),
    custom("max_order",   read_max_order),  // after method: its limit depends on it
    custom("max_steps",   whole_number<&Sim::max_steps, 1, 2000000000L>),
    custom("max_samples", whole_number<&Sim::max_samples, 1, 2000000000L>),
    number("wall_budget", &Sim::wall_budget, Quantity::Time,          check_non_negative),
    custom("stab_lim_det", flag<&Sim::stab_lim_det>),
    custom("max_step",    read_max_step),  // after t_end
    custom("initial_state", read_initial_state),
    custom("initial_speed", read_initial_speed),
    custom("initial_deflection", read_initial_deflection<false>),
    custom("initial_deflection_rate", read_initial_deflection<true>),
};

const Keys kSimulationKeys = [] {
  Keys k;
  for (const SimulationRow& row : kSimulationRows) k.insert(row.key);
  return k;
}();

void read_number(const SimulationField& f, const SimulationRow& row, SimulationSettings& s) {
  const double v = f.rd.quantity(f.t, f.key, f.path, row.quantity);
  if (const std::string bad = row.check(v, s); !bad.empty()) f.fail(bad);
  s.*row.member = v;
}

void read_simulation(const Reader& rd, const toml::table& root, Model& m) {
  SimulationSettings& s = m.simulation;
  s.solver_source = rd.file();  // the default solver; read_solver names the key that chose another
  if (const toml::node* n = root.get("simulation")) {
    const toml::table* t = n->as_table();
    if (!t) rd.fail_at(n, "[simulation] must be a table");
    rd.check_keys(*t, kSimulationKeys, "simulation.");
    for (const SimulationRow& row : kSimulationRows) {
      const SimulationField f{rd, *t, row.key, std::string("simulation.") + row.key, m};
      if (rd.has(*t, row.key)) {
        if (row.parse) row.parse(f, s);
        else read_number(f, row, s);
      }
      if (row.then) row.then(f, s);
    }
    for (const char* key : {"initial_deflection", "initial_deflection_rate"})
      if (rd.has(*t, key) && s.initial_state != InitialState::Deflections)
        rd.fail(*t, key, std::string("simulation.") + key, "only used with initial_state = \"deflections\"");
  }
  // Reject runs whose grid alone would be absurd before any solver allocates it.
  const double samples = output_sample_count(s.t_end, s.dt);
  if (samples > static_cast<double>(s.max_samples))
    throw InputError(rd.file() + ": simulation.dt = " + format_number(s.dt) + " s with t_end = " + format_number(s.t_end) +
                     " s gives " + format_number(samples) + " output samples, more than simulation.max_samples = " +
                     std::to_string(s.max_samples));
}


// ---- [damping] -----------------------------------------------------------------------------

const Keys kDampingKeys{"model", "alpha", "beta", "fit_modes", "ratios", "eta", "equivalent_at"};

// The keys each damping model takes (besides `model`).
const Keys& damping_keys_of(DampingKind k) {
  static const Keys none, rayleigh{"alpha", "beta", "fit_modes", "ratios"}, modal{"ratios"}, hysteretic{"eta", "equivalent_at"};
  switch (k) {
    case DampingKind::Rayleigh: return rayleigh;
    case DampingKind::Modal: return modal;
    case DampingKind::Hysteretic: return hysteretic;
    default: return none;
  }
}

std::vector<double> ratio_list(const Reader& rd, const toml::table& t) {
  const toml::node* n = t.get("ratios");
  std::vector<double> out;
  if (const toml::array* a = n->as_array()) {
    if (a->empty()) rd.fail(t, "ratios", "damping.ratios", "expected a damping ratio or a non-empty array of them");
    for (std::size_t i = 0; i < a->size(); ++i) {
      toml::table item;
      item.insert("r", *a->get(i));
      const double r = rd.quantity(item, "r", "damping.ratios", Quantity::Dimensionless);
      if (r < 0.0) rd.fail(t, "ratios", "damping.ratios", "entry " + std::to_string(i) + " is negative");
      out.push_back(r);
    }
  } else {
    out.push_back(rd.non_negative(t, "ratios", "damping.ratios", Quantity::Dimensionless));
  }
  return out;
}

std::vector<int> mode_list(const Reader& rd, const toml::table& t) {
  const toml::array* a = t.get("fit_modes")->as_array();
  if (!a || a->size() < 2) rd.fail(t, "fit_modes", "damping.fit_modes", "expected an array of at least two mode numbers (as `geardyn modes` prints them)");
  std::vector<int> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto v = (*a)[i].value<std::int64_t>();
    if (!v || !(*a)[i].is_integer() || *v < 1 || *v > 100000)
      rd.fail(t, "fit_modes", "damping.fit_modes", "entry " + std::to_string(i) + " is not a mode number (an integer >= 1)");
    out.push_back(static_cast<int>(*v));
  }
  return out;
}

// eta = 0.02 (every element) or eta = { mesh = { main = 0.05 }, shaft = { I = 0.01 } } (the rest 0).
void read_loss_factors(const Reader& rd, const toml::table& t, const Model& m, DampingSpec& s) {
  const toml::table* kinds = t.get("eta")->as_table();
  if (!kinds) {
    s.eta = rd.non_negative(t, "eta", "damping.eta", Quantity::Dimensionless);
    return;
  }
  rd.check_keys(*kinds, Keys{"shaft", "mesh", "ground"}, "damping.eta.");
  for (auto&& [kk, kv] : *kinds) {
    const std::string kind(kk.str());
    const toml::table* names = kv.as_table();
    if (!names) rd.fail(*kinds, kind, "damping.eta." + kind, "expected a table of loss factors by " + kind + " name");
    Keys known;
    if (kind == "shaft") for (const Shaft& x : m.shafts) known.insert(x.name);
    if (kind == "mesh") for (const Mesh& x : m.meshes) known.insert(x.name);
    if (kind == "ground") for (const Ground& x : m.grounds) known.insert(x.name);
    rd.check_keys(*names, known, "damping.eta." + kind + ".");
    for (auto&& [nk, nv] : *names) {
      const std::string name(nk.str());
      s.element_eta[{kind, name}] = rd.non_negative(*names, name, "damping.eta." + kind + "." + name, Quantity::Dimensionless);
    }
  }
}

// The [damping] table as a spec (kind Elements when there is none).
DampingSpec read_damping_spec(const Reader& rd, const toml::table& root, const Model& m) {
  DampingSpec s;
  const toml::node* n = root.get("damping");
  if (!n) return s;
  const toml::table* tp = n->as_table();
  if (!tp) rd.fail_at(n, "'damping' must be a [damping] table");
  const toml::table& t = *tp;
  rd.check_keys(t, kDampingKeys, "damping.");
  s.source = rd.location(&t);
  for (auto&& [k, v] : t) {
    const auto o = rd.origin.find({&t, std::string(k.str())});
    s.key_source[std::string(k.str())] = o != rd.origin.end() ? o->second : rd.location(&v);
  }
  if (rd.has(t, "model")) {
    const std::string name = rd.string(t, "model", "damping.model");
    std::string known;
    bool found = false;
    for (const auto& [nm, kind] : damping_kinds()) {
      known += (known.empty() ? "" : ", ") + nm;
      if (nm == name) { s.kind = kind; found = true; }
    }
    if (!found) rd.fail(t, "model", "damping.model", "unknown damping model (known: " + known + ")");
  }
  const Keys& allowed = damping_keys_of(s.kind);
  for (const std::string& k : kDampingKeys)
    if (k != "model" && rd.has(t, k) && !allowed.count(k))
      rd.fail(t, k, "damping." + k, "does not apply to damping.model = \"" + damping_kind_name(s.kind) + "\"");
  switch (s.kind) {
    case DampingKind::Rayleigh:
      if (rd.has(t, "fit_modes")) {
        if (rd.has(t, "alpha") || rd.has(t, "beta"))
          rd.fail(t, rd.has(t, "alpha") ? "alpha" : "beta", rd.has(t, "alpha") ? "damping.alpha" : "damping.beta",
                  "give alpha and beta, or fit_modes (with or without ratios), not both");
        s.fit_modes = mode_list(rd, t);
        if (rd.has(t, "ratios")) s.ratios = ratio_list(rd, t);
      } else {
        if (rd.has(t, "ratios")) rd.fail(t, "ratios", "damping.ratios", "ratios of a Rayleigh model need fit_modes (the modes they belong to)");
        s.given_coefficients = rd.has(t, "alpha") || rd.has(t, "beta");  // neither: the default fit (damping.hpp)
        s.alpha = rd.has(t, "alpha") ? rd.non_negative(t, "alpha", "damping.alpha", Quantity::InverseTime) : 0.0;
        s.beta = rd.has(t, "beta") ? rd.non_negative(t, "beta", "damping.beta", Quantity::Time) : 0.0;
      }
      break;
    case DampingKind::Modal:
      if (rd.has(t, "ratios")) s.ratios = ratio_list(rd, t);  // none: the default (damping.hpp)
      break;
    case DampingKind::Hysteretic:
      if (!rd.has(t, "eta")) rd.fail(t, "eta", "damping.eta", "missing: a hysteretic model needs the loss factor eta (one value, or a table by element)");
      read_loss_factors(rd, t, m, s);
      if (rd.has(t, "equivalent_at")) s.equivalent_at_hz = rd.positive(t, "equivalent_at", "damping.equivalent_at", Quantity::Frequency);
      break;
    default: break;
  }
  return s;
}

void read_no_section(const Reader&, const toml::table&, Model&) {}  // [damping]: read after validate()

// ---- the file ------------------------------------------------------------------------------

// The sections in reading order (a section may use what earlier ones read: rotors first).
struct Section {
  const char* name;  // the root key: [name] or [[name]]
  const Keys* keys;  // the keys its tables may hold
  void (*read)(const Reader& rd, const toml::table& root, Model& m);
};
const Section kSections[] = {
    {"model", &kModelKeys, read_model_table}, {"rotor", &kRotorKeys, read_rotors},    {"shaft", &kShaftKeys, read_shafts},
    {"mesh", &kMeshKeys, read_meshes},        {"ground", &kGroundKeys, read_grounds}, {"torque", &kTorqueKeys, read_torques},
    {"simulation", &kSimulationKeys, read_simulation}, {"damping", &kDampingKeys, read_no_section},
};

const Keys kRootKeys = [] {
  Keys k;
  for (const Section& s : kSections) k.insert(s.name);
  return k;
}();

// The keys the tables of section `kind` may hold, or nullptr for no such section.
const Keys* section_keys(const std::string& kind) {
  for (const Section& s : kSections)
    if (kind == s.name) return s.keys;
  return nullptr;
}

Model read_model(const Reader& rd, const toml::table& root) {
  Model m;
  m.source = rd.file();
  rd.check_keys(root, kRootKeys, "");
  for (const Section& s : kSections) s.read(rd, root, m);
  auto checked = [&] {
    try {
      validate(m);
    } catch (const InputError& e) {
      throw InputError(rd.file() + ": " + e.what());
    }
  };
  checked();
  const DampingSpec damping = read_damping_spec(rd, root, m);
  if (damping.kind != DampingKind::Elements) {
    m.damping_model = make_damping_model(damping, m);
    checked();  // nonlinear laws refuse a model-level damping model
  }
  return m;
}

// Parses an override's VALUE as a TOML value, or else takes it as a string.
toml::node_view<toml::node> parsed_value(toml::table& holder, const std::string& value) {
  try {
    const std::string doc = "v = " + value;
    if (unsafe_non_ascii_line(doc) != 0) throw std::invalid_argument("not TOML");  // see unsafe_non_ascii_line
    holder = toml::parse(doc);
  } catch (const std::exception&) {
    holder = toml::table{};
    holder.insert("v", value);
  }
  return holder["v"];
}

// A 0-based array position in a --set key (harmonics.0.1), or InputError.
std::size_t array_index(const std::string& part, const toml::array& a, const std::string& origin) {
  std::size_t idx = 0, used = 0;
  try {
    idx = std::stoul(part, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != part.size())
    throw InputError(origin + ": '" + part + "' must be a 0-based position in an array of " + std::to_string(a.size()));
  if (idx >= a.size())
    throw InputError(origin + ": position " + part + " is past the end of an array of " + std::to_string(a.size()));
  return idx;
}

// The table or array parts[from .. size−2] names inside t, each table level created when the file
// has none: the container a dotted --set key such as simulation.initial_deflection.mesh.main or
// mesh.main.stiffness_variation.harmonics.0.1 ends in. Arrays are entered by 0-based position.
toml::node* nested_table(toml::table* t, const std::vector<std::string>& parts, std::size_t from, const std::string& origin) {
  toml::node* cur = t;
  for (std::size_t i = from; i + 1 < parts.size(); ++i) {
    if (toml::array* a = cur->as_array()) {
      cur = &(*a)[array_index(parts[i], *a, origin)];
      continue;
    }
    toml::table* tt = cur->as_table();
    if (!tt) throw InputError(origin + ": '" + parts[i - 1] + "' is not a table or array in the model file");
    toml::node* n = tt->get(parts[i]);
    if (!n) {
      tt->insert(parts[i], toml::table{});
      n = tt->get(parts[i]);
    }
    if (!n->as_table() && !n->as_array()) throw InputError(origin + ": '" + parts[i] + "' is not a table or array in the model file");
    cur = n;
  }
  if (!cur->as_table() && !cur->as_array())
    throw InputError(origin + ": '" + parts[parts.size() - 2] + "' is not a table or array in the model file");
  return cur;
}

// The table simulation.KEY / model.KEY (or a nested one: simulation.initial_speed.ROTOR,
// simulation.initial_deflection.mesh.NAME) addresses, created when the file has none.
toml::node* section_target(toml::table& root, const std::vector<std::string>& parts, const std::string& origin) {
  const std::string& kind = parts[0];
  if (parts.size() < 2 || (parts.size() > 2 && kind != "simulation" && kind != "damping"))
    throw InputError(origin + ": malformed key (expected " + kind + ".KEY" +
                     (kind == "simulation" ? ", simulation.initial_speed.ROTOR or simulation.initial_deflection.KIND.NAME" : "") + ")");
  toml::table* t = root.get_as<toml::table>(kind);
  if (!t) {
    root.insert(kind, toml::table{});
    t = root.get_as<toml::table>(kind);
  }
  return nested_table(t, parts, 1, origin);
}

// The [[KIND]] tables KIND.SEL.KEY addresses: SEL is a name (a rotor for grounds, a 0-based
// position for torques) or `*` for all of them. At least one, or InputError.
std::vector<toml::table*> element_targets(toml::table& root, const std::vector<std::string>& parts, const std::string& origin) {
  const std::string& kind = parts[0];
  if (parts.size() < 3) throw InputError(origin + ": malformed key (expected " + kind + "." + (kind == "torque" ? "N" : kind == "ground" ? "ROTOR" : "NAME") + ".KEY)");
  const std::string& sel = parts[1];
  std::vector<toml::table*> targets;
  std::vector<std::string> names;  // of that kind, for the did-you-mean
  toml::array* a = root.get_as<toml::array>(kind);
  if (kind == "torque" && sel != "*") {
    std::size_t idx = 0;
    try {
      std::size_t used = 0;
      idx = std::stoul(sel, &used);
      if (used != sel.size()) throw std::invalid_argument("x");
    } catch (const std::exception&) {
      throw InputError(origin + ": torque entries are addressed by their 0-based position (torque.0.value), not '" + sel + "'");
    }
    if (a && idx < a->size() && (*a)[idx].as_table()) targets.push_back((*a)[idx].as_table());
  } else if (a) {
    for (auto& n : *a) {
      toml::table* t = n.as_table();
      if (!t) continue;
      const char* id = kind == "ground" ? "rotor" : "name";
      const toml::node* nm = t->get(id);
      if (nm && nm->as_string()) names.push_back(nm->as_string()->get());
      if (sel == "*" || (nm && nm->as_string() && nm->as_string()->get() == sel)) targets.push_back(t);
    }
  }
  if (targets.empty())
    throw InputError(origin + ": no " + kind + (sel == "*" ? "" : kind == "torque" ? " number " + sel : kind == "ground" ? " on rotor '" + sel + "'" : " named '" + sel + "'") + " in the model" +
                     (sel == "*" ? "" : did_you_mean(sel, names)));
  return targets;
}

void apply_override(Reader& rd, toml::table& root, const Override& o) {
  const std::string origin = o.origin.empty() ? "--set " + o.key + "=" + o.value : o.origin;
  std::vector<std::string> parts{""};
  for (char c : o.key) {
    if (c == '.') parts.emplace_back();
    else parts.back() += c;
  }
  for (const auto& p : parts)
    if (p.empty()) throw InputError(origin + ": malformed key (expected KIND.NAME.KEY, simulation.KEY, model.KEY or damping.KEY)");
  const std::string& kind = parts[0];
  std::vector<toml::node*> targets;
  if (kind == "simulation" || kind == "model" || kind == "damping") targets.push_back(section_target(root, parts, origin));
  else if (kind == "rotor" || kind == "shaft" || kind == "mesh" || kind == "ground" || kind == "torque")
    for (toml::table* t : element_targets(root, parts, origin)) targets.push_back(nested_table(t, parts, 2, origin));
  else throw InputError(origin + ": unknown kind '" + kind + "' (known: rotor, shaft, mesh, ground, torque, simulation, model, damping)");

  const std::string& key = parts.back();
  for (toml::node* target : targets) {
    toml::table holder;
    auto v = parsed_value(holder, o.value);
    if (toml::array* a = target->as_array()) {  // an array element: harmonics.0.1
      const std::size_t idx = array_index(key, *a, origin);
      a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(idx), *v.node());
      continue;
    }
    toml::table* t = target->as_table();
    // A value that is otherwise derived replaces its derivation.
    auto drop = [&](const Keys& ks) {
      for (const auto& k : ks) t->erase(k);
    };
    if (kind == "shaft" && key == "stiffness") drop(kShaftGeometry);
    if (kind == "mesh" && key == "stiffness") drop(kMeshStiffnessModel);
    if (kind == "damping" && parts.size() == 2) {
      // Another model starts afresh (a key means different things in two models: Rayleigh's ratios
      // belong to its fit_modes, modal ratios to every elastic mode); new coefficients replace a
      // fit, and a new fit replaces the coefficients and the old fit's ratios.
      const toml::node* old_model = t->get("model");
      const std::string before = old_model && old_model->as_string() ? old_model->as_string()->get() : "elements";
      if (key == "model" && v.node()->value<std::string>() != before) drop(kDampingKeys);
      if (key == "alpha" || key == "beta") drop({"fit_modes", "ratios"});
      if (key == "fit_modes") drop({"alpha", "beta", "ratios"});
    }
    if (key == "damping") t->erase("damping_ratio");
    if (key == "damping_ratio") t->erase("damping");
    t->insert_or_assign(key, *v.node());
    rd.origin[{t, key}] = origin;
  }
}

Model load(const std::string& text, const std::string& source, const std::vector<Override>& overrides) {
  toml::table root;
  if (const std::size_t line = unsafe_non_ascii_line(text))
    throw InputError(source + ":" + std::to_string(line) +
                     ": TOML syntax error: non-ASCII character outside a string or comment");
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::string d(e.description());
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " + d);
  }
  Reader rd(source);
  for (const Override& o : overrides) apply_override(rd, root, o);
  return read_model(rd, root);
}

}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + text + ": expected KEY=VALUE (e.g. mesh.main.damping_ratio=0.1)");
  Override o{text.substr(0, eq), text.substr(eq + 1)};
  while (!o.key.empty() && o.key.back() == ' ') o.key.pop_back();
  while (!o.value.empty() && o.value.front() == ' ') o.value.erase(0, 1);
  if (o.value.empty()) throw InputError("--set " + text + ": empty value");
  return o;
}

std::string read_model_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a model file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the model file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read the model file (is it a directory?)");
  if (static_cast<std::size_t>(size) > kMaxFileBytes)
    throw InputError(path + ": the model file is " + std::to_string(size) + " bytes; refusing files over 16 MiB");
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) throw InputError(path + ": cannot read the model file");
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(path + ": the model file is empty");
  return text;
}

Model load_model_file(const std::string& path, const std::vector<Override>& overrides) {
  return load(read_model_text(path), path, overrides);
}

void check_override_key(const std::string& toml_text, const std::string& source_name, const std::string& key,
                        const std::string& label) {
  if (toml_text.size() > kMaxFileBytes || unsafe_non_ascii_line(toml_text)) return;  // load() reports these
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error&) {
    return;  // load() reports it
  }
  Reader rd(source_name);
  const std::string where = label + " " + key + ": ";
  try {
    Override probe;
    probe.key = key;
    probe.value = "0";
    apply_override(rd, root, probe);
  } catch (const InputError& e) {
    const std::string m = e.what();
    const auto colon = m.find(": ");
    throw InputError(where + (colon == std::string::npos ? m : m.substr(colon + 2)));
  }
  // The key of the section's table: KIND.KEY… for simulation and model, KIND.NAME.KEY… for
  // elements; what a nested table holds (rotor and element names) is checked on load.
  std::vector<std::string> parts{""};
  for (char c : key) {
    if (c == '.') parts.emplace_back();
    else parts.back() += c;
  }
  const std::string& kind = parts[0];
  const bool section = kind == "simulation" || kind == "model" || kind == "damping";
  const std::string& last = parts[std::min(parts.size() - 1, std::size_t(section ? 1 : 2))];
  const Keys* allowed = section_keys(kind);
  if (allowed && !allowed->count(last))
    throw InputError(where + "unknown key '" + key + "'" + suggestion(last, *allowed));
}

std::optional<double> model_value(const std::string& toml_text, const std::string& source_name, const std::string& key,
                                  const std::string& label, const std::vector<Override>& overrides, std::string* si_unit) {
  // The quantity of every numeric key the readers above know ("" where it depends on the law or
  // has none: law_parameters are SI numbers, harmonics rows mix units).
  static const std::map<std::string, Quantity> kQuantity{
      {"rotor.inertia", Quantity::Inertia},
      {"shaft.stiffness", Quantity::TorsionalStiffness}, {"shaft.damping", Quantity::TorsionalDamping},
      {"shaft.damping_ratio", Quantity::Dimensionless}, {"shaft.diameter", Quantity::Length},
      {"shaft.length", Quantity::Length}, {"shaft.shear_modulus", Quantity::Pressure},
      {"mesh.stiffness", Quantity::LinearStiffness}, {"mesh.damping", Quantity::LinearDamping},
      {"mesh.damping_ratio", Quantity::Dimensionless}, {"mesh.base_radius_pinion", Quantity::Length},
      {"mesh.base_radius_wheel", Quantity::Length}, {"mesh.module", Quantity::Length},
      {"mesh.pressure_angle", Quantity::Angle}, {"mesh.operating_pressure_angle", Quantity::Angle},
      {"mesh.helix_angle", Quantity::Angle}, {"mesh.pitch_diameter_pinion", Quantity::Length},
      {"mesh.youngs_modulus", Quantity::Pressure}, {"mesh.youngs_modulus_pinion", Quantity::Pressure},
      {"mesh.youngs_modulus_wheel", Quantity::Pressure}, {"mesh.poisson_ratio", Quantity::Dimensionless},
      {"mesh.poisson_ratio_pinion", Quantity::Dimensionless}, {"mesh.poisson_ratio_wheel", Quantity::Dimensionless},
      {"mesh.ratio", Quantity::Dimensionless}, {"mesh.teeth_pinion", Quantity::Dimensionless},
      {"mesh.teeth_wheel", Quantity::Dimensionless}, {"mesh.backlash", Quantity::Length},
      {"mesh.mesh_frequency", Quantity::Frequency}, {"mesh.phase_offset", Quantity::Angle},
      {"mesh.stiffness_variation.amplitude", Quantity::Dimensionless},
      {"mesh.stiffness_variation.contact_ratio", Quantity::Dimensionless},
      {"mesh.stiffness_variation.addendum", Quantity::Dimensionless},
      {"ground.stiffness", Quantity::TorsionalStiffness}, {"ground.damping", Quantity::TorsionalDamping},
      {"ground.damping_ratio", Quantity::Dimensionless},
      {"torque.value", Quantity::Torque}, {"torque.amplitude", Quantity::Torque},
      {"torque.frequency", Quantity::Frequency}, {"torque.phase", Quantity::Angle},
  };
  if (si_unit) si_unit->clear();
  if (toml_text.size() > kMaxFileBytes || unsafe_non_ascii_line(toml_text)) load_model_string(toml_text, source_name);
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error&) {
    load_model_string(toml_text, source_name);  // reports the syntax error as every reader does
  }
  Reader rd(source_name);
  for (const Override& o : overrides) apply_override(rd, root, o);
  const std::string origin = label + " " + key;
  std::vector<std::string> parts{""};
  for (char c : key) {
    if (c == '.') parts.emplace_back();
    else parts.back() += c;
  }
  for (const auto& p : parts)
    if (p.empty()) throw InputError(origin + ": malformed key (expected KIND.NAME.KEY, simulation.KEY, model.KEY or damping.KEY)");
  const std::string& kind = parts[0];
  std::vector<toml::node*> containers;
  std::string generic;  // KIND.KEY…: the key without the element's name
  if (kind == "simulation" || kind == "model" || kind == "damping") {
    containers.push_back(section_target(root, parts, origin));
    generic = key;
  } else if (kind == "rotor" || kind == "shaft" || kind == "mesh" || kind == "ground" || kind == "torque") {
    for (toml::table* t : element_targets(root, parts, origin)) containers.push_back(nested_table(t, parts, 2, origin));
    generic = kind;
    for (std::size_t i = 2; i < parts.size(); ++i) generic += "." + parts[i];
  } else {
    throw InputError(origin + ": unknown kind '" + kind + "' (known: rotor, shaft, mesh, ground, torque, simulation, model, damping)");
  }
  std::optional<Quantity> q;
  if (auto it = kQuantity.find(generic); it != kQuantity.end()) q = it->second;
  for (const SimulationRow& row : kSimulationRows)
    if (row.member && generic == std::string("simulation.") + row.key) q = row.quantity;
  if (generic.rfind("simulation.initial_speed.", 0) == 0) q = Quantity::AngularVelocity;
  if (generic == "damping.alpha") q = Quantity::InverseTime;
  if (generic == "damping.beta") q = Quantity::Time;
  if (generic == "damping.equivalent_at") q = Quantity::Frequency;
  if (generic.rfind("damping.ratios", 0) == 0 || generic.rfind("damping.eta", 0) == 0) q = Quantity::Dimensionless;
  if (si_unit && q) *si_unit = si_unit_name(*q);

  std::vector<double> values;
  std::size_t absent = 0;
  for (toml::node* c : containers) {
    const toml::node* n = nullptr;
    if (toml::array* a = c->as_array()) n = &(*a)[array_index(parts.back(), *a, origin)];
    else n = c->as_table()->get(parts.back());
    if (!n) {
      ++absent;
      continue;
    }
    double v = 0.0;
    if (auto i = n->as_integer()) v = static_cast<double>(i->get());
    else if (auto f = n->as_floating_point()) v = f->get();
    else if (auto s = n->as_string(); s && q) {
      try {
        v = parse_quantity(s->get(), *q);
      } catch (const InputError& e) {
        throw InputError(origin + ": the model's value " + render(n) + ": " + e.what());
      }
    } else {
      throw InputError(origin + ": the model's value " + render(n) + " is not a number" +
                       (n->as_string() ? " this reader can convert (give the value as a number, SI)" : ""));
    }
    if (!std::isfinite(v)) throw InputError(origin + ": the model's value " + render(n) + " is not finite");
    values.push_back(v);
  }
  if (values.empty()) return std::nullopt;
  if (absent > 0) throw InputError(origin + ": only some of the " + std::to_string(containers.size()) + " matches give a value");
  for (double v : values)
    if (v != values.front())
      throw InputError(origin + ": the matches hold different values (" + format_number(values.front()) + ", " +
                       format_number(v) + ")");
  return values.front();
}

Model load_model_string(const std::string& toml_text, const std::string& source_name,
                        const std::vector<Override>& overrides) {
  if (toml_text.size() > kMaxFileBytes) throw InputError(source_name + ": model text over 16 MiB");
  return load(toml_text, source_name, overrides);
}

}  // namespace geardyn
