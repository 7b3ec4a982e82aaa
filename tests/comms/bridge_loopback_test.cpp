// The telemetry bridge end to end through Fast DDS on loopback: every topic arrives, stamped with
// the cycle's time, at its configured rate, with nothing missing; queue changes, corrections and
// faults as events; robot info latched for late joiners; drops published.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <cinttypes>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "stride/comms/participant.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/comms/topic_tap.hpp"
#include "stride/comms/conversions.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

// Collects rows as name -> value text, per sample.
class Collect final : public RowWriter {
 public:
  void begin_row() override { rows.emplace_back(); }
  void end_row() override {}
  void col(std::string_view n, double v) override { rows.back()[std::string(n)] = std::to_string(v); }
  void col(std::string_view n, std::int64_t v) override {
    rows.back()[std::string(n)] = std::to_string(v);
  }
  void col(std::string_view n, std::uint64_t v) override {
    rows.back()[std::string(n)] = std::to_string(v);
  }
  void col(std::string_view n, bool v) override { rows.back()[std::string(n)] = v ? "1" : "0"; }
  void col(std::string_view n, std::string_view v) override {
    rows.back()[std::string(n)] = std::string(v);
  }
  std::vector<std::map<std::string, std::string>> rows;
};

struct Received {
  std::vector<SampleMeta> meta;
  Collect rows;
};

class Recorder {
 public:
  Recorder(Participant& p, const char* name, int depth = 0)
      : tap_(make_tap(p, *find_topic(name), false, depth)) {}
  void drain() {
    tap_->drain([this](const SampleMeta& m, const EmitRows& emit) {
      r.meta.push_back(m);
      emit(r.rows);
    });
  }
  bool matched() {
    dds::SubscriptionMatchedStatus st;
    tap_->reader().get_subscription_matched_status(st);
    return st.current_count > 0;
  }
  Received r;

 private:
  std::unique_ptr<TopicTap> tap_;
};

TEST(BridgeLoopback, EveryTopicArrivesAtItsRateStampedAndComplete) {
  const std::uint32_t domain = test_domain_id();
  Participant robot(loopback_config(domain), "bridge_robot");
  Participant ground(loopback_config(domain), "bridge_ground");
  firmware::DdsConfig cfg = firmware::default_dds_config(500.0);
  cfg.domain_id = domain;
  cfg.controller = {100.0, 5};
  cfg.supervisor = {50.0, 10};
  cfg.comms_status_hz = 20.0;
  TelemetryBridgeOptions o;
  o.robot = "test";
  o.joint_names = {"hip", "knee"};
  o.describe_fault = [](const FaultSnapshot& f) {
    return "joint " + std::to_string(f.joint) + " said " + std::to_string(f.value);
  };
  TelemetryBridge bridge(robot, cfg, o);

  std::vector<std::unique_ptr<Recorder>> recs;
  std::map<std::string, Recorder*> by;
  for (const char* t : {"joint_states", "estimator", "controller", "footsteps",
                        "step_corrections", "faults", "supervisor", "cycle_timing",
                        "comms_status"}) {
    recs.push_back(std::make_unique<Recorder>(ground, t));
    by[t] = recs.back().get();
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto all_matched = [&] {
    for (auto& r : recs) {
      if (!r->matched()) return false;
    }
    return true;
  };
  // Readers match once the bridge's writers exist (they do from construction).
  while (!all_matched() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(all_matched());
  bridge.start();

  constexpr int kCycles = 500;
  std::int64_t wake = firmware::monotonic_now_ns();
  TelemetrySnapshot s;
  s.num_joints = 2;
  s.has_estimator = s.has_controller = s.has_timing = s.has_supervisor = true;
  for (int k = 0; k < kCycles; ++k) {
    wake += 2'000'000;
    firmware::sleep_until_ns(wake);
    s.stamp_ns = wake;
    s.cycle = static_cast<std::uint64_t>(k);
    s.estimator.com_m = {0.001 * k, 0.0, 0.5};
    s.controller.queue_revision = static_cast<std::uint64_t>(k / 50);  // 10 revisions
    s.controller.num_steps = 1;
    s.controller.num_corrections = k == 123 ? 1 : 0;
    s.controller.corrections_this_cycle[0].reason = "step adjustment: test";
    s.controller.corrections_this_cycle[0].after = {0.3, 0.0, 0.0};
    s.supervisor.num_faults = k == 321 ? 1 : 0;
    s.supervisor.faults[0] = {false, wake, 3, 1, -1, 7.0, 0.0};
    ASSERT_TRUE(bridge.push(s));
  }
  bridge.stop();  // drains, waits for acknowledgements
  for (int i = 0; i < 100; ++i) {
    for (auto& r : recs) r->drain();
    if (by["estimator"]->r.meta.size() >= kCycles) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& r : recs) r->drain();

  // Full rate: every cycle, in order, no sequence gap, stamped with its cycle's time.
  const Received& est = by["estimator"]->r;
  ASSERT_EQ(est.meta.size(), static_cast<std::size_t>(kCycles));
  for (std::size_t i = 0; i < est.meta.size(); ++i) {
    EXPECT_EQ(est.meta[i].sequence, i + 1);
    EXPECT_EQ(est.rows.rows[i].at("cycle"), std::to_string(i));
  }
  EXPECT_EQ(est.meta.back().stamp_ns, wake);
  EXPECT_EQ(by["joint_states"]->r.meta.size(), static_cast<std::size_t>(kCycles));
  EXPECT_EQ(by["joint_states"]->r.rows.rows[0].count("knee.position_rad"), 1u);
  EXPECT_EQ(by["cycle_timing"]->r.meta.size(), static_cast<std::size_t>(kCycles));
  // Decimated: every 5th and every 10th cycle.
  EXPECT_EQ(by["controller"]->r.meta.size(), static_cast<std::size_t>(kCycles / 5));
  EXPECT_EQ(by["controller"]->r.rows.rows[1].at("cycle"), "5");
  EXPECT_EQ(by["supervisor"]->r.meta.size(), static_cast<std::size_t>(kCycles / 10));
  // Events: the queue on each change, the correction and the fault once, with their texts.
  const Received& steps = by["footsteps"]->r;
  EXPECT_EQ(steps.meta.size(), 10u);
  const Received& corr = by["step_corrections"]->r;
  ASSERT_EQ(corr.meta.size(), 1u);
  EXPECT_EQ(corr.rows.rows[0].at("reason"), "step adjustment: test");
  EXPECT_EQ(corr.rows.rows[0].at("cycle"), "123");
  const Received& faults = by["faults"]->r;
  ASSERT_EQ(faults.meta.size(), 1u);
  EXPECT_EQ(faults.rows.rows[0].at("description"), "joint 1 said 7.000000");
  EXPECT_EQ(faults.rows.rows[0].at("issue_name"), "drive_error");
  // The status's last word: everything pushed, nothing dropped.
  const Received& status = by["comms_status"]->r;
  ASSERT_FALSE(status.rows.rows.empty());
  EXPECT_EQ(status.rows.rows.back().at("snapshots_pushed"), std::to_string(kCycles));
  EXPECT_EQ(status.rows.rows.back().at("ring_drops"), "0");
  EXPECT_EQ(status.rows.rows.back().at("estimator.published"), std::to_string(kCycles));

  // Latched: a reader that joins after the fact still gets the robot info.
  Recorder late(ground, "robot_info");
  for (int i = 0; i < 200 && late.r.meta.empty(); ++i) {
    late.drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(late.r.rows.rows.size(), 1u);
  EXPECT_EQ(late.r.rows.rows[0].at("joint_names"), "hip;knee");

  const BridgeStats st = bridge.stats();
  std::printf("publish latency (push -> write returned): mean %.1f us, max %.1f us\n",
              1e-3 * static_cast<double>(st.latency_mean_ns),
              1e-3 * static_cast<double>(st.latency_max_ns));
}

// Stamps the arrival of each estimator sample against its stamp (the push time).
class ArrivalClock : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    stride_msgs::msg::EstimatorState m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now = firmware::monotonic_now_ns();
      const std::lock_guard<std::mutex> lock(mutex);
      latencies.push_back(now - to_ns(m.header().stamp()));
    }
  }
  std::mutex mutex;
  std::vector<std::int64_t> latencies;
};

