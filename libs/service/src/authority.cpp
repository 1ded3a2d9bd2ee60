#include "chassis/service/authority.hpp"

#include <cctype>
#include <cstdlib>
#include <stdexcept>

namespace chassis::service {
namespace {

// SampleInfo carries the writer's authenticated identity once libs/dds
// provides it (DDS Security); until then, and without security, none.
template <class Info>
std::string identity_of(const Info& info) {
  if constexpr (requires { info.writer_identity; }) {
    return std::string(info.writer_identity);
  } else {
    return {};
  }
}

bool valid_entry(std::string_view e) {
  if (e.empty() || e.front() == '@' || e.back() == '@') return false;
  int ats = 0;
  for (char c : e) {
    if (c == '@') {
      ++ats;
    } else if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      return false;
    }
  }
  return ats <= 1;
}

}  // namespace

Operators::Operators(std::vector<std::string> entries, bool secured) : entries_(std::move(entries)), secured_(secured) {
  for (const auto& e : entries_) {
    if (!valid_entry(e)) {
      throw std::invalid_argument("operator '" + e + "': expected <service>@<host> or <service> (letters, digits, _ - .)");
    }
  }
}

Operators Operators::from_environment(bool secured) {
  const char* v = std::getenv("CHASSIS_OPERATORS");
  std::vector<std::string> entries;
  if (v != nullptr) {
    std::string_view s(v);
    while (!s.empty()) {
      const auto comma = s.find(',');
      std::string_view e = s.substr(0, comma);
      while (!e.empty() && e.front() == ' ') e.remove_prefix(1);
      while (!e.empty() && e.back() == ' ') e.remove_suffix(1);
      if (!e.empty()) entries.emplace_back(e);
      if (comma == std::string_view::npos) break;
      s.remove_prefix(comma + 1);
    }
  }
  if (entries.empty()) entries.emplace_back("teleop");
  try {
    return Operators(std::move(entries), secured);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("CHASSIS_OPERATORS: ") + e.what());
  }
}

bool Operators::names(std::string_view source) const {
  const auto at = source.find('@');
  const std::string_view service = source.substr(0, at);
  for (const auto& e : entries_) {
    if (e.find('@') == std::string::npos ? e == service : e == source) return true;
  }
  return false;
}

bool Operators::admits(const msg::MessageHeader& header, const dds::SampleInfo& info, std::string* why) const {
  const std::string source = header.source.str();
  const std::string identity = identity_of(info);
  if (!identity.empty()) {
    if (identity != source) {
      if (why != nullptr) *why = "writer authenticated as '" + identity + "' claims to be '" + source + "'";
      return false;
    }
    if (!names(identity)) {
      if (why != nullptr) *why = "'" + identity + "' (authenticated) is not an operator (" + describe() + ")";
      return false;
    }
    return true;
  }
  if (secured_) {
    if (why != nullptr) {
      *why = "writer claiming to be '" + source +
             "' has no authenticated identity (no peer of the deployment's keystore) under DDS Security";
    }
    return false;
  }
  if (!names(source)) {
    if (why != nullptr) *why = "'" + source + "' is not an operator (" + describe() + ")";
    return false;
  }
  return true;
}

std::string Operators::describe() const {
  std::string s;
  for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + e;
  return s;
}

std::string writer_identity(const dds::SampleInfo& info) { return identity_of(info); }

ResetButton::Edge ResetButton::on_input(const msg::OperatorInput& in, const dds::SampleInfo& info, std::string* why) {
  std::lock_guard lock(mutex_);
  if (held_.size() > 256) {
    // Many writers, most of them no operator's: forget theirs.
    std::erase_if(held_, [&](const auto& kv) { return !operators_.names(kv.first); });
  }
  const std::string identity = identity_of(info);
  bool& held = held_[identity.empty() ? in.header.source.str() : identity];
  const bool rising = in.reset && !held;
  held = in.reset;
  if (!rising) return Edge::None;
  return operators_.admits(in.header, info, why) ? Edge::Reset : Edge::Refused;
}

}  // namespace chassis::service
