// ComOffsetEstimator (control/com_offset_estimator.hpp): from a static robot's measured ZMP it
// learns the model CoM's error in the pelvis heading frame, and learns nothing from samples that
// are not static.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stride/control/com_offset_estimator.hpp"

namespace stride::control {
namespace {

constexpr double kDt = 0.002;

// Standing still for `seconds`, the true CoM `offset_heading` (heading frame) off the model's.
void stand(ComOffsetEstimator& e, const Eigen::Vector2d& offset_heading, double heading,
           double seconds, const Eigen::Vector2d& com_velocity = Eigen::Vector2d::Zero(),
           bool both_feet = true) {
  const Eigen::Vector2d com(0.3, -0.2);
  const Eigen::Vector2d zmp = com + Eigen::Rotation2Dd(heading) * offset_heading;
  for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) {
    e.update(zmp, com, com_velocity, heading, both_feet, kDt);
  }
}

TEST(ComOffsetEstimator, LearnsTheStaticOffsetInTheHeadingFrame) {
  for (const double heading : {0.0, 1.2, -2.5}) {
    ComOffsetEstimator e;
    const Eigen::Vector2d offset(0.012, -0.008);
    stand(e, offset, heading, 1.0);
    // One time constant: 1 - 1/e of the way.
    EXPECT_NEAR(e.offset_heading_m().x(), offset.x() * (1.0 - std::exp(-1.0)), 2e-4);
    stand(e, offset, heading, 8.0);
    EXPECT_LT((e.offset_heading_m() - offset).norm(), 1e-5) << "heading " << heading;
  }
}

TEST(ComOffsetEstimator, LearnsNothingFromAMovingRobotOneFootOrBadSamples) {
  ComOffsetEstimator e;
  const Eigen::Vector2d offset(0.01, 0.01);
  stand(e, offset, 0.0, 5.0, Eigen::Vector2d(0.05, 0.0));      // the CoM moving: walking, pushed
  stand(e, offset, 0.0, 5.0, Eigen::Vector2d::Zero(), false);  // one foot
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.update(Eigen::Vector2d(nan, 0.0), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.0, true,
           kDt);
  e.update(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), nan, true,
           kDt);
  e.update(Eigen::Vector2d(0.01, 0.0), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.0, true,
           -kDt);
  EXPECT_EQ(e.offset_heading_m(), Eigen::Vector2d::Zero());
  stand(e, offset, 0.0, 8.0);
  EXPECT_LT((e.offset_heading_m() - offset).norm(), 1e-5);
  e.reset();
  EXPECT_EQ(e.offset_heading_m(), Eigen::Vector2d::Zero());
}

TEST(ComOffsetEstimator, ClampsWhatCannotBeAModelErrorAndRejectsBadParameters) {
  ComOffsetParams p;
  p.offset_max_m = 0.03;
  ComOffsetEstimator e(p);
  stand(e, Eigen::Vector2d(0.2, 0.0), 0.0, 10.0);  // a broken F/T sensor, not a model
  EXPECT_NEAR(e.offset_heading_m().norm(), 0.03, 1e-12);
  p.offset_max_m = 0.0;  // off
  ComOffsetEstimator off(p);
  stand(off, Eigen::Vector2d(0.01, 0.0), 0.0, 5.0);
  EXPECT_EQ(off.offset_heading_m(), Eigen::Vector2d::Zero());
  for (auto bad : {ComOffsetParams{0.0, 0.02, 0.05}, ComOffsetParams{1.0, -1.0, 0.05},
                   ComOffsetParams{1.0, 0.02, -0.1}}) {
    EXPECT_THROW(ComOffsetEstimator{bad}, std::invalid_argument);
  }
}

}  // namespace
}  // namespace stride::control
