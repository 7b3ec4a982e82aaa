#include "stride/sim/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim_config_parse.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "yaml_util.hpp"

#ifndef STRIDE_ROBOTS_DIR
#error "STRIDE_ROBOTS_DIR must be defined by the build"
#endif

namespace stride::sim {

using firmware::at_least;
using firmware::greater_than;
using firmware::in_range;
using firmware::YamlDocument;
using firmware::YamlReader;
using yaml_util::get_array;
using yaml_util::get_array_or;

std::string default_robot_config_path() {
  return std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.yaml";
}

namespace {

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

// When something happens during the run. One that would happen at or after the end never does,
// and a scenario that asks for it is a mistake (a typo, a copied value), not a no-op.
double event_time(const YamlReader& r, std::string_view key, double run_s) {
  const double t = r.get<double>(key, at_least(0.0));
  if (t >= run_s) {
    throw r.error(key, seconds_text(t) + " s is at or after the end of the run (duration_s " +
                           seconds_text(run_s) + ")");
  }
  return t;
}

// How long something lasts: > 0 and no longer than the run (it may still reach past the end,
// where the simulator cuts it off), so that start + duration stays a small finite time.
double event_duration(const YamlReader& r, std::string_view key, double run_s) {
  const double d = r.get<double>(key, greater_than(0.0));
  if (d > run_s) {
    throw r.error(key, seconds_text(d) + " s is longer than the run (duration_s " +
                           seconds_text(run_s) + ")");
  }
  return d;
}

firmware::Side parse_side(const YamlReader& r, std::string_view key) {
  const std::string s = r.get<std::string>(key);
  if (s == "left" || s == "l") return firmware::Side::kLeft;
  if (s == "right" || s == "r") return firmware::Side::kRight;
  throw r.error(key, "must be left or right (got '" + s + "')");
}

void parse_walk(const YamlReader& r, double run_s, WalkSpec& w) {
  int kinds = 0;
  if (auto fs = r.optional_seq("footsteps")) {
    ++kinds;
    w.kind = WalkSpec::Kind::kFootsteps;
    if (fs->size() == 0) throw r.error("footsteps", "must list at least one step");
    if (fs->size() > firmware::kMaxPlanSteps) {
      throw r.error("footsteps", "at most " + std::to_string(firmware::kMaxPlanSteps) + " steps");
    }
    for (std::size_t i = 0; i < fs->size(); ++i) {
      const YamlReader s = fs->at(i);
      firmware::Footstep f;
      f.side = parse_side(s, "side");
      f.world_sole.x_m = s.get<double>("x");
      f.world_sole.y_m = s.get<double>("y");
      f.world_sole.yaw_rad = s.get_or("yaw", 0.0, in_range(-M_PI, M_PI));
      w.footsteps.push_back(f);
    }
  }
  if (auto v = r.optional_map("velocity")) {
    ++kinds;
    w.kind = WalkSpec::Kind::kVelocity;
    w.velocity.vx_mps = v->get_or("vx", 0.0, in_range(-1.0, 1.0));
    w.velocity.vy_mps = v->get_or("vy", 0.0, in_range(-1.0, 1.0));
    w.velocity.wz_radps = v->get_or("wz", 0.0, in_range(-2.0, 2.0));
    w.velocity.duration_s = v->get<double>("duration_s", greater_than(0.0));
  }
  if (auto g = r.optional_map("goal")) {
    ++kinds;
    w.kind = WalkSpec::Kind::kGoal;
    w.goal.x_m = g->get<double>("x");
    w.goal.y_m = g->get<double>("y");
    w.goal.yaw_rad = g->get_or("yaw", 0.0, in_range(-M_PI, M_PI));
  }
  if (kinds != 1) {
    throw r.error("needs exactly one of footsteps, velocity or goal (got " + std::to_string(kinds) +
                  ")");
  }
  w.step_duration_s = r.get_or("step_duration_s", 0.0, in_range(0.0, 5.0));
  w.double_support_s = r.get_or("double_support_s", 0.0, in_range(0.0, 5.0));
  if (w.step_duration_s > 0.0 && w.double_support_s >= w.step_duration_s) {
    throw r.error("double_support_s", "must be shorter than step_duration_s");
  }
  w.start_s = r.has("start_s") ? event_time(r, "start_s", run_s) : 0.0;
}

void parse_localization(const YamlReader& r, double run_s, LocalizationSpec& l) {
  l.enabled = true;
  l.frame = r.get_or<std::string>("frame", l.frame);
  l.rate_hz = r.get_or("rate_hz", l.rate_hz, in_range(0.1, 1000.0));
  l.noise_m = r.get_or("noise_m", 0.0, at_least(0.0));
  l.noise_rad = r.get_or("noise_rad", 0.0, at_least(0.0));
  l.outlier_rate = r.get_or("outlier_rate", 0.0, in_range(0.0, 1.0));
  l.outlier_m = r.get_or("outlier_m", l.outlier_m, at_least(0.0));
  l.outlier_rad = r.get_or("outlier_rad", l.outlier_rad, at_least(0.0));
  l.latency_s = r.get_or("latency_s", 0.0, in_range(0.0, 10.0));
  if (auto d = r.optional_seq("dropouts")) {
    for (std::size_t i = 0; i < d->size(); ++i) {
      const YamlReader w = d->at(i);
      if (!w.is_sequence() || w.size() != 2) throw w.error("must be [t0, t1]");
      const double t0 = w.at(0).value<double>();
      const double t1 = w.at(1).value<double>();
      if (!(t1 > t0) || t0 < 0.0) throw w.error("must be [t0, t1] with 0 <= t0 < t1");
      if (t1 > run_s) {
        throw w.error("[" + seconds_text(t0) + ", " + seconds_text(t1) +
                      "] ends after the end of the run (duration_s " + seconds_text(run_s) + ")");
      }
      l.dropouts.push_back({t0, t1});
    }
  }
}

void parse_mismatch(const YamlReader& r, ModelMismatch& m) {
  if (auto ms = r.optional_map("mass_scale")) {
    for (const std::string& body : ms->keys()) {
      m.mass_scale[body] = ms->get<double>(body, in_range(0.1, 10.0));
    }
  }
  if (auto co = r.optional_map("com_offset_m")) {
    for (const std::string& body : co->keys()) {
      m.com_offset_m[body] = get_array<3>(*co, body, in_range(-0.5, 0.5));
    }
  }
  if (auto jz = r.optional_map("joint_zero_offset_rad")) {
    for (const std::string& joint : jz->keys()) {
      m.joint_zero_offset_rad[joint] = jz->get<double>(joint, in_range(-0.5, 0.5));
    }
  }
}

Scenario parse(const YamlDocument& doc) {
  const YamlReader root = doc.root();
  Scenario s;
  s.source_path = doc.source();
  s.name = root.get_or<std::string>("name", std::filesystem::path(doc.source()).stem().string());
  s.duration_s = root.get<double>("duration_s", in_range(0.001, 3600.0));
  s.seed = root.get_or<std::uint64_t>("seed", 1);
  s.robot_config_path =
      root.has("robot") ? root.get_path("robot").string() : default_robot_config_path();
  s.sim_config_path =
      root.has("sim")
          ? root.get_path("sim").string()
          : (std::filesystem::path(s.robot_config_path).parent_path() / "sim.yaml").string();

  const std::string start = root.get_or<std::string>("start", "standing");
  if (start == "standing") {
    s.start = StartMode::kStanding;
  } else if (start == "gantry") {
    s.start = StartMode::kGantry;
  } else {
    throw root.error("start", "must be standing or gantry (got '" + start + "')");
  }

  if (auto w = root.optional_map("walk")) parse_walk(*w, s.duration_s, s.walk);

  if (auto ps = root.optional_seq("pushes")) {
    for (std::size_t i = 0; i < ps->size(); ++i) {
      const YamlReader p = ps->at(i);
      PushSpec push;
      push.t_s = event_time(p, "t_s", s.duration_s);
      push.body = p.get_or<std::string>("body", "pelvis");
      push.force_N = get_array<3>(p, "force_N", in_range(-5000.0, 5000.0));
      push.duration_s = event_duration(p, "duration_s", s.duration_s);
      s.pushes.push_back(push);
    }
  }
  if (auto l = root.optional_map("localization"))
    parse_localization(*l, s.duration_s, s.localization);
  if (auto d = root.optional_map("drift")) {
    s.drift.per_step_m = get_array_or<2>(*d, "per_step_m", s.drift.per_step_m, in_range(-0.5, 0.5));
    s.drift.per_step_rad = d->get_or("per_step_rad", 0.0, in_range(-0.5, 0.5));
  }
  if (auto t = root.optional_map("terrain")) {
    // MuJoCo's contact solver needs some friction: at 0 it diverges (NaN accelerations, a reset
    // state) within the first second of a standing run.
    s.terrain.friction =
        t->get_or("friction", s.terrain.friction, in_range(kMinTerrainFriction, 5.0));
    s.terrain.softness = t->get_or("softness", s.terrain.softness, in_range(0.0, 1.0));
  }
  if (auto m = root.optional_map("mismatch")) parse_mismatch(*m, s.mismatch);

  // A gantry start always hangs; a standing start has a gantry only when asked for.
  s.gantry.enabled = s.start == StartMode::kGantry;
  s.gantry.release_s = s.start == StartMode::kGantry ? s.duration_s + 1.0 : 0.0;
  if (auto g = root.optional_map("gantry")) {
    s.gantry.enabled = true;
    s.gantry.release_on_command = g->get_or("release_on_command", false);
    // On command only, unless a time is given as well.
    if (s.gantry.release_on_command) s.gantry.release_s = s.duration_s + 1.0;
    if (g->has("release_s")) s.gantry.release_s = event_time(*g, "release_s", s.duration_s);
    if (g->has("catch_height_m")) {
      s.gantry.catch_height_m = g->get<double>("catch_height_m", in_range(0.05, 2.0));
    }
    if (g->has("hang_height_m")) {
      s.gantry.hang_height_m = g->get<double>("hang_height_m", in_range(0.1, 3.0));
    }
  }

  if (auto fs = root.optional_seq("faults")) {
    for (std::size_t i = 0; i < fs->size(); ++i) {
      const YamlReader f = fs->at(i);
      FaultSpec fault;
      fault.t_s = event_time(f, "t_s", s.duration_s);
      const std::string kind = f.get<std::string>("kind");
      if (kind == "silent") {
        fault.kind = FaultKind::kSilent;
      } else if (kind == "limp") {
        fault.kind = FaultKind::kLimp;
      } else {
        throw f.error("kind", "must be silent or limp (got '" + kind + "')");
      }
      if (f.has("joint") == f.has("sensor")) {
        throw f.error("joint", "needs exactly one of joint or sensor");
      }
      if (f.has("joint")) {
        fault.joint = f.get<std::string>("joint");
      } else {
        fault.sensor = f.get<std::string>("sensor");
        if (fault.kind != FaultKind::kSilent) {
          throw f.error("kind", "a sensor can only fall silent (got '" + kind + "')");
        }
      }
      s.faults.push_back(fault);
    }
  }

  // The world's defaults come from sim.yaml; the scenario may override sensor and drive
  // imperfections.
  s.sim = load_sim_config(s.sim_config_path);  // its errors name sim.yaml and the key
  if (auto sens = root.optional_map("sensors")) {
    if (auto i = sens->optional_map("imu")) s.sim.imu = parse_imu_params(*i, s.sim.imu);
    if (auto f = sens->optional_map("ft")) s.sim.ft = parse_ft_params(*f, s.sim.ft);
  }
  if (auto dr = root.optional_map("drives")) {
    if (auto d = dr->optional_map("default")) s.sim.drive = parse_drive_params(*d, s.sim.drive);
    for (const std::string& joint : dr->keys()) {
      if (joint == "default") continue;
      s.drives[joint] = parse_drive_params(dr->map(joint), s.sim.drive);
    }
  }
  if (auto gt = root.optional_map("ground_truth")) {
    s.ground_truth_decimation = gt->get_or("decimation", 1, in_range(1, 100000));
  }
  doc.check_unknown_keys();
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& path) { return parse(YamlDocument::from_file(path)); }

Scenario load_scenario_text(const std::string& text, const std::string& source_name,
                            const std::string& base_dir) {
  return parse(YamlDocument::from_string(text, source_name, base_dir));
}

std::optional<firmware::Command> walk_command(const WalkSpec& walk) {
  switch (walk.kind) {
    case WalkSpec::Kind::kNone:
      return std::nullopt;
    case WalkSpec::Kind::kFootsteps: {
      firmware::FootstepPlanCommand plan;
      plan.num_steps = walk.footsteps.size();
      for (std::size_t i = 0; i < walk.footsteps.size(); ++i) plan.steps[i] = walk.footsteps[i];
      plan.step_duration_s = walk.step_duration_s;
      plan.double_support_s = walk.double_support_s;
      return firmware::Command{plan};
    }
    case WalkSpec::Kind::kVelocity:
      return firmware::Command{walk.velocity};
    case WalkSpec::Kind::kGoal:
      return firmware::Command{firmware::GoalCommand{walk.goal}};
  }
  return std::nullopt;
}

}  // namespace stride::sim
