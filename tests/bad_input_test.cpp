// The bad-input table: malformed inputs to every command of the real executable. Each must give
// exit status 2, exactly one line on stderr that names the file/line/key/value at fault, nothing
// on stdout, and must leave an existing output file untouched (no temporary files either).
// Plus: SIGINT/SIGTERM during a long run or during the write itself leave the old file, no *.tmp*.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

const std::string kCli = GEARDYN_CLI;
const std::string kOld = "old content: must survive\n";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string root_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/geardyn_bad_input_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

struct CliRun {
  int status = -1;
  std::string out, err;
};

CliRun run_cli(const std::string& dir, const std::string& args) {
  const std::string out = dir + "/.stdout", err = dir + "/.stderr";
  const std::string cmd = "'" + kCli + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  CliRun r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Files in `dir` other than the ones we put there: a leftover temporary file is a failure.
std::vector<std::string> leftovers(const std::string& dir, const std::vector<std::string>& expected) {
  std::vector<std::string> extra;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (std::find(expected.begin(), expected.end(), name) == expected.end()) extra.push_back(name);
  }
  return extra;
}

#define ROTORS "[[rotor]]\nname = \"a\"\ninertia = 1\n[[rotor]]\nname = \"b\"\ninertia = 1\n"
#define SHAFT "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\nstiffness = 10\n"
#define GOOD ROTORS SHAFT
#define MESH "[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"b\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness = 1e8\n"
#define BACKLASH ROTORS MESH "backlash = \"100 um\"\n"
#define FREQ ROTORS MESH "mesh_phase = \"frequency\"\nmesh_frequency = 1000\n"
#define FOURIER FREQ "[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.2, 0]]\n"
#define RECT(cr, eps) "[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = " cr "\namplitude = " eps "\n"

struct Bad {
  const char* name;
  const char* command;  // subcommand and options; MODEL is the case's model file (or the bundled one)
  const char* model;    // model text written to MODEL, or nullptr: no MODEL argument
  const char* expect;   // substring of the one-line message; "$MODEL" / "$DIR" are replaced
  bool out = false;     // the command writes its output to $DIR/out.csv (pre-filled: must survive)
};

// Options that make a model run short enough for a test.
#define SHORT " --set simulation.t_end=0.05 --set simulation.dt=1e-3"

