// output.cpp - CSV streaming, atomic renames, summary.json.
#include "output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <new>
#include <set>
#include <stdexcept>
#include <system_error>

#include "config.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

namespace etopt_sim {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void io_error(const std::string& what, const std::string& path, int err = errno) {
  throw OutputError(what + " '" + path + "': " + std::strerror(err));
}

/// Writes size bytes; throws OutputError naming path on a short write.
void write_all(std::FILE* f, const char* data, std::size_t size, const std::string& path) {
  errno = 0;
  if (size > 0 && std::fwrite(data, 1, size, f) != size)
    io_error("cannot write", path, errno ? errno : EIO);
}

/// fflush + fsync (when sync) + fclose, each checked (a full disk may show only at one of
/// them).
void close_checked(std::FILE*& f, const std::string& path, bool sync = true) {
  std::FILE* g = f;
  f = nullptr;
  errno = 0;
  int err = 0;
  if (std::fflush(g) != 0 || std::ferror(g)) err = errno ? errno : EIO;
  if (sync && !err && ::fsync(::fileno(g)) != 0 && errno != EINVAL && errno != EROFS) err = errno;
  if (std::fclose(g) != 0 && !err) err = errno ? errno : EIO;
  if (err) io_error("cannot write", path, err);
}

/// Writes v in the shortest form that reads back to the same double (nan / inf / -inf as
/// words) at out, which has room for 32 characters; returns the end.
char* put_number(char* out, double v) {
  if (std::isnan(v)) return std::copy_n("nan", 3, out);
  if (std::isinf(v)) return v > 0 ? std::copy_n("inf", 3, out) : std::copy_n("-inf", 4, out);
  return std::to_chars(out, out + 32, v).ptr;
}

}  // namespace

std::string format_number(double v) {
  char buf[32];
  return std::string(buf, put_number(buf, v));
}

CsvFile::CsvFile(const std::string& path, std::string_view header) : path_(path) {
  const std::string part = path + ".part";
  file_ = std::fopen(part.c_str(), "wb");
  if (!file_) io_error("cannot create", part);
  buffer_ = std::make_unique<char[]>(kCapacity);
  put(header.data(), header.size());
  put("\n", 1);
}

CsvFile::CsvFile(CsvFile&& other) noexcept {
  *this = std::move(other);
}

