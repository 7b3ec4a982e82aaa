#include "stride/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace stride::hal {

static_assert(SocketCanOptions::kDefaultErrorMask ==
                  (CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_BUSOFF |
                   CAN_ERR_RESTARTED),
              "kDefaultErrorMask must spell the CAN_ERR_* classes it documents");

namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// Room for the two control messages we ask for (SCM_TIMESTAMPNS, SO_RXQ_OVFL) plus slack, so an
// unexpected extra one is truncated (MSG_CTRUNC) rather than overwriting anything.
constexpr std::size_t kControlBytes =
    CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64;

struct alignas(cmsghdr) ControlBuffer {
  unsigned char bytes[kControlBytes];
};

struct OpenResult {
  int fd = -1;
  int ifindex = 0;
  int err = 0;
  const char* step = "";
};

bool set_int_option(int fd, int level, int name, int value) {
  return setsockopt(fd, level, name, &value, sizeof(value)) == 0;
}

bool fill_ifreq(const std::string& interface, ifreq& ifr) {
  std::memset(&ifr, 0, sizeof(ifr));
  if (interface.empty() || interface.size() >= IFNAMSIZ) return false;
  std::memcpy(ifr.ifr_name, interface.data(), interface.size());
  return true;
}

// Opens and configures one raw socket. Uses only the preformatted kernel filter list, so it can run
// on the real-time path when a vanished interface comes back (no allocation here).
OpenResult open_socket(const SocketCanOptions& o, const std::vector<can_filter>& filters) {
  OpenResult r;
  auto fail = [&r](const char* step) {
    r.err = errno;
    r.step = step;
    if (r.fd >= 0) close(r.fd);
    r.fd = -1;
    return r;
  };
  ifreq ifr{};
  if (!fill_ifreq(o.interface, ifr)) {
    errno = o.interface.empty() ? EINVAL : ENAMETOOLONG;
    return fail("interface name");
  }
  r.fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (r.fd < 0) return fail("socket(PF_CAN)");
  if (ioctl(r.fd, SIOCGIFINDEX, &ifr) != 0) return fail("SIOCGIFINDEX (interface lookup)");
  r.ifindex = ifr.ifr_ifindex;
  if (o.fd) {
    if (!fill_ifreq(o.interface, ifr) || ioctl(r.fd, SIOCGIFMTU, &ifr) != 0)
      return fail("SIOCGIFMTU");
    if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
      errno = EPROTONOSUPPORT;
      return fail("CAN FD requested but the interface MTU is not CANFD_MTU");
    }
  }
  // An empty filter list keeps the kernel default (everything); set it explicitly only when given.
  if (!filters.empty() &&
      setsockopt(r.fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                 static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
    return fail("CAN_RAW_FILTER");
  }
  const can_err_mask_t err_mask = o.error_frames ? (o.error_mask & CAN_ERR_MASK) : 0;
  if (setsockopt(r.fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0) {
    return fail("CAN_RAW_ERR_FILTER");
  }
  if (!set_int_option(r.fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, o.loopback ? 1 : 0)) {
    return fail("CAN_RAW_LOOPBACK");
  }
  if (o.fd && !set_int_option(r.fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1)) {
    return fail("CAN_RAW_FD_FRAMES");
  }
  if (!set_int_option(r.fd, SOL_SOCKET, SO_RXQ_OVFL, 1)) return fail("SO_RXQ_OVFL");
  if (!set_int_option(r.fd, SOL_SOCKET, SO_TIMESTAMPNS, 1)) return fail("SO_TIMESTAMPNS");
  if (o.sndbuf_bytes > 0 && !set_int_option(r.fd, SOL_SOCKET, SO_SNDBUF, o.sndbuf_bytes)) {
    return fail("SO_SNDBUF");
  }
  if (o.rcvbuf_bytes > 0 && !set_int_option(r.fd, SOL_SOCKET, SO_RCVBUF, o.rcvbuf_bytes)) {
    return fail("SO_RCVBUF");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = r.ifindex;
  if (bind(r.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) return fail("bind");
  return r;
}

std::string error_message(const std::string& interface, const std::string& step) {
  return "SocketCanBus: " + interface + ": " + step;
}

}  // namespace

SocketCanError::SocketCanError(int err, const std::string& interface, const std::string& step)
    : std::system_error(err, std::generic_category(), error_message(interface, step)),
      interface_(interface) {}

// Everything send()/receive() touch, sized once in the constructor. canfd_frame is used for both
// directions: a classic can_frame is its 16-byte prefix, so one buffer serves both frame kinds.
struct SocketCanBus::Buffers {
  std::vector<can_filter> filters;
  std::vector<canfd_frame> tx_frames;
  std::vector<iovec> tx_iov;
  std::vector<mmsghdr> tx_msgs;
  std::vector<canfd_frame> rx_frames;
  std::vector<iovec> rx_iov;
  std::vector<mmsghdr> rx_msgs;
  std::vector<ControlBuffer> rx_control;

  explicit Buffers(std::size_t n)
      : tx_frames(n), tx_iov(n), tx_msgs(n), rx_frames(n), rx_iov(n), rx_msgs(n), rx_control(n) {
    for (std::size_t i = 0; i < n; ++i) {
      tx_iov[i] = {&tx_frames[i], CAN_MTU};
      tx_msgs[i] = {};
      tx_msgs[i].msg_hdr.msg_iov = &tx_iov[i];
      tx_msgs[i].msg_hdr.msg_iovlen = 1;
      rx_iov[i] = {&rx_frames[i], sizeof(canfd_frame)};
      rx_msgs[i] = {};
      rx_msgs[i].msg_hdr.msg_iov = &rx_iov[i];
      rx_msgs[i].msg_hdr.msg_iovlen = 1;
      rx_msgs[i].msg_hdr.msg_control = rx_control[i].bytes;
    }
  }
};

SocketCanBus::SocketCanBus(SocketCanOptions options) : options_(std::move(options)) {
  options_.batch_frames = std::max<std::size_t>(options_.batch_frames, 1);
  buf_ = std::make_unique<Buffers>(options_.batch_frames);
  if (options_.filters.size() > CAN_RAW_FILTER_MAX) {
    throw SocketCanError(EINVAL, options_.interface, "CAN_RAW_FILTER (too many filters)");
  }
  for (const SocketCanFilter& f : options_.filters) {
    // EFF and RTR are always in the mask so that a standard filter never passes an extended frame
    // with the same low bits, and no filter passes remote frames.
    can_filter k{};
    if (f.extended) {
      k.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
      k.can_mask = (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    } else {
      k.can_id = f.id & CAN_SFF_MASK;
      k.can_mask = (f.mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (f.invert) k.can_id |= CAN_INV_FILTER;
    buf_->filters.push_back(k);
  }
  const OpenResult r = open_socket(options_, buf_->filters);
  if (r.fd < 0) throw SocketCanError(r.err, options_.interface, r.step);
  fd_ = r.fd;
  ifindex_ = r.ifindex;
  ifreq ifr{};
  if (fill_ifreq(options_.interface, ifr) && ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 &&
      (ifr.ifr_flags & IFF_UP) == 0) {
    state_ = CanBusState::kDown;
  }
}

std::unique_ptr<SocketCanBus> SocketCanBus::try_open(SocketCanOptions options, std::string* error) {
  try {
    return std::make_unique<SocketCanBus>(std::move(options));
  } catch (const std::exception& e) {
    if (error != nullptr) *error = e.what();
    return nullptr;
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) close(fd_);
}

std::size_t SocketCanBus::send(std::span<const CanFrame> frames) {
  if (need_reopen_) maybe_recover(false);
  Buffers& b = *buf_;
  std::size_t accepted = 0;
  std::size_t next = 0;
  while (next < frames.size()) {
    // Pack the next batch of valid frames; invalid ones are counted and skipped, the rest still go.
    std::size_t n = 0;
    while (next < frames.size() && n < options_.batch_frames) {
      const CanFrame& f = frames[next++];
      if (!can_frame_valid(f) || (f.fd && !options_.fd)) {
        ++counters_.tx_dropped_invalid;
        ++counters_.tx_dropped;
        continue;
      }
      canfd_frame& k = b.tx_frames[n];
      k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
      k.len = f.len;
      k.flags = f.fd ? static_cast<std::uint8_t>(f.fd_flags & (CANFD_BRS | CANFD_ESI)) : 0;
      k.__res0 = 0;
      k.__res1 = 0;
      // Bytes past len go to local receivers too (vcan copies the whole struct): zero them.
      // A remote frame's len is the requested length; it carries no data.
      const std::size_t room = f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
      const std::size_t used = f.remote ? 0 : f.len;
      std::memcpy(k.data, f.data.data(), used);
      std::memset(k.data + used, 0, room - used);
      b.tx_iov[n].iov_len = f.fd ? CANFD_MTU : CAN_MTU;
      ++n;
    }
    if (n == 0) continue;

    // sendmmsg reports an error only when the first message fails; a short count means a later
    // one failed and its errno was lost. The next call starts at that message and, if the queue
    // is still full, fails at once with the errno we need. Each call either fails or makes
    // progress, and none can wait (non-blocking socket + MSG_DONTWAIT).
    std::size_t sent = 0;
    int err = 0;
    while (sent < n) {
      const int r = sendmmsg(fd_, &b.tx_msgs[sent], static_cast<unsigned>(n - sent), MSG_DONTWAIT);
      if (r <= 0) {
        err = r < 0 ? errno : EAGAIN;
        break;
      }
      sent += static_cast<std::size_t>(r);
    }
    accepted += sent;
    counters_.tx_frames += sent;
    if (sent > 0 && state_ == CanBusState::kDown) state_ = CanBusState::kActive;
    if (err != 0) {
      // Drop the rest of this batch and of the call: the condition (full queue, link down) will
      // not clear within this cycle, and the next cycle brings fresh commands anyway.
      std::size_t rest = n - sent;
      for (; next < frames.size(); ++next) {
        const CanFrame& f = frames[next];
        if (!can_frame_valid(f) || (f.fd && !options_.fd)) {
          ++counters_.tx_dropped_invalid;
          ++counters_.tx_dropped;
        } else {
          ++rest;
        }
      }
      count_send_failure(err, rest);
      break;
    }
  }
  return accepted;
}

void SocketCanBus::count_send_failure(int err, std::size_t frames) {
  counters_.tx_dropped += frames;
  switch (err) {
    case ENOBUFS:
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
      counters_.tx_dropped_nobufs += frames;
      break;
    case ENXIO:
    case ENODEV:
      // The socket lost its interface (unregistered): only a new socket can bind to it again.
      need_reopen_ = true;
      [[fallthrough]];
    case ENETDOWN:
      counters_.tx_dropped_netdown += frames;
      state_ = CanBusState::kDown;
      break;
    default:
      counters_.tx_errors_other += frames;
      break;
  }
}

std::size_t SocketCanBus::receive(std::span<CanFrame> out) {
  if (need_reopen_ || state_ == CanBusState::kDown) maybe_recover(false);
  Buffers& b = *buf_;
  std::size_t delivered = 0;
  // Error frames take buffer slots without filling `out`, so a flood of them could keep us here;
  // the call count is bounded by what `out` could hold plus one.
  std::size_t calls_left = out.size() / options_.batch_frames + 2;
  while (delivered < out.size() && calls_left-- > 0) {
    const std::size_t n = std::min(options_.batch_frames, out.size() - delivered);
    for (std::size_t i = 0; i < n; ++i) {
      b.rx_msgs[i].msg_hdr.msg_controllen = kControlBytes;
      b.rx_msgs[i].msg_hdr.msg_flags = 0;
      b.rx_msgs[i].msg_len = 0;
    }
    const int r = recvmmsg(fd_, b.rx_msgs.data(), static_cast<unsigned>(n), MSG_DONTWAIT, nullptr);
    if (r < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK) break;
      ++counters_.rx_errors_other;
      if (err == ENETDOWN) {
        // Reported once per down event (sk_err); frames already queued are read on later calls.
        state_ = CanBusState::kDown;
      } else if (err == ENODEV) {
        state_ = CanBusState::kDown;
        need_reopen_ = true;
      }
      break;
    }
    for (int i = 0; i < r; ++i) {
      mmsghdr& m = b.rx_msgs[static_cast<std::size_t>(i)];
      std::int64_t stamp_real_ns = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&m.msg_hdr); c != nullptr; c = CMSG_NXTHDR(&m.msg_hdr, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
          timespec ts;
          std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
          stamp_real_ns = std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
          // The socket's cumulative drop count when this frame was queued.
          std::uint32_t drops;
          std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
          overflow_socket_ = std::max(overflow_socket_, drops);
          counters_.rx_dropped_overflow = overflow_base_ + overflow_socket_;
        }
      }
      const canfd_frame& k = b.rx_frames[static_cast<std::size_t>(i)];
      const bool is_fd = m.msg_len == CANFD_MTU;
      if ((m.msg_len != CAN_MTU && !is_fd) || (m.msg_hdr.msg_flags & MSG_TRUNC) != 0) {
        ++counters_.rx_errors_other;
        continue;
      }
      if ((k.can_id & CAN_ERR_FLAG) != 0) {
        handle_error_frame(k.can_id, k.data);
        continue;
      }
      if (stamp_real_ns != 0 && clock_offset_age_ >= kClockOffsetRefreshCalls) {
        // Kernel stamps are CLOCK_REALTIME. The offset to CLOCK_MONOTONIC changes only when the
        // wall clock is stepped (NTP slews both clocks alike), so it is read once every
        // kClockOffsetRefreshCalls receive() calls rather than every call: inside user-mode Linux
        // each clock_gettime is a system call of ~60 µs.
        // Bracketing the monotonic reading by two wall-clock readings cancels the time the
        // calls themselves take.
        const std::int64_t real_before = realtime_ns();
        const std::int64_t mono = monotonic_ns();
        const std::int64_t real_after = realtime_ns();
        real_to_mono_ns_ = mono - (real_before + (real_after - real_before) / 2);
        clock_offset_age_ = 0;
      }
      CanFrame& f = out[delivered++];
      f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
      f.id = k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      f.remote = (k.can_id & CAN_RTR_FLAG) != 0;
      f.fd = is_fd;
      f.fd_flags = is_fd ? static_cast<std::uint8_t>(k.flags & 0x0F) : 0;
      f.len = std::min<std::uint8_t>(k.len, is_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
      const std::size_t used = f.remote ? 0 : f.len;
      std::memcpy(f.data.data(), k.data, used);
      std::memset(f.data.data() + used, 0, CanFrame::kMaxFdLen - used);
      f.stamp_ns = stamp_real_ns != 0 ? stamp_real_ns + real_to_mono_ns_ : 0;
      ++counters_.rx_frames;
    }
    if (r > 0) ++clock_offset_age_;
    if (r > 0 && state_ == CanBusState::kDown) state_ = CanBusState::kActive;
    if (static_cast<std::size_t>(r) < n) break;  // queue drained
  }
  return delivered;
}

void SocketCanBus::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++counters_.rx_error_frames;
  const std::uint32_t cls = can_id & CAN_ERR_MASK;
  if ((cls & CAN_ERR_TX_TIMEOUT) != 0) ++counters_.tx_timeouts;
  if ((cls & CAN_ERR_PROT) != 0) ++counters_.protocol_errors;
  if ((cls & CAN_ERR_ACK) != 0) ++counters_.ack_errors;
  if ((cls & CAN_ERR_CRTL) != 0) {
    ++counters_.controller_errors;
    const std::uint8_t d1 = data[1];
    // Drivers report each state change once; data[1] says which way it went.
    if ((d1 & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      ++counters_.error_passive;
      if (state_ != CanBusState::kBusOff) state_ = CanBusState::kErrorPassive;
    } else if ((d1 & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      if (state_ != CanBusState::kBusOff) state_ = CanBusState::kErrorWarning;
    }
    if ((d1 & CAN_ERR_CRTL_ACTIVE) != 0) state_ = CanBusState::kActive;
  }
  if ((cls & CAN_ERR_BUSOFF) != 0) {
    ++counters_.bus_off;
    state_ = CanBusState::kBusOff;
  }
  if ((cls & CAN_ERR_RESTARTED) != 0) {
    ++counters_.restarts;
    state_ = CanBusState::kActive;
  }
}

void SocketCanBus::maybe_recover(bool force) {
  const std::int64_t now = monotonic_ns();
  if (!force && last_recovery_attempt_ns_ != 0 &&
      now - last_recovery_attempt_ns_ < options_.reopen_interval_ns) {
    return;
  }
  last_recovery_attempt_ns_ = now;
  ifreq ifr{};
  if (!fill_ifreq(options_.interface, ifr)) return;
  if (!need_reopen_) {
    // A re-created interface has a new ifindex, and our socket is no longer bound to anything.
    if (ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) return;  // still gone
    if (ifr.ifr_ifindex != ifindex_) need_reopen_ = true;
  }
  if (need_reopen_ && !reopen()) return;
  if (fill_ifreq(options_.interface, ifr) && ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0) {
    const bool up = (ifr.ifr_flags & IFF_UP) != 0;
    if (up && state_ == CanBusState::kDown) state_ = CanBusState::kActive;
    if (!up) state_ = CanBusState::kDown;
  }
}

bool SocketCanBus::reopen() {
  const OpenResult r = open_socket(options_, buf_->filters);
  if (r.fd < 0) return false;
  close(fd_);
  fd_ = r.fd;
  ifindex_ = r.ifindex;
  overflow_base_ += overflow_socket_;
  overflow_socket_ = 0;
  need_reopen_ = false;
  ++counters_.reopens;
  return true;
}

bool SocketCanBus::poll_link() {
  maybe_recover(true);
  return state_ != CanBusState::kDown;
}

}  // namespace stride::hal
