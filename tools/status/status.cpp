#include "status.hpp"

#include <signal.h>
#include <string.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "chassis/core/format.hpp"

namespace chassis::status {
namespace {

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

std::string format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

std::string duration(double s) {
  if (s < 0) return "-";
  const auto total = static_cast<long>(s);
  if (total < 60) return format("%lds", total);
  if (total < 3600) return format("%ldm%02lds", total / 60, total % 60);
  return format("%ldh%02ldm", total / 3600, (total / 60) % 60);
}

const char* level_name(msg::DiagnosticLevel l) {
  switch (l) {
    case msg::DiagnosticLevel::Ok: return "OK";
    case msg::DiagnosticLevel::Info: return "INFO";
    case msg::DiagnosticLevel::Warn: return "WARN";
    case msg::DiagnosticLevel::Error: return "ERROR";
    case msg::DiagnosticLevel::Fatal: return "FATAL";
  }
  return "?";
}

std::string exit_text(const msg::ChildStatus& c) {
  if (c.last_signal != 0) return std::string("killed by ") + sigabbrev_np(c.last_signal);
  if (c.last_exit_code >= 0) return "exit " + std::to_string(c.last_exit_code);
  return "";
}

std::string service_of(const std::string& source) {
  const auto at = source.rfind('@');
  return at == std::string::npos ? source : source.substr(0, at);
}

// What a service up and reporting holds the vehicle for ("restarted,
// waiting for reset"): the operator's next step, shown under its row.
void add_holding(ServiceRow& row, const Heard<msg::ServiceStatus>* own, bool fresh) {
  if (row.verdict != Verdict::Up || own == nullptr || !fresh || own->msg.holding.empty()) return;
  row.holding = own->msg.holding.str();
}

// "bridge@local :8765: 2 clients, 14 channels (3 read), sent 5120, dropped 312
// (chassis/wheel_state 300, chassis/odometry 12; 127.0.0.1:41234 312)".
std::string bridge_line(const std::string& source, const msg::BridgeStatus& b) {
  std::string out = format("%s :%u%s: %u client%s, %u channels (%u read), sent %llu, dropped %llu", source.c_str(),
                           static_cast<unsigned>(b.port), b.tls ? " (TLS)" : "", b.client_count,
                           b.client_count == 1 ? "" : "s", b.channels, b.readers,
                           static_cast<unsigned long long>(b.sent), static_cast<unsigned long long>(b.dropped));
  std::string where;
  for (std::uint32_t i = 0; i < b.channel_count && i < b.channel_stats.size(); ++i) {
    const auto& c = b.channel_stats[i];
    if (c.dropped == 0) continue;
    where += (where.empty() ? "" : ", ") + c.topic.str() + " " + std::to_string(c.dropped);
  }
  std::string who;
  for (std::uint32_t i = 0; i < b.client_count && i < b.clients.size(); ++i) {
    const auto& c = b.clients[i];
    if (c.dropped == 0) continue;
    who += (who.empty() ? "" : ", ") + c.peer.str() + " " + std::to_string(c.dropped);
  }
  if (!where.empty() || !who.empty()) out += " (" + where + (where.empty() || who.empty() ? "" : "; ") + who + ")";
  if (b.client_publish) out += format(", client publish on: %llu published", static_cast<unsigned long long>(b.published));
  return out;
}

// The launcher's and the process's own word on one service, combined.
ServiceRow judge(const std::string& name, const std::string& host, const Observed& heard,
                 const msg::ChildStatus* child, const launcher::ServiceSpec* spec, const Settings& settings,
                 std::int64_t now_ns, std::int64_t now_wall_ns) {
  ServiceRow row;
  row.name = name;
  const std::string source = name + "@" + host;
  const Heard<msg::ServiceStatus>* own = nullptr;
  if (auto it = heard.services.find(source); it != heard.services.end()) own = &it->second;
  const double own_age = own != nullptr ? seconds(now_ns - own->received_ns) : -1;
  const bool own_fresh = own != nullptr && own_age <= settings.stale_s;
  if (own != nullptr) {
    row.pid = own->msg.pid;
    row.vendor = own->msg.vendor.str();
    row.identity_not_after_ns = own->msg.identity_not_after_ns;
    row.up_s = seconds(now_wall_ns - own->msg.start_stamp_ns);
  }
  if (auto it = heard.loops.find(source); it != heard.loops.end() && seconds(now_ns - it->second.received_ns) <= settings.stale_s) {
    const auto& l = it->second.msg;
    row.loop = format("%s, p99 %.0f us, %llu overruns of %llu", l.realtime ? ("RT " + std::to_string(l.priority)).c_str() : "no RT",
                      l.latency_p99_us, static_cast<unsigned long long>(l.overruns),
                      static_cast<unsigned long long>(l.cycles));
  }

  if (child != nullptr) {
    row.restarts = static_cast<int>(child->restarts);
    if (child->pid > 0) row.pid = child->pid;
    const std::string last = exit_text(*child);
    switch (child->state) {
      case msg::ChildState::Waiting:
        row.verdict = Verdict::Starting;
        row.state = "waiting for its dependencies";
        break;
      case msg::ChildState::Starting:
        row.verdict = Verdict::Starting;
        row.state = "starting";
        break;
      case msg::ChildState::Running:
        if (own_fresh && own->msg.state == msg::ServiceState::Stopping) {
          row.verdict = Verdict::Down;
          row.state = "stopping";
        } else {
          row.verdict = Verdict::Up;
          // A program outside libs/service (a tool such as cyclictest) has no report of its own.
          row.state = own_fresh ? "up" : own != nullptr ? format("up; its reports silent %.1f s", own_age) : "up";
        }
        break;
      case msg::ChildState::Restarting:
        row.verdict = Verdict::Down;
        row.state = "restarting (" + last + ", restart " + std::to_string(child->restarts) + ")";
        break;
      case msg::ChildState::Exited: {
        const bool clean = child->last_exit_code == 0 && child->last_signal == 0;
        row.verdict = clean ? Verdict::Finished : Verdict::Down;
        row.state = clean ? "finished (exit 0)" : "exited (" + last + ")";
        break;
      }
      case msg::ChildState::GaveUp:
        row.verdict = Verdict::Down;
        row.state = "gave up after " + std::to_string(child->restarts) + " restarts (" + last + ")";
        break;
    }
    if (row.verdict != Verdict::Up && row.verdict != Verdict::Starting) row.up_s = -1;
    add_holding(row, own, own_fresh);
    return row;
  }

  // No launcher word (systemd, or started by hand): the process's own reports.
  (void)spec;
  if (own == nullptr) {
    row.verdict = Verdict::Missing;
    row.state = "not heard";
  } else if (!own_fresh) {
    row.verdict = Verdict::Down;
    row.state = format("silent %.1f s", own_age);
    row.up_s = -1;
  } else if (own->msg.state == msg::ServiceState::Ready) {
    row.verdict = Verdict::Up;
    row.state = "up";
  } else if (own->msg.state == msg::ServiceState::Starting) {
    row.verdict = Verdict::Starting;
    row.state = "starting";
  } else {
    row.verdict = Verdict::Down;
    row.state = "stopping";
  }
  add_holding(row, own, own_fresh);
  return row;
}

}  // namespace

void Observed::stamp(const msg::MessageHeader& h, std::int64_t receive_wall_ns, std::int64_t now_ns) {
  const std::string host = launcher::host_of_source(h.source.str());
  if (!host.empty() && h.stamp_ns != 0) clocks.add(host, h.stamp_ns, receive_wall_ns, now_ns);
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Up: return "up";
    case Verdict::Starting: return "starting";
    case Verdict::Finished: return "finished";
    case Verdict::Down: return "DOWN";
    case Verdict::Missing: return "MISSING";
  }
  return "?";
}

