// File helpers: the CSV line splitter, atomic writes, the temporary-file registry a signal handler
// cleans up, and helper programs killed by that cleanup.
#include "geardyn/io.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

namespace fs = std::filesystem;
using Fields = std::vector<std::string>;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fresh_dir(const std::string& name) {
  static const std::string root = [] {
    char tmpl[] = "/tmp/geardyn_io_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  const std::string dir = root + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SplitCsvLine, PlainFieldsEmptyFieldsAndEmptyLine) {
  EXPECT_EQ(split_csv_line("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(split_csv_line("a,,c"), (Fields{"a", "", "c"}));
  EXPECT_EQ(split_csv_line("a,"), (Fields{"a", ""}));
  EXPECT_EQ(split_csv_line(",a"), (Fields{"", "a"}));
  EXPECT_EQ(split_csv_line(""), (Fields{""}));
  EXPECT_EQ(split_csv_line(" a , b "), (Fields{" a ", " b "}));  // no trimming
}

TEST(SplitCsvLine, QuotedFieldsHoldCommasAndDoubledQuotes) {
  EXPECT_EQ(split_csv_line("\"shaft.I.diameter (mm)\",x"), (Fields{"shaft.I.diameter (mm)", "x"}));
  EXPECT_EQ(split_csv_line("\"a,b\",c"), (Fields{"a,b", "c"}));
  EXPECT_EQ(split_csv_line("\"say \"\"hi\"\"\",2"), (Fields{"say \"hi\"", "2"}));
  EXPECT_EQ(split_csv_line("\"\",x"), (Fields{"", "x"}));
  EXPECT_EQ(split_csv_line("ab\"c,d\"e"), (Fields{"abc,de"}));  // quotes may open mid-field
  EXPECT_EQ(split_csv_line("\"unclosed,x"), (Fields{"unclosed,x"}));
}

TEST(SplitCsvLine, DropsTheCarriageReturnOfACrlfLineOnly) {
  EXPECT_EQ(split_csv_line("a,b\r"), (Fields{"a", "b"}));
  EXPECT_EQ(split_csv_line("\r"), (Fields{""}));
  EXPECT_EQ(split_csv_line("a\rb,c"), (Fields{"a\rb", "c"}));
}

TEST(WriteFileAtomically, WritesAndReplacesLeavingNoTemporaryFile) {
  const std::string dir = fresh_dir("write"), path = dir + "/out.csv";
  write_file_atomically(path, [](std::ostream& os) { os << "first\n"; });
  EXPECT_EQ(slurp(path), "first\n");
  write_file_atomically(path, [](std::ostream& os) { os << "second\n"; });
  EXPECT_EQ(slurp(path), "second\n");
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"out.csv"}));
}

TEST(WriteFileAtomically, AnExceptionLeavesTheOldFileAndNoTemporaryFile) {
  const std::string dir = fresh_dir("throw"), path = dir + "/out.csv";
  std::ofstream(path) << "old\n";
  EXPECT_THROW(write_file_atomically(path,
                                     [](std::ostream& os) {
                                       os << "partial";
                                       throw std::runtime_error("writer failed");
                                     }),
               std::runtime_error);
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"out.csv"}));
}

