#include "publish.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>
#include <type_traits>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::bridge {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& what) { throw protocol::Error(what); }

template <class T>
void read_value(const json& v, T& out, const std::string& path);

// The fields of `m` present in `j`; a key that is no field is an error.
// `skip` names a field left as it is (the header, the bridge's to stamp).
template <class T>
void read_struct(const json& j, T& m, const std::string& path, std::string_view skip = {}) {
  if (!j.is_object()) fail((path.empty() ? std::string(msg::TypeTraits<T>::name) : path) + ": expected an object");
  std::size_t known = 0;
  msg::visit_fields(m, [&](std::string_view name, auto& field) {
    const auto it = j.find(name);
    if (it == j.end()) return;
    ++known;
    if (name != skip) read_value(*it, field, path.empty() ? std::string(name) : path + "." + std::string(name));
  });
  if (known == j.size()) return;
  for (const auto& item : j.items()) {
    // A named copy, not a structured binding: clang before 16 refuses a lambda that captures a binding.
    const std::string& key = item.key();
    bool is_field = false;
    msg::visit_fields(m, [&](std::string_view name, auto&) { is_field = is_field || name == key; });
    if (!is_field) fail((path.empty() ? "" : path + ": ") + "'" + key.substr(0, 64) + "' is not a field of " + std::string(msg::TypeTraits<T>::name));
  }
}

template <class T>
void read_value(const json& v, T& out, const std::string& path) {
  if constexpr (msg::is_string_v<T>) {
    if (!v.is_string()) fail(path + ": expected a string");
    const auto& s = v.get_ref<const std::string&>();
    if (s.size() > T::capacity) fail(path + ": longer than " + std::to_string(T::capacity) + " characters");
    out = s;
  } else if constexpr (msg::is_array_v<T>) {
    if (!v.is_array() || v.size() != out.size()) fail(path + ": expected an array of " + std::to_string(out.size()));
    for (std::size_t i = 0; i < out.size(); ++i) read_value(v[i], out[i], path + "[" + std::to_string(i) + "]");
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) fail(path + ": expected true or false");
    out = v.get<bool>();
  } else if constexpr (std::is_enum_v<T>) {
    constexpr auto count = msg::EnumTraits<T>::count;
    if (v.is_string()) {
      for (std::int32_t i = 0; i < count; ++i) {
        if (to_string(static_cast<T>(i)) == v.get_ref<const std::string&>()) {
          out = static_cast<T>(i);
          return;
        }
      }
      fail(path + ": '" + v.get<std::string>().substr(0, 64) + "' is not one of its values");
    }
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() >= count) {
      fail(path + ": expected a value name or 0.." + std::to_string(count - 1));
    }
    out = static_cast<T>(v.get<std::int64_t>());
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) fail(path + ": expected a number");
    out = v.get<T>();
  } else if constexpr (std::is_integral_v<T>) {
    const bool fits = v.is_number_unsigned()  ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                      : v.is_number_integer() ? v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                                    (v.get<std::int64_t>() < 0 || static_cast<std::uint64_t>(v.get<std::int64_t>()) <=
                                                                                      static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
                                              : false;
    if (!fits) {
      fail(path + ": expected an integer " + std::to_string(std::numeric_limits<T>::min()) + ".." +
           std::to_string(std::numeric_limits<T>::max()));
    }
    out = v.is_number_unsigned() ? static_cast<T>(v.get<std::uint64_t>()) : static_cast<T>(v.get<std::int64_t>());
  } else {
    read_struct(v, out, path);
  }
}

}  // namespace

std::optional<std::string> refuse_client_channel(const protocol::ClientChannel& c, bool publish_enabled) {
  if (!publish_enabled) {
    return "client publish is off on this bridge (its configuration's client_publish is false): '" + c.topic +
           "' refused";
  }
  if (c.topic != topics::operator_input.name) {
    return "only '" + std::string(topics::operator_input.name) + "' may be published through this bridge, not '" +
           c.topic + "'";
  }
  if (std::find(std::begin(kPublishEncodings), std::end(kPublishEncodings), c.encoding) == std::end(kPublishEncodings)) {
    return "'" + c.topic + "': encoding '" + c.encoding + "' not accepted (cdr or json)";
  }
  const auto type = msg::TypeTraits<msg::OperatorInput>::name;
  if (!c.schema_name.empty() && c.schema_name != type) {
    return "'" + c.topic + "' carries " + std::string(type) + ", not '" + c.schema_name + "'";
  }
  return std::nullopt;
}

msg::OperatorInput decode_operator_input(std::string_view encoding, std::span<const std::uint8_t> payload) {
  msg::OperatorInput in{};
  if (encoding == "cdr") {
    auto decoded = dds::deserialize<msg::OperatorInput>(payload);
    if (!decoded) fail("OperatorInput: not a valid CDR sample (" + std::to_string(payload.size()) + " bytes)");
    in = *decoded;
  } else if (encoding == "json") {
    const json j = json::parse(payload.begin(), payload.end(), nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) fail("OperatorInput: not JSON");
    read_struct(j, in, "", "header");
  } else {
    fail("encoding '" + std::string(encoding) + "' not accepted (cdr or json)");
  }
  in.header = {};
  return in;
}

msg::OperatorInput released_input() {
  msg::OperatorInput in{};
  in.input = msg::InputSource::None;
  in.mode = msg::DriveMode::Idle;
  return in;
}

bool RateLimit::allow(std::int64_t mono_ns) {
  if (last_ns_ != 0) tokens_ = std::min(burst_, tokens_ + static_cast<double>(mono_ns - last_ns_) * 1e-9 * rate_);
  last_ns_ = mono_ns;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

}  // namespace chassis::bridge
