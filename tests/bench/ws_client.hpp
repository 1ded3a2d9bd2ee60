// A WebSocket client on websocketpp (standalone asio) for bridge_bench: what
// a Foxglove client does on the wire, with nothing of its own in the way of
// the measurement. Compiled as C++17 for the reason ws_server.hpp gives
// (services/bridge); this header holds nothing newer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace chassis::bench {

class WsClient {
 public:
  // Called on the client's own I/O thread.
  std::function<void(const std::string& text)> on_text;
  std::function<void(const std::uint8_t* data, std::size_t size)> on_binary;

  WsClient();
  ~WsClient();
  // Connects to `url` asking for `subprotocol`, runs its I/O thread; throws
  // std::runtime_error when the connection cannot be made within 10 s.
  void connect(const std::string& url, const std::string& subprotocol);
  // Any thread.
  void send_text(const std::string& text);
  void close();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace chassis::bench
