#include "stride/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "stride/firmware/yaml_reader.hpp"
#include "stride/hal/gantry_protocol.hpp"
#include "stride/sim/sim_time.hpp"

namespace stride::sim {
namespace {

std::int64_t to_ns(double s) { return seconds_to_ns(s); }

[[noreturn]] void scenario_error(const Scenario& s, const std::string& path,
                                 const std::string& message) {
  throw firmware::ConfigError(s.source_path, path, 0, message);
}

// Lowest point of the box geoms of `body` (world z), from the current kinematics.
double lowest_box_point(const mjModel* m, const mjData* d, int body) {
  double zmin = std::numeric_limits<double>::infinity();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_BOX) continue;
    const mjtNum* c = d->geom_xpos + 3 * g;
    const mjtNum* r = d->geom_xmat + 9 * g;
    const mjtNum* h = m->geom_size + 3 * g;
    for (int corner = 0; corner < 8; ++corner) {
      const double sx = (corner & 1) ? 1.0 : -1.0;
      const double sy = (corner & 2) ? 1.0 : -1.0;
      const double sz = (corner & 4) ? 1.0 : -1.0;
      const double z = c[2] + r[6] * sx * h[0] + r[7] * sy * h[1] + r[8] * sz * h[2];
      zmin = std::min(zmin, z);
    }
  }
  return zmin;
}

// The F/T sensor of config entry `name`: either a foot body with a child "*ft_sensor" frame, or
// the sensor frame itself (then the foot is its parent).
void resolve_ft_bodies(const SimModel& model, const std::string& name, int& foot, int& sensor) {
  const mjModel* m = model.model();
  const int b = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (b < 0) throw std::runtime_error("F/T sensor '" + name + "': no body of that name");
  auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(name, "ft_sensor")) {
    sensor = b;
    foot = m->body_parentid[b];
    return;
  }
  for (int c = 0; c < m->nbody; ++c) {
    const char* cn = mj_id2name(m, mjOBJ_BODY, c);
    if (m->body_parentid[c] == b && cn && ends_with(cn, "ft_sensor")) {
      foot = b;
      sensor = c;
      return;
    }
  }
  throw std::runtime_error("F/T sensor '" + name + "': body has no '*ft_sensor' child frame");
}

}  // namespace

