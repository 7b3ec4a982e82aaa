#include "stride/sim/report.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "stride/sim/json_writer.hpp"

namespace stride::sim {

void fill_from_simulator(const Simulator& sim, ScenarioReport& r) {
  const SimSummary& s = sim.summary();
  const GroundTruthSample& t = sim.truth();
  r.error = s.diverged ? std::optional<std::string>(s.divergence) : std::nullopt;
  r.fell = s.fell;
  r.fell_at_s = s.fell ? std::optional<double>(s.fell_at_s) : std::nullopt;
  r.time_s = static_cast<double>(sim.now_ns()) * 1e-9;
  r.final_base = firmware::Pose2d{t.base_pos_m[0], t.base_pos_m[1], t.yaw_rad};
  r.min_pelvis_height_m = s.min_pelvis_height_m;
  r.max_pelvis_descent_speed_mps = s.max_pelvis_descent_speed_mps;
  r.touchdowns = s.touchdowns;
  r.drift_events = s.drift_events;
  r.gantry_catches = s.gantry_catches;
  r.gantry_released_at_s = s.gantry_released_at_s;
  r.gantry_released_by_command = s.gantry_released_by_command;
  const mjModel* m = sim.model().model();
  auto body_name = [m](int b) {
    const char* n = mj_id2name(m, mjOBJ_BODY, b);
    return std::string(n ? n : "body" + std::to_string(b));
  };
  r.non_foot_contact_bodies.clear();
  for (int b = 0; b < m->nbody && b < kMaxGroundTruthBodies; ++b) {
    if (s.non_foot_contact_bodies & (std::uint64_t{1} << b)) {
      r.non_foot_contact_bodies.push_back(body_name(b));
    }
  }
  r.first_non_foot_contact.reset();
  if (s.first_non_foot_contact_body >= 0) {
    r.first_non_foot_contact = ScenarioReport::BodyContact{body_name(s.first_non_foot_contact_body),
                                                           s.first_non_foot_contact_s};
  }
  r.physics_steps = s.physics_steps;
  r.drive_frames_received = s.drive_frames_received;
  r.drive_replies_sent = s.drive_replies_sent;
  r.sensor_frames_sent = s.sensor_frames_sent;
  r.drives.clear();
  for (std::size_t j = 0; j < sim.num_drives(); ++j) {
    const SimDrive& d = sim.drive(j);
    r.drives.push_back(ScenarioReport::DriveEnd{d.joint_config().name, d.drive_id(), d.motor_mode(),
                                                d.motor_mode_exits(), d.last_motor_mode_exit_s(),
                                                d.frames_received(), d.frames_dropped()});
  }
  r.localization_produced = sim.localization().produced();
  r.localization_outliers = sim.localization().outliers();
}

void fill_plan_errors(ScenarioReport& r) {
  if (!r.controller.planned_final_base) {
    r.final_error_m.reset();
    r.final_yaw_error_rad.reset();
    return;
  }
  const firmware::Pose2d& p = *r.controller.planned_final_base;
  r.final_error_m = std::hypot(r.final_base.x_m - p.x_m, r.final_base.y_m - p.y_m);
  r.final_yaw_error_rad = std::remainder(r.final_base.yaw_rad - p.yaw_rad, 2.0 * M_PI);
}

namespace {

void pose(JsonWriter& w, const firmware::Pose2d& p) {
  w.begin_object().key("x").value(p.x_m).key("y").value(p.y_m).key("yaw").value(p.yaw_rad);
  w.end_object();
}

}  // namespace

std::string report_to_json(const ScenarioReport& r, bool with_timing) {
  JsonWriter w;
  const firmware::ControllerReport& c = r.controller;
  w.begin_object();
  w.key("scenario").value(r.scenario);
  w.key("mode").value(r.mode);
  w.key("seed").value(r.seed);
  w.key("error").value(r.error);
  w.key("fell").value(r.fell);
  w.key("fell_at_s").value(r.fell_at_s);
  w.key("time_s").value(r.time_s);
  w.key("final_base");
  pose(w, r.final_base);
  w.key("min_pelvis_height_m").value(r.min_pelvis_height_m);
  w.key("max_pelvis_descent_speed_mps").value(r.max_pelvis_descent_speed_mps);
  w.key("steps_taken").value(c.steps_taken);
  w.key("planned_final_base");
  if (c.planned_final_base) {
    pose(w, *c.planned_final_base);
  } else {
    w.null();
  }
  w.key("final_error_m").value(r.final_error_m);
  w.key("final_yaw_error_rad").value(r.final_yaw_error_rad);
  w.key("dcm_error_rms_m").value(c.dcm_error_rms_m);
  w.key("fsm_transitions").value(c.fsm_transitions);
  w.key("step_adjustments").value(c.step_adjustments);
  w.key("corrections").value(c.corrections);
  w.key("trajectory_following");
  if (const auto& tf = c.trajectory_following) {
    w.begin_object();
    w.key("corrections_applied").value(tf->corrections_applied);
    w.key("corrections_bounded").value(tf->corrections_bounded);
    w.key("rejected").begin_object();
    w.key("no_estimate").value(tf->rejected_no_estimate);
    w.key("infeasible").value(tf->rejected_infeasible);
    w.key("inward").value(tf->rejected_inward);
    w.key("zmp_outside").value(tf->rejected_zmp);
    w.end_object();
    w.key("within_deadband").value(tf->within_deadband);
    w.key("estimates").begin_object();
    w.key("accepted").value(tf->estimates_accepted);
    w.key("slip_accepted").value(tf->estimates_slip_accepted);
    w.key("outlier").value(tf->estimates_outlier);
    w.key("stale").value(tf->estimates_stale);
    w.key("not_finite").value(tf->estimates_not_finite);
    w.key("bad_covariance").value(tf->estimates_bad_covariance);
    w.end_object();
    w.key("last").begin_object();
    w.key("t_s").value(tf->last_t_s);
    w.key("error");
    pose(w, tf->last_error);
    w.key("applied");
    pose(w, tf->last_applied);
    w.key("bounded").value(tf->last_bounded);
    w.key("outcome").value(tf->last_outcome);
    w.end_object();
    w.end_object();
  } else {
    w.null();
  }
  w.key("faults").value(c.faults);
  if (with_timing) {
    w.key("cycle_time_us");
    if (r.cycle_time_us) {
      w.begin_object()
          .key("p50")
          .value(r.cycle_time_us->p50)
          .key("p99")
          .value(r.cycle_time_us->p99)
          .key("max")
          .value(r.cycle_time_us->max)
          .end_object();
    } else {
      w.null();
    }
    w.key("deadline_misses").value(r.deadline_misses);
    w.key("wall_time_s").value(r.wall_time_s);
    w.key("real_time_factor").value(r.real_time_factor);
    w.key("long_periods").begin_array();
    for (const auto& b : r.long_periods) {
      w.begin_object().key("start_monotonic_s").value(b.start_s);
      w.key("end_monotonic_s").value(b.end_s).end_object();
    }
    w.end_array();
    w.key("long_periods_unlisted").value(r.long_periods_unlisted);
  }
  w.key("touchdowns").value(r.touchdowns);
  w.key("drift_events").value(r.drift_events);
  w.key("gantry_catches").value(r.gantry_catches);
  w.key("gantry_released_at_s").value(r.gantry_released_at_s);
  w.key("gantry_released_by_command").value(r.gantry_released_by_command);
  w.key("non_foot_contact_bodies").begin_array();
  for (const auto& b : r.non_foot_contact_bodies) w.value(b);
  w.end_array();
  w.key("first_non_foot_contact");
  if (r.first_non_foot_contact) {
    w.begin_object()
        .key("body")
        .value(r.first_non_foot_contact->body)
        .key("t_s")
        .value(r.first_non_foot_contact->t_s)
        .end_object();
  } else {
    w.null();
  }
  w.key("walk_command_delivered").value(r.walk_command_delivered);
  w.key("walk_command_rejected").value(r.walk_command_rejected);
  w.key("localization").begin_object();
  w.key("produced").value(r.localization_produced);
  w.key("delivered").value(r.localization_delivered);
  w.key("rejected").value(r.localization_rejected);
  w.key("outliers").value(r.localization_outliers);
  w.key("first_rejection").value(r.localization_first_rejection);
  w.end_object();
  w.key("bus").begin_object();
  w.key("physics_steps").value(r.physics_steps);
  w.key("drive_frames_received").value(r.drive_frames_received);
  w.key("drive_replies_sent").value(r.drive_replies_sent);
  w.key("sensor_frames_sent").value(r.sensor_frames_sent);
  w.end_object();
  w.key("drives").begin_array();
  for (const auto& d : r.drives) {
    w.begin_object()
        .key("name")
        .value(d.name)
        .key("id")
        .value(static_cast<std::uint64_t>(d.id))
        .key("motor_mode")
        .value(d.motor_mode)
        .key("motor_mode_exits")
        .value(d.motor_mode_exits)
        .key("last_motor_mode_exit_s")
        .value(d.last_motor_mode_exit_s)
        .key("frames_received")
        .value(d.frames_received)
        .key("frames_dropped")
        .value(d.frames_dropped)
        .end_object();
  }
  w.end_array();
  w.key("ground_truth_csv").value(r.ground_truth_csv);
  w.end_object();
  return w.str();
}

void write_report(const std::string& path, const ScenarioReport& r) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write report '" + path + "'");
  out << report_to_json(r);
  if (!out) throw std::runtime_error("error writing report '" + path + "'");
}

std::string ground_truth_csv_path(const std::string& report_path) {
  std::string base = report_path;
  const std::string ext = ".json";
  if (base.size() > ext.size() && base.compare(base.size() - ext.size(), ext.size(), ext) == 0) {
    base.resize(base.size() - ext.size());
  }
  return base + ".ground_truth.csv";
}

}  // namespace stride::sim
