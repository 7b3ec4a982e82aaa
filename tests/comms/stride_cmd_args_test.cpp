// stride-cmd refuses bad arguments by itself, before it creates a DDS participant: exit status 2
// and a message naming the argument. No robot runs here; a command line the tool let through would
// wait for one (--timeout) and exit 3 ("no telemetry"), so each refusal shows as 2, not 3.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "shell_run.hpp"

namespace {

using Proc = stride::test::ShellResult;

Proc run(const std::string& args) {
  return stride::test::run_shell(std::string(STRIDE_CMD_EXE) + " " + args);
}

// The one domain no other test uses (they take 100-231, a robot the default 0), so that no robot
// can answer. Generous timeout: a command line that reached DDS would wait for it.
const std::string kDomain = "--domain 232 ";
std::string opts() { return kDomain + "--timeout 30 "; }

void expect_refused(const std::string& args, const std::string& names) {
  const Proc p = run(args);
  EXPECT_EQ(p.rc, 2) << args << "\n" << p.out;
  EXPECT_NE(p.out.find(names), std::string::npos) << args << "\n" << p.out;
  EXPECT_LT(p.wall_s, 10.0) << args << ": waited for a robot";
}

std::string write_temp(const std::string& name, const std::string& text) {
  std::string path = std::string(::testing::TempDir()) + name;
  std::ofstream(path) << text;
  return path;
}

TEST(StrideCmdArgs, NonFiniteNumbersAreRefusedNamingTheArgument) {
  expect_refused(opts() + "walk_velocity nan 0 0", "walk_velocity VX: 'nan' is not a finite");
  expect_refused(opts() + "walk_velocity 1e999 0 0", "walk_velocity VX: '1e999' is not a finite");
  expect_refused(opts() + "walk_velocity 0 0 -inf", "walk_velocity WZ: '-inf' is not a finite");
  expect_refused(opts() + "goal 1 nan 0", "goal Y: 'nan'");
  expect_refused(opts() + "goal 1 0 inf", "goal YAW: 'inf'");
  expect_refused(opts() + "localization 0 0 0 nan 0.1", "localization SIGMA_XY: 'nan'");
  expect_refused(opts() + "walk_velocity 0.1 zero 0", "walk_velocity VY: 'zero' is not a number");
}

TEST(StrideCmdArgs, NegativeDurationsAndSigmasAreRefused) {
  expect_refused(opts() + "walk_velocity 0.1 0 0 -5", "walk_velocity DURATION_S: must be >= 0");
  expect_refused(opts() + "localization 0 0 0 -0.1 -0.1", "localization SIGMA_XY: must be >= 0");
  expect_refused(opts() + "localization 0 0 0 0.1 -0.1", "localization SIGMA_YAW: must be >= 0");
}

TEST(StrideCmdArgs, ModeMustBeAnIntegerInRange) {
  expect_refused(opts() + "mode nan", "mode N: 'nan' is not an integer in 0..255");
  expect_refused(opts() + "mode 2.5", "mode N: '2.5' is not an integer in 0..255");
  expect_refused(opts() + "mode 256", "mode N: '256'");
  expect_refused(opts() + "mode -1", "mode N: '-1'");
  expect_refused(opts() + "mode", "mode N");
}

TEST(StrideCmdArgs, BadOptionsAreRefused) {
  const std::string& d = kDomain;
  expect_refused(d + "--timeout nan estop", "--timeout: 'nan' is not a finite number");
  expect_refused(d + "--timeout -1 estop", "--timeout: must be > 0 (got -1)");
  expect_refused(d + "--timeout 0 estop", "--timeout: must be > 0");
  expect_refused(d + "--timeout 1e300 estop", "--timeout: must be <= 3600");
  expect_refused(opts() + "--repeat -5 --for 1 localization 0 0 0", "--repeat: must be > 0");
  expect_refused(opts() + "--repeat 1e300 --for 1 localization 0 0 0", "--repeat: must be <= 1000");
  expect_refused(opts() + "--repeat 10 --for inf localization 0 0 0", "--for: 'inf'");
  expect_refused(opts() + "--repeat 10 localization 0 0 0", "--repeat HZ and --for S go together");
  expect_refused(opts() + "--stamp-age nan goal 1 0 0", "--stamp-age: 'nan' is not a finite");
  expect_refused(opts() + "--stamp-age 1e300 goal 1 0 0", "--stamp-age: must be within");
  expect_refused(opts() + "--timeout", "--timeout needs a number");
}

TEST(StrideCmdArgs, BadFootstepFilesAreRefusedNamingTheKey) {
  expect_refused(opts() + "footsteps " + write_temp("fs_empty.yaml", "steps: []\n"),
                 "fs_empty.yaml:1: steps: must list at least one step");
  expect_refused(opts() + "footsteps " +
                     write_temp("fs_dur.yaml",
                                "steps:\n  - {side: left, x: 0.1, y: 0.1}\nstep_duration_s: -5\n"),
                 "fs_dur.yaml:3: step_duration_s: must be >= 0");
  expect_refused(opts() + "footsteps " +
                     write_temp("fs_ds.yaml",
                                "steps:\n  - {side: left, x: 0.1, y: 0.1}\ndouble_support_s: -1\n"),
                 "double_support_s: must be >= 0");
  expect_refused(opts() + "footsteps " +
                     write_temp("fs_nan.yaml", "steps:\n  - {side: left, x: .nan, y: 0}\n"),
                 "steps[0].x: must be finite");
  expect_refused(opts() + "footsteps " + write_temp("fs_map.yaml", "steps: {side: left}\n"),
                 "steps: expected a sequence");
  expect_refused(opts() + "footsteps /nonexistent/plan.yaml", "cannot open");
}

TEST(StrideCmdArgs, GoodArgumentsGoOnToLookForTheRobot) {
  // The other half of the check: well-formed values are not refused. With no robot on the domain
  // the tool gives up after --timeout with 3.
  const std::string d = kDomain + "--timeout 0.3 ";
  for (const char* args :
       {"walk_velocity 0.1 0 0 2", "walk_velocity -0.1 0 0", "mode 2", "goal 1 0 0.5",
        "localization 0.5 0.2 0.1 0 0.01", "--repeat 20 --for 0.5 --stamp-age -0.01 estop"}) {
    const Proc p = run(d + args);
    EXPECT_EQ(p.rc, 3) << args << "\n" << p.out;
    EXPECT_NE(p.out.find("no telemetry from a robot"), std::string::npos) << args << "\n" << p.out;
  }
  const Proc plan = run(d + "footsteps " +
                        write_temp("fs_ok.yaml",
                                   "steps:\n  - {side: left, x: 0.1, y: 0.1}\n"
                                   "step_duration_s: 0.8\ndouble_support_s: 0.2\n"));
  EXPECT_EQ(plan.rc, 3) << plan.out;
}

}  // namespace