const Bad kTable[] = {
    // --- model files: syntax, keys, units, values, topology (through every command) ---
    {"syntax", "modes $MODEL", "[[rotor]\n", "$MODEL:1: TOML syntax error"},
    {"syntax_sweep", "sweep $MODEL --param shaft.s.stiffness=1,2", "[[rotor]]\nname = \n", "$MODEL:2: TOML syntax error", true},
    {"non_ascii_bare", "frf $MODEL", "\xca\xbbo", "$MODEL:1: TOML syntax error: non-ASCII character", true},
    {"unknown_table", "frf $MODEL", GOOD "[gear]\nx = 1\n", "$MODEL:12: unknown key 'gear'", true},
    {"unknown_key", "compare $MODEL", GOOD "colour = 1\n", "$MODEL:12: unknown key 'shaft.s.colour'"},
    {"missing_key", "modes $MODEL", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nstiffness = 10\n", "shaft.s.to = (missing)"},
    {"missing_inertia", "sweep $MODEL --param shaft.s.stiffness=1,2", "[[rotor]]\nname = \"a\"\n", "rotor.a.inertia = (missing)", true},
    {"missing_stiffness", "modes $MODEL", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\n", "shaft.s.stiffness = (missing)"},
    {"wrong_unit", "frf $MODEL", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\nstiffness = \"10 N*m\"\n",
     "$MODEL:11: shaft.s.stiffness = \"10 N*m\": unit 'N*m'", true},
    {"unknown_unit", "modes $MODEL", "[[rotor]]\nname = \"a\"\ninertia = \"1 kg*ft^2\"\n", "$MODEL:3: rotor.a.inertia = \"1 kg*ft^2\": unknown unit 'ft'"},
    {"nan", "compare $MODEL", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\nstiffness = nan\n", "shaft.s.stiffness = nan: must be finite"},
    {"inf_string", "modes $MODEL", "[[rotor]]\nname = \"a\"\ninertia = \"inf kg*m^2\"\n", "rotor.a.inertia = \"inf kg*m^2\": 'inf kg*m^2' is not a finite number"},
    {"negative_inertia", "frf $MODEL", "[[rotor]]\nname = \"a\"\ninertia = -1\n", "$MODEL:3: rotor.a.inertia = -1: must be > 0", true},
    {"zero_inertia", "sweep $MODEL --param shaft.s.stiffness=1,2", GOOD "[[rotor]]\nname = \"c\"\ninertia = 0\n", "$MODEL:14: rotor.c.inertia = 0: must be > 0", true},
    {"negative_damping_ratio", "modes $MODEL", GOOD "damping_ratio = -0.1\n", "shaft.s.damping_ratio = -0.1: must be >= 0"},
    {"negative_ground", "compare $MODEL", GOOD "[[ground]]\nrotor = \"a\"\nstiffness = -5\n", "ground.a.stiffness = -5: must be >= 0"},
    {"rotor_connected_to_nothing", "modes $MODEL", GOOD "[[rotor]]\nname = \"c\"\ninertia = 1\n", "$MODEL: rotor 'c' is not connected"},
    {"rotor_connected_to_nothing_sweep", "sweep $MODEL --param shaft.s.stiffness=1,2", GOOD "[[rotor]]\nname = \"c\"\ninertia = 1\n",
     "rotor 'c' is not connected", true},
    {"shaft_to_itself", "frf $MODEL", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"a\"\nstiffness = 10\n",
     "shaft.s.to = \"a\": a shaft must connect two different rotors", true},
    {"mesh_to_itself", "modes $MODEL",
     GOOD "[[mesh]]\nname = \"g\"\npinion = \"a\"\nwheel = \"a\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness = 1e8\n",
     "mesh.g.wheel = \"a\": a mesh must connect two different rotors"},
    {"duplicate_rotor", "compare $MODEL", "[[rotor]]\nname = \"a\"\ninertia = 1\n[[rotor]]\nname = \"a\"\ninertia = 1\n",
     "$MODEL:5: rotor[1].name = \"a\": duplicate rotor name"},
    {"duplicate_shaft", "modes $MODEL", GOOD SHAFT, "shaft.s.name = \"s\": duplicate shaft name"},
    {"torque_unknown_rotor", "sweep $MODEL --param shaft.s.stiffness=1,2", GOOD "[[torque]]\nrotor = \"z\"\nvalue = 1\n",
     "torque.0.rotor = \"z\": no rotor named 'z'", true},
    {"schedule_unsorted", "compare $MODEL", GOOD "[[torque]]\nrotor = \"a\"\nschedule = [[1, 5], [0.5, 0]]\n",
     "torque.0.schedule = [ [ 1, 5 ], [ 0.5, 0 ] ]: times must be strictly increasing"},
    {"schedule_duplicate", "modes $MODEL", GOOD "[[torque]]\nrotor = \"a\"\nschedule = [[1, 5], [1, 0]]\n", "times must be strictly increasing (entry 1: 1 s after 1 s)"},
    {"ramp_negative_time", "frf $MODEL", GOOD "[[torque]]\nrotor = \"a\"\nramp = [[-1, 5]]\n", "torque.0.ramp = [ [ -1, 5 ] ]: time -1 s of entry 0 is negative", true},
    {"t_end_zero", "compare $MODEL", GOOD "[simulation]\nt_end = 0\n", "$MODEL:13: simulation.t_end = 0: must be > 0"},
    {"t_end_negative", "modes $MODEL", GOOD "[simulation]\nt_end = \"-1 s\"\n", "simulation.t_end = \"-1 s\": must be > 0"},
    {"dt_above_t_end", "compare $MODEL", GOOD "[simulation]\nt_end = 1\ndt = 3\n", "simulation.dt = 3: the output step dt must not exceed t_end"},
    {"dt_too_many_samples", "sweep $MODEL --param shaft.s.stiffness=1,2", GOOD "[simulation]\nt_end = 100\ndt = 1e-9\n",
     "more than simulation.max_samples = 10000000", true},
    {"dt_above_configured_max_samples", "compare $MODEL", GOOD "[simulation]\nt_end = 1\ndt = 1e-3\nmax_samples = 100\n",
     "gives 1001 output samples, more than simulation.max_samples = 100"},
    {"rtol_zero", "modes $MODEL", GOOD "[simulation]\nrtol = 0\n", "simulation.rtol = 0: must be in [1e-14, 1)"},
    {"rtol_one", "compare $MODEL", GOOD "[simulation]\nrtol = 1\n", "simulation.rtol = 1: must be in [1e-14, 1)"},
    {"wall_budget_negative", "compare $MODEL", GOOD "[simulation]\nwall_budget = -1\n", "simulation.wall_budget = -1: must be >= 0"},
    {"empty_file", "modes $MODEL", "", "$MODEL: the model file is empty"},
    {"blank_file_frf", "frf $MODEL", " \n\t\n", "$MODEL: the model file is empty", true},
    {"model_is_directory", "modes $DIR", nullptr, "$DIR: is a directory, not a model file"},
    {"model_missing", "frf $DIR/nonexistent.toml", nullptr, "$DIR/nonexistent.toml: cannot open the model file", true},
    {"model_is_directory_sweep", "sweep $DIR --param shaft.s.stiffness=1,2", nullptr, "$DIR: is a directory, not a model file", true},
    {"empty_file_sweep", "sweep $MODEL --param shaft.s.stiffness=1,2", "", "$MODEL: the model file is empty", true},
    {"model_missing_sweep", "sweep $DIR/nonexistent.toml --param shaft.s.stiffness=1,2", nullptr,
     "$DIR/nonexistent.toml: cannot open the model file", true},
    // --- backlash (issue 13): keys on the mesh, initial deflections, solvers that cannot run it ---
    {"backlash_negative", "simulate $MODEL", ROTORS MESH "backlash = \"-10 um\"\n", "$MODEL:14: mesh.g.backlash = \"-10 um\": must be >= 0", true},
    {"backlash_nan", "sweep $MODEL --param mesh.g.stiffness=1e8,2e8", ROTORS MESH "backlash = nan\n", "$MODEL:14: mesh.g.backlash = nan: must be finite", true},
    {"backlash_wrong_unit", "simulate $MODEL", ROTORS MESH "backlash = \"100 rad\"\n", "$MODEL:14: mesh.g.backlash = \"100 rad\": unit 'rad'", true},
    {"damping_in_clearance_not_bool", "modes $MODEL", BACKLASH "damping_in_clearance = 3\n", "$MODEL:15: mesh.g.damping_in_clearance = 3: expected true or false"},
    {"damping_in_clearance_without_backlash", "simulate $MODEL", ROTORS MESH "damping_in_clearance = true\n", "mesh.g.damping_in_clearance = true: only used with backlash", true},
    {"backlash_with_law", "modes $MODEL", ROTORS MESH "law = \"linear\"\nbacklash = 0\n", "mesh.g.backlash = 0: give either law or the mesh keys backlash/stiffness_variation/transmission_error, not both"},
    // A solver that cannot run the model: the message names the key that chose it (issue 30; the
    // options that choose one: cli_test.cpp).
    {"fourier_exact", "simulate $MODEL", FOURIER "[simulation]\nsolver = \"exact\"\nt_end = 0.05\n",
     "$MODEL:20: simulation.solver = \"exact\": exact cannot solve mesh 'g': its element law 'varying stiffness' is not piecewise affine", true},
    {"backlash_modal", "simulate $MODEL", BACKLASH "[simulation]\nsolver = \"modal\"\nt_end = 0.05\n",
     "$MODEL:16: simulation.solver = \"modal\": modal cannot solve mesh 'g': its element law 'backlash' switches between discrete states", true},
    {"fourier_sweep_exact", "sweep $MODEL --solver exact --param mesh.g.stiffness=1e8,2e8" SHORT, FOURIER, "exact cannot solve mesh 'g'", true},
    {"initial_deflection_unknown", "simulate $MODEL", BACKLASH "[simulation]\ninitial_state = \"deflections\"\ninitial_deflection.mesh.h = \"1 um\"\n",
     "$MODEL:17: simulation.initial_deflection.mesh.h = \"1 um\": no mesh named 'h'", true},
    {"initial_deflection_wrong_unit", "simulate $MODEL", BACKLASH "[simulation]\ninitial_state = \"deflections\"\ninitial_deflection.mesh.g = \"1 rad\"\n",
     "$MODEL:17: simulation.initial_deflection.mesh.g = \"1 rad\": unit 'rad'", true},
    {"initial_deflection_unknown_kind", "modes $MODEL", BACKLASH "[simulation]\ninitial_state = \"deflections\"\ninitial_deflection.gear.g = 1\n",
     "simulation.initial_deflection.gear", false},
    {"initial_deflection_rate_wrong_unit", "simulate $MODEL", BACKLASH "[simulation]\ninitial_state = \"deflections\"\ninitial_deflection_rate.mesh.g = \"1 rad/s\"\n",
     "simulation.initial_deflection_rate.mesh.g = \"1 rad/s\"", true},
    {"initial_deflection_without_state", "simulate $MODEL", BACKLASH "[simulation]\ninitial_deflection.mesh.g = \"1 um\"\n",
     "simulation.initial_deflection = {table}: only used with initial_state = \"deflections\"", true},
    // --- varying mesh stiffness and transmission error (issue 14) ---
    {"stiffness_amplitude_one", "simulate $MODEL", FREQ RECT("1.5", "1.0"), "$MODEL:19: mesh.g.stiffness_variation.amplitude = 1: must be in [0, 1)", true},
    {"stiffness_amplitude_negative", "modes $MODEL", FREQ RECT("1.5", "-0.1"), "mesh.g.stiffness_variation.amplitude = -0.1: must be in [0, 1)"},
    {"contact_ratio_above_two", "simulate $MODEL", FREQ RECT("2.5", "0.2"), "$MODEL:18: mesh.g.stiffness_variation.contact_ratio = 2.5: must be in (1, 2]", true},
    {"contact_ratio_one", "modes $MODEL", FREQ RECT("1", "0.2"), "mesh.g.stiffness_variation.contact_ratio = 1: must be in (1, 2]"},
    {"fourier_negative_stiffness", "simulate $MODEL", FREQ "[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 1.2, 0]]\n",
     "mesh.g.stiffness_variation.harmonics = [ [ 1, 1.2, 0 ] ]: the stiffness k_m (1 + sum a_n cos(n phi + phase_n)) reaches -0.2 k_m <= 0 at phi = ", true},
    {"harmonics_malformed", "modes $MODEL", FREQ "[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.1]]\n",
     "mesh.g.stiffness_variation.harmonics = [ [ 1, 0.1 ] ]: entry 0 is not an [n, amplitude, phase] triple"},
    {"harmonics_fractional_order", "modes $MODEL", FREQ "[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1.5, 0.1, 0]]\n",
     "entry 0: the harmonic number n must be an integer in 1..1000"},
    {"stiffness_kind_unknown", "modes $MODEL", FREQ "[mesh.stiffness_variation]\nkind = \"sawtooth\"\n", "mesh.g.stiffness_variation.kind = \"sawtooth\": unknown kind (known: rectangular, fourier)"},
    {"both_phase_keys", "simulate $MODEL", ROTORS MESH "mesh_phase = \"angle\"\nmesh_frequency = 1000\n" RECT("1.5", "0.2"),
     "mesh.g.mesh_frequency = 1000: only used with mesh_phase = \"frequency\"", true},
    {"frequency_phase_without_frequency", "simulate $MODEL", ROTORS MESH "mesh_phase = \"frequency\"\n" RECT("1.5", "0.2"),
     "mesh.g.mesh_phase = \"frequency\": \"frequency\" needs mesh_frequency (Hz)", true},
    {"mesh_frequency_zero", "modes $MODEL", ROTORS MESH "mesh_phase = \"frequency\"\nmesh_frequency = 0\n" RECT("1.5", "0.2"),
     "mesh.g.mesh_frequency = 0: must be > 0"},
    {"angle_phase_without_teeth", "simulate $MODEL", ROTORS MESH RECT("1.5", "0.2"),
     "mesh.g.stiffness_variation = {table}: the angle mesh phase needs teeth_pinion", true},
    {"transmission_error_wrong_unit", "simulate $MODEL", FREQ "[mesh.transmission_error]\nharmonics = [[1, \"5 rad\", 0]]\n",
     "mesh.g.transmission_error.harmonics = [ [ 1, \"5 rad\", 0 ] ]: entry 0: unit 'rad' is rad, but a length needs m", true},
    {"stiffness_geometry_without_teeth", "modes $MODEL", FREQ "[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = \"geometry\"\namplitude = 0.2\n",
     "mesh.g.stiffness_variation.contact_ratio = \"geometry\": \"geometry\" needs teeth_pinion, teeth_wheel, module and pressure_angle"},
    // --- --set ---
    {"set_no_equals", "modes --set foo", nullptr, "--set foo: expected KEY=VALUE"},
    {"set_empty_value", "compare --set simulation.t_end=", nullptr, "--set simulation.t_end=: empty value"},
    {"set_unknown_kind", "frf --set gear.main.stiffness=1", nullptr, "--set gear.main.stiffness=1: unknown kind 'gear'", true},
    {"set_unknown_element", "sweep --set shaft.III.stiffness=1 --param mesh.main.damping_ratio=0.1,0.2", nullptr,
     "--set shaft.III.stiffness=1: no shaft named 'III'", true},
    {"set_misspelt_mesh", "modes --set mesh.mian.damping_ratio=0.1", nullptr,
     "--set mesh.mian.damping_ratio=0.1: no mesh named 'mian' in the model (did you mean 'main'?)"},
    {"set_misspelt_rotor", "compare --set rotor.motr.inertia=1", nullptr,
     "--set rotor.motr.inertia=1: no rotor named 'motr' in the model (did you mean 'motor'?)"},
    {"set_unknown_key", "modes --set shaft.I.stifness=1", nullptr, "--set shaft.I.stifness=1: unknown key 'shaft.I.stifness' (did you mean 'stiffness'?)"},
    {"set_wrong_unit", "modes --set 'shaft.I.stiffness=5 N*m'", nullptr, "--set shaft.I.stiffness=5 N*m: shaft.I.stiffness = \"5 N*m\""},
    {"set_non_finite", "compare --set rotor.motor.inertia=nan", nullptr, "--set rotor.motor.inertia=nan: rotor.motor.inertia = nan: must be finite"},
    {"set_rtol_above_one", "compare --set simulation.rtol=2", nullptr, "--set simulation.rtol=2: simulation.rtol = 2: must be in"},
    {"set_malformed_key", "modes --set shaft..stiffness=1", nullptr, "--set shaft..stiffness=1: malformed key"},
    // --- sweep --param, --points, --shard, --solver, --out ---
    {"param_no_equals", "sweep --param shaft.I.stiffness", nullptr, "--param shaft.I.stiffness: expected KEY=START:STOP:N", true},
    {"param_zero_points", "sweep --param shaft.I.stiffness=1:2:0", nullptr, "--param shaft.I.stiffness=1:2:0: N '0' must be a whole number", true},
    {"param_start_not_number", "sweep --param shaft.I.stiffness=a:2:3", nullptr, "--param shaft.I.stiffness=a:2:3: START 'a' is not a number", true},
    {"param_log_negative", "sweep --param shaft.I.stiffness=-1:2:3log", nullptr, "a logarithmic range needs START and STOP > 0", true},
    {"param_empty_list_value", "sweep --param shaft.I.stiffness=1,,2", nullptr, "--param shaft.I.stiffness=1,,2: empty value in the list", true},
    {"param_unknown_key", "sweep --param shaft.I.colour=1,2", nullptr, "--param shaft.I.colour: unknown key 'shaft.I.colour'", true},
    {"param_unknown_kind", "sweep --param gear.x.y=1,2", nullptr, "--param gear.x.y: unknown kind 'gear'", true},
    {"param_unknown_element", "sweep --param mesh.nothere.damping_ratio=0.1,0.2", nullptr, "--param mesh.nothere.damping_ratio: no mesh named 'nothere' in the model\n", true},
    {"param_misspelt_shaft", "sweep --param shaft.i.damping_ratio=0.1,0.2", nullptr,
     "--param shaft.i.damping_ratio: no shaft named 'i' in the model (did you mean 'I'?)", true},
    {"param_incompatible_units", "sweep --param 'shaft.I.diameter=12 mm:1 s:3'", nullptr, "incompatible units 'mm' and 's'", true},
    {"param_twice", "sweep --param shaft.I.stiffness=1,2 --param shaft.I.stiffness=3,4", nullptr, "--param shaft.I.stiffness is given twice", true},
    {"points_missing_file", "sweep --points $DIR/nonexistent.csv", nullptr, "$DIR/nonexistent.csv: cannot open the points file", true},
    {"shard_malformed", "sweep --param shaft.I.stiffness=1,2 --shard x", nullptr, "--shard x: expected I/N", true},
    {"shard_out_of_range", "sweep --param shaft.I.stiffness=1,2 --shard 2/2", nullptr, "--shard 2/2: I must be between 0 and N-1", true},
    {"solver_unknown", "sweep --param shaft.I.stiffness=1,2 --solver rk4", nullptr, "--solver rk4: unknown solver 'rk4'", true},
    {"sweep_unwritable_out", "sweep --param shaft.I.stiffness=1,2 --out /nonexistent/dir/x.csv", nullptr,
     "/nonexistent/dir/x.csv: cannot write here"},
    {"threads_not_a_number", "sweep --param shaft.I.stiffness=1,2 --threads abc", nullptr, "the argument ('abc') for option '--threads' is invalid", true},
    // --- compare and frf options ---
    {"compare_rtol_zero", "compare --rtol 0", nullptr, "rtol = 0"},
    {"compare_rtol_one", "compare --rtol 1", nullptr, "rtol = 1"},
    {"compare_t_end_negative", "compare --t-end -1", nullptr, "--t-end -1: simulation.t_end = -1: must be > 0"},
    {"compare_dt_above_t_end", "compare --t-end 1 --dt 10", nullptr, "--dt 10: simulation.dt = 10: the output step dt must not exceed t_end = 1 s"},
    {"compare_dt_too_many_samples", "compare --t-end 1e300", nullptr, "more than simulation.max_samples"},
    {"compare_fail_above_negative", "compare --fail-above -1", nullptr, "--fail-above must be finite and > 0"},
    {"frf_f_min_zero", "frf --f-min 0", nullptr, "f_min must be finite and > 0 Hz", true},
    {"frf_points_one", "frf --points 1", nullptr, "points must be >= 2, got 1", true},
    {"frf_unknown_rotor", "frf --rotor nobody", nullptr, "no rotor named 'nobody'", true},
    {"frf_unwritable_out", "frf --out /nonexistent/dir/x.csv", nullptr, "/nonexistent/dir/x.csv: cannot write here"},
    {"unknown_option", "modes --frobnicate", nullptr, "unrecognised option '--frobnicate' (see geardyn modes --help)"},
    {"misspelt_option", "simulate --tend 1", nullptr, "geardyn simulate: usage error: unrecognised option '--tend' (did you mean '--t-end'?) (see geardyn simulate --help)"},
    {"misspelt_command", "simulat", nullptr, "geardyn: unknown command 'simulat' (did you mean 'simulate'?) (see geardyn --help)"},
    {"unknown_command", "frobnicate", nullptr, "geardyn: unknown command 'frobnicate' (see geardyn --help)"},
    // --- merge ---
    {"merge_missing_shard_file", "merge $DIR/out.csv $DIR/nonexistent.csv", nullptr, "$DIR/nonexistent.csv: cannot open the shard file"},
    {"merge_not_a_shard", "merge $DIR/out.csv $MODEL", "point,x\n0,1\n", "$MODEL:1: not a geardyn sweep shard"},
    {"merge_empty_shard", "merge $DIR/out.csv $MODEL", "", "$MODEL:1: not a geardyn sweep shard"},
    {"merge_malformed_identity", "merge $DIR/out.csv $MODEL", "# geardyn-sweep id=x shard=a/b\n", "$MODEL:1: malformed identity line"},
    {"merge_unwritable_output", "merge /nonexistent/dir/m.csv $MODEL",
     "# geardyn-sweep id=0123456789abcdef version=0 points=1 shard=0/1\npoint,status\n0,ok\n", "/nonexistent/dir/m.csv: cannot write here"},
};

std::string substitute(std::string s, const std::string& dir, const std::string& model) {
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"$MODEL", model}, {"$DIR", dir}})
    for (auto p = s.find(key); p != std::string::npos; p = s.find(key, p + value.size())) s.replace(p, key.size(), value);
  return s;
}

