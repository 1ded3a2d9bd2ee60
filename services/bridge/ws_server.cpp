// websocketpp behind ws::Server (see ws_server.hpp; compiled as C++17).
#define ASIO_STANDALONE
#include "ws_server.hpp"

#include <websocketpp/config/asio.hpp>
#include <websocketpp/server.hpp>

#include <linux/sockios.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <thread>
#include <type_traits>

namespace chassis::bridge::ws {

namespace {

using tcp = asio::ip::tcp;

template <class Socket>
void tune(Socket& s, int send_buffer) {
  asio::error_code ec;
  s.set_option(tcp::no_delay(true), ec);  // a sample goes out when it is sent, not 40 ms later
  if (send_buffer > 0) s.set_option(asio::socket_base::send_buffer_size(send_buffer), ec);
}

}  // namespace

class Server::Impl {
 public:
  virtual ~Impl() = default;
  virtual void start() = 0;
  virtual void stop() = 0;
  [[nodiscard]] virtual std::uint16_t port() const = 0;
  [[nodiscard]] virtual bool tls() const = 0;
  virtual void send_text(ClientId c, const std::string& text) = 0;
  virtual void send_binary(ClientId c, const void* head, std::size_t hn, const void* body, std::size_t bn) = 0;
  [[nodiscard]] virtual std::size_t buffered(ClientId c) const = 0;
  virtual void close(ClientId c, const std::string& reason) = 0;
  virtual void post(std::function<void()> f) = 0;
  virtual void after(std::chrono::microseconds d, std::function<void()> f) = 0;
};

namespace {

template <class Config>
class Endpoint final : public Server::Impl {
  using server_type = websocketpp::server<Config>;
  using connection_ptr = typename server_type::connection_ptr;
  static constexpr bool kSecure = std::is_same_v<Config, websocketpp::config::asio_tls>;

 public:
  Endpoint(Settings s, Events e, std::shared_ptr<asio::ssl::context> tls_context)
      : s_(std::move(s)), e_(std::move(e)), tls_context_(std::move(tls_context)) {
    ws_.init_asio(&io_);
    ws_.set_reuse_addr(true);
    ws_.clear_access_channels(websocketpp::log::alevel::all);
    ws_.clear_error_channels(websocketpp::log::elevel::all);
    ws_.set_error_channels(websocketpp::log::elevel::fatal);
    ws_.set_max_message_size(s_.max_message_bytes);
    ws_.set_max_http_body_size(64 * 1024);
    // Once the TCP connection exists (the socket init handler runs before
    // accept, when options cannot be set yet).
    ws_.set_tcp_pre_init_handler(
        [this](websocketpp::connection_hdl h) { tune(ws_.get_con_from_hdl(h)->get_raw_socket(), s_.socket_send_buffer); });
    if constexpr (kSecure) {
      ws_.set_tls_init_handler([this](websocketpp::connection_hdl) { return tls_context_; });
    }
    ws_.set_validate_handler([this](websocketpp::connection_hdl h) { return validate(h); });
    ws_.set_open_handler([this](websocketpp::connection_hdl h) { on_open(h); });
    ws_.set_close_handler([this](websocketpp::connection_hdl h) { on_close(h); });
    ws_.set_message_handler([this](websocketpp::connection_hdl h, typename server_type::message_ptr m) { on_message(h, m); });
    ws_.set_http_handler([this](websocketpp::connection_hdl h) { on_http(h); });
  }

  ~Endpoint() override { stop(); }

  void start() override {
    asio::error_code ec;
    const auto address = asio::ip::make_address(s_.address, ec);
    if (ec) throw std::runtime_error("address '" + s_.address + "': " + ec.message());
    ws_.listen(tcp::endpoint(address, s_.port), ec);
    if (ec) {
      throw std::runtime_error("cannot listen on " + s_.address + ":" + std::to_string(s_.port) + ": " + ec.message());
    }
    ws_.start_accept(ec);
    if (ec) throw std::runtime_error("cannot accept on " + s_.address + ":" + std::to_string(s_.port) + ": " + ec.message());
    port_ = ws_.get_local_endpoint(ec).port();
    thread_ = std::thread([this] {
      // A handler's exception must not end the server: it ends that call only.
      while (true) {
        try {
          io_.run();
          return;
        } catch (const std::exception& x) {
          std::fprintf(stderr, "bridge: WebSocket handler failed: %s\n", x.what());
        }
      }
    });
  }

