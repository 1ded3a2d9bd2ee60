// The MCAP reader's cost, through the public API only (so the same source
// measures any version of libs/mcap): opening a closed file (footer and
// summary), reading every message of it, opening an unclosed file (a scan
// of the data section), counting an unclosed file's messages, checking every
// chunk (what `logger info` does) and recover(). The files are written once
// per run into a temporary folder: 200 000 WheelState-sized messages
// (150 bytes) on 4 channels, zstd level 1, 1 MiB chunks, like the recorder's.
//
//   mcap_bench [benchmark flags...]       # docs/benchmarks.md ("MCAP reader")
//   mcap_bench --once NAME                # one run of NAME's work, for callgrind
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "chassis/mcap/mcap.hpp"

namespace {

namespace mc = chassis::mcap;
namespace fs = std::filesystem;

constexpr std::uint64_t kMessages = 200'000;

struct Files {
  fs::path dir, closed, unclosed, recovered;
};

const Files& files() {
  static const Files f = [] {
    Files x;
    char tmpl[] = "/tmp/mcap_bench_XXXXXX";
    x.dir = ::mkdtemp(tmpl);
    x.closed = x.dir / "closed.mcap";
    x.unclosed = x.dir / "unclosed.mcap";
    x.recovered = x.dir / "recovered.mcap";
    std::mt19937 rng(1);
    std::vector<std::uint8_t> payload(150);
    mc::WriterOptions o;
    o.compression = mc::Compression::Zstd;
    o.compression_level = 1;
    o.chunk_size_bytes = 1 << 20;
    o.chunk_interval_ns = std::int64_t{1} << 62;  // chunks close by size only
    mc::Writer w(x.closed.string(), o);
    const auto s = w.add_schema("chassis::WheelState", "omgidl", "struct WheelState { double speed_radps[4]; };");
    std::uint16_t ch[4];
    for (int i = 0; i < 4; ++i) ch[i] = w.add_channel(s, "bench/topic" + std::to_string(i), "cdr", {});
    for (std::uint64_t i = 0; i < kMessages; ++i) {
      // Half of each payload varies, as sensor values do; the rest (header,
      // names) repeats.
      for (std::size_t k = 0; k < 75; ++k) payload[k] = static_cast<std::uint8_t>(rng());
      mc::Message m;
      m.channel_id = ch[i % 4];
      m.sequence = static_cast<std::uint32_t>(i);
      m.log_time = m.publish_time = 1'000'000'000 + i * 10'000;
      m.data = payload;
      w.write(m);
    }
    w.close();
    // The unclosed file: everything up to the last chunk's message indexes,
    // as a SIGKILL leaves it.
    mc::Reader r(x.closed.string());
    const auto& last = r.chunk_indexes().back();
    const auto keep = last.chunk_start_offset + last.chunk_length + last.message_index_length;
    fs::copy_file(x.closed, x.unclosed);
    fs::resize_file(x.unclosed, keep);
    return x;
  }();
  return f;
}

// One unit of each benchmark's work; the benchmarks repeat it, and
// `mcap_bench --once NAME` runs it exactly once (for instruction counts
// under valgrind --tool=callgrind, which the machine's load does not change).
std::uint64_t open_closed() { return mc::Reader(files().closed.string()).chunk_indexes().size(); }
std::uint64_t read_all_messages() {
  std::uint64_t n = 0;
  mc::Reader r(files().closed.string());
  r.read_messages([&](const mc::MessageView& v) {
    n += v.message.data.size();
    return true;
  });
  return n;
}
std::uint64_t open_unclosed() { return mc::Reader(files().unclosed.string()).damage().has_value() ? 1 : 0; }
std::uint64_t statistics_of_unclosed() {
  mc::Reader r(files().unclosed.string());
  return r.statistics().message_count;
}
std::uint64_t check_every_chunk() {
  std::uint64_t n = 0;
  mc::Reader r(files().closed.string());
  for (const auto& c : r.chunk_indexes()) n += r.chunk_records(c).size();
  return n;
}
std::uint64_t recover() {
  mc::WriterOptions o;
  o.compression = mc::Compression::Zstd;
  return mc::recover(files().unclosed.string(), files().recovered.string(), o).messages;
}

struct Work {
  const char* name;
  std::uint64_t (*run)();
};
constexpr Work kWork[] = {{"OpenClosed", open_closed},       {"ReadAllMessages", read_all_messages},
                          {"OpenUnclosed", open_unclosed},   {"StatisticsOfUnclosed", statistics_of_unclosed},
                          {"CheckEveryChunk", check_every_chunk}, {"Recover", recover}};

void run(benchmark::State& state, std::uint64_t (*work)()) {
  for (auto _ : state) benchmark::DoNotOptimize(work());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--once") {
    const Work* chosen = nullptr;
    for (const auto& w : kWork) {
      if (w.name == std::string(argv[2])) chosen = &w;
    }
    if (chosen == nullptr) {
      std::fprintf(stderr, "mcap_bench: no benchmark %s\n", argv[2]);
      return 64;
    }
    (void)files();
    std::printf("%s: %llu\n", chosen->name, static_cast<unsigned long long>(chosen->run()));
    std::error_code ec;
    fs::remove_all(files().dir, ec);
    return 0;
  }
  for (const auto& w : kWork) {
    auto* b = benchmark::RegisterBenchmark(w.name, run, w.run);
    b->Unit(std::string(w.name).starts_with("Open") ? benchmark::kMicrosecond : benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 64;
  (void)files();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(files().dir, ec);
  return 0;
}
