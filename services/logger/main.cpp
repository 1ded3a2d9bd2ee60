// logger: records every topic to MCAP, replays recordings, inspects them.
// See README.md.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/core/log.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/service/service.hpp"
#include "inspect.hpp"
#include "options.hpp"
#include "recorder.hpp"
#include "replayer.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace lg = chassis::logger;

namespace {

constexpr int kExitData = 65;  // sysexits EX_DATAERR: the recording cannot be read

const char* kUsage = R"(logger — records every DDS topic to MCAP, replays recordings, inspects them

usage:
  logger record  [--config FILE] [--name NAME] [options]
  logger replay  [--config FILE] [--name NAME] [options] [FILE...]
  logger info    FILE...
  logger export  FILE --topics LIST [-o DIR]
  logger recover FILE [-o OUT] [--compression zstd|lz4|none]

record:
  -o, --output PATH          a file name ending in .mcap, or a directory (default .)
  --topics LIST              record only these topics (comma-separated, wildcards * and ?)
  --exclude LIST             never record these topics
  --compression C            zstd (default), lz4 or none
  --compression-level N      zstd level (default 1); lz4: 0 fast, > 0 high compression
  --chunk-interval-ms N      a chunk closes after this long: the most a crash loses (default 1000)
  --chunk-size-kib N         ... or at this many uncompressed KiB (default 1024)
  --split-size-mib N         start a new file after this many MiB (default: never)
  --split-duration-s S       start a new file after this many seconds (default: never)
  --paused                   start paused: keep a sliding window in memory until START or EVENT
  --window-s S               the window kept while paused (default 10)
  --reader-depth N           keep-last depth of each recording reader (default 128)
  --quiet                    no progress line

replay:
  --topics LIST / --exclude LIST   which recorded topics to publish
  --remap FROM:=TO[,...]     publish a recorded topic under another name
  --rate R                   speed factor (default 1)
  --start-offset S           skip the first S seconds of the recording
  --duration S               play S seconds (default: to the end)
  --loop                     start over at the end
  --paused                   start paused (space, or REPLAY_RESUME on chassis/replay/command)
  --no-keyboard              ignore the terminal (space: pause/resume, q: stop)
  --wait-for-readers S       wait up to S seconds for every topic to have a reader
  --delay S                  wait S seconds before the first message
  --quiet                    no progress line

Remote control: RecorderCommand on chassis/recorder/command (START, PAUSE, EVENT, STOP),
ReplayCommand on chassis/replay/command; status on chassis/recorder/status and
chassis/replay/status. DDS: CHASSIS_DDS, CHASSIS_DDS_DOMAIN, CHASSIS_DDS_PARTITION, or a
`dds:` section in the configuration file.
)";

struct Usage {
  std::string message;
};

// The command line after the subcommand: flags with values, switches, files.
struct Args {
  std::map<std::string, std::vector<std::string>> values;
  std::map<std::string, bool> switches;
  std::vector<std::string> positional;
  std::vector<std::string> service_argv;  // --config / --name, for the service frame

  [[nodiscard]] std::optional<std::string> last(const std::string& k) const {
    auto it = values.find(k);
    if (it == values.end() || it->second.empty()) return std::nullopt;
    return it->second.back();
  }
  [[nodiscard]] bool has(const std::string& k) const { return switches.contains(k); }
};

Args parse(int argc, char** argv, int first, const std::vector<std::string>& with_value,
           const std::vector<std::string>& switches) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string k = argv[i];
    if (k == "-o") k = "--output";
    if (k == "--config" || k == "--name") {
      if (i + 1 >= argc) throw Usage{k + " needs a value"};
      a.service_argv.push_back(k);
      a.service_argv.push_back(argv[++i]);
      continue;
    }
    if (std::find(with_value.begin(), with_value.end(), k) != with_value.end()) {
      if (i + 1 >= argc) throw Usage{k + " needs a value"};
      a.values[k].push_back(argv[++i]);
    } else if (std::find(switches.begin(), switches.end(), k) != switches.end()) {
      a.switches[k] = true;
    } else if (k.starts_with("-")) {
      throw Usage{"unknown option '" + k + "'"};
    } else {
      a.positional.push_back(k);
    }
  }
  return a;
}

double number(const Args& a, const std::string& k, double fallback, double lo) {
  auto v = a.last(k);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (end == v->c_str() || *end != '\0' || !(d >= lo)) {
    throw Usage{k + ": expected a number >= " + std::to_string(lo) + ", got '" + *v + "'"};
  }
  return d;
}

