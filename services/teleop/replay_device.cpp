// Recorded event streams (evemu format) standing in for a device.
#include <linux/input.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "chassis/core/units.hpp"

#include "event_device.hpp"

namespace chassis::teleop {
namespace {

struct TimedEvent {
  std::int64_t t_ns;  // from the recording's first event
  InputEvent event;
};

struct Recording {
  std::string file;
  std::string name;
  std::map<std::uint16_t, AbsInfo> abs;
  std::set<std::pair<std::uint16_t, std::uint16_t>> codes;  // (type, code) the device has
  std::vector<TimedEvent> events;
};

std::uint32_t parse_hex(const std::string& s, const std::string& where) {
  std::size_t used = 0;
  unsigned long v = 0;
  try {
    v = std::stoul(s, &used, 16);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || v > 0xffff) throw std::runtime_error(where + ": expected a hexadecimal code, got '" + s + "'");
  return static_cast<std::uint32_t>(v);
}

Recording parse(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open the recording");
  Recording r;
  r.file = file;
  std::map<std::uint16_t, std::vector<std::uint8_t>> bits;  // B: lines, per type, in order
  bool have_bits = false;
  std::string line;
  int lineno = 0;
  double t0 = std::nan("");
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = file + ":" + std::to_string(lineno);
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag)) continue;
    if (tag == "N:") {
      std::getline(ls >> std::ws, r.name);
      while (!r.name.empty() && (r.name.back() == ' ' || r.name.back() == '\r')) r.name.pop_back();
    } else if (tag == "I:" || tag == "P:" || tag == "L:" || tag == "S:") {
      // bus/vendor/product, properties, LEDs, switches: not used here
    } else if (tag == "B:") {
      std::string type_hex, byte_hex;
      if (!(ls >> type_hex)) throw std::runtime_error(where + ": B: needs a type and bytes");
      const auto type = static_cast<std::uint16_t>(parse_hex(type_hex, where));
      while (ls >> byte_hex) bits[type].push_back(static_cast<std::uint8_t>(parse_hex(byte_hex, where)));
      have_bits = true;
    } else if (tag == "A:") {
      std::string code_hex;
      AbsInfo a;
      if (!(ls >> code_hex >> a.minimum >> a.maximum >> a.fuzz >> a.flat)) {
        throw std::runtime_error(where + ": expected 'A: <code hex> <min> <max> <fuzz> <flat> [<resolution>]'");
      }
      if (a.maximum <= a.minimum) throw std::runtime_error(where + ": the axis's maximum must exceed its minimum");
      const auto code = static_cast<std::uint16_t>(parse_hex(code_hex, where));
      r.abs[code] = a;
      r.codes.insert({EV_ABS, code});
    } else if (tag == "E:") {
      double t = 0;
      std::string type_hex, code_hex;
      long long value = 0;
      if (!(ls >> t >> type_hex >> code_hex >> value)) {
        throw std::runtime_error(where + ": expected 'E: <seconds> <type hex> <code hex> <value>'");
      }
      if (std::isnan(t0)) t0 = t;
      if (t < t0 || (!r.events.empty() && static_cast<std::int64_t>(std::llround((t - t0) * 1e9)) < r.events.back().t_ns)) {
        throw std::runtime_error(where + ": events must be in time order");
      }
      InputEvent e{static_cast<std::uint16_t>(parse_hex(type_hex, where)),
                   static_cast<std::uint16_t>(parse_hex(code_hex, where)), static_cast<std::int32_t>(value)};
      if (e.type == EV_ABS && !r.abs.count(e.code)) {
        throw std::runtime_error(where + ": event on absolute axis " + event_code_name(EV_ABS, e.code) +
                                 " without an 'A:' line for it");
      }
      r.events.push_back({static_cast<std::int64_t>(std::llround((t - t0) * 1e9)), e});
      if (e.type != EV_SYN) r.codes.insert({e.type, e.code});
    } else {
      throw std::runtime_error(where + ": unknown line '" + tag + "' (evemu lines are N: I: P: B: A: L: S: E:)");
    }
  }
  if (have_bits) {
    // evemu-record's capability bitmaps: bit n of a type's bytes = code n.
    for (const auto& [type, bytes] : bits) {
      for (std::size_t i = 0; i < bytes.size(); ++i) {
        for (int b = 0; b < 8; ++b) {
          if ((bytes[i] >> b) & 1) r.codes.insert({type, static_cast<std::uint16_t>(i * 8 + static_cast<std::size_t>(b))});
        }
      }
    }
  }
  if (r.events.empty()) throw std::runtime_error(file + ": the recording has no events ('E:' lines)");
  if (r.name.empty()) r.name = "replay";
  return r;
}

