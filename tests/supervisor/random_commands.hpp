// Walking commands no test wrote by hand, for the scenario tests that judge the general case.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "supervised_run.hpp"

namespace stride::test {

// From t0_s until t_end_s, each sent when the previous one's time is up, whatever the phase of
// the walk: 70 % velocity commands (forward, backward, sideways, turning, for 1.5-4 s), 30 % goals
// (up to 1.5 m and 1.5 rad away, given 5 s). Runs the robot up to t_end_s; returns what was sent.
inline std::string send_random_commands(SupervisedRun& r, std::mt19937& rng, double t0_s,
                                        double t_end_s) {
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  std::string sent;
  double t_s = t0_s;
  while (t_s < t_end_s) {
    r.run_until(t_s);
    char what[96];
    bool taken = false;
    if (uniform(0.0, 1.0) < 0.7) {
      const firmware::WalkVelocityCommand v{uniform(-0.15, 0.25), uniform(-0.1, 0.1),
                                            uniform(-0.5, 0.5), uniform(1.5, 4.0)};
      std::snprintf(what, sizeof what, " %.1f s: walk (%.2f, %.2f, %.2f) for %.1f s;", t_s,
                    v.vx_mps, v.vy_mps, v.wz_radps, v.duration_s);
      taken = r.submit(v);
      t_s += v.duration_s;
    } else {
      const auto& p = r.runner.simulator().truth().base_pos_m;
      firmware::GoalCommand g;
      g.world_goal = {p[0] + uniform(-1.0, 1.5), p[1] + uniform(-1.0, 1.0), uniform(-1.5, 1.5)};
      std::snprintf(what, sizeof what, " %.1f s: goal (%.2f, %.2f, %.2f);", t_s, g.world_goal.x_m,
                    g.world_goal.y_m, g.world_goal.yaw_rad);
      taken = r.submit(g);
      t_s += 5.0;
    }
    EXPECT_TRUE(taken) << what;
    sent += what;
  }
  r.run_until(t_end_s);
  return sent;
}

}  // namespace stride::test
