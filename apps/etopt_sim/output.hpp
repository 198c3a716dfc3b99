// output.hpp - the output folder: streamed CSV files and summary.json.
//
// Each CSV is written to NAME.part while the run goes and renamed to NAME only when the run
// completed; summary.json is replaced atomically (written to summary.json.part, renamed). At
// the start of a run the folder's previous outputs are removed and summary.json says
// "status": "running", so a run that is killed never leaves files that look complete.
// Numbers are written in the shortest form that reads back to the same double.
#pragma once

#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "tree.hpp"

namespace etopt_sim {

/// An output file or folder cannot be created, written or renamed (a full disk, a read-only
/// folder, ...): exit status 1.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Shortest round-trip text of v; "nan", "inf", "-inf" for the non-finite values.
std::string format_number(double v);

/// A CSV file streamed to PATH.part; commit() renames it to PATH.
class CsvFile {
 public:
  CsvFile() = default;
  CsvFile(const std::string& path, std::string_view header);
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  CsvFile(CsvFile&& other) noexcept;
  CsvFile& operator=(CsvFile&& other) noexcept;
  ~CsvFile();

  CsvFile& field(double v);
  CsvFile& field(std::string_view s);
  void end_row();
  /// Writes out what is buffered and starts the file's writeback to the disk (Linux:
  /// sync_file_range), so that the fsyncs of several files overlap; throws OutputError on a
  /// write error (and abandons the file). finish() still syncs.
  void start_sync();
  /// Flushes, syncs and closes PATH.part; throws OutputError if any of it fails (nothing is
  /// renamed, so a write error never leaves a file that looks complete).
  void finish();
  /// Renames the finished PATH.part to PATH.
  void publish();
  /// Renames PATH back to PATH.part (a later step of the commit failed).
  void unpublish() noexcept;
  /// Flushes and closes, leaving PATH.part (a failed run); never throws.
  void abandon() noexcept;
  const std::string& path() const { return path_; }

 private:
  /// A row is written to the file once the buffer holds more than this; a 64 KiB buffer stays
  /// in the cache and its pages are touched once (a larger one only adds page faults).
  static constexpr std::size_t kFlushAt = std::size_t{48} << 10;
  static constexpr std::size_t kCapacity = std::size_t{64} << 10;
  void flush();
  /// Room for k more bytes (flushes if needed; k <= kCapacity).
  char* room(std::size_t k) {
    if (size_ + k > kCapacity) flush();
    return buffer_.get() + size_;
  }
  void put(const char* data, std::size_t k);
  void sep() {
    if (!first_) put(",", 1);
    first_ = false;
  }
  std::string path_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<char[]> buffer_;
  std::size_t size_ = 0;
  bool first_ = true;
};

/// The run's three CSVs (traces.csv, multipliers.csv, events.csv in dir): the run hands over
/// each row as a raw record (trace(), multiplier(), event(): a few stores), and the rows are
/// formatted and written in chunks of 64 KiB - by a thread of its own when `threaded`
/// (simulation.threads >= 2: the run does not wait for the number formatting and the kernel's
/// copy of each row, on sparse networks about as much as the broadcast itself; bench/README.md
/// "etopt_sim on 2 threads"), else in place when a chunk fills. The same bytes either way. A
/// write error of the thread is thrown by the next call that hands over a chunk, or by
/// start_sync(); it leaves the files .part.
class CsvWriter {
 public:
  /// `names`: the agent ids, then the constraint names (the rows' indices, Broadcast::agent).
  CsvWriter(const std::string& dir, const std::vector<std::string>& names, bool threaded);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();

  /// A traces.csv row: t, agent a's id, x, y, y_tilde, u, e_hat, ebar_hat.
  void trace(double t, std::size_t a, const double (&v)[6]) {
    TraceRecord r{Kind::trace, index(a), t, {v[0], v[1], v[2], v[3], v[4], v[5]}};
    put(r);
  }
  /// A multipliers.csv row: t, the name of index a (n + l for constraint l), mu, mu_tilde.
  void multiplier(double t, std::size_t a, double mu, double mu_tilde) {
    put(MultiplierRecord{Kind::multiplier, index(a), t, mu, mu_tilde});
  }
  /// An events.csv row; `cause` must outlive the writer (etopt::to_string's literals).
  void event(double t, std::size_t a, const char* cause, double value) {
    put(EventRecord{Kind::event, index(a), t, value, cause});
  }
  /// Hands over what is left, waits until every row is written, then CsvFile::start_sync() of
  /// each file; throws OutputError on a write error (the files are abandoned).
  void start_sync();
  /// CsvFile::finish() of each file (after start_sync()).
  void finish();
  /// Renames the finished files to their final names (all or none).
  void publish();
  void unpublish() noexcept;
  /// Writes the rows handed over so far (unless writing failed) and leaves the .part files;
  /// never throws.
  void abandon() noexcept;
  bool threaded() const noexcept { return writer_.joinable(); }

