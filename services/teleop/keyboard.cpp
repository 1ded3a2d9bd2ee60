#include "keyboard.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "chassis/core/units.hpp"

namespace chassis::teleop {
namespace {

constexpr std::int64_t kEscapeTimeoutNs = 50'000'000;

enum Axis : std::size_t { kForward, kBack, kLeft, kRight, kCcw, kCw };

}  // namespace

void KeyDecoder::feed(std::string_view bytes, std::int64_t now_ns, std::vector<KeyPress>& out) {
  for (const char c : bytes) {
    if (pending_.empty()) {
      if (c == '\x1b') {
        pending_ = c;
        pending_since_ns_ = now_ns;
      } else {
        out.push_back({Key::Char, c});
      }
      continue;
    }
    pending_ += c;
    // CSI (ESC [) and SS3 (ESC O) arrows: the final byte A-D. Anything else
    // that starts with ESC is dropped once it ends (a letter or ~).
    if (pending_.size() == 2) {
      if (c != '[' && c != 'O') pending_.clear();
      continue;
    }
    if (c >= 0x40 && c <= 0x7e) {
      if (pending_.size() == 3) {
        switch (c) {
          case 'A': out.push_back({Key::Up, 0}); break;
          case 'B': out.push_back({Key::Down, 0}); break;
          case 'C': out.push_back({Key::Right, 0}); break;
          case 'D': out.push_back({Key::Left, 0}); break;
          default: break;
        }
      }
      pending_.clear();
    } else if (pending_.size() > 16) {
      pending_.clear();
    }
  }
}

void KeyDecoder::flush(std::int64_t now_ns) {
  if (!pending_.empty() && now_ns - pending_since_ns_ > kEscapeTimeoutNs) pending_.clear();
}

KeyboardConfig read_keyboard_config(const config::Node& n) {
  KeyboardConfig c;
  c.stick = n.get_or<double>("stick", c.stick, config::in_range(0.05, 1.0));
  c.initial_hold_ns = units::ms_to_ns(n.get_or<double>("initial_hold_ms", 700.0, config::in_range(50.0, 5000.0)));
  c.repeat_hold_ns = units::ms_to_ns(n.get_or<double>("repeat_hold_ms", 150.0, config::in_range(10.0, 5000.0)));
  if (c.repeat_hold_ns > c.initial_hold_ns) n.at("repeat_hold_ms").fail("must not exceed initial_hold_ms");
  c.oblique_angle_rad = n.get_or<double>("oblique_angle_deg", 45.0, config::in_range(-180.0, 180.0)) * std::numbers::pi / 180;
  c.path = n.get_or<std::string>("path", "");
  if (c.path.size() > 31) n.at("path").fail("a path name has at most 31 characters");
  return c;
}

Keyboard::Keyboard(KeyboardConfig config) : config_(std::move(config)), oblique_angle_rad_(config_.oblique_angle_rad) {}

const char* Keyboard::help() {
  return "keys: w/s a/d (or arrows) move, q/e turn, Shift = turbo, space = stop; hold a key to move\n"
         "      0 idle 1 omni 2 straight 3 oblique 4 rotate 5 path; x e-stop, r reset; Ctrl-C quits\n";
}

bool Keyboard::held(const Hold& h, std::int64_t now_ns) const {
  return h.seen && now_ns - h.last_ns <= (h.repeating ? config_.repeat_hold_ns : config_.initial_hold_ns);
}

bool Keyboard::momentary(std::int64_t since_ns, std::int64_t now_ns) const {
  return since_ns >= 0 && now_ns - since_ns <= config_.repeat_hold_ns;
}

void Keyboard::hold(std::size_t i, bool turbo, std::int64_t now_ns) {
  Hold& h = holds_[i];
  // A second press while the first still holds is the autorepeat.
  h.repeating = held(h, now_ns);
  h.last_ns = now_ns;
  h.turbo = turbo;
  h.seen = true;
  holds_[i ^ 1] = {};  // the opposite key is let go
}

void Keyboard::press(const KeyPress& k, std::int64_t now_ns) {
  if (k.key != Key::Char) {
    const std::size_t axis = k.key == Key::Up ? kForward : k.key == Key::Down ? kBack : k.key == Key::Left ? kLeft : kRight;
    hold(axis, false, now_ns);
    return;
  }
  const char c = k.ch;
  const bool shift = std::isupper(static_cast<unsigned char>(c)) != 0;
  switch (std::tolower(static_cast<unsigned char>(c))) {
    case 'w': hold(kForward, shift, now_ns); return;
    case 's': hold(kBack, shift, now_ns); return;
    case 'a': hold(kLeft, shift, now_ns); return;
    case 'd': hold(kRight, shift, now_ns); return;
    case 'q': hold(kCcw, shift, now_ns); return;
    case 'e': hold(kCw, shift, now_ns); return;
    case ' ': holds_ = {}; return;
    case 'x': estop_ns_ = now_ns; holds_ = {}; return;
    case 'r': reset_ns_ = now_ns; return;
    case '0': mode_ = msg::DriveMode::Idle; return;
    case '1': mode_ = msg::DriveMode::Omni; return;
    case '2': mode_ = msg::DriveMode::Straight; return;
    case '3': {
      mode_ = msg::DriveMode::Oblique;
      const auto in = output(now_ns);
      oblique_angle_rad_ = (in.stick_x != 0 || in.stick_y != 0) ? std::atan2(in.stick_y, in.stick_x) : config_.oblique_angle_rad;
      return;
    }
    case '4': mode_ = msg::DriveMode::Rotate; return;
    case '5': mode_ = msg::DriveMode::Path; return;
    default: return;
  }
}

msg::OperatorInput Keyboard::output(std::int64_t now_ns) const {
  msg::OperatorInput in{};
  in.input = msg::InputSource::Keyboard;
  auto axis = [&](std::size_t plus) {
    const double s = config_.stick;
    return (held(holds_[plus], now_ns) ? s : 0.0) - (held(holds_[plus + 1], now_ns) ? s : 0.0);
  };
  in.stick_x = axis(kForward);
  in.stick_y = axis(kLeft);
  in.stick_yaw = axis(kCcw);
  for (const auto& h : holds_) {
    if (held(h, now_ns)) {
      in.deadman = true;
      in.turbo = in.turbo || h.turbo;
    }
  }
  in.estop = momentary(estop_ns_, now_ns);
  in.reset = momentary(reset_ns_, now_ns);
  in.mode = mode_;
  in.oblique_angle_rad = oblique_angle_rad_;
  in.path_name = config_.path;
  return in;
}

std::string Keyboard::status(std::int64_t now_ns) const {
  const auto in = output(now_ns);
  const auto mode = msg::to_string(in.mode);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%-13.*s x %+.2f  y %+.2f  yaw %+.2f  deadman %-3s%s%s", static_cast<int>(mode.size()),
                mode.data(), in.stick_x, in.stick_y, in.stick_yaw, in.deadman ? "on" : "off", in.turbo ? "  TURBO" : "",
                in.estop ? "  E-STOP" : "");
  return buf;
}

}  // namespace chassis::teleop