std::vector<std::string> list(const Args& a, const std::string& k) {
  std::vector<std::string> out;
  if (auto it = a.values.find(k); it != a.values.end()) {
    for (const auto& v : it->second) {
      for (auto& x : lg::split_list(v)) out.push_back(std::move(x));
    }
  }
  return out;
}

cs::mcap::Compression compression(const std::string& name) {
  auto c = cs::mcap::parse_compression(name);
  if (!c) throw Usage{"--compression: expected zstd, lz4 or none, got '" + name + "'"};
  return *c;
}

// argv for the service frame: the program name, then --config/--name.
struct ServiceArgv {
  std::vector<std::string> storage;
  std::vector<char*> ptrs;
  ServiceArgv(const char* prog, const std::vector<std::string>& extra) {
    storage.emplace_back(prog);
    storage.insert(storage.end(), extra.begin(), extra.end());
    for (auto& s : storage) ptrs.push_back(s.data());
    ptrs.push_back(nullptr);
  }
  [[nodiscard]] int argc() const { return static_cast<int>(storage.size()); }
  char** argv() { return ptrs.data(); }
};

int record(int argc, char** argv) {
  const Args a = parse(argc, argv, 2,
                       {"--output", "--topics", "--exclude", "--compression", "--compression-level", "--chunk-interval-ms",
                        "--chunk-size-kib", "--split-size-mib", "--split-duration-s", "--window-s", "--reader-depth"},
                       {"--paused", "--quiet"});
  if (!a.positional.empty()) throw Usage{"record takes no file arguments ('" + a.positional[0] + "'); use --output"};
  ServiceArgv sa(argv[0], a.service_argv);
  return cs::service::run(sa.argc(), sa.argv(), "logger", "records every topic to MCAP", [&](cs::service::Service& s) {
    lg::RecordOptions o = lg::read_record_options(s.config(), [&](const std::string& p) { return s.resolve_path(p); });
    s.finish_config();
    // The command line overrides the file.
    if (auto v = a.last("--output")) o.output = *v;
    if (a.values.contains("--topics")) o.filter.include = list(a, "--topics");
    if (a.values.contains("--exclude")) o.filter.exclude = list(a, "--exclude");
    if (auto v = a.last("--compression")) o.writer.compression = compression(*v);
    o.writer.compression_level = static_cast<int>(number(a, "--compression-level", o.writer.compression_level, 0));
    o.writer.chunk_interval_ns =
        static_cast<std::int64_t>(number(a, "--chunk-interval-ms", static_cast<double>(o.writer.chunk_interval_ns) * 1e-6, 1) * 1e6);
    o.writer.chunk_size_bytes = static_cast<std::uint64_t>(
        number(a, "--chunk-size-kib", static_cast<double>(o.writer.chunk_size_bytes) / 1024.0, 1) * 1024.0);
    o.split_size_bytes = static_cast<std::uint64_t>(
        number(a, "--split-size-mib", static_cast<double>(o.split_size_bytes) / 1048576.0, 0) * 1048576.0);
    o.split_duration_ns = static_cast<std::int64_t>(
        number(a, "--split-duration-s", static_cast<double>(o.split_duration_ns) * 1e-9, 0) * 1e9);
    o.window_s = number(a, "--window-s", o.window_s, 0.001);
    o.reader_depth = static_cast<std::int32_t>(number(a, "--reader-depth", o.reader_depth, 1));
    if (a.has("--paused")) o.start_paused = true;
    if (a.has("--quiet")) o.progress = false;
    o.writer.library = "chassis logger";
    o.name = s.service_name();

    lg::Recorder rec(s.participant(), o);
    s.ready();
    while (!s.wait_for_stop(50ms)) {
      rec.poll();
      if (rec.failed()) break;
    }
    rec.shutdown();
    return rec.failed() ? cs::service::kExitSoftware : cs::service::kExitOk;
  });
}

