// tree.hpp - the configuration as a tree of located YAML values.
//
// yaml-cpp parses each file; the result is copied into Node, a small ordered tree whose every
// value and key remembers where it came from (FILE:LINE:COLUMN, or the --set option that
// wrote it). Everything after parsing (file references, --set overrides, `defaults` merging,
// typed reading with did-you-mean for unknown keys) works on this tree, so every message can
// say where the offending text is.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace etopt_sim {

/// Where a value came from: a file position (1-based) or a command-line option.
struct Loc {
  std::shared_ptr<const std::string> source;  ///< file path, or "--set key=value"
  int line = 0;                               ///< 0: source is not a file
  int column = 0;

  /// "FILE:LINE:COLUMN", or the option text.
  std::string text() const;
};

/// Invalid input: exit status 2. what() is "LOCATION: message".
class InputError : public std::runtime_error {
 public:
  InputError(const Loc& where, const std::string& message);
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// An input above a size limit (limits.hpp): exit status 2, refused before anything is written.
class LimitError : public InputError {
 public:
  using InputError::InputError;
};

struct Entry;

/// A YAML value with its location. Mappings keep file order.
struct Node {
  enum class Kind { null, scalar, map, seq };
  Kind kind = Kind::null;
  std::string scalar;   ///< Kind::scalar
  bool quoted = false;  ///< a quoted (or explicitly tagged !!str) scalar: always a string
  std::vector<Entry> map;
  std::vector<Node> seq;
  Loc loc;
  std::string dir;  ///< directory that relative file names in this value are resolved against

  bool is_null() const { return kind == Kind::null; }
  bool is_scalar() const { return kind == Kind::scalar; }
  bool is_map() const { return kind == Kind::map; }
  bool is_seq() const { return kind == Kind::seq; }

  /// The value under key, or nullptr.
  const Node* find(const std::string& key) const;
  Node* find(const std::string& key);
  const Entry* find_entry(const std::string& key) const;

  /// Short human-readable rendering of the value for messages ("-1", "\"abc\"", "{...}").
  std::string brief() const;
  /// A short name of the kind ("a number", "a mapping", ...), from the scalar's look.
  std::string describe() const;
};

struct Entry {
  std::string key;
  Loc key_loc;
  Node value;
};

/// Reads a YAML file into a tree. Throws InputError with the position of a syntax error.
/// `referenced_from` is the location of the text that named the file (for a missing file).
/// A file larger than max_bytes (0: no limit) is refused before it is read.
Node load_yaml_file(const std::string& path, const Loc* referenced_from = nullptr,
                    std::uintmax_t max_bytes = 0);
/// Parses the text of a YAML file named path (for messages and relative file names).
Node parse_yaml_document(const std::string& text, const std::string& path);
/// Parses YAML text (a --set value); every node gets `loc`.
Node parse_yaml_text(const std::string& text, const Loc& loc, const std::string& dir);

/// Levenshtein distance.
std::size_t edit_distance(const std::string& a, const std::string& b);
/// " (did you mean 'x'?)" for the closest candidate if it is close enough, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);
/// "1.5 GB", "12 kB", "800 bytes" (decimal units).
std::string format_bytes(double bytes);
/// "a, b, c".
std::string join(const std::vector<std::string>& words, const std::string& sep = ", ");

/// One --set key.path=value.
struct Override {
  std::string path;   ///< dotted key path
  std::string value;  ///< YAML text
  Loc loc;            ///< "--set path=value"
  bool used = false;
};

/// Parses "key.path=value". Throws InputError if there is no '=' or the path is empty.
Override parse_override(const std::string& text);

/// Applies one override to the tree rooted at root (its path is relative to root). Path
/// segments select mapping keys (the longest existing dotted key wins, so ids with dots
/// work), sequence indices, or sequence elements by their `id` / `name`. Missing mapping
/// keys are created. Throws InputError if the path runs into a scalar or a missing element.
void apply_override(Node& root, const std::vector<std::string>& segments, const Override& o,
                    const std::string& cwd);

std::vector<std::string> split(const std::string& s, char sep);

/// Key-by-key merge: the result has base's keys first (values merged recursively when both
/// are mappings, else taken from over), then over's new keys. Non-mapping over replaces base.
Node merge(const Node& base, const Node& over);

}  // namespace etopt_sim
