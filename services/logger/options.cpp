#include "options.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "chassis/core/units.hpp"

namespace chassis::logger {
namespace {

const config::Choices<mcap::Compression> kCompressions = {
    {"zstd", mcap::Compression::Zstd}, {"lz4", mcap::Compression::Lz4}, {"none", mcap::Compression::None}};

}  // namespace

// Ranges: README.md ("Configuration") argues each.
RecordOptions read_record_options(const config::Node& cfg, const Resolve& resolve) {
  RecordOptions o;
  o.output = resolve(cfg.get_or<std::string>("output", ".")).string();
  o.filter.include = cfg.get_or<std::vector<std::string>>("topics", {});
  o.filter.exclude = cfg.get_or<std::vector<std::string>>("exclude", {});
  o.writer.compression = cfg.get_enum_or<mcap::Compression>("compression", mcap::Compression::Zstd, kCompressions);
  o.writer.compression_level = cfg.get_or<int>("compression_level", 1, config::in_range(0, 22));
  o.writer.chunk_interval_ns = units::ms_to_ns(cfg.get_or<double>("chunk_interval_ms", 1000.0, config::in_range(10.0, 60000.0)));
  o.writer.chunk_size_bytes =
      static_cast<std::uint64_t>(cfg.get_or<double>("chunk_size_kib", 1024.0, config::in_range(1.0, 1048576.0)) * 1024.0);
  o.split_size_bytes =
      static_cast<std::uint64_t>(cfg.get_or<double>("split_size_mib", 0.0, config::in_range(0.0, 1048576.0)) * 1048576.0);
  o.split_duration_ns = units::s_to_ns(cfg.get_or<double>("split_duration_s", 0.0, config::in_range(0.0, 604800.0)));
  o.start_paused = cfg.get_or<bool>("start_paused", false);
  o.window_s = cfg.get_or<double>("window_s", 10.0, config::in_range(0.1, 3600.0));
  o.reader_depth = cfg.get_or<std::int32_t>("reader_depth", 128, config::in_range(1, 100000));
  o.max_queue_bytes =
      static_cast<std::uint64_t>(cfg.get_or<double>("max_queue_mib", 256.0, config::in_range(1.0, 16384.0)) * 1048576.0);
  o.status_interval = std::chrono::milliseconds(cfg.get_or<int>("status_interval_ms", 1000, config::in_range(10, 60000)));
  o.progress = cfg.get_or<bool>("progress", true);
  return o;
}

ReplayOptions read_replay_options(const config::Node& cfg, const Resolve& resolve) {
  ReplayOptions o;
  if (cfg.has("file")) o.files.push_back(resolve(cfg.get<std::string>("file")).string());
  for (const auto& f : cfg.get_or<std::vector<std::string>>("files", {})) o.files.push_back(resolve(f).string());
  o.filter.include = cfg.get_or<std::vector<std::string>>("topics", {});
  o.filter.exclude = cfg.get_or<std::vector<std::string>>("exclude", {});
  if (auto m = cfg.child("remap")) {
    for (const auto& [from, to] : m->entries()) o.remap[from] = to.as<std::string>();
  }
  o.rate = cfg.get_or<double>("rate", 1.0, config::in_range(0.01, 100.0));
  o.start_offset_s = cfg.get_or<double>("start_offset_s", 0.0, config::in_range(0.0, 31536000.0));
  o.duration_s = cfg.get_or<double>("duration_s", 0.0, config::in_range(0.0, 31536000.0));
  o.loop = cfg.get_or<bool>("loop", false);
  o.start_paused = cfg.get_or<bool>("start_paused", false);
  o.keyboard = cfg.get_or<bool>("keyboard", true);
  o.wait_for_readers_s = cfg.get_or<double>("wait_for_readers_s", 0.0, config::in_range(0.0, 3600.0));
  o.delay_s = cfg.get_or<double>("delay_s", 0.0, config::in_range(0.0, 3600.0));
  o.linger_s = cfg.get_or<double>("linger_s", 0.5, config::in_range(0.0, 3600.0));
  o.progress = cfg.get_or<bool>("progress", true);
  return o;
}

}  // namespace chassis::logger
