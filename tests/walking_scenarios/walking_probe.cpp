// Developer tool: runs a scenario in lockstep with the walking controller and writes a CSV of
// the ground truth next to what the controller believes and commands, one row per control
// period (or every --every periods). For tuning; the tests judge by the report.
//
//   walking_probe SCENARIO.yaml OUT.csv [--every N] [key=value ...]
// key=value overrides a few control parameters for quick experiments (see apply()).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/report.hpp"

namespace {

// Overrides of the control config by name, for tuning runs.
bool apply(stride::firmware::ControlConfig& c, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  auto& w = c.walking;
  // stance.kp.3=500: one gain of one leg role (0 hip yaw .. 5 ankle roll).
  if (k.size() > 9 && (k.rfind("stance.", 0) == 0 || k.rfind("swing.", 0) == 0)) {
    auto& g = k[1] == 't' ? w.stance_gains : w.swing_gains;
    const std::string rest = k.substr(k.find('.') + 1);
    const int role = std::atoi(rest.c_str() + 3);
    if (role < 0 || role > 5) return false;
    (rest.rfind("kp", 0) == 0 ? g.kp_Nm_per_rad : g.kd_Nm_s_per_rad)[role] = v;
    return true;
  }
  if (k == "kp")
    w.stabilizer.kp_per_s = v;
  else if (k == "ki")
    w.stabilizer.ki_per_s2 = v;
  else if (k == "ankle_D")
    w.admittance.roll_damping_Nms_per_rad = w.admittance.pitch_damping_Nms_per_rad = v;
  else if (k == "ankle_max")
    w.admittance.max_ankle_offset_rad = v;
  else if (k == "com_gain")
    w.admittance.com_gain_per_s = v;
  else if (k == "zc")
    w.com_height_m = v;
  else if (k == "fc")
    w.estimator.com_velocity_cutoff_hz = v;
  else if (k == "stance_kp")
    for (auto& x : w.stance_gains.kp_Nm_per_rad) x *= v;
  else if (k == "stance_kd")
    for (auto& x : w.stance_gains.kd_Nm_s_per_rad) x *= v;
  else if (k == "swing_kp")
    for (auto& x : w.swing_gains.kp_Nm_per_rad) x *= v;
  else if (k == "step_h")
    w.swing.step_height_m = v;
  else if (k == "lower_h")
    w.swing.lowering_height_m = v;
  else if (k == "recentre")
    w.standing_recentre_s = v;
  else if (k == "inward")
    w.planner.cop_inward_shift_m = v;
  else if (k == "pull")
    w.com_command_pull_s = v;
  else if (k == "yaw_tau")
    w.estimator.yaw_anchor_time_s = v;
  else if (k == "newest")
    w.estimator.prefer_newest_anchor = v != 0.0;
  else if (k == "att_kp")
    w.pelvis_attitude_kp = v;
  else if (k == "att_ki")
    w.pelvis_attitude_ki_per_s = v;
  else if (k == "inertia_ff")
    w.swing_inertia_feed_forward = v != 0.0;
  else if (k == "adj")
    w.step_adjustment.enabled = v != 0.0;
  else if (k == "deadband")
    w.step_adjustment.deadband_m = v;
  else if (k == "margin")
    w.stabilizer.support_margin_m = v;
  else
    return false;
  return true;
}

double yaw_of(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: walking_probe SCENARIO.yaml OUT.csv [--every N]\n");
    return 2;
  }
  int every = 1;
  int first_kv = 3;
  if (argc >= 5 && std::string(argv[3]) == "--every") {
    every = std::max(1, std::atoi(argv[4]));
    first_kv = 5;
  }
  try {
    using namespace stride;
    sim::Scenario scenario = sim::load_scenario(argv[1]);
    if (const char* seed = std::getenv("PROBE_SEED"))
      scenario.seed = std::strtoull(seed, nullptr, 10);
    const firmware::RobotConfig robot = firmware::load_robot_config(scenario.robot_config_path);
    firmware::ControlConfig control = robot.control.value_or(firmware::ControlConfig{});
    for (int i = first_kv; i < argc; ++i) {
      if (!apply(control, argv[i]))
        throw std::runtime_error(std::string("bad override ") + argv[i]);
    }
    firmware::PostureHoldConfig startup = firmware::posture_hold_config(robot);
    if (scenario.start == sim::StartMode::kStanding) startup.ramp_time_s = 0.0;
    auto adapter = std::make_unique<firmware::WalkingControllerAdapter>(robot, control, startup);
    sim::LockstepRunner runner(scenario, robot, *adapter, adapter.get());
    std::FILE* f = std::fopen(argv[2], "w");
    if (!f) throw std::runtime_error("cannot write the CSV");
    std::fprintf(
        f,
        "t,mode,state,gt_x,gt_y,gt_z,gt_yaw,gt_roll,gt_pitch,gt_cx,gt_cy,gt_cz,gt_xi_x,"
        "gt_xi_y,gt_lc,gt_rc,gt_lfz,gt_rfz,est_x,est_y,est_z,est_yaw,est_cx,est_cy,est_cz,"
        "est_xi_x,est_xi_y,est_lc,est_rc,est_lfz,est_rfz,est_zmp_x,est_zmp_y,ref_xi_x,"
        "ref_xi_y,ref_cop_x,ref_cop_y,zmp_des_x,zmp_des_y,cmd_cx,cmd_cy,cmd_cz,tilt,"
        "gt_lsx,gt_lsy,gt_rsx,gt_rsy,est_lsx,est_lsy,est_rsx,est_rsy,gt_lsz,gt_rsz,cmd_lsx,cmd_lsz,"
        "cmd_rsx,cmd_rsz,est_lsz,est_rsz,est_roll,est_pitch,gt_lyaw,gt_ryaw,est_lyaw,est_ryaw,yaw_"
        "corr,l_anch,l_settled,r_anch,r_settled,l_w,r_w,"
        "vpx,vpy,l_anchor_yaw,r_anchor_yaw\n");
    long k = 0;
    while (runner.step()) {
      if (k++ % every != 0) continue;
      const sim::GroundTruthSample& g = runner.simulator().truth();
      const control::WalkingController& w = adapter->walking();
      const control::EstimatedState& e = w.estimate();
      const control::WalkingOutput& o = w.output();
      const auto& T = e.world_T_pelvis;
      std::fprintf(
          f,
          "%.4f,%d,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%d,%.2f,%.2f,"
          "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%d,%.2f,%.2f,%.5f,%.5f,%.5f,%.5f,"
          "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
          "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
          "%.5f,%d,%d,%d,%d,%.3f,%.3f,%.4f,%.4f,%.5f,%.5f\n",
          g.t_s, static_cast<int>(adapter->mode()), static_cast<int>(w.state()), g.base_pos_m[0],
          g.base_pos_m[1], g.base_pos_m[2], g.yaw_rad, g.roll_rad, g.pitch_rad, g.com_m[0],
          g.com_m[1], g.com_m[2], g.dcm_m[0], g.dcm_m[1], g.left.in_contact, g.right.in_contact,
          g.left.contact_force_N[2], g.right.contact_force_N[2], T.translation().x(),
          T.translation().y(), T.translation().z(), e.base_pose().yaw_rad, e.com_m.x(), e.com_m.y(),
          e.com_m.z(), e.dcm_m.x(), e.dcm_m.y(), e.feet[0].contact(), e.feet[1].contact(),
          e.feet[0].wrench.fz_N, e.feet[1].wrench.fz_N, e.zmp_m.x(), e.zmp_m.y(),
          o.reference.xi_m.x(), o.reference.xi_m.y(), o.reference.cop_m.x(), o.reference.cop_m.y(),
          o.stabilizer.zmp_m.x(), o.stabilizer.zmp_m.y(), o.com_command_m.x(), o.com_command_m.y(),
          o.com_command_m.z(), e.tilt_rad, g.left.sole_pos_m[0], g.left.sole_pos_m[1],
          g.right.sole_pos_m[0], g.right.sole_pos_m[1], e.feet[0].world_T_sole.translation().x(),
          e.feet[0].world_T_sole.translation().y(), e.feet[1].world_T_sole.translation().x(),
          e.feet[1].world_T_sole.translation().y(), g.left.sole_pos_m[2], g.right.sole_pos_m[2],
          w.target().world_T_sole[0].translation().x(),
          w.target().world_T_sole[0].translation().z(),
          w.target().world_T_sole[1].translation().x(),
          w.target().world_T_sole[1].translation().z(), e.feet[0].world_T_sole.translation().z(),
          e.feet[1].world_T_sole.translation().z(), std::atan2(T.linear()(2, 1), T.linear()(2, 2)),
          -std::asin(T.linear()(2, 0)), g.left.yaw_rad, g.right.yaw_rad,
          yaw_of(e.feet[0].world_T_sole), yaw_of(e.feet[1].world_T_sole), e.yaw_correction_rad,
          e.feet[0].anchored, e.feet[0].settled, e.feet[1].anchored, e.feet[1].settled,
          e.feet[0].weight, e.feet[1].weight, e.pelvis_velocity_mps.x(), e.pelvis_velocity_mps.y(),
          e.feet[0].anchor.yaw_rad, e.feet[1].anchor.yaw_rad);
    }
    std::fclose(f);
    const sim::ScenarioReport r = runner.report();
    std::printf("%s\n", sim::report_to_json(r).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "walking_probe: %s\n", e.what());
    return 1;
  }
}
