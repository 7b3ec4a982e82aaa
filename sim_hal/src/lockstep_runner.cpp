#include "stride/sim/lockstep_runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>

#include "stride/control/trajectory_correction.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"
#include "stride/sim/sim_time.hpp"

namespace stride::sim {

std::string trace_prefix_of(const std::string& report_path) {
  const std::string ext = ".json";
  if (report_path.size() > ext.size() &&
      report_path.compare(report_path.size() - ext.size(), ext.size(), ext) == 0) {
    return report_path.substr(0, report_path.size() - ext.size());
  }
  return report_path;
}

// What trajectory following did to the plan, sampled beside the firmware cycle (never inside
// it): the queue is read after each cycle, a step is numbered as the telemetry numbers it (the
// step in the air or next is number steps_taken). A step's planned pose is the one it had when
// it first appeared in the queue, its played pose the one it had when it left; the steps in the
// queue when the walk began are the original plan, those that appear later were added (the
// final correction's pairs). Where the foot really stood: the simulator's sole pose
// kTrueSettle_s after the controller saw the touchdown (after the drift the simulator applies
// at touchdowns, before a toe-off pitches the sole).
class TrajectoryTrace {
 public:
  static constexpr double kTrueSettle_s = 0.1;
  static constexpr double kPathPeriod_s = 0.05;

  TrajectoryTrace(const std::string& prefix, const firmware::WalkingControllerAdapter& adapter)
      : prefix_(prefix), adapter_(adapter) {
    path_ = open(".path.csv");
    std::fprintf(path_,
                 "t_s,state,base_est_x_m,base_est_y_m,base_est_yaw_rad,com_ref_x_m,com_ref_y_m,"
                 "base_true_x_m,base_true_y_m,base_true_yaw_rad,plan_T_est_x_m,plan_T_est_y_m,"
                 "plan_T_est_yaw_rad\n");
  }
  ~TrajectoryTrace() {
    try {
      finish();
    } catch (...) {  // a destructor must not throw; finish() from run() reports it
    }
  }

  void sample(double t_s, const GroundTruthSample& truth) {
    const control::WalkingController& w = adapter_.walking();
    if (!w.initialised()) return;
    const std::uint64_t taken = w.stats().steps_taken;
    const control::FootstepQueue& q = w.queue();
    if (!plan_seen_ && !q.empty()) {
      plan_seen_ = true;
      start_ = q.start();
    }
    for (std::size_t i = 0; i < q.size(); ++i) {
      const std::uint64_t n = taken + i;
      auto [it, fresh] = steps_.try_emplace(n);
      Step& s = it->second;
      if (fresh) {
        s.side = q[i].side;
        s.planned = q[i].world_T_sole;
        s.in_plan = !plan_started_;
        s.first_t_s = t_s;
      }
      s.played = q[i].world_T_sole;
    }
    plan_started_ = plan_started_ || !q.empty();
    if (taken > last_taken_) {
      for (std::uint64_t n = last_taken_; n < taken; ++n) {
        auto it = steps_.find(n);
        if (it != steps_.end()) it->second.landed_t_s = t_s;
      }
      last_taken_ = taken;
    }
    for (auto& [n, s] : steps_) {
      if (s.landed_t_s && !s.true_pose && t_s >= *s.landed_t_s + kTrueSettle_s) {
        const FootTruth& f = s.side == control::Side::kLeft ? truth.left : truth.right;
        s.true_pose = control::Pose2{f.sole_pos_m[0], f.sole_pos_m[1], f.yaw_rad};
        s.true_contact = f.in_contact;
      }
    }
    const control::TrajectoryCorrection& tc = w.trajectory_correction();
    const std::uint64_t decisions = tc.stats().decisions;
    if (decisions > decisions_) {
      // The log keeps the newest kLog decisions: the new ones are its last entries.
      const std::uint64_t fresh = std::min<std::uint64_t>(decisions - decisions_, tc.log_size());
      for (std::size_t k = tc.log_size() - fresh; k < tc.log_size(); ++k) {
        corrections_.push_back(tc.log(k));
      }
      decisions_ = decisions;
    }
    if (t_s >= next_path_s_) {
      next_path_s_ = t_s + kPathPeriod_s - 1e-9;
      const control::Pose2 b = w.estimate().base_pose();
      const Eigen::Vector2d& c = w.output().reference.com_m;
      const control::Pose2 pe = control::inverse(w.estimator_T_plan());
      std::fprintf(path_, "%.4f,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t_s,
                   control::to_string(w.state()), b.x_m, b.y_m, b.yaw_rad, c.x(), c.y(),
                   truth.base_pos_m[0], truth.base_pos_m[1], truth.yaw_rad, pe.x_m, pe.y_m,
                   pe.yaw_rad);
    }
  }

  // Writes the footsteps and corrections; throws std::runtime_error when a file cannot be
  // written.
  void finish() {
    if (finished_) return;
    finished_ = true;
    std::FILE* path = path_;
    path_ = nullptr;
    if (path) close(path, ".path.csv");  // a full disk shows here, not as a short file
    write_footsteps();
    write_corrections();
  }

