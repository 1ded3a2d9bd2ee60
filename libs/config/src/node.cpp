// Reading: typed, strict conversions and the usage tracking behind
// check_all_used(). Scalars are parsed by hand (YAML 1.2 core schema), not by
// yaml-cpp, which would read "1.5" as the int 1 and "yes" as true.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "chassis/config/config.hpp"
#include "document.hpp"

namespace chassis::config {

using detail::Entry;
using detail::Kind;
using detail::Value;

namespace detail {

std::string format_number(long long v) { return std::to_string(v); }
std::string format_number(unsigned long long v) { return std::to_string(v); }
// The shortest form that reads back as the same double, in plain digits when
// that stays short (1000000 and 0.000001, not 1e+06 and 1e-06: ranges are
// read by people, in messages and in the READMEs' tables), else with an exponent.
std::string format_number(double v) {
  char buffer[400];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed);
  if (result.ec == std::errc{} && result.ptr - buffer <= 12) return std::string(buffer, result.ptr);
  result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

}  // namespace detail

namespace {

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string index_path(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

// Optimal string alignment distance: Levenshtein plus the swap of two
// adjacent characters, the commonest slip when typing a key (rate_zh).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// The index of the candidate closest to `wrong`, if it is close for its
// length: one edit in three characters at most, and never more than two, so
// that 'kp' does not suggest 'ki' and 'mass_kg' not 'max_rpm'.
template <class Strings>
std::optional<std::size_t> closest(std::string_view wrong, const Strings& candidates) {
  std::optional<std::size_t> best;
  std::size_t best_distance = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::string_view candidate = candidates[i];
    const std::size_t distance = edit_distance(wrong, candidate);
    const std::size_t longest = std::max(wrong.size(), candidate.size());
    if (distance == 0 || distance > 2 || 3 * distance > longest) continue;
    if (!best || distance < best_distance) {
      best = i;
      best_distance = distance;
    }
  }
  return best;
}

// A scalar as it appears in a message: quoted, one line, bounded length.
std::string quote(std::string_view text) {
  constexpr std::size_t kMax = 60;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    switch (text[i]) {
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default: out += text[i];
    }
  }
  if (text.size() > kMax) out += "...";
  return out + "'";
}

std::string describe(const Value& v) {
  switch (v.kind) {
    case Kind::null:
      return "null";
    case Kind::scalar:
      return v.plain ? quote(v.text) : "the quoted string " + quote(v.text);
    case Kind::sequence:
      return "a sequence of " + std::to_string(v.items.size()) + (v.items.size() == 1 ? " element" : " elements");
    case Kind::map:
      break;
  }
  return "a mapping";
}

enum class Parsed { ok, syntax, range, leading_zero, nonfinite };

// YAML 1.2 core schema integers: [-+]?[0-9]+, 0x[0-9a-fA-F]+, 0o[0-7]+,
// range-checked for T without passing through a wider signed type.
template <class T>
Parsed parse_integer(std::string_view s, T& out) {
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  int base = 10;
  if (s.starts_with("0x")) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.starts_with("0o")) {
    base = 8;
    s.remove_prefix(2);
  } else if (s.size() > 1 && s.front() == '0' && s.find_first_not_of("0123456789") == std::string_view::npos) {
    // YAML 1.1 (and so many tools) read 010 as octal 8, YAML 1.2 as 10.
    return Parsed::leading_zero;
  }
  if (s.empty()) return Parsed::syntax;
  unsigned long long magnitude = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), magnitude, base);
  if (ec == std::errc::invalid_argument || end != s.data() + s.size()) return Parsed::syntax;
  if (ec == std::errc::result_out_of_range) return Parsed::range;

  if (negative) {
    if constexpr (std::is_unsigned_v<T>) {
      if (magnitude != 0) return Parsed::range;
      out = 0;
    } else {
      // |min| == max + 1 in two's complement; negate without overflowing at min.
      if (magnitude > static_cast<unsigned long long>(std::numeric_limits<T>::max()) + 1) return Parsed::range;
      out = magnitude == 0 ? T{0} : static_cast<T>(-static_cast<T>(magnitude - 1) - 1);
    }
  } else {
    if (magnitude > static_cast<unsigned long long>(std::numeric_limits<T>::max())) return Parsed::range;
    out = static_cast<T>(magnitude);
  }
  return Parsed::ok;
}

