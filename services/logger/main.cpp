// logger: records every topic to MCAP, replays recordings, inspects them.
// See README.md.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/units.hpp"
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

// `record`'s command line: what it sets overrides the configuration file.
struct RecordArgs {
  cs::service::CommandLine service;
  std::optional<std::string> output, compression;
  std::vector<std::string> topics, exclude;
  std::optional<double> compression_level, chunk_interval_ms, chunk_size_kib, split_size_mib, split_duration_s, window_s,
      reader_depth;
  bool paused = false, quiet = false;
};

struct ReplayArgs {
  cs::service::CommandLine service;
  std::vector<std::string> files, topics, exclude, remap;
  std::optional<double> rate, start_offset, duration, wait_for_readers, delay;
  bool loop = false, paused = false, no_keyboard = false, quiet = false;
};

struct InfoArgs {
  std::vector<std::string> files;
};

struct ExportArgs {
  std::string file;
  std::vector<std::string> topics, exclude;
  std::string output = ".";
};

struct RecoverArgs {
  std::string file;
  std::string output;
  std::string compression = "zstd";
};

const char* const kCompressionNames = "zstd, lz4 or none";

// Every list option may be given more than once and holds comma-separated items.
std::vector<std::string> flatten(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const auto& v : values) {
    for (auto& x : lg::split_list(v)) out.push_back(std::move(x));
  }
  return out;
}

cs::mcap::Compression compression(const std::string& name) {
  auto c = cs::mcap::parse_compression(name);
  if (!c) throw std::invalid_argument(std::string("--compression: expected ") + kCompressionNames + ", got '" + name + "'");
  return *c;
}

CLI::Validator compression_check() { return cs::cli::one_of({"zstd", "lz4", "none"}); }

// --remap FROM:=TO[,...]
CLI::Validator remap_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        for (const auto& r : lg::split_list(text)) {
          const auto sep = r.find(":=");
          if (sep == std::string::npos || sep == 0 || sep + 2 == r.size()) return "expected FROM:=TO, got '" + r + "'";
        }
        return {};
      },
      "FROM:=TO[,...]", "remap");
}

void add_record(cs::cli::App& app, RecordArgs& a) {
  auto* c = app.add_subcommand("record", "record every topic (or those --topics lets through) to MCAP");
  cs::service::add_options(*c, a.service);
  c->add_option("-o,--output", a.output, "a file name ending in .mcap, or a directory (default .)")->type_name("PATH");
  c->add_option("--topics", a.topics, "record only these topics (comma-separated, wildcards * and ?)")->type_name("LIST");
  c->add_option("--exclude", a.exclude, "never record these topics")->type_name("LIST");
  c->add_option("--compression", a.compression, "zstd (default), lz4 or none")->type_name("C")->check(compression_check());
  c->add_option("--compression-level", a.compression_level, "zstd level (default 1); lz4: 0 fast, > 0 high compression")
      ->type_name("N")
      ->check(cs::cli::in_range(0, 22));
  c->add_option("--chunk-interval-ms", a.chunk_interval_ms, "a chunk closes after this long: the most a crash loses (default 1000)")
      ->type_name("N")
      ->check(cs::cli::in_range(10, 60000));
  c->add_option("--chunk-size-kib", a.chunk_size_kib, "... or at this many uncompressed KiB (default 1024)")
      ->type_name("N")
      ->check(cs::cli::in_range(1, 1048576));
  c->add_option("--split-size-mib", a.split_size_mib, "start a new file after this many MiB (default: never)")
      ->type_name("N")
      ->check(cs::cli::in_range(0, 1048576));
  c->add_option("--split-duration-s", a.split_duration_s, "start a new file after this many seconds (default: never)")
      ->type_name("S")
      ->check(cs::cli::in_range(0, 604800));
  c->add_flag("--paused", a.paused, "start paused: keep a sliding window in memory until START or EVENT");
  c->add_option("--window-s", a.window_s, "the window kept while paused (default 10)")
      ->type_name("S")
      ->check(cs::cli::in_range(0.1, 3600));
  c->add_option("--reader-depth", a.reader_depth, "keep-last depth of each recording reader (default 128)")
      ->type_name("N")
      ->check(cs::cli::in_range(1, 100000));
  c->add_flag("--quiet", a.quiet, "no progress line");
}

