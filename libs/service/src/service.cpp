#include "chassis/service/service.hpp"

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <utility>
#include <thread>

#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::service {
namespace {

// Thrown for --help and bad command lines; carries the exit code.
struct Exit {
  int code;
};

CommandLine parse_command_line(int argc, char** argv, std::string_view default_name, std::string_view summary) {
  CommandLine line;
  const std::string name(default_name);
  cli::App app{name, name + " — " + std::string(summary), kDdsHelp};
  add_options(app, line);
  if (auto code = app.parse_command_line(argc, argv)) throw Exit{*code};
  return line;
}

config::Node load_config(const CommandLine& a) {
  if (!a.config) return config::Node::parse("{}", "<no configuration file>");
  return config::Node::load_file(*a.config);
}

// The configuration's `dds:` section over the environment's settings.
dds::ParticipantOptions participant_options(const config::Node& root, const std::string& name,
                                            const std::filesystem::path& base) {
  auto o = dds::ParticipantOptions::from_environment(name);
  if (auto d = root.child("dds")) {
    o.vendor = d->get_enum_or<dds::Vendor>("vendor", o.vendor,
                                           {{"fastdds", dds::Vendor::FastDds}, {"cyclonedds", dds::Vendor::CycloneDds}});
    o.domain_id = d->get_or<std::uint32_t>("domain", o.domain_id, config::in_range(0u, 232u));
    o.partition = d->get_or<std::string>("partition", o.partition);
    if (auto xml = d->find<std::string>("vendor_config")) o.vendor_config = *xml;
    // An identity directory (chassis-security), relative to this file.
    if (auto dir = d->find<std::string>("security")) {
      const std::filesystem::path p(*dir);
      o.security = dds::SecurityFiles::in_directory((p.is_absolute() ? p : base / p).string());
    }
  }
  return o;
}

}  // namespace

const char* const kDdsHelp =
    "DDS: CHASSIS_DDS=fastdds|cyclonedds, CHASSIS_DDS_DOMAIN, CHASSIS_DDS_PARTITION,\n"
    "CHASSIS_DDS_CONFIG (vendor XML), CHASSIS_DDS_SECURITY (identity directory, docs/security.md);\n"
    "a `dds:` section in the configuration overrides them.";

void add_options(CLI::App& app, CommandLine& line) {
  app.add_option("--config", line.config, "YAML configuration (see the service's README)")->type_name("FILE");
  app.add_option("--name", line.name, "service name in logs and message headers (default: the service's)")
      ->type_name("NAME");
}

std::string host_name() {
  if (const char* h = std::getenv("CHASSIS_HOST"); h != nullptr && *h != '\0') return h;
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

bool notify_systemd(std::string_view state) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || *path == '\0') return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::size_t n = std::strlen(path);
  if (n >= sizeof addr.sun_path) return false;
  std::memcpy(addr.sun_path, path, n);
  if (addr.sun_path[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + n);
  const ssize_t sent = sendto(fd, state.data(), state.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&addr), len);
  close(fd);
  return sent == static_cast<ssize_t>(state.size());
}

// Publishes this process's ServiceStatus from a thread of its own: at once
// when the state changes, otherwise once a second, so that a reader can tell
// a silent process from a live one and estimate this host's clock offset
// from fresh header stamps.
class Service::StatusReporter {
 public:
  StatusReporter(const Service& owner, const dds::Participant& p, const std::atomic<msg::ServiceState>& state)
      : state_(state), writer_(topics::writer(p, topics::service_status)) {
    sample_.service = owner.service_name();
    sample_.host = host_name();
    sample_.pid = static_cast<std::int32_t>(getpid());
    sample_.start_stamp_ns = clock::wall_ns();
    sample_.vendor = dds::to_string(p.vendor());
    sample_.domain = p.options().domain_id;
    if (p.identity()) {
      sample_.identity_not_after_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(p.identity()->not_after.time_since_epoch()).count();
    }
    thread_ = std::thread([this] { run(); });
  }
  ~StatusReporter() {
    exiting_ = true;
    thread_.join();
  }
  StatusReporter(const StatusReporter&) = delete;
  StatusReporter& operator=(const StatusReporter&) = delete;

  void set_holding(std::string_view why) {
    std::lock_guard lock(holding_mutex_);
    if (holding_ == why) return;
    holding_ = std::string(why);
    holding_changed_ = true;
  }

