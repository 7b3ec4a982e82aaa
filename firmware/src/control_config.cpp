#include "stride/firmware/control_config.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <string>

#include "stride/firmware/config.hpp"

namespace stride::firmware {
namespace {

// Leg joint roles in LegGains order; a role applies to "l_<role>" and "r_<role>".
constexpr std::array<const char*, 6> kRoles = {"hip_yaw", "hip_roll",    "hip_pitch",
                                               "knee",    "ankle_pitch", "ankle_roll"};

const JointConfig* find_joint(const std::vector<JointConfig>& joints, const std::string& name) {
  for (const JointConfig& j : joints) {
    if (j.name == name) return &j;
  }
  return nullptr;
}

control::LegGains parse_leg_gains(const YamlReader& r, const std::vector<JointConfig>& joints) {
  control::LegGains g;
  for (std::size_t k = 0; k < kRoles.size(); ++k) {
    const YamlReader role = r.map(kRoles[k]);
    // The drive clamps gains into its MIT range: a configured gain it cannot honour is an error.
    double kp_max = 1e9, kd_max = 1e9;
    for (const char* side : {"l_", "r_"}) {
      if (const JointConfig* j = find_joint(joints, std::string(side) + kRoles[k])) {
        kp_max = std::min(kp_max, j->ranges.kp_max);
        kd_max = std::min(kd_max, j->ranges.kd_max);
      }
    }
    g.kp_Nm_per_rad[k] = role.get<double>("kp", in_range(0.0, kp_max));
    g.kd_Nm_s_per_rad[k] = role.get<double>("kd", in_range(0.0, kd_max));
  }
  return g;
}

}  // namespace

ControlConfig parse_control_config(const YamlReader& r, const std::vector<JointConfig>& joints) {
  ControlConfig c;
  control::WalkingControllerParams& w = c.walking;
  const auto positive = greater_than(0.0);
  const auto non_negative = at_least(0.0);

  w.com_height_m = r.get<double>("com_height_m", in_range(0.2, 1.5));
  c.startup_blend_s = r.get_or<double>("startup_blend_s", c.startup_blend_s, in_range(0.01, 10.0));
  // Every drive gets this kd when the controller damps: it must be > 0 (kp is 0) and within what
  // every drive honours (each clamps silently otherwise).
  Bounds<double> damping{0.0, std::numeric_limits<double>::infinity(), true, false};
  for (const JointConfig& j : joints) {
    damping.min = std::max(*damping.min, j.ranges.kd_min);
    damping.max = std::min(*damping.max, j.ranges.kd_max);
  }
  damping.min_exclusive = *damping.min <= 0.0;  // a drive's own kd_min > 0 is a value it takes
  c.damping_kd_Nm_s_per_rad =
      r.get_or<double>("damping_kd_Nm_s_per_rad", c.damping_kd_Nm_s_per_rad, damping);
  // The default is not checked by get_or: a drive that cannot take it must be told another.
  if (!r.has("damping_kd_Nm_s_per_rad") && !damping.contains(c.damping_kd_Nm_s_per_rad)) {
    throw r.error("damping_kd_Nm_s_per_rad",
                  "the default " + yaml_detail::format_number(c.damping_kd_Nm_s_per_rad) +
                      " N m s/rad is outside the drives' kd range: set it");
  }
  c.open_velocity_horizon_s =
      r.get_or<double>("open_velocity_horizon_s", c.open_velocity_horizon_s, in_range(0.5, 30.0));
  w.standing_recentre_s =
      r.get_or<double>("standing_recentre_s", w.standing_recentre_s, in_range(0.1, 10.0));
  w.gain_blend_s = r.get_or<double>("gain_blend_s", w.gain_blend_s, in_range(0.001, 1.0));
  w.touchdown_blend_s =
      r.get_or<double>("touchdown_blend_s", w.touchdown_blend_s, in_range(0.001, 1.0));
  w.joint_limit_margin_rad =
      r.get_or<double>("joint_limit_margin_rad", w.joint_limit_margin_rad, in_range(0.0, 0.2));

  {
    const YamlReader g = r.map("gait");
    const double step = g.get<double>("step_duration_s", in_range(0.2, 10.0));
    const double ds = g.get<double>("double_support_s", in_range(0.0, 5.0));
    if (!(ds < step)) {
      throw g.error("double_support_s", "must be shorter than step_duration_s (got " +
                                            yaml_detail::format_number(ds) + ")");
    }
    w.gait.default_timing = {ds, step - ds};
    w.gait.nominal_width_m =
        g.get_or<double>("nominal_width_m", w.gait.nominal_width_m, in_range(0.05, 0.6));
    w.gait.planning_fraction =
        g.get_or<double>("planning_fraction", w.gait.planning_fraction, in_range(0.1, 1.0));
    w.swing.step_height_m = g.get<double>("step_height_m", in_range(0.0, 0.3));
    w.planner.initial_transfer_s =
        g.get_or<double>("initial_transfer_s", w.planner.initial_transfer_s, in_range(0.05, 5.0));
    w.planner.final_transfer_s =
        g.get_or<double>("final_transfer_s", w.planner.final_transfer_s, in_range(0.05, 5.0));
    const std::string path = g.get_or<std::string>("goal_path", "turn_walk_turn");
    if (path == "turn_walk_turn") {
      c.goal_path = control::GoalPath::kTurnWalkTurn;
    } else if (path == "direct") {
      c.goal_path = control::GoalPath::kDirect;
    } else {
      throw g.error("goal_path", "must be turn_walk_turn or direct (got '" + path + "')");
    }
  }
  if (auto t = r.optional_map("toe_off")) {
    control::ToeOffParams& p = w.toe_off;
    p.enabled = t->get_or<bool>("enabled", p.enabled);
    // Below joint_limit_margin_rad the commands would be clamped before toe-off is asked for.
    p.limit_margin_rad = t->get_or<double>("limit_margin_rad", p.limit_margin_rad,
                                           in_range(w.joint_limit_margin_rad, 0.3));
    p.max_pitch_rad = t->get_or<double>("max_pitch_rad", p.max_pitch_rad, in_range(0.01, 1.0));
    p.release_s = t->get_or<double>("release_s", p.release_s, in_range(0.01, 1.0));
    if (!(p.release_s < 0.5 * w.gait.default_timing.single_support_s)) {
      throw t->error("release_s", "must be shorter than half the single support (got " +
                                      yaml_detail::format_number(p.release_s) + ")");
    }
  }
  if (auto a = r.optional_map("step_adjustment")) {
    control::StepAdjustmentParams& p = w.step_adjustment;
    p.enabled = a->get_or<bool>("enabled", p.enabled);
    p.deadband_m = a->get_or<double>("deadband_m", p.deadband_m, in_range(0.0, 0.5));
    p.gain = a->get_or<double>("gain", p.gain, in_range(0.0, 10.0));
    p.min_radius_m = a->get_or<double>("min_radius_m", p.min_radius_m, in_range(0.01, 1.0));
    p.max_radius_m = a->get_or<double>("max_radius_m", p.max_radius_m, in_range(0.01, 2.0));
    if (!(p.max_radius_m > p.min_radius_m)) {
      throw a->error("max_radius_m", "must be larger than min_radius_m (got " +
                                         yaml_detail::format_number(p.max_radius_m) + ")");
    }
    p.half_angle_rad = a->get_or<double>("half_angle_rad", p.half_angle_rad, in_range(0.1, 3.0));
  }
  // COMAN balance recovery (issue 7): compliant attitude (A3), disturbance and S1/S2 (A1),
  // one or two steps (A2).
  if (auto a = r.optional_map("attitude_compliance")) {
    control::AttitudeComplianceParams& p = w.attitude_compliance;
    p.mu = a->get_or<double>("mu", p.mu, in_range(0.0, 0.95));
    p.filter_s = a->get_or<double>("filter_s", p.filter_s, in_range(0.0, 1.0));
  }
  if (auto a = r.optional_map("disturbance")) {
    control::DisturbanceParams& p = w.disturbance;
    p.enabled = a->get_or<bool>("enabled", p.enabled);
    p.k_s = a->get_or<double>("k_s", p.k_s, in_range(0.0, 1.0));
    p.d_max_m = a->get_or<double>("d_max_m", p.d_max_m, in_range(0.001, 0.2));
    p.t_wait_s = a->get_or<double>("t_wait_s", p.t_wait_s, in_range(0.0, 2.0));
  }
  if (auto a = r.optional_map("stepping_strategy")) {
    control::SteppingStrategyParams& p = w.stepping_strategy;
    p.beta_rad = a->get_or<double>("beta_rad", p.beta_rad, in_range(0.05, 1.5));
    p.l_min_m = a->get_or<double>("l_min_m", p.l_min_m, in_range(0.05, 1.0));
    p.l_max_m = a->get_or<double>("l_max_m", p.l_max_m, in_range(0.05, 1.0));
    if (!(p.l_max_m > p.l_min_m)) {
      throw a->error("l_max_m", "must be larger than l_min_m (got " +
                                    yaml_detail::format_number(p.l_max_m) + ")");
    }
    p.lambda = a->get_or<double>("lambda", p.lambda, in_range(1.0, 10000.0));
    p.delta_m = a->get_or<double>("delta_m", p.delta_m, in_range(0.0, 1.0));
    p.single_step_s = a->get_or<double>("single_step_s", p.single_step_s, in_range(0.2, 5.0));
    p.two_step_s = a->get_or<double>("two_step_s", p.two_step_s, in_range(0.4, 5.0));
    p.double_support_fraction = a->get_or<double>("double_support_fraction",
                                                  p.double_support_fraction, in_range(0.05, 0.9));
    p.two_steps_enabled = a->get_or<bool>("two_steps_enabled", p.two_steps_enabled);
  }
  if (auto p = r.optional_map("planner")) {
    w.planner.cop_inward_shift_m =
        p->get_or<double>("cop_inward_shift_m", w.planner.cop_inward_shift_m, in_range(0.0, 0.05));
  }
  if (auto s = r.optional_map("swing")) {
    w.swing.apex_fraction =
        s->get_or<double>("apex_fraction", w.swing.apex_fraction, in_range(0.1, 0.9));
    w.swing.lowering_height_m =
        s->get_or<double>("lowering_height_m", w.swing.lowering_height_m, in_range(0.0, 0.1));
    w.swing.lowering_speed_mps =
        s->get_or<double>("lowering_speed_mps", w.swing.lowering_speed_mps, in_range(0.01, 2.0));
    w.swing.max_overtravel_m =
        s->get_or<double>("max_overtravel_m", w.swing.max_overtravel_m, in_range(0.0, 0.1));
  }
  {
    const YamlReader s = r.map("stabilizer");
    w.stabilizer.kp_per_s = s.get<double>("kp_per_s", in_range(0.0, 50.0));
    w.stabilizer.ki_per_s2 = s.get<double>("ki_per_s2", in_range(0.0, 50.0));
    w.stabilizer.integral_limit_m_s =
        s.get_or<double>("integral_limit_m_s", w.stabilizer.integral_limit_m_s, in_range(0.0, 1.0));
    w.stabilizer.integral_leak_time_s =
        s.get_or<double>("integral_leak_time_s", w.stabilizer.integral_leak_time_s, non_negative);
    w.stabilizer.support_margin_m =
        s.get_or<double>("support_margin_m", w.stabilizer.support_margin_m, in_range(0.0, 0.05));
  }
  if (auto a = r.optional_map("admittance")) {
    control::CopAdmittanceParams& p = w.admittance;
    p.roll_damping_Nms_per_rad =
        a->get_or<double>("roll_damping_Nms_per_rad", p.roll_damping_Nms_per_rad, positive);
    p.pitch_damping_Nms_per_rad =
        a->get_or<double>("pitch_damping_Nms_per_rad", p.pitch_damping_Nms_per_rad, positive);
    p.ankle_leak_time_s = a->get_or<double>("ankle_leak_time_s", p.ankle_leak_time_s, positive);
    p.max_ankle_offset_rad =
        a->get_or<double>("max_ankle_offset_rad", p.max_ankle_offset_rad, in_range(0.0, 0.5));
    p.min_loaded_force_N =
        a->get_or<double>("min_loaded_force_N", p.min_loaded_force_N, above_up_to(0.0, 10'000.0));
    p.com_gain_per_s = a->get_or<double>("com_gain_per_s", p.com_gain_per_s, non_negative);
    p.com_leak_time_s = a->get_or<double>("com_leak_time_s", p.com_leak_time_s, positive);
    p.max_com_offset_m =
        a->get_or<double>("max_com_offset_m", p.max_com_offset_m, in_range(0.0, 0.2));
  }
  if (auto o = r.optional_map("com_offset")) {
    control::ComOffsetParams& p = c.com_offset;
    p.time_constant_s = o->get_or<double>("time_constant_s", p.time_constant_s, positive);
    p.still_speed_max_mps =
        o->get_or<double>("still_speed_max_mps", p.still_speed_max_mps, positive);
    p.offset_max_m = o->get_or<double>("offset_max_m", p.offset_max_m, in_range(0.0, 0.2));
  }
  if (auto o = r.optional_map("weight_support")) {
    control::WeightSupportParams& p = c.weight_support;
    p.contact_min_N = o->get_or<double>("contact_min_N", p.contact_min_N, in_range(1.0, 1000.0));
    p.contact_touch_N =
        o->get_or<double>("contact_touch_N", p.contact_touch_N, in_range(0.0, p.contact_min_N));
    p.com_velocity_gain =
        o->get_or<double>("com_velocity_gain", p.com_velocity_gain, in_range(0.0, 2.0));
    p.contact_height_tol_m =
        o->get_or<double>("contact_height_tol_m", p.contact_height_tol_m, in_range(0.001, 0.1));
    p.friction_coefficient =
        o->get_or<double>("friction_coefficient", p.friction_coefficient, in_range(0.05, 2.0));
  }
  if (auto e = r.optional_map("estimator")) {
    control::FootWrenchParams& f = w.estimator.contact;
    f.contact_on_N = e->get_or<double>("contact_on_N", f.contact_on_N, positive);
    f.contact_off_N = e->get_or<double>("contact_off_N", f.contact_off_N, positive);
    if (!(f.contact_off_N < f.contact_on_N)) {
      throw e->error("contact_off_N", "must be < contact_on_N (got " +
                                          yaml_detail::format_number(f.contact_off_N) + ")");
    }
    w.estimator.com_velocity_cutoff_hz = e->get_or<double>(
        "com_velocity_cutoff_hz", w.estimator.com_velocity_cutoff_hz, non_negative);
    w.fsm.touchdown_force_N =
        e->get_or<double>("touchdown_force_N", w.fsm.touchdown_force_N, positive);
  }
  {
    const YamlReader f = r.map("fall");
    w.fall.max_tilt_rad = f.get<double>("max_tilt_rad", in_range(0.05, 1.5));
    w.fall.max_dcm_distance_m = f.get<double>("max_dcm_distance_m", in_range(0.01, 2.0));
    w.fall.min_duration_s =
        f.get_or<double>("min_duration_s", w.fall.min_duration_s, in_range(0.0, 1.0));
  }
  if (auto f = r.optional_map("trajectory_following")) {
    // Moulard et al. (BioRob 2012) Algorithm 1 from a localization estimate (issue 8).
    w.localization_frame = f->get_or<std::string>("frame", w.localization_frame);
    if (w.localization_frame.empty()) throw f->error("frame", "must name a frame of the model");
    control::TrajectoryCorrectionParams& c = w.correction;
    c.enabled = f->get_or<bool>("enabled", c.enabled);
    if (auto b = f->optional_map("bound")) {
      c.bound.forward_m = b->get_or<double>("forward_m", c.bound.forward_m, in_range(0.0, 0.2));
      c.bound.lateral_m = b->get_or<double>("lateral_m", c.bound.lateral_m, in_range(0.0, 0.2));
      c.bound.yaw_rad = b->get_or<double>("yaw_rad", c.bound.yaw_rad, in_range(0.0, 0.5));
    }
    c.target_samples = f->get_or<int>("target_samples", c.target_samples);
    if (c.target_samples < 1 || c.target_samples > 64) {
      throw f->error("target_samples",
                     "must be in [1, 64] (got " + std::to_string(c.target_samples) + ")");
    }
    c.decide_lead_s = f->get_or<double>("decide_lead_s", c.decide_lead_s, in_range(0.0, 1.0));
    c.window_max_s = f->get_or<double>("window_max_s", c.window_max_s, in_range(0.01, 10.0));
    c.deadband_m = f->get_or<double>("deadband_m", c.deadband_m, in_range(0.0, 0.05));
    c.deadband_rad = f->get_or<double>("deadband_rad", c.deadband_rad, in_range(0.0, 0.05));
    c.zmp_margin_m = f->get_or<double>("zmp_margin_m", c.zmp_margin_m, in_range(0.0, 0.05));
    c.com_cubic = f->get_or<bool>("com_cubic", c.com_cubic);
    c.com_min_window_s =
        f->get_or<double>("com_min_window_s", c.com_min_window_s, in_range(0.05, 3.0));
    c.zmp_halvings = f->get_or<int>("zmp_halvings", c.zmp_halvings);
    if (c.zmp_halvings < 0 || c.zmp_halvings > 8) {
      throw f->error("zmp_halvings",
                     "must be in [0, 8] (got " + std::to_string(c.zmp_halvings) + ")");
    }
    c.drift_gain = f->get_or<double>("drift_gain", c.drift_gain, in_range(0.0, 1.0));
    c.pool_s = f->get_or<double>("pool_s", c.pool_s, in_range(0.0, 10.0));
    c.final_max_corrections = f->get_or<int>("final_max_corrections", c.final_max_corrections);
    if (c.final_max_corrections < 0 || c.final_max_corrections > 10) {
      throw f->error("final_max_corrections",
                     "must be in [0, 10] (got " + std::to_string(c.final_max_corrections) + ")");
    }
    c.final_settle_s = f->get_or<double>("final_settle_s", c.final_settle_s, in_range(0.0, 10.0));
    c.final_pool_s = f->get_or<double>("final_pool_s", c.final_pool_s, in_range(0.01, 3.0));
    c.final_threshold_m =
        f->get_or<double>("final_threshold_m", c.final_threshold_m, in_range(0.0, 0.05));
    c.final_threshold_rad =
        f->get_or<double>("final_threshold_rad", c.final_threshold_rad, in_range(0.0, 0.05));
    if (auto g = f->optional_map("gate")) {
      control::LocalizationGateParams& p = w.localization;
      p.max_age_s = g->get_or<double>("max_age_s", p.max_age_s, in_range(0.001, 1.0));
      p.chi2_gate = g->get_or<double>("chi2_gate", p.chi2_gate, positive);
      p.prior_m = g->get_or<double>("prior_m", p.prior_m, positive);
      p.prior_rad = g->get_or<double>("prior_rad", p.prior_rad, positive);
      p.slip_accept_s = g->get_or<double>("slip_accept_s", p.slip_accept_s, in_range(0.01, 10.0));
      p.slip_min_samples = g->get_or<int>("slip_min_samples", p.slip_min_samples);
      if (p.slip_min_samples < 1) {
        throw g->error("slip_min_samples",
                       "must be >= 1 (got " + std::to_string(p.slip_min_samples) + ")");
      }
      p.filter_gain = g->get_or<double>("filter_gain", p.filter_gain, in_range(0.01, 1.0));
    }
  }
  if (auto l = r.optional_map("stepping_limits")) {
    control::SteppingLimitsParams& p = w.limits;
    p.max_forward_m = l->get_or<double>("max_forward_m", p.max_forward_m, positive);
    p.max_backward_m = l->get_or<double>("max_backward_m", p.max_backward_m, non_negative);
    p.max_width_m = l->get_or<double>("max_width_m", p.max_width_m, positive);
    p.min_width_m = l->get_or<double>("min_width_m", p.min_width_m, non_negative);
    p.max_turn_outward_rad =
        l->get_or<double>("max_turn_outward_rad", p.max_turn_outward_rad, non_negative);
    p.max_turn_inward_rad =
        l->get_or<double>("max_turn_inward_rad", p.max_turn_inward_rad, non_negative);
    p.foot_length_m = l->get_or<double>("foot_length_m", p.foot_length_m, positive);
    p.foot_width_m = l->get_or<double>("foot_width_m", p.foot_width_m, positive);
    p.collision_margin_m =
        l->get_or<double>("collision_margin_m", p.collision_margin_m, non_negative);
    p.min_single_support_s =
        l->get_or<double>("min_single_support_s", p.min_single_support_s, non_negative);
    if (const char* e = control::validate(p); e[0] != '\0') throw l->error(e);
  }
  {
    const YamlReader g = r.map("gains");
    w.stance_gains = parse_leg_gains(g.map("stance"), joints);
    w.swing_gains = parse_leg_gains(g.map("swing"), joints);
  }
  if (const char* e = control::validate(w); e[0] != '\0') throw r.error(e);
  return c;
}

}  // namespace stride::firmware