  void stop() override {
    if (!thread_.joinable()) return;
    asio::post(io_, [this] {
      asio::error_code ec;
      ws_.stop_listening(ec);
      for (auto& [id, con] : clients_) {
        con->close(websocketpp::close::status::going_away, "bridge stopping", ec);
      }
      // Closing handshakes get a moment; then everything ends.
      auto t = std::make_shared<asio::steady_timer>(io_, std::chrono::milliseconds(300));
      t->async_wait([this, t](const asio::error_code&) { io_.stop(); });
    });
    thread_.join();
    clients_.clear();
  }

  [[nodiscard]] std::uint16_t port() const override { return port_; }
  [[nodiscard]] bool tls() const override { return kSecure; }

  void send_text(ClientId c, const std::string& text) override {
    if (auto con = find(c)) {
      asio::error_code ec = con->send(text, websocketpp::frame::opcode::text);
      (void)ec;  // a closing connection refuses: nothing to do
    }
  }

  void send_binary(ClientId c, const void* head, std::size_t hn, const void* body, std::size_t bn) override {
    auto con = find(c);
    if (!con) return;
    auto m = con->get_message(websocketpp::frame::opcode::binary, hn + bn);
    if (!m) return;
    m->set_payload(head, hn);
    if (bn > 0) m->append_payload(body, bn);
    asio::error_code ec = con->send(m);
    (void)ec;
  }

  [[nodiscard]] std::size_t buffered(ClientId c) const override {
    const auto it = clients_.find(c);
    if (it == clients_.end()) return 0;
    // The library's queue, and what the kernel still holds unsent (not what
    // is sent and unacknowledged: a receiver's delayed ACKs would hold that
    // for 40 ms on a link that is anything but slow). On a slow link, or to
    // a client that does not read, that is where the backlog builds up.
    int in_kernel = 0;
    if (ioctl(it->second->get_raw_socket().native_handle(), SIOCOUTQNSD, &in_kernel) != 0) in_kernel = 0;
    return it->second->get_buffered_amount() + static_cast<std::size_t>(std::max(in_kernel, 0));
  }

  void close(ClientId c, const std::string& reason) override {
    if (auto con = find(c)) {
      asio::error_code ec;
      con->close(websocketpp::close::status::policy_violation, reason.substr(0, 120), ec);
    }
  }

  void post(std::function<void()> f) override { asio::post(io_, std::move(f)); }

  void after(std::chrono::microseconds d, std::function<void()> f) override {
    auto t = std::make_shared<asio::steady_timer>(io_, d);
    t->async_wait([t, f = std::move(f)](const asio::error_code& ec) {
      if (!ec) f();
    });
  }

 private:
  connection_ptr find(ClientId c) const {
    const auto it = clients_.find(c);
    return it == clients_.end() ? nullptr : it->second;
  }

  ClientId id_of(websocketpp::connection_hdl h) const {
    const auto it = ids_.find(h);
    return it == ids_.end() ? 0 : it->second;
  }

  bool validate(websocketpp::connection_hdl h) {
    auto con = ws_.get_con_from_hdl(h);
    const auto& asked = con->get_requested_subprotocols();
    if (std::find(asked.begin(), asked.end(), s_.subprotocol) == asked.end()) {
      con->set_status(websocketpp::http::status_code::bad_request);
      con->set_body("this server speaks the WebSocket subprotocol " + s_.subprotocol + " only\n");
      return false;
    }
    if (clients_.size() >= s_.max_clients) {
      con->set_status(websocketpp::http::status_code::service_unavailable);
      con->set_body("this bridge already has its " + std::to_string(s_.max_clients) + " clients\n");
      return false;
    }
    con->select_subprotocol(s_.subprotocol);
    return true;
  }

  void on_open(websocketpp::connection_hdl h) {
    auto con = ws_.get_con_from_hdl(h);
    const ClientId id = ++next_id_;
    clients_[id] = con;
    ids_[h] = id;
    if (e_.open) e_.open(id, con->get_remote_endpoint(), con->get_request_header("User-Agent"));
  }

