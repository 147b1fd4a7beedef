// The command-line program itself: help, version, modes on bundled data, exit statuses, messages.
#include <gtest/gtest.h>

#include <algorithm>

#include "test_text.hpp"
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

const std::string kCli = GEARDYN_CLI;
const std::string kData = GEARDYN_DATA_DIR;

struct CliRun {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

using geardyn::test::slurp;

std::string temp_dir() {
  static std::string dir = [] {
    char tmpl[] = "/tmp/geardyn_cli_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

CliRun run_cli(const std::string& args) {
  const std::string out = temp_dir() + "/stdout", err = temp_dir() + "/stderr";
  const std::string cmd = "'" + kCli + "' " + args + " >" + out + " 2>" + err + " </dev/null";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

std::string write_model(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

TEST(Cli, HelpAndVersion) {
  CliRun r = run_cli("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("modes"), std::string::npos);
  EXPECT_NE(r.out.find("exit status"), std::string::npos);
  r = run_cli("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "geardyn " GEARDYN_VERSION "\n");
  r = run_cli("modes --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--set"), std::string::npos);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli("").status, 2);
  EXPECT_EQ(run_cli("frobnicate").status, 2);
  CliRun r = run_cli("modes --no-such-option");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("usage error"), std::string::npos);
}

// A misspelt option of any command is refused with the option it resembles (issue 30): every
// long option of every command (--list-commands, COMMAND --list-options), misspelt by one letter
// inserted after its first (boost's prefix guessing takes no insertion for the option).
TEST(Cli, EveryMisspeltOptionOfEveryCommandSuggestsTheOption) {
  const CliRun commands = run_cli("--list-commands");
  ASSERT_EQ(commands.status, 0) << commands.err;
  std::istringstream cl(commands.out);
  int options = 0;
  for (std::string line; std::getline(cl, line);) {
    const std::string cmd = line.substr(0, line.find('\t'));
    const CliRun list = run_cli(cmd + " --list-options");
    ASSERT_EQ(list.status, 0) << cmd << ": " << list.err;
    std::istringstream ol(list.out);
    for (std::string o; std::getline(ol, o);) {
      if (o.rfind("option\t--", 0) != 0) continue;
      const std::string name = o.substr(7, o.find('\t', 7) - 7);  // --NAME
      const std::string typo = name.substr(0, 3) + "q" + name.substr(3);
      const CliRun r = run_cli(cmd + " " + typo + " 1");
      ++options;
      EXPECT_EQ(r.status, 2) << cmd << " " << typo;
      EXPECT_EQ(r.err, "geardyn " + cmd + ": usage error: unrecognised option '" + typo + "' (did you mean '" + name +
                           "'?) (see geardyn " + cmd + " --help)\n");
    }
  }
  EXPECT_GE(options, 50);
}

TEST(Cli, MisspeltCommandSuggestsTheCommand) {
  const CliRun r = run_cli("simulat");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn: unknown command 'simulat' (did you mean 'simulate'?) (see geardyn --help)\n");
  EXPECT_EQ(run_cli("frobnicate").err, "geardyn: unknown command 'frobnicate' (see geardyn --help)\n");
}

// A solver that cannot run the model names what chose it (issue 30): the model file's key (with
// its line), --solver, or --set; the whole line, as the model reader words its errors.
TEST(Cli, SolverRefusalNamesTheKeyOrOptionThatChoseIt) {
  const std::string backlash = kData + "/paper2022_backlash.toml";
  const std::string refusal = "modal cannot solve mesh 'main': its element law 'backlash' switches between discrete states "
                              "(contact or stiffness: events), and the modal solver locates no events\n";
  CliRun r = run_cli("simulate '" + backlash + "' --solver modal");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn simulate: error: --solver modal: simulation.solver = \"modal\": " + refusal);
  r = run_cli("simulate '" + backlash + "' --set simulation.solver=modal");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn simulate: error: --set simulation.solver=modal: simulation.solver = \"modal\": " + refusal);
  std::string model = slurp(backlash);
  const auto at = model.find("[simulation]\n");
  ASSERT_NE(at, std::string::npos);
  model.insert(at + 13, "solver = \"modal\"\n");
  const std::string path = write_model("backlash_modal.toml", model);
  const long line = std::count(model.begin(), model.begin() + static_cast<long>(at), '\n') + 2;
  r = run_cli("simulate '" + path + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn simulate: error: " + path + ":" + std::to_string(line) + ": simulation.solver = \"modal\": " + refusal);
}

// A misspelt element in a --set key: the nearest name of that kind (issue 30).
TEST(Cli, MisspeltElementNameSuggestsTheElement) {
  const std::string grounded = write_model("grounded.toml", "[[rotor]]\nname = \"a\"\ninertia = 1\n[[ground]]\nrotor = \"a\"\nstiffness = 5\n");
  CliRun r = run_cli("modes '" + grounded + "' --set ground.aa.stiffness=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn modes: error: --set ground.aa.stiffness=1: no ground on rotor 'aa' in the model (did you mean 'a'?)\n");
  r = run_cli("modes --set shaft.III.stiffness=1");
  EXPECT_EQ(r.err, "geardyn modes: error: --set shaft.III.stiffness=1: no shaft named 'III' in the model (did you mean 'II'?)\n");
  r = run_cli("modes --set torque.7.value=1");  // torques are numbered: nothing to suggest
  EXPECT_EQ(r.err, "geardyn modes: error: --set torque.7.value=1: no torque number 7 in the model\n");
}

TEST(Cli, ModesTableOnTheBundledModel) {
  const CliRun r = run_cli("modes");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("paper2022"), std::string::npos);
  EXPECT_NE(r.out.find("123.03358"), std::string::npos);
  EXPECT_NE(r.out.find("204.738003"), std::string::npos);
  EXPECT_NE(r.out.find("8315.7073"), std::string::npos);
  EXPECT_NE(r.out.find("non-proportionality index"), std::string::npos);
}

TEST(Cli, ModesJsonCarriesThePublishedTable) {
  const CliRun r = run_cli("modes '" + kData + "/paper2022_as_computed.toml' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dofs"], nlohmann::json({"motor", "pinion", "wheel", "load"}));
  ASSERT_EQ(j["modes"].size(), 4u);
  EXPECT_TRUE(j["modes"][0]["rigid_body"].get<bool>());
  EXPECT_TRUE(j["modes"][0]["damping_ratio"].is_null());
  const double printed[] = {30.42935750, 66.93996166, 1652.198669};
  for (int k = 0; k < 3; ++k) {
    const double f = j["modes"][k + 1]["frequency_hz"].get<double>() * 2 * M_PI / std::sqrt(1000.0);
    EXPECT_NEAR(f, printed[k], 1e-8 * printed[k]);
    EXPECT_NEAR(j["modes"][k + 1]["omega_rad_s"].get<double>(), 2 * M_PI * j["modes"][k + 1]["frequency_hz"].get<double>(), 1e-9);
  }
  EXPECT_NEAR(std::abs(j["modes"][3]["shape"][1].get<double>()), 0.9997741, 5e-7);
  EXPECT_EQ(j["matrices"]["K"].size(), 4u);
  EXPECT_TRUE(j["non_proportionality_index"].is_number());
  EXPECT_TRUE(j["modal_damping_coupling"][0][0].is_null());
}

