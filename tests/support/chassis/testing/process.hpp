// Child processes for multi-process tests: start the real executables, read
// what they print, and stop every one of them, with every wait bounded.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace chassis::testing {

using namespace std::chrono_literals;

class Process {
 public:
  // Starts argv[0] (a path) with the current environment plus `env`.
  // stdout and stderr are captured together.
  explicit Process(std::vector<std::string> argv, std::map<std::string, std::string> env = {});
  ~Process();  // SIGKILLs the child if it still runs, and reaps it
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running();
  void signal(int sig);
  // Exit code; 128 + signal number if killed; -1 if still running at timeout.
  // Once it has exited, output() holds everything it printed (the reader is
  // given up to 2 s more to drain the pipe).
  int wait(std::chrono::milliseconds timeout);
  // SIGTERM, then SIGKILL after `grace`; returns the exit status as wait().
  int stop(std::chrono::milliseconds grace = 3000ms);

  [[nodiscard]] std::string output() const;
  // True once `needle` has appeared in the output.
  bool wait_for_output(std::string_view needle, std::chrono::milliseconds timeout);
  // The command line, for messages.
  [[nodiscard]] std::string command() const;

 private:
  void reap(int status);

  std::vector<std::string> argv_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool exited_ = false;
  int exit_status_ = -1;
  mutable std::mutex mutex_;
  std::string output_;
  std::atomic<bool> drained_{false};  // the reader saw the pipe's end
  bool drain_waited_ = false;
  std::thread reader_;
};

// Absolute path of one of the project's built executables (build/bin/<name>).
std::string bin(std::string_view name);
// Absolute path of a test helper executable (build/tests/<name>).
std::string test_bin(std::string_view name);

// Node.js for the tests that run the JS clients of tests/js: /usr/bin,
// /usr/local/bin, then PATH; empty when there is none.
std::string find_node();
// Why the JS clients cannot run (no Node.js, or tests/js/node_modules not
// installed: tools/test.sh runs `npm ci` there); empty when they can.
std::string js_clients_missing();

// Absolute path of a file in the source tree (deploy/vehicles/table1.yaml).
std::string source_path(std::string_view relative);

// A distributor configuration for tests that start one: the Table 1
// vehicle, limits wide enough for any scenario they drive.
std::string distributor_config();

// A fresh temporary directory for one test, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  // Writes `text` to path()/name and returns the full path.
  std::string write(std::string_view name, std::string_view text) const;

 private:
  std::string path_;
};

// A DDS domain id and partition for one test: the domain from the test's
// name (so the same test always gets the same one), the partition unique to
// this process, so tests that ctest runs in parallel never see each other.
struct DdsIsolation {
  std::uint32_t domain;
  std::string partition;
  // Environment for child processes: CHASSIS_DDS_DOMAIN, CHASSIS_DDS_PARTITION.
  [[nodiscard]] std::map<std::string, std::string> env() const;
};
DdsIsolation isolate_dds();

// Removes the shared-memory segments that a SIGKILLed Fast DDS process left in
// /dev/shm (segments still in use by live processes are kept).
void clean_fastdds_shm();

}  // namespace chassis::testing
