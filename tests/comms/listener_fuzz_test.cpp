// Random and malformed commands thrown at the command listener: nothing crashes, every command
// gets a verdict, and nothing invalid reaches the firmware's buffer. "Invalid" is judged here by
// an independent statement of the rules (finite, in range, current stamp, each step feasible
// from the other foot through control::SteppingLimits), not by the listener's own code.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "stride/comms/command_listener.hpp"
#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride/control/stepping_limits.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;

constexpr std::int64_t kNow = 1'000'000'000'000;  // the robot's clock, frozen for the test

// The buffer behind a check of what gets through: the invariants the cycle relies on.
class GuardedSink final : public firmware::CommandSink {
 public:
  explicit GuardedSink(firmware::CommandLimits limits) : limits_(limits), steps_(limits.stepping) {}

  bool submit(std::int64_t now_ns, const firmware::Command& c, const char** reason) override {
    ++reached;
    if (now_ns != kNow) ++violations;
    if (!valid(c)) ++violations;
    return buffer_.submit(now_ns, c, reason);
  }

  std::uint64_t reached = 0;
  std::uint64_t violations = 0;

 private:
  static bool fin(double x) { return std::isfinite(x); }
  bool valid(const firmware::Command& c) const {
    constexpr double kPi = std::numbers::pi;
    if (const auto* v = std::get_if<firmware::WalkVelocityCommand>(&c)) {
      return fin(v->vx_mps) && fin(v->vy_mps) && fin(v->wz_radps) && fin(v->duration_s) &&
             std::abs(v->vx_mps) <= 1.0 && std::abs(v->vy_mps) <= 1.0 &&
             std::abs(v->wz_radps) <= 2.0 && v->duration_s >= 0.0 && v->duration_s <= 600.0;
    }
    if (const auto* g = std::get_if<firmware::GoalCommand>(&c)) {
      const firmware::Pose2d& p = g->world_goal;
      return fin(p.x_m) && fin(p.y_m) && fin(p.yaw_rad) && std::abs(p.yaw_rad) <= kPi &&
             std::hypot(p.x_m, p.y_m) <= 50.0;
    }
    if (const auto* l = std::get_if<firmware::LocalizationPoseCommand>(&c)) {
      const double age_s = static_cast<double>(kNow - l->stamp_ns) * 1e-9;
      if (!(age_s <= limits_.localization_max_age_s && -age_s <= limits_.max_future_s)) {
        return false;
      }
      for (double x : l->covariance) {
        if (!fin(x)) return false;
      }
      for (int i = 0; i < 3; ++i) {
        if (l->covariance[static_cast<std::size_t>(4 * i)] < 0.0) return false;
      }
      const firmware::Pose2d& p = l->world_frame_pose;
      return fin(p.x_m) && fin(p.y_m) && fin(p.yaw_rad) && std::abs(p.yaw_rad) <= kPi;
    }
    if (const auto* p = std::get_if<firmware::FootstepPlanCommand>(&c)) {
      if (p->num_steps == 0 || p->num_steps > firmware::kMaxPlanSteps) return false;
      if (!fin(p->step_duration_s) || !fin(p->double_support_s) || p->step_duration_s < 0.0 ||
          p->double_support_s < 0.0 || p->step_duration_s > 10.0) {
        return false;
      }
      const control::Footstep* last[2] = {nullptr, nullptr};
      std::vector<control::Footstep> steps(p->num_steps);
      for (std::size_t i = 0; i < p->num_steps; ++i) {
        const firmware::Footstep& s = p->steps[i];
        if (s.side != firmware::Side::kLeft && s.side != firmware::Side::kRight) return false;
        if (!fin(s.world_sole.x_m) || !fin(s.world_sole.y_m) || !fin(s.world_sole.yaw_rad)) {
          return false;
        }
        steps[i].side = s.side == firmware::Side::kLeft ? control::Side::kLeft
                                                        : control::Side::kRight;
        steps[i].world_T_sole = {s.world_sole.x_m, s.world_sole.y_m, s.world_sole.yaw_rad};
        const auto other = static_cast<std::size_t>(control::opposite(steps[i].side));
        if (last[other] != nullptr && !steps_.check(*last[other], steps[i]).ok) return false;
        last[static_cast<std::size_t>(steps[i].side)] = &steps[i];
      }
      return true;
    }
    return true;  // arm, stand, damp, estop
  }

