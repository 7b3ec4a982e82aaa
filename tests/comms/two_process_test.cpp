// Two (and more) processes on loopback: a stand-in robot (comms_test_robot: bridge + listener +
// the firmware's command buffer, a 500 Hz "real-time" thread), stride-record recording it,
// stride-cmd commanding it, stride-echo watching it. Checks that the recording has every sample
// the robot published (sequence numbers without a gap, row counts equal to the robot's own
// count), that accepted commands reached the robot's buffer and refused ones did not, with their
// reasons. The same binary runs inside toolchain/vcan-run (user-mode Linux) as the vcan test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "csv_rows.hpp"
#include "shell_run.hpp"

namespace {

using Proc = stride::test::ShellResult;

Proc run(const std::string& cmd) { return stride::test::run_shell(cmd); }

// A process in the background, its output into a file; stop() sends SIGINT and waits.
class Background {
 public:
  Background(const std::string& cmd, const std::string& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >" + log + " 2>&1").c_str(), nullptr);
      _exit(127);
    }
  }
  Proc wait(bool interrupt) {
    Proc r;
    if (pid_ <= 0) return r;
    if (interrupt) kill(pid_, SIGINT);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream f(log_);
    std::stringstream ss;
    ss << f.rdbuf();
    r.out = ss.str();
    return r;
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

std::string bin(const char* name) { return std::string(STRIDE_COMMS_BIN_DIR) + "/" + name; }

using stride::comms::test::read_csv;

std::uint64_t stat_of(const std::string& out, const std::string& key) {
  const std::size_t at = out.find(key + "=");
  if (at == std::string::npos) return ~0ull;
  return std::strtoull(out.c_str() + at + key.size() + 1, nullptr, 10);
}

double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::strtod(v, nullptr) : fallback;
}

// STRIDE_TEST_ROBOT_RATE_HZ (default 500): the stand-in robot's cycle rate; STRIDE_TEST_HISTORY_S
// (default 2): its writers' history; STRIDE_TEST_TIMEOUT_S (10): how long a tool waits for the
// robot; STRIDE_TEST_LIGHT=1: fewer tool runs; STRIDE_TEST_NO_SHM=1: UDP on 127.0.0.1 only. Inside
// user-mode Linux (one slow CPU shared with every process of the test, a second or more to start
// one, a host that may be busy building) the vcan test runs light, at 20 Hz, with 10 s of history
// and 60 s timeouts.
TEST(TwoProcesses, RecordCommandAndEchoARobotOverLoopback) {
  const double rate_hz = env_or("STRIDE_TEST_ROBOT_RATE_HZ", 500.0);
  const double history_s = env_or("STRIDE_TEST_HISTORY_S", 2.0);
  const std::string timeout = std::to_string(env_or("STRIDE_TEST_TIMEOUT_S", 10.0));
  const bool light = env_or("STRIDE_TEST_LIGHT", 0.0) != 0.0;
  const bool udp_only = env_or("STRIDE_TEST_NO_SHM", 0.0) != 0.0;
  const std::string domain = std::to_string(100 + getpid() % 100);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("stride_two_process_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string stop_file = (dir / "stop").string();
  const std::string dds = " --domain " + domain + (udp_only ? " --no-shm" : "");

  // The recorder first; it is interrupted once the robot has finished (and has waited for the
  // recorder's acknowledgements).
  // It stops once nothing has come for a while after the robot is gone (a slow machine's
  // recorder may lag seconds behind; the robot waits for its acknowledgements before it exits).
  const std::string idle = light ? "15" : "3";
  Background recorder(bin("stride-record") + dds + " --out " + (dir / "rec").string() +
                          " --fail-on-gap --idle-exit " + idle,
                      (dir / "record.log").string());
  Background robot(bin("comms_test_robot") + dds + " --duration 600 --rate " +
                       std::to_string(rate_hz) + " --history " + std::to_string(history_s) +
                       " --stop-file " + stop_file + " --ack-timeout " + (light ? "120" : "5"),
                   (dir / "robot.log").string());

  // Commands, once the robot publishes (stride-cmd waits for its telemetry up to --timeout).
  const std::string cmd = bin("stride-cmd") + dds + " --timeout " + timeout + " ";
  const Proc walk = run(cmd + "walk_velocity 0.1 0 0 2");
  EXPECT_EQ(walk.rc, 0) << walk.out;
  EXPECT_NE(walk.out.find("accepted"), std::string::npos) << walk.out;
  const Proc bad_mode = run(cmd + "mode 7");
  EXPECT_EQ(bad_mode.rc, 1) << bad_mode.out;
  EXPECT_NE(bad_mode.out.find("unknown mode"), std::string::npos) << bad_mode.out;
  // The stale, NaN and streamed ones cost three more process starts: not inside user-mode
  // Linux, where a start takes seconds (the listener tests cover them in-process).
  if (!light) {
    const Proc stale = run(cmd + "--stamp-age 5 goal 1 0 0");
    EXPECT_EQ(stale.rc, 1) << stale.out;
    EXPECT_NE(stale.out.find("stale"), std::string::npos) << stale.out;
    // Refused by stride-cmd itself (exit 2), before anything is sent: the robot below never
    // sees it either way.
    const Proc nan = run(cmd + "walk_velocity nan 0 0 1");
    EXPECT_EQ(nan.rc, 2) << nan.out;
    const Proc loc = run(cmd + "--repeat 20 --for 0.5 localization 0.5 0.2 0.1");
    EXPECT_EQ(loc.rc, 0) << loc.out;
  }
  const Proc estop = run(cmd + "estop");
  EXPECT_EQ(estop.rc, 0) << estop.out;
  const Proc echo =
      run(bin("stride-echo") + dds + " /stride/estimator --count 2 --timeout " + timeout);
  EXPECT_EQ(echo.rc, 0) << echo.out;
  EXPECT_NE(echo.out.find("--- rt/stride/estimator seq"), std::string::npos) << echo.out;
  EXPECT_NE(echo.out.find("com_m.x:"), std::string::npos) << echo.out;

  // Some more seconds of telemetry, then the robot stops.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::ofstream(stop_file) << "stop\n";
  const Proc r = robot.wait(false);
  ASSERT_EQ(r.rc, 0) << r.out;
  // What reached the robot's command buffer: the accepted ones only.
  EXPECT_NE(r.out.find("command walk_velocity 0.100 0.000 0.000 2.000"), std::string::npos)
      << r.out;
  if (!light) {
    EXPECT_NE(r.out.find("command localization 0.500 0.200 0.100"), std::string::npos) << r.out;
  }
  EXPECT_NE(r.out.find("command estop"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("command goal"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("command walk_velocity nan"), std::string::npos) << r.out;
  const std::uint64_t pushed = stat_of(r.out, "pushed");
  const std::uint64_t processed = stat_of(r.out, "processed");
  const std::uint64_t dropped = stat_of(r.out, "dropped");
  ASSERT_NE(pushed, ~0ull) << r.out;
  EXPECT_EQ(processed, pushed);

  const Proc rec = recorder.wait(false);
  EXPECT_EQ(rec.rc, 0) << rec.out;  // --fail-on-gap: 3 when a sequence gap was seen

  // Nothing that reached the publisher is missing from the recording.
  std::map<std::string, std::map<std::string, std::string>> summary;
  for (auto& row : read_csv((dir / "rec" / "summary.csv").string())) summary[row["topic"]] = row;
  ASSERT_TRUE(summary.count("estimator")) << rec.out;
  EXPECT_EQ(summary["estimator"]["samples"], std::to_string(pushed)) << rec.out;
  EXPECT_EQ(summary["estimator"]["gaps"], "0");
  EXPECT_EQ(summary["estimator"]["first_seq"], "1");  // the recorder saw the very first one
  EXPECT_EQ(summary["joint_states"]["samples"], std::to_string(pushed));
  if (dropped == 0) {
    const std::uint64_t every = std::max<std::uint64_t>(1, std::llround(rate_hz / 50.0));
    EXPECT_EQ(summary["supervisor"]["samples"], std::to_string((pushed + every - 1) / every));
  }
  EXPECT_EQ(summary["faults"]["samples"], "1");
  EXPECT_EQ(summary["robot_info"]["samples"], "1");
  EXPECT_GE(std::stoull(summary["command_results"]["samples"]), light ? 3u : 5u);
  for (const auto& [topic, row] : summary) EXPECT_EQ(row.at("lost"), "0") << topic;

  const auto est = read_csv((dir / "rec" / "estimator.csv").string());
  ASSERT_EQ(est.size(), pushed);
  long long last_stamp = -1;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const long long stamp = std::stoll(est[i].at("stamp_ns"));
    EXPECT_GT(stamp, last_stamp);
    last_stamp = stamp;
    EXPECT_EQ(est[i].at("seq"), std::to_string(i + 1));
  }
  // The ring drops, if any (a loaded single-CPU machine), are published: the last status says so.
  const auto status = read_csv((dir / "rec" / "comms_status.csv").string());
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.back().at("ring_drops"), std::to_string(dropped));
  const auto results = read_csv((dir / "rec" / "command_results.csv").string());
  bool saw_unknown = false;
  for (const auto& row : results) {
    if (row.at("reason").find("unknown mode") != std::string::npos) saw_unknown = true;
  }
  EXPECT_TRUE(saw_unknown);
  std::printf(
      "robot pushed %llu snapshots (%llu dropped by the ring); recorded %s estimator "
      "samples, 0 gaps\n",
      static_cast<unsigned long long>(pushed), static_cast<unsigned long long>(dropped),
      summary["estimator"]["samples"].c_str());
  std::filesystem::remove_all(dir);
}

}  // namespace