// YAML 1.2 core schema floats: [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
// plus .inf/.nan. Integers are numbers too.
bool is_float_syntax(std::string_view s) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - start;
  };
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  const std::size_t integral = digits();
  std::size_t fraction = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    fraction = digits();
  }
  if (integral == 0 && fraction == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

template <class T>
Parsed parse_float(std::string_view s, T& out) {
  std::string_view unsigned_part = s;
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    unsigned_part.remove_prefix(1);
  }
  if (unsigned_part == ".inf" || unsigned_part == ".Inf" || unsigned_part == ".INF") {
    out = negative ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::infinity();
    return Parsed::nonfinite;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<T>::quiet_NaN();
    return Parsed::nonfinite;
  }
  if (!is_float_syntax(s)) return Parsed::syntax;
  if (unsigned_part.size() > 1 && unsigned_part.front() == '0' &&
      unsigned_part.find_first_not_of("0123456789") == std::string_view::npos) {
    return Parsed::leading_zero;  // as for integers: 010 is 8 to a YAML 1.1 reader
  }
  if (s.front() == '+') s.remove_prefix(1);  // from_chars takes no '+'
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) return Parsed::range;
  if (ec != std::errc{} || end != s.data() + s.size()) return Parsed::syntax;
  return Parsed::ok;
}

template <class T>
constexpr const char* float_name() {
  if constexpr (std::is_same_v<T, float>) {
    return "float";
  } else if constexpr (std::is_same_v<T, double>) {
    return "double";
  } else {
    return "long double";
  }
}

struct Unused {
  std::string path;
  int line;
  std::optional<std::string> suggestion;
};

void collect_unused(const Value& v, const std::string& path, std::vector<Unused>& out) {
  if (v.kind == Kind::map) {
    for (const Entry& e : v.entries) {
      const std::string p = child_path(path, e.key);
      if (e.used) {
        collect_unused(e.value, p, out);
      } else {
        std::optional<std::string> suggestion;
        if (const auto i = closest(e.key, v.queried)) suggestion = v.queried[*i];
        out.push_back({p, e.line, suggestion});
      }
    }
  } else if (v.kind == Kind::sequence) {
    for (std::size_t i = 0; i < v.items.size(); ++i) collect_unused(v.items[i], index_path(path, i), out);
  }
}

// "expected <what>, got <value> (<why>)"
[[noreturn]] void reject(const Node& node, const Value& v, std::string_view expected, std::string_view why) {
  node.fail("expected " + std::string(expected) + ", got " + describe(v) + " (" + std::string(why) + ")");
}

void mark_subtree_used(Value& v) {
  for (Entry& e : v.entries) {
    e.used = true;
    mark_subtree_used(e.value);
  }
  for (Value& item : v.items) mark_subtree_used(item);
}

}  // namespace

Node::Node(std::shared_ptr<detail::Document> doc, detail::Value* value, std::string path)
    : doc_(std::move(doc)), value_(value), path_(std::move(path)) {}

const std::string& Node::file() const { return doc_->name; }
int Node::line() const { return value_->line; }
const std::string& Node::path() const { return path_; }
std::string Node::where() const { return file() + ":" + std::to_string(line()); }

bool Node::is_map() const { return value_->kind == Kind::map; }
bool Node::is_sequence() const { return value_->kind == Kind::sequence; }
bool Node::is_scalar() const { return value_->kind == Kind::scalar; }
bool Node::is_null() const { return value_->kind == Kind::null; }

void Node::fail(std::string_view message) const {
  throw Error(file(), line(), 0, path_, std::string(message));
}

void Node::fail_expected(std::string_view what) const {
  fail("expected " + std::string(what) + ", got " + describe(*value_));
}

// An empty value (`logger:`) reads as an empty mapping, so a section whose
// keys all have defaults may be left empty; required keys are still missing.
detail::Value* Node::lookup(std::string_view key, bool mark_used) const {
  if (value_->kind != Kind::map && value_->kind != Kind::null) fail_expected("a mapping");
  auto& queried = value_->queried;
  if (std::find(queried.begin(), queried.end(), key) == queried.end()) queried.emplace_back(key);
  for (Entry& e : value_->entries) {
    if (e.key == key) {
      e.used = e.used || mark_used;
      return &e.value;
    }
  }
  return nullptr;
}

Node Node::at(std::string_view key) const {
  if (Value* v = lookup(key, true)) return Node(doc_, v, child_path(path_, key));

  // The likeliest cause is a typo in the file: offer the closest key nobody has read.
  std::vector<const Entry*> unread;
  std::vector<std::string_view> names;
  for (const Entry& e : value_->entries) {
    if (!e.used) {
      unread.push_back(&e);
      names.push_back(e.key);
    }
  }
  std::string message = "missing required key";
  if (const auto i = closest(key, names)) {
    message += " (did you mean '" + unread[*i]->key + "' on line " + std::to_string(unread[*i]->line) + "?)";
  }
  throw Error(file(), line(), 0, child_path(path_, key), message);
}

