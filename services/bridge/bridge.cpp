#include "bridge.hpp"

#include <algorithm>
#include <cstdio>

#include "chassis/core/clock.hpp"
#include "chassis/service/door.hpp"
#include "publish.hpp"

namespace chassis::bridge {

// One WebSocket client.
struct Client {
  Client(ws::ClientId i, std::string p, std::string a, const BridgeSettings& s)
      : id(i),
        peer(std::move(p)),
        agent(std::move(a)),
        queues(s.client_budget_bytes),
        window(s.send_window_bytes, s.send_window_max_bytes, s.send_window_ns),
        limit(s.publish_rate_hz, std::max(1.0, s.publish_rate_hz / 10)) {}

  const ws::ClientId id;
  const std::string peer, agent;

  std::mutex m;  // guards queues and pending_time (DDS threads and the I/O thread)
  ClientQueues queues;
  std::optional<std::int64_t> pending_time;
  std::atomic<bool> pump_posted{false};
  std::atomic<bool> driving{false};  // its OperatorInput is the one published

  // I/O thread only.
  bool closed = false;
  bool timer_armed = false;
  std::chrono::microseconds backoff{1000};
  SendWindow window;
  std::map<std::uint32_t, ChannelHandle> subscriptions;
  std::map<std::uint32_t, protocol::ClientChannel> publishing;  // client channels accepted for publish
  RateLimit limit;
  std::int64_t error_window_ns = 0;
  int errors_in_window = 0;
};

namespace {

ws::Settings server_settings(ws::Settings s) {
  s.subprotocol = std::string(protocol::kSubprotocol);
  return s;
}

}  // namespace

Bridge::Bridge(BridgeSettings settings, Hooks hooks, const TimeBase& time)
    : s_(std::move(settings)),
      hooks_(std::move(hooks)),
      time_(time),
      server_(server_settings(s_.server),
              ws::Events{
                  [this](ws::ClientId id, const std::string& peer, const std::string& agent) { on_open(id, peer, agent); },
                  [this](ws::ClientId id) { on_close(id); },
                  [this](ws::ClientId id, const std::string& t) { on_text(id, t); },
                  [this](ws::ClientId id, const std::string& d) { on_binary(id, d); },
                  [this](const std::string& path) {
                    return hooks_.http ? hooks_.http(path) : ws::HttpReply{404, "text/plain", "not found\n"};
                  },
              }) {}

Bridge::~Bridge() { stop(); }

void Bridge::start() { server_.start(); }

void Bridge::stop() {
  server_.stop();
  std::lock_guard lock(clients_m_);
  clients_.clear();
}

std::shared_ptr<Client> Bridge::client(ws::ClientId id) const {
  std::lock_guard lock(clients_m_);
  const auto it = clients_.find(id);
  return it == clients_.end() ? nullptr : it->second;
}

// ---- channels (the caller's thread) -----------------------------------------

ChannelHandle Bridge::advertise(const ChannelInfo& info) {
  auto h = std::make_shared<Channel>(info);
  {
    std::lock_guard lock(channels_m_);
    channels_[info.id] = h;
  }
  server_.post([this, h] {
    advertised_[h->info().id] = h;
    const auto& i = h->info();
    const protocol::Channel c{i.id, i.topic, "cdr", i.schema_name, i.schema, i.schema_encoding};
    const std::string text = protocol::advertise(std::span(&c, 1));
    std::lock_guard lock(clients_m_);
    for (const auto& [id, cl] : clients_) server_.send_text(id, text);
  });
  return h;
}

void Bridge::unadvertise(std::uint32_t id) {
  {
    std::lock_guard lock(channels_m_);
    channels_.erase(id);
  }
  server_.post([this, id] {
    advertised_.erase(id);
    std::vector<std::shared_ptr<Client>> all;
    {
      std::lock_guard lock(clients_m_);
      for (const auto& [cid, c] : clients_) all.push_back(c);
    }
    const std::string text = protocol::unadvertise(std::span(&id, 1));
    for (const auto& c : all) {
      std::vector<std::uint32_t> ended;
      for (const auto& [sub, h] : c->subscriptions) {
        if (h->info().id == id) ended.push_back(sub);
      }
      for (auto sub : ended) end_subscription(*c, sub);
      server_.send_text(c->id, text);
    }
  });
}

std::vector<ChannelHandle> Bridge::subscribed() const {
  std::vector<ChannelHandle> out;
  std::lock_guard lock(channels_m_);
  for (const auto& [id, h] : channels_) {
    std::lock_guard l(h->m_);
    if (!h->subscribers_.empty()) out.push_back(h);
  }
  return out;
}

void Bridge::broadcast_time(std::int64_t ns) {
  std::vector<std::shared_ptr<Client>> all;
  {
    std::lock_guard lock(clients_m_);
    for (const auto& [id, c] : clients_) all.push_back(c);
  }
  for (const auto& c : all) {
    {
      std::lock_guard l(c->m);
      c->pending_time = ns;
    }
    schedule(c);
  }
}

// ---- samples (DDS threads) ---------------------------------------------------

void Bridge::forward(Channel& ch, std::span<const std::uint8_t> cdr, const dds::SampleInfo& info) {
  auto s = std::make_shared<Sample>();
  s->cdr.assign(cdr.begin(), cdr.end());
  s->receive_ns = info.receive_stamp_ns != 0 ? info.receive_stamp_ns : clock::wall_ns();
  s->mono_ns = clock::monotonic_ns();
  s->timestamp_ns = time_.at(s->receive_ns, s->mono_ns);
  s->serial = serial_.fetch_add(1, std::memory_order_relaxed);
  ch.received_.fetch_add(1, std::memory_order_relaxed);
  const SamplePtr shared = std::move(s);

  // At most a few clients: collected under the channel's lock, woken after it.
  std::shared_ptr<Client> wake[16];
  std::size_t n_wake = 0;
  std::vector<std::shared_ptr<Client>> more;
  {
    std::lock_guard lock(ch.m_);
    if (ch.info_.reader_qos.durability == dds::Durability::TransientLocal) {
      ch.history_.push_back(shared);
      while (ch.history_.size() > ch.info_.policy.depth) ch.history_.pop_front();
    }
    for (const auto& sub : ch.subscribers_) {
      {
        std::lock_guard l(sub.client->m);
        sub.client->queues.push(sub.subscription, shared);
      }
      if (n_wake < std::size(wake)) {
        wake[n_wake++] = sub.client;
      } else {
        more.push_back(sub.client);
      }
    }
  }
  for (std::size_t i = 0; i < n_wake; ++i) schedule(wake[i]);
  for (const auto& c : more) schedule(c);
}

void Bridge::schedule(const std::shared_ptr<Client>& c) {
  if (c->pump_posted.exchange(true, std::memory_order_acq_rel)) return;
  server_.post([this, c] { pump(c); });
}

// ---- the pump (I/O thread) --------------------------------------------------

void Bridge::pump(const std::shared_ptr<Client>& cp) {
  Client& c = *cp;
  c.pump_posted.store(false, std::memory_order_release);
  if (c.closed) return;
  bool backlog = false;
  // What the client has not acknowledged yet (one look at the socket per
  // pump), plus what this pump hands over.
  std::size_t in_flight = server_.buffered(c.id);
  const std::int64_t now = clock::monotonic_ns();
  const std::size_t window = c.window.update(now, in_flight);
  while (true) {
    if (in_flight >= window) {
      backlog = true;
      break;
    }
    std::optional<std::int64_t> t;
    std::optional<ClientQueues::Next> next;
    {
      std::lock_guard l(c.m);
      if (c.pending_time) {
        t = c.pending_time;
        c.pending_time.reset();
      } else {
        next = c.queues.pop(now);
      }
    }
    if (t) {
      const std::string frame = protocol::time_frame(static_cast<std::uint64_t>(*t));
      server_.send_binary(c.id, frame.data(), frame.size(), nullptr, 0);
      in_flight += frame.size();
      continue;
    }
    if (!next) break;
    std::uint8_t head[kFrameHeaderBytes];
    protocol::message_data_header(next->subscription, static_cast<std::uint64_t>(next->sample->timestamp_ns), head);
    server_.send_binary(c.id, head, sizeof head, next->sample->cdr.data(), next->sample->cdr.size());
    in_flight += frame_bytes(*next->sample);
  }
  if (in_flight > s_.stalled_limit_bytes) {
    server_.close(c.id, "not reading: " + std::to_string(in_flight) + " bytes unacknowledged");
    return;
  }
  c.window.stopped_at(in_flight);
  if (!backlog || c.timer_armed) return;
  // The buffers drain without telling: look again in a millisecond while the
  // client takes data, less and less often while it takes none (stalled).
  c.backoff = c.window.progressed() ? std::chrono::microseconds(1000)
                                    : std::min(c.backoff * 2, std::chrono::microseconds(50'000));
  c.timer_armed = true;
  std::weak_ptr<Client> weak = cp;
  server_.after(c.backoff, [this, weak] {
    if (auto p = weak.lock()) {
      p->timer_armed = false;
      pump(p);
    }
  });
}

// ---- clients (I/O thread) ---------------------------------------------------

void Bridge::on_open(ws::ClientId id, const std::string& peer, const std::string& agent) {
  auto c = std::make_shared<Client>(id, peer, agent, s_);
  {
    std::lock_guard lock(clients_m_);
    clients_[id] = c;
  }
  protocol::ServerInfo info;
  info.name = s_.name;
  info.client_publish = s_.client_publish;
  for (auto e : kPublishEncodings) info.supported_encodings.emplace_back(e);
  info.metadata = s_.metadata;
  info.session_id = std::to_string(clock::wall_ns());
  server_.send_text(id, protocol::server_info(info));
  std::vector<protocol::Channel> list;
  for (const auto& [cid, h] : advertised_) {
    const auto& i = h->info();
    list.push_back({i.id, i.topic, "cdr", i.schema_name, i.schema, i.schema_encoding});
  }
  if (!list.empty()) server_.send_text(id, protocol::advertise(list));
  if (hooks_.notice) {
    hooks_.notice(msg::DiagnosticLevel::Info, "client.connected",
                  "client " + peer + (agent.empty() ? "" : " (" + agent + ")") + " connected");
  }
}

void Bridge::on_close(ws::ClientId id) {
  auto c = client(id);
  if (!c) return;
  c->closed = true;
  std::vector<std::uint32_t> subs;
  for (const auto& [sub, h] : c->subscriptions) subs.push_back(sub);
  for (auto sub : subs) end_subscription(*c, sub);
  if (driver_ == c) let_go(*c);
  {
    std::lock_guard l(c->m);
    ended_sent_ += c->queues.sent();
    ended_dropped_ += c->queues.dropped();
  }
  {
    std::lock_guard lock(clients_m_);
    clients_.erase(id);
  }
  if (hooks_.notice) hooks_.notice(msg::DiagnosticLevel::Info, "client.disconnected", "client " + c->peer + " disconnected");
}

void Bridge::error(Client& c, const std::string& message) {
  ++refused_;
  // A client that sends nothing but errors gets ten answers a second.
  const auto now = clock::monotonic_ns();
  if (now - c.error_window_ns > 1'000'000'000) {
    c.error_window_ns = now;
    c.errors_in_window = 0;
  }
  if (++c.errors_in_window <= 10) server_.send_text(c.id, protocol::status(protocol::Level::Error, message));
}

void Bridge::on_text(ws::ClientId id, const std::string& text) {
  auto cp = client(id);
  if (!cp) return;
  Client& c = *cp;
  try {
    const auto op = protocol::parse_client_text(text);
    std::visit(
        [&](const auto& m) {
          using T = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<T, protocol::Subscribe>) {
            subscribe(c, cp, m);
          } else if constexpr (std::is_same_v<T, protocol::Unsubscribe>) {
            for (auto sub : m.ids) {
              if (c.subscriptions.contains(sub)) {
                end_subscription(c, sub);
              } else {
                error(c, "unsubscribe: no subscription " + std::to_string(sub));
              }
            }
          } else if constexpr (std::is_same_v<T, protocol::Advertise>) {
            client_advertise(c, cp, m);
          } else if constexpr (std::is_same_v<T, protocol::Unadvertise>) {
            client_unadvertise(c, m);
          } else {
            error(c, "'" + m.op + "' is not offered by this bridge (channels and client publish only)");
          }
        },
        op);
  } catch (const protocol::Error& e) {
    error(c, e.what());
  }
}

void Bridge::subscribe(Client& c, const std::shared_ptr<Client>& cp, const protocol::Subscribe& s) {
  for (const auto& item : s.subscriptions) {
    if (c.subscriptions.contains(item.id)) {
      error(c, "subscribe: subscription id " + std::to_string(item.id) + " is in use");
      continue;
    }
    const auto it = advertised_.find(item.channel);
    if (it == advertised_.end()) {
      error(c, "subscribe: no channel " + std::to_string(item.channel));
      continue;
    }
    const bool twice = std::any_of(c.subscriptions.begin(), c.subscriptions.end(),
                                   [&](const auto& kv) { return kv.second->info().id == item.channel; });
    if (twice) {
      error(c, "subscribe: channel " + std::to_string(item.channel) + " is subscribed already");
      continue;
    }
    Channel& ch = *it->second;
    {
      std::lock_guard lock(ch.m_);
      {
        std::lock_guard l(c.m);
        c.queues.add(item.id, item.channel, ch.info_.policy);
        for (const auto& h : ch.history_) c.queues.push(item.id, h);
      }
      ch.subscribers_.push_back({cp, item.id});
    }
    c.subscriptions[item.id] = it->second;
  }
  schedule(cp);
}

void Bridge::end_subscription(Client& c, std::uint32_t subscription) {
  const auto it = c.subscriptions.find(subscription);
  if (it == c.subscriptions.end()) return;
  Channel& ch = *it->second;
  {
    std::lock_guard lock(ch.m_);
    std::erase_if(ch.subscribers_, [&](const Channel::Subscriber& s) {
      return s.client.get() == &c && s.subscription == subscription;
    });
    QueueCounts counts;
    {
      std::lock_guard l(c.m);
      counts = c.queues.counts(subscription);
      c.queues.remove(subscription);
    }
    ch.ended_sent_ += counts.sent;
    ch.ended_dropped_ += counts.dropped;
  }
  c.subscriptions.erase(it);
}

void Bridge::client_advertise(Client& c, const std::shared_ptr<Client>& cp, const protocol::Advertise& a) {
  for (const auto& ch : a.channels) {
    if (auto why = refuse_client_channel(ch, s_.client_publish)) {
      error(c, *why);
      continue;
    }
    if (driver_ && driver_ != cp) {
      error(c, "'" + ch.topic + "': client " + driver_->peer + " is driving; one client drives at a time");
      continue;
    }
    c.publishing[ch.id] = ch;
    if (driver_ != cp) {
      driver_ = cp;
      c.driving = true;
      if (hooks_.notice) {
        hooks_.notice(msg::DiagnosticLevel::Info, "client.driving",
                      "client " + c.peer + " publishes OperatorInput through the bridge");
      }
    }
  }
}

void Bridge::client_unadvertise(Client& c, const protocol::Unadvertise& u) {
  for (auto id : u.ids) c.publishing.erase(id);
  if (c.publishing.empty() && driver_.get() == &c) let_go(c);
}

void Bridge::let_go(Client& c) {
  c.publishing.clear();
  c.driving = false;
  driver_.reset();
  if (hooks_.publish) (void)hooks_.publish(released_input());
  if (hooks_.notice) {
    hooks_.notice(msg::DiagnosticLevel::Info, "client.released",
                  "client " + c.peer + " stopped driving: deadman released on its behalf");
  }
}

void Bridge::on_binary(ws::ClientId id, const std::string& data) {
  auto cp = client(id);
  if (!cp) return;
  Client& c = *cp;
  try {
    const auto d = protocol::parse_client_binary(
        std::span(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
    const auto it = c.publishing.find(d.channel);
    if (it == c.publishing.end()) {
      error(c, s_.client_publish
                   ? "message on client channel " + std::to_string(d.channel) + ", which this bridge did not accept"
                   : "client publish is off on this bridge (its configuration's client_publish is false): message refused");
      return;
    }
    auto in = decode_operator_input(it->second.encoding, d.payload);
    if (!c.limit.allow(clock::monotonic_ns())) {
      error(c, "OperatorInput faster than " + std::to_string(static_cast<int>(s_.publish_rate_hz)) + " Hz: message dropped");
      return;
    }
    // The door rule every reader of OperatorInput applies (the planner's
    // own): a refused input is answered, counted and not published; an
    // e-stop press in it still goes on, alone (service::at_the_door).
    in.header.source = c.peer;  // for the refusal's message; the writer stamps the bridge's name
    const auto door = service::at_the_door(in, s_.input_limits);
    if (door.refusal) {
      error(c, "OperatorInput refused, not published: " + door.refusal->message);
      if (hooks_.notice) {
        hooks_.notice(msg::DiagnosticLevel::Error, door.refusal->key,
                      "client " + c.peer + ": OperatorInput refused: " + door.refusal->message);
      }
    }
    if (door.pass && hooks_.publish) {
      if (auto why = hooks_.publish(*door.pass)) {
        error(c, *why);
        return;
      }
    }
    if (!door.refusal) ++published_;
  } catch (const protocol::Error& e) {
    error(c, e.what());
  }
}

// ---- status -----------------------------------------------------------------

Report Bridge::report() const {
  Report r;
  std::map<std::uint32_t, std::pair<std::uint64_t, std::uint64_t>> live;  // channel -> sent, dropped of live subscriptions
  {
    std::lock_guard lock(clients_m_);
    for (const auto& [id, c] : clients_) {
      ClientReport cr;
      cr.peer = c->peer;
      cr.agent = c->agent;
      cr.publishing = c->driving.load();
      std::lock_guard l(c->m);
      cr.sent = c->queues.sent();
      cr.dropped = c->queues.dropped();
      cr.queued_bytes = c->queues.bytes();
      for (const auto& e : c->queues.entries()) {
        ++cr.subscriptions;
        live[e.channel].first += e.counts.sent;
        live[e.channel].second += e.counts.dropped;
      }
      r.sent += cr.sent;
      r.dropped += cr.dropped;
      r.clients.push_back(std::move(cr));
    }
  }
  r.sent += ended_sent_.load();
  r.dropped += ended_dropped_.load();
  std::lock_guard lock(channels_m_);
  for (const auto& [id, h] : channels_) {
    ChannelReport cr;
    cr.id = id;
    cr.topic = h->info().topic;
    cr.priority = h->info().policy.priority;
    cr.received = h->received_.load();
    std::lock_guard l(h->m_);
    cr.subscribers = static_cast<std::uint32_t>(h->subscribers_.size());
    cr.sent = h->ended_sent_ + live[id].first;
    cr.dropped = h->ended_dropped_ + live[id].second;
    r.channels.push_back(std::move(cr));
  }
  r.published = published_.load();
  r.refused = refused_.load();
  return r;
}

}  // namespace chassis::bridge
