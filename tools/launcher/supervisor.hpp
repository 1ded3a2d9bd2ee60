// Starts one host's services, keeps their logs, restarts them per policy and
// shuts every one of them down on SIGINT/SIGTERM, or when a service whose
// end ends the host ends (restart: never, --exit-with, a required one that
// gave up) — in a controlled order: e-stop, wait for the vehicle to come to
// rest (bounded), the operator side, the vehicle interface last.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "clock_offset.hpp"
#include "deployment.hpp"

namespace chassis::service {
class EStopSwitch;
}

namespace chassis::launcher {

struct SupervisorOptions {
  std::filesystem::path log_dir;  // <service>.log per service, launcher.log
  bool color = false;             // colour the terminal prefixes
  bool echo = true;               // copy service output to the terminal
  std::string exit_with;          // when this service exits, stop the host (its status decides ours)
  // The host's generated vendor XML (write_vendor_configs), handed to every
  // service as CHASSIS_DDS_CONFIG_DIR; empty: the shipped single-host files.
  std::filesystem::path dds_config_dir;
};

// The participant options of a process of `host`: the environment's
// CHASSIS_DDS* under the deployment's settings for the host, the generated
// configuration directory if there is one, and with security on the
// identity `identity` ("launcher@<host>", "status@<host>") of the keystore.
dds::ParticipantOptions participant_options_for(const Deployment& d, const HostSpec& host, std::string name,
                                                const std::filesystem::path& dds_config_dir,
                                                const std::string& identity);

class Supervisor {
 public:
  Supervisor(const Deployment& deployment, const HostSpec& host, SupervisorOptions options);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts everything, supervises until a stop, stops everything.
  // 0: clean stop (signal, or `exit_with` exited 0); 1: a service failed.
  int run();

 private:
  struct Child {
    const ServiceSpec* spec = nullptr;
    msg::ChildState state = msg::ChildState::Waiting;
    int last_exit_code = -1;
    int last_signal = 0;
    pid_t pid = -1;
    int out_fd = -1;
    std::string partial;  // output line not yet complete
    bool ready = false;
    int restarts = 0;
    std::chrono::steady_clock::time_point started{};
    std::chrono::steady_clock::time_point restart_at{};  // pending restart
    bool restart_pending = false;
    bool gave_up = false;
    std::FILE* log = nullptr;
    int color = 0;
  };

  bool spawn(Child& c);
  void pump(std::chrono::milliseconds timeout);  // one round of the event loop
  void on_output(Child& c);
  void on_exit(Child& c, int status);
  void flush_line(Child& c, const std::string& line);
  bool wait_ready(Child& c);
  void shutdown();
  // Shutdown's steps: the e-stop and the bounded wait for rest; SIGTERM to a
  // group of children and the wait for them (SIGKILL after their timeout).
  void bring_to_rest();
  void stop_children(bool vehicle_interface);
  void say(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  Child* find(pid_t pid);
  void publish_status();   // LauncherStatus now
  void check_clocks();     // warns about hosts whose clock is off
  void periodic();         // status and clock checks when due

  const Deployment& deployment_;
  const HostSpec& host_;
  SupervisorOptions options_;
  std::vector<Child> children_;
  int signal_fd_ = -1;
  int epoll_fd_ = -1;
  bool stopping_ = false;
  bool hurry_ = false;  // a second SIGINT/SIGTERM while stopping: no more waiting for rest
  int result_ = 0;  // chassis::exit_code: kOk, or kFailure once a service failed
  std::FILE* own_log_ = nullptr;

  // Health on DDS, created after the signal mask is in place so that no
  // vendor thread ever takes SIGINT/SIGTERM/SIGCHLD.
  std::int64_t start_wall_ns_ = 0;
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<msg::LauncherStatus> status_writer_;
  dds::Writer<msg::Diagnostic> diagnostics_;
  std::mutex clock_mutex_;
  ClockOffsetEstimator clocks_;
  dds::Reader<msg::LauncherStatus> peers_;
  // Controlled shutdown: this launcher's e-stop, and the wheels' measured speeds.
  std::unique_ptr<service::EStopSwitch> estop_;
  std::mutex wheels_mutex_;
  double wheels_max_radps_ = 0;          // of the latest WheelState
  std::int64_t wheels_rx_ns_ = 0;        // CLOCK_MONOTONIC when it arrived, 0 never
  dds::Reader<msg::WheelState> wheels_;
  std::map<std::string, bool> clock_flagged_;  // host -> currently reported as off
  std::chrono::steady_clock::time_point next_status_{};
  std::chrono::steady_clock::time_point next_clock_check_{};
};

}  // namespace chassis::launcher
