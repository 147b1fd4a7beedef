// geardyn — "did you mean" for a misspelt name: model keys (model_file.hpp), commands and options
// of the command line, element and rotor names in --set keys. One rule, so every message suggests
// alike.
#pragma once

#include <string>
#include <vector>

namespace geardyn {

/// " (did you mean 'BEST'?)" where BEST is the entry of `known` fewest edits (insertions,
/// deletions, substitutions of one character) away from `word`, and at most 2 edits away; on a tie
/// the first in `known`'s order. "" when no entry is that close. E.g. did_you_mean("simulat",
/// {"modes", "simulate"}) is " (did you mean 'simulate'?)".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

}  // namespace geardyn
