// Atomic writes, the temporary-file registry a signal handler cleans up, helper programs, CSV
// lines. See include/geardyn/io.hpp.
#include "geardyn/io.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "geardyn/error.hpp"

extern char** environ;

namespace geardyn {
namespace {

// The registry remove_temporary_files() reads from a signal handler: fixed buffers (no allocation
// there) and a lock-free state per slot. A slot is claimed (Filling) before its path is copied in
// and published (Ready) after; the handler takes a Ready slot (Removing) before reading it, so a
// thread can never rewrite a path the handler is reading.
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");
enum SlotState : int { kFree = 0, kFilling = 1, kReady = 2, kRemoving = 3 };
constexpr int kSlots = 32;
constexpr std::size_t kMaxPath = 4096;
char g_paths[kSlots][kMaxPath];
std::atomic<int> g_state[kSlots];

constexpr int kChildren = 8;
std::atomic<int> g_children[kChildren];  // pids of programs run_program waits for; 0 = free

// Test hook: milliseconds to pause after creating the temporary file, so that a test can
// interrupt a write deterministically. Unset in normal use.
int write_delay_ms() {
  const char* d = std::getenv("GEARDYN_TEST_WRITE_DELAY_MS");
  return d ? std::atoi(d) : 0;
}

// Blocks SIGINT and SIGTERM in this thread for its lifetime (a handler then runs at the end).
class SignalsHeld {
 public:
  SignalsHeld() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, &old_);
  }
  ~SignalsHeld() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  const sigset_t& previous() const { return old_; }

 private:
  sigset_t old_;
};

}  // namespace

TemporaryFile::TemporaryFile(std::string temp_path, const std::string& target) : path_(std::move(temp_path)) {
  if (path_.size() >= kMaxPath) throw InputError(target + ": path too long");
  for (int i = 0; i < kSlots && slot_ < 0; ++i) {
    int expected = kFree;
    if (g_state[i].compare_exchange_strong(expected, kFilling)) slot_ = i;
  }
  if (slot_ < 0) throw Error(target + ": too many temporary files open at once");
  std::memcpy(g_paths[slot_], path_.c_str(), path_.size() + 1);
  g_state[slot_].store(kReady);
}

void TemporaryFile::keep() {
  if (slot_ < 0) return;
  int expected = kReady;
  // If a signal handler has taken the slot, the process is ending: leave the slot to it.
  g_state[slot_].compare_exchange_strong(expected, kFree);
  slot_ = -1;
}

TemporaryFile::~TemporaryFile() {
  if (slot_ < 0) return;
  std::remove(path_.c_str());
  keep();
}

void remove_temporary_files() noexcept {
  for (auto& c : g_children) {
    const int pid = c.exchange(0);
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  for (int i = 0; i < kSlots; ++i) {
    int expected = kReady;
    if (g_state[i].compare_exchange_strong(expected, kRemoving)) ::unlink(g_paths[i]);
  }
}

int run_program(const std::vector<std::string>& argv, const std::string& stderr_path) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  int slot = -1;
  {
    // Between the spawn and the registration a signal would leave the child running: hold
    // SIGINT/SIGTERM until it is registered (the child starts with the caller's own mask).
    SignalsHeld held;
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setsigmask(&attr, &held.previous());
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    for (int i = 0; i < kChildren && slot < 0; ++i) {
      int expected = 0;
      if (g_children[i].compare_exchange_strong(expected, pid)) slot = i;
    }
  }
  int status = 0;
  pid_t w;
  do {
    w = ::waitpid(pid, &status, 0);
  } while (w < 0 && errno == EINTR);
  if (slot >= 0) {
    int expected = pid;
    g_children[slot].compare_exchange_strong(expected, 0);
  }
  if (w != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void check_writable(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(path + ": cannot write here (directory '" + dir + "' is missing or not writable)");
}

void check_outputs_not_inputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  const auto same = [](const std::string& a, const std::string& b) {
    std::error_code ea, eb;
    if (fs::exists(a, ea) && fs::exists(b, eb)) {
      std::error_code e;
      const bool eq = fs::equivalent(a, b, e);  // device and inode
      if (!e) return eq;
    }
    return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
  };
  for (const std::string& o : outputs)
    for (const std::string& i : inputs)
      if (same(o, i))
        throw InputError(o + ": is the input " + i + "; choose another output name (geardyn never writes over a file it was given)");
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  check_writable(path);
  std::random_device rd;
  // Registered before it exists, kept after the rename: an interrupt at any point leaves the old
  // file (or none) and no temporary file.
  TemporaryFile tmp(path + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd() % 1000000), path);
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot create the temporary file " + tmp.path());
    if (const int ms = write_delay_ms(); ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    write(out);
    out.flush();
    if (!out) throw Error(path + ": write failed (disk full?)");
  }
  if (std::rename(tmp.path().c_str(), path.c_str()) != 0) throw Error(path + ": cannot rename the temporary file into place");
  tmp.keep();
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::size_t n = line.size();
  if (n > 0 && line[n - 1] == '\r') --n;
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < n && line[i + 1] == '"') { cur += '"'; ++i; }
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') { out.push_back(cur); cur.clear(); }
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

}  // namespace geardyn