class BadInput : public ::testing::TestWithParam<Bad> {};

TEST_P(BadInput, ExitTwoOneLineNothingWritten) {
  const Bad& b = GetParam();
  const std::string dir = root_dir() + "/" + b.name;
  fs::create_directories(dir);
  const std::string model = dir + (std::string(b.command).rfind("merge", 0) == 0 ? "/shard.csv" : "/model.toml");
  std::vector<std::string> files;
  if (b.model) {
    std::ofstream(model, std::ios::binary) << b.model;
    files.push_back(fs::path(model).filename().string());
  }
  // Every case has an existing out.csv; commands that write one are pointed at it.
  const std::string out = dir + "/out.csv";
  std::ofstream(out, std::ios::binary) << kOld;
  files.push_back("out.csv");

  std::string args = substitute(b.command, dir, model);
  if (b.out) args += " --out '" + out + "'";
  // Runs on the bundled model are kept short in case a check were missing (a model file's own
  // [simulation] values are under test, so they are never overridden).
  if (!b.model && (std::string(b.command).rfind("sweep", 0) == 0 || std::string(b.command).rfind("compare", 0) == 0))
    args += SHORT;
  const CliRun r = run_cli(dir, args);
  const std::string expect = substitute(b.expect, dir, model);

  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << args << "\nexpected: " << expect << "\ngot: " << r.err;
  EXPECT_EQ(r.out, "") << args;
  EXPECT_EQ(slurp(out), kOld) << args;
  EXPECT_EQ(leftovers(dir, files), std::vector<std::string>{}) << args;
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::ValuesIn(kTable),
                         [](const ::testing::TestParamInfo<Bad>& i) { return std::string(i.param.name); });

