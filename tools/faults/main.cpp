// chassis-faults: the fault-injection matrix (docs/fault_injection.md) —
// every service of the sim stack × SIGKILL, SIGSTOP, SIGSTOP + SIGCONT and a
// launcher restart, a second publisher on every motion topic with valid,
// NaN, infinite, huge and opposite values, a stranger's reset, and Ctrl-C to
// the launcher, on both DDS vendors; a table of time to rest, peak speed
// after the fault and motion without a reset, judged against the bounds.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "cell.hpp"
#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif
#ifndef CHASSIS_DEPLOY_DIR
#error "CHASSIS_DEPLOY_DIR must be defined by the build"
#endif

namespace cf = chassis::faults;
namespace fs = std::filesystem;

namespace {

std::string stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string row(const cf::Cell& c, const cf::Result& r, const cf::Bounds& b) {
  std::string why;
  const bool ok = r.pass(c, b, &why);
  std::string what;
  switch (c.kind) {
    case cf::Cell::Kind::Signal: what = std::string(cf::to_string(c.target)) + " | " + cf::to_string(c.fault); break;
    case cf::Cell::Kind::Rogue: what = std::string("2nd publisher: ") + cf::to_string(c.topic) + " | " + cf::to_string(c.value); break;
    case cf::Cell::Kind::Release: what = std::string("after the operator's e-stop | ") + cf::to_string(c.release); break;
    case cf::Cell::Kind::Shutdown: what = "chassis-launch | Ctrl-C"; break;
  }
  auto opt = [](const std::optional<double>& v, int d) { return v ? fixed(*v, d) : std::string("—"); };
  std::string rest = r.rest_s ? fixed(*r.rest_s, 2) : (r.ran ? "never" : "—");
  return "| " + what + " | " + c.vendor + " | " + (r.ran ? fixed(r.speed_at_fault, 2) : "—") + " | " + rest + " | " +
         opt(r.rest_bound_s, 2) + " | " + (r.ran ? fixed(r.peak_after_mps, 2) : "—") + " | " +
         (c.kind == cf::Cell::Kind::Rogue ? std::string("—")
          : r.motion_without_reset        ? "**yes, " + fixed(r.moved_without_reset_m, 2) + " m**"
                                          : std::string("no")) +
         " | " +
         opt(r.redrive_peak_mps, 2) + " | " + (ok ? "pass" : "**FAIL**: " + why) + " |";
}

const char* kHeader =
    "| hit | fault | DDS | speed at fault (m/s) | time to rest (s) | bound (s) | peak after (m/s) | "
    "motion without reset | peak after reset (m/s) | verdict |\n|---|---|---|---|---|---|---|---|---|---|\n";

}  // namespace

