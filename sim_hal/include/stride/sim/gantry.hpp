// A gantry harness: a spring-damper from an anchor pose to the pelvis, on position and
// orientation, like a safety rope on a hoist. It holds the pelvis until `release_s`; after that,
// if the pelvis drops below `catch_height_m`, it engages again with its anchor at the hanging
// height above where the robot is, and lifts it there (force-limited like a real hoist), so that
// a limp robot ends hanging rather than lying on the floor.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "stride/sim/scenario.hpp"
#include "stride/sim/sim_config.hpp"

namespace stride::sim {

class Gantry {
 public:
  Gantry(const GantryParams& params, const GantrySpec& spec, int pelvis_body, double hang_height_m);

  // Holds the pelvis at this pose from t = 0 (until release).
  void engage(const Eigen::Vector3d& anchor_pos, const Eigen::Quaterniond& anchor_q);
  // Adds the harness force and torque to d->xfrc_applied (call once per physics step, after the
  // position and velocity stages of the step).
  void apply(double t_s, const mjModel* m, mjData* d);

  // The firmware's release frame arrived at t_s: let go now (once; a hoist that already let go
  // ignores it). Only when the scenario asks for release on command.
  void command_release(double t_s);

  bool engaged() const { return engaged_; }
  // Simulated time at which the hoist let go first (-1: still holding), and whether by command.
  double released_at_s() const { return released_at_s_; }
  bool released_by_command() const { return released_by_command_; }
  std::uint64_t catches() const { return catches_; }
  // Pelvis height at which a limp robot hangs in equilibrium under this harness, given the anchor
  // height: the spring sags by m·g/k.
  double sag_m(double mass_kg, double g) const { return mass_kg * g / p_.stiffness_N_per_m; }

 private:
  GantryParams p_;
  GantrySpec spec_;
  int pelvis_;
  double hang_height_m_;
  bool engaged_ = false;
  bool released_ = false;
  double released_at_s_ = -1.0;
  bool released_by_command_ = false;
  std::uint64_t catches_ = 0;
  Eigen::Vector3d anchor_pos_{0.0, 0.0, 0.0};
  Eigen::Quaterniond anchor_q_{1.0, 0.0, 0.0, 0.0};
};

}  // namespace stride::sim
