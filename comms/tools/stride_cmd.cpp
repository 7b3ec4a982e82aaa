// stride-cmd: sends one command to the robot over Fast DDS and prints the robot's verdict.
//
//   stride-cmd [options] arm | stand | walk | damp | estop | mode N
//   stride-cmd [options] walk_velocity VX_MPS VY_MPS WZ_RADPS [DURATION_S]
//   stride-cmd [options] goal X_M Y_M YAW_RAD
//   stride-cmd [options] footsteps FILE.yaml
//   stride-cmd [options] localization X_M Y_M YAW_RAD [SIGMA_XY_M SIGMA_YAW_RAD]
// options: --stamp-age S   stamp the command S seconds in the past (negative: future)
//          --repeat HZ --for S  send it again at HZ for S seconds (a stream: localization, an
//                       open-ended walk_velocity); the last verdict decides the exit status
//          --timeout S  how long to wait for the robot (default 5)
//          --config robot.yaml | --domain N, --interfaces A,B
//
// The command is stamped with the robot's clock, read from its telemetry (so the robot must be
// publishing), then written (reliable; footstep plans transient-local) once the robot's listener
// is matched; the verdict comes back on rt/stride/command_results. With no verdict after 2 s the
// command is sent again, freshly stamped (a first sample can be lost while the robot's side of
// discovery is still completing, seen inside user-mode Linux); a verdict on any of the copies
// counts. Every command is a latest value, so a copy the robot also took changes nothing.
// FILE.yaml for footsteps:
//   steps: [{side: left, x: 0.1, y: 0.1, yaw: 0.0}, ...]   step_duration_s: 0.8 (optional)
//   double_support_s: 0.2 (optional)
// Exit status: 0 accepted, 1 refused (the reason is printed), 2 bad usage, 3 no robot / no answer.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/robot_clock.hpp"
#include "stride/comms/topics.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "stride_msgsPubSubTypes.h"
#include "tool_options.hpp"

namespace {

using namespace stride::comms;
namespace msg = stride_msgs::msg;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride-cmd: %s\n", why);
  std::fprintf(stderr,
               "usage: stride-cmd [options] arm | stand | walk | damp | estop | mode N\n"
               "       stride-cmd [options] walk_velocity VX VY WZ [DURATION_S]\n"
               "       stride-cmd [options] goal X Y YAW\n"
               "       stride-cmd [options] footsteps FILE.yaml\n"
               "       stride-cmd [options] localization X Y YAW [SIGMA_XY SIGMA_YAW]\n"
               "options: --stamp-age S, --repeat HZ --for S, --timeout S\n%s",
               tools::kDdsUsage);
  return 2;
}

std::optional<double> number(const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0') return std::nullopt;
  return v;  // NaN and inf pass: the robot is the one to refuse them
}

// The message to send, filled at send time with the stamp.
struct Outgoing {
  std::uint8_t code = 0;
  std::function<void(std::int64_t stamp_ns)> send;
  std::function<bool()> matched;
};

// A writer for the command and the message it sends; `out.matched` says when the robot listens.
template <class M, class PubSubType>
std::pair<fdds::DataWriter*, std::shared_ptr<M>> make(Participant& p, Outgoing& out,
                                                      const char* topic_name, QosClass qos) {
  fdds::DataWriter* w = &p.writer<PubSubType>(topic_name, qos, 1);
  out.matched = [w] {
    fdds::PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    return st.current_count > 0;
  };
  return {w, std::make_shared<M>()};
}

