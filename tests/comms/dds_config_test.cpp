// The robot config's dds: section: defaults that speak to nobody else, every key validated and
// named in the error.
#include "stride/firmware/dds_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "stride/firmware/config.hpp"
#include "stride/firmware/yaml_reader.hpp"

namespace stride::firmware {
namespace {

DdsConfig parse(const std::string& yaml, double loop_rate_hz = 500.0) {
  const YamlDocument doc = YamlDocument::from_string(yaml, "test.yaml");
  const YamlReader root = doc.root();
  DdsConfig c = parse_dds_config(root.optional_map("dds"), loop_rate_hz);
  doc.check_unknown_keys();
  return c;
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DdsConfig, AbsentSectionIsLoopbackOnlyOnDomainZeroAtFullRate) {
  const DdsConfig c = parse("{}\n");
  EXPECT_EQ(c.domain_id, 0u);
  ASSERT_EQ(c.interfaces.size(), 1u);
  EXPECT_EQ(c.interfaces[0], "127.0.0.1");
  EXPECT_TRUE(c.shared_memory);
  EXPECT_EQ(c.socket_buffer_bytes, 0u);  // the kernel's
  EXPECT_EQ(c.estimator.decimation, 1u);
  EXPECT_DOUBLE_EQ(c.estimator.rate_hz, 500.0);
  EXPECT_EQ(c.supervisor.decimation, 10u);
}

TEST(DdsConfig, EveryKeyIsRead) {
  const DdsConfig c = parse(
      "dds:\n"
      "  domain_id: 42\n"
      "  interfaces: [127.0.0.1, 192.168.1.20]\n"
      "  shared_memory: false\n"
      "  socket_buffer_bytes: 4194304\n"
      "  heartbeat_period_s: 0.5\n"
      "  ring_capacity: 256\n"
      "  history_s: 2.0\n"
      "  rates_hz: {joint_states: 100, imu: 250, estimator: 500, controller: 50, "
      "cycle_timing: 10, supervisor: 0, comms_status: 2}\n"
      "  commands: {max_age_s: 0.2, max_future_s: 0.01, localization_max_age_s: 0.5}\n");
  EXPECT_EQ(c.domain_id, 42u);
  ASSERT_EQ(c.interfaces.size(), 2u);
  EXPECT_EQ(c.interfaces[1], "192.168.1.20");
  EXPECT_FALSE(c.shared_memory);
  EXPECT_EQ(c.socket_buffer_bytes, 4194304u);
  EXPECT_DOUBLE_EQ(c.heartbeat_period_s, 0.5);
  EXPECT_EQ(c.ring_capacity, 256u);
  EXPECT_DOUBLE_EQ(c.history_s, 2.0);
  EXPECT_EQ(c.joint_states.decimation, 5u);
  EXPECT_EQ(c.imu.decimation, 2u);
  EXPECT_EQ(c.controller.decimation, 10u);
  EXPECT_EQ(c.cycle_timing.decimation, 50u);
  EXPECT_FALSE(c.supervisor.enabled());
  EXPECT_DOUBLE_EQ(c.comms_status_hz, 2.0);
  EXPECT_DOUBLE_EQ(c.commands.max_age_s, 0.2);
  EXPECT_DOUBLE_EQ(c.commands.max_future_s, 0.01);
  EXPECT_DOUBLE_EQ(c.commands.localization_max_age_s, 0.5);
}

TEST(DdsConfig, ErrorsNameTheKey) {
  EXPECT_NE(error_of("dds: {domain_id: 233}\n").find("dds.domain_id"), std::string::npos);
  EXPECT_NE(error_of("dds: {interfaces: [eth0]}\n").find("dds.interfaces[0]"), std::string::npos);
  EXPECT_NE(error_of("dds: {interfaces: []}\n").find("dds.interfaces"), std::string::npos);
  const std::string rate = error_of("dds: {rates_hz: {estimator: 300}}\n");
  EXPECT_NE(rate.find("dds.rates_hz.estimator"), std::string::npos) << rate;
  EXPECT_NE(rate.find("divided by a whole number"), std::string::npos) << rate;
  EXPECT_NE(error_of("dds: {rates_hz: {estimator: 1000}}\n").find("dds.rates_hz.estimator"),
            std::string::npos);
  EXPECT_NE(error_of("dds: {ring_capacity: 4}\n").find("dds.ring_capacity"), std::string::npos);
  EXPECT_NE(error_of("dds: {heartbeat_period_s: 0}\n").find("dds.heartbeat_period_s"),
            std::string::npos);
  EXPECT_NE(error_of("dds: {socket_buffer_bytes: 4096}\n").find("dds.socket_buffer_bytes"),
            std::string::npos);
  EXPECT_NE(error_of("dds: {socket_buffer_bytes: -1}\n").find("dds.socket_buffer_bytes"),
            std::string::npos);
  EXPECT_NE(error_of("dds: {commands: {max_age_s: -1}}\n").find("dds.commands.max_age_s"),
            std::string::npos);
  // A typo is not silently a default.
  EXPECT_NE(error_of("dds: {domian_id: 3}\n").find("domian_id"), std::string::npos);
  EXPECT_NE(error_of("dds: {rates_hz: {estimatr: 50}}\n").find("estimatr"), std::string::npos);
}

TEST(DdsConfig, TheShippedRobotConfigParsesWithItsSection) {
  const RobotConfig c = load_robot_config(STRIDE_ROBOT_YAML);
  EXPECT_EQ(c.dds.interfaces.size(), 1u);
  EXPECT_EQ(c.dds.interfaces[0], "127.0.0.1");
  EXPECT_GE(c.dds.ring_capacity, 16u);
}

}  // namespace
}  // namespace stride::firmware
