// What every stride DDS tool accepts to find the robot: --config robot.yaml (its dds: section:
// domain, interfaces), --domain N, --interfaces a,b, --no-shm (overrides). Default: domain 0,
// loopback only, the same as a robot with no dds: section.
#pragma once

#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "stride/firmware/config.hpp"
#include "stride/firmware/dds_config.hpp"

namespace stride::comms::tools {

struct DdsOptions {
  std::string config_path;
  long domain = -1;
  std::string interfaces;
  bool no_shm = false;
};

// Consumes argv[i] (and its value) when it is one of the common options; false otherwise.
// Sets `error` for a common option with a bad or missing value.
inline bool parse_dds_option(int argc, char** argv, int& i, DdsOptions& o, std::string& error) {
  const std::string_view a = argv[i];
  if (a == "--no-shm") {
    o.no_shm = true;
    return true;
  }
  if (a != "--config" && a != "--domain" && a != "--interfaces") return false;
  if (i + 1 >= argc) {
    error = std::string(a) + " needs a value";
    return true;
  }
  const char* v = argv[++i];
  if (a == "--config") {
    o.config_path = v;
  } else if (a == "--domain") {
    char* end = nullptr;
    o.domain = std::strtol(v, &end, 10);
    if (end == v || *end != '\0' || o.domain < 0 || o.domain > 232) {
      error = "--domain must be 0..232";
    }
  } else {
    o.interfaces = v;
  }
  return true;
}

// Throws ConfigError (bad robot.yaml).
inline firmware::DdsConfig dds_config(const DdsOptions& o) {
  firmware::DdsConfig c = firmware::default_dds_config(500.0);
  if (!o.config_path.empty()) c = firmware::load_robot_config(o.config_path).dds;
  if (o.domain >= 0) c.domain_id = static_cast<std::uint32_t>(o.domain);
  if (o.no_shm) c.shared_memory = false;
  if (!o.interfaces.empty()) {
    c.interfaces.clear();
    std::string_view s = o.interfaces;
    while (!s.empty()) {
      const std::size_t comma = s.find(',');
      if (comma != 0) c.interfaces.emplace_back(s.substr(0, comma));
      if (comma == std::string_view::npos) break;
      s.remove_prefix(comma + 1);
    }
  }
  return c;
}

inline const char* kDdsUsage =
    "  --config robot.yaml   domain and interfaces from its dds: section\n"
    "  --domain N            DDS domain (default 0)\n"
    "  --interfaces A,B      IPv4 interfaces UDP may use (default 127.0.0.1)\n"
    "  --no-shm              UDP only, no shared memory\n";

}  // namespace stride::comms::tools
