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
// Arguments are checked before anything goes on the network, and refused with exit status 2 and a
// message naming the argument: numbers must be finite, `mode N` an integer 0..255, durations,
// sigmas, --timeout, --repeat and --for not negative (and --timeout, --repeat, --for > 0), a plan
// at least one step; then the firmware's own value checks (validate_command, command_buffer.hpp).
// Limits that depend on the robot (speeds, distances, yaw ranges, step geometry) are the robot's
// to judge: it refuses with a reason (exit 1).
// Exit status: 0 accepted, 1 refused by the robot (the reason is printed), 2 bad usage or a bad
// argument, 3 no robot / no answer.
#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <initializer_list>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/robot_clock.hpp"
#include "stride/comms/topics.hpp"
#include "stride/firmware/command_buffer.hpp"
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

// A bad argument: the message names it; nothing was sent (no DDS participant exists yet).
int refuse(const std::string& why) {
  std::fprintf(stderr, "stride-cmd: %s\n", why.c_str());
  return 2;
}

// The whole of `text` as a finite number, else why not (naming the argument `name`). NaN and inf
// are refused here rather than by the robot: a firmware that missed one would act on it.
std::optional<std::string> finite_arg(const std::string& text, const std::string& name,
                                      double& out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return name + ": '" + text + "' is not a number";
  if (!std::isfinite(v)) return name + ": '" + text + "' is not a finite number";
  out = v;
  return std::nullopt;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// An option's (finite) value in (0, max_v], or [-max_v, max_v] when `signed_ok`.
std::optional<std::string> check_option(const std::string& name, double v, double max_v,
                                        bool signed_ok) {
  if (signed_ok) {
    if (std::abs(v) > max_v) return name + ": must be within +-" + number_text(max_v);
    return std::nullopt;
  }
  if (!(v > 0.0)) return name + ": must be > 0 (got " + number_text(v) + ")";
  if (v > max_v) {
    return name + ": must be <= " + number_text(max_v) + " (got " + number_text(v) + ")";
  }
  return std::nullopt;
}

// What the command line asks to send.
struct Request {
  std::string what;
  std::uint8_t mode = 0;                             // stand, walk, damp, estop, mode N
  std::optional<stride::firmware::Command> command;  // walk_velocity, goal, footsteps, localization
};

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
  if (steps.size() == 0) throw steps.error("must list at least one step");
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
  p.step_duration_s = root.get_or<double>("step_duration_s", 0.0, stride::firmware::at_least(0.0));
  p.double_support_s =
      root.get_or<double>("double_support_s", 0.0, stride::firmware::at_least(0.0));
  doc.check_unknown_keys();
  return p;
}

// Why the command line cannot be sent: a malformed command (usage) or a bad value.
struct Refusal {
  std::string why;
  bool usage = false;
};

Refusal bad_usage(std::string why) { return {std::move(why), true}; }

