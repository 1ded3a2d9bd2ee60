// chassis::config — the project's one YAML configuration loader.
//
// A Node is a view into a loaded document that knows its file, line and key
// path, so every error it raises says where the problem is:
//
//   deploy/sim.yaml:14: services.fuzzy_pid.rate_hz: expected a number > 0, got 'fast'
//
// Required values have no default (get<T>), optional ones name theirs
// (get_or<T>, find<T>), and check_all_used() turns every key nobody read —
// usually a typo — into an error. Reads are strict: bool is only true/false,
// integers are range-checked for the target type, floats reject NaN and
// infinity, and a quoted scalar is a string, never a number.
//
// yaml-cpp stays behind the implementation; this header does not include it.
// Not thread-safe: load and read a document on one thread (usage tracking is
// shared by all Nodes of a document).
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace chassis::config {

// A configuration error. what() is "file:line: key.path: message"; the parts
// are also available on their own.
class Error : public std::runtime_error {
 public:
  Error(std::string file, int line, int column, std::string key_path, std::string message);

  const std::string& file() const noexcept;
  int line() const noexcept;    // 1-based; 0 when the error concerns the whole file
  int column() const noexcept;  // 1-based; 0 unless the YAML itself is malformed
  const std::string& key_path() const noexcept;  // "" for the document root
  const std::string& message() const noexcept;   // what() without the location

 private:
  struct Details;
  std::shared_ptr<const Details> details_;  // shared: copying an exception must not throw
};

namespace detail {
struct Document;
struct Value;
}  // namespace detail

// Customisation point: specialise Decode<T> with `static T from(const Node&)`
// (and optionally `static std::string noun()`, e.g. "a 3-vector") to make
// get<T>/as<T> read your own type. The built-in scalars need no Decode.
template <class T>
struct Decode;

// A constraint checks a decoded value and describes what it accepts, given the
// type's noun: positive.describe("a number") == "a number > 0".
template <class C, class T>
concept ConstraintOn = requires(const C& c, const T& value, std::string_view noun) {
  { c(value) } -> std::convertible_to<bool>;
  { c.describe(noun) } -> std::convertible_to<std::string>;
};

namespace detail {
template <class T> struct is_sequence_type : std::false_type {};
template <class T, class A> struct is_sequence_type<std::vector<T, A>> : std::true_type {};
template <class T, std::size_t N> struct is_sequence_type<std::array<T, N>> : std::true_type {};
}  // namespace detail

// A constraint applies to T itself or, for std::vector and std::array, to each element.
template <class C, class T>
concept ConstraintFor = ConstraintOn<C, T> ||
                        (detail::is_sequence_type<T>::value && ConstraintOn<C, typename T::value_type>);

template <class E>
using Choices = std::initializer_list<std::pair<std::string_view, E>>;

// What a reader asked of one key: recorded for every typed read (as, get,
// get_or, find, whether the key is present or not), so that a test can hold
// the documentation of a configuration file against what its reader accepts.
//   {"limits.vx.accel_mps2", "a number in [0.01, 10]"}, {"wheels[].radius_m", ...}
// Sequence indexes are written [] (every element obeys the same rule).
struct Rule {
  std::string path;
  std::string expected;  // the type's noun and its constraint, as an error message would say it
};

// Every document's rules, process-wide, for tools and tests that check the
// documentation of all the files a program reads (nested ones included: a
// vehicle file named by a service's configuration). Off by default; while on,
// each document adds its rules when its last Node goes, and
// collected_rules() adds those of documents still alive.
struct FileRules {
  std::string file;  // as messages name it
  std::vector<Rule> rules;
};
void collect_rules(bool on);
// What was collected since collect_rules(true), one entry per file, then cleared.
std::vector<FileRules> collected_rules();

class Node {
 public:
  static Node load_file(const std::filesystem::path& path);
  // `name` stands for the file in messages.
  static Node parse(std::string_view yaml, std::string name);

  // Typed reads of a key of this mapping. Reading a key marks it used.
  // A constraint (positive, in_range(0, 99), ...) given to a sequence type
  // applies to each element: get<std::vector<double>>("radii_m", positive).
  template <class T> T get(std::string_view key) const;  // required
  template <class T, ConstraintFor<T> C> T get(std::string_view key, const C& constraint) const;
  template <class T> T get_or(std::string_view key, std::type_identity_t<T> fallback) const;
  template <class T, ConstraintFor<T> C>
  T get_or(std::string_view key, std::type_identity_t<T> fallback, const C& constraint) const;
  template <class T> std::optional<T> find(std::string_view key) const;
  template <class T, ConstraintFor<T> C> std::optional<T> find(std::string_view key, const C& constraint) const;

  // This node's own value.
  template <class T> T as() const;
  template <class T, ConstraintFor<T> C> T as(const C& constraint) const;

  // Enumerations spelled as strings; the error lists the allowed spellings.
  //   get_enum<Vendor>("vendor", {{"fastdds", Vendor::FastDds}, {"cyclonedds", Vendor::CycloneDds}})
  template <class E> E get_enum(std::string_view key, Choices<E> choices) const;
  template <class E>
  E get_enum_or(std::string_view key, std::type_identity_t<E> fallback, Choices<E> choices) const;
  template <class E> E as_enum(Choices<E> choices) const;

  Node at(std::string_view key) const;                     // required child
  std::optional<Node> child(std::string_view key) const;  // optional child
  // Whether the key exists. Does not count as reading it (check_all_used).
  bool has(std::string_view key) const;

  bool is_map() const;
  bool is_sequence() const;
  bool is_scalar() const;
  bool is_null() const;  // `key:`, `key: ~`, `key: null`

  std::vector<Node> items() const;                              // sequence elements: path a.b[2]
  std::vector<std::pair<std::string, Node>> entries() const;  // mapping entries in file order, all marked used

  // Throws naming the first key below this node (depth first, file order) that
  // nobody read, with a "did you mean" suggestion from the keys that were asked
  // for. Call it once the consumer has read its whole section.
  void check_all_used() const;
  // Marks this subtree read: for a section that another component validates.
  void mark_used() const;

  // Every rule the readers of this document have asked for so far, in the
  // order first asked, each (path, expected) once. For documentation checks.
  std::vector<Rule> rules() const;

  const std::string& file() const;
  int line() const;                  // 1-based
  const std::string& path() const;  // "services.fuzzy_pid.rate_hz", "wheels[2]"; "" at the root
  std::string where() const;         // "file:line", for the caller's own messages

  // For the caller's own validation: throw an Error located at this node.
  [[noreturn]] void fail(std::string_view message) const;
  // ... with the message "expected <what>, got <this node's value>".
  [[noreturn]] void fail_expected(std::string_view what) const;

 private:
  Node(std::shared_ptr<detail::Document> doc, detail::Value* value, std::string path);

  // Defined in node.cpp for the built-in scalar types only.
  template <class T> T scalar(std::string_view expected, bool allow_nonfinite) const;
  std::size_t choose(const std::vector<std::string_view>& names) const;
  detail::Value* lookup(std::string_view key, bool mark_used) const;
  // Records a rule for this node's path (key empty) or for a child key.
  void record(std::string_view key, std::string expected) const;
  // The rules of a read of key `key` that is absent (get_or, find), so that
  // defaults are documented as much as the values a file states.
  template <class T> void record_absent(std::string_view key) const;
  template <class T, class C> void record_absent(std::string_view key, const C& constraint) const;

  std::shared_ptr<detail::Document> doc_;
  detail::Value* value_;  // owned by doc_
  std::string path_;
};

// ---- constraints ----------------------------------------------------------

namespace detail {
std::string format_number(long long v);
std::string format_number(unsigned long long v);
std::string format_number(double v);

template <class T>
std::string format_number(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    return format_number(static_cast<double>(v));
  } else if constexpr (std::is_signed_v<T>) {
    return format_number(static_cast<long long>(v));
  } else {
    return format_number(static_cast<unsigned long long>(v));
  }
}

// Mixed signed/unsigned comparison without surprises (in_range(0, 99) on a uint8_t).
template <class A, class B>
constexpr bool less(A a, B b) {
  if constexpr (std::is_integral_v<A> && std::is_integral_v<B>) {
    return std::cmp_less(a, b);
  } else {
    return a < b;
  }
}

template <class T>
concept Number = std::is_arithmetic_v<T> && !std::same_as<T, bool>;
}  // namespace detail