std::optional<Node> Node::child(std::string_view key) const {
  if (Value* v = lookup(key, true)) return Node(doc_, v, child_path(path_, key));
  return std::nullopt;
}

bool Node::has(std::string_view key) const { return lookup(key, false) != nullptr; }

std::vector<Node> Node::items() const {
  if (value_->kind != Kind::sequence) fail_expected("a sequence");
  std::vector<Node> out;
  out.reserve(value_->items.size());
  for (std::size_t i = 0; i < value_->items.size(); ++i) {
    out.push_back(Node(doc_, &value_->items[i], index_path(path_, i)));
  }
  return out;
}

std::vector<std::pair<std::string, Node>> Node::entries() const {
  if (value_->kind == Kind::null) return {};
  if (value_->kind != Kind::map) fail_expected("a mapping");
  std::vector<std::pair<std::string, Node>> out;
  out.reserve(value_->entries.size());
  for (Entry& e : value_->entries) {
    e.used = true;
    out.emplace_back(e.key, Node(doc_, &e.value, child_path(path_, e.key)));
  }
  return out;
}

void Node::check_all_used() const {
  std::vector<Unused> unused;
  collect_unused(*value_, path_, unused);
  if (unused.empty()) return;

  const Unused& first = unused.front();
  std::string message = "unknown key";
  if (first.suggestion) message += " (did you mean '" + *first.suggestion + "'?)";
  // Name a few more, so that a file with several typos takes one round, not several.
  constexpr std::size_t kMoreShown = 4;
  if (unused.size() > 1) {
    message += "; also unknown:";
    for (std::size_t i = 1; i < unused.size() && i <= kMoreShown; ++i) {
      message += (i > 1 ? ", " : " ") + unused[i].path + " (line " + std::to_string(unused[i].line) + ")";
    }
    if (unused.size() > kMoreShown + 1) message += " and " + std::to_string(unused.size() - kMoreShown - 1) + " more";
  }
  throw Error(file(), first.line, 0, first.path, message);
}

void Node::mark_used() const { mark_subtree_used(*value_); }

void Node::record(std::string_view key, std::string expected) const {
  std::string path = key.empty() ? path_ : child_path(path_, key);
  // wheels[2].radius_m -> wheels[].radius_m: one rule for every element.
  std::string normal;
  normal.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    normal += path[i];
    if (path[i] == '[') {
      while (i + 1 < path.size() && path[i + 1] != ']') ++i;
    }
  }
  if (!doc_->rules_seen.emplace(normal, expected).second) return;
  doc_->rules.push_back({std::move(normal), std::move(expected)});
}

std::vector<Rule> Node::rules() const { return doc_->rules; }

// ---- the process-wide collection of rules ---------------------------------

namespace {

struct Collection {
  std::mutex mutex;
  bool on = false;
  std::vector<FileRules> done;                  // documents gone
  std::set<const detail::Document*> alive;     // documents that will add theirs
};

void write_rules_at_exit();

// CHASSIS_CONFIG_RULES=FILE: collect from the start, and write what was
// collected to FILE when the program exits (libs/config/README.md).
Collection& collection() {
  static Collection c;
  // After c exists, so that the handler runs before c is destroyed.
  static const bool from_environment = [] {
    const char* file = std::getenv("CHASSIS_CONFIG_RULES");
    if (file == nullptr || *file == '\0') return false;
    c.on = true;
    std::atexit(write_rules_at_exit);
    return true;
  }();
  (void)from_environment;
  return c;
}

void merge(std::vector<FileRules>& into, const std::string& file, const std::vector<Rule>& rules) {
  auto it = std::find_if(into.begin(), into.end(), [&](const FileRules& f) { return f.file == file; });
  if (it == into.end()) it = into.insert(into.end(), FileRules{file, {}});
  for (const Rule& r : rules) {
    const bool known = std::any_of(it->rules.begin(), it->rules.end(),
                                   [&](const Rule& k) { return k.path == r.path && k.expected == r.expected; });
    if (!known) it->rules.push_back(r);
  }
}

}  // namespace

namespace detail {

Document::Document() {
  auto& c = collection();
  std::lock_guard lock(c.mutex);
  if (c.on) c.alive.insert(this);
}

Document::~Document() {
  auto& c = collection();
  std::lock_guard lock(c.mutex);
  if (c.alive.erase(this) > 0 && !rules.empty()) merge(c.done, name, rules);
}

}  // namespace detail

void collect_rules(bool on) {
  auto& c = collection();
  std::lock_guard lock(c.mutex);
  c.on = on;
  if (!on) c.alive.clear();
}

