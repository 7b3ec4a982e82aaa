// The walking controller's full step() in a kinematic closed loop (no simulator): the robot is
// assumed to track its commands exactly, so the next cycle's sensors are synthesised from the
// last command (joints, the commanded pelvis for the IMU, the feet's loads from the commanded
// contact forces on the feet that touch the ground). Fast and deterministic, so it runs in every
// build, including the debug / sanitizer one (label unit):
// - toe-off (ESCHER, Hopkins et al., Humanoids 2015, Sec. IV-A, Fig. 3): a long stride drives
//   the trailing knee to its limit at the end of the double support, so the controller enters
//   kToeOff and lifts the trailing heel about the toe line; a normal stride does not;
// - in debug builds (EIGEN_RUNTIME_NO_MALLOC, set by the control library for Debug), every step()
//   of standing and walking runs with Eigen's malloc check switched off, so an Eigen temporary
//   in the cycle asserts at the line that made it. The malloc-counting proofs need an allocator
//   interposer that the sanitizers do not allow; this check does not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stride/control/robot_model.hpp"
#include "stride/control/walking_controller.hpp"

namespace stride::control {
namespace {

const RobotModel& biped() {
  static const RobotModel model = RobotModel::from_urdf_file(STRIDE_BIPED_URDF);
  return model;
}

constexpr double kDt = 0.002;  // 500 Hz, as on the robot
constexpr double kGravity = 9.80665;

// The robot of the kinematic loop: exact tracking, rigid flat ground at z = 0.
class KinematicRobot {
 public:
  explicit KinematicRobot(const WalkingControllerParams& params)
      : model_(biped()), controller_(biped(), params) {
    const int n = model_.num_joints();
    imu_ = model_.require_frame("imu_link");
    for (int i = 0; i < 2; ++i) {
      sole_[i] = model_.require_frame(i == 0 ? "l_sole" : "r_sole");
      sensor_[i] = model_.require_frame(i == 0 ? "l_ft_sensor" : "r_ft_sensor");
      foot_[i] = model_.require_frame(i == 0 ? "l_foot" : "r_foot");
    }
    in_.q_rad = Eigen::VectorXd::Zero(n);
    in_.dq_radps = Eigen::VectorXd::Zero(n);
    in_.joints_valid = true;
    in_.imu.valid = true;
    // robot.yaml's crouched posture: hip pitch -a, knee 2a, ankle pitch -a.
    for (const char* s : {"l_", "r_"}) {
      in_.q_rad[model_.require_joint(std::string(s) + "hip_pitch")] = -0.3;
      in_.q_rad[model_.require_joint(std::string(s) + "knee")] = 0.6;
      in_.q_rad[model_.require_joint(std::string(s) + "ankle_pitch")] = -0.3;
    }
    // The estimator starts with the base over the world origin and the feet on z = 0.
    model_.update(Eigen::Isometry3d::Identity(), in_.q_rad);
    world_T_pelvis_.translation() << 0.0, 0.0, -model_.world_T_frame(sole_[0]).translation().z();
    desired_fz_ = {0.5, 0.5};
  }

  WalkingController& controller() { return controller_; }
  double t() const { return t_; }

