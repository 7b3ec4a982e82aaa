// Commands over Fast DDS into the firmware's command buffer: accepted ones reach it, refused ones
// change nothing and their reason is published; stale stamps, unknown modes, e-stop exempt from
// staleness; footstep plans latched (transient local) for a listener that starts late.
#include <gtest/gtest.h>

#include <chrono>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <string>
#include <thread>
#include <vector>

#include "stride/comms/command_listener.hpp"
#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;
using std::chrono::milliseconds;

template <class F>
bool eventually(F&& f, milliseconds timeout = milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return f();
}

bool matched(dds::DataWriter& w) {
  dds::PublicationMatchedStatus st;
  w.get_publication_matched_status(st);
  return st.current_count > 0;
}

class ListenerTest : public ::testing::Test {
 protected:
  ListenerTest()
      : domain_(test_domain_id()),
        robot_(loopback_config(domain_), "listener_robot"),
        operator_(loopback_config(domain_), "listener_operator") {
    results_ = &operator_.reader<msg::CommandResultPubSubType>(topic::kCommandResults,
                                                                QosClass::kEvent, 100);
  }

  std::vector<msg::CommandResult> results(std::size_t n) {
    std::vector<msg::CommandResult> out;
    eventually([&] {
      msg::CommandResult r;
      dds::SampleInfo info;
      while (results_->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) out.push_back(r);
      }
      return out.size() >= n;
    });
    return out;
  }

  std::vector<firmware::Command> polled() {
    firmware::CommandBatch b;
    buffer_.poll(b);
    std::vector<firmware::Command> out;
    for (std::size_t i = 0; i < b.size; ++i) out.push_back(b.items[i]->command);
    return out;
  }

  std::uint32_t domain_;
  Participant robot_;
  Participant operator_;
  dds::DataReader* results_;
  firmware::CommandBuffer buffer_;
  firmware::CommandLimits limits_;
};

TEST_F(ListenerTest, ValidCommandsReachTheBufferInvalidOnesOnlyTheirReason) {
  CommandListener listener(robot_, buffer_, limits_);
  listener.start();
  dds::DataWriter& walk = operator_.writer<msg::WalkVelocityCommandPubSubType>(
      topic::kWalkVelocity, QosClass::kCommand);
  dds::DataWriter& mode = operator_.writer<msg::ModeCommandPubSubType>(topic::kMode,
                                                                        QosClass::kCommand);
  ASSERT_TRUE(eventually([&] { return matched(walk) && matched(mode); }));
  auto wait_matched_results = [&] {
    return eventually([&] {
      dds::SubscriptionMatchedStatus st;
      results_->get_subscription_matched_status(st);
      return st.current_count > 0;
    });
  };
  ASSERT_TRUE(wait_matched_results());

  const std::int64_t now = firmware::monotonic_now_ns();
  msg::WalkVelocityCommand w;
  to_msg(firmware::WalkVelocityCommand{0.2, 0.0, 0.0, 3.0}, now, w);
  walk.write(&w);
  std::vector<msg::CommandResult> r = results(1);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].accepted()) << r[0].reason();
  EXPECT_EQ(r[0].command(), msg::CommandResult_Constants::COMMAND_WALK_VELOCITY);
  EXPECT_EQ(to_ns(r[0].command_stamp()), now);
  std::vector<firmware::Command> got = polled();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_DOUBLE_EQ(std::get<firmware::WalkVelocityCommand>(got[0]).vx_mps, 0.2);

  // Each refused with its reason, and nothing reaches the buffer. One at a time: commands are
  // keep-last 1, so a second command written before the first is read replaces it.
  auto refused = [&](const char* what) {
    const std::vector<msg::CommandResult> x = results(1);
    ASSERT_EQ(x.size(), 1u) << what;
    EXPECT_FALSE(x[0].accepted()) << what;
    EXPECT_NE(x[0].reason().find(what), std::string::npos) << x[0].reason();
    EXPECT_EQ(polled().size(), 0u) << what;
  };
  to_msg(firmware::WalkVelocityCommand{std::nan(""), 0.0, 0.0, 3.0},
         firmware::monotonic_now_ns(), w);
  walk.write(&w);
  refused("non-finite");
  to_msg(firmware::WalkVelocityCommand{0.1, 0.0, 0.0, 3.0},
         firmware::monotonic_now_ns() - 2'000'000'000, w);  // stamped 2 s ago
  walk.write(&w);
  refused("stale");
  msg::ModeCommand m;
  set_header(m.header(), firmware::monotonic_now_ns(), "");
  m.mode(9);
  mode.write(&m);
  refused("unknown mode");
  m.mode(msg::ModeCommand_Constants::WALK);  // not a firmware mode
  mode.write(&m);
  refused("walk mode");

  // An e-stop is never refused for its stamp.
  set_header(m.header(), 1, "");
  m.mode(msg::ModeCommand_Constants::ESTOP);
  mode.write(&m);
  r = results(1);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].accepted()) << r[0].reason();
  got = polled();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<firmware::EStopCommand>(got[0]));

  // An e-stop followed at once by another mode is not replaced before it is read.
  set_header(m.header(), firmware::monotonic_now_ns(), "");
  m.mode(msg::ModeCommand_Constants::ESTOP);
  mode.write(&m);
  m.mode(msg::ModeCommand_Constants::STAND);
  mode.write(&m);
  r = results(2);
  ASSERT_EQ(r.size(), 2u);
  got = polled();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<firmware::EStopCommand>(got[0]));
  EXPECT_TRUE(std::holds_alternative<firmware::StandCommand>(got[1]));

  const ListenerStats st = listener.stats();
  EXPECT_EQ(st.total_received, 8u);
  EXPECT_EQ(st.total_rejected, 4u);
  listener.stop();
}

