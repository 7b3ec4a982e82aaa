// firmware::check_command and check_stamp: what may reach the cycle.
#include "stride/firmware/command_validation.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>

namespace stride::firmware {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string check(const Command& c, const control::StanceFeet* feet = nullptr) {
  std::array<char, 256> buf{};
  const CommandLimits limits;
  const char* why = check_command(c, limits, feet, buf);
  return why ? why : "";
}

FootstepPlanCommand plan(std::initializer_list<Footstep> steps) {
  FootstepPlanCommand p;
  for (const Footstep& s : steps) p.steps[p.num_steps++] = s;
  return p;
}

TEST(CommandValidation, SimpleCommandsPass) {
  EXPECT_EQ(check(ArmCommand{}), "");
  EXPECT_EQ(check(EStopCommand{}), "");
  EXPECT_EQ(check(WalkVelocityCommand{0.2, 0.0, 0.1, 2.0}), "");
  EXPECT_EQ(check(WalkVelocityCommand{0.2, 0.0, 0.1, 0.0}), "");  // open-ended
  EXPECT_EQ(check(GoalCommand{{1.0, 0.5, 0.3}}), "");
}

TEST(CommandValidation, NonFiniteAndOutOfRangeAreRefused) {
  EXPECT_NE(check(WalkVelocityCommand{kNan, 0, 0, 1}), "");
  EXPECT_NE(check(WalkVelocityCommand{0, 0, kInf, 1}), "");
  EXPECT_NE(check(WalkVelocityCommand{0, 0, 0, kNan}), "");
  EXPECT_NE(check(WalkVelocityCommand{0, 0, 0, -1}), "");
  EXPECT_NE(check(WalkVelocityCommand{1.5, 0, 0, 1}).find("m/s"), std::string::npos);
  EXPECT_NE(check(WalkVelocityCommand{0, 0, 2.5, 1}).find("rad/s"), std::string::npos);
  EXPECT_NE(check(WalkVelocityCommand{0.1, 0, 0, 1e6}).find("duration_s"), std::string::npos);
  EXPECT_NE(check(GoalCommand{{kNan, 0, 0}}), "");
  EXPECT_NE(check(GoalCommand{{0, 0, 4.0}}).find("yaw"), std::string::npos);
  EXPECT_NE(check(GoalCommand{{100, 0, 0}}).find("50"), std::string::npos);
}

TEST(CommandValidation, LocalizationNeedsAFiniteUsableCovariance) {
  LocalizationPoseCommand l;
  l.stamp_ns = 1;
  l.world_frame_pose = {1.0, 2.0, 0.1};
  l.covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  EXPECT_EQ(check(l), "");
  l.covariance[1] = 1e-5;  // not symmetric
  EXPECT_NE(check(l).find("symmetric"), std::string::npos);
  l.covariance[3] = 1e-5;
  EXPECT_EQ(check(l), "");
  l.covariance[1] = l.covariance[3] = 1e-3;  // |c01| > sqrt(c00 c11)
  EXPECT_NE(check(l), "");
  l.covariance = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
  EXPECT_NE(check(l), "");
  l.covariance = {1, 0, 0, 0, 1, 0, 0, 0, kNan};
  EXPECT_NE(check(l), "");
  l.covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  l.world_frame_pose.yaw_rad = 7.0;
  EXPECT_NE(check(l), "");
}

TEST(CommandValidation, FootstepPlansGoThroughTheSteppingLimits) {
  const Footstep l1{Side::kLeft, {0.10, 0.10, 0.0}};
  const Footstep r1{Side::kRight, {0.20, -0.10, 0.0}};
  const Footstep l2{Side::kLeft, {0.30, 0.10, 0.0}};
  EXPECT_EQ(check(plan({l1, r1, l2})), "");
  // Too far forward from the other foot (max 0.25 m).
  const Footstep far{Side::kRight, {0.60, -0.10, 0.0}};
  const std::string why = check(plan({l1, far}));
  EXPECT_NE(why.find("step 1"), std::string::npos) << why;
  EXPECT_NE(why.find("forward"), std::string::npos) << why;
  // Crossing the feet.
  EXPECT_NE(check(plan({l1, Footstep{Side::kRight, {0.2, 0.15, 0.0}}})), "");
  // The same foot twice is fine (each step against the other foot's last pose).
  EXPECT_EQ(check(plan({l1, Footstep{Side::kLeft, {0.15, 0.10, 0.0}}})), "");
  // Timing: a single support below the minimum (0.3 s).
  FootstepPlanCommand fast = plan({l1, r1});
  fast.step_duration_s = 0.4;
  fast.double_support_s = 0.2;
  EXPECT_NE(check(fast).find("single support"), std::string::npos);
  FootstepPlanCommand slow = plan({l1, r1});
  slow.step_duration_s = 20.0;
  EXPECT_NE(check(slow), "");
  // Values.
  EXPECT_NE(check(plan({Footstep{Side::kLeft, {kNan, 0.1, 0.0}}})), "");
  EXPECT_NE(check(FootstepPlanCommand{}), "");  // empty
}

TEST(CommandValidation, WithStandingFeetTheFirstStepIsCheckedToo) {
  const control::StanceFeet feet{{0.0, 0.1, 0.0}, {0.0, -0.1, 0.0}};
  EXPECT_EQ(check(plan({Footstep{Side::kLeft, {0.10, 0.10, 0.0}}}), &feet), "");
  const std::string why = check(plan({Footstep{Side::kLeft, {0.50, 0.10, 0.0}}}), &feet);
  EXPECT_NE(why.find("step 0"), std::string::npos) << why;
  // Without the feet, a lone first step cannot be judged here (the cycle does).
  EXPECT_EQ(check(plan({Footstep{Side::kLeft, {0.50, 0.10, 0.0}}})), "");
}

TEST(CommandValidation, StampsMustBeCurrent) {
  std::array<char, 128> buf{};
  const std::int64_t now = 100'000'000'000;
  EXPECT_EQ(check_stamp(now, now - 100'000'000, 0.5, 0.05, buf), nullptr);
  EXPECT_EQ(check_stamp(now, now + 10'000'000, 0.5, 0.05, buf), nullptr);
  const char* old = check_stamp(now, now - 600'000'000, 0.5, 0.05, buf);
  ASSERT_NE(old, nullptr);
  EXPECT_NE(std::string(old).find("stale"), std::string::npos);
  EXPECT_NE(check_stamp(now, now + 100'000'000, 0.5, 0.05, buf), nullptr);
  EXPECT_NE(check_stamp(now, 0, 0.5, 0.05, buf), nullptr);
  EXPECT_NE(check_stamp(now, -5, 0.5, 0.05, buf), nullptr);
  EXPECT_NE(check_stamp(now, std::numeric_limits<std::int64_t>::min(), 0.5, 0.05, buf), nullptr);
  EXPECT_NE(check_stamp(now, std::numeric_limits<std::int64_t>::max(), 0.5, 0.05, buf), nullptr);
}

}  // namespace
}  // namespace stride::firmware