Simulator::Simulator(const Scenario& scenario, const SimulatorSetup& setup,
                     std::vector<hal::CanBus*> buses)
    : drift_(scenario.drift),
      localization_(scenario.localization, Rng(scenario.seed, rng_stream::kLocalization)) {
  const SimConfig& cfg = scenario.sim;
  const hal::CanRobotConfig& robot = setup.robot;
  try {
    model_ = std::make_unique<SimModel>(setup.urdf_path, cfg, scenario.mismatch, scenario.terrain);
  } catch (const ModelKeyError& e) {
    scenario_error(scenario, e.key(), e.message());
  }
  mjModel* m = model_->model();
  if (m->nbody > kMaxGroundTruthBodies) {
    throw std::runtime_error("model has " + std::to_string(m->nbody) + " bodies; ground truth " +
                             "tracks non-foot contacts of at most " +
                             std::to_string(kMaxGroundTruthBodies));
  }

  timestep_ns_ = to_ns(cfg.timestep_s);
  dt_s_ = static_cast<double>(timestep_ns_) * 1e-9;
  if (!(robot.loop_rate_hz > 0.0)) throw std::runtime_error("robot loop rate must be > 0");
  period_ns_ = to_ns(1.0 / robot.loop_rate_hz);
  if (period_ns_ % timestep_ns_ != 0) {
    throw std::runtime_error("control period " + std::to_string(period_ns_) +
                             " ns is not a whole number of physics steps of " +
                             std::to_string(timestep_ns_) + " ns (" + cfg.source_path + ")");
  }
  steps_per_period_ = static_cast<int>(period_ns_ / timestep_ns_);
  duration_ns_ = to_ns(scenario.duration_s);
  g_ = -cfg.gravity_mps2[2];
  decimation_ = scenario.ground_truth_decimation;

  if (buses.size() != robot.buses.size()) {
    throw std::runtime_error("simulator: " + std::to_string(buses.size()) +
                             " buses given, config has " + std::to_string(robot.buses.size()));
  }
  // One port per distinct bus object: robot buses that share a physical interface (vcan mode on
  // fewer interfaces than the robot has buses) share one socket, one receive call and one send
  // call per period.
  std::vector<std::size_t> port_of_bus(buses.size());
  for (std::size_t b = 0; b < buses.size(); ++b) {
    std::size_t p = 0;
    while (p < ports_.size() && ports_[p].bus != buses[b]) ++p;
    if (p == ports_.size()) {
      Port port;
      port.bus = buses[b];
      port.drive_of_id.assign(2048, -1);
      ports_.push_back(std::move(port));
    }
    port_of_bus[b] = p;
  }

  if (robot.has_gantry && robot.gantry.bus < buses.size()) {
    gantry_port_ = static_cast<int>(port_of_bus[robot.gantry.bus]);
    gantry_id_ = robot.gantry.id;
  }

  // Drives, by joint name (never by index).
  drives_.reserve(robot.joints.size());
  for (std::size_t i = 0; i < robot.joints.size(); ++i) {
    const hal::CanJointConfig& jc = robot.joints[i];
    const SimJoint& sj = model_->joint(jc.name);
    const auto over = scenario.drives.find(jc.name);
    const DriveSimParams& dp = over != scenario.drives.end() ? over->second : cfg.drive;
    const auto phys = cfg.joints.find(jc.name);
    const ThermalParams thermal = phys != cfg.joints.end() ? phys->second.thermal : ThermalParams{};
    const double mit_limit =
        std::min(std::abs(jc.ranges.tau_min_Nm), std::abs(jc.ranges.tau_max_Nm));
    const double limit = std::min(mit_limit, sj.effort_Nm);
    if (jc.bus >= buses.size()) throw std::runtime_error("joint " + jc.name + ": bad bus index");
    if (jc.drive_id >= 2048) throw std::runtime_error("joint " + jc.name + ": drive id > 11 bits");
    const std::size_t port = port_of_bus[jc.bus];
    drives_.push_back(DriveSlot{SimDrive(jc, robot.buses[jc.bus].host_id, limit, dp, thermal,
                                         Rng(scenario.seed, rng_stream::kDriveBase + i)),
                                static_cast<int>(port), sj.dof_adr, sj.qpos_adr, limit});
    std::int16_t& slot = ports_[port].drive_of_id[jc.drive_id];
    if (slot >= 0) {
      throw std::runtime_error("drives of joints " +
                               robot.joints[static_cast<std::size_t>(slot)].name + " and " +
                               jc.name + " have the same id on one bus/interface");
    }
    slot = static_cast<std::int16_t>(i);
  }
  for (const auto& [joint, params] : scenario.drives) {
    (void)params;
    bool found = false;
    for (const auto& j : robot.joints) found = found || j.name == joint;
    if (!found) scenario_error(scenario, "drives." + joint, "no drive for joint '" + joint + "'");
  }

  if (robot.has_imu) {
    ImuSlot s{SimImu(cfg.imu, Rng(scenario.seed, rng_stream::kImu), g_),
              static_cast<int>(port_of_bus.at(robot.imu.bus)),
              model_->body_id("imu_link"),
              robot.imu.base_id,
              sensor_every_steps(robot.imu.rate_hz),
              0,
              false};
    imu_.emplace(std::move(s));
  }
  for (std::size_t i = 0; i < robot.ft_sensors.size(); ++i) {
    const hal::CanFtConfig& fc = robot.ft_sensors[i];
    int foot = -1, sensor = -1;
    resolve_ft_bodies(*model_, fc.name, foot, sensor);
    fts_.push_back(FtSlot{SimFt(cfg.ft, Rng(scenario.seed, rng_stream::kFtBase + i), foot, sensor),
                          static_cast<int>(port_of_bus.at(fc.bus)), fc.base_id,
                          sensor_every_steps(fc.rate_hz), 0, false});
  }
  // Outbox of one period: every drive may answer a queue-full of frames, and every sensor may
  // send at physics rate.
  const std::size_t max_frames_per_port =
      8 + drives_.size() * 32 +
      static_cast<std::size_t>(steps_per_period_) *
          (hal::kImuFrameCount + fts_.size() * hal::kFtFrameCount);
  for (auto& p : ports_) p.outbox.reserve(max_frames_per_port);
  rx_.resize(64);

  for (std::size_t i = 0; i < scenario.pushes.size(); ++i) {
    const PushSpec& p = scenario.pushes[i];
    const int body = mj_name2id(m, mjOBJ_BODY, p.body.c_str());
    if (body <= 0) {
      scenario_error(scenario, "pushes[" + std::to_string(i) + "].body",
                     "no body '" + p.body + "' in the model");
    }
    // A push may reach past the end of the run (the parser bounds its duration by the run's):
    // it ends with the run.
    pushes_.push_back(
        PushSlot{p, body, to_ns(p.t_s), std::min(to_ns(p.t_s + p.duration_s), duration_ns_)});
  }
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    const FaultSpec& f = scenario.faults[i];
    if (!f.sensor.empty()) {
      int sensor = kNoSensor;
      if (f.sensor == "imu" && imu_) sensor = kImuSensor;
      for (std::size_t k = 0; k < robot.ft_sensors.size(); ++k) {
        if (robot.ft_sensors[k].name == f.sensor) sensor = static_cast<int>(k);
      }
      if (sensor == kNoSensor) {
        scenario_error(scenario, "faults[" + std::to_string(i) + "].sensor",
                       "no sensor '" + f.sensor + "' (imu or an F/T sensor of the robot config)");
      }
      faults_.push_back(FaultSlot{f, 0, sensor, to_ns(f.t_s), false});
      continue;
    }
    std::size_t joint = robot.joints.size();
    for (std::size_t j = 0; j < robot.joints.size(); ++j) {
      if (robot.joints[j].name == f.joint) joint = j;
    }
    if (joint == robot.joints.size()) {
      scenario_error(scenario, "faults[" + std::to_string(i) + "].joint",
                     "no drive for joint '" + f.joint + "'");
    }
    faults_.push_back(FaultSlot{f, joint, kNoSensor, to_ns(f.t_s), false});
  }
  if (scenario.localization.enabled) {
    localization_body_ = mj_name2id(m, mjOBJ_BODY, scenario.localization.frame.c_str());
    if (localization_body_ <= 0) {
      scenario_error(scenario, "localization.frame",
                     "no body '" + scenario.localization.frame + "' in the model");
    }
  }

  ids_.pelvis = model_->pelvis_body();
  ids_.l_sole = model_->body_id("l_sole");
  ids_.r_sole = model_->body_id("r_sole");
  ids_.l_foot = model_->body_id("l_foot");
  ids_.r_foot = model_->body_id("r_foot");
  ids_.floor_geom = model_->floor_geom();

  set_initial_state(scenario, setup);
}