  // Synthesises this cycle's sensors from the last command (allocation free: the input's
  // vectors are sized at construction).
  void sense() {
    in_.t_s = t_;
    model_.update(world_T_pelvis_, in_.q_rad);
    in_.imu.world_q_imu = Eigen::Quaterniond(model_.world_T_frame(imu_).linear());
    const double half_l = 0.5 * controller_.params().limits.foot_length_m;
    const double half_w = 0.5 * controller_.params().limits.foot_width_m;
    std::array<bool, 2> touching{};
    for (int i = 0; i < 2; ++i) {
      // The lowest sole corner: a foot on its toe still touches.
      const Eigen::Isometry3d& sole = model_.world_T_frame(sole_[i]);
      double z = 1e9;
      for (const double sx : {-half_l, half_l}) {
        for (const double sy : {-half_w, half_w}) {
          z = std::min(z, (sole * Eigen::Vector3d(sx, sy, 0.0)).z());
        }
      }
      touching[i] = z < 1e-3;
    }
    // The weight goes to the touching feet in the commanded split; a touching foot the command
    // does not load yet (a landing swing foot) takes a third.
    const double mg = model_.total_mass() * kGravity;
    std::array<double, 2> w{};
    for (int i = 0; i < 2; ++i) {
      if (touching[i]) w[i] = desired_fz_[i] > 1.0 ? desired_fz_[i] : mg / 3.0;
    }
    const double sum = w[0] + w[1];
    for (int i = 0; i < 2; ++i) {
      const double fz = sum > 0.0 ? mg * w[i] / sum : 0.0;
      const Eigen::Isometry3d& sensor = model_.world_T_frame(sensor_[i]);
      const Eigen::Vector3d f_ground(0.0, 0.0, fz);
      const Eigen::Vector3d cop =
          desired_fz_[i] > 1.0 ? desired_cop_[i]
                               : Eigen::Vector3d(model_.world_T_frame(sole_[i]).translation());
      const Eigen::Vector3d weight = model_.link_mass_kg(foot_[i]) * model_.gravity();
      const Eigen::Vector3d com_foot =
          model_.world_T_frame(foot_[i]) * model_.link_com_local(foot_[i]);
      const Eigen::Vector3d p = sensor.translation();
      in_.ft[i].force_N = sensor.linear().transpose() * (f_ground + weight);
      in_.ft[i].torque_Nm =
          sensor.linear().transpose() * ((cop - p).cross(f_ground) + (com_foot - p).cross(weight));
      in_.ft[i].valid = true;
    }
  }

  // One control cycle; the robot then is where it was commanded.
  const WalkingOutput& step() {
    const WalkingOutput& out = controller_.step(in_);
    return out;
  }

  // Takes the command as the next state (outside the timed / checked step).
  void track() {
    const WalkingOutput& out = controller_.output();
    if (out.valid) {
      in_.q_rad = out.joints.q_rad;
      in_.dq_radps = out.joints.dq_radps;
      world_T_pelvis_ = controller_.whole_body_solution().world_T_pelvis;
      for (int i = 0; i < 2; ++i) {
        const ContactForce& c = controller_.target().contact[i];
        desired_fz_[i] = c.active ? c.force_world_N.z() : 0.0;
        desired_cop_[i] = c.cop_world_m;
      }
    }
    t_ += kDt;
  }

  void cycle() {
    sense();
    step();
    track();
  }