TEST(Cli, SetWithAndWithoutWildcard) {
  CliRun r = run_cli("modes --json --set mesh.main.stiffness=1e12");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["modes"][3]["frequency_hz"].get<double>(), 1e5);
  r = run_cli("modes --json --set 'shaft.*.damping_ratio=0' --set mesh.main.damping_ratio=0");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["modes"][1]["damping_ratio"].get<double>(), 0.0);
  r = run_cli("modes --set 'shaft.*.nonsense=1'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown key 'shaft.I.nonsense'"), std::string::npos) << r.err;
  r = run_cli("modes --set rotor.nobody.inertia=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no rotor named 'nobody'"), std::string::npos) << r.err;
}

struct Bad {
  const char* name;
  const char* text;
  const char* expect;  // substring of the one-line message (besides the file name)
};

class CliBadModel : public ::testing::TestWithParam<Bad> {};

TEST_P(CliBadModel, OneLineExitTwoNamingFileAndKey) {
  const Bad& b = GetParam();
  const std::string path = write_model(std::string(b.name) + ".toml", b.text);
  const CliRun r = run_cli("modes '" + path + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

#define ROTORS "[[rotor]]\nname = \"a\"\ninertia = 1\n[[rotor]]\nname = \"b\"\ninertia = 1\n"
#define SHAFT "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\nstiffness = 10\n"

INSTANTIATE_TEST_SUITE_P(
    Table, CliBadModel,
    ::testing::Values(Bad{"syntax", "[[rotor]\n", ":1: TOML syntax error"},
                      Bad{"empty", "\n \n", "the model file is empty"},
                      Bad{"unknown_key", ROTORS SHAFT "colour = 1\n", ":12: unknown key 'shaft.s.colour'"},
                      Bad{"wrong_unit", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nto = \"b\"\nstiffness = \"10 N*m\"\n",
                          ":11: shaft.s.stiffness = \"10 N*m\""},
                      Bad{"negative", ROTORS SHAFT "[[ground]]\nrotor = \"a\"\nstiffness = -5\n", "ground.a.stiffness = -5: must be >= 0"},
                      Bad{"zero_inertia", "[[rotor]]\nname = \"a\"\ninertia = 0\n", ":3: rotor.a.inertia = 0: must be > 0"},
                      Bad{"disconnected", ROTORS, "rotor 'b' is not connected to rotor 'a'"},
                      Bad{"missing_key", ROTORS "[[shaft]]\nname = \"s\"\nfrom = \"a\"\nstiffness = 10\n", "shaft.s.to = (missing)"},
                      Bad{"dt", ROTORS SHAFT "[simulation]\nt_end = 1\ndt = 3\n", "must not exceed t_end"}),
    [](const ::testing::TestParamInfo<Bad>& i) { return std::string(i.param.name); });

TEST(Cli, MissingModelFile) {
  const CliRun r = run_cli("modes /nonexistent/model.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/model.toml: cannot open"), std::string::npos) << r.err;
}

}  // namespace

// The command reference and the exit statuses are generated from --help and --list-options when
// the manual is built; ctest docs.reference_generated (tests/docs_reference_test.py) checks them.

namespace {

const char* kShort = " --set simulation.t_end=0.2 --set simulation.dt=1e-3";

TEST(CliSweep, WritesCsvAndJsonSummary) {
  const std::string out = temp_dir() + "/sweep.csv";
  std::remove(out.c_str());
  const CliRun r = run_cli(std::string("sweep --param 'shaft.*.damping_ratio=0.005:0.007:2' --param mesh.main.damping_ratio=0.03,0.17") +
                           kShort + " --json --out '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points_ok"].get<int>(), 4);
  EXPECT_TRUE(j["argmax"].contains("peak_mesh_force_main_N"));
  const std::string csv = slurp(out);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_EQ(csv.rfind("point,shaft.*.damping_ratio,mesh.main.damping_ratio,status,", 0), 0u) << csv.substr(0, 200);
}

// The sweep takes its solvers from the registry: ARKODE too, with error and step columns named
// after it; the CVODE columns keep their names and order.
TEST(CliSweep, RunsEveryRegisteredIntegrator) {
  const CliRun r = run_cli(std::string("sweep --param mesh.main.damping_ratio=0.03,0.17 --solver modal,exact,cvode,arkode") + kShort);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string head = r.out.substr(0, r.out.find('\n'));
  const auto at = [&](const char* col) { return head.find(col); };
  ASSERT_NE(at(",modal_error_mesh_force,"), std::string::npos) << head;
  ASSERT_NE(at(",cvode_error_mesh_force,cvode_error_omega,cvode_steps,"), std::string::npos) << head;
  ASSERT_NE(at(",arkode_error_mesh_force,arkode_error_omega,arkode_steps,"), std::string::npos) << head;
  EXPECT_LT(at("cvode_steps"), at("arkode_error_mesh_force"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3);
  const CliRun twice = run_cli(std::string("sweep --param mesh.main.damping_ratio=0.03 --solver exact,exact") + kShort);
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("'exact' is given twice"), std::string::npos) << twice.err;
}

