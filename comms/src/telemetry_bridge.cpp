#include "stride/comms/telemetry_bridge.hpp"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/spsc_ring.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

constexpr std::chrono::milliseconds kMaxIdleSleep{20};

namespace msg = stride_msgs::msg;

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // vDSO: no system call, no lock
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// What the ring carries: the snapshot and when it was pushed (for the publish latency).
struct Entry {
  std::int64_t pushed_ns = 0;
  TelemetrySnapshot snapshot{};
};

int depth_for(double rate_hz, double history_s) {
  return std::max(1, static_cast<int>(std::ceil(rate_hz * history_s)));
}

}  // namespace

TelemetryBridgeOptions bridge_options(const firmware::RobotConfig& config) {
  TelemetryBridgeOptions o;
  o.robot = config.robot;
  o.loop_rate_hz = config.loop_rate_hz;
  for (const firmware::JointConfig& j : config.joints) o.joint_names.push_back(j.name);
  const firmware::ControlConfig control = config.control.value_or(firmware::ControlConfig{});
  o.foot_length_m = control.walking.limits.foot_length_m;
  o.foot_width_m = control.walking.limits.foot_width_m;
  return o;
}

struct TelemetryBridge::Impl {
  // A topic's writer, its counters and (periodic topics) its decimation.
  struct Writer {
    dds::DataWriter* writer = nullptr;
    std::string name;
    double rate_hz = 0.0;
    std::uint32_t decimation = 0;  // 0: event-driven
    std::atomic<std::uint64_t> published{0};
    std::atomic<std::uint64_t> failures{0};
  };

  Impl(Participant& p, const firmware::DdsConfig& c, TelemetryBridgeOptions o)
      : participant(p), config(c), options(std::move(o)), ring(c.ring_capacity) {
    const double hz = options.loop_rate_hz;
    double fastest_hz = 0.0;
    auto periodic = [&](Writer& w, const firmware::TopicRate& r) {
      w.rate_hz = r.rate_hz > 0.0 ? r.rate_hz : (r.decimation > 0 ? hz / r.decimation : 0.0);
      w.decimation = r.decimation;
      fastest_hz = std::max(fastest_hz, w.rate_hz);
    };
    make<msg::RobotInfoPubSubType>(robot_info, topic::kRobotInfo, QosClass::kLatched, 1);
    periodic(joint_states, config.joint_states);
    periodic(imu, config.imu);
    periodic(estimator, config.estimator);
    periodic(controller, config.controller);
    periodic(cycle_timing, config.cycle_timing);
    periodic(supervisor, config.supervisor);
    if (options.idle_sleep.count() <= 0) {
      // One period of the fastest topic, so that each wake-up finds about one sample to send;
      // no longer than kMaxIdleSleep (events: a fault is out within it) nor shorter than a cycle.
      const double slowest_wake_hz = 1.0 / std::chrono::duration<double>(kMaxIdleSleep).count();
      const double wake_hz = std::clamp(fastest_hz, slowest_wake_hz, std::max(hz, slowest_wake_hz));
      options.idle_sleep = std::chrono::microseconds(static_cast<long>(1e6 / wake_hz));
    }
    comms_status.rate_hz = config.comms_status_hz;
    const double h = config.history_s;
    make<msg::JointStatesPubSubType>(joint_states, topic::kJointStates, QosClass::kTelemetry,
                                     depth_for(joint_states.rate_hz, h));
    make<msg::ImuPubSubType>(imu, topic::kImu, QosClass::kTelemetry, depth_for(imu.rate_hz, h));
    make<msg::EstimatorStatePubSubType>(estimator, topic::kEstimator, QosClass::kTelemetry,
                                        depth_for(estimator.rate_hz, h));
    make<msg::ControllerStatePubSubType>(controller, topic::kController, QosClass::kTelemetry,
                                         depth_for(controller.rate_hz, h));
    make<msg::CycleTimingPubSubType>(cycle_timing, topic::kCycleTiming, QosClass::kTelemetry,
                                     depth_for(cycle_timing.rate_hz, h));
    make<msg::SupervisorStatePubSubType>(supervisor, topic::kSupervisor, QosClass::kTelemetry,
                                         depth_for(supervisor.rate_hz, h));
    make<msg::CommsStatusPubSubType>(comms_status, topic::kCommsStatus, QosClass::kTelemetry,
                                     depth_for(comms_status.rate_hz, h));
    make<msg::FootstepQueuePubSubType>(footsteps, topic::kFootsteps, QosClass::kEvent, 0);
    make<msg::StepCorrectionPubSubType>(corrections, topic::kStepCorrections, QosClass::kEvent, 0);
    make<msg::FaultPubSubType>(faults, topic::kFaults, QosClass::kEvent, 0);
  }