int main(int argc, char** argv) {
  chassis::cli::App app("chassis-faults", "the fault-injection matrix on the simulated stack (docs/fault_injection.md)",
                        "Exit status: 0 every cell within its bounds, 1 a cell failed, 64 usage.");
  std::vector<std::string> vendors{"cyclonedds", "fastdds"};
  std::vector<std::string> targets{"teleop", "planner", "distributor", "fuzzy_pid", "sim"};
  std::vector<std::string> faults{"kill", "stop", "stop-cont", "restart"};
  std::vector<std::string> topics{"operator_input", "body_setpoint", "wheel_targets", "motor_commands"};
  std::vector<std::string> values{"valid", "nan", "inf", "huge", "opposite"};
  std::vector<std::string> parts{"signal", "rogue", "release", "shutdown"};
  std::string out, bin_dir = CHASSIS_BIN_DIR, deploy_dir = CHASSIS_DEPLOY_DIR;
  bool record = false, list = false;
  int repeat = 1;
  std::uint32_t domain = 0;
  if (const char* d = std::getenv("CHASSIS_DDS_DOMAIN"); d != nullptr && *d != '\0') domain = std::stoul(d);
  app.add_option("--vendor", vendors, "DDS vendors")->check(chassis::cli::one_of({"cyclonedds", "fastdds"}))->delimiter(',');
  app.add_option("--target", targets, "services hit by signals")
      ->check(chassis::cli::one_of({"teleop", "planner", "distributor", "fuzzy_pid", "sim"}))
      ->delimiter(',');
  app.add_option("--fault", faults, "signals")->check(chassis::cli::one_of({"kill", "stop", "stop-cont", "restart"}))->delimiter(',');
  app.add_option("--topic", topics, "topics of the second publisher")
      ->check(chassis::cli::one_of({"operator_input", "body_setpoint", "wheel_targets", "motor_commands"}))
      ->delimiter(',');
  app.add_option("--value", values, "what the second publisher sends")
      ->check(chassis::cli::one_of({"valid", "nan", "inf", "huge", "opposite", "disable"}))
      ->delimiter(',');
  app.add_option("--part", parts, "which parts of the matrix")
      ->check(chassis::cli::one_of({"signal", "rogue", "release", "shutdown"}))
      ->delimiter(',');
  app.add_option("--repeat", repeat, "runs of each cell")->check(chassis::cli::in_range(1, 20));
  app.add_option("--out", out, "where each cell's logs and the report go (default out/faults/<date-time>)");
  app.add_option("--domain", domain, "DDS domain (default: CHASSIS_DDS_DOMAIN or 0)")->check(chassis::cli::in_range(0, 232));
  app.add_option("--bin-dir", bin_dir, "where chassis-launch and the services are (default: this build's)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--deploy-dir", deploy_dir, "the deploy/ whose configuration runs and sets the bounds")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--record", record, "run the recorder too (an MCAP file per cell)");
  app.add_flag("--list", list, "print the cells and exit");
  if (auto code = app.parse_command_line(argc, argv)) return *code;

  auto has = [](const std::vector<std::string>& v, const char* s) { return std::find(v.begin(), v.end(), s) != v.end(); };
  std::vector<cf::Cell> cells;
  for (int k = 0; k < repeat; ++k) {
    for (const auto& vendor : vendors) {
      if (has(parts, "signal")) {
        for (const auto& t : targets) {
          for (const auto& f : faults) {
            cf::Cell c;
            c.vendor = vendor;
            c.kind = cf::Cell::Kind::Signal;
            c.target = *cf::parse_target(t);
            c.fault = *cf::parse_fault(f);
            cells.push_back(c);
          }
        }
      }
      if (has(parts, "rogue")) {
        for (const auto& t : topics) {
          for (const auto& v : values) {
            cf::Cell c;
            c.vendor = vendor;
            c.kind = cf::Cell::Kind::Rogue;
            c.topic = *cf::parse_topic(t);
            c.value = *cf::parse_value(v);
            cells.push_back(c);
          }
        }
      }
      if (has(parts, "release")) {
        cf::Cell c;
        c.vendor = vendor;
        c.kind = cf::Cell::Kind::Release;
        c.release = cf::Release::ForeignReset;
        cells.push_back(c);
      }
      if (has(parts, "shutdown")) {
        cf::Cell c;
        c.vendor = vendor;
        c.kind = cf::Cell::Kind::Shutdown;
        cells.push_back(c);
      }
    }
  }
  if (list) {
    for (const auto& c : cells) std::printf("%s\n", c.name().c_str());
    return chassis::exit_code::kOk;
  }
  if (out.empty()) out = "out/faults/" + stamp();
  const fs::path out_dir = fs::absolute(out);
  fs::create_directories(out_dir);

  const auto bounds = cf::Bounds::from_deploy(deploy_dir);
  cf::RunOptions o;
  o.bin_dir = fs::absolute(bin_dir);
  o.deploy_dir = fs::absolute(deploy_dir);
  o.out_dir = out_dir;
  o.domain = domain;
  o.record = record;

  std::printf("chassis-faults: %zu cells, about %.0f min; logs and report in %s\n", cells.size(),
              static_cast<double>(cells.size()) * 40.0 / 60.0, out_dir.c_str());
  std::string table = kHeader;
  int failed = 0;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto& c = cells[i];
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = i == 0 ? static_cast<double>(cells.size()) * 40.0 : elapsed / static_cast<double>(i) *
                                                                                static_cast<double>(cells.size() - i);
    std::printf("[%zu/%zu] %s (ETA %.0f min)\n", i + 1, cells.size(), c.name().c_str(), eta / 60.0);
    std::fflush(stdout);
    auto last = std::chrono::steady_clock::now();
    o.progress = [&](const std::string& phase, double t, double v) {
      if (std::chrono::steady_clock::now() - last < std::chrono::seconds(3)) return;
      last = std::chrono::steady_clock::now();
      std::printf("    %-18s t %5.1f s  true speed %.3f m/s\n", phase.c_str(), t, v);
      std::fflush(stdout);
    };
    const auto r = cf::run_cell(c, bounds, o);
    std::string why;
    const bool ok = r.pass(c, bounds, &why);
    failed += ok ? 0 : 1;
    std::printf("    %s%s\n", ok ? "pass" : "FAIL: ", ok ? "" : why.c_str());
    table += row(c, r, bounds) + "\n";
    std::ofstream(out_dir / "report.md") << "# chassis-faults " << stamp() << "\n\n" << table;
  }
  std::printf("\n%s\n%d of %zu cells failed; report: %s\n", table.c_str(), failed, cells.size(),
              (out_dir / "report.md").c_str());
  return failed == 0 ? chassis::exit_code::kOk : chassis::exit_code::kFailure;
}