TEST(CliSweep, FailedPointExitsFour) {
  const CliRun r = run_cli(std::string("sweep --param rotor.motor.inertia=1e-3,0") + kShort);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_NE(r.err.find("point 1 failed"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find(",failed,"), std::string::npos);
}

TEST(CliSweep, BadArgumentsExitTwoAndWriteNothing) {
  const std::string out = temp_dir() + "/never.csv";
  std::remove(out.c_str());
  for (const std::string a : {"sweep --param 'x=1:2'", "sweep --param shaft.I.stiffness=1:2:3 --shard 2/2",
                              "sweep --param shaft.I.stiffness=1:2:3 --shard x", "sweep",
                              "sweep --param shaft.I.stiffness=1:2:3 --solver rk4",
                              "sweep --param shaft.I.stiffness=1:2:3 --out /nonexistent/dir/x.csv"}) {
    const CliRun r = run_cli(a + " --out '" + out + "'");
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << a << ": " << r.err;
  }
  EXPECT_FALSE(std::ifstream(out).good());
}

TEST(CliSweep, ShardsAndMerge) {
  const std::string d = temp_dir();
  const std::string base = std::string("sweep --param mesh.main.damping_ratio=0.03:0.17:5") + kShort;
  ASSERT_EQ(run_cli(base + " --out '" + d + "/full.csv'").status, 0);
  for (int i = 0; i < 2; ++i) ASSERT_EQ(run_cli(base + " --shard " + std::to_string(i) + "/2 --out '" + d + "/s" + std::to_string(i) + ".csv'").status, 0);
  CliRun r = run_cli("merge '" + d + "/merged.csv' '" + d + "/s1.csv' '" + d + "/s0.csv'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(d + "/merged.csv"), slurp(d + "/full.csv"));
  r = run_cli("merge '" + d + "/m2.csv' '" + d + "/s1.csv'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing shard(s) 0/2"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(d + "/m2.csv").good());
}

}  // namespace

namespace {

// geardyn compare and geardyn frf on the bundled model (short runs; the numbers themselves are
// checked in exact_vs_cvode_test.cpp and golden_test.cpp).
const char* kCompareShort = " --t-end 0.3 --dt 1e-3";

std::size_t lines_of(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(CliCompare, TableOnTheBundledModel) {
  const CliRun r = run_cli(std::string("compare") + kCompareShort);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* s : {"paper2022", "cvode_abs", "cvode_rel", "modal_abs", "modal_rel", "mesh_deflection", "mesh_force",
                        "shaft_torque", "rotor_speed", "classical (proportional) damping assumption",
                        "non-proportionality index", "wall time of each solve"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_EQ(r.out.find("regression gate"), std::string::npos);  // only with --fail-above
}

TEST(CliCompare, JsonFields) {
  const CliRun r = run_cli(std::string("compare --json") + kCompareShort);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"]["name"], "paper2022");
  EXPECT_EQ(j["grid"]["samples"].get<int>(), 301);
  EXPECT_EQ(j["grid"]["dt_s"].get<double>(), 1e-3);
  EXPECT_GT(j["cvode"]["steps"].get<long>(), 0);
  for (const char* q : {"mesh_deflection", "mesh_force", "shaft_torque", "rotor_speed"}) {
    const auto& e = j["errors_vs_exact"][q];
    ASSERT_TRUE(e.is_object()) << q;
    EXPECT_TRUE(e["unit"].is_string()) << q;
    for (const char* s : {"cvode", "modal"})
      for (const char* f : {"max_abs", "relative", "max_reference", "t_at_max_s"}) EXPECT_TRUE(e[s][f].is_number()) << q << s << f;
    // CVODE at the default tolerances is far closer to exact than the classical-damping assumption.
    EXPECT_LT(e["cvode"]["relative"].get<double>(), 1e-5) << q;
    EXPECT_LT(e["cvode"]["relative"].get<double>(), e["modal"]["relative"].get<double>()) << q;
  }
  EXPECT_EQ(j["errors_vs_exact"]["mesh_force"]["unit"], "N");
  EXPECT_EQ(j["errors_vs_exact"]["rotor_speed"]["unit"], "rad/s");
  EXPECT_GT(j["non_proportionality_index"].get<double>(), 0.0);
  EXPECT_EQ(j["modal_damping_coupling"].size(), 4u);
  for (const char* s : {"exact", "cvode", "modal"}) EXPECT_GE(j["wall_time_s"][s].get<double>(), 0.0) << s;
  EXPECT_TRUE(j["worst_cvode_relative_error"].is_number());
  EXPECT_FALSE(j.contains("fail_above"));
}

TEST(CliCompare, FailAboveGate) {
  // Exit status 3 when CVODE differs from exact by more than X, 0 when it does not.
  CliRun r = run_cli(std::string("compare --fail-above 1e-300") + kCompareShort);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.out.find("regression gate --fail-above 1e-300"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAILED"), std::string::npos) << r.out;
  r = run_cli(std::string("compare --fail-above 1e-3") + kCompareShort);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("-> ok"), std::string::npos) << r.out;
  r = run_cli(std::string("compare --json --fail-above 1e-300") + kCompareShort);
  EXPECT_EQ(r.status, 3) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["fail_above"]["failed"].get<bool>());
  EXPECT_EQ(j["fail_above"]["threshold"].get<double>(), 1e-300);
  r = run_cli(std::string("compare --json --fail-above 1e-3") + kCompareShort);
  EXPECT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["fail_above"]["failed"].get<bool>());
}

TEST(CliCompare, BadOptionsExitTwoWithOneLine) {
  for (const std::string a : {"compare --fail-above 0", "compare --fail-above -1", "compare --fail-above nan",
                              "compare --fail-above abc", "compare --t-end -1", "compare --dt 0", "compare --rtol 0",
                              "compare --rtol 2", "compare --atol -1", "compare --no-such-option",
                              "compare /nonexistent/model.toml", "compare --set mesh.main.nonsense=1"}) {
    const CliRun r = run_cli(a);
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(r.out, "") << a;
    EXPECT_EQ(lines_of(r.err), 1u) << a << ": " << r.err;
    EXPECT_EQ(r.err.rfind("geardyn compare: ", 0), 0u) << a << ": " << r.err;
  }
}

TEST(CliFrf, OutWritesCsvWithUnitsAndPrintsPeaks) {
  const std::string d = temp_dir() + "/frf";
  ASSERT_EQ(std::system(("mkdir -p '" + d + "'").c_str()), 0);
  const std::string out = d + "/frf.csv";
  std::remove(out.c_str());
  const CliRun r = run_cli("frf --points 60 --f-min 10 --f-max 20000 --out '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rotor 'motor'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("resonance peaks"), std::string::npos) << r.out;
  const std::string csv = slurp(out);
  EXPECT_EQ(lines_of(csv), 61u);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("frequency_hz,mesh_force_main_direct_abs_N_per_Nm,mesh_force_main_direct_phase_deg,"
                         "mesh_force_main_modal_abs_N_per_Nm,mesh_force_main_modal_phase_deg,",
                         0),
            0u)
      << header;
  EXPECT_NE(header.find("shaft_torque_I_direct_abs_Nm_per_Nm"), std::string::npos) << header;
  EXPECT_NE(header.find("shaft_torque_II_modal_phase_deg"), std::string::npos) << header;
  // First and last rows are the grid ends.
  std::istringstream rows(csv);
  std::string line, last;
  std::getline(rows, line);
  std::getline(rows, line);
  EXPECT_EQ(std::stod(line.substr(0, line.find(','))), 10.0);
  while (std::getline(rows, line)) last = line;
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), 20000.0, 1e-9 * 20000.0);
  // Atomic write: only the final file is left in the directory (no temporary).
  const std::string listing = temp_dir() + "/frf_listing";
  ASSERT_EQ(std::system(("ls -A '" + d + "' >'" + listing + "'").c_str()), 0);
  EXPECT_EQ(slurp(listing), "frf.csv\n");
}

TEST(CliFrf, CsvOnStdoutAndJson) {
  CliRun r = run_cli("frf --points 5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines_of(r.out), 6u);
  EXPECT_EQ(r.out.rfind("frequency_hz,", 0), 0u);
  r = run_cli("frf --json --points 40 --rotor load --f-min 5 --f-max 15000");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["input_rotor"], "load");
  ASSERT_EQ(j["frequency_hz"].size(), 40u);
  EXPECT_EQ(j["frequency_hz"][0].get<double>(), 5.0);
  ASSERT_EQ(j["outputs"].size(), 3u);  // meshes then shafts
  EXPECT_EQ(j["outputs"][0]["name"], "mesh_force_main");
  EXPECT_EQ(j["outputs"][0]["unit"], "N/(N*m)");
  EXPECT_EQ(j["outputs"][1]["unit"], "N*m/(N*m)");
  for (const auto& o : j["outputs"])
    for (const char* s : {"direct", "modal"}) {
      EXPECT_EQ(o[s]["real"].size(), 40u);
      EXPECT_EQ(o[s]["imag"].size(), 40u);
      EXPECT_TRUE(o[s]["peaks"].is_array());
    }
  EXPECT_TRUE(j["direct_method"].is_string());
  EXPECT_TRUE(j["modal_method"].is_string());
}

TEST(CliFrf, BadOptionsExitTwoAndLeaveNoFile) {
  const std::string out = temp_dir() + "/frf_never.csv", kept = temp_dir() + "/frf_kept.csv";
  std::remove(out.c_str());
  std::ofstream(kept) << "previous contents\n";
  for (const std::string a : {"frf --points 1", "frf --points x", "frf --f-min 0", "frf --f-min -3", "frf --f-min 100 --f-max 50",
                              "frf --rotor nobody", "frf --no-such-option", "frf /nonexistent/model.toml"}) {
    for (const std::string& path : {out, kept}) {
      const CliRun r = run_cli(a + " --out '" + path + "'");
      EXPECT_EQ(r.status, 2) << a << ": " << r.err;
      EXPECT_EQ(r.out, "") << a;
      EXPECT_EQ(lines_of(r.err), 1u) << a << ": " << r.err;
      EXPECT_EQ(r.err.rfind("geardyn frf: ", 0), 0u) << a << ": " << r.err;
    }
  }
  const CliRun r = run_cli("frf --out /nonexistent/dir/frf.csv");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/dir/frf.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(out).good());
  EXPECT_EQ(slurp(kept), "previous contents\n");  // a failed run leaves an existing file untouched
}

}  // namespace

