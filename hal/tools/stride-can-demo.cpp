// stride-can-demo: talks MIT to drives on a SocketCAN interface and prints what they answer.
// Until the firmware exists this is the main job on vcan (toolchain/demo): it exercises
// SocketCanBus and the MIT codec end to end.
//
// By default it also plays the drives itself (a second socket on the same bus), so it runs on a
// bare vcan and never moves real hardware by accident:
//
//   toolchain/vcan-run -- build/release/bin/stride-can-demo vcan0
//
// --real-drives leaves the answering to whatever drives are on the bus (it then sends enter-motor-
// mode and a gentle sine of at most ±0.32 rad at 0.5 Hz with kp 30, and exit-motor-mode at the
// end).
//
// Exit status: 0 when every command was answered, 1 when replies were missing, 2 on bad usage or
// when the interface cannot be opened.
#include <time.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>

#include "stride/hal/mit_protocol.hpp"
#include "stride/hal/socketcan_bus.hpp"

namespace {

using stride::hal::CanFrame;
using stride::hal::MitCommand;
using stride::hal::MitRanges;
using stride::hal::MitReply;
using stride::hal::MitSpecial;
using stride::hal::SocketCanBus;
using stride::hal::SocketCanOptions;

constexpr std::size_t kMaxDrives = 32;

struct Args {
  std::string iface = "vcan0";
  std::size_t drives = 12;
  int cycles = 50;
  int period_ms = 2;
  std::uint32_t host_id = 0x000;
  bool simulate = true;
  int print_cycles = 3;
};

void usage() {
  std::fprintf(stderr,
               "usage: stride-can-demo [INTERFACE | --iface NAME] [--drives 1..%zu] "
               "[--cycles N] [--period-ms MS] [--host-id ID] [--print-cycles N] "
               "[--real-drives]\n",
               kMaxDrives);
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (k == "--simulate") {
      a.simulate = true;
    } else if (k == "--real-drives") {
      a.simulate = false;
    } else if (!k.empty() && k[0] != '-') {
      a.iface = k;
    } else if (k == "--iface" && (v = value())) {
      a.iface = v;
    } else if (k == "--drives" && (v = value())) {
      a.drives = std::strtoul(v, nullptr, 0);
    } else if (k == "--cycles" && (v = value())) {
      a.cycles = std::atoi(v);
    } else if (k == "--period-ms" && (v = value())) {
      a.period_ms = std::atoi(v);
    } else if (k == "--host-id" && (v = value())) {
      a.host_id = static_cast<std::uint32_t>(std::strtoul(v, nullptr, 0));
    } else if (k == "--print-cycles" && (v = value())) {
      a.print_cycles = std::atoi(v);
    } else {
      return false;
    }
  }
  return a.drives >= 1 && a.drives <= kMaxDrives && a.cycles >= 1 && a.period_ms >= 1 &&
         a.host_id <= 0x7FF;
}

// The drives' side for --simulate: position follows the command with a first-order lag, torque is
// the impedance law, temperature a constant 30 °C.
struct SimulatedDrives {
  std::unique_ptr<SocketCanBus> bus;
  std::array<double, kMaxDrives + 1> q{};
  std::uint32_t host_id = 0;

  void serve(const MitRanges& ranges, double period_s) {
    std::array<CanFrame, 64> in;
    std::array<CanFrame, 64> out;
    const std::size_t n = bus->receive(in);
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const CanFrame& f = in[i];
      if (f.id == 0 || f.id > kMaxDrives) continue;
      MitReply r{.drive_id = static_cast<std::uint8_t>(f.id),
                 .has_temperature = true,
                 .temperature_raw = stride::hal::mit_temperature_raw(30.0),
                 .has_error = true};
      if (const auto c = stride::hal::mit_decode_command(f, ranges)) {
        const double dq = 0.2 * (c->p_rad - q[f.id]);
        q[f.id] += dq;
        r.p_rad = q[f.id];
        r.v_radps = dq / period_s;
        r.tau_Nm = c->kp * (c->p_rad - q[f.id]) + c->tau_ff_Nm;
      } else if (stride::hal::mit_classify_special(f) == MitSpecial::kNone) {
        continue;
      } else {
        r.p_rad = q[f.id];
      }
      out[m++] = stride::hal::mit_encode_reply(host_id, r, ranges);
    }
    bus->send(std::span<const CanFrame>(out.data(), m));
  }
};