int replay(int argc, char** argv) {
  const Args a = parse(argc, argv, 2,
                       {"--topics", "--exclude", "--remap", "--rate", "--start-offset", "--duration", "--wait-for-readers",
                        "--delay"},
                       {"--loop", "--paused", "--no-keyboard", "--quiet"});
  ServiceArgv sa(argv[0], a.service_argv);
  return cs::service::run(sa.argc(), sa.argv(), "logger", "replays MCAP recordings", [&](cs::service::Service& s) {
    lg::ReplayOptions o = lg::read_replay_options(s.config(), [&](const std::string& p) { return s.resolve_path(p); });
    s.finish_config();
    if (!a.positional.empty()) o.files = a.positional;
    if (a.values.contains("--topics")) o.filter.include = list(a, "--topics");
    if (a.values.contains("--exclude")) o.filter.exclude = list(a, "--exclude");
    for (const auto& r : list(a, "--remap")) {
      const auto sep = r.find(":=");
      if (sep == std::string::npos || sep == 0 || sep + 2 == r.size()) {
        throw cs::config::Error("<command line>", 0, 0, "--remap", "expected FROM:=TO, got '" + r + "'");
      }
      o.remap[r.substr(0, sep)] = r.substr(sep + 2);
    }
    try {
      o.rate = number(a, "--rate", o.rate, 1e-9);
      o.start_offset_s = number(a, "--start-offset", o.start_offset_s, 0);
      o.duration_s = number(a, "--duration", o.duration_s, 0);
      o.wait_for_readers_s = number(a, "--wait-for-readers", o.wait_for_readers_s, 0);
      o.delay_s = number(a, "--delay", o.delay_s, 0);
    } catch (const Usage& u) {
      throw cs::config::Error("<command line>", 0, 0, "", u.message);
    }
    if (a.has("--loop")) o.loop = true;
    if (a.has("--paused")) o.start_paused = true;
    if (a.has("--no-keyboard")) o.keyboard = false;
    if (a.has("--quiet")) o.progress = false;
    o.name = s.service_name();
    try {
      lg::Replayer rp(s.participant(), o, [&] { return s.stop_requested(); });
      s.ready();
      const auto n = rp.run();
      cs::log::info("replayed %" PRIu64 " messages", n);
    } catch (const cs::mcap::Error& e) {
      cs::log::error("%s", e.what());
      return kExitData;
    }
    return cs::service::kExitOk;
  });
}

int info(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {}, {});
  if (a.positional.empty()) throw Usage{"info needs a file"};
  bool whole = true;
  for (std::size_t i = 0; i < a.positional.size(); ++i) {
    if (i > 0) std::printf("\n");
    whole = lg::print_info(a.positional[i], stdout) && whole;
  }
  return whole ? 0 : kExitData;
}

int export_command(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {"--topics", "--exclude", "--output"}, {});
  if (a.positional.size() != 1) throw Usage{"export needs exactly one file"};
  lg::TopicFilter f{list(a, "--topics"), list(a, "--exclude")};
  if (f.include.empty()) throw Usage{"export needs --topics (the topics to write as CSV)"};
  for (const auto& w : lg::export_csv(a.positional[0], f, a.last("--output").value_or("."))) std::printf("%s\n", w.c_str());
  return 0;
}

int recover_command(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {"--output", "--compression"}, {});
  if (a.positional.size() != 1) throw Usage{"recover needs exactly one file"};
  const std::string in = a.positional[0];
  std::string out = a.last("--output").value_or("");
  if (out.empty()) {
    out = in.ends_with(".mcap") ? in.substr(0, in.size() - 5) + ".recovered.mcap" : in + ".recovered.mcap";
  }
  cs::mcap::WriterOptions o;
  o.compression = compression(a.last("--compression").value_or("zstd"));
  o.library = "chassis logger recover";
  const auto rep = cs::mcap::recover(in, out, o);
  for (const auto& p : rep.problems) std::printf("problem at offset %" PRIu64 ": %s\n", p.offset, p.what.c_str());
  std::printf("recovered %" PRIu64 " messages from %" PRIu64 " chunks (%" PRIu64 " dropped), bytes 0..%" PRIu64
              " of %s, into %s\n",
              rep.messages, rep.chunks, rep.chunks_dropped, rep.readable_until, in.c_str(), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? cs::service::kExitUsage : 0;
  }
  const std::string cmd = argv[1];
  cs::log::set_component("logger");
  try {
    if (cmd == "record") return record(argc, argv);
    if (cmd == "replay") return replay(argc, argv);
    if (cmd == "info") return info(argc, argv);
    if (cmd == "export") return export_command(argc, argv);
    if (cmd == "recover") return recover_command(argc, argv);
    throw Usage{"unknown command '" + cmd + "' (record, replay, info, export, recover)"};
  } catch (const Usage& u) {
    std::fprintf(stderr, "logger: %s\n\n%s", u.message.c_str(), kUsage);
    return cs::service::kExitUsage;
  } catch (const cs::mcap::Error& e) {
    std::fprintf(stderr, "logger: %s\n", e.what());
    return kExitData;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logger: %s\n", e.what());
    return cs::service::kExitSoftware;
  }
}
