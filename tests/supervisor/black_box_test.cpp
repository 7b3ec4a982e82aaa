// The black box: a fixed ring written every cycle, copied out consistently while the writer runs,
// and written as CSV with the config's names.
#include "stride/firmware/black_box.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "alloc_counter.hpp"
#include "stride/firmware/supervisor.hpp"

namespace stride::firmware {
namespace {

RobotConfig robot() {
  return load_robot_config(std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.yaml");
}

void fill(hal::RobotState& st, hal::RobotCommand& cmd, std::uint64_t k) {
  st.num_joints = cmd.num_joints = 12;
  for (std::size_t j = 0; j < 12; ++j) {
    st.joints[j].q_rad = static_cast<double>(k % 1000) * 1e-3;  // recognisable per cycle
    cmd.joints[j].q_rad = st.joints[j].q_rad;
  }
}

TEST(BlackBox, KeepsTheLastWindowAndRecordingAllocatesNothing) {
  BlackBox bb(1.0, 2'000'000);  // 500 cycles
  EXPECT_EQ(bb.window(), 500u);
  hal::RobotState st;
  hal::RobotCommand cmd;
  {
    test::AllocationCount count;
    for (std::uint64_t k = 0; k < 1234; ++k) {
      fill(st, cmd, k);
      bb.record(static_cast<std::int64_t>(k) * 2'000'000, 4, 0, {}, st, cmd);
    }
    EXPECT_EQ(count.count(), 0u);
  }
  const auto snap = bb.snapshot();
  ASSERT_EQ(snap.size(), 500u);
  EXPECT_EQ(snap.front().cycle, 734u);
  EXPECT_EQ(snap.back().cycle, 1233u);
}

TEST(BlackBox, SnapshotsWhileWritingAreNeverTorn) {
  BlackBox bb(0.2, 1'000'000);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    hal::RobotState st;
    hal::RobotCommand cmd;
    // At about 20 kHz: a cycle rate, which the ring's margin is sized for (a free-running writer
    // would overwrite every record before a reader could copy it).
    auto next = std::chrono::steady_clock::now();
    for (std::uint64_t k = 0; !stop.load(); ++k) {
      fill(st, cmd, k);
      bb.record(static_cast<std::int64_t>(k), 0, 0, {}, st, cmd);
      next += std::chrono::microseconds(50);
      while (std::chrono::steady_clock::now() < next) {
      }
    }
  });
  std::size_t copied = 0;
  for (int i = 0; i < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    const auto snap = bb.snapshot();
    for (std::size_t r = 0; r < snap.size(); ++r) {
      const BlackBoxRecord& rec = snap[r];
      const float q = static_cast<float>(static_cast<double>(rec.cycle % 1000) * 1e-3);
      for (std::size_t j = 0; j < 12; ++j) ASSERT_EQ(rec.q_rad[j], q) << "torn record";
      if (r > 0) {
        ASSERT_GT(rec.cycle, snap[r - 1].cycle);
      }
    }
    copied += snap.size();
  }
  stop = true;
  writer.join();
  EXPECT_GT(copied, 0u);
}

TEST(BlackBox, WritesCsvWithJointNames) {
  const RobotConfig c = robot();
  BlackBox bb(0.1, c.period_ns());
  hal::RobotState st;
  hal::RobotCommand cmd;
  st.num_buses = 4;
  st.num_ft = 2;
  for (std::uint64_t k = 0; k < 10; ++k) {
    fill(st, cmd, k);
    bb.record(static_cast<std::int64_t>(k) * c.period_ns(),
              static_cast<std::uint8_t>(SupervisorState::kFault),
              static_cast<std::uint8_t>(Issue::kJointSilent), {}, st, cmd);
  }
  const std::string path = ::testing::TempDir() + "bb.csv";
  std::string error;
  ASSERT_TRUE(BlackBox::write_csv(path, bb.snapshot(), c, &error)) << error;
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_NE(header.find("l_knee_q_rad"), std::string::npos);
  EXPECT_NE(header.find("r_foot_fz_N"), std::string::npos);
  EXPECT_NE(header.find("bus_right_lower_state"), std::string::npos);
  EXPECT_NE(row.find(",fault,joint_silent,"), std::string::npos) << row;
  int lines = 1;
  while (std::getline(in, row)) ++lines;
  EXPECT_EQ(lines, 10);
  EXPECT_FALSE(BlackBox::write_csv("/nonexistent/dir/x.csv", {}, c, &error));
}

}  // namespace
}  // namespace stride::firmware
