// geardyn — parameter sweeps: grids, parallel deterministic runs, shards and their merge.
//
// A sweep runs a model at every point of a parameter grid. Each parameter is a --set path
// (model_file.hpp), so anything a model file says can be swept. Per point geardyn builds the
// model, runs the chosen solvers and records peak loads, dynamic factors, the error of the
// classical-damping (modal) solver against the exact reference, the non-proportionality index and
// modal damping ratios, and for CVODE its error, steps and time.
//
// Determinism: every point is computed independently from the same inputs, rows are written in
// grid order and numbers in their shortest round-trip form, so the CSV is byte-identical for any
// thread count and any sharding (wall times appear only with `timings`).
//
// Shards: shard I/N runs the points p with p mod N = I. Its file starts with one identity line
//   # geardyn-sweep id=<16 hex> version=<v> points=<total> shard=<I>/<N>
// followed by the same header and rows as a full sweep; merge_shards() checks identities and
// coverage and writes exactly the full sweep's CSV.
//
// Journals (SweepOptions::journal, `geardyn sweep --journal FILE`): a sweep killed at any moment
// (SIGKILL, node failure, pre-emption) and started again with the same journal runs only the
// points it had not finished and writes a CSV byte-identical to an uninterrupted run. The file
// starts with an identity line like a shard's, "# geardyn-sweep-journal id=… shard=I/N", and the
// CSV header; then one line per finished point in finishing order: its CSV row, a tab and a
// checksum, appended with one write and fsync'ed (src/analysis/sweep_journal.hpp). A torn or damaged
// line is dropped and its point run again; a journal of another sweep (model, grid, solvers,
// version, shard) is refused. merge_shards() takes the journals of finished shards too.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "geardyn/model_file.hpp"
#include "geardyn/settings.hpp"

namespace geardyn {

/// One swept parameter: a --set KEY and its values.
struct SweepParameter {
  std::string key;
  std::string unit;                  ///< unit text common to every value ("" = SI / dimensionless)
  std::vector<std::string> values;   ///< value text handed to --set (number and unit, or a word)
};

/// Parses a --solver list "exact,modal,cvode" (registry names; order does not matter). Throws
/// InputError naming an unknown or repeated name.
std::vector<SolverKind> parse_sweep_solvers(const std::string& list);
/// The solvers a sweep runs when none are chosen: exact and modal for a linear model; exact for a
/// model whose non-linear laws are all piecewise affine (backlash, rectangular mesh stiffness);
/// cvode when one is not (Fourier mesh stiffness), which exact and modal cannot solve.
std::vector<SolverKind> default_sweep_solvers(const Model& m);

/// A range KEY=START:STOP:N[log]: START and STOP in `unit` (STOP converted to START's unit).
struct SweepRange {
  std::string key, unit;
  double start = 0.0, stop = 0.0;
  long count = 0;
  bool log = false;
};
/// Parses the range form of parse_sweep_parameter(). Throws InputError naming the spec.
SweepRange parse_sweep_range(const std::string& spec);
/// A value as --set takes it: the shortest round-trip number, then the unit if any.
std::string value_with_unit(double v, const std::string& unit);

/// Parses KEY=START:STOP:N (linear, N ≥ 1), KEY=START:STOP:Nlog (logarithmic; START, STOP > 0),
/// or KEY=v1,v2,… (list). START/STOP/v may carry a unit ("12 mm:16 mm:5"); STOP is converted to
/// START's unit. Throws InputError naming the spec.
SweepParameter parse_sweep_parameter(const std::string& spec);

/// The points of a sweep, in grid order.
struct SweepGrid {
  std::vector<std::string> keys;
  std::vector<std::string> units;
  std::vector<std::vector<std::string>> points;  ///< points[p][k]: value text of key k