TEST(BadInput, TableCoversEveryCommandWithAtLeastFortyCases) {
  EXPECT_GE(std::size(kTable), 40u);
  for (const char* cmd : {"modes", "compare", "frf", "sweep", "merge"}) {
    const auto n = std::count_if(std::begin(kTable), std::end(kTable),
                                 [&](const Bad& b) { return std::string(b.command).rfind(cmd, 0) == 0; });
    EXPECT_GE(n, 3) << cmd;
  }
}

TEST(BadInput, HugeModelFileIsRefused) {
  const std::string dir = root_dir() + "/huge";
  fs::create_directories(dir);
  const std::string model = dir + "/model.toml";
  {
    std::ofstream m(model, std::ios::binary);
    const std::string line(1023, '#');
    for (int i = 0; i < 17 * 1024; ++i) m << line << "\n";  // 17 MiB of comments
  }
  std::ofstream(dir + "/out.csv") << kOld;
  for (const std::string& args : {"modes '" + model + "'", "sweep '" + model + "' --param shaft.I.stiffness=1,2 --out '" + dir + "/out.csv'"}) {
    const CliRun r = run_cli(dir, args);
    EXPECT_EQ(r.status, 2) << args << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("16 MiB"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(dir + "/out.csv"), kOld);
  EXPECT_EQ(leftovers(dir, {"model.toml", "out.csv"}), std::vector<std::string>{});
}

// The simulate command (when this build has it) rejects bad model files the same way.
TEST(BadInput, SimulateRejectsBadModelsWithoutWriting) {
  if (run_cli(root_dir(), "--help").out.find("  simulate") == std::string::npos) GTEST_SKIP() << "no simulate command";
  for (const Bad& b : kTable) {
    if (!b.model || std::string(b.command).rfind("merge", 0) == 0 || std::string(b.command).rfind("sweep", 0) == 0) continue;
    const std::string dir = root_dir() + "/simulate_" + b.name;
    fs::create_directories(dir);
    const std::string model = dir + "/model.toml", out = dir + "/out.csv";
    std::ofstream(model, std::ios::binary) << b.model;
    std::ofstream(out, std::ios::binary) << kOld;
    const CliRun r = run_cli(dir, "simulate '" + model + "' --out '" + out + "'");
    EXPECT_EQ(r.status, 2) << b.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(substitute(b.expect, dir, model)), std::string::npos) << b.name << ": " << r.err;
    EXPECT_EQ(slurp(out), kOld) << b.name;
    EXPECT_EQ(leftovers(dir, {"model.toml", "out.csv"}), std::vector<std::string>{}) << b.name;
  }
}

