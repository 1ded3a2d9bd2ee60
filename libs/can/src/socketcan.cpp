#include "chassis/can/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <vector>

#include "chassis/can/backlog.hpp"
#include "chassis/core/clock.hpp"

namespace chassis::can {
namespace {

std::string errno_text(const char* what, int err) { return std::string(what) + ": " + std::strerror(err); }

constexpr std::size_t kBatch = 32;
// While frames are held back by ENOBUFS (the queueing discipline is full;
// the socket itself would take more, so epoll cannot tell us when), retry
// at this interval.
constexpr std::int64_t kBacklogRetryNs = 500'000;

class SocketCanBus final : public Bus {
 public:
  explicit SocketCanBus(const SocketCanOptions& o) : interface_(o.interface) {
    if (o.interface.empty()) throw BusError("SocketCAN: no interface name given");
    if (o.interface.size() >= IFNAMSIZ) throw BusError("SocketCAN: interface name too long: '" + o.interface + "'");
    fd_ = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      const int err = errno;
      throw BusError("SocketCAN: this kernel cannot open a CAN socket (" + errno_text("socket(AF_CAN)", err) +
                     "); load the modules (modprobe can-raw vcan) or, on a kernel built without CAN, run the "
                     "tests in a VM (tests/vm/can-tests.sh)");
    }
    try {
      ifreq ifr{};
      std::strncpy(ifr.ifr_name, o.interface.c_str(), IFNAMSIZ - 1);
      if (ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
        throw BusError("SocketCAN: no network interface '" + o.interface +
                       "' (for a virtual bus: ip link add dev " + o.interface + " type vcan && ip link set " +
                       o.interface + " up)");
      }
      const int ifindex = ifr.ifr_ifindex;
      if (ioctl(fd_, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
        throw BusError("SocketCAN: '" + o.interface + "' is not a CAN interface");
      }
      if (ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
        throw BusError("SocketCAN: interface '" + o.interface + "' is down (ip link set " + o.interface +
                       " up type can bitrate N, or for vcan: ip link set " + o.interface + " up)");
      }
      const int on = 1;
      const int own = o.receive_own ? 1 : 0;
      setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own);
      if (setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
        throw BusError("SocketCAN: " + errno_text("setsockopt(SO_TIMESTAMPNS)", errno));
      }
      setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);  // best effort: drop counts
      if (o.send_buffer_bytes > 0) {
        setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &o.send_buffer_bytes, sizeof o.send_buffer_bytes);
      }
      set_error_reporting(true);
      sockaddr_can addr{};
      addr.can_family = AF_CAN;
      addr.can_ifindex = ifindex;
      if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
        throw BusError("SocketCAN: " + errno_text(("bind to " + o.interface).c_str(), errno));
      }
      wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
      epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
      if (wake_fd_ < 0 || epoll_fd_ < 0) throw BusError("SocketCAN: " + errno_text("eventfd/epoll", errno));
      epoll_event ev{};
      ev.events = EPOLLIN;
      ev.data.fd = fd_;
      epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd_, &ev);
      ev.data.fd = wake_fd_;
      epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
    } catch (...) {
      close_all();
      throw;
    }
    for (std::size_t i = 0; i < kBatch; ++i) {
      iov_[i] = {&raw_[i], sizeof(can_frame)};
      msgs_[i].msg_hdr.msg_iov = &iov_[i];
      msgs_[i].msg_hdr.msg_iovlen = 1;
      msgs_[i].msg_hdr.msg_control = control_[i].data();
      msgs_[i].msg_hdr.msg_controllen = control_[i].size();
    }
  }

  ~SocketCanBus() override { close_all(); }

  SendResult send(const Frame& f) override {
    if (auto why = invalid_reason(f)) {
      last_error_ = "send " + to_string(f) + ": " + *why;
      ++stats_.tx_failed;
      return SendResult::Failed;
    }
    if (!backlog_.empty()) flush_backlog();
    if (backlog_.empty()) {
      switch (write_frame(f)) {
        case TxBacklog::Write::Ok: return SendResult::Sent;
        case TxBacklog::Write::Error: ++stats_.tx_failed; return SendResult::Failed;
        case TxBacklog::Write::Full: break;
      }
    }
    ++stats_.tx_deferred;
    if (backlog_.put(f)) ++stats_.tx_superseded;
    want_writable(true);
    return SendResult::Deferred;
  }

  std::size_t receive(std::span<Frame> out, std::int64_t timeout_ns) override {
    if (out.empty()) return 0;
    const std::int64_t deadline = timeout_ns < 0 ? -1 : clock::monotonic_ns() + timeout_ns;
    while (true) {
      if (!backlog_.empty()) flush_backlog();
      if (const std::size_t n = read_batch(out); n > 0) return n;
      const std::int64_t now = clock::monotonic_ns();
      if (deadline >= 0 && now >= deadline) return 0;
      std::int64_t left = deadline < 0 ? -1 : deadline - now;
      if (!backlog_.empty()) left = left < 0 ? kBacklogRetryNs : std::min(left, kBacklogRetryNs);
      std::array<epoll_event, 2> ev{};
      const int r = wait(ev, left);
      if (r < 0 && errno != EINTR) {
        last_error_ = errno_text("epoll_wait", errno);
        return 0;
      }
      for (int i = 0; i < r; ++i) {
        if (ev[static_cast<std::size_t>(i)].data.fd == wake_fd_) {
          std::uint64_t v = 0;
          [[maybe_unused]] auto rd = read(wake_fd_, &v, sizeof v);
          return read_batch(out);
        }
      }
    }
  }

  void wake() override {
    const std::uint64_t one = 1;
    [[maybe_unused]] auto w = write(wake_fd_, &one, sizeof one);
  }

  void set_filters(std::span<const Filter> filters) override {
    std::vector<can_filter> k;
    for (const auto& f : filters) {
      can_filter cf{};
      cf.can_id = (f.id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | (f.extended ? CAN_EFF_FLAG : 0);
      // CAN_EFF_FLAG in the mask: the identifier length must match too.
      cf.can_mask = (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG;
      k.push_back(cf);
    }
    if (k.empty()) k.push_back({0, 0});  // a zero-length list would receive nothing
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(), static_cast<socklen_t>(k.size() * sizeof(can_filter))) <
        0) {
      throw BusError("SocketCAN " + interface_ + ": " + errno_text("setsockopt(CAN_RAW_FILTER)", errno));
    }
  }

  void set_error_reporting(bool on) override {
    const can_err_mask_t mask = on ? CAN_ERR_MASK : 0;
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
      throw BusError("SocketCAN " + interface_ + ": " + errno_text("setsockopt(CAN_RAW_ERR_FILTER)", errno));
    }
  }

  [[nodiscard]] std::size_t backlog() const override { return backlog_.size(); }
  [[nodiscard]] BusStats stats() const override {
    BusStats s = stats_;
    s.tx_dropped = backlog_.dropped();
    s.tx_failed += backlog_.failed();
    return s;
  }
  [[nodiscard]] std::string name() const override { return "socketcan:" + interface_; }
  [[nodiscard]] std::string last_error() const override { return last_error_; }

 private:
  // Nanosecond timeouts (epoll_pwait2, Linux 5.11), so a 10 ms SYNC period
  // is kept to the microsecond rather than rounded to whole milliseconds.
  int wait(std::array<epoll_event, 2>& ev, std::int64_t timeout_ns) {
    if (have_pwait2_) {
      timespec ts = clock::to_timespec(timeout_ns);
      const int r = epoll_pwait2(epoll_fd_, ev.data(), static_cast<int>(ev.size()), timeout_ns < 0 ? nullptr : &ts,
                                 nullptr);
      if (r >= 0 || errno != ENOSYS) return r;
      have_pwait2_ = false;
    }
    const int ms = timeout_ns < 0 ? -1 : static_cast<int>((timeout_ns + 999'999) / 1'000'000);
    return epoll_wait(epoll_fd_, ev.data(), static_cast<int>(ev.size()), ms);
  }

  TxBacklog::Write write_frame(const Frame& f) {
    can_frame k{};
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0) | (f.remote ? CAN_RTR_FLAG : 0);
    k.len = f.dlc;
    std::memcpy(k.data, f.data.data(), sizeof k.data);
    const ssize_t w = write(fd_, &k, sizeof k);
    if (w == static_cast<ssize_t>(sizeof k)) {
      ++stats_.tx_frames;
      return TxBacklog::Write::Ok;
    }
    const int err = w < 0 ? errno : EIO;
    // EAGAIN: the socket's send buffer is full; ENOBUFS: the interface's
    // queue is. Both pass; the frame waits.
    if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) return TxBacklog::Write::Full;
    last_error_ = errno_text(("write " + to_string(f) + " to " + interface_).c_str(), err);
    return TxBacklog::Write::Error;
  }

  void flush_backlog() {
    backlog_.flush([this](const Frame& f) { return write_frame(f); });
    if (backlog_.empty()) want_writable(false);
  }

  void want_writable(bool on) {
    if (on == writable_armed_) return;
    epoll_event ev{};
    ev.events = EPOLLIN | (on ? EPOLLOUT : 0u);
    ev.data.fd = fd_;
    epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, fd_, &ev);
    writable_armed_ = on;
  }

  std::size_t read_batch(std::span<Frame> out) {
    const unsigned n = static_cast<unsigned>(std::min(out.size(), kBatch));
    for (unsigned i = 0; i < n; ++i) msgs_[i].msg_hdr.msg_controllen = control_[i].size();
    const int got = recvmmsg(fd_, msgs_.data(), n, MSG_DONTWAIT, nullptr);
    if (got <= 0) return 0;
    // The kernel stamps frames on CLOCK_REALTIME; move them onto the
    // monotonic clock every timeout in the stack uses.
    const std::int64_t realtime_minus_mono = clock::wall_ns() - clock::monotonic_ns();
    std::size_t kept = 0;
    for (int i = 0; i < got; ++i) {
      const auto& m = msgs_[static_cast<std::size_t>(i)];
      const can_frame& k = raw_[static_cast<std::size_t>(i)];
      if (m.msg_len < sizeof(can_frame)) continue;  // CAN FD is not enabled on the socket; nothing shorter is valid
      Frame f;
      f.error = (k.can_id & CAN_ERR_FLAG) != 0;
      f.extended = !f.error && (k.can_id & CAN_EFF_FLAG) != 0;
      f.remote = !f.error && (k.can_id & CAN_RTR_FLAG) != 0;
      f.id = f.error ? (k.can_id & CAN_ERR_MASK) : (k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
      f.dlc = k.len;
      std::memcpy(f.data.data(), k.data, sizeof k.data);
      f.stamp_ns = clock::monotonic_ns();
      for (cmsghdr* c = CMSG_FIRSTHDR(&m.msg_hdr); c != nullptr; c = CMSG_NXTHDR(const_cast<msghdr*>(&m.msg_hdr), c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          f.stamp_ns = clock::to_ns(ts) - realtime_minus_mono;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t dropped = 0;
          std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
          stats_.rx_dropped = dropped;  // cumulative count since the socket opened
        }
      }
      if (f.error) {
        ++stats_.rx_error_frames;
      } else {
        ++stats_.rx_frames;
      }
      out[kept++] = f;
    }
    return kept;
  }

  void close_all() {
    if (epoll_fd_ >= 0) ::close(epoll_fd_);
    if (wake_fd_ >= 0) ::close(wake_fd_);
    if (fd_ >= 0) ::close(fd_);
    epoll_fd_ = wake_fd_ = fd_ = -1;
  }

  std::string interface_;
  int fd_ = -1;
  int wake_fd_ = -1;
  int epoll_fd_ = -1;
  bool writable_armed_ = false;
  bool have_pwait2_ = true;
  TxBacklog backlog_;
  BusStats stats_;
  std::string last_error_;

  std::array<can_frame, kBatch> raw_{};
  std::array<iovec, kBatch> iov_{};
  std::array<mmsghdr, kBatch> msgs_{};
  std::array<std::array<char, CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))>, kBatch> control_{};
};

}  // namespace

std::unique_ptr<Bus> open_socketcan(const SocketCanOptions& options) {
  return std::make_unique<SocketCanBus>(options);
}

bool socketcan_available(std::string* why) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (why != nullptr) *why = "this kernel has no SocketCAN: " + errno_text("socket(AF_CAN, SOCK_RAW, CAN_RAW)", errno);
    return false;
  }
  ::close(fd);
  return true;
}

std::unique_ptr<Bus> open_bus(const std::string& spec) {
  std::string iface = spec;
  if (spec.rfind("socketcan:", 0) == 0) iface = spec.substr(10);
  if (iface.find(':') != std::string::npos) {
    throw BusError("unknown CAN bus '" + spec + "': expected 'socketcan:IFACE' or an interface name such as can0");
  }
  SocketCanOptions o;
  o.interface = iface;
  return open_socketcan(o);
}

}  // namespace chassis::can
