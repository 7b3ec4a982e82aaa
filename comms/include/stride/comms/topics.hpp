// stride's DDS topics: names (ROS 2 style: DDS topic "rt/stride/<name>" is the ROS 2 topic
// "/stride/<name>"), types and QoS classes, in one table that the bridge, the listener and the
// tools share.
//
// QoS classes (qos_for() in participant.hpp turns them into Fast DDS QoS):
//   kTelemetry  RELIABLE, KEEP_LAST(depth from dds.history_s), TRANSIENT_LOCAL writers: a
//               recorder that keeps up loses nothing, and one that joins late still gets the
//               history; one that stalls makes the writer drop its oldest samples (the recorder
//               sees the gap in the sequence numbers), never blocks the publisher. Live readers
//               (stride-echo, dashboards) ask for VOLATILE and get what comes next.
//   kEvent      RELIABLE, KEEP_LAST(256), TRANSIENT_LOCAL writers: rare, every one matters (faults,
//               corrections, command results, footstep queue changes).
//   kLatched    RELIABLE, KEEP_LAST(1), TRANSIENT_LOCAL: state a late joiner needs (robot info).
//   kCommand    RELIABLE, KEEP_LAST(1), VOLATILE: only the newest command counts.
//   kStream     RELIABLE, KEEP_LAST(kStreamDepth), VOLATILE: a stream of measurements sent as
//               commands (localization poses): each one is an observation the firmware's gate
//               judges in order (its consistency window needs them all), so a reader stalled for
//               less than the history (10 s at 16 Hz) loses none; an old one is never replayed.
//               Measured inside user-mode Linux: a recorder lost 10 of 600 estimates with a
//               3 s history (32 at 10 Hz) while another participant joined; none with 16 s.
//   kPlan       RELIABLE, KEEP_LAST(1), TRANSIENT_LOCAL: footstep plans (a listener that starts
//               after the planner published still gets the plan; its stamp says if it is stale).
// A reliable writer serves best-effort readers too (stride-echo --best-effort).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace stride::comms {

enum class QosClass { kTelemetry, kEvent, kLatched, kCommand, kPlan, kStream };

// History of a kStream writer and reader.
inline constexpr int kStreamDepth = 160;
enum class Direction { kTelemetry, kCommand };

struct TopicInfo {
  const char* name;       // short name: "joint_states"
  const char* dds_name;   // "rt/stride/joint_states"
  const char* type_name;  // ROS 2 type: "stride_msgs/msg/JointStates"
  QosClass qos;
  Direction direction;
};

namespace topic {
// Telemetry.
inline constexpr const char* kRobotInfo = "rt/stride/robot_info";
inline constexpr const char* kJointStates = "rt/stride/joint_states";
inline constexpr const char* kImu = "rt/stride/imu";
inline constexpr const char* kEstimator = "rt/stride/estimator";
inline constexpr const char* kController = "rt/stride/controller";
inline constexpr const char* kFootsteps = "rt/stride/footsteps";
inline constexpr const char* kStepCorrections = "rt/stride/step_corrections";
inline constexpr const char* kCycleTiming = "rt/stride/cycle_timing";
inline constexpr const char* kFaults = "rt/stride/faults";
inline constexpr const char* kSupervisor = "rt/stride/supervisor";
inline constexpr const char* kCommsStatus = "rt/stride/comms_status";
inline constexpr const char* kCommandResults = "rt/stride/command_results";
// Commands.
inline constexpr const char* kArm = "rt/stride/cmd/arm";
inline constexpr const char* kMode = "rt/stride/cmd/mode";
inline constexpr const char* kWalkVelocity = "rt/stride/cmd/walk_velocity";
inline constexpr const char* kGoal = "rt/stride/cmd/goal";
inline constexpr const char* kFootstepPlan = "rt/stride/cmd/footstep_plan";
inline constexpr const char* kLocalizationPose = "rt/stride/cmd/localization_pose";
}  // namespace topic

std::span<const TopicInfo> all_topics();

// Finds a topic by its short name ("joint_states", "cmd/arm"), ROS 2 name ("/stride/joint_states")
// or DDS name ("rt/stride/joint_states").
std::optional<TopicInfo> find_topic(std::string_view name);

// The short name of a DDS topic name: "rt/stride/cmd/arm" -> "cmd/arm".
std::string short_name(std::string_view dds_name);

}  // namespace stride::comms
