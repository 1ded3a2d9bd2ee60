#include "status_page.hpp"

#include <nlohmann/json.hpp>

#include "chassis/core/clock.hpp"

namespace chassis::bridge {

using nlohmann::json;

namespace {

const char* level_name(msg::DiagnosticLevel l) {
  switch (l) {
    case msg::DiagnosticLevel::Ok: return "ok";
    case msg::DiagnosticLevel::Info: return "info";
    case msg::DiagnosticLevel::Warn: return "warn";
    case msg::DiagnosticLevel::Error: return "error";
    case msg::DiagnosticLevel::Fatal: return "fatal";
  }
  return "?";
}

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

std::string status_json(const status::Listener& heard, const status::Settings& settings, const Report& bridge,
                        const PageContext& ctx) {
  const auto report = heard.report(nullptr, settings);
  const auto mono = clock::monotonic_ns();
  json j;
  j["bridge"] = ctx.bridge_name;
  j["time_ns"] = ctx.now_ns;
  j["replay"] = ctx.replay_file;

  json hosts = json::array();
  for (const auto& h : report.hosts) {
    json services = json::array();
    for (const auto& s : h.services) {
      services.push_back({{"name", s.name},
                          {"verdict", status::to_string(s.verdict)},
                          {"problem", status::is_problem(s.verdict)},
                          {"state", s.state},
                          {"pid", s.pid},
                          {"up_s", s.up_s},
                          {"restarts", s.restarts},
                          {"vendor", s.vendor},
                          {"loop", s.loop},
                          {"expected", s.expected}});
    }
    json host{{"name", h.name}, {"launcher", h.launcher}, {"services", services}};
    if (h.clock) host["clock_offset_ms"] = h.clock->offset_ms;
    host["clock_off"] = h.clock_off;
    hosts.push_back(std::move(host));
  }
  j["hosts"] = hosts;
  j["problems"] = report.problems;

  json sources = json::array(), by = json::array();
  json diagnostics = json::array();
  heard.read([&](const status::Observed& o) {
    for (const auto& [source, e] : o.estops) {
      json s{{"source", source}, {"engaged", e.engaged}, {"reason", e.reason.str()}};
      if (e.engaged) by.push_back(s);
      sources.push_back(std::move(s));
    }
    for (auto it = o.diagnostics.rbegin(); it != o.diagnostics.rend() && diagnostics.size() < ctx.diagnostics; ++it) {
      const auto& d = it->msg;
      diagnostics.push_back({{"age_s", seconds(mono - it->received_ns)},
                             {"level", level_name(d.level)},
                             {"source", d.header.source.str()},
                             {"key", d.key.str()},
                             {"message", d.message.str()}});
    }
  });
  j["estop"] = {{"engaged", !by.empty()}, {"by", by}, {"sources", sources}};
  j["diagnostics"] = diagnostics;

  json clients = json::array(), channels = json::array();
  for (const auto& c : bridge.clients) {
    clients.push_back({{"peer", c.peer},
                       {"agent", c.agent},
                       {"subscriptions", c.subscriptions},
                       {"sent", c.sent},
                       {"dropped", c.dropped},
                       {"queued_bytes", c.queued_bytes},
                       {"publishing", c.publishing}});
  }
  for (const auto& c : bridge.channels) {
    channels.push_back({{"id", c.id},
                        {"topic", c.topic},
                        {"class", std::string(to_string(c.priority))},
                        {"subscribers", c.subscribers},
                        {"received", c.received},
                        {"sent", c.sent},
                        {"dropped", c.dropped}});
  }
  j["forwarding"] = {{"clients", clients},
                     {"channels", channels},
                     {"sent", bridge.sent},
                     {"dropped", bridge.dropped},
                     {"published", bridge.published},
                     {"refused", bridge.refused}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

ws::HttpReply serve(std::string_view path, const std::function<std::string()>& status) {
  const auto q = path.find('?');
  if (q != std::string_view::npos) path = path.substr(0, q);
  if (path == "/" || path == "/index.html") return {200, "text/html; charset=utf-8", kStatusPageHtml};
  if (path == "/status.json") return {200, "application/json", status()};
  if (path == "/layout.json") return {200, "application/json", kFoxgloveLayoutJson};
  return {404, "text/plain; charset=utf-8", "not found: / (status page), /status.json, /layout.json (Foxglove layout)\n"};
}

}  // namespace chassis::bridge