Simulator::~Simulator() = default;

int Simulator::sensor_every_steps(double rate_hz) const {
  if (rate_hz <= 0.0) return steps_per_period_;  // once per control period
  const double steps = 1e9 / rate_hz / static_cast<double>(timestep_ns_);
  return std::max(1, static_cast<int>(std::lround(steps)));
}

void Simulator::set_initial_state(const Scenario& scenario, const SimulatorSetup& setup) {
  mjModel* m = model_->model();
  mjData* d = model_->data();
  mj_resetData(m, d);
  const int fq = model_->free_joint_qpos_adr();
  const bool standing = scenario.start == StartMode::kStanding;
  d->qpos[fq + 0] = 0.0;
  d->qpos[fq + 1] = 0.0;
  d->qpos[fq + 2] = 1.0;
  d->qpos[fq + 3] = 1.0;
  d->qpos[fq + 4] = d->qpos[fq + 5] = d->qpos[fq + 6] = 0.0;
  for (const auto& sj : model_->joints()) d->qpos[sj.qpos_adr] = 0.0;
  // A limp robot hangs with straight legs (knees at their stop): the hanging height puts those
  // feet just clear of the floor, whatever posture the run starts in.
  mj_kinematics(m, d);
  const double straight_over_feet = d->qpos[fq + 2] - std::min(lowest_box_point(m, d, ids_.l_foot),
                                                               lowest_box_point(m, d, ids_.r_foot));
  double hang_height = straight_over_feet + scenario.sim.gantry.hang_clearance_m;
  if (scenario.gantry.hang_height_m) hang_height = *scenario.gantry.hang_height_m;
  if (standing) {
    if (setup.standing_posture_rad.size() != drives_.size()) {
      throw std::runtime_error("standing posture has " +
                               std::to_string(setup.standing_posture_rad.size()) + " values for " +
                               std::to_string(drives_.size()) + " joints");
    }
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      d->qpos[drives_[i].qpos_adr] = setup.standing_posture_rad[i];
    }
  }
  // Put the soles on the ground (standing) or hang the robot with its feet just clear of it
  // (gantry): from the kinematics of the posture, so any URDF or mismatch gives the right height.
  mj_kinematics(m, d);
  const double zmin =
      std::min(lowest_box_point(m, d, ids_.l_foot), lowest_box_point(m, d, ids_.r_foot));
  const double pelvis_over_feet = d->qpos[fq + 2] - zmin;
  d->qpos[fq + 2] = standing ? pelvis_over_feet : hang_height;
  mj_forward(m, d);

  if (standing) {
    std::vector<double> kp = setup.standing_kp_Nm_per_rad, kd = setup.standing_kd_Nm_s_per_rad;
    if (kp.size() != drives_.size()) kp.assign(drives_.size(), scenario.sim.standing_hold_kp);
    if (kd.size() != drives_.size()) kd.assign(drives_.size(), scenario.sim.standing_hold_kd);
    if (scenario.sim.standing_settle_s > 0.0) {
      settle_standing(scenario.sim.standing_settle_s, setup.standing_posture_rad, kp, kd);
      // Settled, the pelvis may have leaned a few centimetres: the run still starts with the base
      // pose at the world origin.
      d->qpos[fq + 0] -= d->xpos[3 * ids_.pelvis + 0];
      d->qpos[fq + 1] -= d->xpos[3 * ids_.pelvis + 1];
      mj_forward(m, d);
    }
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      drives_[i].drive.preload_hold(0, setup.standing_posture_rad[i], kp[i], kd[i]);
    }
  }

  gantry_ = std::make_unique<Gantry>(scenario.sim.gantry, scenario.gantry, model_->pelvis_body(),
                                     hang_height);
  if (scenario.gantry.enabled) {
    const Eigen::Vector3d pos(d->qpos[fq], d->qpos[fq + 1], d->qpos[fq + 2]);
    const mjtNum* pq = d->qpos + fq + 3;
    // Standing, the legs carry the weight: the harness is slack at the start pose. Hanging, it
    // carries it: the anchor is one sag above the pelvis so the start is an equilibrium.
    const double sag = standing ? 0.0 : gantry_->sag_m(model_->total_mass_kg(), g_);
    gantry_->engage(pos + Eigen::Vector3d(0.0, 0.0, sag),
                    Eigen::Quaterniond(pq[0], pq[1], pq[2], pq[3]));
  }

  if (imu_) {
    const mjtNum* q = d->xquat + 4 * imu_->body;
    imu_->imu.reset(Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
  }
  compute_ground_truth(m, d, ids_, g_, scenario.sim.contact_force_touchdown_N,
                       scenario.sim.contact_force_liftoff_N, 0.0, GroundTruthSample{},
                       initial_truth_);
  truth_ = initial_truth_;
  // Remember the thresholds for later samples.
  touchdown_N_ = scenario.sim.contact_force_touchdown_N;
  liftoff_N_ = scenario.sim.contact_force_liftoff_N;
  fall_height_m_ = scenario.sim.fall_pelvis_height_m;
  min_swing_ns_ = to_ns(scenario.sim.min_swing_s);
  // Feet hanging clear of the floor at the start are in a swing already.
  air_since_ns_[0] = initial_truth_.left.in_contact ? -1 : 0;
  air_since_ns_[1] = initial_truth_.right.in_contact ? -1 : 0;
}

