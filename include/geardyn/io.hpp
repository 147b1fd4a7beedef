// geardyn — small file helpers shared by the library and the CLI: atomic writes that a signal
// handler can clean up after, one CSV line splitter, and running a helper program (gnuplot).
//
// Signals. The library installs no signal handler. A program that wants an interrupted run to
// leave no temporary file behind installs its own SIGINT/SIGTERM handler and calls
// remove_temporary_files() from it (the CLI does: cli/common.cpp). Every temporary file the
// library creates (write_file_atomically, the figures of plot.hpp) is registered for that call
// while it exists, and so is a helper program writing them (run_program), which is killed first.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace geardyn {

/// Checks that `path`'s directory exists and is writable; InputError "PATH: cannot write here
/// (directory 'D' is missing or not writable)" if not. Cheap: call it before a long run.
void check_writable(const std::string& path);

/// Refuses, before anything is written, a command that would write over a file it was given:
/// InputError "OUTPUT: is the input INPUT; choose another output name (geardyn never writes over a
/// file it was given)" when an output is the same file as an input: the same device and inode when
/// both exist (so ./x.csv, x.csv, a symbolic or a hard link all match), else the same absolute path
/// once normalised.
void check_outputs_not_inputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

/// Writes a file atomically: `write` fills a temporary file PATH.tmpPID_N in the same directory,
/// which is then renamed over `path`. On any exception the temporary file is removed and `path`
/// is untouched; on SIGINT/SIGTERM too when the handler calls remove_temporary_files(). Throws
/// InputError when the directory is not writable, Error when writing or renaming fails.
/// (Test hook: $GEARDYN_TEST_WRITE_DELAY_MS pauses that long after creating the temporary file.)
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// A temporary file's path registered for remove_temporary_files() from construction to
/// destruction. The destructor removes the file unless keep() was called (after it has been
/// renamed into place). The path is stored in a fixed-size slot, so the handler reads it without
/// allocating; construction throws InputError "TARGET: path too long" beyond 4095 bytes and Error
/// when more than 32 temporary files are open at once.
class TemporaryFile {
 public:
  TemporaryFile(std::string temp_path, const std::string& target);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::string& path() const { return path_; }
  /// The file has been renamed away (or is to stay): unregister it without removing it.
  void keep();

 private:
  std::string path_;
  int slot_ = -1;
};

/// Removes every registered temporary file, after killing (SIGKILL) and reaping any program
/// run_program is waiting for, so that it cannot create a file again. Async-signal-safe (atomics,
/// kill, waitpid, unlink only): meant for a SIGINT/SIGTERM handler that then calls _exit.
void remove_temporary_files() noexcept;

/// Runs `argv` (argv[0]: the program's full path, no PATH search, no shell) with its standard
/// error sent to the file `stderr_path`, and waits for it. Returns its exit status, or -1 when it
/// could not be started or was killed by a signal. While it runs, remove_temporary_files() kills it.
int run_program(const std::vector<std::string>& argv, const std::string& stderr_path);

/// Splits one CSV line into its fields. A field may be quoted ("a,b"); inside quotes "" is one
/// quote character. A trailing '\r' (a CRLF line ending) is dropped. An empty line is one empty
/// field. Used for every CSV geardyn reads (sweep points, responses, plot inputs) and for the
/// comma-separated lists of command-line options.
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace geardyn
