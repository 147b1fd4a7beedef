// geardyn — golden regression data: stored reference responses of the bundled models.
//
// What they are: the response of a model on its own [simulation] grid (t_end, dt) from the exact
// LTI solver run in long double (exact_solver.hpp, ExactPrecision::LongDouble, no peak search),
// decimated to one sample every `every_sec` seconds (default 2 ms) and written with write_csv()
// (shortest round-trip digits: the stored doubles are read back bit for bit).
//
// What they are for: regression guards. A change in a model file, the loader, the coordinates or
// a solver shows up as a difference against data/golden/. They are NOT oracles: they were produced
// by the code they check, so their correctness rests on the exact solver's closed-form, dt- and
// precision-invariance tests (exact_solver_test.cpp), not on themselves.
//
// Regenerate (after a deliberate change, say why in the commit):
//     cmake --build BUILD_DIR --target golden      (runs tools/make_golden.cpp; see data/golden/README.md)
#pragma once

#include <iosfwd>
#include <string>

#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// Default spacing of golden samples, s (2 ms: ~0.9 MB of CSV per 8 s model).
constexpr double kGoldenEverySec = 2e-3;

/// The golden reference of `m`: solve_exact in long double on output_grid(m.simulation.t_end,
/// m.simulation.dt), every k-th sample with k = round(every_sec / dt). Response::solver = "golden".
/// Throws InputError unless every_sec is a positive whole multiple of dt (to 1e-9 relative).
Response golden_reference(const Model& m, double every_sec = kGoldenEverySec);

/// Rows 0, stride, 2·stride, … of r (every quantity; extra samples dropped). stride ≥ 1.
Response decimate(const Response& r, Eigen::Index stride);

/// Reads the CSV that write_csv() writes (header with units, then one row per sample) back into a
/// Response with the same column names and values; `source` names the stream in error messages.
/// Throws InputError naming source, line and column for a malformed header, a row with the wrong
/// number of fields or a field that is not a number.
Response read_csv(std::istream& is, const std::string& source);

}  // namespace geardyn
