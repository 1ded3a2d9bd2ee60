// Vocabulary the generated message types (chassis/msg/types.hpp) are built from.
// Nothing here knows about a DDS vendor.
#pragma once

#include <algorithm>
#include <array>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace chassis::msg {

// IDL `string<N>`: at most N characters, stored inline so that a message is a
// plain value (copying one never allocates — the real-time loop relies on it).
// Assigning a longer string truncates it to N characters.
template <std::size_t N>
class String {
 public:
  static constexpr std::size_t capacity = N;

  constexpr String() = default;
  String(std::string_view s) { assign(s); }  // NOLINT(google-explicit-constructor): a string is a string
  String(const char* s) { assign(s == nullptr ? std::string_view{} : std::string_view{s}); }

  String& operator=(std::string_view s) {
    assign(s);
    return *this;
  }
  String& operator=(const char* s) {
    assign(s == nullptr ? std::string_view{} : std::string_view{s});
    return *this;
  }

  void assign(std::string_view s) {
    size_ = std::min(s.size(), N);
    std::memcpy(data_.data(), s.data(), size_);
    std::fill(data_.begin() + static_cast<std::ptrdiff_t>(size_), data_.end(), '\0');
  }

  [[nodiscard]] std::string_view view() const { return {data_.data(), size_}; }
  [[nodiscard]] std::string str() const { return std::string(view()); }
  [[nodiscard]] const char* c_str() const { return data_.data(); }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  operator std::string_view() const { return view(); }  // NOLINT(google-explicit-constructor)

  friend bool operator==(const String& a, const String& b) { return a.view() == b.view(); }
  friend bool operator==(const String& a, std::string_view b) { return a.view() == b; }
  friend bool operator==(const String& a, const char* b) { return a.view() == std::string_view(b); }

 private:
  std::array<char, N + 1> data_{};  // always NUL-terminated
  std::size_t size_ = 0;
};

// For code that walks a message's fields with visit_fields (printers, CSV
// export, test patterns): a field is a string (bounded String<N> in the
// stack's own types, std::string in ROS types; both convert to
// std::string_view), a fixed array, a sequence (std::vector, ROS types only),
// a nested struct (visit it too), an enum or a number.
template <class T>
inline constexpr bool is_string_v = false;
template <std::size_t N>
inline constexpr bool is_string_v<String<N>> = true;
template <>
inline constexpr bool is_string_v<std::string> = true;
template <class T>
inline constexpr bool is_array_v = false;
template <class T, std::size_t N>
inline constexpr bool is_array_v<std::array<T, N>> = true;
template <class T>
inline constexpr bool is_sequence_v = false;
template <class T, class A>
inline constexpr bool is_sequence_v<std::vector<T, A>> = true;

// Filled in by the generator for every IDL struct.
template <class T>
struct TypeTraits;

// Filled in by the generator for every IDL enum: `count` values 0..count-1.
template <class E>
struct EnumTraits;

template <class T>
concept TopicType = requires {
  { TypeTraits<T>::is_topic } -> std::convertible_to<bool>;
  requires TypeTraits<T>::is_topic;
};

}  // namespace chassis::msg
