// Between the plain structs (telemetry snapshots, firmware commands) and the generated stride_msgs
// types. Off the real-time path: the publisher and listener threads call these. The messages are
// filled in place so that a thread can keep one of each and reuse its buffers.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "ros2_builtin.h"
#include "stride/comms/telemetry_snapshot.hpp"
#include "stride/firmware/commands.hpp"
#include "stride_msgs.h"

namespace stride::comms {

// ---- stamps: the control cycle's time in ns <-> builtin_interfaces/Time.
builtin_interfaces::msg::Time to_time(std::int64_t t_ns);
// Negative (a stamp before the clock's epoch) stays negative.
std::int64_t to_ns(const builtin_interfaces::msg::Time& t);
void set_header(std_msgs::msg::Header& h, std::int64_t stamp_ns, const char* frame_id);

// ---- telemetry: snapshot -> message.
void to_msg(const TelemetrySnapshot& s, std::span<const std::string> joint_names,
            stride_msgs::msg::JointStates& m);
void to_msg(const TelemetrySnapshot& s, stride_msgs::msg::Imu& m);
void to_msg(const TelemetrySnapshot& s, stride_msgs::msg::EstimatorState& m);
void to_msg(const TelemetrySnapshot& s, stride_msgs::msg::ControllerState& m);
void to_msg(const TelemetrySnapshot& s, stride_msgs::msg::FootstepQueue& m);
void to_msg(const TelemetrySnapshot& s, stride_msgs::msg::SupervisorState& m);
// compute_max_ns / wake_latency_max_ns: the worst since the previous message (the publisher
// tracks them over the cycles a decimated topic skips).
void to_msg(const TelemetrySnapshot& s, std::int64_t compute_max_ns,
            std::int64_t wake_latency_max_ns, stride_msgs::msg::CycleTiming& m);
void to_msg(const TelemetrySnapshot& s, const CorrectionSnapshot& c,
            stride_msgs::msg::StepCorrection& m);
void to_msg(const TelemetrySnapshot& s, const FaultSnapshot& f, const std::string& description,
            stride_msgs::msg::Fault& m);

// ---- commands: message -> firmware::Command. nullptr on success, else why the message cannot
// be a command at all (an unknown mode, a side that is neither foot, too many steps). Values are
// copied as they are: their validation is firmware::check_command's.
const char* to_command(const stride_msgs::msg::ArmCommand& m, firmware::Command& out);
const char* to_command(const stride_msgs::msg::ModeCommand& m, firmware::Command& out);
const char* to_command(const stride_msgs::msg::WalkVelocityCommand& m, firmware::Command& out);
const char* to_command(const stride_msgs::msg::GoalCommand& m, firmware::Command& out);
const char* to_command(const stride_msgs::msg::FootstepPlanCommand& m, firmware::Command& out);
const char* to_command(const stride_msgs::msg::LocalizationPoseCommand& m,
                       firmware::Command& out);

// ---- and back (stride-cmd, tests): firmware::Command -> message, stamped `stamp_ns`.
void to_msg(const firmware::WalkVelocityCommand& c, std::int64_t stamp_ns,
            stride_msgs::msg::WalkVelocityCommand& m);
void to_msg(const firmware::GoalCommand& c, std::int64_t stamp_ns,
            stride_msgs::msg::GoalCommand& m);
void to_msg(const firmware::FootstepPlanCommand& c, std::int64_t stamp_ns,
            stride_msgs::msg::FootstepPlanCommand& m);
void to_msg(const firmware::LocalizationPoseCommand& c, stride_msgs::msg::LocalizationPoseCommand& m);

// Names for logs and tools.
const char* mode_name(std::uint8_t mode);              // ModeCommand_Constants
const char* walking_state_name(std::uint8_t state);    // ControllerState_Constants::STATE_*
const char* supervisor_state_name(std::uint8_t state); // SupervisorState_Constants
const char* issue_name(std::uint8_t issue);            // Fault_Constants

}  // namespace stride::comms