namespace {

// geardyn simulate: the main job. Short runs keep the suite fast; the 8 s default scenario is
// exercised by the CVODE, exact and golden tests.
const char* kShortSim = " --t-end 0.5 --dt 1e-3";

TEST(CliSimulate, WritesCsvWithUnitsAndSummary) {
  const std::string out = temp_dir() + "/resp.csv";
  std::remove(out.c_str());
  const CliRun r = run_cli(std::string("simulate") + kShortSim + " --out '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("mesh_force_main_N [N]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dynamic_factor"), std::string::npos);
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.rfind("t_s,theta_motor_rad,theta_pinion_rad,theta_wheel_rad,theta_load_rad,omega_motor_rad_s,", 0), 0u);
  EXPECT_NE(csv.find(",mesh_deflection_main_m,mesh_force_main_N,shaft_torque_I_Nm,shaft_torque_II_Nm\n"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 502);  // header + 501 samples
}

TEST(CliSimulate, JsonSummaryAndStatisticsForEverySolver) {
  for (const std::string solver : {"cvode", "arkode", "exact", "modal"}) {
    const CliRun r = run_cli("simulate --json --solver " + solver + " --t-end 3 --dt 1e-3");
    ASSERT_EQ(r.status, 0) << solver << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["solver"], solver);
    EXPECT_EQ(j["grid"]["samples"].get<int>(), 3001);
    ASSERT_EQ(j["summary"]["meshes"].size(), 1u);
    const auto& segs = j["summary"]["meshes"][0]["segments"];
    ASSERT_EQ(segs.size(), 2u);  // breakpoint at 2 s (4 s is past t_end)
    EXPECT_EQ(segs[1]["t0_s"].get<double>(), 2.0);
    EXPECT_GT(segs[0]["dynamic_factor"].get<double>(), 1.0);
    EXPECT_GE(j["summary"]["meshes"][0]["contact_loss"]["sign_changes"].get<int>(), 1);
    if (solver == "cvode" || solver == "arkode") {
      EXPECT_EQ(j["statistics"]["restarts"].get<int>(), 1);
      EXPECT_EQ(j["statistics"]["stop_times_s"][0].get<double>(), 2.0);
      EXPECT_GT(j["statistics"]["steps"].get<int>(), 1000);
    }
  }
}

TEST(CliSimulate, SolverFailureExitsOneWithFlagAndWritesNothing) {
  const std::string out = temp_dir() + "/fail.csv";
  std::remove(out.c_str());
  const CliRun r = run_cli(std::string("simulate --set simulation.max_steps=10") + kShortSim + " --out '" + out + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("max_steps"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(out).good());
}

TEST(CliSimulate, BadTimeAndToleranceValuesExitTwo) {
  for (const std::string a : {"--t-end 0", "--t-end -1", "--t-end '5 m'", "--dt 20", "--dt 0", "--rtol 0", "--rtol 1", "--rtol -1e-6",
                              "--atol 0", "--method rk4", "--solver euler", "--t-end abc"}) {
    const CliRun r = run_cli("simulate " + a);
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << a << ": " << r.err;
    EXPECT_NE(r.err.find("--"), std::string::npos) << a << ": message should name the option: " << r.err;
  }
}

}  // namespace

namespace {

// Every --json output carries "schema_version" = 1 (cli/common.hpp kJsonSchemaVersion, added in
// one helper). Every command whose --help offers --json must be in this list.
TEST(CliJson, EveryJsonOutputHasSchemaVersion) {
  const std::string brief = " --set simulation.t_end=0.2 --set simulation.dt=1e-3";
  const std::string frf = temp_dir() + "/fit_measured_frf.csv";  // a measurement for geardyn fit
  ASSERT_EQ(run_cli("frf --points 30 --out '" + frf + "'").status, 0);
  const std::map<std::string, std::string> json_runs = {
      {"modes", "modes --json"},
      {"simulate", "simulate --json --solver exact" + brief},
      {"compare", "compare --json --t-end 0.2 --dt 1e-3"},
      {"frf", "frf --json --points 20"},
      {"sweep", "sweep --json --solver exact --param mesh.main.damping_ratio=0.03,0.17" + brief},
      {"periodic", "periodic '" + kData + "/gear_pair_backlash.toml' --json --samples 20"},
      {"frc", "frc '" + kData + "/gear_pair_backlash.toml' --param 'torque.0.frequency=1800 Hz:2200 Hz:4' --json"},
      {"damping", "damping --json --no-time --points 20"},
      {"fit", "fit --measured '" + frf + "' --param mesh.main.damping_ratio=0.05 --json"},
  };
  const CliRun help = run_cli("--help");
  ASSERT_EQ(help.status, 0);
  std::istringstream lines(help.out.substr(help.out.find("commands:")));
  std::string line;
  std::getline(lines, line);
  int commands = 0;
  while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {
    const std::string name = line.substr(2, line.find(' ', 2) - 2);
    ++commands;
    const CliRun h = run_cli(name + " --help");
    if (h.out.find("--json") != std::string::npos) {
      EXPECT_EQ(json_runs.count(name), 1u) << name << " offers --json";
    }
  }
  EXPECT_GE(commands, 7);
  for (const auto& [name, args] : json_runs) {
    const CliRun r = run_cli(args);
    ASSERT_EQ(r.status, 0) << args << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.is_object()) << args;
    ASSERT_TRUE(j.contains("schema_version")) << args;
    EXPECT_EQ(j["schema_version"], 1) << args;
  }
}

// ---- backlash models through every command (issue 13) ----
const std::string kBacklash = kData + "/gear_pair_backlash.toml";

TEST(CliBacklash, SimulateWritesContactColumnEventLogAndContactSummary) {
  const std::string csv = temp_dir() + "/bl.csv", ev = temp_dir() + "/bl_events.csv";
  const CliRun r = run_cli("simulate '" + kBacklash + "' --t-end 10ms --json --out '" + csv + "' --events '" + ev + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& mesh = j["summary"]["meshes"][0];
  EXPECT_FALSE(mesh.contains("contact_loss"));
  const auto& c = mesh["contact"];
  const long events = j["statistics"]["events"].get<long>();
  EXPECT_GT(events, 10);
  EXPECT_EQ(c["events"].get<long>(), events);
  EXPECT_EQ(c["separations"].get<long>() + c["impacts"].get<long>(), events);
  EXPECT_GT(c["max_impact_speed_m_s"].get<double>(), 0.0);
  EXPECT_GT(c["time_fraction_apart"].get<double>(), 0.0);
  EXPECT_LT(c["time_fraction_apart"].get<double>(), 1.0);
  EXPECT_EQ(mesh["segments"][0]["contact"]["events"].get<long>(), events);  // one load segment
  EXPECT_EQ(j["events_output"], ev);
  // The event log: header, one row per event, contact values in {-1, 0, 1}.
  std::istringstream log(slurp(ev));
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "t_s,element,from,to,x_m,xdot_m_s,graze");
  long rows = 0;
  while (std::getline(log, line)) {
    ++rows;
    EXPECT_EQ(line.find(",mesh_main,"), line.find(',')) << line;
  }
  EXPECT_EQ(rows, events);
  std::istringstream resp(slurp(csv));
  std::getline(resp, line);
  EXPECT_NE(line.find(",mesh_contact_main"), std::string::npos) << line;
  // The printed summary replaces "contact loss" by the contact statistics.
  const CliRun t = run_cli("simulate '" + kBacklash + "' --t-end 10ms");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("separations"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("contact loss"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("mode events (contact changes and stiffness switches, each a restart)"), std::string::npos) << t.out;
}

TEST(CliBacklash, CompareRunsCvodeAndArkodeAgainstExactAndPairsEvents) {
  const CliRun r = run_cli("compare '" + kBacklash + "' --t-end 10ms --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["reference"], "exact");
  EXPECT_EQ(j["skipped"]["solvers"], nlohmann::json::array({"modal"}));
  EXPECT_NE(j["skipped"]["reason"].get<std::string>().find("backlash"), std::string::npos);
  for (const char* name : {"cvode", "arkode"}) {
    const std::string s = name;
    EXPECT_EQ(j["runs"][s]["events"], j["runs"]["exact"]["events"]) << s;
    EXPECT_EQ(j["events_" + s + "_vs_exact"]["count_difference"], 0) << s;
    EXPECT_LT(j["events_" + s + "_vs_exact"]["largest_time_difference_s"].get<double>(), 1e-6) << s;
    EXPECT_LT(j["errors_" + s + "_vs_exact"]["mesh_force"]["before_first_event"]["relative"].get<double>(), 1e-6) << s;
  }
  EXPECT_GT(j["runs"]["exact"]["events"].get<long>(), 10);
  const CliRun t = run_cli("compare '" + kBacklash + "' --t-end 10ms");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("modal skipped"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("reference: exact; compared: cvode arkode"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("paired in time order"), std::string::npos) << t.out;
}

TEST(CliBacklash, ModesOfEachContactStateAndFrfLinearisation) {
  CliRun r = run_cli("modes '" + kBacklash + "' --contact apart --json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["contact_state"], "apart");
  for (const auto& mode : j["modes"]) EXPECT_TRUE(mode["rigid_body"].get<bool>());  // two free gears
  r = run_cli("modes '" + kBacklash + "' --contact drive --json");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  // ω_n² = k/m_e = 1e8 · 1.8: the drive-contact mode of the pair.
  EXPECT_NEAR(j["modes"][1]["omega_rad_s"].get<double>(), std::sqrt(1.8e8), 1e-6);
  r = run_cli("modes '" + kBacklash + "' --contact sideways");
  EXPECT_EQ(r.status, 2);
  r = run_cli("modes --contact apart");  // the bundled linear model has no backlash
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no backlash mesh"), std::string::npos) << r.err;
  r = run_cli("frf '" + kBacklash + "' --points 20 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(r.out)["linearised_about"].get<std::string>().find("drive-flank"), std::string::npos);
}

TEST(CliBacklash, SweepDefaultsToExactAndComparesCvodeAgainstIt) {
  const CliRun r = run_cli("sweep '" + kBacklash + "' --set simulation.t_end=5ms --param 'mesh.main.backlash=50um,100um'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string header = r.out.substr(0, r.out.find('\n'));
  for (const char* col : {"separations_main", "impacts_main", "time_fraction_apart_main", "max_impact_speed_main_m_s"})
    EXPECT_NE(header.find(col), std::string::npos) << col << " in " << header;
  EXPECT_EQ(header.find("modal_error"), std::string::npos) << header;
  EXPECT_EQ(header.find("cvode_steps"), std::string::npos) << header;  // exact alone: no integrator columns
  // CVODE on request, with its error against the exact reference.
  const CliRun c = run_cli("sweep '" + kBacklash + "' --solver exact,cvode --set simulation.t_end=5ms --param 'mesh.main.backlash=50um,100um'");
  ASSERT_EQ(c.status, 0) << c.err;
  const std::string hc = c.out.substr(0, c.out.find('\n'));
  EXPECT_NE(hc.find("cvode_error_mesh_force"), std::string::npos) << hc;
  EXPECT_NE(hc.find("cvode_steps"), std::string::npos) << hc;
}

// --- time-varying mesh stiffness and transmission error (issue 14) ---------------------------
const std::string kMeshStiffness = kData + "/paper2022_mesh_stiffness.toml";

// The text of one CSV column (by header name).
std::vector<std::string> csv_words(const std::string& path, const std::string& name) {
  std::istringstream in(slurp(path));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int col = -1;
  for (int i = 0; std::getline(header, cell, ','); ++i)
    if (cell == name) col = i;
  std::vector<std::string> v;
  while (col >= 0 && std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i)
      if (i == col) v.push_back(cell);
  }
  return v;
}

// The values of one CSV column (by header name).
std::vector<double> csv_column(const std::string& path, const std::string& name) {
  std::vector<double> v;
  for (const std::string& w : csv_words(path, name)) v.push_back(std::stod(w));
  return v;
}

TEST(CliMeshStiffness, SimulateWritesTheStiffnessColumnAndCountsTheSwitches) {
  const std::string csv = temp_dir() + "/ms.csv", ev = temp_dir() + "/ms_events.csv";
  const CliRun r = run_cli("simulate '" + kMeshStiffness + "' --t-end 20ms --json --out '" + csv + "' --events '" + ev + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  // The event log names the whole states: a switch keeps the contact value.
  std::istringstream log(slurp(ev));
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "t_s,element,from,to,x_m,xdot_m_s,graze,from_state,to_state");
  std::getline(log, line);
  EXPECT_NE(line.find(",1,1,"), std::string::npos) << line;
  EXPECT_NE(line.find(",drive/double,drive/single"), std::string::npos) << line;
  const auto j = nlohmann::json::parse(r.out);
  const auto& c = j["summary"]["meshes"][0]["contact"];
  EXPECT_GT(c["stiffness_switches"].get<long>(), 0);
  EXPECT_EQ(c["separations"].get<long>(), 0);  // still in contact: every event is a switch
  EXPECT_EQ(c["stiffness_switches"].get<long>(), j["statistics"]["events"].get<long>());
  // Two levels, k_m (1 + ε(2 − c_r)) and k_m (1 − ε(c_r − 1)): their ratio from ε = 0.516 and the
  // contact ratio geardyn prints (c_r itself: MeshStiffness.GeometricContactRatioOfThePaperPair).
  std::vector<double> k = csv_column(csv, "mesh_stiffness_main_N_m");
  ASSERT_FALSE(k.empty());
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  ASSERT_EQ(k.size(), 2u);
  const CliRun m = run_cli("modes '" + kMeshStiffness + "' --contact single");
  ASSERT_EQ(m.status, 0) << m.err;
  const std::size_t at = m.out.find("contact ratio ");
  ASSERT_NE(at, std::string::npos) << m.out;
  const double cr = std::stod(m.out.substr(at + 14)), eps = 0.516;
  EXPECT_NEAR(k[1] / k[0], (1 + eps * (2 - cr)) / (1 - eps * (cr - 1)), 1e-5);
  // Overridable by dotted path: no amplitude, one level.
  const CliRun flat = run_cli("simulate '" + kMeshStiffness + "' --t-end 5ms --set mesh.main.stiffness_variation.amplitude=0 --out '" +
                              csv + "'");
  ASSERT_EQ(flat.status, 0) << flat.err;
  k = csv_column(csv, "mesh_stiffness_main_N_m");
  ASSERT_FALSE(k.empty());
  EXPECT_EQ(*std::min_element(k.begin(), k.end()), *std::max_element(k.begin(), k.end()));
}

TEST(CliMeshStiffness, ModalAndExactOnFourierRefuseWithOneLineAndNoFile) {
  // modal locates no events; exact propagates piecewise-affine laws only, not a Fourier stiffness.
  const std::string fourier = write_model(
      "fourier.toml",
      "[[rotor]]\nname = \"a\"\ninertia = 1\n[[rotor]]\nname = \"b\"\ninertia = 1\n[[mesh]]\nname = \"g\"\npinion = \"a\"\n"
      "wheel = \"b\"\nbase_radius_pinion = 0.01\nbase_radius_wheel = 0.02\nstiffness = 1e8\nmesh_phase = \"frequency\"\n"
      "mesh_frequency = 1000\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.2, 0]]\n");
  for (const char* solver : {"modal", "exact"}) {
    const bool exact = std::string(solver) == "exact";
    const std::string csv = temp_dir() + "/refused_" + solver + ".csv";
    const CliRun r = run_cli("simulate '" + (exact ? fourier : kMeshStiffness) + "' --solver " + solver + " --t-end 1ms --out '" + csv + "'");
    EXPECT_EQ(r.status, 2) << solver << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(exact ? "is not piecewise affine" : "locates no events"), std::string::npos) << r.err;
    EXPECT_FALSE(std::ifstream(csv).good()) << csv;
  }
  // So a sweep of the Fourier model defaults to CVODE.
  const CliRun s = run_cli("sweep '" + fourier + "' --set simulation.t_end=1ms --param 'mesh.g.stiffness=1e8,2e8'");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.substr(0, s.out.find('\n')).find("cvode_steps"), std::string::npos) << s.out;
}

TEST(CliMeshStiffness, ModesAtEitherLevelAndSweepOverTheAmplitude) {
  double top[2] = {0, 0};
  int i = 0;
  for (const char* state : {"single", "double"}) {
    const CliRun r = run_cli("modes '" + kMeshStiffness + "' --contact " + state + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["contact_state"], state);
    top[i++] = j["modes"].back()["frequency_hz"].get<double>();
  }
  EXPECT_LT(top[0], top[1]);  // the mesh mode is lower on the single-pair level
  const CliRun s = run_cli("sweep '" + kMeshStiffness + "' --set simulation.t_end=5ms --param 'mesh.main.stiffness_variation.amplitude=0,0.5'");
  ASSERT_EQ(s.status, 0) << s.err;
  const std::string header = s.out.substr(0, s.out.find('\n'));
  EXPECT_NE(header.find("stiffness_switches_main"), std::string::npos) << header;
  EXPECT_EQ(header.find("cvode_steps"), std::string::npos) << header;  // rectangular: exact by default
}

TEST(CliMeshStiffness, TransmissionErrorColumnFollowsItsHarmonic) {
  // The bundled model plus a first-harmonic error (a sub-table of the last [[mesh]]).
  const std::string model = write_model("te.toml", slurp(kMeshStiffness) + "\n[mesh.transmission_error]\nharmonics = [[1, \"2 um\", 0.5]]\n");
  const std::string csv = temp_dir() + "/te.csv";
  const CliRun r = run_cli("simulate '" + model + "' --t-end 5ms --out '" + csv + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<double> e = csv_column(csv, "transmission_error_main_m"), th = csv_column(csv, "theta_pinion_rad");
  ASSERT_EQ(e.size(), th.size());
  ASSERT_GT(e.size(), 10u);
  for (std::size_t i = 0; i < e.size(); ++i) EXPECT_NEAR(e[i], 2e-6 * std::cos(18.0 * th[i] + 0.5), 1e-12) << i;
}

// --- periodic orbits (issue 16) ----------------------------------------------------------
const std::string kPair = kData + "/gear_pair_backlash.toml";

TEST(CliPeriodic, JsonFieldsAndTheOrbitCsv) {
  const std::string csv = temp_dir() + "/orbit.csv";
  const CliRun r = run_cli("periodic '" + kPair + "' --json --samples 50 --out '" + csv + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["period_s"].get<double>(), 1.0 / 1921.78, 1e-15);
  for (const char* key : {"multipliers", "stable", "regime", "newton_iterations", "residual", "monodromy", "outputs"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["multipliers"].size(), 2u);  // one elastic mode: q and its rate
  EXPECT_EQ(j["regime"]["main"], "single_sided");
  EXPECT_EQ(j["monodromy"], "exact_propagator");
  // The period-1 orbit of the bundled pair is flip-unstable (it rattles every second cycle).
  EXPECT_FALSE(j["stable"].get<bool>());
  EXPECT_LT(j["multipliers"][0][0].get<double>(), -1.0);
  EXPECT_EQ(csv_column(csv, "mesh_force_main_N").size(), 51u);
}

// --from-state: the latest row of a simulate CSV at a whole multiple of the period (50 ms = 75
// periods at 1500 Hz), from which Newton lands on the same stable double-sided orbit.
TEST(CliPeriodic, StartsFromASimulateCsv) {
  const std::string set = " --set 'torque.0.amplitude=90 N*m' --set 'torque.0.frequency=1500 Hz'";
  const std::string csv = temp_dir() + "/pair_run.csv";
  ASSERT_EQ(run_cli("simulate '" + kPair + "' --solver exact --out '" + csv + "'" + set).status, 0);
  const CliRun r = run_cli("periodic '" + kPair + "' --json --from-state '" + csv + "'" + set);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["start_time_s"].get<double>(), 0.05, 1e-12);
  EXPECT_EQ(j["regime"]["main"], "double_sided");
  EXPECT_TRUE(j["stable"].get<bool>());
  // A file without the rotors' columns: one line, exit 2.
  const CliRun bad = run_cli("periodic '" + kPair + "' --from-state '" + kPair + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("no column 't_s'"), std::string::npos) << bad.err;
}

// --monodromy differences: the fallback gives the exact propagator's multipliers to its step
// (1.5e-6 relative on this flip-unstable orbit).
TEST(CliPeriodic, DifferencesGiveTheSolversMultipliers) {
  const CliRun a = run_cli("periodic '" + kPair + "' --json"), b = run_cli("periodic '" + kPair + "' --json --monodromy differences");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["monodromy"], "finite_differences");
  const double mu = ja["max_abs_multiplier"].get<double>();
  EXPECT_NEAR(mu, jb["max_abs_multiplier"].get<double>(), 1e-5 * mu);
  EXPECT_NEAR(ja["multipliers"][0][0].get<double>(), jb["multipliers"][0][0].get<double>(), 1e-5 * mu);
}

// Newton that does not converge exits 1 with the residual, and writes no orbit.
TEST(CliPeriodic, NonConvergenceExitsOneWithTheResidual) {
  const std::string csv = temp_dir() + "/unconverged_orbit.csv";
  // The bundled pair at 60 N*m: its flip-unstable orbit takes 4 iterations from the transient.
  const CliRun r = run_cli("periodic '" + kPair + "' --set 'torque.0.amplitude=60 N*m' --max-iterations 1 --out '" + csv + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("did not converge in 1 iterations: residual"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::ifstream(csv).good());
}

TEST(CliPeriodic, RefusesWhatIsNotPeriodicWithOneLineAndNoFile) {
  const std::string csv = temp_dir() + "/refused_orbit.csv";
  // The mesh-stiffness model with a constant motor torque: only its angle phase is not periodic.
  std::string angle = slurp(kMeshStiffness);
  const std::string schedule = "schedule = [[0.0, \"75 N*m\"], [2.0, 0.0], [4.0, \"75 N*m\"]]";
  angle.replace(angle.find(schedule), schedule.size(), "value = \"75 N*m\"");
  const std::string angle_model = write_model("angle_phase.toml", angle);
  for (const std::string& a : {"periodic --out '" + csv + "'",  // the paper model: a torque schedule
                              "periodic '" + angle_model + "' --out '" + csv + "'",
                              "periodic '" + kPair + "' --period 1ms --out '" + csv + "'",
                              "periodic '" + kPair + "' --subharmonic 0 --out '" + csv + "'",
                              "periodic '" + kPair + "' --period x --out '" + csv + "'",
                              "periodic '" + kPair + "' --monodromy adjoint --out '" + csv + "'"}) {
    const CliRun r = run_cli(a);
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::ifstream(csv).good()) << a;
  }
}

}  // namespace

// --- frequency-response curves (issue 17) ------------------------------------------------
namespace {

// --json: points with their parameter, stability and regime; bifurcations with type, param and
// branch; sweeps with their jumps; the CSV beside it.
TEST(CliFrc, JsonFieldsAndTheCsv) {
  const std::string csv = temp_dir() + "/frc.csv";
  const CliRun r = run_cli("frc '" + kPair + "' --set 'torque.0.amplitude=10 N*m' --param 'torque.0.frequency=1067.6 Hz:3203 Hz:50' "
                           "--method all --threads 2 --json --out '" + csv + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"points", "bifurcations", "sweeps", "parameters", "branches", "monodromy"}) EXPECT_TRUE(j.contains(key)) << key;
  int folds = 0;
  for (const auto& b : j["bifurcations"]) {
    for (const char* key : {"type", "param", "branch"}) EXPECT_TRUE(b.contains(key)) << key;
    folds += b["type"] == "fold";
  }
  EXPECT_EQ(folds, 2);
  EXPECT_EQ(j["sweeps"]["sweep_up"]["jumps"].size(), 1u);
  EXPECT_EQ(j["sweeps"]["sweep_down"]["jumps"].size(), 1u);
  const auto& p0 = j["points"][0];
  for (const char* key : {"kind", "params", "branch", "stable", "max_abs_multiplier", "regime", "outputs"}) EXPECT_TRUE(p0.contains(key)) << key;
  EXPECT_TRUE(p0["params"].contains("torque.0.frequency"));
  EXPECT_EQ(csv_words(csv, "kind").size(), j["points"].size() + j["bifurcations"].size());
  EXPECT_EQ(csv_words(csv, "regime_main").size(), csv_words(csv, "kind").size());
}

// The text report begins "model: NAME (PATH)" like every other command's (issue 30).
TEST(CliFrc, TextReportNamesTheModelLikeEveryCommand) {
  const std::string csv = temp_dir() + "/frc_text.csv";
  const CliRun r = run_cli("frc '" + kPair + "' --param 'torque.0.frequency=1800 Hz:2200 Hz:4' --out '" + csv + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "model: gear_pair_backlash (" + kPair + ")");
  const CliRun s = run_cli("simulate '" + kPair + "' --t-end 1e-3");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out.substr(0, s.out.find('\n')), "model: gear_pair_backlash (" + kPair + ")");
}

TEST(CliFrc, RefusesWithOneLineAndNoFile) {
  const std::string csv = temp_dir() + "/refused_frc.csv";
  for (const std::string& a : {"frc '" + kPair + "' --out '" + csv + "'",  // no --param
                               "frc '" + kPair + "' --param 'torque.0.frequency=1000:2000:1' --out '" + csv + "'",
                               "frc '" + kPair + "' --param 'torque.0.frequency=1000:2000:10log' --out '" + csv + "'",
                               "frc '" + kPair + "' --param 'torque.0.frequency=1000:2000:10' --method bisect --out '" + csv + "'",
                               "frc '" + kPair + "' --param 'torque.0.frequency=1000:2000:10' --monodromy adjoint --out '" + csv + "'",
                               "frc '" + kPair + "' --param 'torque.0.frequency=1000:2000:4' --param 'torque.0.value=1:2:2' "
                               "--param 'torque.1.value=1:2:2' --out '" + csv + "'",
                               "frc --param 'torque.0.frequency=1000:2000:10' --out '" + csv + "'"}) {  // the paper model: a schedule
    const CliRun r = run_cli(a);
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::ifstream(csv).good()) << a;
  }
}

TEST(CliDamping, ReportTableJsonAndFigures) {
  const CliRun t = run_cli("damping --set simulation.t_end=0.5");
  ASSERT_EQ(t.status, 0) << t.err;
  for (const char* s : {"elements", "classical", "rayleigh", "modal", "FRF peaks of mesh_force_main [N/(N*m)]", "time scenario 0..0.5 s"})
    EXPECT_NE(t.out.find(s), std::string::npos) << s;
  const std::string prefix = temp_dir() + "/damping_report";
  const CliRun j = run_cli("damping --json --set simulation.t_end=0.5 --out '" + prefix + "'");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  ASSERT_EQ(doc["assumptions"].size(), 4u);
  EXPECT_EQ(doc["assumptions"][0]["name"], "elements");
  EXPECT_EQ(doc["assumptions"][2]["damping_ratios"].size(), 3u);
  EXPECT_EQ(doc["assumptions"][0]["time_scenario"][0]["peak_error"], 0.0);
  for (const char* f : {"_frf.csv", "_peaks.csv", "_frf.svg", "_frf.png", "_peaks.svg", "_peaks.png"})
    EXPECT_TRUE(std::ifstream(prefix + f).good()) << f;
}

TEST(CliDamping, BadDampingInputIsOneLineExitTwo) {
  const std::string prefix = temp_dir() + "/refused_damping";
  for (const std::string& a : {"damping '" + kData + "/paper2022_backlash.toml' --out '" + prefix + "'",
                               "damping --set damping.model=viscous --out '" + prefix + "'",
                               "damping --set damping.model=modal --set 'damping.ratios=[0.1, 0.2]' --out '" + prefix + "'",
                               "simulate --set damping.model=hysteretic --set damping.eta=0.02 --out '" + prefix + "_frf.csv'",
                               "simulate --set damping.model=rayleigh --set 'damping.fit_modes=[1, 2]' --out '" + prefix + "_frf.csv'"}) {
    const CliRun r = run_cli(a);
    EXPECT_EQ(r.status, 2) << a << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::ifstream(prefix + "_frf.csv").good()) << a;
  }
}

}  // namespace

