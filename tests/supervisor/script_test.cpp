// Command scripts: the shipped examples load; repetitions expand on a fixed grid; every mistake is
// refused up front with its key path.
#include "stride/firmware/script.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "stride/firmware/command_validation.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/yaml_reader.hpp"

namespace stride::firmware {
namespace {

TEST(Script, ShippedExamplesLoad) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(STRIDE_SCRIPTS_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_script(e.path()));
    ++n;
  }
  EXPECT_GE(n, 3);
}

// With the robot's limits (as `stride --script` loads it), a command the robot would refuse from
// the network is refused at load, naming it: the same values pass without them.
TEST(Script, CommandsMeetTheRobotsLimitsAtLoad) {
  const RobotConfig robot =
      load_robot_config(std::filesystem::path(STRIDE_ROBOTS_DIR) / "stride_biped/robot.yaml");
  const CommandLimits limits = command_limits(robot);
  struct Case {
    const char* text;
    const char* message;
  };
  for (const Case& c : {
           Case{"commands:\n  - {t_s: 1, cmd: footsteps, args: {steps: [{side: left, x_m: 0.1, "
                "y_m: 0.1, yaw_rad: 0}, {side: right, x_m: 5.0, y_m: -0.1, yaw_rad: 0}]}}\n",
                "commands[0].args: footsteps: step 1: too far forward"},
           Case{"commands:\n  - {t_s: 1, cmd: walk_velocity, args: {vx_mps: 3.0}}\n",
                "commands[0].args: walk_velocity: |vx|, |vy| must be <="},
           Case{"commands:\n  - {t_s: 1, cmd: goal, args: {x_m: 1e9, y_m: 0, yaw_rad: 0}}\n",
                "commands[0].args: goal: must be within"},
       }) {
    SCOPED_TRACE(c.text);
    EXPECT_NO_THROW(parse_script(c.text, "s.yaml"));
    try {
      parse_script(c.text, "s.yaml", &limits);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  for (const auto& e : std::filesystem::directory_iterator(STRIDE_SCRIPTS_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_script(e.path(), &limits));
  }
}

TEST(Script, ParsesEveryCommand) {
  const Script s = parse_script(
      "commands:\n"
      "  - {t_s: 1, cmd: arm}\n"
      "  - {t_s: 2, cmd: walk_velocity, args: {vx_mps: 0.2}, repeat_s: 0.5, until_s: 3.0}\n"
      "  - {t_s: 4, cmd: goal, args: {x_m: 1, y_m: 0.5, yaw_rad: 0.1}}\n"
      "  - t_s: 5\n"
      "    cmd: footsteps\n"
      "    args:\n"
      "      step_duration_s: 0.7\n"
      "      steps: [{side: left, x_m: 0.1, y_m: 0.1, yaw_rad: 0}, {side: right, x_m: 0.1, "
      "y_m: -0.1, yaw_rad: 0}]\n"
      "  - {t_s: 6, cmd: localization, args: {x_m: 0, y_m: 0, yaw_rad: 0}}\n"
      "  - {t_s: 7, cmd: stand}\n"
      "  - {t_s: 7, cmd: damp}\n"
      "  - {t_s: 8, cmd: estop}\n"
      "  - {t_s: 9, cmd: shutdown}\n");
  ASSERT_EQ(s.entries.size(), 9u);
  EXPECT_DOUBLE_EQ(std::get<WalkVelocityCommand>(s.entries[1].command).vx_mps, 0.2);
  const auto& plan = std::get<FootstepPlanCommand>(s.entries[3].command);
  EXPECT_EQ(plan.num_steps, 2u);
  EXPECT_EQ(plan.steps[1].side, Side::kRight);
  EXPECT_DOUBLE_EQ(plan.step_duration_s, 0.7);
  EXPECT_TRUE(s.entries[8].shutdown);
  const std::vector<ScriptEvent> t = expand(s);
  // 1 + 3 repetitions (2.0, 2.5, 3.0) + 7 more.
  ASSERT_EQ(t.size(), 11u);
  EXPECT_DOUBLE_EQ(t[3].t_s, 3.0);
  EXPECT_EQ(t[3].index, 1u);
}

struct Bad {
  const char* text;
  const char* path;  // expected in the message
};

class ScriptErrors : public ::testing::TestWithParam<Bad> {};

TEST_P(ScriptErrors, NameTheKey) {
  try {
    parse_script(GetParam().text, "s.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().path), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Script, ScriptErrors,
    ::testing::Values(
        Bad{"commands:\n  - {t_s: 1, cmd: jump}\n", "commands[0].cmd: unknown command 'jump'"},
        Bad{"commands:\n  - {t_s: -1, cmd: arm}\n", "commands[0].t_s: must be in [0, 604800]"},
        Bad{"commands:\n  - {t_s: 1e300, cmd: arm}\n", "commands[0].t_s: must be in [0, 604800]"},
        Bad{"commands:\n  - {t_s: 0, cmd: stand, repeat_s: 1e-300, until_s: 600000}\n",
            "commands[0].repeat_s: the script would submit more than"},
        Bad{"commands:\n  - {t_s: 0, cmd: stand, repeat_s: 0.001, until_s: 1e17}\n",
            "commands[0].until_s: must be in [0, 604800]"},
        Bad{"commands:\n  - {t_s: 2, cmd: arm}\n  - {t_s: 1, cmd: stand}\n",
            "commands[1].t_s: must not be earlier"},
        Bad{"commands:\n  - {t_s: 1, cmd: arm, args: {x: 1}}\n", "commands[0].args: 'arm' takes"},
        Bad{"commands:\n  - {t_s: 1, cmd: walk_velocity, args: {vx_mps: fast}}\n",
            "commands[0].args.vx_mps: expected a number"},
        Bad{"commands:\n  - {t_s: 1, cmd: walk_velocity, args: {vx: 0.1}}\n",
            "commands[0].args.vx"},
        Bad{"commands:\n  - {t_s: 1, cmd: goal}\n", "commands[0]: missing key 'args'"},
        Bad{"commands:\n  - {t_s: 1, cmd: goal, args: {x_m: 1, y_m: 0}}\n",
            "commands[0].args.yaw_rad: missing key"},
        Bad{"commands:\n  - {t_s: 1, cmd: footsteps, args: {steps: [{side: up, x_m: 0, y_m: 0, "
            "yaw_rad: 0}]}}\n",
            "commands[0].args.steps[0].side: must be left or right"},
        Bad{"commands:\n  - {t_s: 1, cmd: footsteps, args: {steps: []}}\n",
            "commands[0].args.steps: at least one step"},
        Bad{"commands:\n  - {t_s: 1, cmd: stand, until_s: 3}\n", "commands[0].until_s: needs"},
        Bad{"commands:\n  - {t_s: 1, cmd: stand, repeat_s: 0}\n",
            "commands[0].repeat_s: must be >"},
        Bad{"commands:\n  - {t_s: 1, cmd: stand, repeat_s: 0.000001, until_s: 100}\n",
            "commands[0].repeat_s: the script would submit more than"},
        Bad{"commands:\n  - {t_s: 1, cmd: shutdown, repeat_s: 1, until_s: 3}\n",
            "commands[0].repeat_s: shutdown cannot repeat"},
        Bad{"command:\n  - {t_s: 1, cmd: arm}\n", "commands: missing key"},
        Bad{"commands:\n  - {t_s: 1, cmd: localization, args: {x_m: 0, y_m: 0, yaw_rad: 0, "
            "covariance: [1, 2]}}\n",
            "commands[0].args.covariance: must have 9 numbers"}));

}  // namespace
}  // namespace stride::firmware
