// Deterministic test patterns for any message type: every field gets a value
// derived from (seed, field position), cycling through the extremes a wire
// format gets wrong first — type limits, negative numbers, -0.0, denormals,
// infinities, empty and full-length strings. Never NaN, so == can check them.
#pragma once

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "chassis/msg/types.hpp"

namespace chassis::testing {

namespace detail {

inline std::uint64_t mix(std::uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Filler {
  std::uint64_t seed;
  std::uint64_t k = 0;

  template <class T>
  void operator()(std::string_view, T& v) {
    fill(v);
  }

  template <class T>
  void fill(T& v) {
    const std::uint64_t r = mix(seed * 1000003ULL + k++);
    if constexpr (std::is_same_v<T, bool>) {
      v = (r & 1) != 0;
    } else if constexpr (std::is_enum_v<T>) {
      v = static_cast<T>(r % static_cast<std::uint64_t>(msg::EnumTraits<T>::count));
    } else if constexpr (std::is_integral_v<T>) {
      using L = std::numeric_limits<T>;
      const T choices[] = {L::min(), L::max(), static_cast<T>(0), static_cast<T>(1), static_cast<T>(r),
                           static_cast<T>(L::is_signed ? -1 : 7)};
      v = choices[r % 6];
    } else if constexpr (std::is_floating_point_v<T>) {
      using L = std::numeric_limits<T>;
      const T choices[] = {L::lowest(),  L::max(), L::denorm_min(), static_cast<T>(-0.0), static_cast<T>(-123.456),
                           L::infinity(), -L::infinity(), static_cast<T>(static_cast<double>(r % 100000) / 7.0)};
      v = choices[r % 8];
    } else if constexpr (msg::is_string_v<T>) {
      std::size_t n = 0;
      if constexpr (requires { T::capacity; }) {
        n = (r % 3 == 0) ? T::capacity : r % (T::capacity + 1);
      } else {
        n = (r % 3 == 0) ? 0 : r % 300;  // unbounded: empty, or up to 299 characters
      }
      std::string s;
      for (std::size_t i = 0; i < n; ++i) s += static_cast<char>('!' + (r + i * 7) % 94);  // printable ASCII
      v = s;
    } else if constexpr (msg::is_array_v<T>) {
      for (auto& e : v) fill(e);
    } else if constexpr (msg::is_sequence_v<T>) {
      v.resize(r % 4);  // empty sequences included
      for (std::size_t i = 0; i < v.size(); ++i) {
        typename T::value_type e{};  // by value: std::vector<bool> has no element references
        fill(e);
        v[i] = e;
      }
    } else {
      msg::visit_fields(v, *this);
    }
  }
};

struct Printer {
  std::ostringstream& out;
  std::string prefix;

  template <class T>
  void operator()(std::string_view name, const T& v) {
    print(prefix + std::string(name), v);
  }

  template <class T>
  void print(const std::string& path, const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      out << path << '=' << (v ? "true" : "false") << '\n';
    } else if constexpr (std::is_enum_v<T>) {
      out << path << '=' << static_cast<std::int64_t>(v) << '\n';
    } else if constexpr (std::is_integral_v<T>) {
      out << path << '=' << +v << '\n';
    } else if constexpr (std::is_floating_point_v<T>) {
      out.precision(17);
      out << path << '=' << v << '\n';
    } else if constexpr (msg::is_string_v<T>) {
      out << path << "=\"" << std::string_view(v) << "\"\n";
    } else if constexpr (msg::is_sequence_v<T>) {
      out << path << ".size=" << v.size() << '\n';
      for (std::size_t i = 0; i < v.size(); ++i) {
        const typename T::value_type e = v[i];  // std::vector<bool> has no element references
        print(path + "[" + std::to_string(i) + "]", e);
      }
    } else if constexpr (msg::is_array_v<T>) {
      for (std::size_t i = 0; i < v.size(); ++i) print(path + "[" + std::to_string(i) + "]", v[i]);
    } else {
      Printer inner{out, path + "."};
      msg::visit_fields(v, inner);
    }
  }
};

}  // namespace detail

template <class T>
T pattern(std::uint64_t seed) {
  T msg{};
  detail::Filler f{seed};
  msg::visit_fields(msg, f);
  return msg;
}

// One "path=value" line per leaf field, for readable mismatch reports.
template <class T>
std::string dump(const T& msg) {
  std::ostringstream o;
  detail::Printer p{o, ""};
  msg::visit_fields(msg, p);
  return o.str();
}

// The lines of `a` that differ from `b`'s.
template <class T>
std::string diff(const T& expected, const T& actual) {
  std::istringstream e(dump(expected)), a(dump(actual));
  std::string le, la, out;
  while (std::getline(e, le) && std::getline(a, la)) {
    if (le != la) out += "  expected " + le + "\n  actual   " + la + "\n";
  }
  return out;
}

}  // namespace chassis::testing