stride::firmware::FootstepPlanCommand load_plan(const std::string& path) {
  using stride::firmware::YamlDocument;
  using stride::firmware::YamlReader;
  const YamlDocument doc = YamlDocument::from_file(path);
  const YamlReader root = doc.root();
  stride::firmware::FootstepPlanCommand p;
  const YamlReader steps = root.seq("steps");
  if (steps.size() > stride::firmware::kMaxPlanSteps) {
    throw steps.error("at most 64 steps");
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const YamlReader s = steps.at(i);
    const std::string side = s.get<std::string>("side");
    if (side != "left" && side != "right") throw s.error("side", "must be left or right");
    p.steps[i].side =
        side == "left" ? stride::firmware::Side::kLeft : stride::firmware::Side::kRight;
    p.steps[i].world_sole = {s.get<double>("x"), s.get<double>("y"), s.get_or<double>("yaw", 0.0)};
  }
  p.num_steps = steps.size();
  p.step_duration_s = root.get_or<double>("step_duration_s", 0.0);
  p.double_support_s = root.get_or<double>("double_support_s", 0.0);
  doc.check_unknown_keys();
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  tools::DdsOptions dds_options;
  double stamp_age_s = 0.0, repeat_hz = 0.0, repeat_for_s = 0.0, timeout_s = 5.0;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string error;
    if (tools::parse_dds_option(argc, argv, i, dds_options, error)) {
      if (!error.empty()) return usage(error.c_str());
    } else if ((a == "--stamp-age" || a == "--repeat" || a == "--for" || a == "--timeout") &&
               i + 1 < argc) {
      const std::optional<double> v = number(argv[++i]);
      if (!v) return usage((a + " needs a number").c_str());
      (a == "--stamp-age" ? stamp_age_s
       : a == "--repeat"  ? repeat_hz
       : a == "--for"     ? repeat_for_s
                          : timeout_s) = *v;
    } else if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else {
      args.push_back(a);
    }
  }
  if (args.empty()) return usage("no command given");
  const std::string& what = args[0];
  std::vector<double> nums;
  if (what != "footsteps") {
    for (std::size_t i = 1; i < args.size(); ++i) {
      const std::optional<double> v = number(args[i].c_str());
      if (!v) return usage(("'" + args[i] + "' is not a number").c_str());
      nums.push_back(*v);
    }
  }

  try {
    Participant participant(tools::dds_config(dds_options), "stride-cmd");
    RobotClock clock(participant);
    // Transient local (depth 0: everything the robot's results writer holds): the robot may
    // answer before its writer has discovered this reader, which a volatile reader would miss.
    // Old verdicts are told apart by the command's stamp.
    fdds::DataReader& results = participant.reader<msg::CommandResultPubSubType>(
        topic::kCommandResults, QosClass::kEvent, 0);

    Outgoing out;
    namespace k = msg::CommandResult_Constants;

    if (what == "arm" || what == "stand" || what == "walk" || what == "damp" || what == "estop" ||
        what == "mode") {
      if (what == "arm") {
        if (!nums.empty()) return usage("arm takes no arguments");
        auto [w, m] = make<msg::ArmCommand, msg::ArmCommandPubSubType>(
            participant, out, topic::kArm, QosClass::kCommand);
        out.code = k::COMMAND_ARM;
        out.send = [w, m](std::int64_t t) {
          set_header(m->header(), t, "");
          w->write(m.get());
        };
      } else {
        namespace mc = msg::ModeCommand_Constants;
        std::uint8_t mode = what == "stand"  ? mc::STAND
                            : what == "walk" ? mc::WALK
                            : what == "damp" ? mc::DAMP
                                             : mc::ESTOP;
        if (what == "mode") {
          if (nums.size() != 1 || nums[0] < 0 || nums[0] > 255) return usage("mode N (0..255)");
          mode = static_cast<std::uint8_t>(nums[0]);
        } else if (!nums.empty()) {
          return usage((what + " takes no arguments").c_str());
        }
        auto [w, m] = make<msg::ModeCommand, msg::ModeCommandPubSubType>(
            participant, out, topic::kMode, QosClass::kCommand);
        m->mode(mode);
        out.code = k::COMMAND_MODE;
        out.send = [w, m](std::int64_t t) {
          set_header(m->header(), t, "");
          w->write(m.get());
        };
      }
    } else if (what == "walk_velocity") {
      if (nums.size() < 3 || nums.size() > 4) return usage("walk_velocity VX VY WZ [DURATION_S]");
      const stride::firmware::WalkVelocityCommand c{nums[0], nums[1], nums[2],
                                                    nums.size() == 4 ? nums[3] : 0.0};
      auto [w, m] = make<msg::WalkVelocityCommand, msg::WalkVelocityCommandPubSubType>(
          participant, out, topic::kWalkVelocity, QosClass::kCommand);
      out.code = k::COMMAND_WALK_VELOCITY;
      out.send = [w, m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else if (what == "goal") {
      if (nums.size() != 3) return usage("goal X Y YAW");
      const stride::firmware::GoalCommand c{{nums[0], nums[1], nums[2]}};
      auto [w, m] = make<msg::GoalCommand, msg::GoalCommandPubSubType>(
          participant, out, topic::kGoal, QosClass::kCommand);
      out.code = k::COMMAND_GOAL;
      out.send = [w, m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else if (what == "footsteps") {
      if (args.size() != 2) return usage("footsteps FILE.yaml");
      const stride::firmware::FootstepPlanCommand c = load_plan(args[1]);
      auto [w, m] = make<msg::FootstepPlanCommand, msg::FootstepPlanCommandPubSubType>(
          participant, out, topic::kFootstepPlan, QosClass::kPlan);
      out.code = k::COMMAND_FOOTSTEP_PLAN;
      out.send = [w, m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else if (what == "localization") {
      if (nums.size() != 3 && nums.size() != 5) {
        return usage("localization X Y YAW [SIGMA_XY SIGMA_YAW]");
      }
      stride::firmware::LocalizationPoseCommand c;
      c.world_frame_pose = {nums[0], nums[1], nums[2]};
      const double sxy = nums.size() == 5 ? nums[3] : 0.01,
                   syaw = nums.size() == 5 ? nums[4] : 0.01;
      c.covariance = {sxy * sxy, 0, 0, 0, sxy * sxy, 0, 0, 0, syaw * syaw};
      auto [w, m] = make<msg::LocalizationPoseCommand, msg::LocalizationPoseCommandPubSubType>(
          participant, out, topic::kLocalizationPose, QosClass::kStream);
      out.code = k::COMMAND_LOCALIZATION_POSE;
      out.send = [w, m, c](std::int64_t t) mutable {
        c.stamp_ns = t;
        to_msg(c, *m);
        w->write(m.get());
      };
    } else {
      return usage(("unknown command '" + what + "'").c_str());
    }

    const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    if (!clock.wait(timeout)) {
      std::fprintf(stderr, "stride-cmd: no telemetry from a robot on domain %u within %.1f s\n",
                   participant.domain_id(), timeout_s);
      return 3;
    }
    const auto match_end = Clock::now() + timeout;
    while (!out.matched()) {
      if (Clock::now() > match_end) {
        std::fprintf(stderr, "stride-cmd: the robot does not listen to commands (no match)\n");
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // The results reader must be matched too, or the verdict could be missed.
    for (;;) {
      fdds::SubscriptionMatchedStatus st;
      results.get_subscription_matched_status(st);
      if (st.current_count > 0) break;
      if (Clock::now() > match_end) {
        std::fprintf(stderr, "stride-cmd: the robot publishes no command results\n");
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }

    const int repeats =
        repeat_hz > 0.0 ? std::max(1, static_cast<int>(std::lround(repeat_hz * repeat_for_s))) : 1;
    int rc = 3;
    std::int64_t last_stamp = 0;
    for (int n = 0; n < repeats; ++n) {
      const auto t_send = Clock::now();
      last_stamp = *clock.now_ns() - static_cast<std::int64_t>(stamp_age_s * 1e9);
      out.send(last_stamp);
      // Wait for the verdict on this command (same command kind and one of its stamps).
      constexpr std::size_t kMaxCopies = 16;
      std::int64_t stamps[kMaxCopies] = {last_stamp};
      std::size_t copies = 1;
      const auto resend_every = std::chrono::seconds(2);
      auto next_copy = Clock::now() + resend_every;
      const auto end = Clock::now() + timeout;
      bool answered = false;
      while (!answered && Clock::now() < end) {
        if (Clock::now() >= next_copy && copies < kMaxCopies) {
          last_stamp = *clock.now_ns() - static_cast<std::int64_t>(stamp_age_s * 1e9);
          stamps[copies++] = last_stamp;
          out.send(last_stamp);
          next_copy = Clock::now() + resend_every;
        }
        msg::CommandResult r;
        fdds::SampleInfo info;
        while (results.take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
          const std::int64_t st = to_ns(r.command_stamp());
          bool ours = false;
          for (std::size_t c = 0; c < copies; ++c) ours = ours || stamps[c] == st;
          if (!info.valid_data || r.command() != out.code || !ours) continue;
          answered = true;
          rc = r.accepted() ? 0 : 1;
          if (n == repeats - 1 || !r.accepted()) {
            if (r.accepted()) {
              std::printf("accepted: %s\n", what.c_str());
            } else {
              std::printf("rejected: %s: %s\n", what.c_str(), r.reason().c_str());
            }
          }
        }
        if (!answered) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      if (!answered) {
        std::fprintf(stderr, "stride-cmd: no verdict from the robot within %.1f s\n", timeout_s);
        return 3;
      }
      if (n + 1 < repeats) {
        std::this_thread::sleep_until(t_send + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(1.0 / repeat_hz)));
      }
    }
    return rc;
  } catch (const stride::firmware::ConfigError& e) {
    std::fprintf(stderr, "stride-cmd: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-cmd: %s\n", e.what());
    return 1;
  }
}
