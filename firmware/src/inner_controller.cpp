#include "stride/firmware/inner_controller.hpp"

#include <cmath>
#include <stdexcept>

#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"

namespace stride::firmware {

namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The walking controller's adapter under the supervisor. The adapter is built to run on its own
// (its own start-up, damping and e-stop); here the supervisor owns those, so:
//  - its start-up posture hold neither enters motor mode nor ramps (the supervisor did both);
//  - engage() sends it Damp then Arm, the adapter's own way back to a clean start (walking state
//    restarted, posture hold from where the robot is), so that a re-arm after a fault never
//    resumes an old plan;
//  - a fall shows as the adapter switching itself to damping (the supervisor forwards no Damp
//    or EStop to it, engage() aside), which fallen() reports.
class SupervisedWalking final : public Controller, public CommandSink, public SupervisedController {
 public:
  explicit SupervisedWalking(const RobotConfig& robot)
      : adapter_(robot, robot.control.value_or(ControlConfig{}), startup_config(robot)) {}

  void step(std::int64_t now_ns, const hal::RobotState& state,
            hal::RobotCommand& command) override {
    adapter_.step(now_ns, state, command);
  }
  void fill_report(ControllerReport& report) const override { adapter_.fill_report(report); }
  const WalkingControllerAdapter& adapter() const { return adapter_; }
  bool submit(std::int64_t now_ns, const Command& command, const char** reason) override {
    return adapter_.submit(now_ns, command, reason);
  }
  bool fallen() const override {
    return adapter_.mode() == WalkingControllerAdapter::Mode::kDamping;
  }
  bool estimate_finite() const override {
    const control::EstimatedState& e = adapter_.walking().estimate();
    if (!e.valid) return true;  // nothing estimated yet
    return finite(e.world_T_pelvis.translation()) && finite(e.com_m) &&
           finite(e.com_velocity_mps) && e.dcm_m.allFinite() && std::isfinite(e.tilt_rad);
  }
  bool weight_support(const hal::RobotState& state, SensorTrust trust,
                      std::span<double> tau_Nm) override {
    return adapter_.weight_support(state, trust, tau_Nm);
  }
  void engage(std::int64_t now_ns, const hal::RobotState& /*state*/) override {
    adapter_.submit(now_ns, Command{DampCommand{}}, nullptr);
    adapter_.submit(now_ns, Command{ArmCommand{}}, nullptr);
  }

 private:
  static PostureHoldConfig startup_config(const RobotConfig& robot) {
    PostureHoldConfig p = posture_hold_config(robot);
    p.ramp_time_s = 0.0;
    p.enter_motor_mode = false;
    return p;
  }
  WalkingControllerAdapter adapter_;
};

}  // namespace

std::vector<std::string> inner_controller_names() { return {"posture_hold", "walking"}; }

InnerController wrap_inner_controller(std::string name, std::unique_ptr<Controller> controller) {
  InnerController c;
  c.name = std::move(name);
  c.sink = dynamic_cast<CommandSink*>(controller.get());
  c.hooks = dynamic_cast<SupervisedController*>(controller.get());
  c.controller = std::move(controller);
  return c;
}

InnerController make_inner_controller(std::string_view name, const RobotConfig& config) {
  if (name == "posture_hold") {
    // The supervisor has already ramped to the posture and enabled the drives.
    PostureHoldConfig p = posture_hold_config(config);
    p.ramp_time_s = 0.0;
    p.enter_motor_mode = false;
    return wrap_inner_controller("posture_hold", std::make_unique<PostureHold>(p));
  }
  if (name == "walking") {
    auto walking = std::make_unique<SupervisedWalking>(config);
    const WalkingControllerAdapter* adapter = &walking->adapter();
    InnerController c = wrap_inner_controller("walking", std::move(walking));
    c.walking = adapter;
    return c;
  }
  std::string known;
  for (const std::string& n : inner_controller_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + std::string(name) + "' (known: " + known +
                              ")");
}

}  // namespace stride::firmware
