#include "analysis/sweep_journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <set>

#include "geardyn/error.hpp"
#include "geardyn/io.hpp"

namespace geardyn::detail {
namespace {

std::string checksum(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string sys_error(const std::string& path, const std::string& what) {
  return path + ": " + what + " failed: " + std::strerror(errno);
}

void write_all(int fd, const std::string& s, const std::string& path) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(sys_error(path, "writing the journal"));
    off += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw Error(sys_error(path, "fsync of the journal"));
}

std::string read_all(int fd, const std::string& path) {
  std::string s;
  char buf[65536];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, at);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(sys_error(path, "reading the journal"));
    if (n == 0) return s;
    s.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
}

// The directory entry of a file just created or renamed must reach the disk too.
void sync_directory(const std::string& path) {
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d < 0) return;  // best effort: the file itself is synced
  ::fsync(d);
  ::close(d);
}

int open_locked(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path + ": cannot open the journal (" + std::strerror(errno) + ")");
  // ENOLCK and friends (some network file systems): go on without the lock.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    ::close(fd);
    throw InputError(path + ": the journal is in use by another geardyn sweep");
  }
  return fd;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace

bool journal_record(const std::string& line, std::string& record) {
  const auto tab = line.rfind('\t');
  if (tab == std::string::npos || line.size() - tab - 1 != 16) return false;
  record = line.substr(0, tab);
  return checksum(record) == line.substr(tab + 1);
}

SweepJournal::SweepJournal(const std::string& path, const std::string& identity, const std::string& header,
                           const std::function<bool(const std::string&)>& accept)
    : path_(path) {
  fd_ = open_locked(path);
  try {
    const std::string preamble = identity + "\n" + header + "\n";
    const std::string text = read_all(fd_, path);
    if (text.size() < preamble.size() && preamble.compare(0, text.size(), text) == 0) {
      // New, or killed while being created: start it.
      if (::ftruncate(fd_, 0) != 0) throw Error(sys_error(path, "truncating the journal"));
      write_all(fd_, preamble, path);
      sync_directory(path);
      return;
    }
    if (text.rfind(kJournalMagic, 0) != 0)
      throw InputError(path + ":1: not a geardyn sweep journal ('" + first_line(text).substr(0, 60) +
                       "'); refusing to overwrite it");
    const std::string ident = first_line(text);
    if (ident != identity)
      throw InputError(path + ":1: the journal of another sweep ('" + ident.substr(std::strlen(kJournalMagic)) +
                       "'; this one is '" + identity.substr(std::strlen(kJournalMagic)) +
                       "'): delete it or give another --journal");
    const std::size_t head_end = text.find('\n', ident.size() + 1);
    if (head_end == std::string::npos || text.compare(ident.size() + 1, head_end - ident.size() - 1, header) != 0)
      throw InputError(path + ":2: the journal's header row differs from this sweep's (another geardyn build?)");

    std::set<std::string> seen;
    bool clean = true;
    for (std::size_t at = head_end + 1; at < text.size();) {
      const std::size_t nl = text.find('\n', at);
      if (nl == std::string::npos) {  // a torn last line: the kill came mid-write
        clean = false;
        ++dropped_;
        break;
      }
      std::string rec;
      if (journal_record(text.substr(at, nl - at), rec) && accept(rec) && seen.insert(rec).second) {
        records_.push_back(rec);
      } else {
        clean = false;
        ++dropped_;
      }
      at = nl + 1;
    }
    if (clean) return;
    // Rewrite without the dropped lines, atomically, then hold the lock on the new file.
    write_file_atomically(path, [&](std::ostream& os) {
      os << preamble;
      for (const auto& r : records_) os << r << '\t' << checksum(r) << '\n';
    });
    const int fresh = open_locked(path);
    ::close(fd_);
    fd_ = fresh;
    if (::fsync(fd_) != 0) throw Error(sys_error(path, "fsync of the journal"));
    sync_directory(path);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SweepJournal::~SweepJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void SweepJournal::append(const std::string& record) {
  const std::string line = record + '\t' + checksum(record) + '\n';
  std::lock_guard<std::mutex> lock(mutex_);
  write_all(fd_, line, path_);
}

}  // namespace geardyn::detail
