// DCM walking pattern: CoP (= eCMP) waypoints in the support feet, the divergent component of
// motion (DCM) reference by reverse-time integration of its dynamics, and the CoM by forward
// integration, all in closed form per segment.
//
// ESCHER (Hopkins et al., "Design of a Compliant Bipedal Walking Controller for the DARPA Robotics
// Challenge", Humanoids 2015):
// - DCM xi = x + xdot / omega (Eq. 2), dynamics xi_dot = (omega - omega_dot / omega)(xi - r_vrp)
//   (Eq. 3), VRP above the eCMP by dz_vrp = g / (omega^2 - omega_dot); omega = sqrt(g / dz_vrp)
//   when omega_dot = 0 (Sec. III-B). Here the CoM height z_c is constant, so omega = sqrt(g / z_c)
//   is constant, the eCMP is the CoP (no moment about the CoM, k_d = 0 in Sec. IV-C) and the
//   horizontal dynamics are xi_dot = omega (xi - r_cop), x_dot = omega (xi - x).
// - "A nominal CoP and eCMP trajectory is computed from the desired foothold poses", then "an
//   initial DCM reference trajectory is generated via reverse-time integration of the DCM
//   dynamics (3)" (Sec. IV-B), starting from the DCM at rest over the final CoP.
// - CoP waypoints shifted 2 cm toward the inside of each support foot (Sec. V-A, Fig. 4).
// Closed form per segment, as in the analytical DCM planners of Englsberger, Ott, Albu-Schaeffer,
// "Three-dimensional bipedal walking control based on divergent component of motion" (IEEE T-RO
// 2015) but with the CoP moving on straight lines between waypoints: on a
// segment of duration T with CoP r(t) = r0 + rdot t,
//   xi(t) = r(t) + rdot/omega + exp(omega (t - T)) (xi_T - r(T) - rdot/omega)      (reverse time)
//   x(t)  = r(t) + K/2 exp(omega (t - T)) + D exp(-omega t),  K = xi_T - r(T) - rdot/omega,
//   D = x(0) - r0 - K/2 exp(-omega T)                                              (forward time)
// which solve both ODEs exactly; the LIPM ZMP x - xddot/omega^2 equals r(t) (HRP-2 papers, Eq. 3).
//
// Replanning: ESCHER removes the initial discontinuity with a time-varying LQR over a preview
// window. Here the first segment instead starts from the current DCM and CoM: its initial CoP is
// solved so the reverse-time DCM passes exactly through the given DCM (the DCM and CoM are
// continuous by construction; the CoP may jump, by `first_cop_offset_m`). Start from the previous
// reference at the replan time for a seamless change of the queue, from the estimate to restart
// from a perturbed state.
//
// Timeline: [first segment: the rest of the current phase] then for each step i: double support
// (CoP from the previous support foot to the new one), single support on opposite(step i side)
// (step i swings), ... , final transfer to the midpoint of the final feet, then rest.
//
// Real-time contract: plan() and every query are allocation free (fixed segment storage).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "stride/control/footstep.hpp"

