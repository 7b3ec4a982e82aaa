// A small convex polygon of fixed capacity, stored inline (never allocates): the support polygon
// of the stabilizer (the convex hull of the contacting foot rectangles) and the foot footprints of
// the stepping limits' self-collision test.
//
// Methods: convex hull by Andrew's monotone chain (A. M. Andrew, "Another efficient algorithm for
// convex hulls in two dimensions", Inf. Proc. Letters 9(5), 1979); nearest point of a convex
// polygon by projection onto its edges; overlap of two convex polygons by the separating axis
// theorem (the largest gap between their projections on any edge normal; S. Gottschalk et al.,
// "OBBTree", SIGGRAPH 1996). Vertices are kept counter-clockwise.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>

#include "stride/control/footstep.hpp"

namespace stride::control {

class ConvexPolygon {
 public:
  // Two foot rectangles (8 corners) with room to spare.
  static constexpr std::size_t kMaxVertices = 16;

  ConvexPolygon() = default;

  // Rectangle of length_m along the x axis of world_T_centre and width_m along its y axis.
  static ConvexPolygon rectangle(const Pose2& world_T_centre, double length_m, double width_m);

  // Convex hull of the points (at most 2 * kMaxVertices; extra points are ignored). Collinear
  // and duplicate points are dropped; fewer than 3 distinct points give a point or a segment.
  static ConvexPolygon hull(std::span<const Eigen::Vector2d> points);

  // Convex hull of two polygons (the support polygon of two feet).
  static ConvexPolygon hull(const ConvexPolygon& a, const ConvexPolygon& b);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Eigen::Vector2d& vertex(std::size_t i) const { return vertices_[i]; }

  // True when p is inside or on the boundary (within tolerance_m).
  bool contains(const Eigen::Vector2d& p, double tolerance_m = 1e-12) const;

  // The point of the polygon nearest to p (p itself when inside).
  Eigen::Vector2d project(const Eigen::Vector2d& p) const;

  // Distance from p to the boundary: negative inside, positive outside.
  double signed_distance(const Eigen::Vector2d& p) const;

  // Area centroid (vertex mean for points and segments).
  Eigen::Vector2d centroid() const;

  double area() const;

  // Separating-axis gap: the largest distance between the projections of a and b on any edge
  // normal of either. Positive: separated by at least that much (a lower bound on the Euclidean
  // distance, exact along an axis); zero or negative: overlapping (minus the smallest penetration
  // along the tested axes). Both polygons need at least 3 vertices.
  static double separation(const ConvexPolygon& a, const ConvexPolygon& b);

 private:
  std::array<Eigen::Vector2d, kMaxVertices> vertices_{};
  std::size_t size_ = 0;
};

}  // namespace stride::control
