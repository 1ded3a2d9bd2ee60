// The bridge's core: Foxglove WebSocket clients on one side, the DDS
// samples of the channels they subscribe to on the other.
//
//   DDS listener thread   forward(): the sample's bytes copied once into a
//                         shared Sample, queued for each subscribed client
//                         (ClientQueues: newest wins, byte budget, classes);
//                         the client's pump is posted. Nothing here waits
//                         on a socket.
//   I/O thread            every client's protocol (subscribe, unsubscribe,
//                         client publish), and the pump: frames from the
//                         client's queues to the WebSocket while less than its
//                         send window is unacknowledged (in the library's
//                         queue or the kernel's; SendWindow) — so what
//                         waits for a slow client waits in its own queues,
//                         where the flow-control rules apply, not in socket
//                         buffers where it goes stale, and a stalled one
//                         costs only its bounded queues.
//   the caller's thread   advertise() / unadvertise() as discovery finds
//                         topics, subscribed() to know which DDS readers to
//                         hold, broadcast_time(), report().
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "channels.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/validate.hpp"
#include "flow.hpp"
#include "protocol.hpp"
#include "timebase.hpp"
#include "ws_server.hpp"

namespace chassis::bridge {

struct BridgeSettings {
  ws::Settings server;
  std::size_t client_budget_bytes = 1024 * 1024;  // per client, over all its queues
  // Per client, sent and not acknowledged by it: what it took in the last
  // send_window_ns at its rate, at least send_window_bytes, at most
  // send_window_max_bytes (SendWindow).
  std::size_t send_window_bytes = 16 * 1024;
  std::size_t send_window_max_bytes = 4u << 20;
  std::int64_t send_window_ns = 100'000'000;
  // Protocol messages (advertise, status) bypass the queues; a client that
  // lets more than this pile up unread is closed.
  std::size_t stalled_limit_bytes = 8u << 20;
  bool client_publish = false;
  double publish_rate_hz = 100;  // per driving client, bursts of a tenth of a second
  // OperatorInput's door rule (chassis/service/validate.hpp) with these
  // limits (the vehicle file's, InputLimits::from_vehicle) is applied to
  // every client message before it is published; default: no velocity limit,
  // finiteness, stick ranges and enums only.
  service::InputLimits input_limits;
  std::string name = "chassis bridge";
  std::vector<std::pair<std::string, std::string>> metadata;  // serverInfo metadata
};

struct Hooks {
  // I/O thread: publishes an OperatorInput a client sent (or the release
  // when the driving client lets go); a refusal reason instead, if any.
  std::function<std::optional<std::string>(const msg::OperatorInput&)> publish;
  // I/O thread: an HTTP GET of `path`.
  std::function<ws::HttpReply(const std::string& path)> http;
  // I/O thread: something worth a log line or a Diagnostic.
  std::function<void(msg::DiagnosticLevel, const std::string& key, const std::string& message)> notice;
};

struct Client;

// One advertised channel's forwarding state; the caller's DDS reader for it
// calls Bridge::forward with it.
class Channel {
 public:
  explicit Channel(ChannelInfo info) : info_(std::move(info)) {}
  [[nodiscard]] const ChannelInfo& info() const { return info_; }

 private:
  friend class Bridge;
  struct Subscriber {
    std::shared_ptr<Client> client;
    std::uint32_t subscription;
  };
  const ChannelInfo info_;
  mutable std::mutex m_;  // before any client's mutex
  std::vector<Subscriber> subscribers_;
  std::deque<SamplePtr> history_;  // transient-local channels: the newest samples, for late subscribers
  std::atomic<std::uint64_t> received_{0};
  std::uint64_t ended_sent_ = 0, ended_dropped_ = 0;  // of subscriptions that ended
};
using ChannelHandle = std::shared_ptr<Channel>;

struct ClientReport {
  std::string peer, agent;
  std::uint32_t subscriptions = 0;
  std::uint64_t sent = 0, dropped = 0;
  std::size_t queued_bytes = 0;
  bool publishing = false;
};
struct ChannelReport {
  std::uint32_t id = 0;
  std::string topic;
  Priority priority = Priority::Bulk;
  std::uint32_t subscribers = 0;
  std::uint64_t received = 0, sent = 0, dropped = 0;
};
struct Report {
  std::vector<ClientReport> clients;
  std::vector<ChannelReport> channels;  // advertised now
  std::uint64_t sent = 0, dropped = 0;  // every client since start
  std::uint64_t published = 0, refused = 0;
};

class Bridge {
 public:
  // Throws std::runtime_error for an unusable TLS certificate or key.
  Bridge(BridgeSettings settings, Hooks hooks, const TimeBase& time);
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  void start();  // listens; throws std::runtime_error saying why it cannot
  void stop();   // closes every client
  [[nodiscard]] std::uint16_t port() const { return server_.port(); }
  [[nodiscard]] bool tls() const { return server_.tls(); }
  [[nodiscard]] const BridgeSettings& settings() const { return s_; }

  ChannelHandle advertise(const ChannelInfo& c);
  void unadvertise(std::uint32_t id);
  // From a DDS listener thread: one sample of `c`.
  void forward(Channel& c, std::span<const std::uint8_t> cdr, const dds::SampleInfo& info);
  // The advertised channels some client subscribes to now.
  [[nodiscard]] std::vector<ChannelHandle> subscribed() const;
  // Sends every client a time message (the protocol's `time` capability).
  void broadcast_time(std::int64_t ns);

  [[nodiscard]] Report report() const;

 private:
  // I/O thread.
  void on_open(ws::ClientId id, const std::string& peer, const std::string& agent);
  void on_close(ws::ClientId id);
  void on_text(ws::ClientId id, const std::string& text);
  void on_binary(ws::ClientId id, const std::string& data);
  void subscribe(Client& c, const std::shared_ptr<Client>& cp, const protocol::Subscribe& s);
  void end_subscription(Client& c, std::uint32_t subscription);
  void client_advertise(Client& c, const std::shared_ptr<Client>& cp, const protocol::Advertise& a);
  void client_unadvertise(Client& c, const protocol::Unadvertise& u);
  void let_go(Client& c);
  void error(Client& c, const std::string& message);
  void pump(const std::shared_ptr<Client>& c);
  [[nodiscard]] std::shared_ptr<Client> client(ws::ClientId id) const;
  // Any thread.
  void schedule(const std::shared_ptr<Client>& c);

  BridgeSettings s_;
  Hooks hooks_;
  const TimeBase& time_;
  ws::Server server_;

  mutable std::mutex channels_m_;
  std::map<std::uint32_t, ChannelHandle> channels_;  // advertised (the caller's view)

  // I/O thread's view.
  std::map<std::uint32_t, ChannelHandle> advertised_;
  std::shared_ptr<Client> driver_;  // the client whose OperatorInput is published

  mutable std::mutex clients_m_;  // the map; each client has its own mutex for its queues
  std::map<ws::ClientId, std::shared_ptr<Client>> clients_;

  std::atomic<std::uint64_t> serial_{0};
  std::atomic<std::uint64_t> ended_sent_{0}, ended_dropped_{0};  // of clients gone
  std::atomic<std::uint64_t> published_{0}, refused_{0};
};

}  // namespace chassis::bridge
