// Parsers of the sim.yaml sections that scenarios may override (keys `sensors` and `drives`):
// every absent key keeps the value of `defaults`.
#pragma once

#include "stride/firmware/yaml_reader.hpp"
#include "stride/sim/sim_config.hpp"

namespace stride::sim {

DriveSimParams parse_drive_params(const firmware::YamlReader& r, const DriveSimParams& defaults);
ImuSimParams parse_imu_params(const firmware::YamlReader& r, const ImuSimParams& defaults);
FtSimParams parse_ft_params(const firmware::YamlReader& r, const FtSimParams& defaults);

}  // namespace stride::sim