TEST(WriteFileAtomically, AMissingDirectoryIsBadInput) {
  try {
    write_file_atomically("/nonexistent/dir/x.csv", [](std::ostream&) {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/x.csv: cannot write here (directory '/nonexistent/dir' is missing or not writable)");
  }
}

TEST(TemporaryFile, RemovedAtDestructionUnlessKept) {
  const std::string dir = fresh_dir("temp");
  {
    TemporaryFile t(dir + "/a.tmp", dir + "/a");
    std::ofstream(t.path()) << "x";
    EXPECT_TRUE(fs::exists(t.path()));
  }
  EXPECT_FALSE(fs::exists(dir + "/a.tmp"));
  {
    TemporaryFile t(dir + "/b.tmp", dir + "/b");
    std::ofstream(t.path()) << "x";
    t.keep();
  }
  EXPECT_TRUE(fs::exists(dir + "/b.tmp"));
}

TEST(TemporaryFile, PathsTooLongAreRefused) {
  const std::string target = "/tmp/" + std::string(5000, 'a');
  EXPECT_THROW(TemporaryFile(target + ".tmp", target), InputError);
}

TEST(TemporaryFile, ManyAtOnceReuseTheirSlots) {
  const std::string dir = fresh_dir("slots");
  for (int round = 0; round < 3; ++round) {
    std::vector<std::unique_ptr<TemporaryFile>> open;
    for (int i = 0; i < 32; ++i)
      open.push_back(std::make_unique<TemporaryFile>(dir + "/" + std::to_string(i) + ".tmp", "t"));
    EXPECT_THROW(TemporaryFile(dir + "/one-too-many.tmp", "t"), Error);
  }
}

int exit_status(pid_t pid) {
  int raw = 0;
  waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw);
}

extern "C" void cleanup_and_exit(int sig) {
  remove_temporary_files();
  _exit(128 + sig);
}

// A handler that calls remove_temporary_files() removes a registered file (in a child process, so
// this process's registry is not disturbed).
TEST(RemoveTemporaryFiles, ASignalHandlerRemovesRegisteredFiles) {
  const std::string dir = fresh_dir("signal");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    signal(SIGTERM, cleanup_and_exit);
    TemporaryFile t(dir + "/x.tmp", dir + "/x");
    std::ofstream(t.path()) << "partial";
    std::ofstream(dir + "/ready") << "";
    for (;;) pause();
  }
  for (int i = 0; i < 500 && !fs::exists(dir + "/ready"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGTERM);
  EXPECT_EQ(exit_status(pid), 128 + SIGTERM);
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"ready"}));
}

// The plot case: a helper program creates a temporary file late (gnuplot opens its PNG output after
// rendering the SVG). The cleanup must kill it first, or the file would appear after the removal.
TEST(RemoveTemporaryFiles, KillsARunningHelperBeforeItCanWriteAgain) {
  const std::string dir = fresh_dir("helper");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    signal(SIGTERM, cleanup_and_exit);
    TemporaryFile late(dir + "/late.tmp", dir + "/late"), err(dir + "/err.tmp", dir + "/err");
    run_program({"/bin/sh", "-c", "touch '" + dir + "/started'; sleep 1; echo late > '" + late.path() + "'"}, err.path());
    _exit(0);
  }
  for (int i = 0; i < 500 && !fs::exists(dir + "/started"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGTERM);
  EXPECT_EQ(exit_status(pid), 128 + SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the helper would have written by now
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"started"}));
}

TEST(RunProgram, ExitStatusAndStandardError) {
  const std::string dir = fresh_dir("run");
  EXPECT_EQ(run_program({"/bin/sh", "-c", "echo oops >&2; exit 3"}, dir + "/err"), 3);
  EXPECT_EQ(slurp(dir + "/err"), "oops\n");
  EXPECT_EQ(run_program({"/bin/sh", "-c", "exit 0"}, dir + "/err"), 0);
  EXPECT_EQ(run_program({dir + "/no-such-program"}, dir + "/err"), -1);
}

// An output is refused when it is an input by any spelling: ./x and x, a symbolic or a hard link,
// a path through '..'; other files pass.
TEST(Io, RefusesAnOutputThatIsAnInput) {
  namespace fs = std::filesystem;
  const std::string dir = testing::TempDir() + "/io_outputs";
  fs::remove_all(dir);
  fs::create_directories(dir + "/sub");
  std::ofstream(dir + "/x.csv") << "t_s\n0\n";
  fs::create_symlink(dir + "/x.csv", dir + "/link.csv");
  fs::create_hard_link(dir + "/x.csv", dir + "/hard.csv");
  const std::string x = dir + "/x.csv";
  for (const std::string& same : {dir + "/./x.csv", dir + "/sub/../x.csv", dir + "/link.csv", dir + "/hard.csv"})
    EXPECT_THROW(check_outputs_not_inputs({dir + "/y.svg", same}, {x}), InputError) << same;
  EXPECT_THROW(check_outputs_not_inputs({dir + "/sub/../new.svg"}, {dir + "/new.svg"}), InputError);  // neither exists yet
  EXPECT_NO_THROW(check_outputs_not_inputs({dir + "/x.data.csv", dir + "/x.svg", dir + "/x.png"}, {x}));
  try {
    check_outputs_not_inputs({dir + "/./x.csv"}, {x});
    ADD_FAILURE() << "not refused";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/./x.csv: is the input " + x + "; choose another output name (geardyn never writes over a file it was given)");
  }
}

}  // namespace
}  // namespace geardyn
