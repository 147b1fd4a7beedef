// Sweep journals (sweep.hpp, "Journals"): a sweep killed at any moment and run again with its
// journal writes the CSV an uninterrupted run writes, byte for byte.
//
// The oracle is the uninterrupted sweep without a journal. Two ways to be killed are covered:
//  - every state a kill can leave: the journal is append-only with one write per line, so a
//    killed run leaves a byte prefix of the complete journal. Resuming from prefixes cut at every
//    line boundary and at random bytes inside lines (torn lines) must give the oracle's CSV;
//  - real processes: `geardyn sweep --journal` SIGKILLed after random delays (seeded), possibly
//    several times, then run to the end.
#include "geardyn/sweep.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

const std::string kModel = std::string(GEARDYN_DATA_DIR) + "/paper2022.toml";
const std::string kCli = GEARDYN_CLI;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string temp_path(const std::string& name) { return testing::TempDir() + "/journal_test_" + name; }

SweepOptions short_run() {
  SweepOptions o;
  o.base_overrides = {parse_override("simulation.t_end=0.2"), parse_override("simulation.dt=1e-3")};
  o.solvers = {SolverKind::Exact, SolverKind::Modal};
  o.threads = 2;
  return o;
}

SweepGrid grid() {
  return SweepGrid::cartesian({parse_sweep_parameter("shaft.*.damping_ratio=0.005:0.007:2"),
                               parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:4")});
}

std::string csv_of(const SweepGrid& g, const SweepResult& r, const SweepOptions& o) {
  std::ostringstream s;
  write_sweep_csv(s, g, r, o);
  return s.str();
}

// The journal's record lines (after the identity and header lines).
std::size_t record_lines(const std::string& journal) {
  return static_cast<std::size_t>(std::count(journal.begin(), journal.end(), '\n')) - 2;
}

struct Fixture : testing::Test {
  const std::string text = slurp(kModel);
  const SweepGrid g = grid();
  const SweepOptions plain = short_run();
  const std::string oracle = csv_of(g, run_sweep(text, kModel, g, plain), plain);

  SweepResult run_with(const std::string& journal, SweepOptions o) {
    o.journal = journal;
    return run_sweep(text, kModel, g, o);
  }
  // A complete journal of this sweep (or shard).
  std::string full_journal(const std::string& name, SweepOptions o = short_run()) {
    const std::string j = temp_path(name);
    std::remove(j.c_str());
    const SweepResult r = run_with(j, o);
    EXPECT_EQ(r.resumed_points, 0u);
    return slurp(j);
  }
};

using SweepJournal = Fixture;

TEST_F(SweepJournal, AJournalledRunWritesTheSameCsvAndOneLinePerPoint) {
  const std::string j = temp_path("plain");
  std::remove(j.c_str());
  const SweepResult r = run_with(j, plain);
  EXPECT_EQ(csv_of(g, r, plain), oracle);
  const std::string journal = slurp(j);
  EXPECT_EQ(journal.rfind("# geardyn-sweep-journal id=" + r.id + " ", 0), 0u) << journal.substr(0, 100);
  EXPECT_EQ(record_lines(journal), g.size());
  // Run again: everything is read back, nothing is run, the CSV is the same.
  const SweepResult again = run_with(j, plain);
  EXPECT_EQ(again.resumed_points, g.size());
  EXPECT_EQ(again.journal_dropped, 0u);
  EXPECT_EQ(csv_of(g, again, plain), oracle);
  EXPECT_EQ(slurp(j), journal);  // untouched
}

// Every state a kill can leave behind: each prefix of the complete journal.
TEST_F(SweepJournal, EveryPrefixAKillCanLeaveResumesToTheSameCsv) {
  const std::string full = full_journal("full");
  std::vector<std::size_t> cuts;
  for (std::size_t at = 0; at < full.size(); at = full.find('\n', at) + 1) cuts.push_back(at);  // line boundaries
  cuts.push_back(full.size());
  for (unsigned seed : {1u, 2u, 3u}) {  // torn lines: random bytes inside the journal
    std::mt19937 rng(seed);
    for (int k = 0; k < 4; ++k) cuts.push_back(std::uniform_int_distribution<std::size_t>(0, full.size() - 1)(rng));
  }
  const std::string preamble_end = full.substr(0, full.find('\n', full.find('\n') + 1) + 1);
  const std::string j = temp_path("prefix");
  for (std::size_t cut : cuts) {
    const std::string prefix = full.substr(0, cut);
    spit(j, prefix);
    const SweepResult r = run_with(j, plain);
    EXPECT_EQ(csv_of(g, r, plain), oracle) << "cut at byte " << cut;
    const bool torn = cut > 0 && prefix.back() != '\n';
    const std::size_t complete = cut <= preamble_end.size() ? 0 : record_lines(prefix.substr(0, prefix.rfind('\n') + 1));
    EXPECT_EQ(r.resumed_points, complete) << "cut at byte " << cut;
    EXPECT_EQ(r.journal_dropped, torn && cut > preamble_end.size() ? 1u : 0u) << "cut at byte " << cut;
    // The journal is whole again: one intact line per point, so a further run reads back all.
    EXPECT_EQ(record_lines(slurp(j)), g.size()) << "cut at byte " << cut;
  }
}

TEST_F(SweepJournal, ADamagedLineIsDroppedAndItsPointRunAgain) {
  std::string journal = full_journal("damaged");
  const std::size_t third = journal.find('\n', journal.find('\n', journal.find('\n') + 1) + 1) + 1;  // 2nd record
  journal[third + 5] = journal[third + 5] == '9' ? '8' : '9';  // a flipped digit: the checksum no longer matches
  const std::string j = temp_path("damaged");
  spit(j, journal);
  const SweepResult r = run_with(j, plain);
  EXPECT_EQ(r.journal_dropped, 1u);
  EXPECT_EQ(r.resumed_points, g.size() - 1);
  EXPECT_EQ(csv_of(g, r, plain), oracle);
  EXPECT_EQ(run_with(j, plain).journal_dropped, 0u);  // repaired
}

TEST_F(SweepJournal, AJournalOfAnotherSweepOrNoJournalIsRefusedAndLeftAlone) {
  const std::string full = full_journal("foreign");
  const std::string j = temp_path("foreign");
  spit(j, full);
  SweepOptions other = plain;
  other.base_overrides.push_back(parse_override("mesh.main.stiffness=1e9"));  // another model
  SweepOptions shard = plain;
  shard.shard_index = 1;
  shard.shard_count = 2;  // another shard of the same sweep
  SweepOptions solvers = plain;
  solvers.solvers = {SolverKind::Exact};
  for (const SweepOptions& o : {other, shard, solvers}) {
    try {
      run_with(j, o);
      ADD_FAILURE() << "a foreign journal was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("the journal of another sweep"), std::string::npos) << e.what();
    }
    EXPECT_EQ(slurp(j), full);
  }
  // A file that is not a journal (here the sweep's own CSV) is not overwritten.
  spit(j, oracle);
  EXPECT_THROW(run_with(j, plain), InputError);
  EXPECT_EQ(slurp(j), oracle);
}

TEST_F(SweepJournal, AJournalInUseByAnotherSweepIsRefused) {
  const std::string j = temp_path("locked");
  spit(j, full_journal("locked"));
  const int fd = ::open(j.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  EXPECT_THROW(run_with(j, plain), InputError);
  ::close(fd);
  EXPECT_EQ(run_with(j, plain).resumed_points, g.size());
}

TEST_F(SweepJournal, JournalsOfFinishedShardsMergeLikeShardFiles) {
  std::vector<std::string> files;
  for (std::size_t i = 0; i < 3; ++i) {
    SweepOptions s = plain;
    s.shard_index = i;
    s.shard_count = 3;
    const std::string f = temp_path("shard" + std::to_string(i));
    if (i == 1) {  // one shard as its CSV, the others as journals
      spit(f, csv_of(g, run_sweep(text, kModel, g, s), s));
    } else {
      std::remove(f.c_str());
      run_with(f, s);
    }
    files.push_back(f);
  }
  std::ostringstream merged;
  merge_shards(files, merged);
  EXPECT_EQ(merged.str(), oracle);

  // An unfinished journal (its last point missing) and a torn one are refused.
  const std::string kept = slurp(files[0]);
  std::ostringstream sink;
  spit(files[0], kept.substr(0, kept.rfind('\n', kept.size() - 2) + 1));
  EXPECT_THROW(merge_shards(files, sink), InputError);
  spit(files[0], kept.substr(0, kept.size() - 3));
  try {
    merge_shards(files, sink);
    ADD_FAILURE() << "a torn journal was merged";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("torn or damaged journal line"), std::string::npos) << e.what();
  }
}

// --- real processes ------------------------------------------------------------------------

const std::vector<std::string> kCliSweep = {
    "sweep", kModel, "--param", "shaft.*.damping_ratio=0.005:0.007:3", "--param", "mesh.main.damping_ratio=0.03:0.17:8",
    "--solver", "exact,modal", "--threads", "2", "--set", "simulation.t_end=1s"};

pid_t spawn(std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), kCli);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int finish(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Waits until `journal` holds `points` finished points (complete lines after its two header
// lines): true, or false once the process `pid` has ended (it is reaped then).
bool wait_for_points(const std::string& journal, std::size_t points, pid_t pid) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < give_up) {
    const std::string j = slurp(journal);
    if (static_cast<std::size_t>(std::count(j.begin(), j.end(), '\n')) >= points + 2) return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return true;
}

std::vector<std::string> with(std::vector<std::string> args, const std::string& journal, const std::string& out) {
  args.insert(args.end(), {"--journal", journal, "--out", out});
  return args;
}

TEST(SweepJournalKill, SigkillAtRandomMomentsThenRunAgainGivesTheSameCsv) {
  const std::string ref = temp_path("kill_ref.csv"), log = temp_path("kill.log");
  std::vector<std::string> plain = kCliSweep;
  plain.insert(plain.end(), {"--out", ref});
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(finish(spawn(plain, log)), 0) << slurp(log);
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::string oracle = slurp(ref);
  ASSERT_FALSE(oracle.empty());

  // Seeds 1-4: a kill after a random delay over the whole run (start-up, points, the CSV, exit).
  // Seeds 5-8: a kill a random 0-2 ms after the journal reached a random number of points, so
  // that it lands among the points' appends; seeds 7 and 8 are killed three times over.
  int interrupted = 0, midway = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const std::string journal = temp_path("kill_" + std::to_string(seed) + ".journal");
    const std::string out = temp_path("kill_" + std::to_string(seed) + ".csv");
    std::remove(journal.c_str());
    std::remove(out.c_str());
    std::mt19937 rng(seed);
    for (int kill = 0; kill < (seed >= 7 ? 3 : 1); ++kill) {
      const pid_t pid = spawn(with(kCliSweep, journal, out), log);
      if (seed <= 4) {
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(std::uniform_real_distribution<double>(0.0, run_ms)(rng)));
      } else {
        const std::size_t target = std::uniform_int_distribution<std::size_t>(1, 20)(rng);
        if (!wait_for_points(journal, target, pid)) continue;  // it finished first
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(std::uniform_real_distribution<double>(0.0, 2.0)(rng)));
      }
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      if (WIFSIGNALED(status)) {
        ++interrupted;
        // The CSV is renamed into place once every point is done: a killed run leaves none, or
        // (killed while exiting) the whole one, never part of it.
        if (::access(out.c_str(), F_OK) == 0) {
          EXPECT_EQ(slurp(out), oracle) << "seed " << seed;
        }
      }
    }
    ASSERT_EQ(finish(spawn(with(kCliSweep, journal, out), log)), 0) << "seed " << seed << ": " << slurp(log);
    EXPECT_EQ(slurp(out), oracle) << "seed " << seed;
    // "resumed K of 24 points": a kill that came mid-way (0 < K < 24) tested a real resume.
    const std::string said = slurp(log);
    const auto at = said.find("resumed ");
    if (at != std::string::npos) {
      const long k = std::stol(said.substr(at + 8));
      if (k > 0 && k < 24 && seed > 4) ++midway;
    }
  }
  EXPECT_GE(interrupted, 6) << "the kills came too late to interrupt the sweep (run " << run_ms << " ms)";
  EXPECT_GE(midway, 3) << "too few kills came between the first and the last point";
}

TEST(SweepJournalKill, AForeignJournalIsRefusedWithExitStatus2AndNoOutput) {
  const std::string journal = temp_path("cli_foreign.journal"), out = temp_path("cli_foreign.csv");
  const std::string out2 = temp_path("cli_foreign2.csv"), log = temp_path("cli_foreign.log");
  std::remove(journal.c_str());
  std::remove(out2.c_str());
  ASSERT_EQ(finish(spawn(with(kCliSweep, journal, out), log)), 0) << slurp(log);
  std::vector<std::string> other = kCliSweep;
  other.insert(other.end(), {"--set", "mesh.main.stiffness=1e9"});
  EXPECT_EQ(finish(spawn(with(other, journal, out2), log)), 2);
  const std::string err = slurp(log);
  EXPECT_NE(err.find(journal + ":1: the journal of another sweep"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(::access(out2.c_str(), F_OK), 0);
}

}  // namespace
}  // namespace geardyn
