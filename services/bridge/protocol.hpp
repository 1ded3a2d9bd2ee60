// The Foxglove WebSocket protocol, `foxglove.websocket.v1`, as far as the
// bridge speaks it: what a client may send, parsed and checked (the only
// input the bridge takes from the network besides HTTP requests), and what
// the server sends, built. No sockets here: tests and the fuzzer call it as is.
//
// Client JSON: subscribe, unsubscribe, advertise, unadvertise (client
// channels, for client publish). The protocol's other operations
// (parameters, services, connection graph, assets) are recognised and
// answered with a status saying the bridge does not offer them.
// Client binary: opcode 1, message data on a client channel.
// Server binary: opcode 1 message data, opcode 2 time; all integers little-endian.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace chassis::bridge::protocol {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

// A client message the bridge cannot take; what() is sent back as an error status.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bounds on what one client message may hold.
inline constexpr std::size_t kMaxTextBytes = 256 * 1024;
inline constexpr std::size_t kMaxItems = 4096;       // subscriptions or channels in one message
inline constexpr std::size_t kMaxNameBytes = 256;    // topic, encoding, schema name

struct Subscribe {
  struct Item {
    std::uint32_t id;
    std::uint32_t channel;
  };
  std::vector<Item> subscriptions;
};
struct Unsubscribe {
  std::vector<std::uint32_t> ids;
};
struct ClientChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
  std::string schema_encoding;  // may be empty
};
struct Advertise {
  std::vector<ClientChannel> channels;
};
struct Unadvertise {
  std::vector<std::uint32_t> ids;
};
// A known operation of the protocol that the bridge does not offer.
struct NotOffered {
  std::string op;
};
using ClientText = std::variant<Subscribe, Unsubscribe, Advertise, Unadvertise, NotOffered>;

// Parses one text frame; throws Error saying what is wrong.
ClientText parse_client_text(std::string_view text);

struct ClientData {
  std::uint32_t channel = 0;
  std::span<const std::uint8_t> payload;  // into the frame
};
// Parses one binary frame; throws Error for an unknown opcode or a short frame.
ClientData parse_client_binary(std::span<const std::uint8_t> frame);

// ---- server messages -------------------------------------------------------

struct ServerInfo {
  std::string name;
  bool client_publish = false;
  std::vector<std::string> supported_encodings;  // for client publish
  std::vector<std::pair<std::string, std::string>> metadata;
  std::string session_id;
};
std::string server_info(const ServerInfo& info);

enum class Level : std::uint8_t { Info = 0, Warning = 1, Error = 2 };
std::string status(Level level, std::string_view message, std::string_view id = {});

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr"
  std::string schema_name;      // "chassis::WheelState"
  std::string schema;           // the IDL text
  std::string schema_encoding;  // "omgidl"
};
std::string advertise(std::span<const Channel> channels);
std::string unadvertise(std::span<const std::uint32_t> ids);

// The 13 bytes before a message's payload: opcode 1, subscription id, timestamp.
void message_data_header(std::uint32_t subscription, std::uint64_t timestamp_ns, std::uint8_t out[13]);
// The whole time frame: opcode 2, timestamp.
std::string time_frame(std::uint64_t timestamp_ns);

}  // namespace chassis::bridge::protocol