  /// Cartesian product; the last parameter varies fastest.
  static SweepGrid cartesian(const std::vector<SweepParameter>& params);
  /// A CSV file: header row of KEYs (optionally "KEY (unit)"), one parameter set per row.
  static SweepGrid from_csv_file(const std::string& path);
  std::size_t size() const { return points.size(); }
};

/// `g` run under each damping model of `list` ("elements,classical,rayleigh,modal"; damping.hpp's
/// names, each at most once): the key damping.model comes first and varies slowest, so each model's
/// points are one block. A model's values not given in the file or by --set take its defaults
/// (rayleigh and modal: from the element dampers' two lowest elastic modes). Throws InputError
/// naming an unknown or repeated name, or a grid that already sweeps damping.model.
SweepGrid with_damping_models(const SweepGrid& g, const std::string& list);

/// The grid `geardyn sweep` runs from its options: the points of the CSV file `points_csv`
/// (--points) or the Cartesian product of the `params` specs (--param, parsed with
/// parse_sweep_parameter), then each grid point under each damping model of `damping_models`
/// (--damping-model, with_damping_models; an empty list is an error, as on the command line). Throws InputError "give either --param or
/// --points, not both" and "nothing to sweep: ..." when neither is given.
SweepGrid sweep_grid(const std::vector<std::string>& params, const std::optional<std::string>& points_csv,
                     const std::optional<std::string>& damping_models);

struct SweepOptions {
  std::vector<Override> base_overrides;  ///< --set applied to every point before its parameters
  /// Solvers run at every point (solver.hpp's registry; each at most once). exact is the reference
  /// of the error columns; the integrators (cvode, arkode) add error, step and time columns.
  /// Empty: default_sweep_solvers() of the base model.
  std::vector<SolverKind> solvers;
  bool runs(SolverKind k) const;
  unsigned threads = 0;                  ///< 0 = std::thread::hardware_concurrency()
  std::size_t shard_index = 0;
  std::size_t shard_count = 1;
  bool timings = false;                  ///< add wall-time columns (never deterministic)
  /// Journal file ("" = none): each finished point is appended to it and fsync'ed; a sweep started
  /// again with the same journal reads its finished points back and runs only the others, so the
  /// CSV is the one an uninterrupted run writes. See "Journals" above.
  std::string journal;
  /// Called from the calling thread about ten times a second and at the end: (done, total).
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Parses a shard "I/N" (`geardyn sweep --shard I/N`: every N-th point starting at I) into
/// o.shard_index and o.shard_count; I and N are whole numbers without sign, 0 <= I < N. Throws
/// InputError "--shard SPEC: expected I/N, e.g. 0/4" or "--shard SPEC: I must be between 0 and N-1".
void parse_sweep_shard(const std::string& spec, SweepOptions& o);

struct SweepRow {
  std::size_t point = 0;  ///< index in the full grid
  bool ok = false;
  std::string message;    ///< why the point failed
  std::vector<double> metrics;
};

struct SweepResult {
  std::string id;                         ///< 16 hex digits, see sweep_id()
  std::size_t total_points = 0;           ///< of the whole grid (all shards)
  std::vector<std::string> metric_names;  ///< column names, units in the names
  std::vector<SweepRow> rows;             ///< this shard's points, grid order
  std::size_t failures = 0;
  std::size_t resumed_points = 0;         ///< rows read back from the journal, not run again
  std::size_t journal_dropped = 0;        ///< journal lines dropped (torn, damaged) and run again
  double wall_seconds = 0.0;
  unsigned threads = 1;
};

/// The sweep's identity: FNV-1a of the geardyn version, the model text, the base overrides, the
/// grid and the solver selection (not threads or shards).
std::string sweep_id(const std::string& model_text, const SweepGrid& grid, const SweepOptions& opt);

/// Opt-in process-wide malloc tuning for programs that run sweeps (glibc only; elsewhere a no-op
/// returning false). Each sweep point allocates responses of ~10 MB; glibc serves blocks that large
/// with mmap and unmaps them at free, so every point page-faults its memory in again and the page
/// faults of several threads serialise in the kernel (measured: the sweep runs 2.6x slower, a third
/// of it in the kernel). This raises M_MMAP_THRESHOLD to 512 MiB and M_TRIM_THRESHOLD to 1 GiB so
/// those blocks are reused from the heap. It changes the allocator for the whole process, which is
/// why the library never calls it itself: call it once at program start, before threads start.
/// Returns true when both settings were applied.
bool tune_heap_for_sweeps();

/// Runs the sweep. Throws InputError if the base model itself is invalid or the journal is not one
/// of this sweep, Error if the journal cannot be written; a failing point is recorded in its row
/// (its message on one line) and the sweep goes on. The calling thread is one of the opt.threads workers
/// and the one that calls opt.progress (an exception from it stops the sweep and propagates once
/// the other workers have finished their points).
/// No process-wide side effects: for full speed the host program calls tune_heap_for_sweeps() once
/// at its start (the CLI and benchmarks/bench_sweep do).
SweepResult run_sweep(const std::string& model_text, const std::string& model_path, const SweepGrid& grid,
                      const SweepOptions& opt);

/// Writes the CSV (with the identity line when the options name a shard, i.e. shard_count > 1).
void write_sweep_csv(std::ostream& os, const SweepGrid& grid, const SweepResult& r, const SweepOptions& opt);

/// Reassembles shard files (the CSVs of --shard runs, or their journals once finished) into the
/// full sweep's CSV. Throws InputError on missing, duplicate or mismatched shards or points, and on
/// a journal line that is torn or damaged (run that shard again with its journal to finish it).
void merge_shards(const std::vector<std::string>& shard_paths, std::ostream& out);

}  // namespace geardyn
