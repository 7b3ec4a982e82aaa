// Loading the robot into MuJoCo: sensor bodies kept, sim.yaml applied per joint by name, terrain
// and model mismatch applied to the mjModel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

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

// Robot-robot contacts at the current qpos (the floor far below): body name pairs.
std::vector<std::pair<std::string, std::string>> self_contacts(SimModel& model) {
  const mjModel* m = model.model();
  mjData* d = model.data();
  mj_forward(m, d);
  std::vector<std::pair<std::string, std::string>> out;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.geom1 == model.floor_geom() || c.geom2 == model.floor_geom()) continue;
    out.emplace_back(mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[c.geom1]),
                     mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[c.geom2]));
  }
  return out;
}

TEST(SimModel, LegLinksCollideButALegNeverWithItselfOrThePelvis) {
  const SimConfig cfg = load_sim_config(test::sim_yaml_path());
  SimModel model(test::urdf_path(), cfg);
  const mjModel* m = model.model();
  mjData* d = model.data();
  // Every link with mass can touch the ground, so a knee or a shin on the floor is seen.
  for (const char* side : {"l_", "r_"}) {
    for (const char* link :
         {"hip_yaw_link", "hip_roll_link", "thigh", "shank", "ankle_pitch_link", "foot"}) {
      const int b = model.body_id(std::string(side) + link);
      int geoms = 0;
      for (int g = 0; g < m->ngeom; ++g) geoms += m->geom_bodyid[g] == b ? 1 : 0;
      EXPECT_EQ(geoms, 1) << side << link;
    }
  }
  EXPECT_EQ(m->nexclude, 8);  // the URDF's <mujoco><contact> block reached the model

  mj_resetData(m, d);
  const int fq = model.free_joint_qpos_adr();
  d->qpos[fq + 2] = 2.0;  // in the air: only self-contacts can show up
  EXPECT_TRUE(self_contacts(model).empty());

  // Random postures over each joint's whole range: the coarse shapes of one leg and the pelvis
  // must never touch each other (the real joints are built to reach their limits). Contacts that
  // do happen on a real robot are counted, not failed: left against right leg, and a foot folded
  // up against its thigh or the pelvis (hip and knee fully flexed). Then the walking envelope,
  // where a leg touches nothing of itself or of the trunk, foot included.
  auto side = [](const std::string& body) {
    return body.rfind("l_", 0) == 0 ? 'l' : body.rfind("r_", 0) == 0 ? 'r' : 't';
  };
  auto is_foot = [](const std::string& body) { return body.find("_foot") != std::string::npos; };
  std::mt19937 rng(42);
  int legs_touching = 0, foot_folded_up = 0;
  for (int k = 0; k < 3000; ++k) {
    for (const auto& j : model.joints()) {
      d->qpos[j.qpos_adr] = std::uniform_real_distribution<double>(j.lower_rad, j.upper_rad)(rng);
    }
    for (const auto& [a, b] : self_contacts(model)) {
      if (side(a) != 't' && side(b) != 't' && side(a) != side(b)) {
        ++legs_touching;
      } else if (is_foot(a) || is_foot(b)) {
        ++foot_folded_up;
      } else {
        ADD_FAILURE() << "self-contact " << a << " - " << b << " in posture " << k;
      }
    }
  }
  // Walking: hip yaw ±0.4, hip roll ±0.3, hip pitch −1.0..0.5, knee 0..1.6, ankle pitch
  // −0.8..0.6, ankle roll ±0.4 rad, one leg at a time (the other straight; rolled or yawed inwards
  // far enough, the moving leg reaches it: real contact, skipped).
  const std::map<std::string, std::pair<double, double>> envelope = {
      {"hip_yaw", {-0.4, 0.4}}, {"hip_roll", {-0.3, 0.3}},    {"hip_pitch", {-1.0, 0.5}},
      {"knee", {0.0, 1.6}},     {"ankle_pitch", {-0.8, 0.6}}, {"ankle_roll", {-0.4, 0.4}}};
  for (int k = 0; k < 2000; ++k) {
    const char moving = k % 2 == 0 ? 'l' : 'r';
    for (const auto& j : model.joints()) {
      const auto [lo, hi] = envelope.at(j.name.substr(2));
      d->qpos[j.qpos_adr] =
          j.name[0] == moving ? std::uniform_real_distribution<double>(lo, hi)(rng) : 0.0;
    }
    for (const auto& [a, b] : self_contacts(model)) {
      if (side(a) != 't' && side(b) != 't' && side(a) != side(b)) continue;  // crossing over
      ADD_FAILURE() << "self-contact " << a << " - " << b << " in walking posture " << k;
    }
  }
  std::printf(
      "3000 postures over the full joint ranges: %d left-right leg contacts, %d of a foot "
      "folded up against its leg or the pelvis\n",
      legs_touching, foot_folded_up);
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