  ~Impl() {
    for (Writer* w : {&robot_info, &joint_states, &imu, &estimator, &controller, &footsteps,
                      &corrections, &cycle_timing, &faults, &supervisor, &comms_status}) {
      if (w->writer != nullptr) participant.publisher().delete_datawriter(w->writer);
    }
  }

  template <class PubSubType>
  void make(Writer& w, const char* name, QosClass qos, int depth) {
    w.name = name;
    w.writer = &participant.writer<PubSubType>(name, qos, depth);
  }

  template <class M>
  void write(Writer& w, M& m) {
    if (options.before_write) options.before_write();
    if (w.writer->write(&m)) {
      w.published.fetch_add(1, std::memory_order_relaxed);
    } else {
      w.failures.fetch_add(1, std::memory_order_relaxed);
    }
  }

  static bool due(const Writer& w, const TelemetrySnapshot& s) {
    return w.decimation > 0 && s.cycle % w.decimation == 0;
  }

  void publish_robot_info() {
    msg::RobotInfo m;
    set_header(m.header(), 0, "");
    m.robot(options.robot);
    m.loop_rate_hz(options.loop_rate_hz);
    m.joint_names(options.joint_names);
    m.foot_length_m(options.foot_length_m);
    m.foot_width_m(options.foot_width_m);
    write(robot_info, m);
  }

  void process(const Entry& e) {
    const TelemetrySnapshot& s = e.snapshot;
    last_stamp_ns = s.stamp_ns;
    last_cycle = s.cycle;
    if (due(joint_states, s)) {
      to_msg(s, options.joint_names, joint_states_msg);
      write(joint_states, joint_states_msg);
    }
    if (s.has_imu && due(imu, s)) {
      to_msg(s, imu_msg);
      write(imu, imu_msg);
    }
    if (s.has_estimator && due(estimator, s)) {
      to_msg(s, estimator_msg);
      write(estimator, estimator_msg);
    }
    if (s.has_controller) {
      if (due(controller, s)) {
        to_msg(s, controller_msg);
        write(controller, controller_msg);
      }
      if (!queue_published || s.controller.queue_revision != queue_revision) {
        to_msg(s, footsteps_msg);
        write(footsteps, footsteps_msg);
        queue_revision = s.controller.queue_revision;
        queue_published = true;
      }
      for (std::uint32_t i = 0; i < s.controller.num_corrections && i < kMaxCycleCorrections; ++i) {
        to_msg(s, s.controller.corrections_this_cycle[i], correction_msg);
        write(corrections, correction_msg);
      }
    }
    if (s.has_timing) {
      compute_max_ns = std::max(compute_max_ns, s.timing.compute_ns);
      wake_max_ns = std::max(wake_max_ns, s.timing.wake_latency_ns);
      if (due(cycle_timing, s)) {
        to_msg(s, compute_max_ns, wake_max_ns, timing_msg);
        write(cycle_timing, timing_msg);
        compute_max_ns = 0;
        wake_max_ns = -1;
      }
    }
    if (s.has_supervisor) {
      if (due(supervisor, s)) {
        to_msg(s, supervisor_msg);
        write(supervisor, supervisor_msg);
      }
      for (std::uint32_t i = 0; i < s.supervisor.num_faults && i < kMaxCycleFaults; ++i) {
        const FaultSnapshot& f = s.supervisor.faults[i];
        const std::string text =
            options.describe_fault ? options.describe_fault(f) : std::string(issue_name(f.issue));
        to_msg(s, f, text, fault_msg);
        write(faults, fault_msg);
      }
    }
    if (s.has_estimator && s.has_controller) {
      const std::lock_guard<std::mutex> lock(feet_mutex);
      if (s.controller.state == msg::ControllerState_Constants::STATE_STANDING &&
          s.estimator.valid) {
        const FootSnapshot& l = s.estimator.feet[0];
        const FootSnapshot& r = s.estimator.feet[1];
        feet = control::StanceFeet{{l.sole_position_m[0], l.sole_position_m[1], l.sole_yaw_rad},
                                   {r.sole_position_m[0], r.sole_position_m[1], r.sole_yaw_rad}};
      } else {
        feet.reset();
      }
    }
    const std::int64_t latency = monotonic_ns() - e.pushed_ns;
    latency_sum_ns.fetch_add(latency, std::memory_order_relaxed);
    latency_max_ns.store(std::max(latency_max_ns.load(std::memory_order_relaxed), latency),
                         std::memory_order_relaxed);
    processed.fetch_add(1, std::memory_order_release);
  }