namespace {

// geardyn plot: never writes over a file it was given, names every file it writes, has a default
// --out (issue #30). Needs gnuplot (Debian gnuplot-nox).
bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// A fresh directory for one test's files.
std::string plot_dir(const std::string& name) {
  const std::string d = temp_dir() + "/" + name;
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

// The CLI run in `dir` (relative paths and the default --out land there), with `env` (VAR=VALUE …)
// before it.
CliRun run_cli_in(const std::string& dir, const std::string& args, const std::string& env = "") {
  const std::string out = temp_dir() + "/stdout", err = temp_dir() + "/stderr";
  const std::string cmd = "cd '" + dir + "' && " + env + " '" + kCli + "' " + args + " >" + out + " 2>" + err + " </dev/null";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

// A 2 x 2 sweep of the bundled model, short runs: sweep.csv in `dir`.
void small_sweep(const std::string& dir) {
  const CliRun s = run_cli_in(dir, std::string("sweep --param 'shaft.*.damping_ratio=0.005:0.007:2' --param mesh.main.damping_ratio=0.03,0.17") +
                                       kShort + " --out sweep.csv");
  ASSERT_EQ(s.status, 0) << s.err;
}

TEST(CliPlot, SweepWithTheCsvsOwnStemKeepsTheCsvAndNamesEveryFile) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string dir = plot_dir("plot_stem");
  small_sweep(dir);
  const std::string before = slurp(dir + "/sweep.csv");
  const CliRun r = run_cli_in(dir, "plot sweep sweep.csv --metric peak_mesh_force_main_N --out sweep");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(dir + "/sweep.csv"), before) << "the sweep results were overwritten";
  EXPECT_EQ(r.err, "geardyn plot: wrote sweep.data.csv\ngeardyn plot: wrote sweep.svg\ngeardyn plot: wrote sweep.png\n");
  EXPECT_FALSE(slurp(dir + "/sweep.data.csv").empty());
}

TEST(CliPlot, RefusesToWriteOverAnInputExitTwo) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string dir = plot_dir("plot_refuse");
  small_sweep(dir);
  std::system(("cp '" + dir + "/sweep.csv' '" + dir + "/p.data.csv'").c_str());
  const std::string before = slurp(dir + "/p.data.csv");
  // The same file by another spelling: ./p.data.csv is the input p.data.csv.
  CliRun r = run_cli_in(dir, "plot sweep p.data.csv --metric peak_mesh_force_main_N --out ./p");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err, "geardyn plot: error: ./p.data.csv: is the input p.data.csv; choose another output name (geardyn never writes over a file it was given)\n");
  EXPECT_EQ(slurp(dir + "/p.data.csv"), before);
  EXPECT_FALSE(std::ifstream(dir + "/p.svg").good()) << "nothing is written when refused";
  // A response given as --csv, the data file spelt by an absolute path (runup writes PREFIX.data.csv).
  ASSERT_EQ(run_cli_in(dir, "simulate --t-end 0.05 --out r.data.csv").status, 0);
  r = run_cli_in(dir, "plot runup '" + kData + "/paper2022_mesh_stiffness.toml' --csv r.data.csv --out '" + dir + "/r'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn plot: error: " + dir + "/r.data.csv: is the input r.data.csv; choose another output name (geardyn never writes over a file it was given)\n");
}

