// Loading the robot into MuJoCo: sensor bodies kept, sim.yaml applied per joint by name, terrain
// and model mismatch applied to the mjModel.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "stride/sim/sim_config.hpp"
#include "stride/sim/sim_model.hpp"

namespace stride::sim {
namespace {

TEST(SimModel, LoadsTheUrdfWithSensorBodiesFloorAndSimConfig) {
  const SimConfig cfg = load_sim_config(test::sim_yaml_path());
  SimModel model(test::urdf_path(), cfg);
  const mjModel* m = model.model();
  for (auto name : kSensorBodies) EXPECT_GE(model.body_id(name), 0) << name;
  EXPECT_GE(model.floor_geom(), 0);
  EXPECT_EQ(model.joints().size(), 12u);
  EXPECT_NEAR(model.total_mass_kg(), 30.5, 1e-9);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.0005);

  // Per joint by name, from the actuator type in sim.yaml.
  const SimJoint& knee = model.joint("r_knee");
  EXPECT_DOUBLE_EQ(m->dof_armature[knee.dof_adr], 0.2312);
  EXPECT_DOUBLE_EQ(m->dof_damping[knee.dof_adr], 0.5);
  EXPECT_DOUBLE_EQ(m->dof_frictionloss[knee.dof_adr], 0.5);
  EXPECT_DOUBLE_EQ(knee.effort_Nm, 120.0);
  const SimJoint& yaw = model.joint("l_hip_yaw");
  EXPECT_DOUBLE_EQ(m->dof_armature[yaw.dof_adr], 0.00414);
  EXPECT_DOUBLE_EQ(m->dof_frictionloss[yaw.dof_adr], 0.1);
  EXPECT_DOUBLE_EQ(yaw.effort_Nm, 24.8);
  // The joint's MuJoCo dof is found by name, not by position.
  EXPECT_EQ(std::string(mj_id2name(m, mjOBJ_JOINT, knee.jnt_id)), "r_knee");
  EXPECT_THROW(model.joint("no_such_joint"), std::runtime_error);
  EXPECT_THROW(model.body_id("no_such_body"), std::runtime_error);
}

TEST(SimModel, TerrainSetsTheFloorContact) {
  const SimConfig cfg = load_sim_config(test::sim_yaml_path());
  SimModel model(test::urdf_path(), cfg, {}, TerrainParams{0.4, 1.0});
  const mjModel* m = model.model();
  const int g = model.floor_geom();
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], 0.4);
  EXPECT_GT(m->geom_priority[g], 0);
  EXPECT_DOUBLE_EQ(m->geom_solref[2 * g], cfg.contact.soft_solref[0]);
}

TEST(SimModel, MismatchScalesMassShiftsComAndOffsetsJointZero) {
  const SimConfig cfg = load_sim_config(test::sim_yaml_path());
  ModelMismatch mm;
  mm.mass_scale["torso"] = 1.5;  // +6 kg
  mm.com_offset_m["torso"] = {0.02, 0.0, 0.0};
  mm.joint_zero_offset_rad["l_knee"] = 0.1;
  SimModel model(test::urdf_path(), cfg, mm);
  SimModel nominal(test::urdf_path(), cfg);
  EXPECT_NEAR(model.total_mass_kg(), 36.5, 1e-9);
  EXPECT_NEAR(model.urdf_mass_kg(), 30.5, 1e-9);

  mjModel* m = model.model();
  mjData* d = model.data();
  mjModel* m0 = nominal.model();
  mjData* d0 = nominal.data();
  mj_forward(m, d);
  mj_forward(m0, d0);
  const int torso = model.body_id("torso");
  EXPECT_NEAR(d->xipos[3 * torso] - d0->xipos[3 * torso], 0.02, 1e-12);
  // The torso's collision box stays where the URDF puts it.
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == torso) {
      EXPECT_NEAR(d->geom_xpos[3 * g], d0->geom_xpos[3 * g], 1e-12);
    }
  }
  // With both knees at zero, the mismatched shank is rotated by 0.1 rad about y relative to the
  // nominal one; the thigh is not.
  const int shank = model.body_id("l_shank");
  const int thigh = model.body_id("l_thigh");
  EXPECT_NEAR(d->xmat[9 * thigh + 2], d0->xmat[9 * thigh + 2], 1e-12);
  EXPECT_NEAR(std::asin(d->xmat[9 * shank + 2]), 0.1, 1e-9);  // R(0,2) = sin(angle about y)
  EXPECT_NEAR(d->xpos[3 * shank + 2], d0->xpos[3 * shank + 2], 1e-12);  // same knee point

  ModelMismatch bad;
  bad.mass_scale["tors"] = 1.1;
  try {
    SimModel broken(test::urdf_path(), cfg, bad);
    FAIL() << "no error for an unknown body";
  } catch (const ModelKeyError& e) {
    EXPECT_EQ(e.key(), "mismatch.mass_scale.tors");
  }
}

TEST(SimConfig, ShippedFileLoadsAndCoversEveryJoint) {
  const SimConfig cfg = load_sim_config(test::sim_yaml_path());
  EXPECT_EQ(cfg.joints.size(), 12u);
  EXPECT_DOUBLE_EQ(cfg.drive.timeout_s, 0.025);
  EXPECT_DOUBLE_EQ(cfg.timestep_s, 0.0005);
  EXPECT_EQ(cfg.joints.at("l_ankle_roll").actuator, "ak70_10");
}

}  // namespace
}  // namespace stride::sim