  void publish_status() {
    const BridgeStats st = stats();
    msg::CommsStatus m;
    set_header(m.header(), last_stamp_ns, "");
    m.cycle(last_cycle);
    m.snapshots_pushed(st.pushed);
    m.ring_drops(st.dropped);
    m.ring_capacity(static_cast<std::uint32_t>(st.capacity));
    m.ring_high_water(static_cast<std::uint32_t>(st.high_water));
    m.publish_latency_mean_ns(st.latency_mean_ns);
    m.publish_latency_max_ns(st.latency_max_ns);
    for (const TopicStats& t : st.topics) {
      msg::TopicStatus ts;
      ts.topic(t.topic);
      ts.rate_hz(t.rate_hz);
      ts.published(t.published);
      ts.write_failures(t.write_failures);
      ts.subscribers(t.subscribers);
      m.topics().push_back(ts);
    }
    write(comms_status, m);
  }

  void run() {
    // Signals belong to the main thread (it decides about shutdown).
    sigset_t block;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, nullptr);
    publish_robot_info();
    const auto status_period = comms_status.rate_hz > 0.0
                                   ? std::chrono::duration<double>(1.0 / comms_status.rate_hz)
                                   : std::chrono::duration<double>(0.0);
    auto next_status =
        std::chrono::steady_clock::now() +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(status_period);
    for (;;) {
      const Entry* e = ring.front();
      if (e != nullptr) {
        process(*e);
        ring.pop();
      }
      if (comms_status.rate_hz > 0.0 && std::chrono::steady_clock::now() >= next_status) {
        publish_status();
        next_status +=
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(status_period);
      }
      if (e == nullptr) {
        // Stopped and drained. The ring is looked at again after the flag: a sample pushed just
        // before stop(), after the empty look above, would otherwise be left behind (seen: 260
        // of 261 processed).
        if (!running.load(std::memory_order_acquire)) {
          if (ring.front() != nullptr) continue;
          break;
        }
        std::this_thread::sleep_for(options.idle_sleep);
      }
    }
    if (comms_status.rate_hz > 0.0) publish_status();  // the final counts
    // Reliable readers (a recorder) get everything that was written before the writers go: wait,
    // boundedly, for their acknowledgements.
    // One deadline for all of them: per topic, a reader that had fallen behind held a SIGTERM's
    // exit for 11 topics x 2 s (measured inside user-mode Linux: 20 s).
    const auto deadline = std::chrono::steady_clock::now() + options.ack_timeout;
    for (Writer* w : {&robot_info, &joint_states, &imu, &estimator, &controller, &footsteps,
                      &corrections, &cycle_timing, &faults, &supervisor, &comms_status}) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      w->writer->wait_for_acknowledgments(
          eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(left.count() / 1'000'000'000),
                                         static_cast<std::uint32_t>(left.count() % 1'000'000'000)));
    }
  }

  BridgeStats stats() const {
    BridgeStats st;
    st.pushed = ring.pushed();
    st.dropped = ring.dropped();
    st.processed = processed.load(std::memory_order_acquire);
    st.high_water = ring.high_water();
    st.capacity = ring.capacity();
    const std::uint64_t n = std::max<std::uint64_t>(st.processed, 1);
    st.latency_mean_ns =
        latency_sum_ns.load(std::memory_order_relaxed) / static_cast<std::int64_t>(n);
    st.latency_max_ns = latency_max_ns.load(std::memory_order_relaxed);
    for (const Writer* w : {&robot_info, &joint_states, &imu, &estimator, &controller, &footsteps,
                            &corrections, &cycle_timing, &faults, &supervisor, &comms_status}) {
      dds::PublicationMatchedStatus ms;
      w->writer->get_publication_matched_status(ms);
      st.topics.push_back({w->name, w->rate_hz, w->published.load(std::memory_order_relaxed),
                           w->failures.load(std::memory_order_relaxed),
                           static_cast<std::uint32_t>(std::max(ms.current_count, 0))});
    }
    return st;
  }

  Participant& participant;
  firmware::DdsConfig config;
  TelemetryBridgeOptions options;
  SpscRing<Entry> ring;
  Entry* claimed = nullptr;

  Writer robot_info, joint_states, imu, estimator, controller, footsteps, corrections, cycle_timing,
      faults, supervisor, comms_status;
  // One message of each kind, reused: their strings and sequences keep their buffers.
  msg::JointStates joint_states_msg;
  msg::Imu imu_msg;
  msg::EstimatorState estimator_msg;
  msg::ControllerState controller_msg;
  msg::FootstepQueue footsteps_msg;
  msg::StepCorrection correction_msg;
  msg::CycleTiming timing_msg;
  msg::SupervisorState supervisor_msg;
  msg::Fault fault_msg;

  bool queue_published = false;
  std::uint64_t queue_revision = 0;
  std::int64_t compute_max_ns = 0, wake_max_ns = -1;
  std::int64_t last_stamp_ns = 0;
  std::uint64_t last_cycle = 0;
  std::atomic<std::int64_t> latency_sum_ns{0};
  std::atomic<std::int64_t> latency_max_ns{0};
  std::atomic<std::uint64_t> processed{0};

  mutable std::mutex feet_mutex;
  std::optional<control::StanceFeet> feet;

  std::atomic<bool> running{false};
  std::thread thread;
};

TelemetryBridge::TelemetryBridge(Participant& participant, const firmware::DdsConfig& config,
                                 TelemetryBridgeOptions options)
    : impl_(std::make_unique<Impl>(participant, config, std::move(options))) {}

TelemetryBridge::~TelemetryBridge() { stop(); }

bool TelemetryBridge::push(const TelemetrySnapshot& snapshot) noexcept {
  Entry* e = impl_->ring.claim();
  if (e == nullptr) return false;
  e->snapshot = snapshot;
  e->pushed_ns = monotonic_ns();
  impl_->ring.commit();
  return true;
}

TelemetrySnapshot* TelemetryBridge::claim() noexcept {
  impl_->claimed = impl_->ring.claim();
  return impl_->claimed != nullptr ? &impl_->claimed->snapshot : nullptr;
}

void TelemetryBridge::commit() noexcept {
  if (impl_->claimed == nullptr) return;
  impl_->claimed->pushed_ns = monotonic_ns();
  impl_->claimed = nullptr;
  impl_->ring.commit();
}

void TelemetryBridge::start() {
  if (impl_->thread.joinable()) return;
  impl_->running.store(true, std::memory_order_release);
  impl_->thread = std::thread([this] { impl_->run(); });
}

void TelemetryBridge::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->running.store(false, std::memory_order_release);
  impl_->thread.join();
}

