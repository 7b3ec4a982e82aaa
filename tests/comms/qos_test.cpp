// The QoS each class of topic gets (issue 6: telemetry reliable with a bounded keep-last history;
// commands reliable, keep-last 1; footstep plans reliable and transient-local). A change of these
// changes what a dashboard, a recorder or a late joiner sees, so they are pinned here.
#include <gtest/gtest.h>

#include "stride/comms/participant.hpp"
#include "stride/comms/topics.hpp"

namespace stride::comms {
namespace {

namespace d = eprosima::fastdds::dds;

TEST(Qos, TelemetryWritersAreReliableWithABoundedKeepLastHistory) {
  const d::DataWriterQos q = writer_qos(QosClass::kTelemetry, 50);
  EXPECT_EQ(q.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(q.history().kind, d::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(q.history().depth, 50);
  // Bounded: a stalled reader never makes the writer's memory grow or write() wait.
  EXPECT_EQ(q.resource_limits().max_samples, 50);
  EXPECT_EQ(writer_qos(QosClass::kTelemetry, 0).history().depth, 1);
  // The configured heartbeat period (firmware::DdsConfig::heartbeat_period_s).
  const d::DataWriterQos slow = writer_qos(QosClass::kTelemetry, 50, 1.5);
  EXPECT_EQ(slow.reliable_writer_qos().times.heartbeatPeriod.seconds, 1);
  EXPECT_EQ(slow.reliable_writer_qos().times.heartbeatPeriod.nanosec, 500'000'000u);
}

TEST(Qos, CommandsAreReliableKeepLastOne) {
  const d::DataWriterQos w = writer_qos(QosClass::kCommand, 10);
  EXPECT_EQ(w.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.history().kind, d::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 1);
  EXPECT_EQ(w.durability().kind, d::VOLATILE_DURABILITY_QOS);  // an old command is never replayed
  const d::DataReaderQos r = reader_qos(QosClass::kCommand, 1, false);
  EXPECT_EQ(r.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.history().depth, 1);
}

TEST(Qos, LocalizationStreamsKeepAHistorySoAStalledReaderLosesNone) {
  const d::DataWriterQos w = writer_qos(QosClass::kStream, 1);
  EXPECT_EQ(w.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.history().kind, d::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, kStreamDepth);
  EXPECT_EQ(w.resource_limits().max_samples, kStreamDepth);    // bounded
  EXPECT_EQ(w.durability().kind, d::VOLATILE_DURABILITY_QOS);  // an old estimate is never replayed
  const d::DataReaderQos listener = reader_qos(QosClass::kStream, kStreamDepth, false);
  EXPECT_EQ(listener.history().depth, kStreamDepth);
  const d::DataReaderQos rec = reader_qos(QosClass::kStream, 0, false);
  EXPECT_EQ(rec.history().kind, d::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(rec.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  ASSERT_TRUE(find_topic("cmd/localization_pose").has_value());
  EXPECT_EQ(find_topic("cmd/localization_pose")->qos, QosClass::kStream);
}

TEST(Qos, FootstepPlansAreReliableAndTransientLocal) {
  const d::DataWriterQos w = writer_qos(QosClass::kPlan, 1);
  EXPECT_EQ(w.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, d::TRANSIENT_LOCAL_DURABILITY_QOS);
  const d::DataReaderQos r = reader_qos(QosClass::kPlan, 1, false);
  EXPECT_EQ(r.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.durability().kind, d::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST(Qos, ReliableWritersServeBestEffortDashboardsAndKeepAllRecorders) {
  const d::DataReaderQos dash = reader_qos(QosClass::kTelemetry, 5, true);
  EXPECT_EQ(dash.reliability().kind, d::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(dash.durability().kind, d::VOLATILE_DURABILITY_QOS);
  const d::DataReaderQos rec = reader_qos(QosClass::kTelemetry, 0, false);
  EXPECT_EQ(rec.reliability().kind, d::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(rec.history().kind, d::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(rec.durability().kind, d::TRANSIENT_LOCAL_DURABILITY_QOS);
}

}  // namespace
}  // namespace stride::comms