TEST(CliPlot, ResponseWithoutCsvKeepsAResponseOfTheSameName) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string dir = plot_dir("plot_response_stem");
  ASSERT_EQ(run_cli_in(dir, "simulate --t-end 0.05 --out response.csv").status, 0);
  const std::string before = slurp(dir + "/response.csv");
  const CliRun r = run_cli_in(dir, "plot response --set simulation.t_end=0.1 --out response");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(dir + "/response.csv"), before) << "the user's response was replaced by the plot's run";
  EXPECT_EQ(r.err, "geardyn plot: wrote response.data.csv\ngeardyn plot: wrote response.svg\ngeardyn plot: wrote response.png\n"
                   "geardyn plot: wrote response_zoom.svg\ngeardyn plot: wrote response_zoom.png\n");
}

TEST(CliPlot, ResponseOfAShortRunPlots) {
  // The model's load breakpoints (2 s, 4 s) lie past a 0.5 s run: the zoom windows come from the data.
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string dir = plot_dir("plot_short");
  ASSERT_EQ(run_cli_in(dir, "simulate --t-end 0.5 --out r.csv").status, 0);
  const CliRun r = run_cli_in(dir, "plot response --csv r.csv --out r");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  EXPECT_GT(slurp(dir + "/r_zoom.png").size(), 1000u);
}

