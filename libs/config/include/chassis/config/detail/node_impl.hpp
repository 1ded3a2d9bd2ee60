// Template definitions for config.hpp; include that header, not this one.
#pragma once

#include <array>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "chassis/config/config.hpp"

namespace chassis::config {

namespace detail {
template <class T>
inline constexpr bool is_integer = std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                                   !std::is_same_v<T, char> && !std::is_same_v<T, wchar_t> &&
                                   !std::is_same_v<T, char8_t> && !std::is_same_v<T, char16_t> &&
                                   !std::is_same_v<T, char32_t>;

template <class T>
inline constexpr bool is_builtin_scalar = std::is_same_v<T, bool> || is_integer<T> ||
                                          std::is_floating_point_v<T> || std::is_same_v<T, std::string>;

template <class T>
std::string noun() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (is_integer<T>) {
    return "an integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "a string";
  } else if constexpr (requires { { Decode<T>::noun() } -> std::convertible_to<std::string>; }) {
    return Decode<T>::noun();
  } else {
    return "a valid value";
  }
}

template <class C>
constexpr bool allows_nonfinite() {
  if constexpr (requires { C::allows_nonfinite; }) {
    return C::allows_nonfinite;
  } else {
    return false;
  }
}

}  // namespace detail

template <class T, class A>
struct Decode<std::vector<T, A>> {
  static std::string noun() { return "a sequence"; }
  template <class ReadItem>
  static std::vector<T, A> from_items(const Node& node, ReadItem read) {
    const std::vector<Node> items = node.items();
    std::vector<T, A> out;
    out.reserve(items.size());
    for (const Node& item : items) out.push_back(read(item));
    return out;
  }
  static std::vector<T, A> from(const Node& node) {
    return from_items(node, [](const Node& item) { return item.as<T>(); });
  }
};

// Exact length: a wheel list with three entries on a four-wheel chassis is an error.
template <class T, std::size_t N>
struct Decode<std::array<T, N>> {
  static std::string noun() { return "a sequence of " + std::to_string(N) + " elements"; }
  template <class ReadItem>
  static std::array<T, N> from_items(const Node& node, ReadItem read) {
    const std::vector<Node> items = node.items();
    if (items.size() != N) node.fail_expected(noun());
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = read(items[i]);
    return out;
  }
  static std::array<T, N> from(const Node& node) {
    return from_items(node, [](const Node& item) { return item.as<T>(); });
  }
};

template <class T>
T Node::as() const {
  static_assert(!std::is_same_v<T, char>, "char is ambiguous: read an int8_t/uint8_t or a std::string");
  record({}, detail::noun<T>());
  if constexpr (detail::is_builtin_scalar<T>) {
    return scalar<T>(detail::noun<T>(), false);
  } else {
    return Decode<T>::from(*this);
  }
}

template <class T, ConstraintFor<T> C>
T Node::as(const C& constraint) const {
  if constexpr (ConstraintOn<C, T>) {
    const std::string expected = constraint.describe(detail::noun<T>());
    record({}, expected);
    T value = [&] {
      if constexpr (detail::is_builtin_scalar<T>) {
        return scalar<T>(expected, detail::allows_nonfinite<C>());
      } else {
        return as<T>();
      }
    }();
    if (!constraint(std::as_const(value))) fail_expected(expected);
    return value;
  } else {
    record({}, detail::noun<T>());
    return Decode<T>::from_items(*this, [&](const Node& item) {
      return item.as<typename T::value_type>(constraint);
    });
  }
}

template <class T>
void Node::record_absent(std::string_view key) const {
  record(key, detail::noun<T>());
}

template <class T, class C>
void Node::record_absent(std::string_view key, const C& constraint) const {
  if constexpr (ConstraintOn<C, T>) {
    record(key, constraint.describe(detail::noun<T>()));
  } else {
    record(key, detail::noun<T>());
    record(std::string(key) + "[]", constraint.describe(detail::noun<typename T::value_type>()));
  }
}

template <class T>
T Node::get(std::string_view key) const {
  return at(key).as<T>();
}

template <class T, ConstraintFor<T> C>
T Node::get(std::string_view key, const C& constraint) const {
  return at(key).as<T>(constraint);
}

template <class T>
T Node::get_or(std::string_view key, std::type_identity_t<T> fallback) const {
  if (auto node = child(key)) return node->as<T>();
  record_absent<T>(key);
  return fallback;
}

template <class T, ConstraintFor<T> C>
T Node::get_or(std::string_view key, std::type_identity_t<T> fallback, const C& constraint) const {
  if (auto node = child(key)) return node->as<T>(constraint);
  record_absent<T>(key, constraint);
  return fallback;
}

template <class T>
std::optional<T> Node::find(std::string_view key) const {
  if (auto node = child(key)) return node->as<T>();
  record_absent<T>(key);
  return std::nullopt;
}

template <class T, ConstraintFor<T> C>
std::optional<T> Node::find(std::string_view key, const C& constraint) const {
  if (auto node = child(key)) return node->as<T>(constraint);
  record_absent<T>(key, constraint);
  return std::nullopt;
}

template <class E>
E Node::as_enum(Choices<E> choices) const {
  std::vector<std::string_view> names;
  names.reserve(choices.size());
  for (const auto& choice : choices) names.push_back(choice.first);
  return choices.begin()[choose(names)].second;
}

template <class E>
E Node::get_enum(std::string_view key, Choices<E> choices) const {
  return at(key).as_enum(choices);
}

template <class E>
E Node::get_enum_or(std::string_view key, std::type_identity_t<E> fallback, Choices<E> choices) const {
  if (auto node = child(key)) return node->as_enum(choices);
  return fallback;
}

}  // namespace chassis::config