void add_replay(cs::cli::App& app, ReplayArgs& a) {
  auto* c = app.add_subcommand("replay", "publish recordings with their timing and QoS, in place of the publishers");
  cs::service::add_options(*c, a.service);
  c->add_option("files", a.files, "recordings to play (default: the configuration's file/files)")->type_name("FILE");
  c->add_option("--topics", a.topics, "publish only these recorded topics")->type_name("LIST");
  c->add_option("--exclude", a.exclude, "never publish these")->type_name("LIST");
  c->add_option("--remap", a.remap, "publish a recorded topic under another name")->type_name("FROM:=TO[,...]")->check(remap_check());
  c->add_option("--rate", a.rate, "speed factor (default 1)")->type_name("R")->check(cs::cli::in_range(0.01, 100));
  c->add_option("--start-offset", a.start_offset, "skip the first S seconds of the recording")
      ->type_name("S")
      ->check(cs::cli::in_range(0, 31536000));
  c->add_option("--duration", a.duration, "play S seconds (default: to the end)")->type_name("S")->check(cs::cli::in_range(0, 31536000));
  c->add_flag("--loop", a.loop, "start over at the end");
  c->add_flag("--paused", a.paused, "start paused (space, or REPLAY_RESUME on chassis/replay/command)");
  c->add_flag("--no-keyboard", a.no_keyboard, "ignore the terminal (space: pause/resume, q: stop)");
  c->add_option("--wait-for-readers", a.wait_for_readers, "wait up to S seconds for every topic to have a reader")
      ->type_name("S")
      ->check(cs::cli::in_range(0, 3600));
  c->add_option("--delay", a.delay, "wait S seconds before the first message")->type_name("S")->check(cs::cli::in_range(0, 3600));
  c->add_flag("--quiet", a.quiet, "no progress line");
}

void add_info(cs::cli::App& app, InfoArgs& a) {
  auto* c = app.add_subcommand("info", "topics, types, counts, rates, duration, compression, QoS; whether the file was closed");
  c->add_option("files", a.files, "recordings")->type_name("FILE")->required();
}

void add_export(cs::cli::App& app, ExportArgs& a) {
  auto* c = app.add_subcommand("export", "chosen topics as CSV, one column per field");
  c->add_option("file", a.file, "the recording")->type_name("FILE")->required();
  c->add_option("--topics", a.topics, "the topics to write as CSV")->type_name("LIST")->required();
  c->add_option("--exclude", a.exclude, "leave these out")->type_name("LIST");
  c->add_option("-o,--output", a.output, "the folder the CSV files go to (default .)")->type_name("DIR");
}

void add_recover(cs::cli::App& app, RecoverArgs& a) {
  auto* c = app.add_subcommand("recover", "rewrite an unclosed or partly corrupt recording with a summary and indexes");
  c->add_option("file", a.file, "the recording")->type_name("FILE")->required();
  c->add_option("-o,--output", a.output, "where the rewritten file goes (default FILE.recovered.mcap)")->type_name("OUT");
  c->add_option("--compression", a.compression, "zstd (default), lz4 or none")->type_name("C")->check(compression_check());
}

int record(const RecordArgs& a) {
  return cs::service::run(a.service, "logger", [&](cs::service::Service& s) {
    lg::RecordOptions o = lg::read_record_options(s.config(), [&](const std::string& p) { return s.resolve_path(p); });
    s.finish_config();
    // The command line overrides the file.
    if (a.output) o.output = *a.output;
    if (!a.topics.empty()) o.filter.include = flatten(a.topics);
    if (!a.exclude.empty()) o.filter.exclude = flatten(a.exclude);
    if (a.compression) o.writer.compression = compression(*a.compression);
    if (a.compression_level) o.writer.compression_level = static_cast<int>(*a.compression_level);
    if (a.chunk_interval_ms) o.writer.chunk_interval_ns = cs::units::ms_to_ns(*a.chunk_interval_ms);
    if (a.chunk_size_kib) o.writer.chunk_size_bytes = static_cast<std::uint64_t>(*a.chunk_size_kib * 1024.0);
    if (a.split_size_mib) o.split_size_bytes = static_cast<std::uint64_t>(*a.split_size_mib * 1048576.0);
    if (a.split_duration_s) o.split_duration_ns = cs::units::s_to_ns(*a.split_duration_s);
    if (a.window_s) o.window_s = *a.window_s;
    if (a.reader_depth) o.reader_depth = static_cast<std::int32_t>(*a.reader_depth);
    if (a.paused) o.start_paused = true;
    if (a.quiet) o.progress = false;
    o.writer.library = "chassis logger";
    o.name = s.service_name();

    lg::Recorder rec(s.participant(), o);
    s.ready();
    while (!s.wait_for_stop(50ms)) {
      rec.poll();
      if (rec.failed()) break;
    }
    rec.shutdown();
    return rec.failed() ? cs::exit_code::kSoftware : cs::exit_code::kOk;
  });
}

