// Compliant attitude control: the reference triple {pelvis, right foot, left foot} follows a
// fraction mu of the attitude the IMU measures, while the feet keep their heights and their
// position relative to each other.
//
// COMAN (Moro et al., "Compliant attitude control and stepping strategy for balance recovery with
// the humanoid COMAN", Sec. V, Fig. 4; algorithm A3): with M_rot = M_pitch(mu a_pitch) M_roll(mu
// a_roll) = [R | 0], R~ = R with its third row replaced by (0 0 1) (heights kept) and
// v = 1/2 (I - R~)(p_r - p_l) (relative foot position kept), the triple {M_w, M_r, M_l} becomes
//   {M_rot, [R_r | R~ p_r + v], [R_l | R~ p_l - v]}.
// The paper writes the feet in the waist frame (M_w = I). Here the references are world poses:
// foot positions are taken relative to the pelvis position (which is kept), and pitch and roll
// act about the pelvis's heading axes (R = Rz(yaw) R_local Rz(yaw)^T; R~ then agrees with the
// paper's in the heading frame, because a turn about z mixes only the first two rows). Foot
// orientations are kept. mu = 0 leaves the triple unchanged; the paper runs stably up to about
// 0.7 and uses 0.25.
//
// Both feet move by the same vector s = (R~ - I)(p_r + p_l)/2 relative to the pelvis (the v
// term cancels the difference), so the same reference with the feet held where they are is the
// triple translated by -s: `pelvis_shift_m` returns -s for a controller whose feet are anchored.
//
// Pure functions, allocation free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stride::control {

struct AttitudeComplianceParams {
  double mu = 0.0;  // fraction of the measured pitch and roll followed; [0, 1)
  // The paper averages the IMU angles before use; first-order low-pass time constant.
  double filter_s = 0.02;
};

const char* validate(const AttitudeComplianceParams& params);

struct ReferenceTriple {
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_T_rfoot = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_T_lfoot = Eigen::Isometry3d::Identity();
};

// Pitch and roll of a world orientation as in R = Rz(yaw) Ry(pitch) Rx(roll) (independent of
// the yaw: what an IMU's gravity reference gives).
struct PitchRoll {
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};
PitchRoll pitch_roll_of(const Eigen::Matrix3d& world_R_body);

// The A3 triple for the measured pitch and roll scaled by mu.
ReferenceTriple comply_attitude(const ReferenceTriple& reference, const PitchRoll& measured,
                                double mu);

// M_rot of the paper in the world: mu pitch and mu roll about the heading axes of yaw_rad.
Eigen::Matrix3d compliance_rotation(const PitchRoll& measured, double mu, double yaw_rad);

// The pelvis translation that, with the feet kept where the reference has them, gives the same
// relative configuration as comply_attitude (-s of the header comment).
Eigen::Vector3d pelvis_shift_m(const ReferenceTriple& reference, const PitchRoll& measured,
                               double mu);

}  // namespace stride::control
