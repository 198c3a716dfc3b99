// output.cpp - CSV streaming, atomic renames, summary.json.
#include "output.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "config.hpp"

namespace etopt_sim {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t flush_size = 1 << 20;

[[noreturn]] void io_error(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

void append_number(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

std::string format_number(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

CsvFile::CsvFile(const std::string& path, std::string_view header) : path_(path) {
  const std::string part = path + ".part";
  file_ = std::fopen(part.c_str(), "wb");
  if (!file_) io_error("cannot create", part);
  buffer_.reserve(flush_size + 4096);
  buffer_.append(header);
  buffer_ += '\n';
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
    first_ = other.first_;
    other.file_ = nullptr;
  }
  return *this;
}

CsvFile::~CsvFile() {
  if (file_) {
    try {
      abandon();
    } catch (...) {
    }
  }
}

CsvFile& CsvFile::field(double v) {
  sep();
  append_number(buffer_, v);
  return *this;
}

CsvFile& CsvFile::field(std::string_view s) {
  sep();
  buffer_.append(s);
  return *this;
}

void CsvFile::end_row() {
  buffer_ += '\n';
  first_ = true;
  if (buffer_.size() >= flush_size) flush();
}

void CsvFile::flush() {
  if (!file_) return;
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    io_error("cannot write", path_ + ".part");
  buffer_.clear();
}

void CsvFile::commit() {
  flush();
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    io_error("cannot write", path_ + ".part");
  }
  file_ = nullptr;
  const std::string part = path_ + ".part";
  if (std::rename(part.c_str(), path_.c_str()) != 0) io_error("cannot rename to", path_);
}

void CsvFile::abandon() {
  if (!file_) return;
  flush();
  std::fclose(file_);
  file_ = nullptr;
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
    throw std::runtime_error("cannot create the output folder '" + dir +
                             "': " + (ec ? ec.message() : "not a directory"));
  for (const auto& name : output_files()) {
    for (const std::string& p :
         {(fs::path(dir) / name).string(), (fs::path(dir) / name).string() + ".part"}) {
      fs::remove(p, ec);
      if (ec) throw std::runtime_error("cannot remove the old output '" + p + "': " + ec.message());
    }
  }
}

void write_json_file(const std::string& path, const nlohmann::ordered_json& j) {
  const std::string part = path + ".part";
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    if (!out) io_error("cannot create", part);
    out << j.dump(2) << '\n';
    out.flush();
    if (!out) io_error("cannot write", part);
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) io_error("cannot rename to", path);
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
        o[e.key] = tree_to_json(e.value);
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
