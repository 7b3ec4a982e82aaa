#include "stride/firmware/dds_config.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cmath>

namespace stride::firmware {
namespace {

std::string num(double x) { return yaml_detail::format_number(x); }

TopicRate full_rate(double loop_rate_hz) { return {loop_rate_hz, 1}; }

// A periodic topic goes out every Nth cycle, so its rate must be the loop rate divided by a whole
// number: 500 Hz gives 500, 250, 100, 50, ... A rate that is not one would silently become the
// nearest that is.
TopicRate parse_rate(const YamlReader& r, std::string_view key, TopicRate fallback,
                     double loop_rate_hz) {
  if (!r.has(key)) return fallback;
  const double hz = r.get<double>(key, in_range(0.0, loop_rate_hz));
  if (hz == 0.0) return {0.0, 0};
  const double n = loop_rate_hz / hz;
  const double whole = std::round(n);
  if (std::abs(n - whole) > 1e-6 * n) {
    throw r.error(key, "must be the loop rate (" + num(loop_rate_hz) +
                           " Hz) divided by a whole number, e.g. " + num(loop_rate_hz / 2) + ", " +
                           num(loop_rate_hz / 5) + ", " + num(loop_rate_hz / 10) + " (got " +
                           num(hz) + ")");
  }
  return {hz, static_cast<std::uint32_t>(whole)};
}

}  // namespace

DdsConfig default_dds_config(double loop_rate_hz) {
  DdsConfig d;
  d.joint_states = d.imu = d.estimator = d.controller = d.cycle_timing = full_rate(loop_rate_hz);
  const double n = std::max(1.0, std::round(loop_rate_hz / 50.0));
  d.supervisor = {loop_rate_hz / n, static_cast<std::uint32_t>(n)};
  return d;
}

DdsConfig parse_dds_config(const std::optional<YamlReader>& r, double loop_rate_hz) {
  DdsConfig d = default_dds_config(loop_rate_hz);
  if (!r) return d;
  d.enabled = r->get_or<bool>("enabled", d.enabled);
  d.domain_id = r->get_or<std::uint32_t>("domain_id", d.domain_id, at_most<std::uint32_t>(232));
  if (auto ifs = r->optional_seq("interfaces")) {
    if (ifs->size() == 0) {
      throw r->error("interfaces",
                     "at least one interface address is needed (127.0.0.1: this "
                     "machine only)");
    }
    d.interfaces.clear();
    for (std::size_t i = 0; i < ifs->size(); ++i) {
      const std::string a = ifs->at(i).value<std::string>();
      in_addr parsed{};
      if (inet_pton(AF_INET, a.c_str(), &parsed) != 1) {
        throw ifs->at(i).error("must be an IPv4 address such as 127.0.0.1 (got '" + a + "')");
      }
      d.interfaces.push_back(a);
    }
  }
  d.shared_memory = r->get_or<bool>("shared_memory", d.shared_memory);
  d.socket_buffer_bytes = r->get_or<std::uint32_t>("socket_buffer_bytes", d.socket_buffer_bytes,
                                                   at_most<std::uint32_t>(1u << 30));
  if (d.socket_buffer_bytes != 0 && d.socket_buffer_bytes < 65536) {
    throw r->error("socket_buffer_bytes",
                   "must be 0 (the kernel's default) or at least 65536 (one datagram of 64 KiB "
                   "must fit; got " +
                       std::to_string(d.socket_buffer_bytes) + ")");
  }
  d.heartbeat_period_s =
      r->get_or<double>("heartbeat_period_s", d.heartbeat_period_s, in_range(0.001, 10.0));
  d.ring_capacity =
      r->get_or<std::size_t>("ring_capacity", d.ring_capacity, in_range<std::size_t>(16, 1u << 16));
  d.history_s = r->get_or<double>("history_s", d.history_s, in_range(0.01, 60.0));
  if (auto rates = r->optional_map("rates_hz")) {
    d.joint_states = parse_rate(*rates, "joint_states", d.joint_states, loop_rate_hz);
    d.imu = parse_rate(*rates, "imu", d.imu, loop_rate_hz);
    d.estimator = parse_rate(*rates, "estimator", d.estimator, loop_rate_hz);
    d.controller = parse_rate(*rates, "controller", d.controller, loop_rate_hz);
    d.cycle_timing = parse_rate(*rates, "cycle_timing", d.cycle_timing, loop_rate_hz);
    d.supervisor = parse_rate(*rates, "supervisor", d.supervisor, loop_rate_hz);
    d.comms_status_hz =
        rates->get_or<double>("comms_status", d.comms_status_hz, in_range(0.0, 100.0));
  }
  if (auto c = r->optional_map("commands")) {
    d.commands.max_age_s =
        c->get_or<double>("max_age_s", d.commands.max_age_s, in_range(0.001, 60.0));
    d.commands.max_future_s =
        c->get_or<double>("max_future_s", d.commands.max_future_s, in_range(0.0, 10.0));
    d.commands.localization_max_age_s = c->get_or<double>(
        "localization_max_age_s", d.commands.localization_max_age_s, in_range(0.001, 60.0));
  }
  return d;
}

}  // namespace stride::firmware
