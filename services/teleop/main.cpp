// teleop: a game controller, the terminal keyboard or a scenario file ->
// OperatorInput. See README.md.
#include <poll.h>

#include <chrono>
#include <optional>
#include <thread>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/core/units.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "source.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace tp = chassis::teleop;

namespace {

enum class Kind { Joystick, Keyboard, Scenario };

std::unique_ptr<tp::Source> joystick(const cs::service::Service& s, const cs::config::Node& n) {
  auto mapping = tp::read_mapping(n);
  const auto interval_ns =
      cs::units::ms_to_ns(n.get_or<double>("reconnect_interval_ms", 500.0, cs::config::in_range(10.0, 60000.0)));
  const auto path = n.find<std::string>("device");
  const auto name = n.find<std::string>("device_name");
  const auto replay = n.child("replay");
  if (static_cast<int>(path.has_value()) + static_cast<int>(name.has_value()) + static_cast<int>(replay.has_value()) != 1) {
    n.fail("give exactly one of device: (an event node), device_name: (part of the device's name) or replay:");
  }
  if (replay) {
    std::vector<std::string> files;
    for (const auto& f : replay->at("files").items()) files.push_back(s.resolve_path(f.as<std::string>()).string());
    if (files.empty()) replay->at("files").fail("a replay needs at least one recording");
    const auto gap_ms = replay->get_or<std::int64_t>("gap_ms", 1000, cs::config::in_range<std::int64_t>(0, 3'600'000));
    try {
      return std::make_unique<tp::JoystickSource>(tp::open_replay_device(files, gap_ms), std::move(mapping), interval_ns,
                                                  cs::msg::InputSource::Replay);
    } catch (const std::runtime_error& e) {
      replay->fail(e.what());
    }
  }
  return std::make_unique<tp::JoystickSource>(tp::open_evdev_device(path.value_or(""), name.value_or("")),
                                              std::move(mapping), interval_ns, cs::msg::InputSource::Joystick);
}

}  // namespace

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "teleop", "game controller / keyboard / scenario -> OperatorInput",
                          [](cs::service::Service& s) {
    const auto& cfg = s.config();
    const Kind kind = cfg.get_enum<Kind>(
        "source", {{"joystick", Kind::Joystick}, {"keyboard", Kind::Keyboard}, {"scenario", Kind::Scenario}});
    const double rate_hz = cfg.get_or<double>("rate_hz", 50.0, cs::config::in_range(1.0, 1000.0));
    const auto period_ns = static_cast<std::int64_t>(1e9 / rate_hz);

    std::unique_ptr<tp::Source> source;
    tp::ScenarioSource* scenario = nullptr;
    bool wait_for_reader = false;
    std::int64_t wait_timeout_ms = 0;
    std::int64_t settle_ms = 0;
    auto section = [&](const char* key, Kind k) {
      auto n = cfg.child(key);
      if (!n && kind == k) cfg.fail(std::string("source: ") + key + " needs a `" + key + ":` section");
      if (n && kind != k) n->fail(std::string("a `") + key + ":` section, but the source is another one");
      return n;
    };
    if (auto n = section("joystick", Kind::Joystick)) source = joystick(s, *n);
    if (auto n = section("keyboard", Kind::Keyboard)) {
      auto kc = tp::read_keyboard_config(*n);
      s.finish_config();
      try {
        source = std::make_unique<tp::KeyboardSource>(std::move(kc));
      } catch (const std::runtime_error& e) {
        cs::log::error("%s", e.what());
        return cs::exit_code::kUnavailable;
      }
    }
    if (auto n = section("scenario", Kind::Scenario)) {
      const auto file = s.resolve_path(n->get<std::string>("file"));
      const auto at_end = n->get_enum_or<tp::AtEnd>("at_end", tp::AtEnd::Exit,
                                                    {{"exit", tp::AtEnd::Exit}, {"hold", tp::AtEnd::Hold}, {"silence", tp::AtEnd::Silence}});
      wait_for_reader = n->get_or<bool>("wait_for_reader", true);
      wait_timeout_ms = n->get_or<std::int64_t>("wait_timeout_ms", 30000, cs::config::in_range<std::int64_t>(1, 3'600'000));
      settle_ms = n->get_or<std::int64_t>("settle_ms", 500, cs::config::in_range<std::int64_t>(0, 60'000));
      auto doc = cs::config::Node::load_file(file);
      auto sc = tp::Scenario::load(doc, n->child("parameters"));
      doc.check_all_used();
      auto src = std::make_unique<tp::ScenarioSource>(std::move(sc), at_end);
      scenario = src.get();
      source = std::move(src);
    }
    s.finish_config();

    auto& p = s.participant();
    auto writer = cs::topics::writer(p, cs::topics::operator_input);
    auto drain = [&] {
      for (const auto& n : source->take_notices()) s.diagnose(n.level, n.key, 0, "%s", n.message.c_str());
    };

    if (scenario != nullptr) {
      const auto& sc = scenario->scenario();
      cs::log::info("scenario '%s': %zu steps, %.1f s", sc.name().c_str(), sc.steps().size(), sc.end_s());
      if (wait_for_reader) {
        // The timeline is the experiment: do not start it into the void.
        const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_timeout_ms);
        while (writer.matched() == 0) {
          if (std::chrono::steady_clock::now() > until) {
            cs::log::error("no reader of %s after %lld ms (is the planner running, on this domain and partition?)",
                           std::string(cs::topics::operator_input.name).c_str(), static_cast<long long>(wait_timeout_ms));
            return cs::exit_code::kUnavailable;
          }
          if (s.wait_for_stop(10ms)) return cs::exit_code::kOk;
        }
        // The planner is one reader of many (fuzzy_pid and the vehicle
        // interface take the first step's reset too), and they match one by
        // one: start once no new one has come for settle_ms, or a reset at
        // t = 0 reaches only some of them.
        auto settled_from = std::chrono::steady_clock::now();
        for (std::int32_t seen = writer.matched(); std::chrono::steady_clock::now() - settled_from <
                                                   std::chrono::milliseconds(settle_ms);) {
          if (s.wait_for_stop(10ms)) return cs::exit_code::kOk;
          if (const std::int32_t now_matched = writer.matched(); now_matched != seen) {
            seen = now_matched;
            settled_from = std::chrono::steady_clock::now();
          }
          if (std::chrono::steady_clock::now() > until) break;  // still matching at the timeout: start anyway
        }
        cs::log::info("%d reader(s) of %s matched: the timeline starts", writer.matched(),
                      std::string(cs::topics::operator_input.name).c_str());
      }
      scenario->start(cs::clock::monotonic_ns());
    }

    s.ready();
    std::optional<cs::msg::OperatorInput> last;
    std::int64_t next = cs::clock::monotonic_ns();
    while (!s.stop_requested()) {
      const std::int64_t wait_ns = std::max<std::int64_t>(0, next - cs::clock::monotonic_ns());
      const int wait_ms = static_cast<int>(cs::units::ns_to_ms_ceil(wait_ns));
      if (const int fd = source->fd(); fd >= 0) {
        pollfd pfd{fd, POLLIN, 0};
        ::poll(&pfd, 1, wait_ms);
      } else if (wait_ms > 0 && s.wait_for_stop(std::chrono::milliseconds(wait_ms))) {
        break;
      }
      const std::int64_t now = cs::clock::monotonic_ns();
      std::optional<cs::msg::OperatorInput> in;
      try {
        in = source->poll(now);
      } catch (const std::runtime_error& e) {
        drain();
        cs::log::error("%s", e.what());
        return cs::exit_code::kConfig;  // a scenario whose value is not a number: fix the file
      }
      drain();
      if (source->finished()) break;
      const bool due = now >= next;
      if (in) {
        // Safety-relevant changes go out at once, the rest on the period.
        const bool urgent = !last || in->deadman != last->deadman || in->estop != last->estop ||
                            in->reset != last->reset || in->mode != last->mode;
        if (due || urgent) {
          writer.write(*in);
          last = in;
        }
      } else {
        last.reset();
      }
      if (due) {
        next += period_ns;
        if (next <= now) next = now + period_ns;
      }
    }
    return cs::exit_code::kOk;
  });
}
