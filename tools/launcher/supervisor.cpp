#include "supervisor.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <ctime>
#include <map>
#include <stdexcept>

#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/topics.hpp"
#include "keystore.hpp"

extern char** environ;

namespace chassis::launcher {
namespace {

constexpr const char* kReset = "\033[0m";
const char* kColors[] = {"\033[36m", "\033[33m", "\033[32m", "\033[35m", "\033[34m", "\033[96m", "\033[93m"};

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  return buf;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

bool failed(int status) { return !(WIFEXITED(status) && WEXITSTATUS(status) == 0); }

}  // namespace

dds::ParticipantOptions participant_options_for(const Deployment& d, const HostSpec& host, std::string name,
                                                const std::filesystem::path& dds_config_dir,
                                                const std::string& identity) {
  auto o = dds::ParticipantOptions::from_environment(std::move(name));
  const DdsSettings s = d.dds_for_host(host.name);
  if (s.vendor) o.vendor = *dds::parse_vendor(*s.vendor);
  if (s.domain) o.domain_id = *s.domain;
  if (s.partition) o.partition = *s.partition;
  if (!dds_config_dir.empty()) o.vendor_config_dir = dds_config_dir.string();
  if (d.secured()) o.security = dds::SecurityFiles::in_directory(identity_dir(d.keystore, host.name, identity).string());
  return o;
}

Supervisor::Supervisor(const Deployment& deployment, const HostSpec& host, SupervisorOptions options)
    : deployment_(deployment), host_(host), options_(std::move(options)) {
  std::filesystem::create_directories(options_.log_dir);
  own_log_ = std::fopen((options_.log_dir / "launcher.log").c_str(), "a");
  // Signals arrive as events in the loop, not as handlers: nothing races.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGCHLD);
  sigprocmask(SIG_BLOCK, &set, nullptr);
  signal_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  if (signal_fd_ < 0 || epoll_fd_ < 0) throw std::runtime_error(std::string("launcher: ") + std::strerror(errno));
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = signal_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, signal_fd_, &ev);

  int color = 0;
  for (const auto* s : deployment_.services_on(host_.name)) {
    Child c;
    c.spec = s;
    c.color = color++ % static_cast<int>(std::size(kColors));
    c.log = std::fopen((options_.log_dir / (s->name + ".log")).c_str(), "a");
    children_.push_back(c);
  }
  if (children_.size() > msg::LauncherStatus{}.children.size()) {
    throw std::runtime_error("host " + host_.name + " runs " + std::to_string(children_.size()) +
                             " services; LauncherStatus reports at most " +
                             std::to_string(msg::LauncherStatus{}.children.size()));
  }

  // After sigprocmask above: the vendor's threads inherit the blocked mask.
  start_wall_ns_ = clock::wall_ns();
  // Named as its identity under DDS Security: what it writes (the shutdown
  // e-stop and its release) carries the source the writer authenticates as,
  // which every EStopMonitor checks.
  participant_ = std::make_unique<dds::Participant>(
      participant_options_for(deployment_, host_, "launcher@" + host_.name, options_.dds_config_dir,
                              "launcher@" + host_.name));
  status_writer_ = topics::writer(*participant_, topics::launcher_status);
  diagnostics_ = topics::writer(*participant_, topics::diagnostics);
  // The other hosts' launchers: their reports' stamps against our clock.
  peers_ = dds::Reader<msg::LauncherStatus>(
      *participant_, topics::launcher_status.name, topics::launcher_status.qos.with_depth(16),
      [this](const msg::LauncherStatus& m, const dds::SampleInfo& info) {
        if (m.host.str() == host_.name) return;
        std::lock_guard lock(clock_mutex_);
        clocks_.add(m.host.str(), m.header.stamp_ns, info.receive_stamp_ns, clock::monotonic_ns());
      });
  estop_ = std::make_unique<service::EStopSwitch>(*participant_);
  wheels_ = topics::reader(*participant_, topics::wheel_state, [this](const msg::WheelState& w, const dds::SampleInfo&) {
    double fastest = 0;
    for (double v : w.speed_radps) fastest = std::max(fastest, std::isfinite(v) ? std::abs(v) : 1e9);
    std::lock_guard lock(wheels_mutex_);
    wheels_max_radps_ = fastest;
    wheels_rx_ns_ = clock::monotonic_ns();
  });
}

