// geardyn — exception family.
//
// Every failure the library reports is a geardyn::Error (a std::runtime_error).
//   InputError  — the user's input is wrong (model file, --set, options). CLI exit status 2.
//   SolverError — a solver failed on valid input (CVODE flag, non-convergence). CLI exit status 1.
//   ToolError   — a helper program (gnuplot) failed on valid input. CLI exit status 1.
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

/// A helper program ran and failed on valid input (the input is checked before it runs), e.g.
/// "gnuplot failed on the figure PREFIX.svg/.png: MESSAGE" (plot.hpp). Not the user's input, so
/// the CLI exits 1, like a failed solver, with that one line.
class ToolError : public Error {
 public:
  using Error::Error;
};

}  // namespace geardyn
