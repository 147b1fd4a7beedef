// geardyn — exception family.
//
// Every failure the library reports is a geardyn::Error (a std::runtime_error).
//   InputError  — the user's input is wrong (model file, --set, options). CLI exit status 2.
//   SolverError — a solver failed on valid input (CVODE flag, non-convergence). CLI exit status 1.
// Messages are single lines that name where the problem is (file:line, key, value).
#pragma once

#include <stdexcept>
#include <string>

namespace geardyn {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input: a model file, an override, a command-line value.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A numerical solver failed (e.g. a negative CVODE flag).
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace geardyn