 private:
  // The records, one after another in a chunk's bytes, each starting with its kind: an event
  // is 32 bytes (the rows of a sparse run are nearly all events), a sample's trace row 64.
  enum class Kind : std::uint8_t { trace, multiplier, event };  ///< also the index in files_
  struct EventRecord {
    Kind kind;
    std::uint32_t name;
    double t, value;
    const char* cause;
  };
  struct TraceRecord {
    Kind kind;
    std::uint32_t name;
    double t, v[6];
  };
  struct MultiplierRecord {
    Kind kind;
    std::uint32_t name;
    double t, mu, mu_tilde;
  };
  static constexpr std::size_t kChunkBytes = std::size_t{64} << 10;
  static constexpr std::size_t kChunks = 4;  ///< the run waits when all are full
  struct Chunk {
    std::unique_ptr<unsigned char[]> bytes{new unsigned char[kChunkBytes]};
    std::size_t size = 0;  ///< bytes used
  };
  static std::uint32_t index(std::size_t a) noexcept { return static_cast<std::uint32_t>(a); }
  template <class R>
  void put(const R& r) {
    static_assert(std::is_trivially_copyable_v<R> && std::is_standard_layout_v<R> &&
                      sizeof(R) % 8 == 0 && alignof(R) <= 8,
                  "records are packed one after another at multiples of 8 bytes");
    if (fill_ + sizeof(R) > kChunkBytes) hand_over();
    new (chunk_ + fill_) R(r);
    fill_ += sizeof(R);
  }
  void hand_over();
  /// Writes the run's chunk on this thread (no writer thread); keeps a write error in error_.
  void write_in_place();
  /// Every record handed over so far is written (the thread joined); rethrows a write error.
  void drain();
  CsvFile& file(Kind k) noexcept { return files_[static_cast<std::size_t>(k)]; }
  /// Formats the records in bytes [p, p + size) into their files.
  void write(const unsigned char* p, std::size_t size);
  void work();
  /// Stops the thread after it has written every chunk handed over (or failed); no throw.
  void join() noexcept;
  std::string_view name(std::size_t a) const {
    return std::string_view(names_).substr(name_end_[a], name_end_[a + 1] - name_end_[a]);
  }

  std::array<CsvFile, 3> files_;       ///< traces.csv, multipliers.csv, events.csv (by Kind)
  std::string names_;                  ///< every name, one after another: a row reads one line
  std::vector<std::size_t> name_end_;  ///< name a is names_[name_end_[a], name_end_[a + 1])
  std::vector<Chunk> chunks_;
  unsigned char* chunk_ = nullptr;      ///< the run's chunk: chunks_[current_]
  std::size_t current_ = 0, fill_ = 0;  ///< fill_: the bytes of chunk_ in use
  // The thread's side: chunk indices to write (in order) and free, under mutex_.
  std::thread writer_;
  std::mutex mutex_;
  std::condition_variable wake_writer_, wake_run_;
  std::deque<std::size_t> full_, free_;
  bool closing_ = false;
  std::exception_ptr error_;
};

/// Creates dir if missing and removes the outputs of an earlier run (final and .part names).
void prepare_output_dir(const std::string& dir);
/// The output file names, in the order they are written.
const std::vector<std::string>& output_files();

/// Writes j to path atomically (path.part, then rename). On failure path is untouched and
/// path.part is removed. sync = false skips the fsync (the "running" summary: a crash of the
/// machine can lose it, but what it would leave never says "ok").
void write_json_file(const std::string& path, const nlohmann::ordered_json& j, bool sync = true);
/// The two halves of write_json_file: write (and sync) path.part, then rename it to path.
void write_json_part(const std::string& path, const nlohmann::ordered_json& j, bool sync = true);
void publish_json(const std::string& path);

/// The config tree as JSON: numbers, booleans and null where the YAML says so, else strings.
nlohmann::ordered_json tree_to_json(const Node& n);

/// obj[key] = value for a key that obj does not hold yet (agent ids, constraint names, a
/// mapping's keys: all unique), without operator[]'s search: an ordered_json object is a vector,
/// so filling one with the n agents of a network by operator[] cost O(n^2) string comparisons
/// (1e5 agents: minutes).
inline void add_new_key(nlohmann::ordered_json& obj, const std::string& key,
                        nlohmann::ordered_json value) {
  obj.get_ref<nlohmann::ordered_json::object_t&>().emplace_back(key, std::move(value));
}

}  // namespace etopt_sim
