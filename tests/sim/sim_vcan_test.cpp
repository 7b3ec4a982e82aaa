// vcan mode (label `vcan`, run through toolchain/vcan-run -n 2): `stride-sim vcan` as its own
// process on vcan0/vcan1 answers a joint command sent with `cansend`, in real time, and writes
// its report when told to stop.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "stride/hal/mit_protocol.hpp"
#include "stride/hal/socketcan_bus.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::string hex(const stride::hal::CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%03X#", f.id);
  for (int i = 0; i < f.len; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
  return buf;
}

// Frames on `bus` until `pred` holds for one of them or the time is up.
template <class Pred>
bool wait_for(stride::hal::SocketCanBus& bus, double seconds, Pred pred) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  stride::hal::CanFrame in[64];
  while (Clock::now() < deadline) {
    const std::size_t n = bus.receive(in);
    for (std::size_t i = 0; i < n; ++i) {
      if (pred(in[i])) return true;
    }
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST(SimVcan, StrideSimAnswersACansendJointCommand) {
  const std::string dir = ::testing::TempDir();
  const std::string scenario = dir + "stride_sim_vcan.yaml";
  const std::string report = dir + "stride_sim_vcan.json";
  std::remove(report.c_str());
  // Hanging in the gantry, drives off: nothing but the test's frames reaches them.
  std::ofstream(scenario) << "duration_s: 60.0\nstart: gantry\nrobot: " << STRIDE_ROBOT_YAML
                          << "\n";

  // Filtered sockets: the simulator's sensors send ~2500 frames/s on vcan0, which would fill an
  // unfiltered socket's queue while this process waits for its CPU share inside user-mode Linux.
  stride::hal::SocketCanOptions oi;
  oi.interface = "vcan0";
  oi.filters = {{0x040, 0x7FF}};  // the IMU's first frame
  auto imu = std::make_unique<stride::hal::SocketCanBus>(oi);
  stride::hal::SocketCanOptions o;
  o.interface = "vcan0";
  o.filters = {{0x000, 0x7FF}};  // drive replies (host id 0)
  stride::hal::SocketCanBus bus(o);

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(STRIDE_SIM_EXE, STRIDE_SIM_EXE, "vcan", "--scenario", scenario.c_str(), "--report",
          report.c_str(), "--buses", "vcan0,vcan1", "--no-csv", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Up once its sensors talk: the IMU (left_hip bus, id 0x040) is on vcan0.
  const bool up =
      wait_for(*imu, 20.0, [](const stride::hal::CanFrame& f) { return f.id == 0x040; });
  imu.reset();
  if (!up) kill(pid, SIGKILL);
  ASSERT_TRUE(up) << "stride-sim vcan sent no IMU frame";

  // l_hip_yaw, drive id 1 on bus left_hip (vcan0), answers on host id 0 with byte 0 = 1. MIT
  // drives answer every frame, so a plain command is enough; no motor mode is needed to get a
  // reply (only torque needs it).
  const stride::hal::MitRanges ak70{-12.5, 12.5, -50.0, 50.0, 0.0, 500.0, 0.0, 5.0, -25.0, 25.0};
  stride::hal::CanFrame cmd;
  ASSERT_EQ(stride::hal::mit_encode_command(1, stride::hal::MitCommand{0.1, 0.0, 20.0, 0.5, 0.0},
                                            ak70, cmd),
            stride::hal::MitEncodeStatus::kOk);
  const std::string cansend = "cansend vcan0 " + hex(cmd);
  ASSERT_EQ(std::system(cansend.c_str()), 0) << cansend;
  std::optional<stride::hal::MitReply> reply;
  const bool answered = wait_for(bus, 2.0, [&](const stride::hal::CanFrame& f) {
    if (f.id != 0x000 || f.len < 6 || f.data[0] != 1) return false;
    reply = stride::hal::mit_decode_reply(f, ak70);
    return true;
  });
  EXPECT_TRUE(answered) << "no reply from drive 1 to " << cansend;
  if (reply) {
    EXPECT_EQ(reply->drive_id, 1);
    EXPECT_NEAR(reply->p_rad, 0.0, 0.01);  // hanging with straight legs: joint at zero
    EXPECT_NEAR(reply->tau_Nm, 0.0, 0.1);  // not in motor mode yet: no torque
  }
  // Enter motor mode, then the same command produces torque toward 0.1 rad.
  ASSERT_EQ(std::system("cansend vcan0 001#FFFFFFFFFFFFFFFC"), 0);
  ASSERT_EQ(std::system(cansend.c_str()), 0);
  bool torque = false;
  wait_for(bus, 2.0, [&](const stride::hal::CanFrame& f) {
    if (f.id != 0x000 || f.len < 6 || f.data[0] != 1) return false;
    const auto r = stride::hal::mit_decode_reply(f, ak70);
    torque = torque || (r && r->tau_Nm > 0.5);
    return torque;
  });
  EXPECT_TRUE(torque) << "drive 1 applied no torque in motor mode";
  // A drive on the second interface answers too (r_hip_yaw, id 7, bus right_hip → vcan1).
  stride::hal::SocketCanOptions o1;
  o1.interface = "vcan1";
  o1.filters = {{0x000, 0x7FF}};
  stride::hal::SocketCanBus bus1(o1);
  ASSERT_EQ(std::system("cansend vcan1 007#FFFFFFFFFFFFFFFD"), 0);
  EXPECT_TRUE(wait_for(bus1, 2.0, [](const stride::hal::CanFrame& f) {
    return f.id == 0x000 && f.len >= 6 && f.data[0] == 7;
  }));

  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(report);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  EXPECT_NE(json.find("\"mode\": \"vcan\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"fell\": false"), std::string::npos) << json;
  // Paced to real time: never ahead of the wall clock. (Keeping up is judged on averages: inside
  // user-mode Linux on a busy two-core machine it may fall a little behind.)
  const auto pos = json.find("\"real_time_factor\": ");
  ASSERT_NE(pos, std::string::npos);
  const double rtf = std::atof(json.c_str() + pos + 20);
  EXPECT_LT(rtf, 1.02) << json;
  EXPECT_GT(rtf, 0.5) << json;
  std::printf("stride-sim vcan report:\n%s", json.c_str());
}

}  // namespace