CsvFile& CsvFile::operator=(CsvFile&& other) noexcept {
  if (this != &other) {
    if (file_) std::fclose(file_);
    path_ = std::move(other.path_);
    file_ = other.file_;
    buffer_ = std::move(other.buffer_);
    size_ = other.size_;
    first_ = other.first_;
    other.file_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

CsvFile::~CsvFile() {
  abandon();
}

void CsvFile::put(const char* data, std::size_t k) {
  if (k > kCapacity) {
    flush();
    if (file_) write_all(file_, data, k, path_ + ".part");
    return;
  }
  std::memcpy(room(k), data, k);
  size_ += k;
}

CsvFile& CsvFile::field(double v) {
  sep();
  char* p = room(32);
  size_ = static_cast<std::size_t>(put_number(p, v) - buffer_.get());
  return *this;
}

CsvFile& CsvFile::field(std::string_view s) {
  sep();
  put(s.data(), s.size());
  return *this;
}

void CsvFile::end_row() {
  put("\n", 1);
  first_ = true;
  if (size_ >= kFlushAt) flush();
}

void CsvFile::flush() {
  if (!file_) {
    size_ = 0;
    return;
  }
  const std::size_t k = size_;
  size_ = 0;
  write_all(file_, buffer_.get(), k, path_ + ".part");
}

void CsvFile::start_sync() {
  if (!file_) return;
  try {
    flush();
    errno = 0;
    if (std::fflush(file_) != 0) io_error("cannot write", path_ + ".part", errno ? errno : EIO);
  } catch (...) {
    abandon();
    throw;
  }
#ifdef __linux__
  // A hint: the fsync in finish() reports any error. Started for every file before the first
  // fsync, the writebacks overlap and one journal commit covers them all.
  ::sync_file_range(::fileno(file_), 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
}

void CsvFile::finish() {
  if (!file_) return;
  try {
    flush();
  } catch (...) {
    abandon();
    throw;
  }
  close_checked(file_, path_ + ".part");
}

void CsvFile::publish() {
  const std::string part = path_ + ".part";
  if (std::rename(part.c_str(), path_.c_str()) != 0) io_error("cannot rename to", path_);
}

void CsvFile::unpublish() noexcept {
  const std::string part = path_ + ".part";
  std::rename(path_.c_str(), part.c_str());
}

void CsvFile::abandon() noexcept {
  if (!file_) return;
  if (size_ > 0) std::fwrite(buffer_.get(), 1, size_, file_);
  size_ = 0;
  std::fclose(file_);
  file_ = nullptr;
}

CsvWriter::CsvWriter(const std::string& dir, const std::vector<std::string>& names, bool threaded)
    : files_{
          CsvFile((fs::path(dir) / "traces.csv").string(), "t,agent,x,y,y_tilde,u,e_hat,ebar_hat"),
          CsvFile((fs::path(dir) / "multipliers.csv").string(), "t,constraint,mu,mu_tilde"),
          CsvFile((fs::path(dir) / "events.csv").string(), "t,agent,cause,value")} {
  if (names.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("etopt_sim: more than 2^32 agents and constraints to name in the CSVs");
  name_end_.reserve(names.size() + 1);
  name_end_.push_back(0);
  for (const auto& s : names) {
    names_ += s;
    name_end_.push_back(names_.size());
  }
  chunks_.resize(threaded ? kChunks : 1);
  chunk_ = chunks_[0].bytes.get();
  if (!threaded) return;
  for (std::size_t c = 1; c < kChunks; ++c)
    free_.push_back(c);
  // SIGINT and SIGTERM stay with the run's thread, which polls their flag (main.cpp): the
  // writer is started with them blocked, and a signal never interrupts its writes.
  sigset_t blocked, previous;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGINT);
  sigaddset(&blocked, SIGTERM);
  const bool masked = ::pthread_sigmask(SIG_BLOCK, &blocked, &previous) == 0;
  try {
    writer_ = std::thread([this] { work(); });
  } catch (const std::system_error&) {  // no thread to be had: the rows are written in place
    free_.clear();
    chunks_.resize(1);
  }
  if (masked) ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

CsvWriter::~CsvWriter() {
  abandon();
}

void CsvWriter::write(const unsigned char* p, std::size_t size) {
  for (const unsigned char* end = p + size; p != end;) {
    Kind kind;
    std::memcpy(&kind, p, sizeof kind);  // every record starts with its kind
    switch (kind) {
      case Kind::event: {
        const auto& r = *std::launder(reinterpret_cast<const EventRecord*>(p));
        CsvFile& f = file(kind);
        f.field(r.t).field(name(r.name)).field(std::string_view(r.cause)).field(r.value).end_row();
        p += sizeof r;
        break;
      }
      case Kind::trace: {
        const auto& r = *std::launder(reinterpret_cast<const TraceRecord*>(p));
        CsvFile& f = file(kind);
        f.field(r.t).field(name(r.name));
        for (const double v : r.v)
          f.field(v);
        f.end_row();
        p += sizeof r;
        break;
      }
      case Kind::multiplier: {
        const auto& r = *std::launder(reinterpret_cast<const MultiplierRecord*>(p));
        file(kind).field(r.t).field(name(r.name)).field(r.mu).field(r.mu_tilde).end_row();
        p += sizeof r;
        break;
      }
    }
  }
}

void CsvWriter::write_in_place() {
  try {
    write(chunk_, fill_);
  } catch (...) {
    error_ = std::current_exception();
    throw;
  }
  fill_ = 0;
}

void CsvWriter::hand_over() {
  if (!writer_.joinable()) {
    write_in_place();
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (error_) std::rethrow_exception(error_);
  chunks_[current_].size = fill_;
  full_.push_back(current_);
  wake_writer_.notify_one();
  wake_run_.wait(lock, [this] { return !free_.empty() || error_; });
  if (error_) std::rethrow_exception(error_);
  current_ = free_.front();
  free_.pop_front();
  chunk_ = chunks_[current_].bytes.get();
  fill_ = 0;
}

void CsvWriter::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_writer_.wait(lock, [this] { return !full_.empty() || closing_; });
    if (full_.empty()) return;  // closing, and every chunk handed over is written
    const std::size_t c = full_.front();
    full_.pop_front();
    lock.unlock();
    try {
      write(chunks_[c].bytes.get(), chunks_[c].size);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      full_.clear();
      wake_run_.notify_all();
      return;
    }
    lock.lock();
    free_.push_back(c);
    wake_run_.notify_one();
  }
}

void CsvWriter::join() noexcept {
  if (!writer_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!error_ && fill_ > 0) {  // the run's last chunk
      chunks_[current_].size = fill_;
      full_.push_back(current_);
    }
    fill_ = 0;
    closing_ = true;
  }
  wake_writer_.notify_one();
  writer_.join();
}

void CsvWriter::drain() {
  if (writer_.joinable())
    join();
  else if (!error_ && fill_ > 0)
    write_in_place();
  if (error_) std::rethrow_exception(error_);
}

void CsvWriter::start_sync() {
  try {
    drain();
  } catch (...) {
    for (auto& f : files_)
      f.abandon();
    throw;
  }
  for (auto& f : files_)
    f.start_sync();
}

void CsvWriter::finish() {
  for (auto& f : files_)
    f.finish();
}

void CsvWriter::publish() {
  std::size_t done = 0;
  try {
    for (; done < files_.size(); ++done)
      files_[done].publish();
  } catch (...) {
    while (done > 0)
      files_[--done].unpublish();
    throw;
  }
}

void CsvWriter::unpublish() noexcept {
  for (auto& f : files_)
    f.unpublish();
}

void CsvWriter::abandon() noexcept {
  try {
    drain();
  } catch (...) {  // abandoned anyway: the files stay .part
  }
  fill_ = 0;
  for (auto& f : files_)
    f.abandon();
}

const std::vector<std::string>& output_files() {
  static const std::vector<std::string> names = {"traces.csv", "multipliers.csv", "events.csv",
                                                 "summary.json"};
  return names;
}

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw OutputError("cannot create the output folder '" + dir +
                      "': " + (ec ? ec.message() : "not a directory"));
  for (const auto& name : output_files()) {
    for (const std::string& p :
         {(fs::path(dir) / name).string(), (fs::path(dir) / name).string() + ".part"}) {
      fs::remove(p, ec);
      if (ec) throw OutputError("cannot remove the old output '" + p + "': " + ec.message());
    }
  }
}

void write_json_part(const std::string& path, const nlohmann::ordered_json& j, bool sync) {
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  if (!f) io_error("cannot create", part);
  try {
    // Non-finite numbers cannot occur in JSON; nlohmann writes them as null.
    const std::string text =
        j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
    write_all(f, text.data(), text.size(), part);
    close_checked(f, part, sync);
  } catch (...) {
    if (f) std::fclose(f);
    std::remove(part.c_str());
    throw;
  }
}

void publish_json(const std::string& path) {
  const std::string part = path + ".part";
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(part.c_str());
    io_error("cannot rename to", path, err);
  }
}

