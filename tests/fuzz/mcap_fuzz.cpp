// Fuzz target: MCAP files, as `logger info / export / replay / recover` meet
// them. The input is a file (in memory); the Reader opens it (summary or scan)
// and everything it offers is exercised: statistics, metadata, every message,
// every chunk decompressed and CRC-checked, every message index, the raw scan
// with each record through its parser. Then recover() rewrites it, and the
// recovered file must read back whole: recover never writes a file the reader
// refuses. A refusal is an mcap::Error; anything else is a finding.
// Seeds: small recordings the Writer makes (zstd, lz4, none; closed and cut
// short as a SIGKILL leaves them).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "chassis/mcap/mcap.hpp"
#include "chassis/mcap/records.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace chassis;

void read_everything(mcap::Reader& r) {
  (void)r.statistics();
  (void)r.metadata();
  std::size_t bytes = 0;
  r.read_messages([&](const mcap::MessageView& v) {
    bytes += v.message.data.size();
    return true;
  });
}

void exercise(const std::string& path) {
  mcap::Reader r(path);
  try {
    read_everything(r);
  } catch (const mcap::Error&) {
  }
  for (const auto& c : r.chunk_indexes()) {
    try {
      (void)r.chunk_records(c);
    } catch (const mcap::Error&) {
    }
    try {
      (void)r.message_index(c);
    } catch (const mcap::Error&) {
    }
  }
  try {
    r.scan([&](const mcap::RecordView& rec) {
      try {
        switch (static_cast<mcap::Opcode>(rec.opcode)) {
          case mcap::Opcode::Schema: (void)mcap::parse_schema(rec, path); break;
          case mcap::Opcode::Channel: (void)mcap::parse_channel(rec, path); break;
          case mcap::Opcode::Message: (void)mcap::parse_message(rec, path); break;
          case mcap::Opcode::Metadata: (void)mcap::parse_metadata(rec, path); break;
          case mcap::Opcode::MessageIndex: (void)mcap::parse_message_index(rec, path); break;
          case mcap::Opcode::Chunk: {
            std::vector<std::uint8_t> buf;
            mcap::decompress_chunk(mcap::parse_chunk(rec, path), buf, path);
            mcap::for_each_chunk_record(buf, rec.offset, path, [](const mcap::RecordView&) { return true; });
            break;
          }
          default: break;
        }
      } catch (const mcap::Error&) {
      }
      return true;
    });
  } catch (const mcap::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::MemFile in("in.mcap");
  static fuzz::MemFile out("out.mcap");
  in.write(data, size);
  try {
    exercise(in.path());
  } catch (const mcap::Error&) {
    return 0;  // not an MCAP file, or no Header: recover refuses it the same way
  }
  mcap::WriterOptions o;
  o.compression = mcap::Compression::None;  // the writer is not what is under test: keep it cheap
  try {
    (void)mcap::recover(in.path(), out.path(), o);
  } catch (const mcap::Error&) {
    return 0;
  }
  // What recover wrote is a file like any the Writer writes: it reads whole.
  mcap::Reader back(out.path());
  if (!back.has_summary()) throw std::logic_error("recover wrote a file without a summary");
  read_everything(back);
  for (const auto& c : back.chunk_indexes()) (void)back.chunk_records(c), (void)back.message_index(c);
  return 0;
}

extern "C" void chassis_fuzz_write_seeds(const char* dir) {
  const std::string base(dir);
  for (auto c : {mcap::Compression::Zstd, mcap::Compression::Lz4, mcap::Compression::None}) {
    const std::string name = base + "/" + std::string(mcap::to_string(c));
    mcap::WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = 600;  // several small chunks
    {
      mcap::Writer w(name + ".mcap", o);
      const auto s = w.add_schema("chassis::EStop", "omgidl", "struct EStop { boolean engaged; };");
      const auto a = w.add_channel(s, "chassis/estop", "cdr", {{"dds.reliability", "reliable"}});
      const auto b = w.add_channel(0, "other/raw", "cdr", {});
      std::vector<std::uint8_t> payload(24, 0x5a);
      for (std::uint32_t i = 0; i < 24; ++i) {
        payload[0] = static_cast<std::uint8_t>(i);
        w.write({i % 3 == 0 ? b : a, i, 1000 + i * 10, 990 + i * 10, payload});
        if (i == 12) w.write_metadata({"event", {{"reason", "seed"}}});
      }
      w.close();
    }
    // Cut short after the second chunk, as a SIGKILL leaves a file.
    mcap::Reader r(name + ".mcap");
    if (r.chunk_indexes().size() > 2) {
      const auto& c = r.chunk_indexes()[1];
      std::filesystem::copy_file(name + ".mcap", name + "_unclosed.mcap");
      std::filesystem::resize_file(name + "_unclosed.mcap", c.chunk_start_offset + c.chunk_length + 5);
    }
  }
}