void Simulator::settle_standing(double duration_s, const std::vector<double>& q_ref,
                                const std::vector<double>& kp, const std::vector<double>& kd) {
  // The drives' impedance law applied directly (no bus, no noise), then the state is kept and the
  // clock restarts: the scenario begins with the robot at rest in its holding equilibrium.
  mjModel* m = model_->model();
  mjData* d = model_->data();
  const int steps = static_cast<int>(std::lround(duration_s / dt_s_));
  for (int k = 0; k < steps; ++k) {
    mj_step1(m, d);
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      const DriveSlot& ds = drives_[i];
      const double q = d->qpos[ds.qpos_adr], dq = d->qvel[ds.dof_adr];
      const double lim = ds.limit_Nm;
      d->qfrc_applied[ds.dof_adr] = std::clamp(kp[i] * (q_ref[i] - q) - kd[i] * dq, -lim, lim);
    }
    mj_step2(m, d);
    if (check_diverged(0.0, "while settling the standing start, before t = 0")) return;
  }
  mju_zero(d->qvel, m->nv);
  mju_zero(d->qacc_warmstart, m->nv);
  mju_zero(d->qfrc_applied, m->nv);
  d->time = 0.0;
  mj_forward(m, d);
}

void Simulator::open_ground_truth_csv(const std::string& path) { csv_.open(path, model_->model()); }