bool is_problem(Verdict v) { return v == Verdict::Down || v == Verdict::Missing; }

Report evaluate(const Observed& heard, const launcher::Deployment* deployment, const Settings& settings,
                std::int64_t now_ns, std::int64_t now_wall_ns) {
  Report r;
  if (deployment != nullptr) r.deployment = deployment->name;
  auto clocks = heard.clocks;

  // Hosts: the deployment's in its order, then any other heard of.
  std::vector<std::string> hosts;
  auto add_host = [&](const std::string& h) {
    if (!h.empty() && std::find(hosts.begin(), hosts.end(), h) == hosts.end()) hosts.push_back(h);
  };
  if (deployment != nullptr) {
    for (const auto& h : deployment->hosts) add_host(h.name);
  }
  for (const auto& [host, l] : heard.launchers) add_host(host);
  for (const auto& [source, s] : heard.services) add_host(s.msg.host.str());

  for (const auto& host : hosts) {
    HostReport hr;
    hr.name = host;
    hr.local = host == settings.local_host;
    const launcher::HostSpec* spec = deployment != nullptr ? deployment->host(host) : nullptr;
    if (spec != nullptr) hr.address = spec->address;

    const msg::LauncherStatus* launcher = nullptr;
    if (auto it = heard.launchers.find(host); it != heard.launchers.end()) {
      const double age = seconds(now_ns - it->second.received_ns);
      if (age <= settings.stale_s) {
        launcher = &it->second.msg;
        hr.launcher = format("pid %d, up %s%s", launcher->pid,
                             duration(seconds(now_wall_ns - launcher->start_stamp_ns)).c_str(),
                             launcher->stopping ? ", stopping" : "");
      } else {
        hr.launcher = format("silent %.1f s", age);
      }
    } else {
      hr.launcher = "not heard";
    }

    // Services: the deployment's for this host, the launcher's, the heard ones.
    std::vector<std::string> names;
    auto add_name = [&](const std::string& n) {
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    };
    std::set<std::string> expected;
    if (deployment != nullptr) {
      for (const auto* s : deployment->services_on(host)) {
        add_name(s->name);
        expected.insert(s->name);
      }
    }
    if (launcher != nullptr) {
      for (std::uint32_t i = 0; i < launcher->count && i < launcher->children.size(); ++i) {
        add_name(launcher->children[i].service.str());
      }
    }
    for (const auto& [source, s] : heard.services) {
      if (s.msg.host.str() == host) add_name(s.msg.service.str());
    }

    for (const auto& name : names) {
      const msg::ChildStatus* child = nullptr;
      if (launcher != nullptr) {
        for (std::uint32_t i = 0; i < launcher->count && i < launcher->children.size(); ++i) {
          if (launcher->children[i].service.str() == name) child = &launcher->children[i];
        }
      }
      const launcher::ServiceSpec* sspec = deployment != nullptr ? deployment->service(name) : nullptr;
      auto row = judge(name, host, heard, child, sspec, settings, now_ns, now_wall_ns);
      // Without a deployment, what the launcher runs is what is expected.
      row.expected = deployment != nullptr ? expected.contains(name) : child != nullptr || row.verdict != Verdict::Missing;
      if (row.expected && is_problem(row.verdict)) r.problems.push_back(host + "/" + name + ": " + row.state);
      hr.services.push_back(std::move(row));
    }

    // DDS Security: every process that reports says whether it runs with an
    // identity, and until when.
    int secured = 0, plain = 0;
    if (launcher != nullptr) {
      (launcher->identity_not_after_ns != 0 ? secured : plain) += 1;
      hr.launcher_identity_not_after_ns = launcher->identity_not_after_ns;
    }
    for (const auto& row : hr.services) {
      if (row.identity_not_after_ns < 0 || row.verdict == Verdict::Missing) continue;
      (row.identity_not_after_ns != 0 ? secured : plain) += 1;
    }
    hr.security = secured > 0 && plain > 0 ? "mixed" : secured > 0 ? "on" : plain > 0 ? "off" : "";
    if (hr.security == "mixed") {
      r.problems.push_back(host + ": DDS Security on for some processes and off for others");
    }
    const auto warn_ns = static_cast<std::int64_t>(settings.identity_warn_days * 86400e9);
    auto check_expiry = [&](const std::string& who, std::int64_t not_after) {
      if (not_after > 0 && not_after - now_wall_ns < warn_ns) {
        r.problems.push_back(format("%s: its identity expires in %.1f days (chassis-security reissue)", who.c_str(),
                                    static_cast<double>(not_after - now_wall_ns) / 86400e9));
      }
    };
    check_expiry("launcher@" + host, hr.launcher_identity_not_after_ns);
    for (const auto& row : hr.services) check_expiry(row.name + "@" + host, row.identity_not_after_ns);

    hr.clock = clocks.estimate(host, now_ns);
    if (hr.clock && hr.clock->conclusive() && std::abs(hr.clock->offset_ms) > settings.max_clock_offset_ms) {
      hr.clock_off = true;
      r.problems.push_back(format("%s: clock %+.1f ms from this host's (limit %.1f ms)", host.c_str(),
                                  hr.clock->offset_ms, settings.max_clock_offset_ms));
    }

    for (auto it = heard.diagnostics.rbegin(); it != heard.diagnostics.rend(); ++it) {
      const auto& d = it->msg;
      if (launcher::host_of_source(d.header.source.str()) != host || d.level < msg::DiagnosticLevel::Warn) continue;
      if (hr.diagnostics.size() >= settings.diagnostics_per_host) break;
      hr.diagnostics.push_back(format("%5.1f s ago  %s %s %s: ", seconds(now_ns - it->received_ns),
                                      service_of(d.header.source.str()).c_str(), level_name(d.level), d.key.c_str()) +
                               d.message.str());
    }
    r.hosts.push_back(std::move(hr));
  }

  for (const auto& [source, e] : heard.estops) {
    if (e.engaged) r.estops.push_back(source + ": " + e.reason.str());
  }
  for (const auto& [source, b] : heard.bridges) {
    if (seconds(now_ns - b.received_ns) > settings.stale_s) continue;
    r.bridges.push_back(bridge_line(source, b.msg));
  }

  // Participants that are not the deployment's: by the name they announce,
  // or under security by the identity they authenticated as.
  if (deployment != nullptr) {
    std::set<std::string> ours{heard.self};
    for (const auto& s : deployment->services) ours.insert(s.name + "@" + s.host);
    for (const auto& h : deployment->hosts) {
      for (const char* tool : {"chassis-launch@", "chassis-status@", "launcher@", "status@"}) ours.insert(tool + h.name);
    }
    for (const auto& [guid, p] : heard.participants) {
      if (p.refused) {
        r.strangers.push_back(format("GUID %s: refused by authentication (no valid identity)", guid.c_str()));
      } else if (!ours.contains(p.identity) && !ours.contains(p.name.substr(0, p.name.find('/')))) {
        // (A process may have more participants than one, named
        // "<service>@<host>/<purpose>": the recorder's recording one.)
        r.strangers.push_back(format("%s (GUID %s%s%s)", p.name.empty() ? "unnamed" : p.name.c_str(), guid.c_str(),
                                     p.identity.empty() ? "" : ", identity ", p.identity.c_str()));
      }
    }
  }
  return r;
}