// The CLI run in a fresh `dir` with a stand-in gnuplot first on PATH that fails as gnuplot does,
// naming its script and line.
CliRun run_cli_with_failing_gnuplot(const std::string& name, const std::string& args) {
  const std::string dir = plot_dir(name);
  std::system(("mkdir -p '" + dir + "/bin'").c_str());
  std::ofstream(dir + "/bin/gnuplot") << "#!/bin/sh\necho \"\\\"$1\\\" line 3: all points y value undefined!\" >&2\nexit 1\n";
  std::system(("chmod +x '" + dir + "/bin/gnuplot'").c_str());
  return run_cli_in(dir, args, "PATH='" + dir + "/bin':\"$PATH\"");
}

TEST(CliPlot, GnuplotFailureIsOneLineNamingGnuplotAndTheFigure) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const CliRun r = run_cli_with_failing_gnuplot("plot_gnuplot_fails", "plot modes --out m");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "geardyn plot: gnuplot failed on the figure m.svg/.png: all points y value undefined!\n");
}

TEST(CliPlot, DefaultOutIsNamedAfterTheInputAndKind) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string dir = plot_dir("plot_default_out");
  small_sweep(dir);
  CliRun r = run_cli_in(dir, "plot sweep sweep.csv --metric peak_mesh_force_main_N");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "geardyn plot: wrote sweep-plot.data.csv\ngeardyn plot: wrote sweep-plot.svg\ngeardyn plot: wrote sweep-plot.png\n");
  EXPECT_TRUE(std::ifstream(dir + "/sweep-plot.png").good());
  r = run_cli_in(dir, "plot modes");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "geardyn plot: wrote paper2022-modes.data.csv\ngeardyn plot: wrote paper2022-modes.svg\ngeardyn plot: wrote paper2022-modes.png\n");
}