double Simulator::joint_position_rad(std::size_t robot_joint) const {
  return model_->data()->qpos[drives_[robot_joint].qpos_adr];
}

hal::FtSample Simulator::true_ft(std::size_t i) const {
  return fts_[i].ft.true_wrench(model_->model(), model_->data());
}

void Simulator::step_period() {
  const std::int64_t t0 = now_ns();
  for (auto& f : faults_) {
    if (!f.applied && t0 >= f.at_ns) {
      f.applied = true;
      if (f.sensor == kImuSensor) {
        imu_->silent = true;
        continue;
      }
      if (f.sensor >= 0) {
        fts_[static_cast<std::size_t>(f.sensor)].silent = true;
        continue;
      }
      drives_[f.joint].drive.set_fault(f.spec.kind == FaultKind::kSilent ? DriveFault::kSilent
                                                                         : DriveFault::kLimp);
    }
  }
  if (summary_.diverged) return;
  for (int i = 0; i < steps_per_period_; ++i) {
    // The state after a divergence is MuJoCo's reset, not the robot's: nothing of it may reach
    // the ground truth, the sensors or the report.
    if (!physics_step(i == 0, i == steps_per_period_ - 1)) return;
  }
  after_period();
}

bool Simulator::check_diverged(double t_s, const char* when) {
  // MuJoCo does not stop on an unstable step: mj_checkPos/Vel/Acc count a warning and reset mjData
  // to the model's reference pose (the robot reappears in the air, a "min pelvis height" of 13 m)
  // and the integration carries on. The warning counts are the only trace it leaves.
  static constexpr std::pair<int, const char*> kBad[] = {
      {mjWARN_BADQPOS, "QPOS"}, {mjWARN_BADQVEL, "QVEL"}, {mjWARN_BADQACC, "QACC"}};
  const mjModel* m = model_->model();
  const mjData* d = model_->data();
  const char* what = nullptr;
  int dof = -1;
  for (const auto& [warning, name] : kBad) {
    if (d->warning[warning].number > 0) {
      what = name;
      dof = d->warning[warning].lastinfo;
      break;
    }
  }
  // Belt and braces: a non-finite state MuJoCo did not flag (its checks only run inside
  // mj_step1/2) is no better.
  for (int i = 0; what == nullptr && i < m->nq; ++i) {
    if (!std::isfinite(d->qpos[i])) {
      what = "QPOS";
      dof = i;
    }
  }
  for (int i = 0; what == nullptr && i < m->nv; ++i) {
    if (!std::isfinite(d->qvel[i])) {
      what = "QVEL";
      dof = i;
    }
  }
  if (what == nullptr) return false;
  summary_.diverged = true;
  summary_.diverged_at_s = t_s;
  char at[64];
  if (when == nullptr) {
    std::snprintf(at, sizeof at, "at t = %.4f s", t_s);
    when = at;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "the physics diverged %s (MuJoCo: NaN, Inf or huge value in %s at DOF %d); the "
                "run ended there and its results are not valid",
                when, what, dof);
  summary_.divergence = buf;
  return true;
}

