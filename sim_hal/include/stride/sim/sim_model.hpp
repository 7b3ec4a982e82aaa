// The simulated robot as MuJoCo sees it: the URDF the controller reads, loaded with mj_loadXML,
// plus what only the simulator knows (sim.yaml: armature, joint damping and friction loss, contact
// softness, the physics step), the scenario's terrain and the scenario's model mismatch.
//
// Why the model is compiled twice: MuJoCo 2.2.2 has no API to add a geom to a compiled model and
// the URDF (rightly) has no ground. So the URDF is compiled once, saved back as MJCF
// (mj_saveLastXML), a ground plane is added to that MJCF's worldbody, and the result is compiled
// again from a virtual file system. The second model is checked against the first (bodies, joints,
// masses) so the round trip cannot silently change the robot.
//
// Everything is looked up by name (joint order in MuJoCo is never assumed); a missing body or joint
// is an error naming it.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "stride/sim/sim_config.hpp"

namespace stride::sim {

// A model-mismatch entry naming something the model does not have; `key` is the scenario key
// ("mismatch.mass_scale.l_thgh") so the runner can report it as a configuration error.
class ModelKeyError : public std::runtime_error {
 public:
  ModelKeyError(std::string key, const std::string& message)
      : std::runtime_error(key + ": " + message), key_(std::move(key)), message_(message) {}
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string key_, message_;
};

// Differences between the simulated robot and the URDF the controller reads.
struct ModelMismatch {
  std::map<std::string, double> mass_scale;                   // body → factor on mass and inertia
  std::map<std::string, std::array<double, 3>> com_offset_m;  // body → CoM shift, body frame
  // joint → the simulated link sits this far (about the joint axis) from where the URDF says
  // when the joint (and so the encoder) reads zero.
  std::map<std::string, double> joint_zero_offset_rad;
};

struct TerrainParams {
  double friction = 1.0;  // sliding friction coefficient of the ground
  double softness = 0.0;  // 0 = sim.yaml contact (hard floor) ... 1 = sim.yaml soft contact
};

struct SimJoint {
  std::string name;
  int jnt_id = -1;
  int qpos_adr = -1;
  int dof_adr = -1;
  int child_body = -1;
  double lower_rad = 0.0, upper_rad = 0.0;
  double effort_Nm = 0.0;  // URDF <limit effort>, as MuJoCo does not keep it
};

// Names of the bodies the simulator needs. MuJoCo must keep them all (fusestatic="false").
inline constexpr std::array<std::string_view, 7> kSensorBodies = {
    "pelvis", "imu_link", "l_ft_sensor", "r_ft_sensor", "l_sole", "r_sole", "head_camera"};

class SimModel {
 public:
  // Throws std::runtime_error with the reason (MuJoCo's own message for parse errors, the name of
  // a missing body/joint, a mismatch key naming an unknown body or joint).
  SimModel(const std::string& urdf_path, const SimConfig& config,
           const ModelMismatch& mismatch = {}, const TerrainParams& terrain = {});
  ~SimModel();
  SimModel(const SimModel&) = delete;
  SimModel& operator=(const SimModel&) = delete;

  mjModel* model() { return m_; }
  const mjModel* model() const { return m_; }
  mjData* data() { return d_; }
  const mjData* data() const { return d_; }

  // Body id by name; throws naming the body when MuJoCo does not have it.
  int body_id(std::string_view name) const;
  // Index into joints() by name, or -1.
  int joint_index(std::string_view name) const;
  const std::vector<SimJoint>& joints() const { return joints_; }
  const SimJoint& joint(std::string_view name) const;  // throws when unknown

  int floor_geom() const { return floor_geom_; }
  int pelvis_body() const { return pelvis_; }
  int free_joint_qpos_adr() const { return free_qpos_; }
  int free_joint_dof_adr() const { return free_dof_; }
  double total_mass_kg() const { return total_mass_kg_; }
  // Total mass of the URDF as loaded, before mismatch.
  double urdf_mass_kg() const { return urdf_mass_kg_; }

 private:
  void setup(const std::string& urdf_path, const SimConfig& config, const ModelMismatch& mismatch,
             const TerrainParams& terrain);
  void apply_sim_config(const SimConfig& config);
  void apply_terrain(const SimConfig& config, const TerrainParams& terrain);
  void apply_mismatch(const ModelMismatch& mismatch);

  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<SimJoint> joints_;
  int floor_geom_ = -1;
  int pelvis_ = -1;
  int free_qpos_ = -1;
  int free_dof_ = -1;
  double total_mass_kg_ = 0.0;
  double urdf_mass_kg_ = 0.0;
};

}  // namespace stride::sim