Supervisor::~Supervisor() {
  for (auto& c : children_) {
    if (c.pid > 0) {
      kill(-c.pid, SIGKILL);
      waitpid(c.pid, nullptr, 0);
    }
    if (c.out_fd >= 0) close(c.out_fd);
    if (c.log != nullptr) std::fclose(c.log);
  }
  if (own_log_ != nullptr) std::fclose(own_log_);
  if (signal_fd_ >= 0) close(signal_fd_);
  if (epoll_fd_ >= 0) close(epoll_fd_);
}

void Supervisor::say(const char* fmt, ...) {
  char buf[1024];
  va_list a;
  va_start(a, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, a);
  va_end(a);
  const std::string stamp = timestamp();
  // The launcher's own lines reach the terminal even with echo off.
  std::fprintf(stdout, "%s[launch]%s %s %s\n", options_.color ? "\033[1m" : "", options_.color ? kReset : "",
               stamp.c_str(), buf);
  std::fflush(stdout);
  if (own_log_ != nullptr) {
    std::fprintf(own_log_, "%s %s\n", stamp.c_str(), buf);
    std::fflush(own_log_);
  }
}

bool Supervisor::spawn(Child& c) {
  const ServiceSpec& s = *c.spec;
  std::vector<std::string> argv = command_line(s);

  // The launcher's own environment, under what the deployment sets.
  std::map<std::string, std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (auto& [k, v] : service_environment(deployment_, host_, s, options_.dds_config_dir)) env[k] = std::move(v);
  env["CHASSIS_RESTARTS"] = std::to_string(c.restarts);  // a restarted controller says so

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    say("cannot start %s: pipe: %s", s.name.c_str(), std::strerror(errno));
    return false;
  }
  // Everything the child needs is prepared before fork: after it, only
  // async-signal-safe calls.
  std::vector<std::string> env_strings;
  for (auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp, args;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  for (int cpu : s.cpus) CPU_SET(cpu, &cpus);
  sched_param process_sched{};
  process_sched.sched_priority = s.process_priority;

  const pid_t pid = fork();
  if (pid < 0) {
    say("cannot start %s: fork: %s", s.name.c_str(), std::strerror(errno));
    close(fds[0]);
    close(fds[1]);
    return false;
  }
  if (pid == 0) {
    setpgid(0, 0);  // its own group: signals reach all its processes, and a Ctrl-C at our terminal only us
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    // Nothing of ours leaks into the service: not the DDS sockets (which would
    // keep our ports bound after we exit), not the other children's pipes.
    close_range(3, ~0U, 0);
    if (!s.cpus.empty() && sched_setaffinity(0, sizeof cpus, &cpus) != 0) {
      const char msg[] = "launcher: sched_setaffinity failed\n";
      (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    }
    // The whole process (every thread it makes, DDS's included) under
    // SCHED_FIFO at process_priority, as systemd's CPUSchedulingPolicy=fifo
    // would put it; an RT service raises its loop to CHASSIS_RT_PRIORITY
    // itself. Refused (no CAP_SYS_NICE or RLIMIT_RTPRIO): said, and it runs
    // at normal priority, which an RT service reports in its LoopStats.
    if (s.process_priority > 0 && sched_setscheduler(0, SCHED_FIFO, &process_sched) != 0) {
      const char msg[] = "launcher: SCHED_FIFO for the process was refused (no CAP_SYS_NICE or RLIMIT_RTPRIO); "
                         "running at normal priority\n";
      (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    }
    execve(args[0], args.data(), envp.data());
    const char msg[] = "launcher: exec failed\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(chassis::exit_code::kExecFailed);
  }
  setpgid(pid, pid);  // also from here, so it holds before we signal the group
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  c.ready = s.ready_line.empty();
  c.state = c.ready ? msg::ChildState::Running : msg::ChildState::Starting;
  c.started = std::chrono::steady_clock::now();
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = c.out_fd;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c.out_fd, &ev);
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  say("started %s (pid %d): %s", s.name.c_str(), pid, cmd.c_str());
  publish_status();
  return true;
}

Supervisor::Child* Supervisor::find(pid_t pid) {
  for (auto& c : children_) {
    if (c.pid == pid) return &c;
  }
  return nullptr;
}

void Supervisor::flush_line(Child& c, const std::string& line) {
  if (!c.ready && !c.spec->ready_line.empty() && line.find(c.spec->ready_line) != std::string::npos) {
    c.ready = true;
    c.state = msg::ChildState::Running;
    publish_status();
  }
  if (c.log != nullptr) {
    std::fprintf(c.log, "%s\n", line.c_str());
    std::fflush(c.log);
  }
  if (options_.echo) {
    if (options_.color) {
      std::fprintf(stdout, "%s[%s]%s %s\n", kColors[c.color], c.spec->name.c_str(), kReset, line.c_str());
    } else {
      std::fprintf(stdout, "[%s] %s\n", c.spec->name.c_str(), line.c_str());
    }
    std::fflush(stdout);
  }
}

void Supervisor::on_output(Child& c) {
  char buf[4096];
  while (true) {
    const ssize_t n = read(c.out_fd, buf, sizeof buf);
    if (n > 0) {
      c.partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = c.partial.find('\n')) != std::string::npos) {
        flush_line(c, c.partial.substr(0, nl));
        c.partial.erase(0, nl + 1);
      }
      continue;
    }
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      if (!c.partial.empty()) flush_line(c, c.partial);
      c.partial.clear();
      epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.out_fd, nullptr);
      close(c.out_fd);
      c.out_fd = -1;
    }
    return;
  }
}

