#include "protocol.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <limits>

namespace chassis::bridge::protocol {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& what) { throw Error(what); }

const json& member(const json& o, const char* key, std::string_view op) {
  const auto it = o.find(key);
  if (it == o.end()) fail(std::string(op) + ": '" + key + "' missing");
  return *it;
}

std::uint32_t id_value(const json& v, std::string_view what) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
    fail(std::string(what) + ": expected an integer 0.." + std::to_string(std::numeric_limits<std::uint32_t>::max()));
  }
  const auto n = v.get<std::uint64_t>();
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    fail(std::string(what) + ": " + std::to_string(n) + " is beyond 32 bits");
  }
  return static_cast<std::uint32_t>(n);
}

const json& array_of(const json& o, const char* key, std::string_view op) {
  const json& a = member(o, key, op);
  if (!a.is_array()) fail(std::string(op) + ": '" + key + "' must be an array");
  if (a.size() > kMaxItems) fail(std::string(op) + ": more than " + std::to_string(kMaxItems) + " entries in '" + key + "'");
  return a;
}

std::string name_value(const json& o, const char* key, std::string_view op, bool required) {
  const auto it = o.find(key);
  if (it == o.end() || it->is_null()) {
    if (required) fail(std::string(op) + ": '" + key + "' missing");
    return {};
  }
  if (!it->is_string()) fail(std::string(op) + ": '" + key + "' must be a string");
  auto s = it->get<std::string>();
  if (s.size() > kMaxNameBytes) fail(std::string(op) + ": '" + key + "' longer than " + std::to_string(kMaxNameBytes) + " bytes");
  return s;
}

std::vector<std::uint32_t> ids_of(const json& o, const char* key, std::string_view op) {
  std::vector<std::uint32_t> out;
  for (const auto& v : array_of(o, key, op)) out.push_back(id_value(v, std::string(op) + " " + key));
  return out;
}

void put_le(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

ClientText parse_client_text(std::string_view text) {
  if (text.size() > kMaxTextBytes) fail("message longer than " + std::to_string(kMaxTextBytes) + " bytes");
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) fail("not JSON");
  if (!j.is_object()) fail("expected a JSON object with an 'op'");
  const auto op_it = j.find("op");
  if (op_it == j.end() || !op_it->is_string()) fail("expected a JSON object with an 'op'");
  const std::string op = op_it->get<std::string>();

  if (op == "subscribe") {
    Subscribe s;
    for (const auto& item : array_of(j, "subscriptions", op)) {
      if (!item.is_object()) fail("subscribe: each subscription must be an object {id, channelId}");
      s.subscriptions.push_back(
          {id_value(member(item, "id", op), "subscribe id"), id_value(member(item, "channelId", op), "subscribe channelId")});
    }
    return s;
  }
  if (op == "unsubscribe") return Unsubscribe{ids_of(j, "subscriptionIds", op)};
  if (op == "advertise") {
    Advertise a;
    for (const auto& item : array_of(j, "channels", op)) {
      if (!item.is_object()) fail("advertise: each channel must be an object");
      ClientChannel c;
      c.id = id_value(member(item, "id", op), "advertise id");
      c.topic = name_value(item, "topic", op, true);
      c.encoding = name_value(item, "encoding", op, true);
      c.schema_name = name_value(item, "schemaName", op, true);
      c.schema_encoding = name_value(item, "schemaEncoding", op, false);
      a.channels.push_back(std::move(c));
    }
    return a;
  }
  if (op == "unadvertise") return Unadvertise{ids_of(j, "channelIds", op)};
  for (const char* known : {"getParameters", "setParameters", "subscribeParameterUpdates", "unsubscribeParameterUpdates",
                            "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset"}) {
    if (op == known) return NotOffered{op};
  }
  fail("unknown op '" + op.substr(0, kMaxNameBytes) + "'");
}

ClientData parse_client_binary(std::span<const std::uint8_t> frame) {
  if (frame.empty()) fail("empty binary message");
  if (frame[0] == 2) fail("service calls are not offered");
  if (frame[0] != 1) fail("unknown binary opcode " + std::to_string(frame[0]));
  if (frame.size() < 5) fail("client message data shorter than its 5-byte header");
  ClientData d;
  d.channel = std::uint32_t{frame[1]} | std::uint32_t{frame[2]} << 8 | std::uint32_t{frame[3]} << 16 |
              std::uint32_t{frame[4]} << 24;
  d.payload = frame.subspan(5);
  return d;
}

std::string server_info(const ServerInfo& info) {
  json j{{"op", "serverInfo"}, {"name", info.name}};
  json caps = json::array({"time"});
  if (info.client_publish) caps.push_back("clientPublish");
  j["capabilities"] = caps;
  if (info.client_publish) j["supportedEncodings"] = info.supported_encodings;
  json meta = json::object();
  for (const auto& [k, v] : info.metadata) meta[k] = v;
  j["metadata"] = meta;
  if (!info.session_id.empty()) j["sessionId"] = info.session_id;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string status(Level level, std::string_view message, std::string_view id) {
  json j{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}};
  if (!id.empty()) j["id"] = id;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string advertise(std::span<const Channel> channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string unadvertise(std::span<const std::uint32_t> ids) {
  return json{{"op", "unadvertise"}, {"channelIds", std::vector<std::uint32_t>(ids.begin(), ids.end())}}.dump();
}

void message_data_header(std::uint32_t subscription, std::uint64_t timestamp_ns, std::uint8_t out[13]) {
  out[0] = 1;
  put_le(out + 1, subscription, 4);
  put_le(out + 5, timestamp_ns, 8);
}

std::string time_frame(std::uint64_t timestamp_ns) {
  std::uint8_t b[9];
  b[0] = 2;
  put_le(b + 1, timestamp_ns, 8);
  return std::string(reinterpret_cast<const char*>(b), sizeof b);
}

}  // namespace chassis::bridge::protocol
