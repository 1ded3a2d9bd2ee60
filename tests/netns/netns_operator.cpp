// netns_operator: a remote-controlled operator for the multi-host tests. It
// publishes OperatorInput at 50 Hz, as teleop would, from a state the test
// changes by writing lines to a FIFO:
//
//   drive VX VY WZ   deadman held, direct body velocity (m/s, m/s, rad/s), mode omni
//   release          deadman released, everything zero
//   reset            the reset button pressed for 100 ms (one rising edge), then let go
//
// It prints "operator ready" once a reader (the planner) has matched, and
// "applied <line>" after each command. DDS settings from the environment
// (CHASSIS_DDS*, CHASSIS_DDS_CONFIG_DIR, CHASSIS_HOST), as any service.
//
//   netns_operator FIFO
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"

namespace cs = chassis;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  std::string fifo;
  cs::cli::App app("netns_operator", "netns_operator — a remote-controlled operator for the multi-host tests");
  app.add_option("fifo", fifo, "the FIFO the test writes commands to")->type_name("FIFO")->required();
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  // O_RDWR: the FIFO never reports end-of-file between the test's writes.
  const int fd = open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) {
    std::perror(fifo.c_str());
    return cs::exit_code::kNoInput;
  }
  // It stands in for the deployment's teleop (skipped), so it is the
  // operator console the services admit (CHASSIS_OPERATORS).
  cs::dds::Participant p(cs::dds::ParticipantOptions::from_environment("teleop@" + cs::service::host_name()));
  auto writer = cs::topics::writer(p, cs::topics::operator_input);

  cs::msg::OperatorInput in{};
  in.input = cs::msg::InputSource::Scenario;
  in.mode = cs::msg::DriveMode::Omni;
  in.direct_velocity = true;
  bool announced = false;
  int reset_cycles = 0;
  std::string pending;
  const timespec period{0, 20'000'000};
  while (true) {
    timespec t = period;
    if (sigtimedwait(&set, nullptr, &t) >= 0) return cs::exit_code::kOk;
    char buf[256];
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0) pending.append(buf, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      std::istringstream words(line);
      std::string cmd;
      words >> cmd;
      if (cmd == "drive") {
        words >> in.vx_mps >> in.vy_mps >> in.wz_radps;
        in.deadman = true;
      } else if (cmd == "release") {
        in.vx_mps = in.vy_mps = in.wz_radps = 0;
        in.deadman = false;
      } else if (cmd == "reset") {
        reset_cycles = 5;
      } else {
        std::printf("unknown command '%s'\n", line.c_str());
        std::fflush(stdout);
        continue;
      }
      std::printf("applied %s\n", line.c_str());
      std::fflush(stdout);
    }
    in.reset = reset_cycles > 0;
    if (reset_cycles > 0) --reset_cycles;
    writer.write(in);
    if (!announced && writer.matched() > 0) {
      announced = true;
      std::printf("operator ready\n");
      std::fflush(stdout);
    }
  }
}
