// geardyn plot — figures (SVG + PNG via gnuplot) from models, responses, sweeps and benchmarks.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <set>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/contact_state.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/plot.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::cli {
namespace {

// Solves m with solver k (grid outputs, no extrema) and writes the response CSV to path, atomically.
void solve_to_csv(const Model& m, SolverKind k, const std::string& path) {
  const Coordinates co = Coordinates::from_model(m);
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  req.outputs.extrema = false;
  const Response r = make_solver(k)->solve(m, co, req);
  write_file_atomically(path, [&](std::ostream& os) { write_csv(os, r); });
}

// The response CSV a plot reads: --csv if given, else m solved by k into `path`.
std::string csv_or_solve(const po::variables_map& vm, const Model& m, SolverKind k, const std::string& path) {
  if (vm.count("csv")) return vm["csv"].as<std::string>();
  solve_to_csv(m, k, path);
  return path;
}

// The default --out: the name of the plot's main input without directory and extension, then
// "-KIND" ("-plot" when that name is the kind itself), in the current directory:
// plot sweep runs.csv -> runs-sweep, plot sweep sweep.csv -> sweep-plot, plot modes -> paper2022-modes.
std::string default_prefix(const std::string& kind, const std::string& input) {
  const std::string stem = std::filesystem::path(input).stem().string();
  return stem + "-" + (stem == kind ? std::string("plot") : kind);
}

// Every file a plot of `kind` writes under `out`, in the order it writes them (the data CSVs it
// makes, then the figures).
std::vector<std::string> files_written(const std::string& kind, const std::string& out, bool has_csv) {
  std::vector<std::string> f;
  if (kind == "response" && !has_csv) f.push_back(plot_data_path(out));
  if (kind == "runup" && !has_csv) f.push_back(plot_data_path(out + "_response"));
  if (kind == "contact") f = {plot_data_path(out + "_linear"), plot_data_path(out + "_backlash")};
  if (kind == "modes" || kind == "compare" || kind == "sweep" || kind == "runup") f.push_back(plot_data_path(out));
  f.push_back(out + ".svg");
  f.push_back(out + ".png");
  if (kind == "response") {
    f.push_back(out + "_zoom.svg");
    f.push_back(out + "_zoom.png");
  }
  return f;
}

}  // namespace

