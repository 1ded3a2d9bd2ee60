// The MCAP reader's cost, through the public API only (so the same source
// measures any version of libs/mcap): opening a closed file (footer and
// summary), reading every message of it, opening an unclosed file (a scan
// of the data section), counting an unclosed file's messages, checking every
// chunk (what `logger info` does) and recover(). The files are written once
// per run into a temporary folder: 200 000 WheelState-sized messages
// (150 bytes) on 4 channels, zstd level 1, 1 MiB chunks, like the recorder's.
//
//   mcap_bench [benchmark flags...]       # docs/benchmarks.md ("MCAP reader")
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

void OpenClosed(benchmark::State& state) {
  const auto path = files().closed.string();
  for (auto _ : state) {
    mc::Reader r(path);
    benchmark::DoNotOptimize(r.chunk_indexes().size());
  }
}
BENCHMARK(OpenClosed)->Unit(benchmark::kMicrosecond);

void ReadAllMessages(benchmark::State& state) {
  const auto path = files().closed.string();
  std::uint64_t n = 0;
  for (auto _ : state) {
    mc::Reader r(path);
    r.read_messages([&](const mc::MessageView& v) {
      n += v.message.data.size();
      return true;
    });
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kMessages));
  benchmark::DoNotOptimize(n);
}
BENCHMARK(ReadAllMessages)->Unit(benchmark::kMillisecond);

void OpenUnclosed(benchmark::State& state) {
  const auto path = files().unclosed.string();
  for (auto _ : state) {
    mc::Reader r(path);
    benchmark::DoNotOptimize(r.damage().has_value());
  }
}
BENCHMARK(OpenUnclosed)->Unit(benchmark::kMicrosecond);

void StatisticsOfUnclosed(benchmark::State& state) {
  const auto path = files().unclosed.string();
  for (auto _ : state) {
    mc::Reader r(path);
    benchmark::DoNotOptimize(r.statistics().message_count);
  }
}
BENCHMARK(StatisticsOfUnclosed)->Unit(benchmark::kMillisecond);

void CheckEveryChunk(benchmark::State& state) {
  const auto path = files().closed.string();
  std::uint64_t n = 0;
  for (auto _ : state) {
    mc::Reader r(path);
    for (const auto& c : r.chunk_indexes()) n += r.chunk_records(c).size();
  }
  benchmark::DoNotOptimize(n);
}
BENCHMARK(CheckEveryChunk)->Unit(benchmark::kMillisecond);

void Recover(benchmark::State& state) {
  const auto in = files().unclosed.string();
  const auto out = files().recovered.string();
  for (auto _ : state) {
    mc::WriterOptions o;
    o.compression = mc::Compression::Zstd;
    benchmark::DoNotOptimize(mc::recover(in, out, o).messages);
  }
}
BENCHMARK(Recover)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 64;
  (void)files();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(files().dir, ec);
  return 0;
}
