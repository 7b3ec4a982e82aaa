#include "stride/comms/command_listener.hpp"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <thread>
#include <vector>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;
namespace k = msg::CommandResult_Constants;

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::uint8_t code_of(const msg::ArmCommand&) { return k::COMMAND_ARM; }
std::uint8_t code_of(const msg::ModeCommand&) { return k::COMMAND_MODE; }
std::uint8_t code_of(const msg::WalkVelocityCommand&) { return k::COMMAND_WALK_VELOCITY; }
std::uint8_t code_of(const msg::GoalCommand&) { return k::COMMAND_GOAL; }
std::uint8_t code_of(const msg::FootstepPlanCommand&) { return k::COMMAND_FOOTSTEP_PLAN; }
std::uint8_t code_of(const msg::LocalizationPoseCommand&) { return k::COMMAND_LOCALIZATION_POSE; }

// Commands that only make the robot safer are never refused for their stamp.
bool stamp_exempt(const msg::ModeCommand& m) {
  return m.mode() == msg::ModeCommand_Constants::DAMP ||
         m.mode() == msg::ModeCommand_Constants::ESTOP;
}
template <class M>
bool stamp_exempt(const M&) {
  return false;
}

}  // namespace

struct CommandListener::Impl {
  Impl(Participant& p, firmware::CommandSink& s, const firmware::CommandLimits& l,
       CommandListenerOptions o)
      : participant(p), sink(s), limits(l), options(std::move(o)) {
    if (!options.now_ns) options.now_ns = monotonic_ns;
    results = &participant.writer<msg::CommandResultPubSubType>(topic::kCommandResults,
                                                                QosClass::kEvent, 0);
    add<msg::ArmCommand, msg::ArmCommandPubSubType>(topic::kArm, QosClass::kCommand);
    add<msg::ModeCommand, msg::ModeCommandPubSubType>(topic::kMode, QosClass::kCommand, 16);
    add<msg::WalkVelocityCommand, msg::WalkVelocityCommandPubSubType>(topic::kWalkVelocity,
                                                                      QosClass::kCommand);
    add<msg::GoalCommand, msg::GoalCommandPubSubType>(topic::kGoal, QosClass::kCommand);
    add<msg::FootstepPlanCommand, msg::FootstepPlanCommandPubSubType>(topic::kFootstepPlan,
                                                                      QosClass::kPlan);
    add<msg::LocalizationPoseCommand, msg::LocalizationPoseCommandPubSubType>(
        topic::kLocalizationPose, QosClass::kStream, kStreamDepth);
    waitset.attach_condition(wake);
  }

  ~Impl() {
    // Conditions leave the wait set before their readers go; the participant may live on.
    waitset.detach_condition(wake);
    for (dds::DataReader* r : readers) {
      waitset.detach_condition(r->get_statuscondition());
      participant.subscriber().delete_datareader(r);
    }
    participant.publisher().delete_datawriter(results);
  }