  firmware::CommandLimits limits_;
  control::SteppingLimits steps_;
  firmware::CommandBuffer buffer_;
};

// Values that break naive code, mixed with plausible ones so that some commands pass.
class Chaos {
 public:
  explicit Chaos(std::uint64_t seed) : rng_(seed) {}
  double value(double typical) {
    switch (pick(12)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -std::numeric_limits<double>::infinity();
      case 3: return std::numeric_limits<double>::max();
      case 4: return std::numeric_limits<double>::denorm_min();
      case 5: return -0.0;
      case 6: return uniform(-1e6, 1e6);
      default: return uniform(-typical, typical);
    }
  }
  std::int64_t stamp() {
    switch (pick(8)) {
      case 0: return 0;
      case 1: return -static_cast<std::int64_t>(rng_() >> 1);
      case 2: return static_cast<std::int64_t>(rng_() >> 1);
      case 3: return kNow - 5'000'000'000;  // stale
      case 4: return kNow + 1'000'000'000;  // future
      default: return kNow - static_cast<std::int64_t>(uniform(0.0, 0.3e9));
    }
  }
  std::size_t pick(std::size_t n) { return static_cast<std::size_t>(rng_() % n); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }

 private:
  std::mt19937_64 rng_;
};

template <class M>
void stamp(M& m, Chaos& c) {
  m.header().stamp(to_time(c.stamp()));
}

msg::WalkVelocityCommand walk(Chaos& c) {
  msg::WalkVelocityCommand m;
  stamp(m, c);
  m.vx_mps(c.value(1.2));
  m.vy_mps(c.value(1.2));
  m.wz_radps(c.value(2.5));
  m.duration_s(c.value(700));
  return m;
}
msg::GoalCommand goal(Chaos& c) {
  msg::GoalCommand m;
  stamp(m, c);
  msg::Pose2D p;
  p.x_m(c.value(60));
  p.y_m(c.value(60));
  p.yaw_rad(c.value(4));
  m.goal(p);
  return m;
}
msg::FootstepPlanCommand plan(Chaos& c) {
  msg::FootstepPlanCommand m;
  stamp(m, c);
  const std::size_t n = c.pick(8) == 0 ? 65 + c.pick(40) : c.pick(10);
  double x = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    msg::Footstep s;
    // Mostly alternating sides near a feasible walk; sometimes anything.
    s.side(c.pick(10) == 0 ? static_cast<std::uint8_t>(c.pick(256)) : static_cast<std::uint8_t>(i % 2));
    x += c.uniform(0.0, 0.35);
    s.x_m(c.pick(10) == 0 ? c.value(1) : x);
    s.y_m(c.pick(10) == 0 ? c.value(1) : (i % 2 == 0 ? 0.1 : -0.1) + c.uniform(-0.08, 0.08));
    s.yaw_rad(c.pick(10) == 0 ? c.value(4) : c.uniform(-0.3, 0.3));
    m.steps().push_back(s);
  }
  m.step_duration_s(c.pick(3) == 0 ? c.value(12) : 0.0);
  m.double_support_s(c.pick(3) == 0 ? c.value(1) : 0.0);
  return m;
}
msg::LocalizationPoseCommand localization(Chaos& c) {
  msg::LocalizationPoseCommand m;
  stamp(m, c);
  msg::Pose2D p;
  p.x_m(c.value(5));
  p.y_m(c.value(5));
  p.yaw_rad(c.value(4));
  m.pose(p);
  std::array<double, 9> cov{1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  for (double& v : cov) {
    if (c.pick(6) == 0) v = c.value(1);
  }
  m.covariance(cov);
  return m;
}
msg::ModeCommand mode(Chaos& c) {
  msg::ModeCommand m;
  stamp(m, c);
  m.mode(static_cast<std::uint8_t>(c.pick(2) == 0 ? c.pick(256) : 1 + c.pick(4)));
  return m;
}

TEST(ListenerFuzz, RandomCommandsNeverPutAnythingInvalidIntoTheBuffer) {
  Participant p(loopback_config(test_domain_id()), "fuzz");
  firmware::CommandLimits limits;
  GuardedSink sink(limits);
  CommandListenerOptions o;
  o.now_ns = [] { return kNow; };
  CommandListener listener(p, sink, limits, o);
  Chaos c(20240601);
  std::uint64_t accepted = 0, refused_without_reason = 0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    Verdict v;
    switch (c.pick(6)) {
      case 0: v = listener.handle(walk(c)); break;
      case 1: v = listener.handle(goal(c)); break;
      case 2: v = listener.handle(plan(c)); break;
      case 3: v = listener.handle(localization(c)); break;
      case 4: v = listener.handle(mode(c)); break;
      default: {
        msg::ArmCommand a;
        stamp(a, c);
        v = listener.handle(a);
      }
    }
    if (v.accepted) ++accepted;
    if (!v.accepted && v.reason.empty()) ++refused_without_reason;
  }
  EXPECT_EQ(sink.violations, 0u);
  EXPECT_EQ(refused_without_reason, 0u);
  EXPECT_LE(accepted, sink.reached);
  // The mix is meant to exercise both sides.
  EXPECT_GT(accepted, static_cast<std::uint64_t>(kN / 50));
  EXPECT_LT(accepted, static_cast<std::uint64_t>(kN / 2));
  const ListenerStats st = listener.stats();
  EXPECT_EQ(st.total_received, static_cast<std::uint64_t>(kN));
  std::printf("fuzz: %d commands, %llu accepted, %llu refused\n", kN,
              static_cast<unsigned long long>(accepted),
              static_cast<unsigned long long>(st.total_rejected));
}

