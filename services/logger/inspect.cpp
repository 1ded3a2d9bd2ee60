#include "inspect.hpp"

#include <cinttypes>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/msg/types.hpp"

namespace chassis::logger {

namespace {

std::string csv_quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// A leaf value as text: numbers at full precision, booleans 1/0.
template <class T>
std::string leaf_text(const T& v) {
  char b[40];
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "1" : "0";
  } else if constexpr (std::is_enum_v<T>) {
    return std::to_string(static_cast<std::int64_t>(v));
  } else if constexpr (std::is_same_v<T, double>) {
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
  } else if constexpr (std::is_same_v<T, float>) {
    std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
    return b;
  } else {
    return std::to_string(+v);
  }
}

// A value of any kind on one line, for a sequence's cell: strings in double
// quotes, arrays and sequences in [ ], structs as {name=value ...}.
template <class T>
void inline_text(std::string& out, const T& v) {
  if constexpr (msg::is_string_v<T>) {
    out += '"';
    out += std::string_view(v);
    out += '"';
  } else if constexpr (msg::is_array_v<T> || msg::is_sequence_v<T>) {
    out += '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i > 0) out += ' ';
      const typename T::value_type e = v[i];  // std::vector<bool> has no element references
      inline_text(out, e);
    }
    out += ']';
  } else if constexpr (std::is_class_v<T>) {
    out += '{';
    bool first = true;
    msg::visit_fields(v, [&](std::string_view name, const auto& f) {
      out += first ? "" : " ";
      first = false;
      out += name;
      out += '=';
      inline_text(out, f);
    });
    out += '}';
  } else {
    out += leaf_text(v);
  }
}

// One CSV cell per leaf field, in declaration order; `header` mode writes
// the field paths instead (header.stamp_ns, speed_radps[2], ...). A
// sequence (ROS types), whose length varies from message to message, is
// one cell holding all its elements (inline_text).
struct Cells {
  std::string& out;
  bool header;
  std::string prefix;

  template <class T>
  void operator()(std::string_view name, const T& v) {
    cell(prefix + std::string(name), v);
  }
  template <class T>
  void cell(const std::string& path, const T& v) {
    if constexpr (msg::is_array_v<T>) {
      for (std::size_t i = 0; i < v.size(); ++i) cell(path + "[" + std::to_string(i) + "]", v[i]);
    } else if constexpr (std::is_class_v<T> && !msg::is_string_v<T> && !msg::is_sequence_v<T>) {
      Cells inner{out, header, path + "."};
      msg::visit_fields(v, inner);
    } else if (header) {
      out += "," + path;
    } else {
      out += ',';
      if constexpr (msg::is_string_v<T>) {
        out += csv_quote(std::string_view(v));
      } else if constexpr (msg::is_sequence_v<T>) {
        std::string text;
        inline_text(text, v);
        out += csv_quote(text);
      } else {
        out += leaf_text(v);
      }
    }
  }
};

std::string file_name_for(std::string topic) {
  for (auto& c : topic) {
    if (c == '/') c = '_';
  }
  return topic + ".csv";
}

}  // namespace

