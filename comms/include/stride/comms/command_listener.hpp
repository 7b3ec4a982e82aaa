// Commands from Fast DDS to the firmware. One reader per command topic (rt/stride/cmd/...:
// reliable, keep-last 1; footstep plans transient-local), drained by the listener's own thread
// (never Fast DDS's), and for every sample:
//   1. conversion to a firmware::Command (an unknown mode, a side that is neither foot, too many
//      steps: refused);
//   2. its stamp against the robot's clock (firmware::check_stamp: stale or from the future is
//      refused). E-stop and damp are exempt: a command that only makes the robot safer is never
//      refused for its stamp;
//   3. firmware::check_command: value checks, ranges, and footstep plans through the stepping
//      limits (against the standing feet when known);
//   4. CommandSink::submit(): the firmware's validated latest-value buffer (CommandBuffer), which
//      the real-time cycle polls.
// Each verdict is published on rt/stride/command_results (accepted or not, and why); a refused
// command changes nothing.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "stride/control/footstep.hpp"
#include "stride/firmware/command_validation.hpp"
#include "stride/firmware/commands.hpp"
#include "stride_msgs.h"

namespace stride::comms {

class Participant;

struct CommandListenerOptions {
  // The robot's clock, the one its telemetry is stamped with. Empty: CLOCK_MONOTONIC (the
  // firmware's cycle clock).
  std::function<std::int64_t()> now_ns;
  // Where the soles are while the robot stands (TelemetryBridge::standing_feet), for the first
  // steps of a plan. Empty or returning nothing: those are left to the walking controller.
  std::function<std::optional<control::StanceFeet>()> standing_feet;
};

struct Verdict {
  bool accepted = false;
  std::string reason;  // empty when accepted
};

// CommandResult_Constants::COMMAND_*.
inline constexpr std::size_t kNumCommandTopics = 6;

struct ListenerStats {
  std::array<std::uint64_t, kNumCommandTopics> received{};
  std::array<std::uint64_t, kNumCommandTopics> accepted{};
  std::uint64_t total_received = 0;
  std::uint64_t total_rejected = 0;
};

class CommandListener {
 public:
  // Creates the readers and the results writer; nothing is read before start().
  CommandListener(Participant& participant, firmware::CommandSink& sink,
                  const firmware::CommandLimits& limits, CommandListenerOptions options = {});
  ~CommandListener();
  CommandListener(const CommandListener&) = delete;
  CommandListener& operator=(const CommandListener&) = delete;

  void start();
  void stop();  // idempotent

  // The path of one received sample, without the transport (the listener thread calls these;
  // tests may call them from one other thread while the listener is not started). Publishes
  // the verdict.
  Verdict handle(const stride_msgs::msg::ArmCommand& m);
  Verdict handle(const stride_msgs::msg::ModeCommand& m);
  Verdict handle(const stride_msgs::msg::WalkVelocityCommand& m);
  Verdict handle(const stride_msgs::msg::GoalCommand& m);
  Verdict handle(const stride_msgs::msg::FootstepPlanCommand& m);
  Verdict handle(const stride_msgs::msg::LocalizationPoseCommand& m);

  ListenerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stride::comms