namespace stride::control {

struct DcmPlannerParams {
  double com_height_m = 0.55;  // z_c above the ground: omega = sqrt(g / z_c)
  double gravity_mps2 = 9.80665;
  double cop_inward_shift_m = 0.02;  // ESCHER Sec. V-A
  bool heel_to_toe = false;          // single-support CoP rolls from heel to toe waypoint
  double heel_offset_m = -0.03;      // along the sole x axis, from the sole centre
  double toe_offset_m = 0.03;
  StepTiming default_timing{};
  double initial_transfer_s = 0.6;  // first double support when starting from standing
  double final_transfer_s = 0.6;    // last double support, onto the midpoint of the feet
  // The first segment is never shorter than this: the CoP that corrects a DCM offset in time T
  // grows like 1 / T, so a replan a few milliseconds before a phase end would ask for a huge
  // CoP. The phase is stretched by at most this much instead.
  double min_first_segment_s = 0.02;
};

enum class PlanPhase : std::uint8_t {
  kStanding,       // first segment: initial transfer (duration initial_transfer_s)
  kDoubleSupport,  // first segment: the rest of the double support before steps[0]
  kSingleSupport,  // first segment: the rest of the swing of steps[0]
};

struct DcmPlanStart {
  double t_s = 0.0;
  PlanPhase phase = PlanPhase::kStanding;
  double remaining_s = -1.0;  // time left in the current phase; < 0: its nominal duration
  Eigen::Vector2d xi_m = Eigen::Vector2d::Zero();   // DCM now (estimate, or old reference)
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();  // CoM now
  StanceFeet feet{};  // current soles; in single support the swing foot's liftoff pose
};

enum class SegmentKind : std::uint8_t { kDoubleSupport, kSingleSupport, kFinalTransfer };

struct DcmSegment {
  SegmentKind kind = SegmentKind::kDoubleSupport;
  std::int32_t step = -1;      // the step this segment precedes (DS) or swings (SS); -1: final
  Side support = Side::kLeft;  // single support: the stance foot
  double t0_s = 0.0;
  double t1_s = 0.0;
  Eigen::Vector2d cop0_m = Eigen::Vector2d::Zero();  // CoP at t0 and t1 (linear in between)
  Eigen::Vector2d cop1_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d xi0_m = Eigen::Vector2d::Zero();  // DCM at t0 and t1
  Eigen::Vector2d xi1_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_d_m = Eigen::Vector2d::Zero();  // D of the CoM solution (header comment)
};

struct DcmReference {
  Eigen::Vector2d xi_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d xi_dot_mps = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_m = Eigen::Vector2d::Zero();  // = eCMP; the VRP is com_height_m above it
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_vel_mps = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_acc_mps2 = Eigen::Vector2d::Zero();
};

struct StepWindow {
  double liftoff_s = 0.0;
  double touchdown_s = 0.0;
};

enum class PlanStatus : std::uint8_t { kOk = 0, kTooManySteps, kBadInput };

class DcmPlanner {
 public:
  static constexpr std::size_t kMaxSteps = 64;
  static constexpr std::size_t kMaxSegments = 2 * kMaxSteps + 2;

  explicit DcmPlanner(const DcmPlannerParams& params = {});

  const DcmPlannerParams& params() const { return params_; }
  double omega() const { return omega_; }

  // Builds the reference from `start` over `steps` (the queue: in single support steps[0] is the
  // step being swung). On failure the previous plan is kept.
  PlanStatus plan(const DcmPlanStart& start, std::span<const Footstep> steps);

  // The reference at time t (clamped to the plan start; after the end: at rest on the final CoP,
  // the CoM converging to it).
  DcmReference at(double t_s) const;

  // The CoP waypoint of a support foot: the sole centre shifted inward, plus an offset along
  // the sole (heel/toe).
  Eigen::Vector2d cop_waypoint(Side support, const Pose2& world_T_sole, double along_m = 0.0) const;

  std::size_t segment_count() const { return count_; }
  const DcmSegment& segment(std::size_t i) const { return segments_[i]; }
  // Index of the segment active at t (the last one after the end).
  std::size_t segment_index(double t_s) const;

  // Liftoff and touchdown of the planned steps (a plan started in single support gives its start
  // time as the liftoff of step 0).
  std::size_t step_count() const { return step_count_; }
  StepWindow step_window(std::size_t i) const { return windows_[i]; }
  double start_time_s() const { return count_ > 0 ? segments_[0].t0_s : 0.0; }
  double end_time_s() const { return count_ > 0 ? segments_[count_ - 1].t1_s : 0.0; }
  // Where the DCM and CoM come to rest.
  const Eigen::Vector2d& final_cop_m() const { return final_cop_; }
  // How far the first CoP was moved from its nominal waypoint to start from the given DCM.
  double first_cop_offset_m() const { return first_cop_offset_; }

 private:
  bool add_segment(SegmentKind kind, std::int32_t step, Side support, double duration_s,
                   const Eigen::Vector2d& cop0, const Eigen::Vector2d& cop1);

  DcmPlannerParams params_;
  double omega_;
  std::array<DcmSegment, kMaxSegments> segments_{};
  std::size_t count_ = 0;
  std::array<StepWindow, kMaxSteps> windows_{};
  std::size_t step_count_ = 0;
  Eigen::Vector2d final_cop_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d final_com_ = Eigen::Vector2d::Zero();  // CoM at the end of the last segment
  double first_cop_offset_ = 0.0;
  // Scratch for plan(): the new plan is built here and swapped in when complete.
  std::array<DcmSegment, kMaxSegments> build_{};
  double t_cursor_ = 0.0;
  std::size_t build_count_ = 0;
};

}  // namespace stride::control