TEST(BridgeLoopback, EndToEndLatencyOnOneMachine) {
  const std::uint32_t domain = test_domain_id();
  // Before the participants: the listener must outlive the reader. Fast DDS calls it on its own
  // threads, and set_listener(nullptr) does not wait for a call already under way; deleting the
  // reader (with the participant) does.
  ArrivalClock clock;
  Participant robot(loopback_config(domain), "latency_robot");
  Participant ground(loopback_config(domain), "latency_ground");
  TelemetryBridgeOptions o;
  o.idle_sleep = std::chrono::microseconds(100);
  TelemetryBridge bridge(robot, loopback_config(domain), o);
  dds::DataReader& r = ground.reader<stride_msgs::msg::EstimatorStatePubSubType>(
      topic::kEstimator, QosClass::kTelemetry, 100);
  r.set_listener(&clock);
  for (int i = 0; i < 500; ++i) {
    dds::SubscriptionMatchedStatus ms;
    r.get_subscription_matched_status(ms);
    if (ms.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  bridge.start();
  TelemetrySnapshot s;
  s.has_estimator = true;
  std::int64_t wake = firmware::monotonic_now_ns();
  for (int k = 0; k < 1000; ++k) {
    wake += 2'000'000;
    firmware::sleep_until_ns(wake);
    s.stamp_ns = firmware::monotonic_now_ns();  // the push time, on this machine's clock
    s.cycle = static_cast<std::uint64_t>(k);
    bridge.push(s);
  }
  bridge.stop();  // waits for the reader's acknowledgements, not for its listener to have run
  std::vector<std::int64_t> lat;
  for (int i = 0; i < 500; ++i) {
    {
      const std::lock_guard<std::mutex> lock(clock.mutex);
      lat = clock.latencies;
    }
    if (lat.size() >= 1000u) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  r.set_listener(nullptr);
  ASSERT_EQ(lat.size(), 1000u);
  std::sort(lat.begin(), lat.end());
  std::printf("push -> reader (includes the publisher's idle poll of 0.1 ms): p50 %.3f ms, p99 "
              "%.3f ms, max %.3f ms over %zu samples\n",
              1e-6 * static_cast<double>(lat[lat.size() / 2]),
              1e-6 * static_cast<double>(lat[lat.size() * 99 / 100]),
              1e-6 * static_cast<double>(lat.back()), lat.size());
  EXPECT_LT(lat[lat.size() / 2], 5'000'000);
}

}  // namespace
}  // namespace stride::comms
