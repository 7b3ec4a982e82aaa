#include "stride/hal/bus_load.hpp"

#include <array>
#include <cstdio>

#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/gantry_protocol.hpp"
#include "stride/hal/sensor_protocol.hpp"

namespace stride::hal {
namespace {

// "%g" keeps round numbers round (500, 1e+06 is avoided by %.10g) and fractions short.
std::string num(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string percent(double fraction) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * fraction);
  return buf;
}

double sensor_rate(double configured_hz, double loop_rate_hz) {
  return configured_hz > 0.0 ? configured_hz : loop_rate_hz;
}

}  // namespace

double BusLoad::frames_per_s() const {
  double sum = 0.0;
  for (const FrameStream& s : streams) sum += s.frames_per_s;
  return sum;
}

double BusLoad::bits_per_s() const {
  double sum = 0.0;
  for (const FrameStream& s : streams) sum += s.bits_per_s();
  return sum;
}

std::string BusLoad::describe() const {
  std::string out = bus_name + ": " + num(frames_per_cycle()) + " frames/cycle (";
  bool first = true;
  for (const FrameStream& s : streams) {
    if (!first) out += ", ";
    first = false;
    out += num(s.frames_per_s / cycle_rate_hz) + " " + s.label + " x " + num(s.bits_per_frame()) +
           " bits";
  }
  out += ") = " + num(bits_per_cycle()) + " bits/cycle x " + num(cycle_rate_hz) +
         " Hz = " + num(bits_per_s()) + " bits/s on " + num(bitrate_bps) +
         " bit/s = " + percent(load());
  return out;
}

std::vector<BusLoad> compute_bus_loads(const CanRobotConfig& config) {
  std::vector<BusLoad> loads(config.buses.size());
  for (std::size_t b = 0; b < config.buses.size(); ++b) {
    loads[b].bus_name = config.buses[b].name;
    loads[b].bitrate_bps = config.buses[b].bitrate_bps;
    loads[b].cycle_rate_hz = config.loop_rate_hz;
  }
  // Joints: group by reply length so that the description stays one entry per kind of frame.
  for (std::size_t b = 0; b < config.buses.size(); ++b) {
    std::size_t commands = 0;
    std::array<std::size_t, CanFrame::kMaxClassicLen + 1> replies_by_len{};
    for (const CanJointConfig& j : config.joints) {
      if (j.bus != b) continue;
      ++commands;
      if (j.reply_bytes <= CanFrame::kMaxClassicLen) ++replies_by_len[j.reply_bytes];
    }
    if (commands == 0) continue;
    loads[b].streams.push_back({"joint commands", commands * config.loop_rate_hz, 8, false});
    for (std::size_t len = 0; len < replies_by_len.size(); ++len) {
      if (replies_by_len[len] == 0) continue;
      loads[b].streams.push_back({"joint replies", replies_by_len[len] * config.loop_rate_hz,
                                  static_cast<std::uint32_t>(len), false});
    }
  }
  if (config.has_imu && config.imu.bus < loads.size()) {
    loads[config.imu.bus].streams.push_back(
        {"IMU frames", kImuFrameCount * sensor_rate(config.imu.rate_hz, config.loop_rate_hz), 8,
         false});
  }
  for (const CanFtConfig& ft : config.ft_sensors) {
    if (ft.bus >= loads.size()) continue;
    loads[ft.bus].streams.push_back({"F/T frames (" + ft.name + ")",
                                     kFtFrameCount * sensor_rate(ft.rate_hz, config.loop_rate_hz),
                                     8, false});
  }
  // The gantry's frame is sent on a few cycles only, but counted as if every cycle: the budget is
  // a worst case.
  if (config.has_gantry && config.gantry.bus < loads.size()) {
    loads[config.gantry.bus].streams.push_back(
        {"gantry frames", config.loop_rate_hz, kGantryFrameBytes, false});
  }
  return loads;
}

std::optional<std::string> check_bus_load(const BusLoad& load, double budget) {
  if (load.load() <= budget) return std::nullopt;
  return "bus '" + load.bus_name + "': load " + percent(load.load()) + " over the " +
         num(100.0 * budget) + " % budget: " + load.describe();
}

}  // namespace stride::hal