// --- interrupted runs ---

pid_t spawn_cli(const std::vector<std::string>& args, const std::string& dir, const char* env_extra = nullptr) {
  std::vector<std::string> all{kCli};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  const std::string extra_name = env_extra ? std::string(env_extra, std::strchr(env_extra, '=') + 1) : "";
  for (char** e = environ; *e; ++e)
    if (extra_name.empty() || std::string(*e).rfind(extra_name, 0) != 0) env_store.emplace_back(*e);  // env_extra replaces
  if (env_extra) env_store.emplace_back(env_extra);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string err = dir + "/.stderr";
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, kCli.c_str(), &fa, nullptr, argv.data(), envp.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int wait_status(pid_t pid) {
  int raw = 0;
  waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw);
}

bool temp_file_appears(const std::string& dir, const std::string& stem, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().rfind(stem + ".tmp", 0) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = root_dir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/out.csv") << kOld;
  return dir;
}

TEST(Interrupt, SigintDuringALongSweepLeavesTheOldFile) {
  const std::string dir = fresh_dir("sigint_sweep");
  const pid_t pid = spawn_cli({"sweep", "--param", "mesh.main.damping_ratio=0.03:0.17:2000", "--solver", "exact,modal,cvode",
                               "--threads", "2", "--out", dir + "/out.csv"},
                              dir);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_status(pid), 130);
  EXPECT_EQ(slurp(dir + "/out.csv"), kOld);
  const std::string err = slurp(dir + "/.stderr");
  EXPECT_NE(err.find("interrupted by SIGINT"), std::string::npos) << err;
  EXPECT_EQ(leftovers(dir, {"out.csv", ".stderr"}), std::vector<std::string>{});
}

