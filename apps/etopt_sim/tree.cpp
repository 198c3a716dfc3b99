// tree.cpp - YAML files into located trees; --set overrides; key-by-key merging.
#include "tree.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace etopt_sim {

namespace fs = std::filesystem;

std::string Loc::text() const {
  if (!source) return "<input>";
  if (line <= 0) return *source;
  return *source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

InputError::InputError(const Loc& where, const std::string& message)
    : std::runtime_error(where.text() + ": " + message) {}

const Entry* Node::find_entry(const std::string& key) const {
  for (const auto& e : map)
    if (e.key == key) return &e;
  return nullptr;
}
const Node* Node::find(const std::string& key) const {
  const Entry* e = find_entry(key);
  return e ? &e->value : nullptr;
}
Node* Node::find(const std::string& key) {
  for (auto& e : map)
    if (e.key == key) return &e.value;
  return nullptr;
}

std::string Node::brief() const {
  switch (kind) {
    case Kind::null:
      return "null";
    case Kind::map:
      return "{...}";
    case Kind::seq:
      return "[...]";
    case Kind::scalar: {
      std::string s = scalar.size() > 60 ? scalar.substr(0, 57) + "..." : scalar;
      return quoted ? "\"" + s + "\"" : s;
    }
  }
  return "?";
}

std::string Node::describe() const {
  switch (kind) {
    case Kind::null:
      return "nothing (null)";
    case Kind::map:
      return "a mapping";
    case Kind::seq:
      return "a list";
    case Kind::scalar:
      return quoted ? "the string " + brief() : "'" + brief() + "'";
  }
  return "?";
}

namespace {

Loc make_loc(const std::shared_ptr<const std::string>& file, const YAML::Mark& m) {
  Loc l;
  l.source = file;
  l.line = m.line + 1;
  l.column = m.column + 1;
  return l;
}

/// How many nodes a document of `bytes` bytes may expand to. Without aliases a node takes at
/// least one byte of text; an alias (*name) repeats its anchor's whole subtree, so nested
/// anchors of a few hundred bytes can stand for 1e9 nodes (a "billion laughs" document) that
/// would fill the memory. Ordinary reuse of an anchor stays far below this.
std::size_t node_budget(std::size_t bytes) {
  return std::max<std::size_t>(250'000, 4 * bytes);
}

/// Deeper than any config (they nest a few levels); an alias used inside its own anchor
/// (&a [*a]) makes yaml-cpp's node graph cyclic, which would recurse until the stack overflows.
constexpr int max_depth = 1000;

Node convert(const YAML::Node& y, const std::shared_ptr<const std::string>& file,
             const std::string& dir, std::size_t& budget, int depth = 0) {
  Node n;
  n.loc = make_loc(file, y.Mark());
  if (depth > max_depth)
    throw InputError(n.loc, "the YAML document nests deeper than " + std::to_string(max_depth) +
                                " levels (an alias inside its own anchor, like &a [*a], repeats "
                                "it forever); expected a few levels of nesting");
  if (budget == 0)
    throw InputError(n.loc,
                     "the YAML document expands to too many nodes through its aliases "
                     "(*name repeats the whole anchored &name value, here nested into "
                     "an exponential number of copies; the limit is 4 nodes per byte of "
                     "text, at least 250000); expected aliases that repeat small values "
                     "a few times");
  --budget;
  n.dir = dir;
  switch (y.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      n.kind = Node::Kind::null;
      break;
    case YAML::NodeType::Scalar:
      n.kind = Node::Kind::scalar;
      n.scalar = y.Scalar();
      n.quoted = y.Tag() == "!" || y.Tag() == "tag:yaml.org,2002:str";
      break;
    case YAML::NodeType::Sequence:
      n.kind = Node::Kind::seq;
      for (const auto& item : y)
        n.seq.push_back(convert(item, file, dir, budget, depth + 1));
      break;
    case YAML::NodeType::Map: {
      n.kind = Node::Kind::map;
      // The keys seen so far, by position (per-agent mappings such as problem.costs or
      // simulation.trigger.gamma hold every agent: a scan of the earlier keys per key made
      // reading 1e5 agents quadratic).
      std::unordered_map<std::string, std::size_t> seen;
      for (auto it = y.begin(); it != y.end(); ++it) {
        Entry e;
        e.key_loc = make_loc(file, it->first.Mark());
        if (!it->first.IsScalar())
          throw InputError(e.key_loc, "a mapping key must be a plain name, got a " +
                                          std::string(it->first.IsMap() ? "mapping" : "list"));
        e.key = it->first.Scalar();
        if (const auto [at, inserted] = seen.emplace(e.key, n.map.size()); !inserted)
          throw InputError(e.key_loc, "duplicate key '" + e.key + "' (first given at " +
                                          n.map[at->second].key_loc.text() +
                                          "); expected each key once");
        e.value = convert(it->second, file, dir, budget, depth + 1);
        // yaml-cpp marks an empty value where the next token starts; its key is more helpful.
        if (e.value.is_null()) e.value.loc = e.key_loc;
        n.map.push_back(std::move(e));
      }
      break;
    }
  }
  return n;
}

std::string directory_of(const std::string& path) {
  fs::path p(path);
  fs::path parent = p.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace

Node load_yaml_file(const std::string& path, const Loc* referenced_from, std::uintmax_t max_bytes) {
  std::error_code ec;
  const bool is_dir = fs::is_directory(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in || is_dir) {
    const std::string why = is_dir ? "it is a directory" : std::strerror(errno);
    const std::string msg = "cannot open file '" + path + "': " + why + "; expected a YAML file";
    if (referenced_from) throw InputError(*referenced_from, msg);
    throw InputError(msg);
  }
  if (max_bytes > 0) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) {
      const std::string msg = "file '" + path + "' is " + format_bytes(static_cast<double>(size)) +
                              ", above the input limit of " +
                              format_bytes(static_cast<double>(max_bytes)) +
                              " per YAML file (it would take many times that in memory); "
                              "pass --force to read it anyway";
      if (referenced_from) throw LimitError(*referenced_from, msg);
      throw LimitError(msg);
    }
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_yaml_document(text.str(), path);
}

Node parse_yaml_document(const std::string& text, const std::string& path) {
  auto file = std::make_shared<const std::string>(path);
  // yaml-cpp would read UTF-16 as some of its bytes ('s', 'i', ...) and report nonsense.
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const bool utf32 =
      text.size() >= 4 && ((byte(0) == 0xFF && byte(1) == 0xFE && byte(2) == 0 && byte(3) == 0) ||
                           (byte(0) == 0 && byte(1) == 0 && byte(2) == 0xFE && byte(3) == 0xFF));
  const bool utf16 = !utf32 && text.size() >= 2 &&
                     ((byte(0) == 0xFF && byte(1) == 0xFE) || (byte(0) == 0xFE && byte(1) == 0xFF));
  if (utf16 || utf32 || text.find('\0') != std::string::npos) {
    Loc at;
    at.source = file, at.line = 1, at.column = 1;
    const char* what = utf32   ? "the file is UTF-32 (its byte-order mark)"
                       : utf16 ? "the file is UTF-16 (its byte-order mark)"
                               : "the file holds NUL bytes (binary, or UTF-16/32)";
    throw InputError(at, std::string(what) + "; expected UTF-8 text (save it as UTF-8)");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(make_loc(file, e.mark), "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(make_loc(file, e.mark), "cannot read YAML: " + e.msg);
  }
  std::size_t budget = node_budget(text.size());
  Node n = convert(root, file, directory_of(path), budget);
  if (n.is_null()) {
    n.loc.line = 1;
    n.loc.column = 1;
  }
  return n;
}

std::string format_bytes(double bytes) {
  char buf[64];
  if (bytes >= 1e12)
    std::snprintf(buf, sizeof buf, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else if (bytes >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3g MB", bytes / 1e6);
  else if (bytes >= 1e3)
    std::snprintf(buf, sizeof buf, "%.3g kB", bytes / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  return buf;
}

Node parse_yaml_text(const std::string& text, const Loc& loc, const std::string& dir) {
  auto src = std::make_shared<const std::string>(text);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(loc, "value is not valid YAML: " + e.msg);
  }
  std::size_t budget = node_budget(text.size());
  Node n = convert(root, src, dir, budget);
  // Every node of an override reports the option, not a position inside its text.
  struct Relocate {
    const Loc& l;
    void operator()(Node& x) const {
      x.loc = l;
      for (auto& e : x.map) {
        e.key_loc = l;
        (*this)(e.value);
      }
      for (auto& s : x.seq)
        (*this)(s);
    }
  };
  Relocate{loc}(n);
  return n;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::size_t best = std::string::npos;
  const std::string* pick = nullptr;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best) best = d, pick = &c;
  }
  if (!pick) return "";
  const std::size_t limit = std::max<std::size_t>(2, std::max(word.size(), pick->size()) / 3);
  if (best == 0) return "";
  if (best > limit) {
    // Far in letters but an abbreviation or a longer form of one ('epsilon' for 'eps').
    pick = nullptr;
    for (const auto& c : candidates) {
      const std::string& shorter = c.size() < word.size() ? c : word;
      const std::string& longer = c.size() < word.size() ? word : c;
      if (shorter.size() >= 2 && longer.compare(0, shorter.size(), shorter) == 0) {
        if (pick) return "";  // two of them: no guess
        pick = &c;
      }
    }
    if (!pick) return "";
  }
  return " (did you mean '" + *pick + "'?)";
}

std::string join(const std::vector<std::string>& words, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i)
    s += (i ? sep : "") + words[i];
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

Override parse_override(const std::string& text) {
  Override o;
  o.loc.source = std::make_shared<const std::string>("--set " + text);
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError(o.loc, "expected key.path=value (for example simulation.t_end=20)");
  o.path = text.substr(0, eq);
  o.value = text.substr(eq + 1);
  if (o.path.empty()) throw InputError(o.loc, "the key path before '=' is empty");
  for (const auto& seg : split(o.path, '.'))
    if (seg.empty()) throw InputError(o.loc, "key path '" + o.path + "' has an empty segment");
  return o;
}

namespace {

std::string joined(const std::vector<std::string>& s, std::size_t from, std::size_t to) {
  std::string r;
  for (std::size_t k = from; k < to; ++k)
    r += (k > from ? "." : "") + s[k];
  return r;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

void apply_override(Node& root, const std::vector<std::string>& segments, const Override& o,
                    const std::string& cwd) {
  Node* cur = &root;
  std::size_t i = 0;
  std::string walked;
  while (i < segments.size()) {
    if (cur->is_null()) {
      cur->kind = Node::Kind::map;
      cur->loc = o.loc;
    }
    Node* next = nullptr;
    std::size_t used = 0;
    if (cur->is_map()) {
      for (std::size_t j = segments.size(); j > i && !next; --j)
        if (Node* v = cur->find(joined(segments, i, j))) next = v, used = j - i;
      if (!next) {
        Entry e;
        e.key = segments[i];
        e.key_loc = o.loc;
        e.value.loc = o.loc;
        e.value.dir = cwd;
        cur->map.push_back(std::move(e));
        next = &cur->map.back().value;
        used = 1;
      }
    } else if (cur->is_seq()) {
      if (all_digits(segments[i])) {
        // Digits only: an index (a huge one is simply out of range, not an overflow).
        const std::size_t k = segments[i].size() > 15 ? cur->seq.size() : std::stoul(segments[i]);
        if (k >= cur->seq.size())
          throw InputError(o.loc, "cannot set '" + o.path +
                                      "': " + (walked.empty() ? "the list" : "'" + walked + "'") +
                                      " has " + std::to_string(cur->seq.size()) +
                                      " elements, index " + segments[i] + " is out of range");
        next = &cur->seq[k];
        used = 1;
      } else {
        for (std::size_t j = segments.size(); j > i && !next; --j) {
          const std::string name = joined(segments, i, j);
          for (auto& item : cur->seq) {
            if (!item.is_map()) continue;
            const Node* id = item.find("id");
            if (!id) id = item.find("name");
            if (id && id->is_scalar() && id->scalar == name) {
              next = &item, used = j - i;
              break;
            }
          }
        }
        if (!next)
          throw InputError(o.loc, "cannot set '" + o.path + "': '" + walked +
                                      "' is a list with no element whose id or name is '" +
                                      segments[i] + "' (use an id, a name or an index from 0)");
      }
    } else {
      throw InputError(o.loc, "cannot set '" + o.path + "': '" + walked + "' is the value " +
                                  cur->brief() + ", not a mapping");
    }
    walked += (walked.empty() ? "" : ".") + joined(segments, i, i + used);
    i += used;
    cur = next;
  }
  Node value = parse_yaml_text(o.value, o.loc, cwd);
  *cur = std::move(value);
}

Node merge(const Node& base, const Node& over) {
  if (!base.is_map() || !over.is_map()) return over;
  Node r = over;
  r.map.clear();
  for (const auto& e : base.map) {
    if (const Entry* o = over.find_entry(e.key)) {
      Entry m = *o;
      m.value = merge(e.value, o->value);
      r.map.push_back(std::move(m));
    } else {
      r.map.push_back(e);
    }
  }
  for (const auto& e : over.map)
    if (!base.find_entry(e.key)) r.map.push_back(e);
  return r;
}

}  // namespace etopt_sim
