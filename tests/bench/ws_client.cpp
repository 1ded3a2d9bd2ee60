// websocketpp behind bench::WsClient (ws_client.hpp; compiled as C++17).
#define ASIO_STANDALONE
#include "ws_client.hpp"

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>

namespace chassis::bench {

class WsClient::Impl {
 public:
  using client_type = websocketpp::client<websocketpp::config::asio_client>;
  client_type ws;
  websocketpp::connection_hdl hdl;
  std::thread thread;
};

WsClient::WsClient() : impl_(std::make_unique<Impl>()) {
  auto& ws = impl_->ws;
  ws.clear_access_channels(websocketpp::log::alevel::all);
  ws.clear_error_channels(websocketpp::log::elevel::all);
  ws.init_asio();
  ws.set_message_handler([this](websocketpp::connection_hdl, Impl::client_type::message_ptr m) {
    const auto& p = m->get_payload();
    if (m->get_opcode() == websocketpp::frame::opcode::text) {
      if (on_text) on_text(p);
    } else if (on_binary) {
      on_binary(reinterpret_cast<const std::uint8_t*>(p.data()), p.size());
    }
  });
}

WsClient::~WsClient() { close(); }

void WsClient::connect(const std::string& url, const std::string& subprotocol) {
  auto& ws = impl_->ws;
  std::promise<std::string> opened;
  auto result = opened.get_future();
  ws.set_open_handler([&opened](websocketpp::connection_hdl) { opened.set_value(""); });
  ws.set_fail_handler([&opened, this](websocketpp::connection_hdl h) {
    opened.set_value("connection failed: " + impl_->ws.get_con_from_hdl(h)->get_ec().message());
  });
  asio::error_code ec;
  auto con = ws.get_connection(url, ec);
  if (ec) throw std::runtime_error(url + ": " + ec.message());
  con->add_subprotocol(subprotocol);
  impl_->hdl = con->get_handle();
  ws.connect(con);
  impl_->thread = std::thread([this] { impl_->ws.run(); });
  if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) throw std::runtime_error(url + ": no answer");
  const auto why = result.get();
  if (!why.empty()) throw std::runtime_error(url + ": " + why);
}

void WsClient::send_text(const std::string& text) {
  asio::error_code ec;
  impl_->ws.send(impl_->hdl, text, websocketpp::frame::opcode::text, ec);
}

void WsClient::close() {
  if (!impl_->thread.joinable()) return;
  asio::error_code ec;
  impl_->ws.close(impl_->hdl, websocketpp::close::status::going_away, "done", ec);
  impl_->ws.stop_perpetual();
  auto& t = impl_->thread;
  // A close handshake the server does not answer must not hang the tool.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  impl_->ws.stop();
  t.join();
}

}  // namespace chassis::bench