struct Positive {
  template <detail::Number T> bool operator()(T v) const { return v > T{0}; }
  std::string describe(std::string_view noun) const { return std::string(noun) + " > 0"; }
};
inline constexpr Positive positive{};

struct NonNegative {
  template <detail::Number T> bool operator()(T v) const { return !(v < T{0}); }
  std::string describe(std::string_view noun) const { return std::string(noun) + " >= 0"; }
};
inline constexpr NonNegative non_negative{};

// Inclusive on both ends.
template <detail::Number N>
struct InRange {
  N lo, hi;
  template <detail::Number T> bool operator()(T v) const {
    return !detail::less(v, lo) && !detail::less(hi, v);
  }
  std::string describe(std::string_view noun) const {
    return std::string(noun) + " in [" + detail::format_number(lo) + ", " + detail::format_number(hi) + "]";
  }
};
template <detail::Number N>
InRange<N> in_range(N lo, N hi) { return {lo, hi}; }

// A quantity whose sign is a direction but whose size must be plausible: a
// scale of -0.1 rpm per count is as valid as +0.1, zero and 1e300 are not.
// Inclusive on both ends, 0 < lo <= hi.
struct MagnitudeInRange {
  double lo, hi;
  template <detail::Number T> bool operator()(T v) const {
    const double m = v < T{0} ? -static_cast<double>(v) : static_cast<double>(v);
    return !(m < lo) && !(hi < m);
  }
  std::string describe(std::string_view noun) const {
    return std::string(noun) + " with magnitude in [" + detail::format_number(lo) + ", " + detail::format_number(hi) +
           "]";
  }
};
inline MagnitudeInRange magnitude_in_range(double lo, double hi) { return {lo, hi}; }