 private:
  struct Step {
    control::Side side = control::Side::kLeft;
    control::Pose2 planned{}, played{};
    bool in_plan = false;
    double first_t_s = 0.0;
    std::optional<double> landed_t_s;
    std::optional<control::Pose2> true_pose;
    bool true_contact = false;
  };

  std::FILE* open(const char* suffix) const {
    std::FILE* f = std::fopen((prefix_ + suffix).c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + prefix_ + suffix);
    return f;
  }

  void close(std::FILE* f, const char* suffix) const {
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + prefix_ + suffix);
  }

  void write_footsteps() const {
    std::FILE* f = open(".footsteps.csv");
    std::fprintf(f,
                 "number,side,origin,first_t_s,planned_x_m,planned_y_m,planned_yaw_rad,played_x_m,"
                 "played_y_m,played_yaw_rad,corrected,landed_t_s,true_x_m,true_y_m,true_yaw_rad,"
                 "true_contact\n");
    // The feet the plan starts from (number -1: no step of the robot's).
    if (plan_seen_) {
      for (const control::Side side : {control::Side::kLeft, control::Side::kRight}) {
        const control::Pose2& p = start_.of(side);
        std::fprintf(f, "-1,%s,start,,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,0,,,,,\n",
                     side == control::Side::kLeft ? "left" : "right", p.x_m, p.y_m, p.yaw_rad,
                     p.x_m, p.y_m, p.yaw_rad);
      }
    }
    for (const auto& [n, s] : steps_) {
      // Moved by more than rounding: the queue stores what it was given bit for bit.
      const bool corrected =
          std::hypot(s.played.x_m - s.planned.x_m, s.played.y_m - s.planned.y_m) > 1e-7 ||
          std::abs(control::wrap_angle(s.played.yaw_rad - s.planned.yaw_rad)) > 1e-7;
      std::fprintf(f, "%llu,%s,%s,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,",
                   static_cast<unsigned long long>(n),
                   s.side == control::Side::kLeft ? "left" : "right", s.in_plan ? "plan" : "added",
                   s.first_t_s, s.planned.x_m, s.planned.y_m, s.planned.yaw_rad, s.played.x_m,
                   s.played.y_m, s.played.yaw_rad, corrected ? 1 : 0);
      if (s.landed_t_s) std::fprintf(f, "%.4f", *s.landed_t_s);
      if (s.true_pose) {
        std::fprintf(f, ",%.5f,%.5f,%.5f,%d\n", s.true_pose->x_m, s.true_pose->y_m,
                     s.true_pose->yaw_rad, s.true_contact ? 1 : 0);
      } else {
        std::fprintf(f, ",,,,\n");
      }
    }
    close(f, ".footsteps.csv");
  }

  void write_corrections() const {
    std::FILE* f = open(".corrections.csv");
    std::fprintf(f,
                 "t_s,outcome,samples,error_x_m,error_y_m,error_yaw_rad,anticipated_x_m,"
                 "anticipated_y_m,anticipated_yaw_rad,applied_x_m,applied_y_m,applied_yaw_rad,"
                 "bounded,zmp_halvings,world_dx_m,world_dy_m,world_dyaw_rad\n");
    for (const control::CorrectionRecord& r : corrections_) {
      std::fprintf(f,
                   "%.4f,%s,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%d,%.5f,%.5f,%.5f\n",
                   r.t_s, control::to_string(r.outcome), r.samples, r.error.x_m, r.error.y_m,
                   r.error.yaw_rad, r.anticipated.x_m, r.anticipated.y_m, r.anticipated.yaw_rad,
                   r.applied.x_m, r.applied.y_m, r.applied.yaw_rad, r.bounded ? 1 : 0,
                   r.zmp_halvings, r.world_delta.x_m, r.world_delta.y_m, r.world_delta.yaw_rad);
    }
    close(f, ".corrections.csv");
  }

  std::string prefix_;
  const firmware::WalkingControllerAdapter& adapter_;
  std::FILE* path_ = nullptr;
  bool finished_ = false;
  bool plan_seen_ = false, plan_started_ = false;
  control::StanceFeet start_{};
  std::map<std::uint64_t, Step> steps_;
  std::uint64_t last_taken_ = 0;
  std::uint64_t decisions_ = 0;
  std::vector<control::CorrectionRecord> corrections_;
  double next_path_s_ = 0.0;
};

ControllerBundle make_posture_hold(const firmware::RobotConfig& robot, const Scenario& scenario) {
  firmware::PostureHoldConfig pc = firmware::posture_hold_config(robot);
  if (scenario.start == StartMode::kStanding) pc.ramp_time_s = 0.0;
  ControllerBundle b;
  b.controller = std::make_unique<firmware::PostureHold>(pc);
  return b;
}

SimulatorSetup simulator_setup(const firmware::RobotConfig& robot) {
  SimulatorSetup s;
  s.urdf_path = robot.urdf.string();
  s.robot = firmware::to_can_robot_config(robot);
  s.standing_posture_rad = robot.posture_hold.q_rad;
  for (const auto& j : robot.joints) {
    s.standing_kp_Nm_per_rad.push_back(j.gains.kp_Nm_per_rad);
    s.standing_kd_Nm_s_per_rad.push_back(j.gains.kd_Nm_s_per_rad);
  }
  return s;
}

