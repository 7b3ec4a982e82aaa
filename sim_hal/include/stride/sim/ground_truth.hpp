// Ground truth of the simulated robot, computed from MuJoCo's state: what the report judges the
// controller by and what the localization source measures. Frames: world, REP 103; the base pose
// is the pelvis projected on the ground (x, y, yaw).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace stride::sim {

struct FootTruth {
  std::array<double, 3> sole_pos_m{};  // sole frame origin, world
  double yaw_rad = 0.0;
  std::array<double, 3> contact_force_N{};  // ground on this foot, world
  bool in_contact = false;                  // loaded above the touchdown threshold (hysteresis)
};

struct GroundTruthSample {
  double t_s = 0.0;
  std::array<double, 3> base_pos_m{};                     // pelvis origin, world
  double yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;  // pelvis, Z-Y-X
  std::array<double, 3> pelvis_vel_mps{};
  std::array<double, 3> com_m{};
  std::array<double, 3> com_vel_mps{};
  std::array<double, 2> dcm_m{};  // ξ = c + ċ/ω, ω = sqrt(g / z_com), horizontal
  FootTruth left, right;
  bool non_foot_contact = false;  // a geom other than the feet touches the ground
  // Which bodies those geoms belong to: bit b is MuJoCo body b (a mask, so that sampling at
  // control rate allocates nothing; the model has at most kMaxGroundTruthBodies bodies).
  std::uint64_t non_foot_contact_bodies = 0;
};

inline constexpr int kMaxGroundTruthBodies = 64;

// Lowest body id in a non-foot contact mask, −1 for none.
int first_body_of_mask(std::uint64_t mask);

// Ids the computation needs, looked up once.
struct GroundTruthIds {
  int pelvis = -1;
  int l_sole = -1, r_sole = -1;
  int l_foot = -1, r_foot = -1;
  int floor_geom = -1;
};

// Fills `s` from the state in `d` (kinematics, com, subtree velocities and contact forces of the
// same instant: call after mj_step2 with the pre-integration kinematics, see Simulator).
// `prev` gives the contact hysteresis of the previous sample.
void compute_ground_truth(const mjModel* m, mjData* d, const GroundTruthIds& ids, double g,
                          double touchdown_N, double liftoff_N, double t_s,
                          const GroundTruthSample& prev, GroundTruthSample& s);

// Yaw of a rotation matrix (row-major 3×3), Z-Y-X convention.
double yaw_of_xmat(const mjtNum* xmat);

// CSV time series writer (one header line, one row per sample). Plain stdio with a large buffer:
// a few hundred bytes per row at control rate.
class GroundTruthCsv {
 public:
  GroundTruthCsv() = default;
  ~GroundTruthCsv();
  GroundTruthCsv(const GroundTruthCsv&) = delete;
  GroundTruthCsv& operator=(const GroundTruthCsv&) = delete;
  // Throws std::runtime_error when the file cannot be created. `m` names the bodies of the
  // non_foot_contact_bodies column.
  void open(const std::string& path, const mjModel* m);
  bool is_open() const { return f_ != nullptr; }
  void write(const GroundTruthSample& s);
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::vector<std::string> body_names_;
};

}  // namespace stride::sim
