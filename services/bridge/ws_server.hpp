// The WebSocket and HTTP server under the bridge: websocketpp over
// standalone asio, plain (ws://, http://) or TLS (wss://, https://) with a
// certificate and key the user gives. One port serves both: a WebSocket
// upgrade that asks for the `foxglove.websocket.v1` subprotocol opens a
// client; any other GET is an HTTP request (the status page).
//
// Everything websocketpp is behind this interface, in ws_server.cpp, which is
// compiled as C++17: Debian's websocketpp 0.8.2 does not compile as C++20
// (constructors declared with template-ids), the rest of the stack is C++20.
// So this header holds nothing newer than C++17.
//
// Threads: one I/O thread runs every handler and every send. The send_*,
// buffered() and close() calls are for that thread only (from a handler, or
// from something given to post() or after()); post() and after() may be
// called from any thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace chassis::bridge::ws {

using ClientId = std::uint64_t;

struct Settings {
  std::string address = "0.0.0.0";  // where to listen; "127.0.0.1" keeps it to this machine
  std::uint16_t port = 8765;         // 0: any free port (tests; port() says which)
  std::string certificate;           // PEM certificate chain: TLS when given
  std::string private_key;           // its PEM private key (unencrypted)
  std::size_t max_clients = 8;       // WebSocket clients at once; more are refused with 503
  int socket_send_buffer = 64 * 1024;  // SO_SNDBUF per client (0: the kernel's default)
  std::size_t max_message_bytes = 512 * 1024;  // from a client; larger closes it
  std::string subprotocol;           // the one WebSocket subprotocol accepted
};

struct HttpReply {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

struct Events {
  std::function<void(ClientId, const std::string& peer, const std::string& agent)> open;
  std::function<void(ClientId)> close;
  std::function<void(ClientId, const std::string& text)> text;
  std::function<void(ClientId, const std::string& data)> binary;
  std::function<HttpReply(const std::string& path)> http;
};

class Server {
 public:
  // Throws std::runtime_error when the certificate or key cannot be used.
  Server(Settings settings, Events events);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the I/O thread; throws std::runtime_error
  // saying why it cannot (address in use, no permission, bad address).
  void start();
  // Closes every client ("going away"), stops listening, joins the I/O thread.
  void stop();
  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] bool tls() const;

  // I/O thread only.
  void send_text(ClientId c, const std::string& text);
  void send_binary(ClientId c, const void* head, std::size_t head_bytes, const void* body, std::size_t body_bytes);
  // Bytes handed to send_* that have not gone out yet: still in the
  // library's queue, or unsent in the kernel's send queue (SIOCOUTQNSD).
  [[nodiscard]] std::size_t buffered(ClientId c) const;
  void close(ClientId c, const std::string& reason);

  // Any thread.
  void post(std::function<void()> f);
  void after(std::chrono::microseconds delay, std::function<void()> f);

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace chassis::bridge::ws