namespace {

// One line per rule: file, path, expected, tab-separated.
void write_rules_at_exit() {
  const char* file = std::getenv("CHASSIS_CONFIG_RULES");
  if (file == nullptr) return;
  std::FILE* out = std::fopen(file, "w");
  if (out == nullptr) return;
  for (const FileRules& f : collected_rules()) {
    for (const Rule& r : f.rules) std::fprintf(out, "%s\t%s\t%s\n", f.file.c_str(), r.path.c_str(), r.expected.c_str());
  }
  std::fclose(out);
}

}  // namespace

std::vector<FileRules> collected_rules() {
  auto& c = collection();
  std::lock_guard lock(c.mutex);
  std::vector<FileRules> out = std::move(c.done);
  c.done.clear();
  for (const detail::Document* d : c.alive) merge(out, d->name, d->rules);
  return out;
}

std::size_t Node::choose(const std::vector<std::string_view>& names) const {
  if (value_->kind == Kind::scalar) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == value_->text) return i;
    }
  }
  std::string message = "expected one of ";
  for (std::size_t i = 0; i < names.size(); ++i) message += (i > 0 ? ", '" : "'") + std::string(names[i]) + "'";
  message += ", got " + describe(*value_);
  if (value_->kind == Kind::scalar) {
    if (const auto i = closest(value_->text, names)) message += " (did you mean '" + std::string(names[*i]) + "'?)";
  }
  fail(message);
}

template <class T>
T Node::scalar(std::string_view expected, [[maybe_unused]] bool allow_nonfinite) const {
  const Value& v = *value_;
  if (v.kind != Kind::scalar) fail_expected(expected);

  if constexpr (std::is_same_v<T, std::string>) {
    return v.text;
  } else {
    // A quoted "100" is a string: YAML says so, and a reader of the file
    // should not have to know that this loader would have read it anyway.
    if (!v.plain) fail_expected(expected);

    if constexpr (std::is_same_v<T, bool>) {
      if (v.text == "true") return true;
      if (v.text == "false") return false;
      fail_expected(expected);
    } else if constexpr (std::is_integral_v<T>) {
      T value{};
      switch (parse_integer(v.text, value)) {
        case Parsed::ok:
          return value;
        case Parsed::range: {
          const std::string range = "[" + detail::format_number(std::numeric_limits<T>::min()) + ", " +
                                    detail::format_number(std::numeric_limits<T>::max()) + "]";
          // Keep the caller's rule when there is one; the type's range is then a note.
          if (expected == detail::noun<T>()) fail_expected("an integer in " + range);
          reject(*this, v, expected, "outside " + range + ", the range of the target type");
        }
        case Parsed::leading_zero:
          reject(*this, v, expected, "leading zeros are ambiguous in YAML: remove them, or write octal as 0o...");
        case Parsed::syntax:
        case Parsed::nonfinite:
          break;
      }
      fail_expected(expected);
    } else {
      static_assert(std::is_floating_point_v<T>);
      T value{};
      switch (parse_float(v.text, value)) {
        case Parsed::ok:
          return value;
        case Parsed::nonfinite:
          if (allow_nonfinite) return value;
          reject(*this, v, expected, "not a finite number");
        case Parsed::range:
          reject(*this, v, expected, std::string("beyond the range of ") + float_name<T>());
        case Parsed::leading_zero:
          reject(*this, v, expected, "leading zeros are ambiguous in YAML: remove them");
        case Parsed::syntax:
          break;
      }
      fail_expected(expected);
    }
  }
}

#define CHASSIS_CONFIG_SCALAR(T) template T Node::scalar<T>(std::string_view, bool) const;
CHASSIS_CONFIG_SCALAR(bool)
CHASSIS_CONFIG_SCALAR(signed char)
CHASSIS_CONFIG_SCALAR(unsigned char)
CHASSIS_CONFIG_SCALAR(short)
CHASSIS_CONFIG_SCALAR(unsigned short)
CHASSIS_CONFIG_SCALAR(int)
CHASSIS_CONFIG_SCALAR(unsigned int)
CHASSIS_CONFIG_SCALAR(long)
CHASSIS_CONFIG_SCALAR(unsigned long)
CHASSIS_CONFIG_SCALAR(long long)
CHASSIS_CONFIG_SCALAR(unsigned long long)
CHASSIS_CONFIG_SCALAR(float)
CHASSIS_CONFIG_SCALAR(double)
CHASSIS_CONFIG_SCALAR(long double)
CHASSIS_CONFIG_SCALAR(std::string)
#undef CHASSIS_CONFIG_SCALAR

}  // namespace chassis::config
