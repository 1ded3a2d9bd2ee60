// bridge: every topic on the domain to Foxglove over its WebSocket protocol,
// OperatorInput from one client when allowed, and a status page. See README.md.
#include <chrono>
#include <map>
#include <mutex>
#include <set>

#include "bridge.hpp"
#include "channels.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topic_catalog.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "listener.hpp"
#include "status_page.hpp"
#include "timebase.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace br = chassis::bridge;

namespace {

struct Config {
  br::BridgeSettings bridge;
  br::ChannelSettings channels;
  std::chrono::milliseconds status_interval{1000};
  std::chrono::milliseconds time_interval{100};
};

Config read_config(cs::service::Service& s) {
  const auto& cfg = s.config();
  using cs::config::in_range;
  Config c;
  auto& ws = c.bridge.server;
  ws.address = cfg.get_or<std::string>("address", "0.0.0.0");
  ws.port = static_cast<std::uint16_t>(cfg.get_or<int>("port", 8765, in_range(0, 65535)));
  ws.max_clients = static_cast<std::size_t>(cfg.get_or<int>("max_clients", 8, in_range(1, 64)));
  ws.socket_send_buffer = static_cast<int>(cfg.get_or<double>("socket_send_buffer_kib", 64, in_range(0.0, 16384.0)) * 1024);
  if (auto tls = cfg.child("tls")) {
    ws.certificate = s.resolve_path(tls->get<std::string>("certificate")).string();
    ws.private_key = s.resolve_path(tls->get<std::string>("private_key")).string();
  }
  c.bridge.client_budget_bytes =
      static_cast<std::size_t>(cfg.get_or<double>("client_budget_kib", 1024, in_range(4.0, 1048576.0)) * 1024);
  c.bridge.send_window_bytes =
      static_cast<std::size_t>(cfg.get_or<double>("send_window_kib", 16, in_range(1.0, 65536.0)) * 1024);
  c.bridge.send_window_ns =
      static_cast<std::int64_t>(cfg.get_or<double>("send_window_ms", 100, in_range(1.0, 10000.0)) * 1e6);
  c.bridge.client_publish = cfg.get_or<bool>("client_publish", false);
  c.bridge.publish_rate_hz = cfg.get_or<double>("publish_rate_hz", 100, in_range(1.0, 1000.0));
  // The vehicle whose ranges bound a client's OperatorInput at the door, as the planner's `vehicle:` does.
  if (auto v = cfg.find<std::string>("vehicle")) {
    c.bridge.input_limits = cs::service::InputLimits::from_vehicle(
        cs::service::load_vehicle(cs::config::Node::load_file(s.resolve_path(*v))));
  }
  c.bridge.name = cfg.get_or<std::string>("server_name", "chassis bridge (" + s.name() + ")");

  c.channels.include = cfg.get_or<std::vector<std::string>>("topics", {});
  c.channels.exclude = cfg.get_or<std::vector<std::string>>("exclude", {});
  if (auto rules = cfg.child("priorities")) {
    for (const auto& [pattern, node] : rules->entries()) {
      const auto name = node.as<std::string>();
      const auto p = br::parse_priority(name);
      if (!p) {
        throw cs::config::Error(node.file(), node.line(), 0, node.path(),
                                "expected safety, events, commands, state or bulk, got '" + name + "'");
      }
      c.channels.rules.push_back({pattern, *p});
    }
  }
  if (auto depth = cfg.child("queue_depth")) {
    for (int i = 0; i < br::kPriorityCount; ++i) {
      const auto name = std::string(br::to_string(static_cast<br::Priority>(i)));
      c.channels.depth[i] =
          static_cast<std::uint32_t>(depth->get_or<int>(name, static_cast<int>(c.channels.depth[i]), in_range(1, 100000)));
    }
  }
  if (auto age = cfg.child("max_age_ms")) {
    for (int i = 0; i < br::kPriorityCount; ++i) {
      const auto name = std::string(br::to_string(static_cast<br::Priority>(i)));
      const double ms = age->get_or<double>(name, static_cast<double>(c.channels.max_age_ns[i]) * 1e-6,
                                             in_range(0.0, 600000.0));
      c.channels.max_age_ns[i] = static_cast<std::int64_t>(ms * 1e6);
    }
  }
  c.status_interval = std::chrono::milliseconds(cfg.get_or<int>("status_interval_ms", 1000, in_range(100, 60000)));
  c.time_interval = std::chrono::milliseconds(cfg.get_or<int>("time_interval_ms", 100, in_range(10, 10000)));
  return c;
}

// What the drops were since the last report, per client and per channel,
// as a Diagnostic's message.
class DropWatch {
 public:
  // Empty when nothing was dropped since the last call.
  std::string since_last(const br::Report& r) {
    std::string by_channel, by_client;
    std::uint64_t total = 0;
    for (const auto& c : r.channels) {
      const auto d = c.dropped - std::min(c.dropped, channels_[c.topic]);
      channels_[c.topic] = c.dropped;
      if (d > 0) by_channel += (by_channel.empty() ? "" : ", ") + c.topic + " " + std::to_string(d);
    }
    for (const auto& c : r.clients) {
      const auto d = c.dropped - std::min(c.dropped, clients_[c.peer]);
      clients_[c.peer] = c.dropped;
      total += d;
      if (d > 0) by_client += (by_client.empty() ? "" : ", ") + c.peer + " " + std::to_string(d);
    }
    if (total == 0) return {};
    return std::to_string(total) + " messages dropped for slow clients (" + by_client + "; " + by_channel +
           "): newest kept, most important first";
  }