// The hook GEARDYN_TEST_WRITE_DELAY_MS holds the temporary file open, so the signal lands mid-write.
TEST(Interrupt, SigtermDuringTheWriteRemovesTheTemporaryFile) {
  const std::string dir = fresh_dir("sigterm_write");
  const pid_t pid = spawn_cli({"sweep", "--param", "mesh.main.damping_ratio=0.03,0.05", "--set", "simulation.t_end=0.05",
                               "--set", "simulation.dt=1e-3", "--out", dir + "/out.csv"},
                              dir, "GEARDYN_TEST_WRITE_DELAY_MS=20000");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(temp_file_appears(dir, "out.csv", 60.0));
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_status(pid), 143);
  EXPECT_EQ(slurp(dir + "/out.csv"), kOld);
  EXPECT_EQ(leftovers(dir, {"out.csv", ".stderr"}), std::vector<std::string>{});
}

TEST(Interrupt, SigintDuringAFrfWriteLeavesNoFileWhenThereWasNone) {
  const std::string dir = fresh_dir("sigint_frf");
  fs::remove(dir + "/out.csv");
  const pid_t pid = spawn_cli({"frf", "--points", "50", "--out", dir + "/out.csv"}, dir, "GEARDYN_TEST_WRITE_DELAY_MS=20000");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(temp_file_appears(dir, "out.csv", 60.0));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_status(pid), 130);
  EXPECT_FALSE(fs::exists(dir + "/out.csv"));
  EXPECT_EQ(leftovers(dir, {".stderr"}), std::vector<std::string>{});
}

