#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "stride/control/convex_polygon.hpp"

namespace stride::control {
namespace {

TEST(ConvexPolygon, RectangleIsCounterClockwiseWithItsArea) {
  const ConvexPolygon r = ConvexPolygon::rectangle({1.0, 2.0, 0.3}, 0.22, 0.11);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r.area(), 0.22 * 0.11, 1e-12);  // positive: counter-clockwise
  EXPECT_NEAR((r.centroid() - Eigen::Vector2d(1.0, 2.0)).norm(), 0.0, 1e-12);
}

TEST(ConvexPolygon, HullDropsInteriorAndCollinearPoints) {
  const std::array<Eigen::Vector2d, 7> pts = {Eigen::Vector2d(0, 0),     Eigen::Vector2d(1, 0),
                                              Eigen::Vector2d(1, 1),     Eigen::Vector2d(0, 1),
                                              Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.5, 0.0),
                                              Eigen::Vector2d(1, 1)};
  const ConvexPolygon h = ConvexPolygon::hull(pts);
  EXPECT_EQ(h.size(), 4u);
  EXPECT_NEAR(h.area(), 1.0, 1e-12);
}

TEST(ConvexPolygon, HullOfTwoFeetContainsBothAndTheGapBetween) {
  const ConvexPolygon l = ConvexPolygon::rectangle({0.1, 0.1, 0.0}, 0.22, 0.11);
  const ConvexPolygon r = ConvexPolygon::rectangle({-0.05, -0.1, 0.2}, 0.22, 0.11);
  const ConvexPolygon h = ConvexPolygon::hull(l, r);
  for (std::size_t i = 0; i < l.size(); ++i) EXPECT_TRUE(h.contains(l.vertex(i), 1e-12));
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_TRUE(h.contains(r.vertex(i), 1e-12));
  EXPECT_TRUE(h.contains({0.02, 0.0}));
  EXPECT_GT(h.area(), l.area() + r.area());
}

TEST(ConvexPolygon, ProjectionIsTheNearestPoint) {
  const ConvexPolygon r = ConvexPolygon::rectangle({0.0, 0.0, 0.0}, 2.0, 1.0);
  EXPECT_TRUE(r.project({0.3, 0.2}).isApprox(Eigen::Vector2d(0.3, 0.2)));
  EXPECT_TRUE(r.project({3.0, 0.2}).isApprox(Eigen::Vector2d(1.0, 0.2)));
  EXPECT_TRUE(r.project({3.0, 2.0}).isApprox(Eigen::Vector2d(1.0, 0.5)));
  EXPECT_NEAR(r.signed_distance({0.0, 0.0}), -0.5, 1e-12);
  EXPECT_NEAR(r.signed_distance({0.0, 1.5}), 1.0, 1e-12);
  // Rotated: brute force over the boundary agrees with the projection.
  const ConvexPolygon q = ConvexPolygon::rectangle({0.2, -0.1, 0.7}, 0.22, 0.11);
  for (int k = 0; k < 17; ++k) {
    const double angle = 0.37 * k;
    const Eigen::Vector2d p(0.2 + 0.3 * std::cos(angle), -0.1 + 0.3 * std::sin(angle));
    const Eigen::Vector2d proj = q.project(p);
    double best = 1e9;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Eigen::Vector2d& a0 = q.vertex(i);
      const Eigen::Vector2d& a1 = q.vertex((i + 1) % q.size());
      for (int j = 0; j <= 2000; ++j) {
        best = std::min(best, (a0 + (a1 - a0) * (j / 2000.0) - p).norm());
      }
    }
    EXPECT_NEAR((proj - p).norm(), best, 1e-4);
    EXPECT_TRUE(q.contains(proj, 1e-12));
  }
}

TEST(ConvexPolygon, SeparationOfRectangles) {
  const ConvexPolygon a = ConvexPolygon::rectangle({0.0, 0.0, 0.0}, 0.22, 0.11);
  EXPECT_NEAR(ConvexPolygon::separation(a, ConvexPolygon::rectangle({0.0, 0.2, 0.0}, 0.22, 0.11)),
              0.09, 1e-12);
  EXPECT_LT(ConvexPolygon::separation(a, ConvexPolygon::rectangle({0.05, 0.05, 0.4}, 0.22, 0.11)),
            0.0);
  // Turned toward the other foot: the corner comes closer than the centres suggest.
  const double turned =
      ConvexPolygon::separation(a, ConvexPolygon::rectangle({0.0, 0.15, -0.3}, 0.22, 0.11));
  EXPECT_LT(turned, 0.04);
}

}  // namespace
}  // namespace stride::control
