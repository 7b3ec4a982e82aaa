// Snapshots to messages and messages to commands: stamps, field mapping, and what cannot be a
// command at all.
#include "stride/comms/conversions.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;

TEST(Stamps, NanosecondsRoundTripThroughRosTimeIncludingNegative) {
  for (std::int64_t t :
       {std::int64_t{0}, std::int64_t{1}, std::int64_t{999'999'999}, std::int64_t{1'000'000'000},
        std::int64_t{123'456'789'012}, std::int64_t{-1}, std::int64_t{-1'500'000'000}}) {
    const builtin_interfaces::msg::Time rt = to_time(t);
    EXPECT_LT(rt.nanosec(), 1'000'000'000u);
    EXPECT_EQ(to_ns(rt), t);
  }
  EXPECT_EQ(to_time(-1).sec(), -1);
  EXPECT_EQ(to_time(-1).nanosec(), 999'999'999u);
}

TelemetrySnapshot sample() {
  TelemetrySnapshot s;
  s.stamp_ns = 12'345'678'901;
  s.cycle = 77;
  s.num_joints = 2;
  s.joints[1].position_rad = 0.5;
  s.joints[1].temperature_C = 41.0;
  s.joints[1].has_temperature = true;
  s.joints[1].drive_error = 3;
  s.joints[1].kp_Nm_per_rad = 200.0;
  s.has_estimator = true;
  s.estimator.valid = true;
  s.estimator.com_m = {0.1, 0.2, 0.5};
  s.estimator.dcm_m = {0.11, 0.19};
  s.estimator.zmp_m = {0.09, 0.21};
  s.estimator.feet[1].cop_m = {0.3, -0.1};
  s.estimator.feet[1].contact = true;
  s.has_controller = true;
  s.controller.state = 3;
  s.controller.steps_taken = 5;
  s.controller.num_steps = 2;
  s.controller.steps[1] = {1, {0.4, -0.1, 0.05}, 0.2, 0.6};
  s.controller.queue_revision = 9;
  s.supervisor.state = 6;
  s.supervisor.fault_count = 2;
  s.supervisor.drive_gaps = 4;
  s.supervisor.supported_damping_cycles = 4250;
  return s;
}

TEST(Telemetry, EverythingIsStampedWithTheCycleTime) {
  const TelemetrySnapshot s = sample();
  msg::JointStates js;
  to_msg(s, std::vector<std::string>{"a", "b"}, js);
  msg::EstimatorState es;
  to_msg(s, es);
  msg::ControllerState cs;
  to_msg(s, cs);
  msg::FootstepQueue fq;
  to_msg(s, fq);
  for (const std_msgs::msg::Header* h : {&js.header(), &es.header(), &cs.header(), &fq.header()}) {
    EXPECT_EQ(to_ns(h->stamp()), s.stamp_ns);
  }
  EXPECT_EQ(es.header().frame_id(), "world");
  EXPECT_EQ(js.cycle(), 77u);
  EXPECT_EQ(es.cycle(), 77u);
}

TEST(Telemetry, FieldsLandWhereTheirNamesSay) {
  const TelemetrySnapshot s = sample();
  msg::JointStates js;
  to_msg(s, std::vector<std::string>{"a", "b"}, js);
  ASSERT_EQ(js.joints().size(), 2u);
  EXPECT_EQ(js.joints()[1].name(), "b");
  EXPECT_DOUBLE_EQ(js.joints()[1].position_rad(), 0.5);
  EXPECT_DOUBLE_EQ(js.joints()[1].temperature_degc(), 41.0);
  EXPECT_TRUE(js.joints()[1].has_temperature());
  EXPECT_EQ(js.joints()[1].drive_error(), 3);
  EXPECT_DOUBLE_EQ(js.joints()[1].kp_nm_per_rad(), 200.0);

  msg::EstimatorState es;
  to_msg(s, es);
  EXPECT_DOUBLE_EQ(es.com_m()[2], 0.5);
  EXPECT_DOUBLE_EQ(es.dcm_m()[0], 0.11);
  EXPECT_DOUBLE_EQ(es.zmp_m()[1], 0.21);
  EXPECT_DOUBLE_EQ(es.feet()[1].cop_m()[0], 0.3);
  EXPECT_TRUE(es.feet()[1].contact());

  msg::FootstepQueue fq;
  to_msg(s, fq);
  ASSERT_EQ(fq.steps().size(), 2u);
  EXPECT_EQ(fq.steps()[1].number(), 6u);  // steps_taken + index
  EXPECT_EQ(fq.steps()[1].side(), msg::Footstep_Constants::RIGHT);
  EXPECT_DOUBLE_EQ(fq.steps()[1].x_m(), 0.4);
  EXPECT_DOUBLE_EQ(fq.steps()[1].single_support_s(), 0.6);
  EXPECT_EQ(fq.revision(), 9u);

  msg::ControllerState cs;
  to_msg(s, cs);
  EXPECT_EQ(cs.state(), msg::ControllerState_Constants::STATE_SINGLE_SUPPORT);
  EXPECT_EQ(cs.steps_queued(), 2u);

  msg::SupervisorState ss;
  to_msg(s, ss);
  EXPECT_EQ(ss.state(), msg::SupervisorState_Constants::STATE_FAULT);
  EXPECT_EQ(ss.fault_count(), 2u);
  EXPECT_EQ(ss.drive_gaps(), 4u);
  EXPECT_EQ(ss.supported_damping_cycles(), 4250u);
}

TEST(Commands, ModesMapToFirmwareCommandsAndUnknownOnesAreRefused) {
  namespace k = msg::ModeCommand_Constants;
  firmware::Command c;
  msg::ModeCommand m;
  m.mode(k::STAND);
  EXPECT_EQ(to_command(m, c), nullptr);
  EXPECT_TRUE(std::holds_alternative<firmware::StandCommand>(c));
  m.mode(k::DAMP);
  EXPECT_EQ(to_command(m, c), nullptr);
  EXPECT_TRUE(std::holds_alternative<firmware::DampCommand>(c));
  m.mode(k::ESTOP);
  EXPECT_EQ(to_command(m, c), nullptr);
  EXPECT_TRUE(std::holds_alternative<firmware::EStopCommand>(c));
  m.mode(k::WALK);
  EXPECT_NE(to_command(m, c), nullptr);
  for (int bad : {0, 5, 77, 255}) {
    m.mode(static_cast<std::uint8_t>(bad));
    EXPECT_NE(to_command(m, c), nullptr) << bad;
  }
}

TEST(Commands, FootstepPlansKeepTheirStepsAndRefuseBadSidesAndOversizedPlans) {
  msg::FootstepPlanCommand m;
  msg::Footstep s;
  s.side(msg::Footstep_Constants::RIGHT);
  s.x_m(0.2);
  s.y_m(-0.1);
  m.steps().push_back(s);
  m.step_duration_s(0.8);
  firmware::Command c;
  ASSERT_EQ(to_command(m, c), nullptr);
  const auto& p = std::get<firmware::FootstepPlanCommand>(c);
  EXPECT_EQ(p.num_steps, 1u);
  EXPECT_EQ(p.steps[0].side, firmware::Side::kRight);
  EXPECT_DOUBLE_EQ(p.steps[0].world_sole.x_m, 0.2);
  EXPECT_DOUBLE_EQ(p.step_duration_s, 0.8);

  m.steps()[0].side(2);
  EXPECT_NE(to_command(m, c), nullptr);
  m.steps()[0].side(msg::Footstep_Constants::LEFT);
  m.steps().resize(65, m.steps()[0]);
  EXPECT_NE(to_command(m, c), nullptr);
}

TEST(Commands, LocalizationCarriesItsStampIntoTheCommand) {
  msg::LocalizationPoseCommand m;
  set_header(m.header(), 5'000'000'123, "world");
  msg::Pose2D p;
  p.x_m(1.0);
  p.yaw_rad(0.2);
  m.pose(p);
  m.covariance({1, 0, 0, 0, 1, 0, 0, 0, 1});
  firmware::Command c;
  ASSERT_EQ(to_command(m, c), nullptr);
  const auto& l = std::get<firmware::LocalizationPoseCommand>(c);
  EXPECT_EQ(l.stamp_ns, 5'000'000'123);
  EXPECT_DOUBLE_EQ(l.world_frame_pose.x_m, 1.0);
  EXPECT_DOUBLE_EQ(l.covariance[8], 1.0);
}

}  // namespace
}  // namespace stride::comms
