// The real-time side of the telemetry hand-off neither allocates nor blocks, whatever the
// publisher side does: a publisher stalled in write() (20 ms per write, as Fast DDS was measured
// to stall), a reliable subscriber too slow to keep up, or no subscriber at all. The "real-time"
// thread runs an absolute 500 Hz schedule, pushes a full snapshot each cycle and measures each
// push; its heap allocations are counted (operator new is replaced for this executable).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>
#include <vector>

#include "stride/comms/participant.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride_msgsPubSubTypes.h"
#include "thread_alloc_counter.hpp"

namespace stride::comms {
namespace {

struct RtRun {
  std::size_t allocations = 0;
  std::int64_t push_max_ns = 0;
  std::int64_t push_p99_ns = 0;
  std::int64_t push_mean_ns = 0;
  std::uint64_t refused = 0;
  std::uint64_t late_wakeups = 0;  // the schedule slipped by more than a period
};

// `cycles` cycles at 500 Hz; every other cycle in place (claim/commit), the others by copy.
RtRun run_rt(TelemetryBridge& bridge, int cycles) {
  RtRun r;
  std::vector<std::int64_t> durations(static_cast<std::size_t>(cycles));  // before counting
  TelemetrySnapshot s;
  s.num_joints = 12;
  s.has_imu = s.has_timing = s.has_estimator = s.has_controller = s.has_supervisor = true;
  s.controller.num_steps = 8;
  std::thread rt([&] {
    test::ThreadAllocations allocations;
    const std::int64_t period = 2'000'000;
    std::int64_t wake = firmware::monotonic_now_ns();
    for (int k = 0; k < cycles; ++k) {
      wake += period;
      firmware::sleep_until_ns(wake);
      const std::int64_t t0 = firmware::monotonic_now_ns();
      if (t0 - wake > period) ++r.late_wakeups;
      s.stamp_ns = wake;
      s.cycle = static_cast<std::uint64_t>(k);
      s.estimator.com_m[0] = 0.001 * k;
      bool ok = false;
      if (k % 2 == 0) {
        if (TelemetrySnapshot* slot = bridge.claim()) {
          *slot = s;
          bridge.commit();
          ok = true;
        }
      } else {
        ok = bridge.push(s);
      }
      if (!ok) ++r.refused;
      durations[static_cast<std::size_t>(k)] = firmware::monotonic_now_ns() - t0;
    }
    r.allocations = allocations.count();
  });
  rt.join();
  std::vector<std::int64_t> sorted = durations;
  std::sort(sorted.begin(), sorted.end());
  r.push_max_ns = sorted.back();
  r.push_p99_ns = sorted[sorted.size() * 99 / 100];
  std::int64_t sum = 0;
  for (std::int64_t d : sorted) sum += d;
  r.push_mean_ns = sum / static_cast<std::int64_t>(sorted.size());
  return r;
}

TelemetryBridgeOptions options() {
  TelemetryBridgeOptions o;
  for (int j = 0; j < 12; ++j) o.joint_names.push_back("joint" + std::to_string(j));
  return o;
}

void report(const char* name, const RtRun& r, const BridgeStats& st) {
  std::printf("[%s] push mean %" PRId64 " ns, p99 %" PRId64 " ns, max %" PRId64
              " ns; allocations %zu; pushed %" PRIu64 ", dropped %" PRIu64 " (ring %zu, high water %"
              PRIu64 "); publish latency mean %.3f ms, max %.3f ms\n",
              name, r.push_mean_ns, r.push_p99_ns, r.push_max_ns, r.allocations, st.pushed,
              st.dropped, st.capacity, st.high_water, 1e-6 * static_cast<double>(st.latency_mean_ns),
              1e-6 * static_cast<double>(st.latency_max_ns));
}

// A push is a copy of a few kilobytes: microseconds. The bound leaves room for a loaded, shared
// CI machine (the thread is not SCHED_FIFO here) while still failing on any wait for the
// publisher, which would cost its 20 ms stall.
constexpr std::int64_t kPushBoundNs = 2'000'000;

TEST(RtHandoff, AStalledPublisherMakesTheRingDropNeverThePushWait) {
  Participant p(loopback_config(test_domain_id()), "rt_handoff_stalled");
  firmware::DdsConfig cfg = loopback_config(p.domain_id());
  cfg.ring_capacity = 64;
  std::atomic<bool> stall{true};
  TelemetryBridgeOptions o = options();
  o.before_write = [&stall] {
    if (stall.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  TelemetryBridge bridge(p, cfg, o);
  bridge.start();
  constexpr int kCycles = 1000;  // 2 s
  const RtRun r = run_rt(bridge, kCycles);
  const BridgeStats during = bridge.stats();
  stall.store(false);
  bridge.stop();
  const BridgeStats st = bridge.stats();
  report("stalled publisher", r, st);

  EXPECT_EQ(r.allocations, 0u);
  EXPECT_LT(r.push_max_ns, kPushBoundNs);
  // The publisher got through only a handful of snapshots (each costs several 20 ms writes): the
  // ring filled and the rest was dropped, counted, not waited for.
  EXPECT_GT(during.dropped, static_cast<std::uint64_t>(kCycles / 2));
  EXPECT_EQ(st.dropped, r.refused);
  EXPECT_EQ(st.pushed + st.dropped, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(st.processed, st.pushed);  // what got into the ring was all published
  EXPECT_LE(st.high_water, st.capacity);
}

// A reliable reader that takes 5 ms per sample, so slow that it stalls the publisher: the
// real-time side does not notice.
class SlowReader : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    stride_msgs::msg::EstimatorState m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      ++taken;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::atomic<std::uint64_t> taken{0};
};

TEST(RtHandoff, ASlowReliableSubscriberDoesNotReachTheRealTimeSide) {
  // Before the participants: the listener must outlive the reader (set_listener(nullptr) does not
  // wait for a call under way, and this one sleeps 5 ms per sample; deleting the reader does).
  SlowReader slow;
  Participant p(loopback_config(test_domain_id()), "rt_handoff_slow");
  Participant sub(loopback_config(p.domain_id()), "rt_handoff_slow_reader");
  dds::DataReader& r = sub.reader<stride_msgs::msg::EstimatorStatePubSubType>(
      topic::kEstimator, QosClass::kTelemetry, 10);
  r.set_listener(&slow);
  firmware::DdsConfig cfg = loopback_config(p.domain_id());
  cfg.history_s = 0.1;  // 50 samples: the slow reader falls behind it
  TelemetryBridge bridge(p, cfg, options());
  bridge.start();
  // Until the reader is matched, or the test would measure nothing.
  for (int i = 0; i < 500; ++i) {
    dds::SubscriptionMatchedStatus ms;
    r.get_subscription_matched_status(ms);
    if (ms.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const RtRun run = run_rt(bridge, 1000);
  bridge.stop();
  r.set_listener(nullptr);
  const BridgeStats st = bridge.stats();
  report("slow subscriber", run, st);
  EXPECT_EQ(run.allocations, 0u);
  EXPECT_LT(run.push_max_ns, kPushBoundNs);
  EXPECT_GT(slow.taken.load(), 0u);
  // It really held the publisher up (in one process Fast DDS hands samples to the reader, and
  // calls its listener, on the writer's thread: 5 ms per sample against a 2 ms period).
  EXPECT_GT(st.latency_max_ns, 100'000'000);
  EXPECT_EQ(st.pushed + st.dropped, 1000u);
  EXPECT_EQ(st.processed, st.pushed);
}

TEST(RtHandoff, NoSubscriberAtAll) {
  Participant p(loopback_config(test_domain_id()), "rt_handoff_alone");
  TelemetryBridge bridge(p, loopback_config(p.domain_id()), options());
  bridge.start();
  const RtRun run = run_rt(bridge, 1000);
  bridge.stop();
  const BridgeStats st = bridge.stats();
  report("no subscriber", run, st);
  EXPECT_EQ(run.allocations, 0u);
  EXPECT_LT(run.push_max_ns, kPushBoundNs);
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_EQ(st.processed, 1000u);
}

}  // namespace
}  // namespace stride::comms