class ReplayDevice final : public EventDevice {
 public:
  ReplayDevice(std::vector<Recording> recordings, std::int64_t gap_ns) : recordings_(std::move(recordings)), gap_ns_(gap_ns) {}

  bool connect(std::int64_t now_ns) override {
    if (connected_) return true;
    if (next_ >= recordings_.size()) return false;  // played them all: gone for good
    if (available_ns_ != 0 && now_ns < available_ns_) return false;
    connected_ = true;
    current_ = next_++;
    start_ns_ = now_ns;
    cursor_ = 0;
    // The recording's first instant is the state the device is in when it
    // appears (what libevdev would report right after opening it).
    initial_.clear();
    const auto& events = rec().events;
    while (cursor_ < events.size() && events[cursor_].t_ns == 0) {
      const auto& e = events[cursor_++].event;
      if (e.type != EV_SYN) initial_[{e.type, e.code}] = e.value;
    }
    return true;
  }
  void disconnect() override {
    if (!connected_) return;
    connected_ = false;
    available_ns_ = last_read_ns_ + gap_ns_;
  }
  [[nodiscard]] bool connected() const override { return connected_; }
  [[nodiscard]] std::string name() const override { return rec().name; }
  [[nodiscard]] bool has(std::uint16_t type, std::uint16_t code) const override {
    return connected_ && rec().codes.count({type, code}) != 0;
  }
  [[nodiscard]] std::optional<AbsInfo> abs_info(std::uint16_t code) const override {
    if (!connected_) return std::nullopt;
    const auto it = rec().abs.find(code);
    if (it == rec().abs.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] std::int32_t value(std::uint16_t type, std::uint16_t code) const override {
    const auto it = initial_.find({type, code});
    return it == initial_.end() ? 0 : it->second;
  }

  bool read(std::int64_t now_ns, std::vector<InputEvent>& out) override {
    if (!connected_) return false;
    last_read_ns_ = now_ns;
    const auto& events = rec().events;
    while (cursor_ < events.size() && events[cursor_].t_ns <= now_ns - start_ns_) out.push_back(events[cursor_++].event);
    if (cursor_ == events.size()) {
      // The recording ends here: the device is unplugged.
      disconnect();
      return false;
    }
    return true;
  }

  [[nodiscard]] std::string describe() const override {
    return "replay " + recordings_[connected_ ? current_ : std::min(next_, recordings_.size() - 1)].file;
  }
  [[nodiscard]] std::string problem() const override {
    return next_ >= recordings_.size() && !connected_ ? "the last recording has played" : "";
  }

 private:
  [[nodiscard]] const Recording& rec() const { return recordings_[current_]; }

  std::vector<Recording> recordings_;
  std::int64_t gap_ns_;
  std::size_t next_ = 0;
  std::size_t current_ = 0;
  bool connected_ = false;
  std::int64_t available_ns_ = 0;
  std::int64_t start_ns_ = 0;
  std::int64_t last_read_ns_ = 0;
  std::size_t cursor_ = 0;
  std::map<std::pair<std::uint16_t, std::uint16_t>, std::int32_t> initial_;
};

}  // namespace

std::unique_ptr<EventDevice> open_replay_device(const std::vector<std::string>& files, std::int64_t gap_ms) {
  if (files.empty()) throw std::runtime_error("a replay needs at least one recording");
  std::vector<Recording> recordings;
  for (const auto& f : files) recordings.push_back(parse(f));
  return std::make_unique<ReplayDevice>(std::move(recordings), gap_ms * units::kNsPerMs);
}

}  // namespace chassis::teleop
