#include "stride/comms/topics.hpp"

#include <array>

namespace stride::comms {
namespace {

constexpr std::array<TopicInfo, 18> kTopics = {{
    {"robot_info", topic::kRobotInfo, "stride_msgs/msg/RobotInfo", QosClass::kLatched,
     Direction::kTelemetry},
    {"joint_states", topic::kJointStates, "stride_msgs/msg/JointStates", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"imu", topic::kImu, "stride_msgs/msg/Imu", QosClass::kTelemetry, Direction::kTelemetry},
    {"estimator", topic::kEstimator, "stride_msgs/msg/EstimatorState", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"controller", topic::kController, "stride_msgs/msg/ControllerState", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"footsteps", topic::kFootsteps, "stride_msgs/msg/FootstepQueue", QosClass::kEvent,
     Direction::kTelemetry},
    {"step_corrections", topic::kStepCorrections, "stride_msgs/msg/StepCorrection",
     QosClass::kEvent, Direction::kTelemetry},
    {"cycle_timing", topic::kCycleTiming, "stride_msgs/msg/CycleTiming", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"faults", topic::kFaults, "stride_msgs/msg/Fault", QosClass::kEvent, Direction::kTelemetry},
    {"supervisor", topic::kSupervisor, "stride_msgs/msg/SupervisorState", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"comms_status", topic::kCommsStatus, "stride_msgs/msg/CommsStatus", QosClass::kTelemetry,
     Direction::kTelemetry},
    {"command_results", topic::kCommandResults, "stride_msgs/msg/CommandResult", QosClass::kEvent,
     Direction::kTelemetry},
    {"cmd/arm", topic::kArm, "stride_msgs/msg/ArmCommand", QosClass::kCommand, Direction::kCommand},
    {"cmd/mode", topic::kMode, "stride_msgs/msg/ModeCommand", QosClass::kCommand,
     Direction::kCommand},
    {"cmd/walk_velocity", topic::kWalkVelocity, "stride_msgs/msg/WalkVelocityCommand",
     QosClass::kCommand, Direction::kCommand},
    {"cmd/goal", topic::kGoal, "stride_msgs/msg/GoalCommand", QosClass::kCommand,
     Direction::kCommand},
    {"cmd/footstep_plan", topic::kFootstepPlan, "stride_msgs/msg/FootstepPlanCommand",
     QosClass::kPlan, Direction::kCommand},
    {"cmd/localization_pose", topic::kLocalizationPose, "stride_msgs/msg/LocalizationPoseCommand",
     QosClass::kStream, Direction::kCommand},
}};

constexpr std::string_view kDdsPrefix = "rt/stride/";
constexpr std::string_view kRosPrefix = "/stride/";

}  // namespace

std::span<const TopicInfo> all_topics() { return kTopics; }

std::string short_name(std::string_view dds_name) {
  if (dds_name.starts_with(kDdsPrefix)) dds_name.remove_prefix(kDdsPrefix.size());
  return std::string(dds_name);
}

std::optional<TopicInfo> find_topic(std::string_view name) {
  if (name.starts_with(kDdsPrefix)) {
    name.remove_prefix(kDdsPrefix.size());
  } else if (name.starts_with(kRosPrefix)) {
    name.remove_prefix(kRosPrefix.size());
  }
  for (const TopicInfo& t : kTopics) {
    if (name == t.name) return t;
  }
  return std::nullopt;
}

}  // namespace stride::comms
