#include "stride/control/dcm_stabilizer.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {
namespace {

// Below this the split is exact for any practical purpose (a micrometre of CoP).
constexpr double kExact_m = 1e-6;

struct Pair {
  Eigen::Vector2d left;
  Eigen::Vector2d right;
  double residual;
};

// For a fixed share alpha of the right foot: CoPs a in L, b in R minimising
// |(1 - alpha) a + alpha b - zmp|, by block coordinate descent (each block is a projection onto
// a convex polygon; the objective is strictly convex in each block, so it converges).
Pair best_pair(const Eigen::Vector2d& zmp, const ConvexPolygon& L, const ConvexPolygon& R,
               double alpha) {
  constexpr int kIterations = 16;
  Pair p{L.project(zmp), R.project(zmp), 0.0};
  if (alpha <= 1e-9) {
    p.residual = (p.left - zmp).norm();
    return p;
  }
  if (alpha >= 1.0 - 1e-9) {
    p.residual = (p.right - zmp).norm();
    return p;
  }
  for (int i = 0; i < kIterations; ++i) {
    p.left = L.project((zmp - alpha * p.right) / (1.0 - alpha));
    p.right = R.project((zmp - (1.0 - alpha) * p.left) / alpha);
    p.residual = ((1.0 - alpha) * p.left + alpha * p.right - zmp).norm();
    if (p.residual <= kExact_m) break;
  }
  return p;
}

FootWrenchTarget target(const Pose2& sole, const Eigen::Vector2d& cop, double share, double fz) {
  return {share > 0.0, share, share * fz, cop, inverse_transform_point(sole, cop)};
}

}  // namespace

WrenchSplit distribute(const Eigen::Vector2d& zmp, const Pose2& left_sole, const ConvexPolygon& L,
                       const Pose2& right_sole, const ConvexPolygon& R, double fz_total_N) {
  const double d_left = (L.project(zmp) - zmp).norm();
  const double d_right = (R.project(zmp) - zmp).norm();
  const double alpha0 = d_left + d_right > 0.0 ? d_left / (d_left + d_right) : 0.5;
  double alpha = alpha0;
  Pair pair = best_pair(zmp, L, R, alpha);
  if (pair.residual > kExact_m) {
    // The distance ratio has no exact split: search the share that has one and is nearest the
    // ratio. residual(alpha) is the distance from zmp to (1 - alpha) L + alpha R, convex in
    // alpha, so residual + eps |alpha - alpha0| is convex too; golden-section search finds it.
    constexpr double kPull_m = 1e-3;  // per unit of share: small next to any real residual
    constexpr double kGolden = 0.6180339887498949;
    auto cost = [&](double a) {
      return best_pair(zmp, L, R, a).residual + kPull_m * std::abs(a - alpha0);
    };
    double lo = 0.0, hi = 1.0;
    double m1 = hi - kGolden * (hi - lo), m2 = lo + kGolden * (hi - lo);
    double c1 = cost(m1), c2 = cost(m2);
    for (int i = 0; i < 30; ++i) {
      if (c1 <= c2) {
        hi = m2;
        m2 = m1;
        c2 = c1;
        m1 = hi - kGolden * (hi - lo);
        c1 = cost(m1);
      } else {
        lo = m1;
        m1 = m2;
        c1 = c2;
        m2 = lo + kGolden * (hi - lo);
        c2 = cost(m2);
      }
    }
    const double candidate = 0.5 * (lo + hi);
    const Pair p = best_pair(zmp, L, R, candidate);
    if (p.residual < pair.residual) {
      alpha = candidate;
      pair = p;
    }
  }
  WrenchSplit split;
  split.left = target(left_sole, pair.left, 1.0 - alpha, fz_total_N);
  split.right = target(right_sole, pair.right, alpha, fz_total_N);
  split.residual_m = ((1.0 - alpha) * pair.left + alpha * pair.right - zmp).norm();
  return split;
}