bool print_info(const std::string& file, std::FILE* out) {
  mcap::Reader r(file);
  // Every chunk read back whole: what export and replay will meet. A chunk
  // that does not decompress or fails its CRC is named with its offset.
  std::vector<std::string> damaged;
  for (std::size_t i = 0; i < r.chunk_indexes().size(); ++i) {
    const auto& c = r.chunk_indexes()[i];
    try {
      (void)r.chunk_records(c);
    } catch (const mcap::Error& e) {
      damaged.push_back("chunk " + std::to_string(i + 1) + " of " + std::to_string(r.chunk_indexes().size()) +
                        " (log time " + std::to_string(c.message_start_time) + "-" +
                        std::to_string(c.message_end_time) + " ns): " + e.what());
    }
  }
  // A file without a summary has its statistics counted by reading every
  // message, which a damaged chunk stops: count what can be read instead.
  if (!damaged.empty() && !r.has_summary()) {
    for (const auto& d : damaged) std::fprintf(out, "damaged:     %s\n", d.c_str());
    std::fprintf(out, "summary:     none, and %zu of %zu chunks are damaged: `logger recover %s` keeps the rest\n",
                 damaged.size(), r.chunk_indexes().size(), file.c_str());
    return false;
  }
  const auto& st = r.statistics();
  const double duration_s = st.message_count > 1 ? static_cast<double>(st.message_end_time - st.message_start_time) * 1e-9 : 0.0;
  std::fprintf(out, "file:        %s (%s)\n", file.c_str(), human_bytes(static_cast<double>(r.file_size())).c_str());
  std::fprintf(out, "library:     %s\n", r.library().c_str());
  std::fprintf(out, "profile:     %s\n", r.profile().empty() ? "(none)" : r.profile().c_str());
  std::fprintf(out, "messages:    %" PRIu64 "\n", st.message_count);
  std::fprintf(out, "duration:    %.9f s\n", duration_s);
  if (st.message_count > 0) {
    std::fprintf(out, "start:       %s (%.9f)\n", utc_time(static_cast<std::int64_t>(st.message_start_time)).c_str(),
                 static_cast<double>(st.message_start_time) * 1e-9);
    std::fprintf(out, "end:         %s (%.9f)\n", utc_time(static_cast<std::int64_t>(st.message_end_time)).c_str(),
                 static_cast<double>(st.message_end_time) * 1e-9);
  }
  struct Comp {
    std::uint64_t chunks = 0, compressed = 0, uncompressed = 0;
  };
  std::map<std::string, Comp> comp;
  for (const auto& c : r.chunk_indexes()) {
    auto& x = comp[c.compression.empty() ? "none" : c.compression];
    ++x.chunks;
    x.compressed += c.compressed_size;
    x.uncompressed += c.uncompressed_size;
  }
  std::fprintf(out, "compression:\n");
  for (const auto& [name, x] : comp) {
    const double saved = x.uncompressed > 0 ? 100.0 * (1.0 - static_cast<double>(x.compressed) / static_cast<double>(x.uncompressed)) : 0.0;
    std::fprintf(out, "\t%s: [%" PRIu64 "/%zu chunks] [%s/%s (%.2f%%)]", name.c_str(), x.chunks, r.chunk_indexes().size(),
                 human_bytes(static_cast<double>(x.uncompressed)).c_str(), human_bytes(static_cast<double>(x.compressed)).c_str(), saved);
    if (duration_s > 0) std::fprintf(out, " [%s/sec]", human_bytes(static_cast<double>(x.compressed) / duration_s).c_str());
    std::fprintf(out, "\n");
  }
  std::fprintf(out, "channels:\n");
  std::size_t width = 0;
  for (const auto& [id, ch] : r.channels()) width = std::max(width, ch.topic.size());
  for (const auto& [id, ch] : r.channels()) {
    const auto n = st.channel_message_counts.contains(id) ? st.channel_message_counts.at(id) : 0;
    std::string type = "(no schema)";
    if (ch.schema_id != 0) {
      auto s = r.schemas().find(ch.schema_id);
      type = s == r.schemas().end() ? "(schema " + std::to_string(ch.schema_id) + " missing from the file)"
                                    : s->second.name + " [" + s->second.encoding + "]";
    } else if (auto t = ch.metadata.find(std::string(kMetaTypeName)); t != ch.metadata.end()) {
      type = t->second + " [no schema]";
    }
    std::string qos;
    if (auto q = ch.metadata.find(std::string(kMetaQos)); q != ch.metadata.end()) qos = "  " + q->second;
    std::fprintf(out, "\t(%u) %-*s %9" PRIu64 " msgs", id, static_cast<int>(width), ch.topic.c_str(), n);
    if (duration_s > 0) std::fprintf(out, " (%8.2f Hz)", static_cast<double>(n) / duration_s);
    std::fprintf(out, " : %s%s\n", type.c_str(), qos.c_str());
  }
  std::map<std::string, int> md;
  for (const auto& m : r.metadata()) ++md[m.name];
  std::string mds;
  for (const auto& [name, n] : md) mds += (mds.empty() ? "" : ", ") + name + (n > 1 ? " x" + std::to_string(n) : "");
  std::fprintf(out, "schemas: %zu, channels: %zu, chunks: %zu, attachments: %u, metadata: %zu%s\n", r.schemas().size(),
               r.channels().size(), r.chunk_indexes().size(), st.attachment_count, r.metadata().size(),
               mds.empty() ? "" : (" (" + mds + ")").c_str());
  for (const auto& w : r.warnings()) std::fprintf(out, "warning: %s\n", w.c_str());
  for (const auto& d : damaged) std::fprintf(out, "damaged:     %s\n", d.c_str());
  if (r.has_summary() && !damaged.empty()) {
    std::fprintf(out,
                 "summary:     yes, but %zu of %zu chunks are damaged: export and replay refuse them;\n"
                 "             `logger recover %s` rewrites the file without them\n",
                 damaged.size(), r.chunk_indexes().size(), file.c_str());
  } else if (r.has_summary()) {
    std::fprintf(out, "summary:     yes (closed cleanly)\n");
  } else if (r.damage()) {
    std::fprintf(out,
                 "summary:     none: the file was not closed; readable up to offset %" PRIu64
                 " of %" PRIu64 " (%s)\n             `logger recover %s` rewrites it with a summary and index\n",
                 r.damage()->offset, r.file_size(), r.damage()->what.c_str(), file.c_str());
  } else {
    std::fprintf(out, "summary:     none (scanned)\n");
  }
  return damaged.empty();
}

