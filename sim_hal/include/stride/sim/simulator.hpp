// The simulated robot behind its CAN buses: MuJoCo physics, one simulated MIT drive per joint, the
// IMU and the foot F/T sensors, the gantry, and the scenario's perturbations. It is the one code
// path of both modes: lockstep (buses are InProcessCanBus endpoints, the runner calls the firmware
// between periods) and vcan (buses are SocketCanBus, a real-time loop paces step_period()).
//
// One physics step (MuJoCo's split step, so the drives see the state of the step's instant):
//   mj_step1 (kinematics, velocities, collisions)
//   → (first step of a period) drain the buses and hand each frame to its drive
//   → every drive's inner loop (impedance law at physics rate from its latest setpoint) into
//     qfrc_applied; replies are queued
//   → gantry and pushes into xfrc_applied
//   → mj_step2 (forces, constraint solve, integration)
//   → mj_rnePostConstraint (cacc, cfrc_int) → IMU sample; F/T and IMU frames when due
//   → (last step of a period) every queued frame goes out, one batch per bus.
// One control period is loop_rate steps of that; ground truth is sampled at the first step of each
// period (kinematics and contact forces of that instant). Per-step work allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/firmware/commands.hpp"
#include "stride/hal/can_bus.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/sim/gantry.hpp"
#include "stride/sim/ground_truth.hpp"
#include "stride/sim/localization_source.hpp"
#include "stride/sim/scenario.hpp"
#include "stride/sim/sim_drive.hpp"
#include "stride/sim/sim_model.hpp"
#include "stride/sim/sim_sensors.hpp"

namespace stride::sim {

struct SimulatorSetup {
  std::string urdf_path;
  hal::CanRobotConfig robot;                 // buses, drives, sensors (the firmware's config)
  std::vector<double> standing_posture_rad;  // per robot joint; the `standing` start posture
  // Impedance the drives hold that posture with in a `standing` start (per robot joint; the
  // controller's gains, so that its first command changes nothing). Empty: sim.yaml's
  // standing.hold_* gains for every joint.
  std::vector<double> standing_kp_Nm_per_rad;
  std::vector<double> standing_kd_Nm_s_per_rad;
};

// What the ground truth says about the run so far.
struct SimSummary {
  bool fell = false;
  double fell_at_s = -1.0;
  double min_pelvis_height_m = 1e9;
  double max_pelvis_descent_speed_mps = 0.0;
  std::uint64_t touchdowns = 0;
  std::uint64_t drift_events = 0;
  std::uint64_t gantry_catches = 0;
  double gantry_released_at_s = -1.0;  // -1: never released
  bool gantry_released_by_command = false;
  // Every body other than the feet that touched the ground during the run (mask as in
  // GroundTruthSample), and the first of them: lowest body id among those touching in the first
  // sample that had any.
  std::uint64_t non_foot_contact_bodies = 0;
  int first_non_foot_contact_body = -1;
  double first_non_foot_contact_s = -1.0;
  std::uint64_t physics_steps = 0;
  std::uint64_t drive_frames_received = 0;
  std::uint64_t drive_replies_sent = 0;
  std::uint64_t sensor_frames_sent = 0;
  std::uint64_t frames_not_for_us = 0;  // heard on a bus, addressed to no simulated drive
  // MuJoCo's integration blew up (NaN, Inf or a huge value in the state): the run ended there and
  // nothing after `diverged_at_s` was simulated. `divergence` says what MuJoCo found.
  bool diverged = false;
  double diverged_at_s = -1.0;
  std::string divergence;
};

class Simulator {
 public:
  // `buses[i]` is the simulator's end of robot.buses[i]; they must outlive the simulator. The same
  // object may serve several robot buses (one interface for two buses); their devices must then
  // have distinct CAN ids. Throws
  // firmware::ConfigError for scenario keys that name unknown bodies/joints (path = the key),
  // std::runtime_error for model/config problems.
  Simulator(const Scenario& scenario, const SimulatorSetup& setup, std::vector<hal::CanBus*> buses);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  std::int64_t period_ns() const { return period_ns_; }
  int steps_per_period() const { return steps_per_period_; }
  // Simulated time of the next step (start of the next period when called between periods).
  std::int64_t now_ns() const { return step_ * timestep_ns_; }
  // The end of the run, or physics that diverged (summary().diverged): no period follows.
  bool done() const { return summary_.diverged || now_ns() >= duration_ns_; }

  // Advances one control period; stops at the physics step that diverges.
  void step_period();

  // Ground-truth CSV beside the report; every `decimation`-th period.
  void open_ground_truth_csv(const std::string& path);

  // Localization estimates due by now (call after each period until empty).
  std::optional<firmware::LocalizationPoseCommand> poll_localization() {
    return localization_.poll(now_ns());
  }
  const LocalizationSource& localization() const { return localization_; }