void Supervisor::on_exit(Child& c, int status) {
  if (c.out_fd >= 0) on_output(c);  // whatever it printed last
  const ServiceSpec& s = *c.spec;
  c.pid = -1;
  c.ready = false;
  c.last_exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.last_signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  c.state = msg::ChildState::Exited;
  say("%s %s", s.name.c_str(), describe_status(status).c_str());
  if (stopping_) {
    publish_status();
    return;
  }
  if (s.name == options_.exit_with) {
    say("%s finished: stopping the host", s.name.c_str());
    if (failed(status)) result_ = exit_code::kFailure;
    stopping_ = true;
    publish_status();
    return;
  }
  const bool restart = s.restart == Restart::Always || (s.restart == Restart::OnFailure && failed(status));
  if (restart && c.restarts < s.max_restarts) {
    ++c.restarts;
    c.restart_pending = true;
    c.state = msg::ChildState::Restarting;
    c.restart_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(s.restart_delay_ms);
    say("restarting %s in %d ms (restart %d of %d)", s.name.c_str(), s.restart_delay_ms, c.restarts, s.max_restarts);
    publish_status();
    return;
  }
  if (restart) {
    say("%s: giving up after %d restarts", s.name.c_str(), c.restarts);
    c.state = msg::ChildState::GaveUp;
  }
  c.gave_up = true;
  if (s.required && (failed(status) || s.restart == Restart::Always)) {
    say("%s is required: stopping the host", s.name.c_str());
    result_ = exit_code::kFailure;
    stopping_ = true;
  }
  publish_status();
}

void Supervisor::publish_status() {
  if (!status_writer_) return;
  msg::LauncherStatus m{};
  m.host = host_.name;
  m.deployment = deployment_.name;
  m.pid = static_cast<std::int32_t>(getpid());
  m.start_stamp_ns = start_wall_ns_;
  m.stopping = stopping_;
  if (const auto& id = participant_->identity()) {
    m.identity_not_after_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(id->not_after.time_since_epoch()).count();
  }
  m.count = static_cast<std::uint32_t>(children_.size());
  for (std::size_t i = 0; i < children_.size(); ++i) {
    const Child& c = children_[i];
    auto& e = m.children[i];
    e.service = c.spec->name;
    e.state = c.state;
    e.pid = c.pid > 0 ? c.pid : 0;
    e.restarts = static_cast<std::uint32_t>(c.restarts);
    e.last_exit_code = c.last_exit_code;
    e.last_signal = c.last_signal;
    e.required = c.spec->required;
  }
  status_writer_.write(m);
  next_status_ = std::chrono::steady_clock::now() + std::chrono::seconds(1);
}

