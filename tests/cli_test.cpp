// The command-line program itself: help, version, modes on bundled data, exit statuses, messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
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

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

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

namespace {

TEST(Cli, ReadmeDocumentsEveryCommandAndExitStatus) {
  // The README's command table and exit-status table must not drift from --help.
  const std::string readme = slurp(kData + "/../README.md");
  ASSERT_FALSE(readme.empty());
  const CliRun r = run_cli("--help");
  std::istringstream lines(r.out.substr(r.out.find("commands:")));
  std::string line;
  std::getline(lines, line);
  int commands = 0;
  while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {
    const std::string cmd = line.substr(2, line.find(' ', 2) - 2);
    EXPECT_NE(readme.find("`geardyn " + cmd), std::string::npos) << "README lacks command " << cmd;
    ++commands;
  }
  EXPECT_GT(commands, 0);
  for (const char* status : {"| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 4 |"}) EXPECT_NE(readme.find(status), std::string::npos);
}

}  // namespace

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
