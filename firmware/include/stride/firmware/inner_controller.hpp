// The controllers the supervisor can wrap, by name (`stride --controller NAME`), with the optional
// interfaces each offers (CommandSink for walking commands, SupervisedController for falls and
// estimate health), found once at start-up.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stride/firmware/commands.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/firmware/supervised_controller.hpp"

namespace stride::firmware {

class WalkingControllerAdapter;

struct InnerController {
  std::string name;
  std::unique_ptr<Controller> controller;
  CommandSink* sink = nullptr;            // null: takes no walking commands
  SupervisedController* hooks = nullptr;  // null: no fall flag, no estimate to check
  // The walking controller, when it is the inner one (telemetry reads its estimate and plan).
  const WalkingControllerAdapter* walking = nullptr;
};

// The names make_inner_controller() accepts, the default first.
std::vector<std::string> inner_controller_names();

// "posture_hold": stands in the configured posture (posture_hold.posture, joints[].gains) once
// the supervisor's ramp has brought it there; takes no walking commands.
// Throws std::invalid_argument for an unknown name (the message lists the known ones).
InnerController make_inner_controller(std::string_view name, const RobotConfig& config);

// Fills sink and hooks from what `controller` implements.
InnerController wrap_inner_controller(std::string name, std::unique_ptr<Controller> controller);

}  // namespace stride::firmware