 private:
  std::map<std::string, std::uint64_t> channels_, clients_;
};

cs::msg::BridgeStatus to_msg(const br::Report& r, const br::Bridge& b, std::size_t readers) {
  cs::msg::BridgeStatus m{};
  m.port = b.port();
  m.tls = b.tls();
  m.client_publish = b.settings().client_publish;
  m.channels = static_cast<std::uint32_t>(r.channels.size());
  m.readers = static_cast<std::uint32_t>(readers);
  m.sent = r.sent;
  m.dropped = r.dropped;
  m.published = r.published;
  m.refused = r.refused;
  for (const auto& c : r.clients) {
    if (m.client_count >= m.clients.size()) break;
    auto& o = m.clients[m.client_count++];
    o.peer = c.peer;
    o.agent = c.agent;
    o.subscriptions = c.subscriptions;
    o.sent = c.sent;
    o.dropped = c.dropped;
    o.queued_bytes = static_cast<std::uint32_t>(c.queued_bytes);
    o.publishing = c.publishing;
  }
  // The channels that say something first: drops, then subscribers.
  auto channels = r.channels;
  std::stable_sort(channels.begin(), channels.end(), [](const br::ChannelReport& a, const br::ChannelReport& b) {
    return std::pair(a.dropped > 0, a.subscribers > 0) > std::pair(b.dropped > 0, b.subscribers > 0);
  });
  for (const auto& c : channels) {
    if (m.channel_count >= m.channel_stats.size()) break;
    auto& o = m.channel_stats[m.channel_count++];
    o.topic = c.topic;
    o.subscribers = c.subscribers;
    o.received = c.received;
    o.sent = c.sent;
    o.dropped = c.dropped;
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "bridge", "every topic to Foxglove (foxglove.websocket.v1), a status page",
                          [](cs::service::Service& s) {
    const Config cfg = read_config(s);
    s.finish_config();
    auto& p = s.participant();

    // The forwarding readers have a participant of their own: a raw reader
    // cannot share one with a typed endpoint of its topic (Cyclone refuses
    // the second topic), and this process has typed readers of the health
    // topics for its status page.
    cs::dds::Participant forwarding([&] {
      auto o = p.options();
      o.name += "/forwarding";
      return o;
    }());

    br::TimeBase timebase;
    auto replay = cs::topics::reader(p, cs::topics::replay_status,
                                     [&](const cs::msg::ReplayStatus& r, const cs::dds::SampleInfo&) {
                                       timebase.on_replay_status(r, cs::clock::monotonic_ns());
                                     });
    cs::status::Listener heard(p);
    cs::status::Settings page_settings;
    page_settings.local_host = cs::service::host_name();

    // Only with client publish on does this process have an OperatorInput
    // writer at all (and, under DDS Security, the permission to publish it).
    std::optional<cs::dds::Writer<cs::msg::OperatorInput>> input;
    if (cfg.bridge.client_publish) input = cs::topics::writer(p, cs::topics::operator_input);
    auto bridge_status = cs::topics::writer(p, cs::topics::bridge_status);

    std::unique_ptr<br::Bridge> bridge;
    std::mutex report_m;
    br::Report last_report;  // for the page, renewed with the status
    br::Hooks hooks;
    hooks.publish = [&](const cs::msg::OperatorInput& in) -> std::optional<std::string> {
      if (!input) return "client publish is off";
      auto m = in;
      if (!input->write(m)) return "DDS refused the OperatorInput";
      return std::nullopt;
    };
    hooks.notice = [&](cs::msg::DiagnosticLevel level, const std::string& key, const std::string& message) {
      s.diagnose(level, key, 0, "%s", message.c_str());
    };
    hooks.http = [&](const std::string& path) {
      return br::serve(path, [&] {
        br::PageContext ctx;
        ctx.bridge_name = s.name();
        const auto mono = cs::clock::monotonic_ns();
        ctx.replay_file = timebase.replay_file(mono);
        ctx.now_ns = timebase.at(cs::clock::wall_ns(), mono);
        std::lock_guard l(report_m);
        return br::status_json(heard, page_settings, last_report, ctx);
      });
    };
    try {
      bridge = std::make_unique<br::Bridge>(cfg.bridge, hooks, timebase);
      bridge->start();
    } catch (const std::runtime_error& e) {
      cs::log::error("%s", e.what());
      return cs::exit_code::kUnavailable;
    }
    const std::string scheme = bridge->tls() ? "wss" : "ws", page = bridge->tls() ? "https" : "http";
    cs::log::info("listening on %s://%s:%u (status page %s://%s:%u/), client publish %s", scheme.c_str(),
                  cfg.bridge.server.address.c_str(), bridge->port(), page.c_str(), cfg.bridge.server.address.c_str(),
                  bridge->port(), cfg.bridge.client_publish ? "ON for OperatorInput" : "off");
    std::printf("bridge port %u\n", bridge->port());
    std::fflush(stdout);

    // The domain's topics, as the recorder lists them; the table makes channels of them.
    br::ChannelTable table(cfg.channels);
    cs::service::TopicCatalog catalog(
        forwarding, {.accepts = [&table](std::string_view t) { return table.accepts(t); }, .reader_depth = 16});

    std::map<std::uint32_t, br::ChannelHandle> channels;
    std::map<std::uint32_t, cs::dds::RawReader> readers;
    std::set<std::string> skipped_logged;
    DropWatch drops;
    auto next_time = std::chrono::steady_clock::now();
    auto next_status = next_time, next_drop_report = next_time + 10s;
    s.ready();

    while (!s.wait_for_stop(20ms)) {
      for (const auto& e : catalog.poll()) {
        for (const auto& change : table.apply(e.change, e.index, catalog.topic(e.index))) {
          const auto id = change.channel.id;
          using Kind = br::ChannelTable::Change::Kind;
          if (change.kind == Kind::Added) {
            channels[id] = bridge->advertise(change.channel);
            cs::log::info("channel %u: '%s' (%s, %s)", id, change.channel.topic.c_str(), change.channel.type_name.c_str(),
                          std::string(br::to_string(change.channel.policy.priority)).c_str());
          } else if (change.kind == Kind::Removed) {
            readers.erase(id);  // no callback runs after this
            bridge->unadvertise(id);
            channels.erase(id);
            cs::log::info("channel %u: '%s' gone (no writer left)", id, change.channel.topic.c_str());
          } else {
            readers.erase(id);  // made again below with the weaker QoS
          }
        }
      }
      for (const auto& t : table.skipped()) {
        if (skipped_logged.insert(t).second) cs::log::info("not offered: %s has no IDL in this build", t.c_str());
      }

      // A DDS reader for exactly the channels some client subscribes to.
      std::set<std::uint32_t> wanted;
      for (const auto& h : bridge->subscribed()) {
        const auto id = h->info().id;
        if (channels.contains(id) && channels[id] == h) wanted.insert(id);
      }
      for (auto it = readers.begin(); it != readers.end();) {
        it = wanted.contains(it->first) ? std::next(it) : readers.erase(it);
      }
      for (auto id : wanted) {
        if (readers.contains(id)) continue;
        const auto info = table.find(id);
        if (!info) continue;
        try {
          auto h = channels[id];
          readers.emplace(id, cs::dds::RawReader(forwarding, info->topic, info->type_name, info->reader_qos,
                                                 [b = bridge.get(), h](std::span<const std::uint8_t> cdr,
                                                                       const cs::dds::SampleInfo& si) { b->forward(*h, cdr, si); }));
        } catch (const cs::dds::Error& e) {
          s.diagnose(cs::msg::DiagnosticLevel::Error, "bridge.reader", 0, "cannot read '%s': %s", info->topic.c_str(), e.what());
        }
      }

      const auto now = std::chrono::steady_clock::now();
      if (now >= next_time) {
        next_time = now + cfg.time_interval;
        bridge->broadcast_time(timebase.at(cs::clock::wall_ns(), cs::clock::monotonic_ns()));
      }
      if (now >= next_status) {
        next_status = now + cfg.status_interval;
        auto r = bridge->report();
        auto m = to_msg(r, *bridge, readers.size());
        bridge_status.write(m);
        // Drops say so every 10 s at most: a slow viewer is no fault of the vehicle's.
        if (now >= next_drop_report) {
          next_drop_report = now + 10s;
          const auto d = drops.since_last(r);
          if (!d.empty()) s.diagnose(cs::msg::DiagnosticLevel::Warn, "bridge.drops", 0, "%s", d.c_str());
        }
        std::lock_guard l(report_m);
        last_report = std::move(r);
      }
    }
    catalog.stop();
    readers.clear();
    bridge->stop();
    return cs::exit_code::kOk;
  });
}