LockstepRunner::LockstepRunner(const Scenario& scenario, const firmware::RobotConfig& robot,
                               firmware::Controller& controller, firmware::CommandSink* sink,
                               const LockstepOptions& options)
    : scenario_(scenario),
      controller_(controller),
      sink_(sink),
      csv_path_(options.ground_truth_csv) {
  const SimulatorSetup setup = simulator_setup(robot);
  std::vector<hal::CanBus*> firmware_side, sim_side;
  for (const auto& b : setup.robot.buses) {
    wires_.push_back(std::make_unique<hal::InProcessCanWire>(b.name));
    firmware_side.push_back(&wires_.back()->open_endpoint("firmware"));
    sim_side.push_back(&wires_.back()->open_endpoint("sim"));
  }
  hal_ = std::make_unique<hal::CanRobotHal>(setup.robot, firmware_side);
  firmware::CycleCoreOptions co;
  co.period_ns = robot.period_ns();
  co.time_source = firmware::TimeSource::kSimulated;
  core_ = std::make_unique<firmware::CycleCore>(*hal_, controller_, co);
  sim_ = std::make_unique<Simulator>(scenario_, setup, sim_side);
  if (sim_->period_ns() != co.period_ns) {
    throw std::runtime_error("simulator and firmware disagree on the control period");
  }
  if (!csv_path_.empty()) sim_->open_ground_truth_csv(csv_path_);
  walk_ = walk_command(scenario_.walk);
  if (!options.trace_prefix.empty()) {
    // Only a walking controller has a plan to trace.
    if (const auto* w = dynamic_cast<const firmware::WalkingControllerAdapter*>(&controller_)) {
      trace_ = std::make_unique<TrajectoryTrace>(options.trace_prefix, *w);
    }
  }
}

LockstepRunner::~LockstepRunner() = default;

void LockstepRunner::deliver_commands(std::int64_t now_ns) {
  // Estimates are stamped with the instant they describe; they arrive here once their latency
  // has passed. Without a sink they are produced (and counted) but go nowhere.
  while (auto est = sim_->poll_localization()) {
    if (!sink_) continue;
    const char* reason = nullptr;
    if (sink_->submit(now_ns, firmware::Command{*est}, &reason)) {
      ++loc_delivered_;
    } else {
      ++loc_rejected_;
      if (!loc_first_rejection_) loc_first_rejection_ = reason ? reason : "rejected";
    }
  }
  if (walk_ && !walk_sent_ && sink_ && now_ns >= seconds_to_ns(scenario_.walk.start_s)) {
    walk_sent_ = true;
    const char* reason = nullptr;
    if (!sink_->submit(now_ns, *walk_, &reason)) {
      walk_rejected_ = reason ? reason : "rejected";
    }
  }
}

bool LockstepRunner::step() {
  if (sim_->done()) return false;
  const std::int64_t now = sim_->now_ns();
  const auto t0 = std::chrono::steady_clock::now();
  deliver_commands(now);
  core_->run_once(now);
  if (trace_) trace_->sample(static_cast<double>(now) * 1e-9, sim_->truth());
  sim_->step_period();
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return !sim_->done();
}

ScenarioReport LockstepRunner::run() {
  while (step()) {
  }
  if (trace_) trace_->finish();
  return report();
}

ScenarioReport LockstepRunner::report() const {
  ScenarioReport r;
  r.scenario = scenario_.name;
  r.mode = "lockstep";
  r.seed = scenario_.seed;
  fill_from_simulator(*sim_, r);
  controller_.fill_report(r.controller);
  fill_plan_errors(r);
  r.walk_command_delivered = walk_sent_ && !walk_rejected_;
  r.walk_command_rejected = walk_rejected_;
  r.localization_delivered = loc_delivered_;
  r.localization_rejected = loc_rejected_;
  r.localization_first_rejection = loc_first_rejection_;
  const auto& timing = core_->timing();
  if (timing.cycles() > 0) {
    const firmware::TimingStats st = timing.compute_stats();
    r.cycle_time_us =
        LatencyStatsUs{static_cast<double>(st.p50_ns) * 1e-3, static_cast<double>(st.p99_ns) * 1e-3,
                       static_cast<double>(st.max_ns) * 1e-3};
    r.deadline_misses = timing.deadline_misses();
  }
  r.wall_time_s = wall_s_;
  r.real_time_factor = wall_s_ > 0.0 ? r.time_s / wall_s_ : 0.0;
  r.ground_truth_csv = csv_path_;
  return r;
}

ScenarioReport run_lockstep(const Scenario& scenario, const ControllerFactory& factory,
                            const LockstepOptions& options) {
  const firmware::RobotConfig robot = firmware::load_robot_config(scenario.robot_config_path);
  ControllerBundle bundle = factory(robot, scenario);
  LockstepRunner runner(scenario, robot, *bundle.controller, bundle.sink, options);
  return runner.run();
}

}  // namespace stride::sim