bool TelemetryBridge::wait_idle(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (impl_->processed.load(std::memory_order_acquire) >= impl_->ring.pushed()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

bool TelemetryBridge::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  if (!wait_idle(timeout)) return false;
  const auto ms = timeout.count();
  const eprosima::fastrtps::Duration_t wait(static_cast<std::int32_t>(ms / 1000),
                                            static_cast<std::uint32_t>(ms % 1000) * 1'000'000);
  Impl& m = *impl_;
  for (Impl::Writer* w :
       {&m.robot_info, &m.joint_states, &m.imu, &m.estimator, &m.controller, &m.footsteps,
        &m.corrections, &m.cycle_timing, &m.faults, &m.supervisor, &m.comms_status}) {
    if (w->writer->wait_for_acknowledgments(wait) != ReturnCode_t::RETCODE_OK) {
      return false;
    }
  }
  return true;
}

BridgeStats TelemetryBridge::stats() const { return impl_->stats(); }

std::size_t TelemetryBridge::backlog() const noexcept {
  return static_cast<std::size_t>(impl_->ring.pushed() -
                                  impl_->processed.load(std::memory_order_acquire));
}

bool TelemetryBridge::wait_for_subscribers(std::uint32_t n,
                                           std::chrono::milliseconds timeout) const {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    bool all = true;
    for (const TopicStats& t : impl_->stats().topics) {
      // The status topic is only written at its own rate; every other topic counts.
      if (t.topic != topic::kCommsStatus && t.subscribers < n) all = false;
    }
    if (all) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::optional<control::StanceFeet> TelemetryBridge::standing_feet() const {
  const std::lock_guard<std::mutex> lock(impl_->feet_mutex);
  return impl_->feet;
}

}  // namespace stride::comms