namespace {

// "2027-12-18 10:00 UTC" for a CLOCK_REALTIME stamp.
std::string date(std::int64_t wall_ns) { return format_utc(wall_ns / 1'000'000'000, "%Y-%m-%d %H:%M UTC"); }

bool any_launcher_identity(const Report& r) {
  return std::any_of(r.hosts.begin(), r.hosts.end(), [](const HostReport& h) { return h.launcher_identity_not_after_ns > 0; });
}

}  // namespace

std::string render(const Report& r, bool color) {
  const char* bold = color ? "\033[1m" : "";
  const char* red = color ? "\033[31m" : "";
  const char* green = color ? "\033[32m" : "";
  const char* yellow = color ? "\033[33m" : "";
  const char* off = color ? "\033[0m" : "";
  std::string out;
  for (const auto& h : r.hosts) {
    out += format("%shost %s%s", bold, h.name.c_str(), off);
    if (!h.address.empty()) out += " " + h.address;
    if (h.local) out += " (this host)";
    out += "  launcher " + h.launcher;
    if (!h.security.empty()) {
      out += "  DDS Security " + (h.security == "on" ? std::string(green) + "on" + off
                                  : h.security == "off" ? std::string("off")
                                                        : std::string(red) + h.security + off);
    }
    if (h.clock) {
      out += format("  clock %s%+.2f ms%s (%d samples)", h.clock_off ? red : "", h.clock->offset_ms,
                    h.clock_off ? off : "", h.clock->samples);
    }
    out += "\n";
    out += format("  %-14s %-9s %-40s %7s %8s %8s %-10s %s\n", "SERVICE", "VERDICT", "STATE", "PID", "UP", "RESTARTS",
                  "VENDOR", "LOOP");
    for (const auto& s : h.services) {
      const char* c = s.verdict == Verdict::Up ? green : is_problem(s.verdict) ? red : yellow;
      const std::string pid = s.pid > 0 ? std::to_string(s.pid) : "-";
      const std::string restarts = s.restarts >= 0 ? std::to_string(s.restarts) : "-";
      out += format("  %-14s %s%-9s%s %-40s %7s %8s %8s %-10s %s\n", s.name.c_str(), c, to_string(s.verdict), off,
                    s.state.substr(0, 40).c_str(), pid.c_str(), duration(s.up_s).c_str(), restarts.c_str(),
                    s.vendor.empty() ? "-" : s.vendor.c_str(), s.loop.c_str());
      if (!s.expected) out += "    (not in the deployment)\n";
      if (s.identity_not_after_ns > 0) {
        out += format("    identity %s@%s until %s\n", s.name.c_str(), h.name.c_str(),
                      date(s.identity_not_after_ns).c_str());
      }
      if (!s.holding.empty()) out += format("    %sholds the vehicle: %s%s\n", yellow, s.holding.c_str(), off);
    }
    for (const auto& d : h.diagnostics) out += "  " + d + "\n";
  }
  if (any_launcher_identity(r)) {
    for (const auto& h : r.hosts) {
      if (h.launcher_identity_not_after_ns > 0) {
        out += format("identity launcher@%s until %s\n", h.name.c_str(), date(h.launcher_identity_not_after_ns).c_str());
      }
    }
  }
  if (!r.strangers.empty()) {
    out += format("%s%zu participant%s not of the deployment:%s\n", red, r.strangers.size(),
                  r.strangers.size() == 1 ? "" : "s", off);
    for (const auto& s : r.strangers) out += "  " + s + "\n";
  }
  if (r.estops.empty()) {
    out += "e-stop: released\n";
  } else {
    for (const auto& e : r.estops) out += format("%se-stop: ENGAGED%s by ", red, off) + e + "\n";
  }
  for (const auto& b : r.bridges) out += "bridge: " + b + "\n";
  if (r.problems.empty()) {
    out += format("%sall expected services up%s\n", green, off);
  } else {
    out += format("%s%zu problem%s:%s\n", red, r.problems.size(), r.problems.size() == 1 ? "" : "s", off);
    for (const auto& p : r.problems) out += "  " + p + "\n";
  }
  return out;
}

}  // namespace chassis::status
