// The supervisor in closed loop with the simulated robot (label `scenario`): arming from the
// gantry, standing, and the fault drills, judged by the simulator's ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::SupervisedRun;

const char* kGantry =
    "duration_s: 8.0\nseed: 3\nstart: gantry\n"
    "gantry: {release_s: 3.0, catch_height_m: 0.40, hang_height_m: 0.59}\n";

TEST(SupervisorLockstep, ProbeDampingDescent) {
  SupervisedRun r(test::scenario(std::string(kGantry)));
  r.run_until(0.1);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kDisarmed);
  r.submit(ArmCommand{});
  r.run_until(5.0);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  r.submit(DampCommand{});
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  std::printf("fell %d, max descent %.3f m/s, min pelvis %.3f m, catches %llu\n", rep.fell,
              rep.max_pelvis_descent_speed_mps, rep.min_pelvis_height_m,
              static_cast<unsigned long long>(rep.gantry_catches));
}

}  // namespace
}  // namespace stride::firmware