void Supervisor::check_clocks() {
  std::map<std::string, ClockOffsetEstimator::Estimate> estimates;
  {
    std::lock_guard lock(clock_mutex_);
    estimates = clocks_.estimates(clock::monotonic_ns());
  }
  for (const auto& [host, e] : estimates) {
    if (!e.conclusive()) continue;
    const bool off = std::abs(e.offset_ms) > deployment_.max_clock_offset_ms;
    bool& flagged = clock_flagged_[host];
    if (off == flagged) continue;
    flagged = off;
    msg::Diagnostic d{};
    d.key = "clock.offset";
    if (off) {
      d.level = msg::DiagnosticLevel::Warn;
      char text[192];
      std::snprintf(text, sizeof text,
                    "host %s's clock is %+.1f ms from %s's (limit %.1f ms): timestamps across hosts disagree; "
                    "check chrony/PTP (docs/deployment.md)",
                    host.c_str(), e.offset_ms, host_.name.c_str(), deployment_.max_clock_offset_ms);
      d.message = text;
      say("WARNING: %s", text);
    } else {
      d.level = msg::DiagnosticLevel::Info;
      char text[192];
      std::snprintf(text, sizeof text, "host %s's clock is back within %.1f ms of %s's (%+.2f ms)", host.c_str(),
                    deployment_.max_clock_offset_ms, host_.name.c_str(), e.offset_ms);
      d.message = text;
      say("%s", text);
    }
    diagnostics_.write(d);
  }
  next_clock_check_ = std::chrono::steady_clock::now() + std::chrono::seconds(2);
}

void Supervisor::periodic() {
  const auto now = std::chrono::steady_clock::now();
  if (now >= next_status_) publish_status();
  if (now >= next_clock_check_) check_clocks();
}

void Supervisor::pump(std::chrono::milliseconds timeout) {
  epoll_event events[16];
  const int n = epoll_wait(epoll_fd_, events, 16, static_cast<int>(timeout.count()));
  for (int i = 0; i < n; ++i) {
    const int fd = events[i].data.fd;
    if (fd == signal_fd_) {
      signalfd_siginfo si{};
      while (read(signal_fd_, &si, sizeof si) == sizeof si) {
        if (si.ssi_signo == SIGINT || si.ssi_signo == SIGTERM) {
          const char* name = si.ssi_signo == SIGINT ? "SIGINT" : "SIGTERM";
          if (!stopping_) {
            say("received %s: stopping", name);
          } else if (!hurry_) {
            say("received %s again: stopping without waiting for rest", name);
            hurry_ = true;
          }
          stopping_ = true;
        }
      }
      // SIGCHLD (or several merged): reap everything that ended.
      int status = 0;
      pid_t pid;
      while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
        if (Child* c = find(pid)) on_exit(*c, status);
      }
      continue;
    }
    for (auto& c : children_) {
      if (c.out_fd == fd) {
        on_output(c);
        break;
      }
    }
  }
  const auto now = std::chrono::steady_clock::now();
  for (auto& c : children_) {
    if (c.restart_pending && !stopping_ && now >= c.restart_at) {
      c.restart_pending = false;
      if (!spawn(c)) {
        c.gave_up = true;
        c.state = msg::ChildState::GaveUp;
      }
    }
  }
  periodic();
}

bool Supervisor::wait_ready(Child& c) {
  const auto deadline = c.started + std::chrono::milliseconds(c.spec->ready_timeout_ms);
  while (!c.ready) {
    if (stopping_) return false;
    if (c.pid < 0 && !c.restart_pending) {
      say("%s ended before it was ready; see %s", c.spec->name.c_str(),
          (options_.log_dir / (c.spec->name + ".log")).c_str());
      return false;
    }
    if (c.pid > 0 && std::chrono::steady_clock::now() > deadline) {
      say("%s not ready after %d ms (waiting for \"%s\"); see %s", c.spec->name.c_str(), c.spec->ready_timeout_ms,
          c.spec->ready_line.c_str(), (options_.log_dir / (c.spec->name + ".log")).c_str());
      return false;
    }
    pump(std::chrono::milliseconds(50));
  }
  return true;
}

void Supervisor::shutdown() {
  stopping_ = true;
  publish_status();
  bring_to_rest();
  // The operator side first (reverse start order: consumers before their
  // producers), so nothing commands the vehicle while its interface is
  // still up; the vehicle interface last, so the drives are held at rest
  // until nothing else runs.
  stop_children(false);
  stop_children(true);
  // This host's services are down; whatever runs on other hosts holds its
  // own latches (a controller whose targets went away stays stopped until a
  // reset), so the e-stop is not left engaged in their monitors for good.
  if (estop_ && estop_->engaged()) estop_->release();
}