// No command writes over a file it was given (the model, --csv, --from-state, --points, --measured,
// merge's shards), by any spelling: exit 2, one line, the file untouched.
TEST(CliOutputs, NoCommandWritesOverAFileItWasGiven) {
  const std::string dir = plot_dir("outputs_not_inputs");
  std::system(("cp '" + kData + "/paper2022.toml' '" + dir + "/m.toml'").c_str());
  ASSERT_EQ(run_cli_in(dir, "simulate m.toml --t-end 0.05 --out r.csv").status, 0);
  std::ofstream(dir + "/points.csv") << "mesh.main.damping_ratio\n0.05\n";
  std::system(("cp '" + kData + "/paper2022.toml' '" + dir + "/d_frf.csv'").c_str());  // a model a damping --out d would replace
  const std::string model = slurp(dir + "/m.toml"), response = slurp(dir + "/r.csv"), points = slurp(dir + "/points.csv");
  const std::string tail = ": is the input ";
  for (const std::string& args : std::vector<std::string>{
           "simulate m.toml --t-end 0.05 --out m.toml", "simulate m.toml --t-end 0.05 --out r.csv --events ./m.toml",
        "frf m.toml --points 5 --out m.toml", "periodic m.toml --from-state r.csv --out r.csv",
        "sweep m.toml --points points.csv --out ./points.csv", "sweep m.toml --param mesh.main.damping_ratio=0.1:0.2:2 --journal m.toml",
        "fit m.toml --measured r.csv --param mesh.main.damping_ratio=0.2 --out r.csv", "damping d_frf.csv --points 10 --no-time --out d",
        "merge r.csv r.csv"}) {
    const CliRun r = run_cli_in(dir, args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(tail), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("(geardyn never writes over a file it was given)"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(slurp(dir + "/m.toml"), model);
  EXPECT_EQ(slurp(dir + "/r.csv"), response);
  EXPECT_EQ(slurp(dir + "/points.csv"), points);
}

// A misspelt rotor given on the command line is suggested, as misspelt keys and elements are.
TEST(Cli, MisspeltRotorSuggestsTheRotor) {
  const CliRun r = run_cli("frf --rotor motr --points 5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "geardyn frf: error: no rotor named 'motr' (did you mean 'motor'?)\n");
}

// gnuplot failing on the damping report's figures is the same one line as plot's (exit 1), not an
// "internal error".
TEST(CliPlot, DampingFiguresGnuplotFailureIsOneLine) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const CliRun r = run_cli_with_failing_gnuplot("damping_gnuplot_fails", "damping --points 10 --no-time --out d");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "geardyn damping: gnuplot failed on the figure d_frf.svg/.png: all points y value undefined!\n");
}

}  // namespace
