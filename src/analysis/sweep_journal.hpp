// geardyn — the crash-safe journal behind `geardyn sweep --journal` (sweep.hpp).
//
// A journal is a text file:
//   # geardyn-sweep-journal id=<16 hex> version=<v> points=<total> shard=<I>/<N>
//   <the sweep CSV's header row>
//   <record>\t<16 hex FNV-1a of the record>      one line per finished point, in finishing order
// Creation writes the first two lines to a temporary file, fsyncs it and renames it into place,
// so a journal always starts with both. Each record is then appended with one write(2) and
// fsync'ed before the sweep goes on. A kill at any moment (SIGKILL, node failure, pre-emption)
// therefore leaves a prefix of what an uninterrupted run would have written, plus at most one
// torn last line; the checksum also catches a line damaged some other way. Opening an existing
// journal keeps the complete, intact records the caller accepts and rewrites the file
// (atomically) without the rest, so appends always start on a line boundary.
//
// One process at a time: the open journal holds an exclusive flock(2); a second sweep on the
// same file is refused instead of interleaving lines.
#pragma once

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace geardyn::detail {

inline constexpr const char* kJournalMagic = "# geardyn-sweep-journal ";

class SweepJournal {
 public:
  /// Opens or creates `path` for the sweep whose identity line is `identity` (starting with
  /// kJournalMagic) and whose CSV header row is `header`. Throws InputError naming the file when
  /// it is not a journal, belongs to another sweep (identity or header differ) or is in use, and
  /// Error when it cannot be read or written. `accept` is called on each intact record; the ones
  /// it returns true for are records(), the others are dropped.
  SweepJournal(const std::string& path, const std::string& identity, const std::string& header,
               const std::function<bool(const std::string&)>& accept);
  ~SweepJournal();
  SweepJournal(const SweepJournal&) = delete;
  SweepJournal& operator=(const SweepJournal&) = delete;

  const std::vector<std::string>& records() const { return records_; }
  /// Lines dropped when opening: torn, damaged or refused records.
  std::size_t dropped() const { return dropped_; }
  /// Appends one record (no newline in it) and fsyncs; safe to call from several threads.
  /// Throws Error naming the file when the write or the fsync fails.
  void append(const std::string& record);

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
  std::vector<std::string> records_;
  std::size_t dropped_ = 0;
};

/// The record of a journal line "record\tchecksum" (without its newline), or false when the line
/// has no checksum or it does not match.
bool journal_record(const std::string& line, std::string& record);

}  // namespace geardyn::detail