TEST_F(ListenerTest, AFootstepPlanPublishedBeforeTheListenerStartsStillArrives) {
  dds::DataWriter& plan = operator_.writer<msg::FootstepPlanCommandPubSubType>(
      topic::kFootstepPlan, QosClass::kPlan);
  firmware::FootstepPlanCommand p;
  p.num_steps = 2;
  p.steps[0] = {firmware::Side::kLeft, {0.1, 0.1, 0.0}};
  p.steps[1] = {firmware::Side::kRight, {0.2, -0.1, 0.0}};
  msg::FootstepPlanCommand m;
  to_msg(p, firmware::monotonic_now_ns(), m);
  plan.write(&m);  // nobody listens yet
  CommandListener listener(robot_, buffer_, limits_);
  listener.start();
  std::vector<firmware::Command> got;
  ASSERT_TRUE(eventually([&] {
    for (const firmware::Command& c : polled()) got.push_back(c);
    return !got.empty();
  }));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<firmware::FootstepPlanCommand>(got[0]).num_steps, 2u);
}

TEST_F(ListenerTest, InfeasiblePlansAreRefusedWithTheStepAndTheLimit) {
  control::StanceFeet feet{{0.0, 0.1, 0.0}, {0.0, -0.1, 0.0}};
  CommandListenerOptions o;
  o.standing_feet = [feet] { return std::optional<control::StanceFeet>(feet); };
  CommandListener listener(robot_, buffer_, limits_, o);
  firmware::FootstepPlanCommand p;
  p.num_steps = 1;
  p.steps[0] = {firmware::Side::kLeft, {0.6, 0.1, 0.0}};
  msg::FootstepPlanCommand m;
  to_msg(p, firmware::monotonic_now_ns(), m);
  const Verdict v = listener.handle(m);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("step 0"), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("forward"), std::string::npos) << v.reason;
  EXPECT_EQ(polled().size(), 0u);
}

}  // namespace
}  // namespace stride::comms