TEST(ListenerFuzz, TheSameOverFastDdsIncludingOversizedPlans) {
  const std::uint32_t domain = test_domain_id();
  Participant robot(loopback_config(domain), "fuzz_robot");
  Participant attacker(loopback_config(domain), "fuzz_attacker");
  firmware::CommandLimits limits;
  GuardedSink sink(limits);
  CommandListenerOptions o;
  o.now_ns = [] { return kNow; };
  CommandListener listener(robot, sink, limits, o);
  listener.start();
  dds::DataWriter& w_walk = attacker.writer<msg::WalkVelocityCommandPubSubType>(
      topic::kWalkVelocity, QosClass::kEvent, 1000);
  dds::DataWriter& w_plan = attacker.writer<msg::FootstepPlanCommandPubSubType>(
      topic::kFootstepPlan, QosClass::kEvent, 1000);
  dds::DataWriter& w_mode =
      attacker.writer<msg::ModeCommandPubSubType>(topic::kMode, QosClass::kEvent, 1000);
  const auto matched = [](dds::DataWriter& w) {
    dds::PublicationMatchedStatus st;
    w.get_publication_matched_status(st);
    return st.current_count > 0;
  };
  for (int i = 0; i < 500 && !(matched(w_walk) && matched(w_plan) && matched(w_mode)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Chaos c(99);
  int sent = 0;
  for (int i = 0; i < 600; ++i) {
    bool ok = false;
    switch (c.pick(3)) {
      case 0: {
        msg::WalkVelocityCommand m = walk(c);
        ok = w_walk.write(&m);
        break;
      }
      case 1: {
        msg::FootstepPlanCommand m = plan(c);
        ok = w_plan.write(&m);
        break;
      }
      default: {
        msg::ModeCommand m = mode(c);
        ok = w_mode.write(&m);
      }
    }
    if (ok) ++sent;
    // Keep-last 1 on the listener's side: pace so that samples are not replaced unread.
    if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (int i = 0; i < 500 && listener.stats().total_received < static_cast<std::uint64_t>(sent) / 2;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  listener.stop();
  EXPECT_GT(sent, 500);
  EXPECT_GT(listener.stats().total_received, 0u);
  EXPECT_EQ(sink.violations, 0u);
  std::printf("fuzz over DDS: %d written, %llu received (keep-last 1 replaces unread ones)\n", sent,
              static_cast<unsigned long long>(listener.stats().total_received));
}

}  // namespace
}  // namespace stride::comms