bool Simulator::physics_step(bool first_of_period, bool last_of_period) {
  mjModel* m = model_->model();
  mjData* d = model_->data();
  const std::int64_t now = now_ns();
  const double t_s = static_cast<double>(now) * 1e-9;

  mj_step1(m, d);

  // Bus → drives, once per period. A drive hears only frames with its id; anything else on the
  // bus is some other node's business. Once per period is no loss: in lockstep the firmware only
  // sends between periods, and in vcan mode a period's physics steps run as one burst right after
  // the wake-up, so nothing can arrive in between; it saves socket calls, which cost 35–75 µs each
  // inside user-mode Linux.
  for (auto& b : ports_) {
    if (!first_of_period) break;
    for (;;) {
      const std::size_t n = b.bus->receive(rx_);
      for (std::size_t i = 0; i < n; ++i) {
        const hal::CanFrame& f = rx_[i];
        const std::int16_t j = (!f.extended && f.id < 2048) ? b.drive_of_id[f.id] : -1;
        if (j >= 0) {
          drives_[static_cast<std::size_t>(j)].drive.receive(f, step_);
        } else if (gantry_port_ == static_cast<int>(&b - ports_.data()) &&
                   hal::decode_gantry_frame(gantry_id_, f) == hal::GantryRequest::kRelease) {
          gantry_->command_release(t_s);
        } else {
          ++summary_.frames_not_for_us;
        }
      }
      if (n < rx_.size()) break;
    }
  }
  for (auto& ds : drives_) {
    const double tau = ds.drive.update(step_, now, d->qpos[ds.qpos_adr], d->qvel[ds.dof_adr], dt_s_,
                                       ports_[static_cast<std::size_t>(ds.port)].outbox);
    d->qfrc_applied[ds.dof_adr] = tau;
  }

  mju_zero(d->xfrc_applied, 6 * m->nbody);
  gantry_->apply(t_s, m, d);
  for (const auto& p : pushes_) {
    if (now >= p.start_ns && now < p.end_ns) {
      for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * p.body + k] += p.spec.force_N[k];
    }
  }

  mj_step2(m, d);
  if (check_diverged(t_s, nullptr)) return false;
  // cacc and cfrc_int of this step's instant (mj_step2 integrated qpos/qvel but left the
  // kinematics, cvel and the constraint forces of the step's start in place).
  mj_rnePostConstraint(m, d);

  const std::int64_t next = step_ + 1;
  if (imu_) {
    imu_->imu.update(body_angular_velocity_local(m, d, imu_->body),
                     body_specific_force_local(m, d, imu_->body), dt_s_);
    if (next % imu_->every_steps == 0 && !imu_->silent) {
      auto& out = ports_[static_cast<std::size_t>(imu_->port)].outbox;
      std::array<hal::CanFrame, hal::kImuFrameCount> frames;
      hal::imu_encode(imu_->base_id, imu_->seq++, imu_->imu.sample(), frames);
      out.insert(out.end(), frames.begin(), frames.end());
      summary_.sensor_frames_sent += frames.size();
    }
  }
  for (auto& ft : fts_) {
    if (next % ft.every_steps != 0 || ft.silent) continue;
    auto& out = ports_[static_cast<std::size_t>(ft.port)].outbox;
    std::array<hal::CanFrame, hal::kFtFrameCount> frames;
    hal::ft_encode(ft.base_id, ft.seq++, ft.ft.measure(m, d), frames);
    out.insert(out.end(), frames.begin(), frames.end());
    summary_.sensor_frames_sent += frames.size();
  }

  if (first_of_period) {
    prev_truth_ = truth_;
    compute_ground_truth(m, d, ids_, g_, touchdown_N_, liftoff_N_, t_s, prev_truth_, truth_);
    if (localization_body_ > 0) {
      const firmware::Pose2d pose{d->xpos[3 * localization_body_],
                                  d->xpos[3 * localization_body_ + 1],
                                  yaw_of_xmat(d->xmat + 9 * localization_body_)};
      localization_.observe(now, pose);
    }
  }

  // Replies and sensor frames leave in one batch per bus at the end of the period's burst (in
  // lockstep nobody reads them before that anyway).
  for (auto& b : ports_) {
    if (last_of_period && !b.outbox.empty()) {
      b.bus->send(b.outbox);
      b.outbox.clear();
    }
  }
  ++step_;
  ++summary_.physics_steps;
  return true;
}