  // A reader and the function that drains it into handle().
  // depth: the reader's own history. Keep-last 1 (the newest command wins) except for modes:
  // an e-stop followed at once by another mode must not be replaced before it is read.
  template <class M, class PubSubType>
  void add(const char* name, QosClass qos, int depth = 1) {
    dds::DataReader* r = &participant.reader<PubSubType>(name, qos, depth);
    r->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
    waitset.attach_condition(r->get_statuscondition());
    readers.push_back(r);
    drains.push_back([this, r] {
      M m;
      dds::SampleInfo info;
      while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) handle(m);
      }
    });
  }

  template <class M>
  Verdict handle(const M& m) {
    const std::lock_guard<std::mutex> lock(mutex);  // one verdict at a time, in order
    const std::uint8_t code = code_of(m);
    const std::int64_t now = options.now_ns();
    received[code].fetch_add(1, std::memory_order_relaxed);
    total_received.fetch_add(1, std::memory_order_relaxed);

    const char* why = nullptr;
    firmware::Command command;
    why = to_command(m, command);
    if (why == nullptr && !stamp_exempt(m)) {
      const double max_age = std::holds_alternative<firmware::LocalizationPoseCommand>(command)
                                 ? limits.localization_max_age_s
                                 : limits.max_age_s;
      why = firmware::check_stamp(now, to_ns(m.header().stamp()), max_age, limits.max_future_s,
                                  reason_buf);
    }
    if (why == nullptr) {
      std::optional<control::StanceFeet> feet;
      if (std::holds_alternative<firmware::FootstepPlanCommand>(command) && options.standing_feet) {
        feet = options.standing_feet();
      }
      why = firmware::check_command(command, limits, feet ? &*feet : nullptr, reason_buf);
    }
    if (why == nullptr) {
      const char* refused = nullptr;
      if (!sink.submit(now, command, &refused)) {
        why = refused != nullptr ? refused : "refused by the firmware's command buffer";
      }
    }
    Verdict v;
    v.accepted = why == nullptr;
    if (v.accepted) {
      accepted[code].fetch_add(1, std::memory_order_relaxed);
    } else {
      v.reason = why;
      total_rejected.fetch_add(1, std::memory_order_relaxed);
    }

    result.header().stamp(to_time(now));
    result.command(code);
    result.command_stamp(m.header().stamp());
    result.accepted(v.accepted);
    result.reason(v.reason);
    result.received(total_received.load(std::memory_order_relaxed));
    result.rejected(total_rejected.load(std::memory_order_relaxed));
    results->write(&result);
    return v;
  }

  void run() {
    sigset_t block;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, nullptr);
    dds::ConditionSeq active;
    while (running.load(std::memory_order_acquire)) {
      // The timeout only bounds how long a lost wake-up could delay stop().
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 200'000'000));
      for (auto& drain : drains) drain();
    }
  }

  Participant& participant;
  firmware::CommandSink& sink;
  firmware::CommandLimits limits;
  CommandListenerOptions options;
  dds::DataWriter* results = nullptr;
  msg::CommandResult result;
  dds::WaitSet waitset;
  dds::GuardCondition wake;
  std::vector<std::function<void()>> drains;
  std::vector<dds::DataReader*> readers;
  std::mutex mutex;
  char reason_buf[256] = {};
  std::array<std::atomic<std::uint64_t>, kNumCommandTopics> received{}, accepted{};
  std::atomic<std::uint64_t> total_received{0}, total_rejected{0};
  std::atomic<bool> running{false};
  std::thread thread;
};

CommandListener::CommandListener(Participant& participant, firmware::CommandSink& sink,
                                 const firmware::CommandLimits& limits,
                                 CommandListenerOptions options)
    : impl_(std::make_unique<Impl>(participant, sink, limits, std::move(options))) {}

CommandListener::~CommandListener() { stop(); }

void CommandListener::start() {
  if (impl_->thread.joinable()) return;
  impl_->running.store(true, std::memory_order_release);
  impl_->thread = std::thread([this] { impl_->run(); });
}

void CommandListener::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->running.store(false, std::memory_order_release);
  impl_->wake.set_trigger_value(true);
  impl_->thread.join();
  impl_->wake.set_trigger_value(false);
}

Verdict CommandListener::handle(const msg::ArmCommand& m) { return impl_->handle(m); }
Verdict CommandListener::handle(const msg::ModeCommand& m) { return impl_->handle(m); }
Verdict CommandListener::handle(const msg::WalkVelocityCommand& m) { return impl_->handle(m); }
Verdict CommandListener::handle(const msg::GoalCommand& m) { return impl_->handle(m); }
Verdict CommandListener::handle(const msg::FootstepPlanCommand& m) { return impl_->handle(m); }
Verdict CommandListener::handle(const msg::LocalizationPoseCommand& m) { return impl_->handle(m); }

ListenerStats CommandListener::stats() const {
  ListenerStats s;
  for (std::size_t i = 0; i < kNumCommandTopics; ++i) {
    s.received[i] = impl_->received[i].load(std::memory_order_relaxed);
    s.accepted[i] = impl_->accepted[i].load(std::memory_order_relaxed);
  }
  s.total_received = impl_->total_received.load(std::memory_order_relaxed);
  s.total_rejected = impl_->total_rejected.load(std::memory_order_relaxed);
  return s;
}

}  // namespace stride::comms
