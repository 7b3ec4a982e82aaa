// The latest-value command buffer: validation before anything is stored, newest value per kind,
// submission order across kinds, and a producer thread racing the consumer.
#include "stride/firmware/command_buffer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

namespace stride::firmware {
namespace {

const char* submit(CommandBuffer& b, const Command& c) {
  const char* reason = nullptr;
  return b.submit(0, c, &reason) ? nullptr : reason;
}

TEST(CommandBuffer, ValidatesBeforeStoring) {
  CommandBuffer b;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(submit(b, WalkVelocityCommand{nan, 0, 0, 0}), "walk_velocity: non-finite velocity");
  EXPECT_STREQ(submit(b, WalkVelocityCommand{0.1, 0, 0, -1.0}),
               "walk_velocity: duration_s must be >= 0");
  EXPECT_STREQ(submit(b, GoalCommand{{1.0, INFINITY, 0.0}}), "goal: non-finite pose");
  FootstepPlanCommand empty;
  EXPECT_STREQ(submit(b, empty), "footsteps: empty plan");
  FootstepPlanCommand big;
  big.num_steps = kMaxPlanSteps + 1;
  EXPECT_NE(submit(b, big), nullptr);
  LocalizationPoseCommand loc;
  loc.covariance[4] = -1.0;
  EXPECT_STREQ(submit(b, loc), "localization: negative variance");
  EXPECT_EQ(b.rejected(CommandKind::kWalkVelocity), 2u);
  CommandBatch batch;
  b.poll(batch);
  EXPECT_EQ(batch.size, 0u);  // nothing rejected reached the cycle
}

TEST(CommandBuffer, NewestPerKindOldestFirstAcrossKinds) {
  CommandBuffer b;
  EXPECT_EQ(submit(b, WalkVelocityCommand{0.1, 0, 0, 0}), nullptr);
  EXPECT_EQ(submit(b, EStopCommand{}), nullptr);
  EXPECT_EQ(submit(b, WalkVelocityCommand{0.3, 0, 0, 0}), nullptr);  // replaces 0.1
  EXPECT_EQ(submit(b, ArmCommand{}), nullptr);
  CommandBatch batch;
  b.poll(batch);
  ASSERT_EQ(batch.size, 3u);
  EXPECT_EQ(kind_of(batch.items[0]->command), CommandKind::kEStop);
  EXPECT_EQ(kind_of(batch.items[1]->command), CommandKind::kWalkVelocity);
  EXPECT_DOUBLE_EQ(std::get<WalkVelocityCommand>(batch.items[1]->command).vx_mps, 0.3);
  EXPECT_EQ(kind_of(batch.items[2]->command), CommandKind::kArm);
  EXPECT_LT(batch.items[0]->seq, batch.items[1]->seq);
  b.poll(batch);
  EXPECT_EQ(batch.size, 0u);  // taken once
  EXPECT_EQ(b.accepted(CommandKind::kWalkVelocity), 2u);
}

TEST(CommandBuffer, KindNamesMatchTheVariant) {
  EXPECT_EQ(kind_of(Command{FootstepPlanCommand{}}), CommandKind::kFootsteps);
  EXPECT_STREQ(to_string(CommandKind::kWalkVelocity), "walk_velocity");
  EXPECT_STREQ(to_string(CommandKind::kEStop), "estop");
}

TEST(CommandBuffer, ConcurrentProducerNeverTearsAValue) {
  // A producer writes velocity commands whose three fields agree; the consumer polls as the cycle
  // would and must only ever see consistent, increasing values.
  CommandBuffer b;
  std::atomic<bool> done{false};
  constexpr int kN = 200'000;
  std::thread producer([&] {
    for (int i = 1; i <= kN; ++i) {
      const double v = i;
      const char* reason = nullptr;
      b.submit(0, WalkVelocityCommand{v, -v, 2 * v, 0.0}, &reason);
    }
    done = true;
  });
  CommandBatch batch;
  double last = 0.0;
  std::uint64_t last_seq = 0, seen = 0;
  for (;;) {
    const bool finished = done.load();
    b.poll(batch);
    for (std::size_t i = 0; i < batch.size; ++i) {
      const auto& v = std::get<WalkVelocityCommand>(batch.items[i]->command);
      ASSERT_EQ(v.vy_mps, -v.vx_mps);
      ASSERT_EQ(v.wz_radps, 2 * v.vx_mps);
      ASSERT_GT(v.vx_mps, last);
      ASSERT_GT(batch.items[i]->seq, last_seq);
      last = v.vx_mps;
      last_seq = batch.items[i]->seq;
      ++seen;
    }
    if (finished && batch.size == 0) break;
  }
  producer.join();
  EXPECT_EQ(last, static_cast<double>(kN));  // the newest value always arrives
  EXPECT_GT(seen, 0u);
}

}  // namespace
}  // namespace stride::firmware
