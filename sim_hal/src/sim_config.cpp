#include "stride/sim/sim_config.hpp"

#include "sim_config_parse.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "yaml_util.hpp"

namespace stride::sim {

using firmware::at_least;
using firmware::greater_than;
using firmware::in_range;
using firmware::YamlDocument;
using firmware::YamlReader;
using yaml_util::get_array_or;

DriveSimParams parse_drive_params(const YamlReader& r, const DriveSimParams& d) {
  DriveSimParams p;
  // Bounded above so that it stays a meaningful time in the drive's integer nanoseconds.
  p.timeout_s =
      r.get_or("timeout_s", d.timeout_s, firmware::Bounds<double>{0.0, 3600.0, true, false});
  p.latency_steps = r.get_or("latency_steps", d.latency_steps, in_range(0, 1000));
  p.encoder_noise_rad = r.get_or("encoder_noise_rad", d.encoder_noise_rad, at_least(0.0));
  p.velocity_noise_radps = r.get_or("velocity_noise_radps", d.velocity_noise_radps, at_least(0.0));
  return p;
}

ImuSimParams parse_imu_params(const YamlReader& r, const ImuSimParams& d) {
  ImuSimParams p = d;
  p.gyro_noise_radps = r.get_or("gyro_noise_radps", d.gyro_noise_radps, at_least(0.0));
  p.gyro_bias_radps = get_array_or<3>(r, "gyro_bias_radps", d.gyro_bias_radps);
  p.accel_noise_mps2 = r.get_or("accel_noise_mps2", d.accel_noise_mps2, at_least(0.0));
  p.accel_bias_mps2 = get_array_or<3>(r, "accel_bias_mps2", d.accel_bias_mps2);
  if (auto a = r.optional_map("ahrs")) {
    p.ahrs_kp_per_s = a->get_or("kp_per_s", d.ahrs_kp_per_s, at_least(0.0));
    p.ahrs_ki_per_s2 = a->get_or("ki_per_s2", d.ahrs_ki_per_s2, at_least(0.0));
    p.ahrs_accel_gate_mps2 =
        a->get_or("accel_gate_mps2", d.ahrs_accel_gate_mps2, greater_than(0.0));
  }
  return p;
}

FtSimParams parse_ft_params(const YamlReader& r, const FtSimParams& d) {
  FtSimParams p;
  p.force_noise_N = r.get_or("force_noise_N", d.force_noise_N, at_least(0.0));
  p.torque_noise_Nm = r.get_or("torque_noise_Nm", d.torque_noise_Nm, at_least(0.0));
  p.force_bias_N = get_array_or<3>(r, "force_bias_N", d.force_bias_N);
  p.torque_bias_Nm = get_array_or<3>(r, "torque_bias_Nm", d.torque_bias_Nm);
  return p;
}

namespace {

ThermalParams parse_thermal(const YamlReader& r, const ThermalParams& d) {
  ThermalParams t;
  t.ambient_C = r.get_or("ambient_C", d.ambient_C, in_range(-40.0, 100.0));
  t.loss_W_per_Nm2 = r.get_or("loss_W_per_Nm2", d.loss_W_per_Nm2, at_least(0.0));
  t.resistance_K_per_W = r.get_or("resistance_K_per_W", d.resistance_K_per_W, greater_than(0.0));
  t.capacitance_J_per_K = r.get_or("capacitance_J_per_K", d.capacitance_J_per_K, greater_than(0.0));
  t.error_above_C = r.get_or("error_above_C", d.error_above_C);
  return t;
}

JointPhysics parse_joint_physics(const YamlReader& r, const JointPhysics& d) {
  JointPhysics j = d;
  j.armature_kgm2 = r.get_or("armature_kgm2", d.armature_kgm2, at_least(0.0));
  j.damping_Nms_per_rad = r.get_or("damping_Nms_per_rad", d.damping_Nms_per_rad, at_least(0.0));
  j.frictionloss_Nm = r.get_or("frictionloss_Nm", d.frictionloss_Nm, at_least(0.0));
  if (auto t = r.optional_map("thermal")) j.thermal = parse_thermal(*t, d.thermal);
  return j;
}

}  // namespace

SimConfig load_sim_config(const std::string& path) {
  const YamlDocument doc = YamlDocument::from_file(path);
  const YamlReader root = doc.root();
  SimConfig c;
  c.source_path = path;

  if (auto p = root.optional_map("physics")) {
    // Below 0.1 ms nothing gains; above 2 ms the stiff joint PD of the drives is not resolved.
    c.timestep_s = p->get_or("timestep_s", c.timestep_s, in_range(1e-4, 2e-3));
    c.integrator = p->get_or("integrator", c.integrator);
    if (c.integrator != "euler" && c.integrator != "implicit") {
      throw p->error("integrator", "must be euler or implicit (got '" + c.integrator + "')");
    }
    c.solver_iterations = p->get_or("solver_iterations", c.solver_iterations, in_range(1, 1000));
    c.gravity_mps2 = get_array_or<3>(*p, "gravity_mps2", c.gravity_mps2);
  }
  if (auto k = root.optional_map("contact")) {
    c.contact.friction = get_array_or<3>(*k, "friction", c.contact.friction, at_least(0.0));
    c.contact.condim = k->get_or("condim", c.contact.condim);
    if (c.contact.condim != 1 && c.contact.condim != 3 && c.contact.condim != 4 &&
        c.contact.condim != 6) {
      throw k->error("condim", "must be 1, 3, 4 or 6");
    }
    c.contact.solref = get_array_or<2>(*k, "solref", c.contact.solref);
    c.contact.solimp = get_array_or<5>(*k, "solimp", c.contact.solimp);
    c.contact.soft_solref = get_array_or<2>(*k, "soft_solref", c.contact.soft_solref);
    c.contact.soft_solimp = get_array_or<5>(*k, "soft_solimp", c.contact.soft_solimp);
    // MuJoCo's own advice: the contact time constant should be at least two physics steps.
    for (const auto* ref : {&c.contact.solref, &c.contact.soft_solref}) {
      if ((*ref)[0] < 2.0 * c.timestep_s) {
        throw k->error(ref == &c.contact.solref ? "solref" : "soft_solref",
                       "time constant must be >= 2 physics steps (" +
                           std::to_string(2.0 * c.timestep_s) + " s)");
      }
    }
  }

  std::map<std::string, JointPhysics> actuators;
  const YamlReader acts = root.map("actuators");
  for (const std::string& name : acts.keys()) {
    JointPhysics j;
    j.actuator = name;
    actuators[name] = parse_joint_physics(acts.map(name), j);
  }
  const YamlReader joints = root.map("joints");
  for (const std::string& name : joints.keys()) {
    const YamlReader jr = joints.map(name);
    const std::string act = jr.get<std::string>("actuator");
    const auto it = actuators.find(act);
    if (it == actuators.end()) {
      throw jr.error("actuator", "unknown actuator '" + act + "' (not under actuators:)");
    }
    c.joints[name] = parse_joint_physics(jr, it->second);
  }

  if (auto d = root.optional_map("drives")) c.drive = parse_drive_params(*d, c.drive);
  if (auto i = root.optional_map("imu")) c.imu = parse_imu_params(*i, c.imu);
  if (auto f = root.optional_map("ft")) c.ft = parse_ft_params(*f, c.ft);
  if (auto g = root.optional_map("gantry")) {
    auto& p = c.gantry;
    p.stiffness_N_per_m = g->get_or("stiffness_N_per_m", p.stiffness_N_per_m, greater_than(0.0));
    p.damping_Ns_per_m = g->get_or("damping_Ns_per_m", p.damping_Ns_per_m, at_least(0.0));
    p.rot_stiffness_Nm_per_rad =
        g->get_or("rot_stiffness_Nm_per_rad", p.rot_stiffness_Nm_per_rad, at_least(0.0));
    p.rot_damping_Nms_per_rad =
        g->get_or("rot_damping_Nms_per_rad", p.rot_damping_Nms_per_rad, at_least(0.0));
    p.max_force_N = g->get_or("max_force_N", p.max_force_N, greater_than(0.0));
    p.max_torque_Nm = g->get_or("max_torque_Nm", p.max_torque_Nm, greater_than(0.0));
    p.hang_clearance_m = g->get_or("hang_clearance_m", p.hang_clearance_m, at_least(0.0));
  }
  if (auto t = root.optional_map("ground_truth")) {
    c.fall_pelvis_height_m =
        t->get_or("fall_pelvis_height_m", c.fall_pelvis_height_m, greater_than(0.0));
    c.contact_force_touchdown_N =
        t->get_or("touchdown_force_N", c.contact_force_touchdown_N, greater_than(0.0));
    c.contact_force_liftoff_N =
        t->get_or("liftoff_force_N", c.contact_force_liftoff_N, at_least(0.0));
    c.min_swing_s = t->get_or("min_swing_s", c.min_swing_s, in_range(0.0, 5.0));
    if (c.contact_force_liftoff_N >= c.contact_force_touchdown_N) {
      throw t->error("liftoff_force_N", "must be below touchdown_force_N (hysteresis)");
    }
  }
  if (auto s = root.optional_map("standing")) {
    c.standing_hold_kp = s->get_or("hold_kp_Nm_per_rad", c.standing_hold_kp, at_least(0.0));
    c.standing_hold_kd = s->get_or("hold_kd_Nm_s_per_rad", c.standing_hold_kd, at_least(0.0));
    c.standing_settle_s = s->get_or("settle_s", c.standing_settle_s, in_range(0.0, 30.0));
  }
  doc.check_unknown_keys();
  return c;
}

}  // namespace stride::sim