 private:
  void run() {
    auto next = std::chrono::steady_clock::now();
    msg::ServiceState published = state_.load();
    sample_.state = published;
    while (true) {
      const bool exiting = exiting_.load();
      const auto now = std::chrono::steady_clock::now();
      const auto state = state_.load();
      bool holding_changed = false;
      {
        std::lock_guard lock(holding_mutex_);
        holding_changed = std::exchange(holding_changed_, false);
        sample_.holding = holding_;
      }
      if (state != published || holding_changed || now >= next || exiting) {
        sample_.state = state;
        writer_.write(sample_);
        published = state;
        next = now + std::chrono::seconds(1);
      }
      if (exiting) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  const std::atomic<msg::ServiceState>& state_;
  dds::Writer<msg::ServiceStatus> writer_;
  msg::ServiceStatus sample_{};
  std::mutex holding_mutex_;
  std::string holding_;
  bool holding_changed_ = false;
  std::atomic<bool> exiting_{false};
  std::thread thread_;
};

// Blocks SIGINT/SIGTERM in the calling thread (and so in every thread created
// after it: DDS vendor threads) and waits for them in a thread of its own.
class Service::SignalWaiter {
 public:
  explicit SignalWaiter(Service& owner) {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this, &owner] {
      int sig = 0;
      while (sigwait(&set_, &sig) == 0) {
        if (exiting_) return;
        log::info("received %s, stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
        owner.request_stop();
      }
    });
  }
  ~SignalWaiter() {
    exiting_ = true;
    pthread_kill(thread_.native_handle(), SIGTERM);  // wakes sigwait; ignored because exiting_
    thread_.join();
  }

 private:
  sigset_t set_{};
  std::atomic<bool> exiting_{false};
  std::thread thread_;
};

Service::Service(int argc, char** argv, std::string_view default_name, std::string_view summary)
    : config_(config::Node::parse("{}", "<none>")) {
  start(parse_command_line(argc, argv, default_name, summary), default_name);
}

Service::Service(const CommandLine& line, std::string_view default_name) : config_(config::Node::parse("{}", "<none>")) {
  start(line, default_name);
}

void Service::start(const CommandLine& a, std::string_view default_name) {
  // Before any DDS thread exists, so that only our thread sees the signals.
  signals_ = std::make_unique<SignalWaiter>(*this);
  service_ = a.name.empty() ? std::string(default_name) : a.name;
  name_ = service_ + "@" + host_name();
  if (const char* r = std::getenv("CHASSIS_RESTARTS"); r != nullptr) restarts_ = std::atoi(r);
  log::set_component(service_);
  config_path_ = a.config;
  config_ = load_config(a);
  auto options = participant_options(
      config_, name_, config_path_ ? std::filesystem::absolute(*config_path_).parent_path() : std::filesystem::path("."));
  participant_ = std::make_unique<dds::Participant>(options);
  diagnostics_ = topics::writer(*participant_, topics::diagnostics);
  status_ = std::make_unique<StatusReporter>(*this, *participant_, state_);
  log::info("DDS %s, domain %u%s%s%s%s", std::string(dds::to_string(options.vendor)).c_str(), options.domain_id,
            options.partition.empty() ? "" : ", partition ", options.partition.c_str(),
            participant_->secure() ? ", DDS Security as " : "",
            participant_->secure() ? participant_->identity()->name.c_str() : "");
}

void Service::set_holding(std::string_view why) {
  if (status_) status_->set_holding(why);
}

Service::~Service() {
  request_stop();
  status_.reset();  // its last report says STOPPING
}

std::filesystem::path Service::resolve_path(const std::string& path) const {
  std::filesystem::path p(path);
  if (p.is_absolute() || !config_path_) return p;
  return config_path_->parent_path() / p;
}

void Service::diagnose(msg::DiagnosticLevel level, std::string_view key, std::uint32_t code, const char* fmt, ...) {
  char text[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(text, sizeof text, fmt, args);
  va_end(args);

  int suppressed = 0;
  {
    std::lock_guard lock(diag_mutex_);
    auto it = repeats_.find(key);
    if (it == repeats_.end()) it = repeats_.emplace(std::string(key), Repeat{}).first;
    const auto now = std::chrono::steady_clock::now();
    if (it->second.last != std::chrono::steady_clock::time_point{} && now - it->second.last < repeat_interval_) {
      ++it->second.suppressed;
      return;
    }
    suppressed = it->second.suppressed;
    it->second = {now, 0};
  }
  std::string message = text;
  if (suppressed > 0) message += " (" + std::to_string(suppressed) + " more since last report)";
  const auto log_level = level >= msg::DiagnosticLevel::Error ? log::Level::Error
                         : level == msg::DiagnosticLevel::Warn ? log::Level::Warn
                                                               : log::Level::Info;
  log::write(log_level, "%.*s: %s", static_cast<int>(key.size()), key.data(), message.c_str());
  msg::Diagnostic d{};
  d.level = level;
  d.code = code;
  d.key = key;
  d.message = message;
  diagnostics_.write(d);
}

void Service::ready() {
  std::printf("%s ready\n", service_.c_str());
  std::fflush(stdout);
  log::info("ready");
  auto expected = msg::ServiceState::Starting;
  state_.compare_exchange_strong(expected, msg::ServiceState::Ready);
  notify_systemd("READY=1");
}

void Service::request_stop() {
  {
    std::lock_guard lock(stop_mutex_);
    if (!stop_) notify_systemd("STOPPING=1");
    stop_ = true;
  }
  state_ = msg::ServiceState::Stopping;
  stop_cv_.notify_all();
}

bool Service::wait_for_stop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(stop_mutex_);
  return stop_cv_.wait_for(lock, timeout, [&] { return stop_.load(); });
}

namespace {

int guarded(const std::function<int()>& f) {
  try {
    return f();
  } catch (const Exit& e) {
    return e.code;
  } catch (const config::Error& e) {
    log::error("configuration error: %s", e.what());
    return exit_code::kConfig;
  } catch (const dds::Error& e) {
    log::error("DDS error: %s", e.what());
    return exit_code::kUnavailable;
  } catch (const std::exception& e) {
    log::error("%s", e.what());
    return exit_code::kSoftware;
  }
}

}  // namespace

int run(int argc, char** argv, std::string_view default_name, std::string_view summary,
        const std::function<int(Service&)>& body) {
  return guarded([&] {
    Service s(argc, argv, default_name, summary);
    return body(s);
  });
}

int run(const CommandLine& line, std::string_view default_name, const std::function<int(Service&)>& body) {
  return guarded([&] {
    Service s(line, default_name);
    return body(s);
  });
}

}  // namespace chassis::service