void Supervisor::bring_to_rest() {
  bool any = false;
  for (const auto& c : children_) any = any || c.pid > 0;
  if (!any || !deployment_.shutdown.estop || !estop_) return;
  const auto& sd = deployment_.shutdown;
  estop_->engage("launcher@" + host_.name + " stopping the host");
  say("e-stop engaged; waiting for the vehicle to come to rest (at most %d ms)", sd.rest_timeout_ms);
  const std::int64_t engaged = clock::monotonic_ns();
  const std::int64_t deadline = engaged + static_cast<std::int64_t>(sd.rest_timeout_ms) * 1'000'000;
  // Rest: the wheels measured below rest_speed_radps after the e-stop, for
  // 200 ms; or no wheel state at all for 500 ms (no vehicle interface runs).
  std::int64_t still_since = 0;
  while (!hurry_) {
    const std::int64_t now = clock::monotonic_ns();
    double fastest = 0;
    std::int64_t rx = 0;
    {
      std::lock_guard lock(wheels_mutex_);
      fastest = wheels_max_radps_;
      rx = wheels_rx_ns_;
    }
    if (now - std::max(rx, engaged) > 500'000'000) {
      say("no wheel state on the bus: nothing to wait for");
      return;
    }
    if (rx > engaged && fastest < sd.rest_speed_radps) {
      if (still_since == 0) still_since = now;
      if (now - still_since >= 200'000'000) {
        say("the vehicle is at rest (%.0f ms after the e-stop)", static_cast<double>(now - engaged) * 1e-6);
        return;
      }
    } else {
      still_since = 0;
    }
    if (now >= deadline) {
      say("WARNING: the vehicle is not at rest after %d ms (fastest wheel %.2f rad/s): stopping anyway",
          sd.rest_timeout_ms, fastest);
      return;
    }
    pump(std::chrono::milliseconds(20));
  }
}

void Supervisor::stop_children(bool vehicle_interface) {
  int timeout_ms = 0;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->pid > 0 && it->spec->vehicle_interface == vehicle_interface) {
      kill(-it->pid, SIGTERM);
      timeout_ms = std::max(timeout_ms, it->spec->stop_timeout_ms);
    }
  }
  if (timeout_ms == 0) return;
  auto running = [&] {
    for (const auto& c : children_) {
      if (c.pid > 0 && c.spec->vehicle_interface == vehicle_interface) return true;
    }
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (running() && std::chrono::steady_clock::now() < deadline) pump(std::chrono::milliseconds(20));
  for (auto& c : children_) {
    if (c.pid > 0 && c.spec->vehicle_interface == vehicle_interface) {
      say("%s did not stop within %d ms: SIGKILL", c.spec->name.c_str(), c.spec->stop_timeout_ms);
      kill(-c.pid, SIGKILL);
    }
  }
  const auto kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (running() && std::chrono::steady_clock::now() < kill_deadline) pump(std::chrono::milliseconds(20));
}

int Supervisor::run() {
  say("deployment %s, host %s: %zu services; logs in %s; DDS Security %s%s", deployment_.name.c_str(),
      host_.name.c_str(), children_.size(), options_.log_dir.c_str(), deployment_.secured() ? "on, identities in " : "off",
      deployment_.secured() ? (deployment_.keystore / host_.name).c_str() : "");
  std::size_t up = 0;
  for (auto& c : children_) {
    if (stopping_) break;
    if (!spawn(c) || !wait_ready(c)) {
      if (stopping_) break;
      if (!c.spec->required) {
        // A view (a bridge whose port is taken, say): the vehicle runs on without it.
        say("%s is not required: the host runs on without it", c.spec->name.c_str());
        if (c.pid > 0) kill(-c.pid, SIGTERM);  // not ready in time: not half-running either
        continue;
      }
      result_ = exit_code::kFailure;
      break;
    }
    ++up;
  }
  if (!stopping_ && result_ == exit_code::kOk) {
    if (up == children_.size()) {
      say("all %zu services up", children_.size());
    } else {
      say("%zu of %zu services up (the others are not required)", up, children_.size());
    }
    std::printf("launch ready\n");
    std::fflush(stdout);
  }
  while (!stopping_ && result_ == exit_code::kOk) pump(std::chrono::milliseconds(100));
  shutdown();
  say("stopped%s", result_ == exit_code::kOk ? "" : " (a service failed)");
  return result_;
}

}  // namespace chassis::launcher