std::vector<std::string> export_csv(const std::string& file, const TopicFilter& topics, const std::string& out_dir) {
  mcap::Reader r(file);
  struct Sink {
    msg::TypeId id;
    std::ofstream out;
    std::string path;
    std::uint64_t rows = 0;
  };
  std::map<std::uint16_t, Sink> sinks;
  std::filesystem::create_directories(out_dir);
  for (const auto& [id, ch] : r.channels()) {
    if (!topics.accepts(ch.topic)) continue;
    if (ch.schema_id == 0) {
      throw std::runtime_error(file + ": channel " + std::to_string(id) + " ('" + ch.topic +
                               "') has no schema: its messages cannot be decoded for CSV");
    }
    auto s = r.schemas().find(ch.schema_id);
    if (s == r.schemas().end()) {
      throw std::runtime_error(file + ": channel " + std::to_string(id) + " ('" + ch.topic + "') refers to schema " +
                               std::to_string(ch.schema_id) + ", which the file does not contain");
    }
    // A schema as the recorder writes it: omgidl under the DDS type name, or
    // (ROS types) ros2msg under the ROS name.
    const msg::TypeInfo* known = nullptr;
    bool same_schema = false;
    for (const auto& t : msg::kTopicTypes) {
      if (s->second.encoding == "ros2msg" ? t.ros_name == s->second.name : t.name == s->second.name) {
        known = &t;
        same_schema = (s->second.encoding == "ros2msg" ? t.ros2msg : t.idl) == s->second.data;
      }
    }
    if (known == nullptr || !same_schema) {
      throw std::runtime_error(file + ": '" + ch.topic + "' is of type " + s->second.name +
                               (known == nullptr ? ", which this build does not know"
                                                 : ", whose schema in the file differs from this build's idl/") +
                               ": export needs the type as this build knows it");
    }
    Sink sink{known->id, {}, (std::filesystem::path(out_dir) / file_name_for(ch.topic)).string(), 0};
    sink.out.open(sink.path);
    if (!sink.out) throw std::runtime_error("cannot write " + sink.path);
    std::string head = "log_time_ns,publish_time_ns";
    msg::visit_topic_type(known->id, [&]<class T>() {
      T blank{};
      Cells c{head, true, ""};
      msg::visit_fields(blank, c);
    });
    sink.out << head << '\n';
    sinks.emplace(id, std::move(sink));
  }
  if (sinks.empty()) throw std::runtime_error(file + ": no channel matches the topics to export");
  std::string line;
  mcap::ReadOptions ro;
  ro.channel_filter = [&](const mcap::Channel& ch) { return sinks.contains(ch.id); };
  r.read_messages(
      [&](const mcap::MessageView& v) {
        auto& sink = sinks.at(v.channel.id);
        line = std::to_string(v.message.log_time) + "," + std::to_string(v.message.publish_time);
        bool ok = true;
        msg::visit_topic_type(sink.id, [&]<class T>() {
          auto m = dds::deserialize<T>(v.message.data);
          if (!m) {
            ok = false;
            return;
          }
          Cells c{line, false, ""};
          msg::visit_fields(*m, c);
        });
        if (!ok) {
          throw std::runtime_error(file + ": message " + std::to_string(v.message.sequence) + " on '" + v.channel.topic +
                                   "' does not decode as its type (chunk at offset " + std::to_string(v.chunk_offset) + ")");
        }
        sink.out << line << '\n';
        ++sink.rows;
        return true;
      },
      ro);
  std::vector<std::string> written;
  for (auto& [id, s] : sinks) {
    s.out.close();
    written.push_back(s.path + " (" + std::to_string(s.rows) + " rows)");
  }
  return written;
}

}  // namespace chassis::logger