void sleep_until(timespec& next, int period_ms) {
  next.tv_nsec += static_cast<long>(period_ms) * 1'000'000;
  while (next.tv_nsec >= 1'000'000'000) {
    next.tv_nsec -= 1'000'000'000;
    ++next.tv_sec;
  }
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) {
    usage();
    return 2;
  }
  const MitRanges ranges;
  SocketCanOptions host_opts;
  host_opts.interface = a.iface;
  host_opts.filters = {{.id = a.host_id, .mask = 0x7FF}};
  std::string error;
  auto host = SocketCanBus::try_open(host_opts, &error);
  if (!host) {
    std::fprintf(stderr, "stride-can-demo: %s\n", error.c_str());
    return 2;
  }
  SimulatedDrives sim;
  sim.host_id = a.host_id;
  if (a.simulate) {
    SocketCanOptions o;
    o.interface = a.iface;
    for (std::uint32_t id = 1; id <= a.drives; ++id) o.filters.push_back({.id = id, .mask = 0x7FF});
    sim.bus = SocketCanBus::try_open(o, &error);
    if (!sim.bus) {
      std::fprintf(stderr, "stride-can-demo: %s\n", error.c_str());
      return 2;
    }
  }
  std::printf("stride-can-demo: %s, %zu drives, %d cycles every %d ms, replies on 0x%03X%s\n",
              a.iface.c_str(), a.drives, a.cycles, a.period_ms, a.host_id,
              a.simulate ? ", simulating the drives" : "");

  std::array<CanFrame, kMaxDrives> frames;
  std::array<CanFrame, 128> in;
  std::size_t expected = 0, answered = 0, rejected = 0, unknown = 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  // Cycle -1 enters motor mode, the last cycle exits it; the ones between send a slow sine.
  for (int c = -1; c <= a.cycles + 1; ++c) {
    sleep_until(next, a.period_ms);
    const std::size_t n = host->receive(in);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = stride::hal::mit_decode_reply(in[i], ranges);
      if (!r) {
        ++rejected;
      } else if (r->drive_id == 0 || r->drive_id > a.drives) {
        ++unknown;
      } else {
        ++answered;
        if (c <= a.print_cycles) {
          std::printf(
              "  cycle %3d drive %2u: p %+8.4f rad  v %+8.3f rad/s  tau %+8.3f N.m  %.0f C"
              "  err %u\n",
              c - 1, r->drive_id, r->p_rad, r->v_radps, r->tau_Nm,
              stride::hal::mit_temperature_C(r->temperature_raw), r->error_code);
        }
      }
    }
    if (c == a.cycles + 1) break;  // the last wake only collects
    for (std::size_t j = 0; j < a.drives; ++j) {
      const auto id = static_cast<std::uint32_t>(j + 1);
      if (c == -1) {
        frames[j] = stride::hal::mit_special_frame(id, MitSpecial::kEnterMotorMode);
      } else if (c == a.cycles) {
        frames[j] = stride::hal::mit_special_frame(id, MitSpecial::kExitMotorMode);
      } else {
        const double t = c * a.period_ms * 1e-3;
        const MitCommand cmd{
            .p_rad = (0.1 + 0.02 * static_cast<double>(j)) * std::sin(std::numbers::pi * t),
            .v_radps = 0.0,
            .kp = 30.0,
            .kd = 1.0,
            .tau_ff_Nm = 0.0};
        stride::hal::mit_encode_command(id, cmd, ranges, frames[j]);
      }
    }
    expected += host->send(std::span<const CanFrame>(frames.data(), a.drives));
    if (sim.bus) sim.serve(ranges, a.period_ms * 1e-3);
  }

  const auto& k = host->counters();
  std::printf(
      "sent %llu (dropped %llu), answered %zu of %zu, rejected %zu, unknown drive %zu, "
      "error frames %llu, rx overflow %llu, bus %s\n",
      static_cast<unsigned long long>(k.tx_frames), static_cast<unsigned long long>(k.tx_dropped),
      answered, expected, rejected, unknown, static_cast<unsigned long long>(k.rx_error_frames),
      static_cast<unsigned long long>(k.rx_dropped_overflow),
      stride::hal::to_string(host->state()));
  return answered == expected && expected > 0 ? 0 : 1;
}
