#include "chassis/can/frame.hpp"

#include <algorithm>
#include <cstdio>

namespace chassis::can {

Frame Frame::standard(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  return standard(id, std::span<const std::uint8_t>(bytes.begin(), bytes.size()));
}

Frame Frame::standard(std::uint32_t id, std::span<const std::uint8_t> bytes) {
  Frame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(std::min<std::size_t>(bytes.size(), kMaxDlc));
  std::copy_n(bytes.begin(), f.dlc, f.data.begin());
  return f;
}

std::optional<std::string> invalid_reason(const Frame& f) {
  char buf[96];
  if (f.dlc > kMaxDlc) {
    std::snprintf(buf, sizeof buf, "dlc %u exceeds 8 (classic CAN)", f.dlc);
    return std::string(buf);
  }
  if (f.error) return std::string("error frames are reported by the controller, not sent");
  const std::uint32_t max = f.extended ? kMaxExtendedId : kMaxStandardId;
  if (f.id > max) {
    std::snprintf(buf, sizeof buf, "identifier 0x%X does not fit in %d bits", f.id, f.extended ? 29 : 11);
    return std::string(buf);
  }
  return std::nullopt;
}

namespace {
// v in upper-case hex, at least `width` digits (printf's "%0*X").
void append_hex(std::string& s, std::uint32_t v, int width) {
  char digits[8];
  int n = 0;
  do {
    digits[n++] = "0123456789ABCDEF"[v & 0xF];
    v >>= 4;
  } while (v != 0);
  for (int i = n; i < width; ++i) s += '0';
  while (n > 0) s += digits[--n];
}
}  // namespace

// Without snprintf: this runs for every frame a log line or a trace shows
// and for every frame the CAN fuzzer feeds (tests/fuzz/frame_fuzz.cpp), where
// its nine snprintf calls were 60 % of the target's instructions.
std::string to_string(const Frame& f) {
  std::string s;
  s.reserve(8 + 1 + 2 * kMaxDlc);
  if (f.error) {
    append_hex(s, f.id | 0x20000000u, 8);
  } else if (f.extended) {
    append_hex(s, f.id, 8);
  } else {
    append_hex(s, f.id, 3);
  }
  s += '#';
  if (f.remote) {
    s += 'R';
    if (f.dlc > 0) s += std::to_string(f.dlc);
    return s;
  }
  for (const auto b : f.payload()) append_hex(s, b, 2);
  return s;
}

namespace {
int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

std::optional<Frame> parse_frame(std::string_view text) {
  const auto hash = text.find('#');
  if (hash == std::string_view::npos || hash == 0) return std::nullopt;
  const auto id_text = text.substr(0, hash);
  // candump/cansend: 3 hex digits = standard, 8 = extended (or error flag).
  if (id_text.size() != 3 && id_text.size() != 8) return std::nullopt;
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int d = hex_digit(c);
    if (d < 0) return std::nullopt;
    id = id << 4 | static_cast<std::uint32_t>(d);
  }
  Frame f;
  if (id_text.size() == 8) {
    if ((id & 0x20000000u) != 0) {
      f.error = true;
      f.id = id & kMaxExtendedId;
    } else if ((id & 0xC0000000u) != 0) {
      return std::nullopt;
    } else {
      f.extended = true;
      f.id = id;
    }
  } else {
    if (id > kMaxStandardId) return std::nullopt;
    f.id = id;
  }
  auto data = text.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.remote = true;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') {
      f.dlc = static_cast<std::uint8_t>(data[1] - '0');
    } else if (data.size() != 1) {
      return std::nullopt;
    }
    return f;
  }
  if (data.size() % 2 != 0 || data.size() > 16) return std::nullopt;
  for (std::size_t i = 0; i < data.size(); i += 2) {
    const int hi = hex_digit(data[i]);
    const int lo = hex_digit(data[i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    f.data[i / 2] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  f.dlc = static_cast<std::uint8_t>(data.size() / 2);
  return f;
}

}  // namespace chassis::can