// The command the arguments ask for, or the reason it cannot be sent. Throws ConfigError for a bad
// footsteps file (it names the file, line and key).
std::optional<Refusal> parse_request(const std::vector<std::string>& args, Request& r) {
  namespace mc = msg::ModeCommand_Constants;
  r.what = args[0];
  const std::string& what = r.what;
  const std::size_t n = args.size() - 1;
  // Argument i (1-based) as a finite number; `names` name them in errors.
  std::vector<double> v;
  auto numbers = [&](std::initializer_list<const char*> names) -> std::optional<Refusal> {
    std::size_t i = 1;
    for (const char* name : names) {
      if (i > n) break;
      double x = 0.0;
      if (auto e = finite_arg(args[i], what + " " + name, x)) return Refusal{*e};
      v.push_back(x);
      ++i;
    }
    return std::nullopt;
  };
  auto at_least_zero = [&](std::size_t i, const char* name) -> std::optional<Refusal> {
    if (v[i] < 0.0) return Refusal{what + " " + name + ": must be >= 0 (got " + args[i + 1] + ")"};
    return std::nullopt;
  };

  if (what == "arm" || what == "stand" || what == "walk" || what == "damp" || what == "estop") {
    if (n != 0) return bad_usage(what + " takes no arguments");
    r.mode = what == "stand"  ? mc::STAND
             : what == "walk" ? mc::WALK
             : what == "damp" ? mc::DAMP
                              : mc::ESTOP;
  } else if (what == "mode") {
    if (n != 1) return bad_usage("mode N (an integer 0..255)");
    // An integer, not a number that happens to convert: `mode 2.5` would have gone out as mode 2.
    const std::string& t = args[1];
    char* end = nullptr;
    errno = 0;
    const long m = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE || m < 0 || m > 255) {
      return Refusal{"mode N: '" + t + "' is not an integer in 0..255"};
    }
    r.mode = static_cast<std::uint8_t>(m);
  } else if (what == "walk_velocity") {
    if (n < 3 || n > 4) return bad_usage("walk_velocity VX VY WZ [DURATION_S]");
    if (auto e = numbers({"VX", "VY", "WZ", "DURATION_S"})) return e;
    if (n == 4) {
      if (auto e = at_least_zero(3, "DURATION_S")) return e;
    }
    r.command = stride::firmware::WalkVelocityCommand{v[0], v[1], v[2], n == 4 ? v[3] : 0.0};
  } else if (what == "goal") {
    if (n != 3) return bad_usage("goal X Y YAW");
    if (auto e = numbers({"X", "Y", "YAW"})) return e;
    r.command = stride::firmware::GoalCommand{{v[0], v[1], v[2]}};
  } else if (what == "footsteps") {
    if (n != 1) return bad_usage("footsteps FILE.yaml");
    r.command = load_plan(args[1]);
  } else if (what == "localization") {
    if (n != 3 && n != 5) return bad_usage("localization X Y YAW [SIGMA_XY SIGMA_YAW]");
    if (auto e = numbers({"X", "Y", "YAW", "SIGMA_XY", "SIGMA_YAW"})) return e;
    double sxy = 0.01, syaw = 0.01;
    if (n == 5) {
      // The variance is the square: a negative sigma would pass every check downstream.
      if (auto e = at_least_zero(3, "SIGMA_XY")) return e;
      if (auto e = at_least_zero(4, "SIGMA_YAW")) return e;
      sxy = v[3];
      syaw = v[4];
    }
    stride::firmware::LocalizationPoseCommand c;
    c.world_frame_pose = {v[0], v[1], v[2]};
    c.covariance = {sxy * sxy, 0, 0, 0, sxy * sxy, 0, 0, 0, syaw * syaw};
    r.command = c;
  } else {
    return bad_usage("unknown command '" + what + "'");
  }
  // The firmware's value checks, the same the robot runs first: whatever the tool missed above.
  if (r.command) {
    if (const char* why = stride::firmware::validate_command(*r.command)) return Refusal{why};
  }
  return std::nullopt;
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
    } else if (a == "--stamp-age" || a == "--repeat" || a == "--for" || a == "--timeout") {
      if (i + 1 >= argc) return usage((a + " needs a number").c_str());
      double v = 0.0;
      if (auto e = finite_arg(argv[++i], a, v)) return refuse(*e);
      // Bounded so that the seconds stay meaningful as nanoseconds, milliseconds and a count of
      // repeats (1e300 overflowed each of those).
      std::optional<std::string> e;
      if (a == "--stamp-age") {
        e = check_option(a, v, 86400.0, true);
        stamp_age_s = v;
      } else if (a == "--repeat") {
        e = check_option(a, v, 1000.0, false);
        repeat_hz = v;
      } else if (a == "--for") {
        e = check_option(a, v, 86400.0, false);
        repeat_for_s = v;
      } else {
        e = check_option(a, v, 3600.0, false);
        timeout_s = v;
      }
      if (e) return refuse(*e);
    } else if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else {
      args.push_back(a);
    }
  }
  // One without the other used to be ignored (one send) without a word. (Both are > 0 once given.)
  if ((repeat_hz > 0.0) != (repeat_for_s > 0.0))
    return usage("--repeat HZ and --for S go together");
  if (args.empty()) return usage("no command given");

  Request request;
  try {
    if (auto r = parse_request(args, request)) {
      return r->usage ? usage(r->why.c_str()) : refuse(r->why);
    }
  } catch (const stride::firmware::ConfigError& e) {
    return refuse(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-cmd: %s\n", e.what());
    return 1;
  }
  const std::string& what = request.what;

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

    if (what == "arm") {
      auto [w, m] = make<msg::ArmCommand, msg::ArmCommandPubSubType>(participant, out, topic::kArm,
                                                                     QosClass::kCommand);
      out.code = k::COMMAND_ARM;
      out.send = [w = w, m = m](std::int64_t t) {
        set_header(m->header(), t, "");
        w->write(m.get());
      };
    } else if (!request.command) {  // stand, walk, damp, estop, mode N
      auto [w, m] = make<msg::ModeCommand, msg::ModeCommandPubSubType>(
          participant, out, topic::kMode, QosClass::kCommand);
      m->mode(request.mode);
      out.code = k::COMMAND_MODE;
      out.send = [w = w, m = m](std::int64_t t) {
        set_header(m->header(), t, "");
        w->write(m.get());
      };
    } else if (const auto* v =
                   std::get_if<stride::firmware::WalkVelocityCommand>(&*request.command)) {
      const stride::firmware::WalkVelocityCommand c = *v;
      auto [w, m] = make<msg::WalkVelocityCommand, msg::WalkVelocityCommandPubSubType>(
          participant, out, topic::kWalkVelocity, QosClass::kCommand);
      out.code = k::COMMAND_WALK_VELOCITY;
      out.send = [w = w, m = m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else if (const auto* g = std::get_if<stride::firmware::GoalCommand>(&*request.command)) {
      const stride::firmware::GoalCommand c = *g;
      auto [w, m] = make<msg::GoalCommand, msg::GoalCommandPubSubType>(
          participant, out, topic::kGoal, QosClass::kCommand);
      out.code = k::COMMAND_GOAL;
      out.send = [w = w, m = m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else if (const auto* p =
                   std::get_if<stride::firmware::FootstepPlanCommand>(&*request.command)) {
      const stride::firmware::FootstepPlanCommand c = *p;
      auto [w, m] = make<msg::FootstepPlanCommand, msg::FootstepPlanCommandPubSubType>(
          participant, out, topic::kFootstepPlan, QosClass::kPlan);
      out.code = k::COMMAND_FOOTSTEP_PLAN;
      out.send = [w = w, m = m, c](std::int64_t t) {
        to_msg(c, t, *m);
        w->write(m.get());
      };
    } else {
      stride::firmware::LocalizationPoseCommand c =
          std::get<stride::firmware::LocalizationPoseCommand>(*request.command);
      auto [w, m] = make<msg::LocalizationPoseCommand, msg::LocalizationPoseCommandPubSubType>(
          participant, out, topic::kLocalizationPose, QosClass::kStream);
      out.code = k::COMMAND_LOCALIZATION_POSE;
      out.send = [w = w, m = m, c](std::int64_t t) mutable {
        c.stamp_ns = t;
        to_msg(c, *m);
        w->write(m.get());
      };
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
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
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
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }

    // At most 1000 Hz for a day: fits an int.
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
        // The first verdict on one of the copies is the answer: a later copy is judged on its
        // own (a copy the robot got after the first may be stale, or a duplicate plan).
        while (!answered && results.take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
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
        if (!answered) {
          // Blocks until a result comes (or the next copy is due): polling every few ms cost the
          // CPU a starved robot computer needs to answer (user-mode Linux, 60 us a system call).
          const auto until = std::min(end, copies < kMaxCopies ? next_copy : end);
          const double wait_s =
              std::max(0.001, std::chrono::duration<double>(until - Clock::now()).count());
          results.wait_for_unread_message(eprosima::fastrtps::Duration_t(wait_s));
        }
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
