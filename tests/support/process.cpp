#include "chassis/testing/process.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

extern char** environ;

#ifndef CHASSIS_BINARY_DIR
#error "CHASSIS_BINARY_DIR must be defined by the build"
#endif

namespace chassis::testing {

Process::Process(std::vector<std::string> argv, std::map<std::string, std::string> env) : argv_(std::move(argv)) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group, so a test's Ctrl-C does not reach children twice and
  // children can be signalled as a group.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);

  std::map<std::string, std::string> merged;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv = *e;
    const auto eq = kv.find('=');
    if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (auto& [k, v] : env) merged[k] = v;
  std::vector<std::string> env_strings;
  for (auto& [k, v] : merged) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);

  const int rc = posix_spawn(&pid_, args[0], &fa, &attr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw std::runtime_error("cannot start " + argv_[0] + ": " + std::strerror(rc));
  }
  out_fd_ = fds[0];
  reader_ = std::thread([this] {
    char buf[4096];
    while (true) {
      const ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n <= 0) break;
      std::lock_guard lock(mutex_);
      output_.append(buf, static_cast<std::size_t>(n));
    }
    drained_ = true;
  });
}

Process::~Process() {
  if (!exited_ && pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (reader_.joinable()) reader_.join();
  if (out_fd_ >= 0) close(out_fd_);
}

void Process::reap(int status) {
  exited_ = true;
  exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool Process::running() {
  if (exited_) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) reap(status);
  return !exited_;
}

void Process::signal(int sig) {
  if (running()) kill(pid_, sig);
}

int Process::wait(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= until) return -1;
    std::this_thread::sleep_for(5ms);
  }
  // Its last lines may still be in the pipe (or held by a child it left).
  if (!drain_waited_) {
    drain_waited_ = true;
    const auto drain_until = std::chrono::steady_clock::now() + 2s;
    while (!drained_ && std::chrono::steady_clock::now() < drain_until) std::this_thread::sleep_for(1ms);
  }
  return exit_status_;
}

int Process::stop(std::chrono::milliseconds grace) {
  signal(SIGTERM);
  const int rc = wait(grace);
  if (rc != -1) return rc;
  signal(SIGKILL);
  return wait(5000ms);
}

std::string Process::output() const {
  std::lock_guard lock(mutex_);
  return output_;
}

bool Process::wait_for_output(std::string_view needle, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (output().find(needle) != std::string::npos) return true;
    std::this_thread::sleep_for(10ms);
  }
  return output().find(needle) != std::string::npos;
}

std::string Process::command() const {
  std::string s;
  for (const auto& a : argv_) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string bin(std::string_view name) { return std::string(CHASSIS_BINARY_DIR) + "/bin/" + std::string(name); }
std::string test_bin(std::string_view name) {
  return std::string(CHASSIS_BINARY_DIR) + "/tests/" + std::string(name);
}

std::string source_path(std::string_view relative) {
  return std::string(CHASSIS_SOURCE_DIR) + "/" + std::string(relative);
}

std::string distributor_config() {
  return "vehicle: " + source_path("deploy/vehicles/table1.yaml") +
         "\nlimits:\n  max_speed_mps: 3.0\n  max_yaw_rate_radps: 1.5\n  max_accel_mps2: 3.0\n"
         "  max_yaw_accel_radps2: 3.0\n  max_wheel_speed_measured_radps: 30.0\n";
}

TempDir::TempDir() {
  std::string templ = (std::filesystem::temp_directory_path() / "chassis-test-XXXXXX").string();
  if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::write(std::string_view name, std::string_view text) const {
  const std::string p = path_ + "/" + std::string(name);
  std::ofstream(p) << text;
  return p;
}

std::map<std::string, std::string> DdsIsolation::env() const {
  return {{"CHASSIS_DDS_DOMAIN", std::to_string(domain)}, {"CHASSIS_DDS_PARTITION", partition}};
}

std::string find_node() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"}) {
    const std::string p = std::string(dir) + "/node";
    if (std::filesystem::exists(p)) return p;
  }
  if (const char* path = std::getenv("PATH")) {
    const std::string s = path;
    for (std::size_t a = 0, b; a <= s.size(); a = b + 1) {
      b = s.find(':', a);
      if (b == std::string::npos) b = s.size();
      const std::string p = s.substr(a, b - a) + "/node";
      if (std::filesystem::exists(p)) return p;
    }
  }
  return {};
}

std::string js_clients_missing() {
  if (find_node().empty()) return "Node.js not found: the tests of tests/js need `node` on PATH";
  if (!std::filesystem::exists(source_path("tests/js/node_modules/@foxglove"))) {
    return "tests/js/node_modules missing: run `npm ci` in tests/js (tools/test.sh does)";
  }
  return {};
}

DdsIsolation isolate_dds() {
  std::string name = "chassis";
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    name = std::string(info->test_suite_name()) + "." + info->name();
  }
  // Domains 1..200; 0 stays free for a person's own stack on the same machine.
  const auto domain = static_cast<std::uint32_t>(1 + std::hash<std::string>{}(name) % 200);
  return {domain, "test-" + std::to_string(getpid()) + "-" + std::to_string(std::hash<std::string>{}(name) % 100000)};
}

void clean_fastdds_shm() {
  // `fastdds shm clean` (fastdds-tools) removes only segments whose owners
  // are gone.
  const int rc = std::system("command -v fastdds >/dev/null 2>&1 && fastdds shm clean >/dev/null 2>&1");
  (void)rc;  // nothing to clean, or fastdds-tools missing: either way nothing to do
}

}  // namespace chassis::testing
