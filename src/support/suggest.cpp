// geardyn — the did-you-mean rule (suggest.hpp).
#include "geardyn/suggest.hpp"

#include <algorithm>

namespace geardyn {
namespace {

// Levenshtein distance, one row at a time.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

}  // namespace

std::string did_you_mean(const std::string& word, const std::vector<std::string>& known) {
  std::string best;
  std::size_t bd = 3;
  for (const auto& k : known) {
    const std::size_t d = edit_distance(word, k);
    if (d < bd) { bd = d; best = k; }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

}  // namespace geardyn
