// Small text helpers the tests share: numbers for RecordProperty, whole files as strings.
#pragma once

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace geardyn::test {

/// v in 3-digit scientific notation ("1.234e-05"): the measured figures tests record.
inline std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}

/// The file's bytes ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace geardyn::test