  const GroundTruthSample& truth() const { return truth_; }
  const GroundTruthSample& initial_truth() const { return initial_truth_; }
  const SimSummary& summary() const { return summary_; }

  SimModel& model() { return *model_; }
  const SimModel& model() const { return *model_; }
  std::size_t num_drives() const { return drives_.size(); }
  SimDrive& drive(std::size_t robot_joint) { return drives_[robot_joint].drive; }
  const SimDrive& drive(std::size_t robot_joint) const { return drives_[robot_joint].drive; }
  const SimImu* imu() const { return imu_ ? &imu_->imu : nullptr; }
  // Noise-free F/T wrench of sensor i (robot config order) at the last physics step.
  hal::FtSample true_ft(std::size_t i) const;
  const hal::FtSample& measured_ft(std::size_t i) const { return fts_[i].ft.sample(); }
  const Gantry& gantry() const { return *gantry_; }
  // Joint-side position of robot joint i in the simulation (what a perfect encoder reads).
  double joint_position_rad(std::size_t robot_joint) const;

 private:
  struct DriveSlot {
    SimDrive drive;
    int port = 0;
    int dof_adr = -1;
    int qpos_adr = -1;
    double limit_Nm = 0.0;
  };
  struct ImuSlot {
    SimImu imu;
    int port = 0;
    int body = -1;
    std::uint32_t base_id = 0;
    int every_steps = 1;
    std::uint8_t seq = 0;
    bool silent = false;  // a scenario fault: sends nothing more
  };
  struct FtSlot {
    SimFt ft;
    int port = 0;
    std::uint32_t base_id = 0;
    int every_steps = 1;
    std::uint8_t seq = 0;
    bool silent = false;
  };
  // A distinct CanBus object: one per robot bus, or one for several buses sharing an interface.
  struct Port {
    hal::CanBus* bus = nullptr;
    std::vector<std::int16_t> drive_of_id;  // CAN id (11 bit) → robot joint, −1 none
    std::vector<hal::CanFrame> outbox;      // reserved: replies and sensor frames of one period
  };
  struct PushSlot {
    PushSpec spec;
    int body = -1;
    std::int64_t start_ns = 0, end_ns = 0;
  };
  struct FaultSlot {
    FaultSpec spec;
    std::size_t joint = 0;
    int sensor = kNoSensor;  // kImuSensor, an index into fts_, or kNoSensor: a drive's fault
    std::int64_t at_ns = 0;
    bool applied = false;
  };

  static constexpr int kNoSensor = -2;
  static constexpr int kImuSensor = -1;

  void set_initial_state(const Scenario& scenario, const SimulatorSetup& setup);
  void settle_standing(double duration_s, const std::vector<double>& q_ref,
                       const std::vector<double>& kp, const std::vector<double>& kd);
  // False when the step diverged (summary_.diverged is then set).
  bool physics_step(bool first_of_period, bool last_of_period);
  // `when`: the phase for the message, nullptr for "at t = t_s".
  bool check_diverged(double t_s, const char* when);
  void after_period();
  void apply_drift(const FootTruth& stance);
  int sensor_every_steps(double rate_hz) const;

  std::unique_ptr<SimModel> model_;
  std::int64_t timestep_ns_ = 0;
  std::int64_t period_ns_ = 0;
  int steps_per_period_ = 1;
  std::int64_t duration_ns_ = 0;
  std::int64_t step_ = 0;
  double dt_s_ = 0.0;
  double g_ = 9.81;
  double touchdown_N_ = 40.0;
  double liftoff_N_ = 10.0;
  double fall_height_m_ = 0.3;
  std::int64_t min_swing_ns_ = 0;
  std::array<std::int64_t, 2> air_since_ns_{-1, -1};  // left, right: unloaded since; −1 loaded

  std::vector<DriveSlot> drives_;
  std::optional<ImuSlot> imu_;
  std::vector<FtSlot> fts_;
  std::vector<Port> ports_;
  int gantry_port_ = -1;  // the port the robot config's gantry hoist listens on (-1: none)
  std::uint32_t gantry_id_ = 0;
  std::vector<hal::CanFrame> rx_;
  std::vector<PushSlot> pushes_;
  std::vector<FaultSlot> faults_;
  std::unique_ptr<Gantry> gantry_;
  DriftSpec drift_;
  LocalizationSource localization_;
  int localization_body_ = -1;

  GroundTruthIds ids_{};
  GroundTruthSample truth_{}, prev_truth_{}, initial_truth_{};
  bool have_truth_ = false;
  SimSummary summary_{};
  GroundTruthCsv csv_;
  int decimation_ = 1;
  std::int64_t periods_ = 0;
};

}  // namespace stride::sim
