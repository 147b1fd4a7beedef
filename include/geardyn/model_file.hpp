// geardyn — reading models from TOML files.
//
// See the manual's reference/model-file (docs/reference/model-file.md) for every table and key. In short: a bare number is SI, a
// string "value unit" is converted (units.hpp); unknown tables and keys are errors; every error is a
// single line "FILE:LINE: key 'K' = V: what is wrong".
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geardyn/model.hpp"

namespace geardyn {

/// One --set KEY=VALUE override. KEY addresses a model value:
///   rotor.NAME.KEY, shaft.NAME.KEY, mesh.NAME.KEY   (NAME may be `*`: every element of that kind)
///   ground.ROTOR.KEY                                (ROTOR may be `*`)
///   torque.N.KEY                                    (N = 0-based position in the file, or `*`)
///   simulation.KEY, model.KEY
/// VALUE is parsed as a TOML value (number, boolean, array, quoted string); anything else is taken
/// as a string, so `12 mm` and `quasi-static` need no quotes. Setting a value that is otherwise
/// derived (a shaft's stiffness when it has geometry, a damping when a ratio is given) replaces the
/// derivation. A KEY that matches no element is an error.
struct Override {
  Override() = default;
  Override(std::string k, std::string v, std::string from = "")
      : key(std::move(k)), value(std::move(v)), origin(std::move(from)) {}
  std::string key;
  std::string value;
  std::string origin;  ///< how errors name it (e.g. "--t-end 5"); default "--set KEY=VALUE"
};

/// Parses "KEY=VALUE" (throws InputError on a missing '=' or empty key).
Override parse_override(const std::string& text);

/// Checks that an override KEY addresses a value of the model in `toml_text` (known kind, an
/// existing element, a known key) without setting it; used to reject a bad sweep --param before
/// running any point. Throws InputError "LABEL KEY: what is wrong" (LABEL e.g. "--param").
void check_override_key(const std::string& toml_text, const std::string& source_name, const std::string& key,
                        const std::string& label);

/// The number the model in `toml_text`, with `overrides` applied, holds at an override KEY (as
/// check_override_key takes it), in SI: a bare number as it is, a "value unit" string converted
/// with the key's quantity where the reader knows it (the numeric keys of rotors, shafts, meshes,
/// grounds, torques, [simulation] and [damping]). With `*` every match must hold the same value.
/// Returns nothing when the key is valid but no value is given there (mesh.main.damping where the
/// file gives damping_ratio). `si_unit` (if not null) receives the SI unit of the key's quantity
/// ("1" for a ratio, "" where it is not known). Throws InputError "LABEL KEY: what is wrong" (a key
/// that matches nothing, a value that is not a number, values that differ between `*` matches).
std::optional<double> model_value(const std::string& toml_text, const std::string& source_name, const std::string& key,
                                  const std::string& label, const std::vector<Override>& overrides = {},
                                  std::string* si_unit = nullptr);

/// The text of a model file, with the checks every reader of model files makes: InputError
/// "PATH: is a directory, not a model file", "cannot open the model file", "the model file is N
/// bytes; refusing files over 16 MiB", "the model file is empty" (blank). load_model_file reads
/// through it; so does `geardyn sweep`, which hands the text to run_sweep.
std::string read_model_text(const std::string& path);

/// Reads (read_model_text), applies overrides to, validates and builds a model. Throws InputError.
Model load_model_file(const std::string& path, const std::vector<Override>& overrides = {});

/// Same from TOML text; `source_name` appears in error messages in place of the file name.
Model load_model_string(const std::string& toml_text, const std::string& source_name,
                        const std::vector<Override>& overrides = {});

}  // namespace geardyn