namespace {

int plot(const Args& args) {
  po::options_description opts("geardyn plot options");
  po::positional_options_description pos;
  opts.add_options()
      ("kind", po::value<std::string>(), "modes | response | compare | contact | runup | stiffness | sweep | work-precision | frc | stability")
      ("input", po::value<std::string>(), "modes/response/compare: MODEL.toml (default: bundled); sweep, work-precision, frc, stability: the CSV")
      ("out", po::value<std::string>(), "output prefix: writes PREFIX.svg and PREFIX.png (and PREFIX.data.csv when the plot makes its data); default: the input's name and the kind, e.g. sweep-plot, paper2022-modes, in the current directory. Never an input's name: refused")
      ("csv", po::value<std::string>(), "response: a response CSV from 'geardyn simulate --out' (default: run the exact solver); frc, stability: the CSV of 'geardyn frc'")
      ("zoom", po::value<double>()->default_value(0.02), "response: half-width of the zoom windows, s")
      ("from", po::value<double>(), "contact: start of the window, s (default 0)")
      ("to", po::value<double>(), "contact: end of the window, s (default t_end)")
      ("window", po::value<double>()->default_value(0.01), "runup: window of each peak, s")
      ("metric", po::value<std::string>(), "sweep: the metric column to map (e.g. peak_mesh_force_main_N)")
      ("x", po::value<std::string>(), "sweep: parameter on the x axis (default: the first swept)")
      ("y", po::value<std::string>(), "sweep: parameter on the y axis (default: the second swept)")
      ("error-column", po::value<std::string>()->default_value("mesh_force_error"), "work-precision: error column")
      ("output", po::value<std::string>(), "frc: the output to draw, e.g. mesh_force_main_N (default: the first OUTPUT_max column's)")
      ("measure", po::value<std::string>()->default_value("max"), "frc: max | min | rms | p2p (half peak-to-peak, (max - min)/2)")
      ("set", po::value<std::vector<std::string>>()->composing(), "override a model value, KEY=VALUE (repeatable)");
  pos.add("kind", 1).add("input", 1);
  po::variables_map vm;
  if (!parse_args(args,
                  "usage: geardyn plot modes [MODEL] [--out PREFIX]\n"
                  "       geardyn plot response [MODEL] [--csv RESPONSE.csv] [--zoom S] [--out PREFIX]\n"
                  "       geardyn plot compare [MODEL] [--out PREFIX]\n"
                  "       geardyn plot contact [MODEL] [--from T0] [--to T1] [--out PREFIX]   (backlash vs linear mesh)\n"
                  "       geardyn plot runup [MODEL] [--csv RESPONSE.csv] [--window S] [--out PREFIX]   (peak force vs mesh frequency)\n"
                  "       geardyn plot stiffness --csv RESPONSE.csv [MODEL] --from T0 --to T1 [--out PREFIX]   (mesh stiffness trace)\n"
                  "       geardyn plot sweep SWEEP.csv --metric NAME [--x KEY] [--y KEY] [--out PREFIX]\n"
                  "       geardyn plot work-precision BENCH.csv [--error-column NAME] [--out PREFIX]\n"
                  "       geardyn plot frc --csv FRC.csv [--output NAME] [--measure max|min|rms|p2p] [--out PREFIX]\n"
                  "            (frequency-response curves: continuation solid/dashed = stable/unstable, sweeps, bifurcations)\n"
                  "       geardyn plot stability --csv FRC.csv [--out PREFIX]   (heat map of max |mu| over a kind=chart grid)\n\n"
                  "Every file written is named on stderr; PREFIX defaults to the input's name and the kind (sweep.csv -> sweep-plot).\n"
                  "Figures are rendered by gnuplot (Debian package gnuplot-nox); the CSV is always the source of truth.",
                  opts, pos, vm))
    return 0;
  if (!vm.count("kind")) throw InputError("which plot? modes, response, compare, contact, runup, stiffness, sweep, work-precision, frc or stability (see geardyn plot --help)");
  const std::string kind = vm["kind"].as<std::string>();
  // The default prefix is named after the CSV the plot draws (--csv), else its input (the bundled
  // model for a kind that reads one); without either (a CSV kind not given its CSV) the kind's own
  // check below says what is missing.
  static const std::set<std::string> kCsvKinds{"sweep", "work-precision", "frc", "stability"};
  const std::string main_input = vm.count("csv")     ? vm["csv"].as<std::string>()
                                 : vm.count("input") ? vm["input"].as<std::string>()
                                 : kCsvKinds.count(kind) ? ""
                                                         : default_model_path();
  const std::string out = vm.count("out") ? vm["out"].as<std::string>() : main_input.empty() ? "" : default_prefix(kind, main_input);
  const std::vector<std::string> written = files_written(kind, out, vm.count("csv") > 0);
  if (!out.empty()) check_outputs(vm, written);  // never over the model, the input or --csv
  auto model = [&] {
    return load_model_file(vm.count("input") ? vm["input"].as<std::string>() : default_model_path(), set_overrides(vm));
  };
  if (kind == "modes") {
    const Model m = model();
    plot_modes(m, analyze_modes(m), out);
  } else if (kind == "response") {
    const Model m = model();
    // Exact for a linear model; a model with contact laws (backlash) needs CVODE's events.
    const SolverKind k = first_nonlinear_element(Coordinates::from_model(m)) ? SolverKind::Cvode : SolverKind::Exact;
    plot_response(m, csv_or_solve(vm, m, k, plot_data_path(out)), out, vm["zoom"].as<double>());
  } else if (kind == "runup") {
    const Model m = model();
    if (m.meshes.empty()) throw InputError("plot runup needs a model with a mesh");
    const Mesh& g = m.meshes.front();
    const auto* law = dynamic_cast<const GearMeshLaw*>(g.law.get());
    if (!law || law->spec().teeth_pinion <= 0)
      throw InputError("plot runup needs a mesh with an angle mesh phase (teeth_pinion): the mesh frequency follows the pinion");
    // The mesh mode: the mode (drive contact, mean stiffness) that strains the mesh most.
    const Model lin = with_contact_state(m, ContactState::Drive);
    const ModalAnalysis a = analyze_modes(lin);
    const Eigen::Index row = static_cast<Eigen::Index>(m.shafts.size());  // elements: shafts, then meshes
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < a.omega_rad_s.size(); ++j)
      if (!a.rigid[static_cast<std::size_t>(j)] && (best < 0 || a.strain_energy_share(row, j) > a.strain_energy_share(row, best))) best = j;
    if (best < 0) throw InputError("plot runup: the model has no elastic mode");
    const double window = vm["window"].as<double>();
    if (!(window > 0.0)) throw InputError("--window must be > 0");
    const std::string csv = csv_or_solve(vm, m, SolverKind::Arkode, plot_data_path(out + "_response"));
    plot_runup(csv, m.rotors[g.pinion].name, law->spec().teeth_pinion, g.name, a.frequency_hz[best], out, window);
  } else if (kind == "stiffness") {
    const Model m = model();
    if (!vm.count("csv") || !vm.count("from") || !vm.count("to")) throw InputError("plot stiffness needs --csv, --from and --to");
    if (m.meshes.empty()) throw InputError("plot stiffness needs a model with a mesh");
    const double t0 = vm["from"].as<double>(), t1 = vm["to"].as<double>();
    if (!(t1 > t0)) throw InputError("--from/--to: need from < to");
    plot_stiffness(vm["csv"].as<std::string>(), m.meshes.front().name, out, t0, t1);
  } else if (kind == "contact") {
    const Model m = model();
    if (!has_backlash(m) || m.meshes.empty()) throw InputError("plot contact needs a model with a backlash mesh");
    const Model lin = with_contact_state(m, ContactState::Drive);
    const double t0 = vm.count("from") ? vm["from"].as<double>() : 0.0;
    const double t1 = vm.count("to") ? vm["to"].as<double>() : m.simulation.t_end;
    if (!(t0 >= 0.0 && t1 > t0 && t1 <= m.simulation.t_end))
      throw InputError("--from/--to: need 0 <= from < to <= t_end = " + std::to_string(m.simulation.t_end) + " s");
    std::string mesh;
    for (const Mesh& g : m.meshes)
      if (mesh.empty() && g.law && g.law->has_contact()) mesh = g.name;
    solve_to_csv(lin, SolverKind::Exact, plot_data_path(out + "_linear"));
    solve_to_csv(m, SolverKind::Cvode, plot_data_path(out + "_backlash"));
    plot_contact(plot_data_path(out + "_linear"), plot_data_path(out + "_backlash"), mesh, out, t0, t1);
  } else if (kind == "compare") {
    const Model m = model();
    const Coordinates co = Coordinates::from_model(m);
    SolveRequest req = SolveRequest::make(m, co, m.simulation);
    const Response c = make_solver(SolverKind::Cvode)->solve(m, co, req);
    const Response mo = make_solver(SolverKind::Modal)->solve(m, co, req);
    req.outputs.extrema = false;
    const Response ex = make_solver(SolverKind::Exact)->solve(m, co, req);
    plot_compare(ex, {c, mo}, out);
  } else if (kind == "sweep") {
    if (!vm.count("input")) throw InputError("plot sweep needs the sweep CSV");
    if (!vm.count("metric")) throw InputError("plot sweep needs --metric NAME (a column of the sweep CSV)");
    plot_sweep(vm["input"].as<std::string>(), vm["metric"].as<std::string>(), out, vm.count("x") ? vm["x"].as<std::string>() : "",
               vm.count("y") ? vm["y"].as<std::string>() : "");
  } else if (kind == "work-precision") {
    if (!vm.count("input")) throw InputError("plot work-precision needs the benchmark CSV");
    plot_work_precision(vm["input"].as<std::string>(), out, vm["error-column"].as<std::string>());
  } else if (kind == "frc" || kind == "stability") {
    // The CSV of 'geardyn frc', as --csv or positionally.
    if (vm.count("csv") && vm.count("input")) throw InputError("plot " + kind + ": give the frc CSV once (--csv or positionally)");
    if (!vm.count("csv") && !vm.count("input")) throw InputError("plot " + kind + " needs --csv FRC.csv (written by 'geardyn frc')");
    const std::string csv = vm.count("csv") ? vm["csv"].as<std::string>() : vm["input"].as<std::string>();
    if (kind == "frc") {
      const FrcMeasure measure = parse_frc_measure(vm["measure"].as<std::string>());
      plot_frc(csv, out, vm.count("output") ? vm["output"].as<std::string>() : "", measure);
    } else {
      if (vm.count("output") || !vm["measure"].defaulted()) throw InputError("plot stability draws max |mu|: --output and --measure are for plot frc");
      plot_stability(csv, out);
    }
  } else {
    throw InputError("unknown plot '" + kind + "' (known: modes, response, compare, contact, runup, stiffness, sweep, work-precision, frc, stability)");
  }
  for (const std::string& f : written) std::cerr << "geardyn plot: wrote " << f << "\n";
  return 0;
}

}  // namespace

int cmd_plot(const Args& args) {
  return run("plot", [&] { return plot(args); });  // a gnuplot failure: run()'s ToolError, exit 1
}

}  // namespace geardyn::cli