// A stand-in gnuplot creates its outputs (the plot's temporary .svg, then .png) slowly, so the signal
// lands while it runs: the handler must kill it and remove every temporary file of the plot.
TEST(Interrupt, SigtermDuringGnuplotLeavesNoTemporaryFile) {
  const std::string dir = fresh_dir("sigterm_plot");
  fs::remove(dir + "/out.csv");
  fs::create_directories(dir + "/bin");
  {
    std::ofstream g(dir + "/bin/gnuplot");
    g << "#!/bin/sh\n"
         "for f in $(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\" \"$1\"); do echo partial > \"$f\"; sleep 3; done\n";
  }
  fs::permissions(dir + "/bin/gnuplot", fs::perms::owner_all);
  const std::string path = "PATH=" + dir + "/bin:" + (std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
  const pid_t pid = spawn_cli({"plot", "modes", "--out", dir + "/m"}, dir, path.c_str());
  ASSERT_GT(pid, 0);
  bool svg = false;
  for (int i = 0; i < 3000 && !svg; ++i) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      svg = svg || (n.rfind("m.tmp", 0) == 0 && n.size() > 4 && n.compare(n.size() - 4, 4, ".svg") == 0);
    }
    if (!svg) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(svg) << slurp(dir + "/.stderr");
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_status(pid), 143);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(leftovers(dir, {"m.data.csv", ".stderr", "bin"}), std::vector<std::string>{});
}

TEST(Interrupt, SimulateInterruptedLeavesTheOldFile) {
  const std::string dir = fresh_dir("sigint_simulate");
  if (run_cli(dir, "--help").out.find("  simulate") == std::string::npos) GTEST_SKIP() << "no simulate command";
  const pid_t pid = spawn_cli({"simulate", "--set", "simulation.t_end=10000", "--set", "simulation.dt=1e-2", "--out", dir + "/out.csv"}, dir);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_status(pid), 143);
  EXPECT_EQ(slurp(dir + "/out.csv"), kOld);
  EXPECT_EQ(leftovers(dir, {"out.csv", ".stderr"}), std::vector<std::string>{});
}

}  // namespace
