#include "stride/sim/ground_truth.hpp"

#include <cmath>
#include <stdexcept>

namespace stride::sim {

double yaw_of_xmat(const mjtNum* r) { return std::atan2(r[3], r[0]); }

int first_body_of_mask(std::uint64_t mask) {
  for (int b = 0; b < kMaxGroundTruthBodies; ++b) {
    if (mask & (std::uint64_t{1} << b)) return b;
  }
  return -1;
}

namespace {

void pitch_roll_of_xmat(const mjtNum* r, double& pitch, double& roll) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): r[6] = −sin(pitch), r[7] = cos(pitch) sin(roll), r[8] = ...
  pitch = std::asin(std::fmax(-1.0, std::fmin(1.0, -r[6])));
  roll = std::atan2(r[7], r[8]);
}

void fill_foot(const mjData* d, int sole, FootTruth& f) {
  for (int k = 0; k < 3; ++k) f.sole_pos_m[k] = d->xpos[3 * sole + k];
  f.yaw_rad = yaw_of_xmat(d->xmat + 9 * sole);
}

}  // namespace

void compute_ground_truth(const mjModel* m, mjData* d, const GroundTruthIds& ids, double g,
                          double touchdown_N, double liftoff_N, double t_s,
                          const GroundTruthSample& prev, GroundTruthSample& s) {
  s.t_s = t_s;
  const int p = ids.pelvis;
  for (int k = 0; k < 3; ++k) s.base_pos_m[k] = d->xpos[3 * p + k];
  s.yaw_rad = yaw_of_xmat(d->xmat + 9 * p);
  pitch_roll_of_xmat(d->xmat + 9 * p, s.pitch_rad, s.roll_rad);

  mjtNum vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, p, vel, 0);
  for (int k = 0; k < 3; ++k) s.pelvis_vel_mps[k] = vel[3 + k];

  // Whole-robot CoM: the pelvis is the root of the only tree.
  mj_subtreeVel(m, d);
  for (int k = 0; k < 3; ++k) {
    s.com_m[k] = d->subtree_com[3 * p + k];
    s.com_vel_mps[k] = d->subtree_linvel[3 * p + k];
  }
  const double z = std::fmax(s.com_m[2], 1e-3);
  const double omega = std::sqrt(g / z);
  for (int k = 0; k < 2; ++k) s.dcm_m[k] = s.com_m[k] + s.com_vel_mps[k] / omega;

  fill_foot(d, ids.l_sole, s.left);
  fill_foot(d, ids.r_sole, s.right);
  s.left.contact_force_N = {0.0, 0.0, 0.0};
  s.right.contact_force_N = {0.0, 0.0, 0.0};
  s.non_foot_contact = false;
  s.non_foot_contact_bodies = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    int other = -1;
    double sign = 1.0;
    // The contact normal points from geom1 to geom2; the force is the one geom1 exerts on geom2.
    if (c.geom1 == ids.floor_geom) {
      other = c.geom2;
    } else if (c.geom2 == ids.floor_geom) {
      other = c.geom1;
      sign = -1.0;
    } else {
      continue;  // self-contact
    }
    const int body = m->geom_bodyid[other];
    FootTruth* foot = body == ids.l_foot ? &s.left : body == ids.r_foot ? &s.right : nullptr;
    if (!foot) {
      s.non_foot_contact = true;
      s.non_foot_contact_bodies |= std::uint64_t{1} << body;
      continue;
    }
    mjtNum f_local[6];
    mj_contactForce(m, d, i, f_local);
    for (int k = 0; k < 3; ++k) {
      // Rows of c.frame are the contact axes (normal, tangent 1, tangent 2) in world coordinates.
      const double fw =
          c.frame[k] * f_local[0] + c.frame[3 + k] * f_local[1] + c.frame[6 + k] * f_local[2];
      foot->contact_force_N[k] += sign * fw;
    }
  }
  // Contact state with hysteresis, so that a foot sliding at light load does not count as many
  // touchdowns.
  auto state = [&](const FootTruth& now, bool was) {
    return was ? now.contact_force_N[2] > liftoff_N : now.contact_force_N[2] > touchdown_N;
  };
  s.left.in_contact = state(s.left, prev.left.in_contact);
  s.right.in_contact = state(s.right, prev.right.in_contact);
}

GroundTruthCsv::~GroundTruthCsv() { close(); }

void GroundTruthCsv::open(const std::string& path, const mjModel* m) {
  close();
  body_names_.assign(static_cast<std::size_t>(m->nbody), "");
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    body_names_[static_cast<std::size_t>(b)] = name ? name : "body" + std::to_string(b);
  }
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot create '" + path + "'");
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
  std::fputs(
      "t_s,base_x_m,base_y_m,base_z_m,base_yaw_rad,base_pitch_rad,base_roll_rad,"
      "pelvis_height_m,com_x_m,com_y_m,com_z_m,com_vx_mps,com_vy_mps,com_vz_mps,"
      "dcm_x_m,dcm_y_m,"
      "l_sole_x_m,l_sole_y_m,l_sole_z_m,l_sole_yaw_rad,l_fx_N,l_fy_N,l_fz_N,l_contact,"
      "r_sole_x_m,r_sole_y_m,r_sole_z_m,r_sole_yaw_rad,r_fx_N,r_fy_N,r_fz_N,r_contact,"
      "non_foot_contact,non_foot_contact_bodies\n",
      f_);
}

void GroundTruthCsv::write(const GroundTruthSample& s) {
  if (!f_) return;
  std::fprintf(f_,
               "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.6f,%.6f",
               s.t_s, s.base_pos_m[0], s.base_pos_m[1], s.base_pos_m[2], s.yaw_rad, s.pitch_rad,
               s.roll_rad, s.base_pos_m[2], s.com_m[0], s.com_m[1], s.com_m[2], s.com_vel_mps[0],
               s.com_vel_mps[1], s.com_vel_mps[2], s.dcm_m[0], s.dcm_m[1]);
  for (const FootTruth* f : {&s.left, &s.right}) {
    std::fprintf(f_, ",%.6f,%.6f,%.6f,%.6f,%.3f,%.3f,%.3f,%d", f->sole_pos_m[0], f->sole_pos_m[1],
                 f->sole_pos_m[2], f->yaw_rad, f->contact_force_N[0], f->contact_force_N[1],
                 f->contact_force_N[2], f->in_contact ? 1 : 0);
  }
  std::fprintf(f_, ",%d,", s.non_foot_contact ? 1 : 0);
  // Body names separated by ';' (a CSV field without quoting), "" when none.
  bool first = true;
  for (std::size_t b = 0; b < body_names_.size(); ++b) {
    if (!(s.non_foot_contact_bodies & (std::uint64_t{1} << b))) continue;
    if (!first) std::fputc(';', f_);
    std::fputs(body_names_[b].c_str(), f_);
    first = false;
  }
  std::fputc('\n', f_);
}

void GroundTruthCsv::close() {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
  }
}

}  // namespace stride::sim
