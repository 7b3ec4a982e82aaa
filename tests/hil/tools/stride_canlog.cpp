// stride-canlog: records every frame on CAN interfaces in candump's log format (`candump -L`), at a
// fraction of candump's cost. candump reads one frame per system call (plus a select()); inside
// user-mode Linux, where a system call costs 35-75 us and the HIL rig puts ~8000 frames/s on two
// buses, that alone would take most of the one CPU the firmware and the simulator share, and
// candump falls behind and drops frames. This reads each bus in batches (recvmmsg through the HAL's
// SocketCanBus) every 10 ms and writes big buffered chunks.
//
//   stride-canlog [--poll-ms N] IFACE... > capture.log       (SIGINT/SIGTERM end it)
//
// Lines as candump -L writes them: "(seconds.micros) iface ID#DATA" (FD: "ID##FLAGSDATA"), kernel
// receive time on CLOCK_REALTIME; the files work with can-utils (canplayer, log2asc). Frames are
// in time order per interface, batch by batch across interfaces. Drops (receive-queue overflow) are
// reported at exit.
#include <signal.h>
#include <time.h>

#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "stride/hal/socketcan_bus.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_ms(int ms) {
  timespec ts{0, ms * 1'000'000L};
  nanosleep(&ts, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  int poll_ms = 10;  // the 8 MB receive buffers hold seconds; fewer wake-ups cost less
  std::vector<std::string> ifaces;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--poll-ms" && i + 1 < argc) {
      poll_ms = std::atoi(argv[++i]);
    } else if (!a.empty() && a[0] != '-') {
      ifaces.push_back(a);
    } else {
      std::fprintf(stderr, "usage: stride-canlog [--poll-ms N] IFACE... > capture.log\n");
      return 2;
    }
  }
  if (ifaces.empty() || poll_ms < 1) {
    std::fprintf(stderr, "usage: stride-canlog [--poll-ms N] IFACE... > capture.log\n");
    return 2;
  }
  std::vector<std::unique_ptr<stride::hal::SocketCanBus>> buses;
  for (const std::string& name : ifaces) {
    stride::hal::SocketCanOptions o;
    o.interface = name;
    o.error_frames = false;
    o.rcvbuf_bytes = 8 << 20;  // seconds of traffic, should the CPU be away for a while
    o.batch_frames = 256;
    // FD frames too, where the interface carries them (vcan does by default): a recorder that
    // left them out would lose them without a word.
    o.fd = true;
    std::string error;
    auto bus = stride::hal::SocketCanBus::try_open(o, &error);
    if (!bus) {
      o.fd = false;
      bus = stride::hal::SocketCanBus::try_open(o, &error);
    }
    if (!bus) {
      std::fprintf(stderr, "stride-canlog: %s\n", error.c_str());
      return 1;
    }
    buses.push_back(std::move(bus));
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  static char out_buf[1 << 20];
  std::setvbuf(stdout, out_buf, _IOFBF, sizeof out_buf);
  // The HAL stamps frames on CLOCK_MONOTONIC; candump's format wants CLOCK_REALTIME back.
  const std::int64_t m0 = now_ns(CLOCK_MONOTONIC);
  const std::int64_t r0 = now_ns(CLOCK_REALTIME);
  const std::int64_t m1 = now_ns(CLOCK_MONOTONIC);
  const std::int64_t mono_to_real = r0 - (m0 + (m1 - m0) / 2);

  std::vector<stride::hal::CanFrame> frames(256);
  std::uint64_t total = 0;
  for (bool last = false;;) {
    last = g_stop.load();
    for (std::size_t b = 0; b < buses.size(); ++b) {
      for (;;) {
        const std::size_t n = buses[b]->receive(frames);
        for (std::size_t k = 0; k < n; ++k) {
          const stride::hal::CanFrame& f = frames[k];
          const std::int64_t t = (f.stamp_ns ? f.stamp_ns : now_ns(CLOCK_MONOTONIC)) + mono_to_real;
          char line[64 + 2 * stride::hal::CanFrame::kMaxFdLen];
          int len = std::snprintf(line, sizeof line, "(%" PRId64 ".%06" PRId64 ") %s ",
                                  t / 1'000'000'000, (t % 1'000'000'000) / 1000, ifaces[b].c_str());
          len += f.extended ? std::snprintf(line + len, sizeof line - len, "%08X#", f.id)
                            : std::snprintf(line + len, sizeof line - len, "%03X#", f.id);
          if (f.fd) {
            len += std::snprintf(line + len, sizeof line - len, "#%X", f.fd_flags & 0x0F);
          }
          if (f.remote) {
            // candump writes a remote frame's requested length after the R, when there is one.
            len += f.len ? std::snprintf(line + len, sizeof line - len, "R%u", unsigned{f.len})
                         : std::snprintf(line + len, sizeof line - len, "R");
          } else {
            for (std::uint8_t i = 0; i < f.len; ++i) {
              len += std::snprintf(line + len, sizeof line - len, "%02X", f.data[i]);
            }
          }
          line[len++] = '\n';
          std::fwrite(line, 1, static_cast<std::size_t>(len), stdout);
        }
        total += n;
        if (n < frames.size()) break;
      }
    }
    if (last) break;
    sleep_ms(poll_ms);
  }
  std::fflush(stdout);
  for (std::size_t b = 0; b < buses.size(); ++b) {
    std::fprintf(stderr, "stride-canlog: %s: %" PRIu64 " frames, %" PRIu64 " dropped (overflow)\n",
                 ifaces[b].c_str(), buses[b]->counters().rx_frames,
                 buses[b]->counters().rx_dropped_overflow);
  }
  std::fprintf(stderr, "stride-canlog: %" PRIu64 " frames logged\n", total);
  return 0;
}
