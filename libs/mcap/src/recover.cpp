// recover(): whatever a Reader's scan can read of a damaged or unclosed file,
// rewritten through a Writer with a summary and indexes. It uses only the
// public scan() and the record parsers, tolerating chunks that cannot be read.
#include <algorithm>

#include "chassis/mcap/records.hpp"

namespace chassis::mcap {

RecoverReport recover(const std::string& in, const std::string& out, WriterOptions options) {
  Reader reader(in);
  const std::string& file = reader.path();
  RecoverReport rep;
  Writer w(out, std::move(options));
  std::map<std::uint16_t, std::uint16_t> schema_ids, channel_ids;
  auto add_schema = [&](const Schema& s) {
    if (!schema_ids.contains(s.id)) schema_ids[s.id] = w.add_schema(s.name, s.encoding, s.data);
  };
  auto add_channel = [&](const Channel& c, std::uint64_t at) {
    if (channel_ids.contains(c.id)) return;
    std::uint16_t sid = 0;
    if (c.schema_id != 0) {
      auto it = schema_ids.find(c.schema_id);
      if (it == schema_ids.end()) {
        rep.problems.push_back({at, "channel " + std::to_string(c.id) + " ('" + c.topic + "') refers to schema " +
                                        std::to_string(c.schema_id) + ", which is missing: kept without a schema"});
      } else {
        sid = it->second;
      }
    }
    channel_ids[c.id] = w.add_channel(sid, c.topic, c.message_encoding, c.metadata);
  };
  std::uint64_t orphans = 0;
  auto add_message = [&](Message m) {
    auto it = channel_ids.find(m.channel_id);
    if (it == channel_ids.end()) {
      ++orphans;
      return;
    }
    m.channel_id = it->second;
    w.write(m);
    ++rep.messages;
  };
  // What a chunk holds, parsed whole before anything of it is written: a
  // chunk is taken whole or not at all.
  struct Parsed {
    std::vector<Schema> schemas;
    std::vector<Channel> channels;
    std::vector<std::pair<char, std::size_t>> order;  // 's', 'c', 'm' and the index into its list
    std::vector<Message> messages;
  };
  std::vector<std::uint8_t> buf;
  auto read_chunk = [&](const RecordView& r) {
    Parsed p;
    decompress_chunk(parse_chunk(r, file), buf, file);
    for_each_chunk_record(buf, r.offset, file, [&](const RecordView& x) {
      switch (static_cast<Opcode>(x.opcode)) {
        case Opcode::Schema:
          p.order.emplace_back('s', p.schemas.size());
          p.schemas.push_back(parse_schema(x, file));
          break;
        case Opcode::Channel:
          p.order.emplace_back('c', p.channels.size());
          p.channels.push_back(parse_channel(x, file));
          break;
        case Opcode::Message:
          p.order.emplace_back('m', p.messages.size());
          p.messages.push_back(parse_message(x, file));
          break;
        default: break;
      }
      return true;
    });
    return p;
  };

  // Every record up to the scan's damage (or DataEnd), tolerating bad chunks;
  // a damaged record of another kind ends it: nothing after it is trusted.
  try {
    reader.scan([&](const RecordView& r) {
      try {
        switch (static_cast<Opcode>(r.opcode)) {
          case Opcode::Schema: add_schema(parse_schema(r, file)); break;
          case Opcode::Channel: add_channel(parse_channel(r, file), r.offset); break;
          case Opcode::Message: add_message(parse_message(r, file)); break;
          case Opcode::Metadata: w.write_metadata(parse_metadata(r, file)); break;
          case Opcode::Chunk: {
            const Parsed p = read_chunk(r);
            for (const auto& [kind, i] : p.order) {
              if (kind == 's') add_schema(p.schemas[i]);
              if (kind == 'c') add_channel(p.channels[i], r.offset);
              if (kind == 'm') add_message(p.messages[i]);
            }
            ++rep.chunks;
            break;
          }
          default: break;
        }
      } catch (const Error& e) {
        if (r.opcode != static_cast<std::uint8_t>(Opcode::Chunk)) {
          rep.problems.push_back({r.offset, e.what()});
          return false;
        }
        ++rep.chunks_dropped;
        rep.problems.push_back({r.offset, std::string(e.what()) + " (chunk dropped)"});
      }
      rep.readable_until = r.end();
      return true;
    });
  } catch (const Error& e) {
    // A record that cannot be framed, in a file whose summary spared it the
    // reader's own scan: the end of what can be trusted.
    rep.problems.push_back({static_cast<std::uint64_t>(std::max<std::int64_t>(e.offset(), 0)), e.what()});
  }
  if (reader.damage()) rep.problems.push_back(*reader.damage());
  if (orphans > 0) {
    rep.problems.push_back({0, std::to_string(orphans) + " messages on channels the file never defined: dropped"});
  }
  w.close();
  return rep;
}

}  // namespace chassis::mcap
