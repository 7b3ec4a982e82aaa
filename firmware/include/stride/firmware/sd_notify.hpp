// systemd's service notification protocol (sd_notify(3)), spoken directly: one datagram of
// "KEY=VALUE" lines to the AF_UNIX socket named by $NOTIFY_SOCKET. A few lines of socket code
// instead of a libsystemd dependency, and it works the same on every architecture the package is
// built for. Without $NOTIFY_SOCKET (not started by systemd, or not Type=notify) every call is a
// no-op, so the executable runs the same from a shell.
//
//   SystemdNotifier n;            reads the environment, opens the socket once
//   n.notify("READY=1");          start-up finished
//   n.watchdog_interval_ns()      half of WatchdogSec= (0: no watchdog asked for)
//   n.notify("WATCHDOG=1");       still alive
//
// Not for the real-time thread: sendto() may block on a full socket buffer.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace stride::firmware {

class SystemdNotifier {
 public:
  SystemdNotifier();
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  // True when $NOTIFY_SOCKET named a usable socket.
  bool enabled() const { return fd_ >= 0; }
  // Sends the state lines; false when disabled or the send failed (systemd gone: nothing to do).
  bool notify(std::string_view state) const;
  // How often to send WATCHDOG=1: half of $WATCHDOG_USEC, as sd_watchdog_enabled(3) advises, so
  // that one late wake-up does not cost the process its life. 0 when $WATCHDOG_USEC is unset,
  // malformed, or $WATCHDOG_PID names another process (the variable was inherited).
  std::int64_t watchdog_interval_ns() const { return watchdog_interval_ns_; }

 private:
  int fd_ = -1;
  std::string address_;  // sockaddr_un bytes: abstract names start with '\0'
  std::int64_t watchdog_interval_ns_ = 0;
};

}  // namespace stride::firmware