// A range, or .inf for "no limit" (a rate limit that is off). NaN and -.inf
// are refused like any out-of-range number.
template <std::floating_point N>
struct InRangeOrInf {
  static constexpr bool allows_nonfinite = true;
  N lo, hi;
  template <std::floating_point T> bool operator()(T v) const {
    return v == std::numeric_limits<T>::infinity() || (v >= lo && v <= hi);  // NaN: neither
  }
  std::string describe(std::string_view noun) const {
    return std::string(noun) + " in [" + detail::format_number(lo) + ", " + detail::format_number(hi) + "] or .inf";
  }
};
template <std::floating_point N>
InRangeOrInf<N> in_range_or_inf(N lo, N hi) { return {lo, hi}; }

template <class V>
struct OneOf {
  std::vector<V> allowed;
  template <class T> requires(std::equality_comparable_with<T, V> || (detail::Number<T> && detail::Number<V>))
  bool operator()(const T& v) const {
    for (const auto& a : allowed) {
      if constexpr (std::is_integral_v<T> && std::is_integral_v<V>) {
        if (std::cmp_equal(v, a)) return true;
      } else if (v == a) {
        return true;
      }
    }
    return false;
  }
  std::string describe(std::string_view) const {
    std::string s = "one of ";
    for (std::size_t i = 0; i < allowed.size(); ++i) {
      if (i > 0) s += ", ";
      if constexpr (std::is_same_v<V, std::string>) {
        s += "'" + allowed[i] + "'";
      } else {
        s += detail::format_number(allowed[i]);
      }
    }
    return s;
  }
};
template <detail::Number V>
OneOf<V> one_of(std::initializer_list<V> allowed) { return {std::vector<V>(allowed)}; }
inline OneOf<std::string> one_of(std::initializer_list<std::string_view> allowed) {
  return {std::vector<std::string>(allowed.begin(), allowed.end())};
}

// A rule of your own: satisfies("a power of two", is_pow2) reads
// "expected an integer (a power of two), got '3'".
template <class F>
struct Satisfies {
  std::string text;
  F test;
  template <class T> requires std::predicate<const F&, const T&>
  bool operator()(const T& v) const { return test(v); }
  std::string describe(std::string_view noun) const { return std::string(noun) + " (" + text + ")"; }
};
template <class F>
Satisfies<F> satisfies(std::string text, F test) { return {std::move(text), std::move(test)}; }

// Lets .inf and .nan through for a float that may legitimately carry them
// ("no limit"); everything else rejects them before they reach a motor.
struct AllowNonFinite {
  static constexpr bool allows_nonfinite = true;
  template <std::floating_point T> bool operator()(T) const { return true; }
  std::string describe(std::string_view noun) const { return std::string(noun); }
};
inline constexpr AllowNonFinite allow_nonfinite{};

}  // namespace chassis::config

#include "chassis/config/detail/node_impl.hpp"  // IWYU pragma: export
