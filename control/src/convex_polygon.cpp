#include "stride/control/convex_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stride::control {
namespace {

// z component of (b - a) x (c - a): > 0 when a, b, c turn counter-clockwise.
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

// Interval of the projections of the polygon's vertices on axis n.
void project_on_axis(const ConvexPolygon& poly, const Eigen::Vector2d& n, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const double d = poly.vertex(i).dot(n);
    *lo = std::min(*lo, d);
    *hi = std::max(*hi, d);
  }
}

// Largest gap between a and b along the unit edge normals of `edges`.
double max_gap_on_normals_of(const ConvexPolygon& edges, const ConvexPolygon& a,
                             const ConvexPolygon& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const Eigen::Vector2d e = edges.vertex((i + 1) % edges.size()) - edges.vertex(i);
    const double len = e.norm();
    if (len <= 0.0) continue;
    const Eigen::Vector2d n(e.y() / len, -e.x() / len);
    double a_lo = 0.0, a_hi = 0.0, b_lo = 0.0, b_hi = 0.0;
    project_on_axis(a, n, &a_lo, &a_hi);
    project_on_axis(b, n, &b_lo, &b_hi);
    best = std::max(best, std::max(b_lo - a_hi, a_lo - b_hi));
  }
  return best;
}

}  // namespace

ConvexPolygon ConvexPolygon::rectangle(const Pose2& world_T_centre, double length_m,
                                       double width_m) {
  const double hx = 0.5 * length_m;
  const double hy = 0.5 * width_m;
  ConvexPolygon r;
  r.vertices_[0] = transform_point(world_T_centre, {-hx, -hy});
  r.vertices_[1] = transform_point(world_T_centre, {hx, -hy});
  r.vertices_[2] = transform_point(world_T_centre, {hx, hy});
  r.vertices_[3] = transform_point(world_T_centre, {-hx, hy});
  r.size_ = 4;
  return r;
}

ConvexPolygon ConvexPolygon::hull(std::span<const Eigen::Vector2d> points) {
  // Sort a local copy lexicographically (insertion sort: n is tiny and it cannot allocate).
  std::array<Eigen::Vector2d, 2 * kMaxVertices> pts{};
  const std::size_t n = std::min(points.size(), pts.size());
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d p = points[i];
    std::size_t j = i;
    while (j > 0 &&
           (pts[j - 1].x() > p.x() || (pts[j - 1].x() == p.x() && pts[j - 1].y() > p.y()))) {
      pts[j] = pts[j - 1];
      --j;
    }
    pts[j] = p;
  }
  ConvexPolygon h;
  if (n == 0) return h;
  // Monotone chain: lower hull left to right, then upper hull right to left. Non-left turns
  // (cross <= 0) are popped, which also removes collinear and duplicate points.
  std::array<Eigen::Vector2d, 2 * (2 * kMaxVertices) + 1> chain{};
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(chain[k - 2], chain[k - 1], pts[i]) <= 0.0) --k;
    chain[k++] = pts[i];
  }
  for (std::size_t i = n - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(chain[k - 2], chain[k - 1], pts[i]) <= 0.0) --k;
    chain[k++] = pts[i];
  }
  // The last point repeats the first (unless everything collapsed onto one point).
  std::size_t count = k > 1 ? k - 1 : k;
  count = std::min(count, kMaxVertices);
  for (std::size_t i = 0; i < count; ++i) h.vertices_[i] = chain[i];
  h.size_ = count;
  return h;
}

ConvexPolygon ConvexPolygon::hull(const ConvexPolygon& a, const ConvexPolygon& b) {
  std::array<Eigen::Vector2d, 2 * kMaxVertices> pts{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size_; ++i) pts[n++] = a.vertices_[i];
  for (std::size_t i = 0; i < b.size_; ++i) pts[n++] = b.vertices_[i];
  return hull(std::span<const Eigen::Vector2d>(pts.data(), n));
}

bool ConvexPolygon::contains(const Eigen::Vector2d& p, double tolerance_m) const {
  if (size_ == 0) return false;
  if (size_ < 3) return (project(p) - p).norm() <= tolerance_m;
  for (std::size_t i = 0; i < size_; ++i) {
    const Eigen::Vector2d& a = vertices_[i];
    const Eigen::Vector2d& b = vertices_[(i + 1) % size_];
    const double len = (b - a).norm();
    // Signed distance to the edge's supporting line, positive inside (left of a->b).
    if (len > 0.0 && cross(a, b, p) / len < -tolerance_m) return false;
  }
  return true;
}

Eigen::Vector2d ConvexPolygon::project(const Eigen::Vector2d& p) const {
  if (size_ == 0) return p;
  if (size_ == 1) return vertices_[0];
  if (size_ >= 3 && contains(p, 0.0)) return p;
  Eigen::Vector2d best = vertices_[0];
  double best_d2 = std::numeric_limits<double>::infinity();
  const std::size_t edges = size_ == 2 ? 1 : size_;
  for (std::size_t i = 0; i < edges; ++i) {
    const Eigen::Vector2d q = closest_on_segment(vertices_[i], vertices_[(i + 1) % size_], p);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

double ConvexPolygon::signed_distance(const Eigen::Vector2d& p) const {
  if (size_ == 0) return std::numeric_limits<double>::infinity();
  if (size_ < 3 || !contains(p, 0.0)) return (project(p) - p).norm();
  double inside = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < size_; ++i) {
    const Eigen::Vector2d& a = vertices_[i];
    const Eigen::Vector2d& b = vertices_[(i + 1) % size_];
    const double len = (b - a).norm();
    if (len > 0.0) inside = std::min(inside, cross(a, b, p) / len);
  }
  return -inside;
}

double ConvexPolygon::area() const {
  double twice = 0.0;
  for (std::size_t i = 0; i < size_; ++i) {
    const Eigen::Vector2d& a = vertices_[i];
    const Eigen::Vector2d& b = vertices_[(i + 1) % size_];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

Eigen::Vector2d ConvexPolygon::centroid() const {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  if (size_ == 0) return mean;
  for (std::size_t i = 0; i < size_; ++i) mean += vertices_[i];
  mean /= static_cast<double>(size_);
  const double a = area();
  if (size_ < 3 || std::abs(a) <= 1e-15) return mean;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < size_; ++i) {
    // Shift to the mean first: keeps the products small and the sum well conditioned.
    const Eigen::Vector2d p = vertices_[i] - mean;
    const Eigen::Vector2d q = vertices_[(i + 1) % size_] - mean;
    const double w = p.x() * q.y() - q.x() * p.y();
    c += (p + q) * w;
  }
  return mean + c / (6.0 * a);
}

double ConvexPolygon::separation(const ConvexPolygon& a, const ConvexPolygon& b) {
  return std::max(max_gap_on_normals_of(a, a, b), max_gap_on_normals_of(b, a, b));
}

}  // namespace stride::control
