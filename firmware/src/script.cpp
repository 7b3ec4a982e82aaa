#include "stride/firmware/script.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/command_validation.hpp"
#include "stride/firmware/yaml_reader.hpp"

namespace stride::firmware {
namespace {

// No script plausibly needs more submissions than this; a typo such as repeat_s: 0.0001 over an
// hour must not eat the memory of the robot's computer.
constexpr std::size_t kMaxSubmissions = 1'000'000;
// A week: later than any run, and far from where the feeder's nanosecond deadlines overflow.
constexpr double kMaxTime_s = 7.0 * 24.0 * 3600.0;

Pose2d parse_pose(const YamlReader& r) {
  Pose2d p;
  p.x_m = r.get<double>("x_m");
  p.y_m = r.get<double>("y_m");
  p.yaw_rad = r.get<double>("yaw_rad");
  return p;
}

Command parse_footsteps(const YamlReader& a) {
  FootstepPlanCommand plan;
  const YamlReader steps = a.seq("steps");
  if (steps.size() == 0) throw a.error("steps", "at least one step is required");
  if (steps.size() > kMaxPlanSteps) {
    throw a.error("steps", "at most " + std::to_string(kMaxPlanSteps) + " steps (got " +
                               std::to_string(steps.size()) + ")");
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const YamlReader s = steps.at(i);
    Footstep& f = plan.steps[i];
    const std::string side = s.get<std::string>("side");
    if (side == "left") {
      f.side = Side::kLeft;
    } else if (side == "right") {
      f.side = Side::kRight;
    } else {
      throw s.error("side", "must be left or right (got '" + side + "')");
    }
    f.world_sole = parse_pose(s);
  }
  plan.num_steps = steps.size();
  plan.step_duration_s = a.get_or<double>("step_duration_s", 0.0, at_least(0.0));
  plan.double_support_s = a.get_or<double>("double_support_s", 0.0, at_least(0.0));
  return plan;
}

Command parse_velocity(const YamlReader& a) {
  WalkVelocityCommand v;
  v.vx_mps = a.get_or<double>("vx_mps", 0.0);
  v.vy_mps = a.get_or<double>("vy_mps", 0.0);
  v.wz_radps = a.get_or<double>("wz_radps", 0.0);
  v.duration_s = a.get_or<double>("duration_s", 0.0, at_least(0.0));
  return v;
}

Command parse_localization(const YamlReader& a) {
  LocalizationPoseCommand l;
  l.world_frame_pose = parse_pose(a);
  // Default: 1 cm, 1 cm, 0.01 rad standard deviations.
  l.covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  if (auto cov = a.optional_seq("covariance")) {
    if (cov->size() != 9) {
      throw a.error("covariance", "must have 9 numbers (row-major x, y, yaw; got " +
                                      std::to_string(cov->size()) + ")");
    }
    for (std::size_t i = 0; i < 9; ++i) l.covariance[i] = cov->at(i).value<double>();
  }
  return l;
}

ScriptEntry parse_entry(const YamlReader& r, const CommandLimits* limits) {
  ScriptEntry e;
  e.path = r.path();
  e.t_s = r.get<double>("t_s", in_range(0.0, kMaxTime_s));
  e.name = r.get<std::string>("cmd");
  const std::optional<YamlReader> args = r.optional_map("args");
  auto no_args = [&]() {
    if (r.has("args")) throw r.error("args", "'" + e.name + "' takes no args");
  };
  auto need_args = [&]() -> const YamlReader& {
    if (!args) throw r.error("missing key 'args' (required by '" + e.name + "')");
    return *args;
  };
  if (e.name == "arm") {
    no_args();
    e.command = ArmCommand{};
  } else if (e.name == "stand") {
    no_args();
    e.command = StandCommand{};
  } else if (e.name == "damp") {
    no_args();
    e.command = DampCommand{};
  } else if (e.name == "estop") {
    no_args();
    e.command = EStopCommand{};
  } else if (e.name == "shutdown") {
    no_args();
    e.shutdown = true;
  } else if (e.name == "walk_velocity") {
    e.command = args ? parse_velocity(*args) : Command{WalkVelocityCommand{}};
  } else if (e.name == "goal") {
    e.command = GoalCommand{parse_pose(need_args())};
  } else if (e.name == "footsteps") {
    e.command = parse_footsteps(need_args());
  } else if (e.name == "localization") {
    e.command = parse_localization(need_args());
  } else {
    throw r.error("cmd", "unknown command '" + e.name +
                             "' (arm, stand, damp, estop, walk_velocity, goal, footsteps, "
                             "localization, shutdown)");
  }
  if (!e.shutdown) {
    // The same check the command buffer applies, now, with the key path.
    if (const char* why = validate_command(e.command)) {
      throw args ? r.error("args", why) : r.error("cmd", why);
    }
    // And the robot's own limits, as a command from the network meets them: a plan it cannot
    // walk is refused now, not minutes into the run.
    std::array<char, 160> buf{};
    if (const char* why = limits ? check_command(e.command, *limits, nullptr, buf) : nullptr) {
      throw args ? r.error("args", why) : r.error("cmd", why);
    }
  }
  if (r.has("repeat_s")) {
    if (e.shutdown) throw r.error("repeat_s", "shutdown cannot repeat");
    e.repeat_s = r.get<double>("repeat_s", greater_than(0.0));
    e.until_s = r.get<double>("until_s", in_range(e.t_s, kMaxTime_s));
  } else if (r.has("until_s")) {
    throw r.error("until_s", "needs repeat_s");
  }
  return e;
}

Script parse(const YamlDocument& doc, const CommandLimits* limits) {
  Script s;
  s.source = doc.source();
  const YamlReader root = doc.root();
  const YamlReader cmds = root.seq("commands");
  double last_t = 0.0;
  std::size_t submissions = 0;
  for (std::size_t i = 0; i < cmds.size(); ++i) {
    ScriptEntry e = parse_entry(cmds.at(i), limits);
    if (e.t_s < last_t) {
      throw cmds.at(i).error("t_s", "must not be earlier than the previous command's (" +
                                        yaml_detail::format_number(last_t) + ")");
    }
    last_t = e.t_s;
    // Counted in double before any conversion: a tiny repeat_s must not wrap the count.
    const double count =
        e.repeat_s > 0.0 ? std::floor((e.until_s - e.t_s) / e.repeat_s) + 1.0 : 1.0;
    if (!(count <= static_cast<double>(kMaxSubmissions - submissions))) {
      throw cmds.at(i).error("repeat_s", "the script would submit more than " +
                                             std::to_string(kMaxSubmissions) + " commands");
    }
    submissions += static_cast<std::size_t>(count);
    s.entries.push_back(std::move(e));
  }
  doc.check_unknown_keys();
  return s;
}

}  // namespace

Script load_script(const std::filesystem::path& file, const CommandLimits* limits) {
  return parse(YamlDocument::from_file(file), limits);
}

Script parse_script(std::string_view text, std::string source_name, const CommandLimits* limits) {
  return parse(YamlDocument::from_string(text, std::move(source_name)), limits);
}

std::vector<ScriptEvent> expand(const Script& script) {
  std::vector<ScriptEvent> out;
  for (std::size_t i = 0; i < script.entries.size(); ++i) {
    const ScriptEntry& e = script.entries[i];
    if (e.repeat_s <= 0.0) {
      out.push_back({e.t_s, i});
      continue;
    }
    // Multiples of the period from t_s, not accumulated sums: no drift over long repetitions.
    for (std::size_t k = 0;; ++k) {
      const double t = e.t_s + static_cast<double>(k) * e.repeat_s;
      if (t > e.until_s + 1e-9) break;
      out.push_back({t, i});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const ScriptEvent& a, const ScriptEvent& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace stride::firmware