void Simulator::after_period() {
  const GroundTruthSample& s = truth_;
  const double z = s.base_pos_m[2];
  summary_.min_pelvis_height_m = std::min(summary_.min_pelvis_height_m, z);
  summary_.max_pelvis_descent_speed_mps =
      std::max(summary_.max_pelvis_descent_speed_mps, -s.pelvis_vel_mps[2]);
  if (!summary_.fell && (z < fall_height_m_ || s.non_foot_contact)) {
    summary_.fell = true;
    summary_.fell_at_s = s.t_s;
  }
  if (s.non_foot_contact_bodies != 0 && summary_.first_non_foot_contact_body < 0) {
    summary_.first_non_foot_contact_body = first_body_of_mask(s.non_foot_contact_bodies);
    summary_.first_non_foot_contact_s = s.t_s;
  }
  summary_.non_foot_contact_bodies |= s.non_foot_contact_bodies;
  summary_.gantry_catches = gantry_->catches();
  summary_.gantry_released_at_s = gantry_->released_at_s();
  summary_.gantry_released_by_command = gantry_->released_by_command();

  if (have_truth_) {
    // A touchdown ends a swing: the foot must have been unloaded for min_swing_s, so that a
    // bounce at heel strike or a wobble at lift-off is not counted (nor drifted) as a step.
    const std::int64_t t = to_ns(s.t_s);
    auto touchdown = [&](const FootTruth& now, const FootTruth& before, std::int64_t& air_since) {
      if (before.in_contact && !now.in_contact) air_since = t;
      return now.in_contact && !before.in_contact && air_since >= 0 &&
             t - air_since >= min_swing_ns_;
    };
    const bool l_down = touchdown(s.left, prev_truth_.left, air_since_ns_[0]);
    const bool r_down = touchdown(s.right, prev_truth_.right, air_since_ns_[1]);
    summary_.touchdowns += (l_down ? 1 : 0) + (r_down ? 1 : 0);
    const bool drifting =
        drift_.per_step_m[0] != 0.0 || drift_.per_step_m[1] != 0.0 || drift_.per_step_rad != 0.0;
    // A step needs a stance foot: the other one, loaded before and after the touchdown.
    if (drifting && l_down && !r_down && prev_truth_.right.in_contact && s.right.in_contact) {
      apply_drift(s.right);
    } else if (drifting && r_down && !l_down && prev_truth_.left.in_contact && s.left.in_contact) {
      apply_drift(s.left);
    }
  }
  have_truth_ = true;

  if (csv_.is_open() && periods_ % decimation_ == 0) csv_.write(s);
  ++periods_;

  std::uint64_t rx = 0, tx = 0;
  for (const auto& ds : drives_) {
    rx += ds.drive.frames_received();
    tx += ds.drive.replies_sent();
  }
  summary_.drive_frames_received = rx;
  summary_.drive_replies_sent = tx;
}

void Simulator::apply_drift(const FootTruth& stance) {
  // As if the stance foot had slipped: rotate the whole robot about the stance sole's vertical
  // axis, then shift it in its heading frame. Positions and the world-frame linear velocity of the
  // free joint change; joint angles and body-frame rates (all the robot can sense) do not.
  mjData* d = model_->data();
  const int fq = model_->free_joint_qpos_adr();
  const int fv = model_->free_joint_dof_adr();
  const double a = drift_.per_step_rad;
  const double ca = std::cos(a), sa = std::sin(a);
  const double px = d->qpos[fq] - stance.sole_pos_m[0];
  const double py = d->qpos[fq + 1] - stance.sole_pos_m[1];
  const double heading = truth_.yaw_rad + a;
  const double ch = std::cos(heading), sh = std::sin(heading);
  const double dx = ch * drift_.per_step_m[0] - sh * drift_.per_step_m[1];
  const double dy = sh * drift_.per_step_m[0] + ch * drift_.per_step_m[1];
  d->qpos[fq] = stance.sole_pos_m[0] + ca * px - sa * py + dx;
  d->qpos[fq + 1] = stance.sole_pos_m[1] + sa * px + ca * py + dy;
  mjtNum qz[4] = {std::cos(a / 2), 0.0, 0.0, std::sin(a / 2)};
  mjtNum q_new[4];
  mju_mulQuat(q_new, qz, d->qpos + fq + 3);
  mju_normalize4(q_new);
  mju_copy4(d->qpos + fq + 3, q_new);
  const double vx = d->qvel[fv], vy = d->qvel[fv + 1];
  d->qvel[fv] = ca * vx - sa * vy;
  d->qvel[fv + 1] = sa * vx + ca * vy;
  ++summary_.drift_events;
}

}  // namespace stride::sim