int replay(const ReplayArgs& a) {
  return cs::service::run(a.service, "logger", [&](cs::service::Service& s) {
    lg::ReplayOptions o = lg::read_replay_options(s.config(), [&](const std::string& p) { return s.resolve_path(p); });
    s.finish_config();
    if (!a.files.empty()) o.files = a.files;
    if (!a.topics.empty()) o.filter.include = flatten(a.topics);
    if (!a.exclude.empty()) o.filter.exclude = flatten(a.exclude);
    for (const auto& r : flatten(a.remap)) {
      const auto sep = r.find(":=");  // remap_check() made sure there is one
      o.remap[r.substr(0, sep)] = r.substr(sep + 2);
    }
    if (a.rate) o.rate = *a.rate;
    if (a.start_offset) o.start_offset_s = *a.start_offset;
    if (a.duration) o.duration_s = *a.duration;
    if (a.wait_for_readers) o.wait_for_readers_s = *a.wait_for_readers;
    if (a.delay) o.delay_s = *a.delay;
    if (a.loop) o.loop = true;
    if (a.paused) o.start_paused = true;
    if (a.no_keyboard) o.keyboard = false;
    if (a.quiet) o.progress = false;
    o.name = s.service_name();
    try {
      lg::Replayer rp(s.participant(), o, [&] { return s.stop_requested(); });
      s.ready();
      const auto n = rp.run();
      cs::log::info("replayed %" PRIu64 " messages", n);
    } catch (const cs::mcap::Error& e) {
      cs::log::error("%s", e.what());
      return cs::exit_code::kData;
    }
    return cs::exit_code::kOk;
  });
}

int info(const InfoArgs& a) {
  bool whole = true;
  for (std::size_t i = 0; i < a.files.size(); ++i) {
    if (i > 0) std::printf("\n");
    whole = lg::print_info(a.files[i], stdout) && whole;
  }
  return whole ? cs::exit_code::kOk : cs::exit_code::kData;
}

int export_command(const cs::cli::App& app, const ExportArgs& a) {
  lg::TopicFilter f{flatten(a.topics), flatten(a.exclude)};
  if (f.include.empty()) return app.usage_error("export needs --topics (the topics to write as CSV)");
  for (const auto& w : lg::export_csv(a.file, f, a.output)) std::printf("%s\n", w.c_str());
  return cs::exit_code::kOk;
}

int recover_command(const RecoverArgs& a) {
  const std::string& in = a.file;
  std::string out = a.output;
  if (out.empty()) {
    out = in.ends_with(".mcap") ? in.substr(0, in.size() - 5) + ".recovered.mcap" : in + ".recovered.mcap";
  }
  cs::mcap::WriterOptions o;
  o.compression = compression(a.compression);
  o.library = "chassis logger recover";
  const auto rep = cs::mcap::recover(in, out, o);
  for (const auto& p : rep.problems) std::printf("problem at offset %" PRIu64 ": %s\n", p.offset, p.what.c_str());
  std::printf("recovered %" PRIu64 " messages from %" PRIu64 " chunks (%" PRIu64 " dropped), bytes 0..%" PRIu64
              " of %s, into %s\n",
              rep.messages, rep.chunks, rep.chunks_dropped, rep.readable_until, in.c_str(), out.c_str());
  return cs::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  cs::log::set_component("logger");
  cs::cli::App app("logger", "logger — records every DDS topic to MCAP, replays recordings, inspects them",
                   "Remote control: RecorderCommand on chassis/recorder/command (START, PAUSE, EVENT, STOP),\n"
                   "ReplayCommand on chassis/replay/command; status on chassis/recorder/status and\n"
                   "chassis/replay/status. The command line overrides the configuration file.\n" +
                       std::string(cs::service::kDdsHelp) +
                       "\n\nExit status: 0 done, 64 bad command line, 65 a recording cannot be read, 69 DDS\n"
                       "unavailable, 70 other errors, 78 bad configuration.");
  RecordArgs record_args;
  ReplayArgs replay_args;
  InfoArgs info_args;
  ExportArgs export_args;
  RecoverArgs recover_args;
  add_record(app, record_args);
  add_replay(app, replay_args);
  add_info(app, info_args);
  add_export(app, export_args);
  add_recover(app, recover_args);
  app.require_subcommand(1);
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  try {
    if (app.got_subcommand("record")) return record(record_args);
    if (app.got_subcommand("replay")) return replay(replay_args);
    if (app.got_subcommand("info")) return info(info_args);
    if (app.got_subcommand("export")) return export_command(app, export_args);
    return recover_command(recover_args);
  } catch (const cs::mcap::Error& e) {
    std::fprintf(stderr, "logger: %s\n", e.what());
    return cs::exit_code::kData;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logger: %s\n", e.what());
    return cs::exit_code::kSoftware;
  }
}