  void on_close(websocketpp::connection_hdl h) {
    const ClientId id = id_of(h);
    if (id == 0) return;
    ids_.erase(h);
    clients_.erase(id);
    if (e_.close) e_.close(id);
  }

  void on_message(websocketpp::connection_hdl h, typename server_type::message_ptr m) {
    const ClientId id = id_of(h);
    if (id == 0) return;
    if (m->get_opcode() == websocketpp::frame::opcode::text) {
      if (e_.text) e_.text(id, m->get_payload());
    } else if (e_.binary) {
      e_.binary(id, m->get_payload());
    }
  }

  void on_http(websocketpp::connection_hdl h) {
    auto con = ws_.get_con_from_hdl(h);
    HttpReply r;
    if (con->get_request().get_method() != "GET") {
      r.status = 405;
      r.body = "GET only\n";
    } else if (e_.http) {
      r = e_.http(con->get_resource());
    } else {
      r.status = 404;
    }
    con->set_status(static_cast<websocketpp::http::status_code::value>(r.status));
    con->append_header("Content-Type", r.content_type);
    con->append_header("Cache-Control", "no-store");
    con->set_body(r.body);
  }

  Settings s_;
  Events e_;
  std::shared_ptr<asio::ssl::context> tls_context_;
  asio::io_context io_;
  server_type ws_;
  std::thread thread_;
  std::atomic<std::uint16_t> port_{0};
  // I/O thread only.
  std::map<ClientId, connection_ptr> clients_;
  std::map<websocketpp::connection_hdl, ClientId, std::owner_less<websocketpp::connection_hdl>> ids_;
  ClientId next_id_ = 0;
};

std::shared_ptr<asio::ssl::context> load_tls(const Settings& s) {
  auto ctx = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_server);
  ctx->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                   asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1 |
                   asio::ssl::context::single_dh_use);
  asio::error_code ec;
  ctx->use_certificate_chain_file(s.certificate, ec);
  if (ec) throw std::runtime_error("TLS certificate '" + s.certificate + "': " + ec.message());
  ctx->use_private_key_file(s.private_key, asio::ssl::context::pem, ec);
  if (ec) throw std::runtime_error("TLS private key '" + s.private_key + "': " + ec.message());
  if (SSL_CTX_check_private_key(ctx->native_handle()) != 1) {
    throw std::runtime_error("TLS private key '" + s.private_key + "' does not belong to certificate '" +
                             s.certificate + "'");
  }
  return ctx;
}

}  // namespace

Server::Server(Settings settings, Events events) {
  const bool secure = !settings.certificate.empty() || !settings.private_key.empty();
  if (secure && (settings.certificate.empty() || settings.private_key.empty())) {
    throw std::runtime_error("TLS needs both a certificate and its private key");
  }
  if (secure) {
    auto ctx = load_tls(settings);
    impl_ = std::make_unique<Endpoint<websocketpp::config::asio_tls>>(std::move(settings), std::move(events), std::move(ctx));
  } else {
    impl_ = std::make_unique<Endpoint<websocketpp::config::asio>>(std::move(settings), std::move(events), nullptr);
  }
}

Server::~Server() = default;
void Server::start() { impl_->start(); }
void Server::stop() { impl_->stop(); }
std::uint16_t Server::port() const { return impl_->port(); }
bool Server::tls() const { return impl_->tls(); }
void Server::send_text(ClientId c, const std::string& text) { impl_->send_text(c, text); }
void Server::send_binary(ClientId c, const void* head, std::size_t hn, const void* body, std::size_t bn) {
  impl_->send_binary(c, head, hn, body, bn);
}
std::size_t Server::buffered(ClientId c) const { return impl_->buffered(c); }
void Server::close(ClientId c, const std::string& reason) { impl_->close(c, reason); }
void Server::post(std::function<void()> f) { impl_->post(std::move(f)); }
void Server::after(std::chrono::microseconds d, std::function<void()> f) { impl_->after(d, std::move(f)); }

}  // namespace chassis::bridge::ws