 private:
  RobotModel model_;
  WalkingController controller_;
  SensorInput in_;
  Eigen::Isometry3d world_T_pelvis_ = Eigen::Isometry3d::Identity();
  std::array<double, 2> desired_fz_{};
  std::array<Eigen::Vector3d, 2> desired_cop_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  int imu_ = 0;
  std::array<int, 2> sole_{}, sensor_{}, foot_{};
  double t_ = 0.0;
};

// Straight walking, `n` steps of `stride` (each foot lands `stride` ahead of the other), the
// last one closing the feet; 0.8 s steps with 0.2 s double support (the brisk walk's timing).
std::vector<Footstep> straight(double stride, int n) {
  std::vector<Footstep> steps;
  for (int k = 0; k < n; ++k) {
    const Side s = k % 2 == 0 ? Side::kLeft : Side::kRight;
    const double x = k == n - 1 ? stride * k : stride * (k + 1);
    steps.push_back({s, {x, outward_sign(s) * 0.1, 0.0}, StepTiming{0.2, 0.6}});
  }
  return steps;
}

struct WalkResult {
  std::vector<WalkingState> sequence;  // each state as entered
  std::uint64_t steps = 0;
  std::uint64_t toe_offs = 0;
  double max_toe_pitch_rad = 0.0;     // trailing foot, in toe-off
  double min_knee_margin_rad = 1e9;   // trailing knee above its lower limit, in double support
  double min_ankle_margin_rad = 1e9;  // trailing ankle pitch from its nearer limit, same
  bool damping = false;
};

WalkResult walk(const WalkingControllerParams& params, double stride, int n_steps) {
  KinematicRobot robot(params);
  WalkingController& c = robot.controller();
  WalkResult r;
  for (int k = 0; k < 500; ++k) robot.cycle();  // 1 s standing
  EXPECT_TRUE(c.initialised());
  const std::vector<Footstep> plan = straight(stride, n_steps);
  const QueueResult q = c.command_footsteps(plan);
  EXPECT_TRUE(q.ok()) << static_cast<int>(q.status);
  const double end_s = robot.t() + 0.6 + 0.8 * n_steps + 1.5;
  const JointLimits& lim = biped().joint_limits();
  WalkingState last = c.state();
  r.sequence.push_back(last);
  while (robot.t() < end_s) {
    robot.cycle();
    const WalkingState s = c.state();
    if (s != last) r.sequence.push_back(s);
    last = s;
    r.damping = r.damping || c.output().damping;
    const bool ds = s == WalkingState::kDoubleSupport || s == WalkingState::kToeOff;
    if (ds && !c.queue().empty()) {
      const Side trailing = c.queue().front().side;
      const std::string p = trailing == Side::kLeft ? "l_" : "r_";
      const int knee = biped().require_joint(p + "knee");
      const int ankle = biped().require_joint(p + "ankle_pitch");
      const Eigen::VectorXd& qc = c.output().joints.q_rad;
      r.min_knee_margin_rad = std::min(r.min_knee_margin_rad, qc[knee] - lim.lower_rad[knee]);
      r.min_ankle_margin_rad =
          std::min(r.min_ankle_margin_rad,
                   std::min(qc[ankle] - lim.lower_rad[ankle], lim.upper_rad[ankle] - qc[ankle]));
      if (s == WalkingState::kToeOff) {
        const Eigen::Isometry3d& sole = c.target().world_T_sole[static_cast<int>(trailing)];
        const Eigen::Vector3d x = sole.linear().col(0);
        r.max_toe_pitch_rad = std::max(r.max_toe_pitch_rad, std::asin(-x.z()));
      }
    }
  }
  const WalkingStats st = c.stats();
  r.steps = st.steps_taken;
  r.toe_offs = st.toe_offs;
  std::printf(
      "[ kinematic ] stride %.2f m: %llu steps, %llu toe-offs, max toe pitch %.3f rad, trailing "
      "knee margin %.3f rad, ankle margin %.3f rad\n",
      stride, static_cast<unsigned long long>(r.steps), static_cast<unsigned long long>(r.toe_offs),
      r.max_toe_pitch_rad, r.min_knee_margin_rad, r.min_ankle_margin_rad);
  return r;
}

// robot.yaml's gait with a wide toe-off margin. At the shipped margin (0.05 rad) this robot
// never toes off within its stepping limits: at the end of the double support of a 0.25 m
// stride (the stepping limits' maximum) the trailing ankle is still ~0.19 rad from its
// dorsiflexion limit and the knee ~0.77 rad from straight. A 0.25 rad margin makes that stride
// ask for toe-off while a 0.15 m stride (~0.28 rad) does not.
WalkingControllerParams wide_margin() {
  WalkingControllerParams p;
  p.toe_off.limit_margin_rad = 0.25;
  return p;
}

// Every toe-off sits between a double support and a single support (or a stop).
void expect_toe_off_order(const std::vector<WalkingState>& seq) {
  for (std::size_t k = 0; k < seq.size(); ++k) {
    if (seq[k] != WalkingState::kToeOff) continue;
    ASSERT_GT(k, 0u);
    EXPECT_EQ(seq[k - 1], WalkingState::kDoubleSupport) << "entry " << k;
    ASSERT_LT(k + 1, seq.size());
    EXPECT_TRUE(seq[k + 1] == WalkingState::kSingleSupport || seq[k + 1] == WalkingState::kStopping)
        << to_string(seq[k + 1]);
  }
}

std::size_t count(const std::vector<WalkingState>& seq, WalkingState s) {
  return static_cast<std::size_t>(std::count(seq.begin(), seq.end(), s));
}

// Runs until the walking state is `s` with the front step for `side`; false if it never comes.
bool run_until_phase(KinematicRobot& robot, WalkingState s, Side side) {
  for (int k = 0; k < 5000; ++k) {
    const WalkingController& c = robot.controller();
    if (c.state() == s && !c.queue().empty() && c.queue().front().side == side) return true;
    robot.cycle();
  }
  return false;
}

// A plan that replaces the queue mid-walk never lifts a foot the weight is moving onto: in double
// support the step about to lift keeps its foot (velocity and goal plans lead with it; a footstep
// plan that starts with the other foot follows it); in single support the swing step is kept and
// the next one is the other foot's (a footstep plan for the swinging foot is refused, unchanged).
TEST(WalkingControllerLoop, ANewPlanMidWalkNeverLiftsTheFootTakingTheWeight) {
  for (const Side next : {Side::kLeft, Side::kRight}) {
    SCOPED_TRACE(next == Side::kLeft ? "left foot next" : "right foot next");
    KinematicRobot robot{WalkingControllerParams{}};
    WalkingController& c = robot.controller();
    for (int k = 0; k < 500; ++k) robot.cycle();
    ASSERT_TRUE(c.command_velocity({0.1, 0.0, 0.0, 6.0}).ok());
    // Double support before `next` lifts: every new plan starts with it.
    ASSERT_TRUE(run_until_phase(robot, WalkingState::kDoubleSupport, next));
    robot.cycle();
    ASSERT_EQ(c.state(), WalkingState::kDoubleSupport);
    // Sideways toward the other foot's side, which would lead with it.
    const double away = next == Side::kLeft ? -0.1 : 0.1;
    ASSERT_TRUE(c.command_velocity({0.0, away, 0.0, 2.0}).ok());
    EXPECT_EQ(c.queue().front().side, next);
    ASSERT_TRUE(c.command_goal({0.5, 2.0 * away, 0.0}, GoalPath::kDirect).ok());
    EXPECT_EQ(c.queue().front().side, next);
    const Footstep kept = c.queue().front();
    const StanceFeet feet = c.queue().start();
    const Side other = opposite(next);
    const Footstep other_first{other, compose(feet.of(other), {0.1, 0.0, 0.0}), {}};
    ASSERT_TRUE(c.command_footsteps(std::vector<Footstep>{other_first}).ok());
    ASSERT_EQ(c.queue().size(), 2u);
    EXPECT_EQ(c.queue()[0].side, next);
    EXPECT_EQ(pose_distance(c.queue()[0].world_T_sole, kept.world_T_sole), 0.0);
    EXPECT_EQ(c.queue()[1].side, other);
    // Single support of `next`: the next plan step is the other foot's.
    ASSERT_TRUE(c.command_velocity({0.1, 0.0, 0.0, 4.0}).ok());
    ASSERT_TRUE(run_until_phase(robot, WalkingState::kSingleSupport, next));
    ASSERT_TRUE(c.command_velocity({0.0, -away, 0.0, 2.0}).ok());  // would lead with `next`
    ASSERT_GE(c.queue().size(), 2u);
    EXPECT_EQ(c.queue()[0].side, next);
    EXPECT_EQ(c.queue()[1].side, other);
    const std::vector<Footstep> before(c.queue().steps().begin(), c.queue().steps().end());
    const Footstep swing_first{next, compose(c.queue().start().of(other), {0.1, 0.0, 0.0}), {}};
    EXPECT_EQ(c.command_footsteps(std::vector<Footstep>{swing_first}).status,
              QueueStatus::kFootSwinging);
    ASSERT_EQ(c.queue().size(), before.size());
    for (std::size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(c.queue()[i].side, before[i].side);
      EXPECT_EQ(pose_distance(c.queue()[i].world_T_sole, before[i].world_T_sole), 0.0);
    }
  }
}

TEST(WalkingControllerLoop, NormalStrideWalksWithoutToeOff) {
  for (const double stride : {0.15}) {
    const WalkResult r = walk(wide_margin(), stride, 6);
    EXPECT_FALSE(r.damping);
    EXPECT_EQ(r.steps, 6u);
    EXPECT_EQ(r.toe_offs, 0u);
    EXPECT_EQ(count(r.sequence, WalkingState::kToeOff), 0u);
    EXPECT_GE(count(r.sequence, WalkingState::kSingleSupport), 6u);
    EXPECT_GT(r.min_knee_margin_rad, wide_margin().toe_off.limit_margin_rad);
    EXPECT_EQ(r.sequence.back(), WalkingState::kStanding);
  }
}

TEST(WalkingControllerLoop, LongStrideLiftsTheTrailingHeelAboutItsToe) {
  const WalkingControllerParams p = wide_margin();
  const WalkResult r = walk(p, 0.25, 6);
  EXPECT_FALSE(r.damping);
  EXPECT_EQ(r.steps, 6u);
  // Every step but the first (from side by side) and the last (closing the feet) has its
  // trailing foot a full stride behind.
  EXPECT_GE(r.toe_offs, 3u);
  EXPECT_EQ(count(r.sequence, WalkingState::kToeOff), r.toe_offs);
  expect_toe_off_order(r.sequence);
  // Standing -> DS -> SS -> (heel-strike) -> DS -> toe-off -> SS ...; in this loop the foot
  // usually lands before the swing motion ends (early touchdown), without heel-strike.
  std::vector<WalkingState> seq;
  for (const WalkingState s : r.sequence) {
    if (s != WalkingState::kHeelStrike) seq.push_back(s);
  }
  const std::array<WalkingState, 6> head{
      WalkingState::kStanding,      WalkingState::kDoubleSupport, WalkingState::kSingleSupport,
      WalkingState::kDoubleSupport, WalkingState::kToeOff,        WalkingState::kSingleSupport};
  ASSERT_GE(seq.size(), head.size());
  for (std::size_t k = 0; k < head.size(); ++k) {
    EXPECT_EQ(seq[k], head[k]) << k << ": " << to_string(seq[k]);
  }
  // The heel lifts, within the configured pitch, and the trailing leg stays off the
  // commanded-joint clamp.
  EXPECT_GT(r.max_toe_pitch_rad, 0.02);
  EXPECT_LE(r.max_toe_pitch_rad, p.toe_off.max_pitch_rad + 1e-9);
  EXPECT_GT(r.min_knee_margin_rad, p.joint_limit_margin_rad + 1e-3);
  EXPECT_GT(r.min_ankle_margin_rad, p.joint_limit_margin_rad + 1e-3);
}

TEST(WalkingControllerLoop, DisabledToeOffNeverEntersTheState) {
  WalkingControllerParams p = wide_margin();
  p.toe_off.enabled = false;
  const WalkResult r = walk(p, 0.25, 6);
  EXPECT_EQ(r.steps, 6u);
  EXPECT_EQ(r.toe_offs, 0u);
  EXPECT_EQ(count(r.sequence, WalkingState::kToeOff), 0u);
}

TEST(WalkingControllerLoop, StandAndWalkWithEigenMallocForbiddenInTheStep) {
  KinematicRobot robot(wide_margin());
  WalkingController& c = robot.controller();
  const std::vector<Footstep> plan = straight(0.25, 4);  // toe-off included
  std::size_t cycles = 0;
  for (int k = 0; k < 3000; ++k) {
    if (k == 250) {
      ASSERT_TRUE(c.command_footsteps(plan).ok());
    }
    robot.sense();
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
    robot.step();
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
    robot.track();
    ++cycles;
  }
#ifdef EIGEN_RUNTIME_NO_MALLOC
  std::printf("[ no-malloc ] %zu cycles with Eigen's malloc check on\n", cycles);
#else
  std::printf("[ no-malloc ] %zu cycles (EIGEN_RUNTIME_NO_MALLOC not defined: Release)\n", cycles);
#endif
  EXPECT_GE(c.stats().steps_taken, 4u);
  EXPECT_GE(c.stats().toe_offs, 1u);
  EXPECT_EQ(c.state(), WalkingState::kStanding);
  EXPECT_FALSE(c.output().damping);
}

}  // namespace
}  // namespace stride::control
