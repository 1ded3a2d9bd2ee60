// chassis-status: what is up across the hosts of a running stack, from DDS.
//
// It listens to every process's ServiceStatus and every launcher's
// LauncherStatus (idl/health.idl), the RT loops' LoopStats, the Diagnostics
// and the latched e-stops for a few seconds, and judges each service against
// what its launcher says and, given the deployment file, against what should
// run where. Split from main.cpp so the judging is tested without DDS.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chassis/msg/types.hpp"
#include "clock_offset.hpp"
#include "deployment.hpp"

namespace chassis::status {

template <class T>
struct Heard {
  T msg{};
  std::int64_t received_ns = 0;  // CLOCK_MONOTONIC when taken
};

// A participant on the domain, from DDS discovery.
struct SeenParticipant {
  std::string name;      // what it announces ("<service>@<host>"), may be empty
  std::string identity;  // under DDS Security, the identity it authenticated as
  bool refused = false;  // it failed authentication (Fast DDS reports these)
};

// Everything heard while listening. Sources are header.source, "<service>@<host>".
struct Observed {
  std::map<std::string, Heard<msg::ServiceStatus>> services;  // by source
  std::map<std::string, Heard<msg::LauncherStatus>> launchers;  // by host
  std::map<std::string, Heard<msg::LoopStats>> loops;          // by source
  std::vector<Heard<msg::Diagnostic>> diagnostics;             // in arrival order
  std::map<std::string, msg::EStop> estops;                    // latest by source
  std::map<std::string, Heard<msg::BridgeStatus>> bridges;    // by source
  launcher::ClockOffsetEstimator clocks;
  std::map<std::string, SeenParticipant> participants;         // by GUID prefix
  std::string self;                                             // this tool's participant name
  std::int64_t listen_start_ns = 0;                            // CLOCK_MONOTONIC

  // Every sample goes through here: it feeds the clock estimate of its host.
  void stamp(const msg::MessageHeader& h, std::int64_t receive_wall_ns, std::int64_t now_ns);
};

enum class Verdict {
  Up,        // running and reporting
  Starting,  // started, not ready yet (or waiting for its dependencies)
  Finished,  // exited cleanly under restart: never (a scenario at its end)
  Down,      // exited, restarting, gave up, or its reports stopped
  Missing,   // expected by the deployment, never heard of
};
const char* to_string(Verdict v);
bool is_problem(Verdict v);

struct ServiceRow {
  std::string name;
  Verdict verdict = Verdict::Missing;
  std::string state;     // what the verdict rests on, e.g. "restarting (restart 1)", "silent 4.2 s"
  int pid = 0;
  double up_s = -1;      // since the process started; < 0 unknown
  int restarts = -1;     // < 0 unknown (no launcher)
  std::string vendor;
  std::string loop;      // "RT 80, p99 41 us, 0 overruns of 12100" for a service with LoopStats
  bool expected = true;  // in the deployment (or no deployment given)
  std::int64_t identity_not_after_ns = -1;  // DDS Security: its identity's end; 0 none; -1 not heard
  std::string holding;   // what it holds the vehicle for (ServiceStatus.holding), "" nothing
};

struct HostReport {
  std::string name;
  std::string address;   // from the deployment, if given
  bool local = false;    // the host chassis-status runs on
  std::string launcher;  // "pid 812, up 2m03s" / "silent 5.1 s" / "not heard"
  std::optional<launcher::ClockOffsetEstimator::Estimate> clock;
  bool clock_off = false;
  // DDS Security on the host, from its processes' reports: "on", "off",
  // "mixed" (some processes with an identity, some without), "" not heard.
  std::string security;
  std::int64_t launcher_identity_not_after_ns = 0;
  std::vector<ServiceRow> services;
  std::vector<std::string> diagnostics;  // warnings and worse heard while listening, newest first
};

struct Report {
  std::string deployment;  // name, or "" without a file
  std::vector<HostReport> hosts;
  std::vector<std::string> estops;    // "fuzzy_pid@controller: wheel targets lost ..."
  // One line per bridge heard lately: clients, channels, what its flow
  // control dropped, per channel and per client.
  std::vector<std::string> bridges;
  std::vector<std::string> problems;  // one line per expected service not up, per bad clock
  // Participants on the domain that are not the deployment's (with a
  // deployment only): "<name> (GUID <prefix>)", "refused by authentication".
  std::vector<std::string> strangers;
};

struct Settings {
  double stale_s = 3.0;             // a report older than this is silence (they come every second)
  double max_clock_offset_ms = 5.0;
  std::string local_host;           // for "(this host)"
  std::size_t diagnostics_per_host = 6;
  double identity_warn_days = 30;   // an identity that ends sooner is a problem (re-issue it)
};

// Judges what was heard; `deployment` (optional) says what should run where.
Report evaluate(const Observed& heard, const launcher::Deployment* deployment, const Settings& settings,
                std::int64_t now_ns, std::int64_t now_wall_ns);

std::string render(const Report& r, bool color);

}  // namespace chassis::status