DcmStabilizer::DcmStabilizer(const DcmStabilizerParams& params) : params_(params) {}

ConvexPolygon DcmStabilizer::support_polygon(const StabilizerInput& in) const {
  const double l = std::max(params_.foot_length_m - 2.0 * params_.support_margin_m, 0.0);
  const double w = std::max(params_.foot_width_m - 2.0 * params_.support_margin_m, 0.0);
  ConvexPolygon left = ConvexPolygon::rectangle(in.left_sole, l, w);
  ConvexPolygon right = ConvexPolygon::rectangle(in.right_sole, l, w);
  if (in.left_support && in.right_support) return ConvexPolygon::hull(left, right);
  if (in.left_support) return left;
  if (in.right_support) return right;
  return {};
}

StabilizerOutput DcmStabilizer::update(const StabilizerInput& in) {
  StabilizerOutput out;
  const DcmStabilizerParams& p = params_;
  const double omega = in.omega_radps > 1e-3 ? in.omega_radps : 1e-3;
  const double dt = std::isfinite(in.dt_s) && in.dt_s > 0.0 ? in.dt_s : 0.0;
  const Eigen::Vector2d e = in.xi_m - in.xi_ref_m;
  const double gain_p = 1.0 + p.kp_per_s / omega;
  const double gain_i = p.ki_per_s2 / omega;
  const ConvexPolygon polygon = support_polygon(in);

  // ESCHER Sec. IV-C: no integral action in single support and heel-strike (frozen, held).
  out.integrating = in.phase == SupportPhase::kDoubleSupport && dt > 0.0 && e.allFinite();
  Eigen::Vector2d integral = integral_;
  if (out.integrating) {
    const double leak = p.integral_leak_time_s > 0.0 ? std::exp(-dt / p.integral_leak_time_s) : 1.0;
    const Eigen::Vector2d leaked = integral_ * leak;
    integral = leaked + e * dt;
    const double n = integral.norm();
    if (n > p.integral_limit_m_s) integral *= p.integral_limit_m_s / n;
    // Conditional integration: while the ZMP is saturated, an integral that grows only winds up.
    const Eigen::Vector2d z = in.cop_ref_m + gain_p * e + gain_i * integral;
    if (!polygon.empty() && !polygon.contains(z) && integral.norm() > integral_.norm()) {
      integral = leaked;
    }
  }
  integral_ = integral;

  out.dcm_error_m = e;
  out.integral_m_s = integral_;
  const bool apply_integral =
      out.integrating || in.phase == SupportPhase::kDoubleSupport || p.apply_frozen_integral;
  out.zmp_unclamped_m = in.cop_ref_m + gain_p * e;
  if (apply_integral) out.zmp_unclamped_m += gain_i * integral_;
  out.zmp_m = polygon.empty() ? out.zmp_unclamped_m : polygon.project(out.zmp_unclamped_m);
  out.saturated = (out.zmp_m - out.zmp_unclamped_m).norm() > 0.0;

  const double fz = p.mass_kg * (p.gravity_mps2 + in.com_acc_z_mps2);
  const double l = std::max(p.foot_length_m - 2.0 * p.support_margin_m, 0.0);
  const double w = std::max(p.foot_width_m - 2.0 * p.support_margin_m, 0.0);
  if (in.left_support && in.right_support) {
    out.feet = distribute(out.zmp_m, in.left_sole, ConvexPolygon::rectangle(in.left_sole, l, w),
                          in.right_sole, ConvexPolygon::rectangle(in.right_sole, l, w), fz);
  } else if (in.left_support) {
    out.feet.left = target(in.left_sole, out.zmp_m, 1.0, fz);
    out.feet.right = target(in.right_sole, translation(in.right_sole), 0.0, fz);
  } else if (in.right_support) {
    out.feet.right = target(in.right_sole, out.zmp_m, 1.0, fz);
    out.feet.left = target(in.left_sole, translation(in.left_sole), 0.0, fz);
  }
  return out;
}

}  // namespace stride::control