void write_json_file(const std::string& path, const nlohmann::ordered_json& j, bool sync) {
  write_json_part(path, j, sync);
  publish_json(path);
}

nlohmann::ordered_json tree_to_json(const Node& n) {
  switch (n.kind) {
    case Node::Kind::null:
      return nullptr;
    case Node::Kind::seq: {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (const auto& s : n.seq)
        a.push_back(tree_to_json(s));
      return a;
    }
    case Node::Kind::map: {
      nlohmann::ordered_json o = nlohmann::ordered_json::object();
      for (const auto& e : n.map)
        add_new_key(o, e.key, tree_to_json(e.value));
      return o;
    }
    case Node::Kind::scalar:
      break;
  }
  if (n.quoted) return n.scalar;
  static const std::set<std::string> yes = {"true", "True", "TRUE"},
                                     no = {"false", "False", "FALSE"};
  if (yes.count(n.scalar)) return true;
  if (no.count(n.scalar)) return false;
  if (n.scalar == "~" || n.scalar == "null" || n.scalar == "Null" || n.scalar == "NULL")
    return nullptr;
  double d;
  if (parse_number(n.scalar, d) && std::isfinite(d)) {
    const bool integral = n.scalar.find_first_of(".eE") == std::string::npos;
    if (integral && std::abs(d) < 9e15) return static_cast<long long>(d);
    return d;
  }
  return n.scalar;
}

}  // namespace etopt_sim
