// Gaits no test wrote by hand (label `scenario`): robot.yaml with its gait changed the way an
// integrator tunes one (step and double-support durations, step height, stance width, walking
// height), loaded through the config's validation as `stride --config` would, then random walking
// commands, judged by the simulator's ground truth. The envelope: steps of 0.6-1.0 s with 10-35 %
// in double support, 3-8 cm step height, 0.16-0.26 m stance width, the CoM at 0.46 m up to the
// highest height the config check allows (0.513 m with this robot's stepping limits).
//
// Measured (random commands as below): inside the envelope 64 of 64 configs walked without a fall
// or a fault, 32 of them with a 0.25 N*s/kg push; a CoM at 0.519-0.54 m ended 4 of 32 walks in
// knee speed-limit faults, which is why the config check refuses it. Known limit beyond it: steps
// of 1.0-1.2 s (single supports of 0.7-1.0 s, where the DCM diverges e^(omega T) = 20-80 fold per
// step at this height) fell or faulted in 3 of 32.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>

#include "random_commands.hpp"
#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::arm_and_stand;
using test::SupervisedRun;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// robot.yaml with the first indented `key: number` in the file replaced (these keys appear
// once, in the control section).
void set_number(std::string& yaml, const std::string& key, double value) {
  const std::regex line("\n( +)" + key + ": [-0-9.e]+");
  ASSERT_TRUE(std::regex_search(yaml, line)) << key;
  char v[32];
  std::snprintf(v, sizeof v, "%.4f", value);
  yaml = std::regex_replace(yaml, line, "\n$1" + key + ": " + v,
                            std::regex_constants::format_first_only);
}

class OpenGroundRandomGaits : public ::testing::TestWithParam<int> {};

TEST_P(OpenGroundRandomGaits, WalkRandomCommandsWithoutFallingOrAFault) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(1000 + GetParam()));
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const double step_s = uniform(0.6, 1.0);
  const double ds_s = uniform(0.10, 0.35) * step_s;
  const double height_m = uniform(0.03, 0.08);
  const double width_m = uniform(0.16, 0.26);
  const double com_m = uniform(0.46, 0.513);
  std::string yaml = read_file(test::robots_dir() + "/robot.yaml");
  set_number(yaml, "step_duration_s", step_s);
  set_number(yaml, "double_support_s", ds_s);
  set_number(yaml, "step_height_m", height_m);
  set_number(yaml, "nominal_width_m", width_m);
  set_number(yaml, "com_height_m", com_m);
  if (HasFatalFailure()) return;
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("stride_gait_" + std::to_string(::getpid()) + "_" + std::to_string(GetParam()));
  std::filesystem::create_directories(dir);
  for (const char* f : {"robot.urdf", "sim.yaml"}) {
    std::filesystem::copy_file(std::filesystem::path(test::robots_dir()) / f, dir / f,
                               std::filesystem::copy_options::overwrite_existing);
  }
  {
    std::ofstream out(dir / "robot.yaml");
    out << yaml;
    ASSERT_TRUE(out.good()) << dir;
  }
  char gait[160];
  std::snprintf(gait, sizeof gait,
                "steps %.2f s (%.2f s double support), %.3f m high, %.3f m wide, CoM %.3f m",
                step_s, ds_s, height_m, width_m, com_m);

  constexpr double kWalkStart_s = 5.5;
  constexpr double kEnd_s = 17.0;
  SupervisedRun r(test::scenario(test::gantry_yaml(
                      kEnd_s + 5.0, 5, 0.05, "robot: " + (dir / "robot.yaml").string() + "\n")),
                  "walking");
  arm_and_stand(r);
  const std::string sent = test::send_random_commands(r, rng, kWalkStart_s, kEnd_s);
  ASSERT_TRUE(r.submit(StandCommand{}));
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  std::printf("gait %d: %s:%s fell %s, %llu touchdowns\n", GetParam(), gait, sent.c_str(),
              rep.fell ? "yes" : "no", static_cast<unsigned long long>(rep.touchdowns));
  EXPECT_FALSE(rep.fell) << gait << sent;
  for (const Finding& f : r.supervisor.fault_history()) {
    ADD_FAILURE() << "fault at " << 1e-9 * static_cast<double>(f.t_ns)
                  << " s: " << describe(f, r.robot) << " with " << gait << " after" << sent;
  }
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.45);  // standing at the end
  EXPECT_GE(rep.touchdowns, 8u);                                // it walked
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

INSTANTIATE_TEST_SUITE_P(Seeds, OpenGroundRandomGaits, ::testing::Range(1, 9));

}  // namespace
}  // namespace stride::firmware
