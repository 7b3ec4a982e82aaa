// Closed-loop simulation (label `scenario`): the physics with and without the firmware's cycle
// core and the posture-hold controller in lockstep, the sensors against ground truth, the gantry,
// the perturbations and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "sim_test_util.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/simulator.hpp"
#include "stride/sim/walking_controller_factory.hpp"

namespace stride::sim {
namespace {

constexpr double kG = 9.81;

// The simulated robot alone on in-process buses: nobody commands the drives.
struct SimOnly {
  explicit SimOnly(const Scenario& s) : robot(test::robot_config()) {
    const SimulatorSetup setup = simulator_setup(robot);
    std::vector<hal::CanBus*> sim_side;
    for (const auto& b : setup.robot.buses) {
      wires.push_back(std::make_unique<hal::InProcessCanWire>(b.name));
      wires.back()->open_endpoint("firmware");
      sim_side.push_back(&wires.back()->open_endpoint("sim"));
    }
    sim = std::make_unique<Simulator>(s, setup, sim_side);
  }
  void run() {
    while (!sim->done()) sim->step_period();
  }
  firmware::RobotConfig robot;
  std::vector<std::unique_ptr<hal::InProcessCanWire>> wires;
  std::unique_ptr<Simulator> sim;
};

// The firmware's posture hold in lockstep.
struct Lockstep {
  explicit Lockstep(const Scenario& s, firmware::CommandSink* sink = nullptr,
                    const LockstepOptions& o = {})
      : robot(test::robot_config()), bundle(make_posture_hold(robot, s)) {
    runner = std::make_unique<LockstepRunner>(s, robot, *bundle.controller, sink, o);
  }
  firmware::RobotConfig robot;
  ControllerBundle bundle;
  std::unique_ptr<LockstepRunner> runner;
};

double dist3(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Contacts between two robot geoms at the current step. MuJoCo leaves out parent-child pairs and
// the URDF's exclusions; anything left while standing or walking is a modelling artefact (or a
// leg striking the other one, which these runs never do).
int self_contacts(const Simulator& sim) {
  const mjModel* m = sim.model().model();
  const mjData* d = sim.model().data();
  const int floor = sim.model().floor_geom();
  int n = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.geom1 != floor && c.geom2 != floor && m->geom_bodyid[c.geom1] != 0 &&
        m->geom_bodyid[c.geom2] != 0) {
      ++n;
    }
  }
  return n;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

TEST(Physics, WithoutDriveTorqueTheRobotCollapses) {
  // Standing start, no gantry, no firmware: the drives hold for 25 ms, then go limp.
  SimOnly s(test::scenario("duration_s: 3.0\nstart: standing\n"));
  const double z0 = s.sim->truth().base_pos_m[2];
  s.run();
  for (std::size_t i = 0; i < s.sim->num_drives(); ++i) EXPECT_TRUE(s.sim->drive(i).timed_out());
  EXPECT_LT(s.sim->truth().base_pos_m[2], 0.5 * z0);
  EXPECT_TRUE(s.sim->summary().fell);
}

// Runs a limp robot (no gantry, no firmware: after the drives' 25 ms timeout every gain is zero)
// to its end and checks that the ground truth names the first body other than a foot that reached
// the ground, alike in the summary, the report and the CSV. Returns that body, then every body
// that touched.
std::vector<std::string> run_limp_and_check_named(const std::string& yaml, const std::string& tag) {
  SimOnly s(test::scenario(yaml));
  const std::string csv = std::string(::testing::TempDir()) + tag + ".csv";
  s.sim->open_ground_truth_csv(csv);
  EXPECT_FALSE(s.sim->truth().non_foot_contact);
  s.run();
  const SimSummary& sum = s.sim->summary();
  const mjModel* m = s.sim->model().model();
  if (sum.first_non_foot_contact_body < 0) {
    ADD_FAILURE() << tag << ": nothing but the feet touched the ground";
    return {};
  }
  const std::string first = mj_id2name(m, mjOBJ_BODY, sum.first_non_foot_contact_body);
  EXPECT_NE(first, "l_foot");
  EXPECT_NE(first, "r_foot");
  EXPECT_GT(sum.first_non_foot_contact_s, 0.025);  // not before the drives went limp
  EXPECT_TRUE(sum.fell);
  EXPECT_LE(sum.fell_at_s, sum.first_non_foot_contact_s);

  ScenarioReport r;
  fill_from_simulator(*s.sim, r);
  EXPECT_TRUE(r.first_non_foot_contact.has_value());
  if (!r.first_non_foot_contact) return {};
  EXPECT_EQ(r.first_non_foot_contact->body, first);
  EXPECT_DOUBLE_EQ(r.first_non_foot_contact->t_s, sum.first_non_foot_contact_s);
  EXPECT_NE(std::find(r.non_foot_contact_bodies.begin(), r.non_foot_contact_bodies.end(), first),
            r.non_foot_contact_bodies.end());
  const std::string json = report_to_json(r, false);
  EXPECT_NE(json.find("\"non_foot_contact_bodies\""), std::string::npos);
  EXPECT_NE(json.find("\"body\": \"" + first + "\""), std::string::npos) << json;

  // Per CSV row: the row where non_foot_contact first turns 1 names the first body.
  std::ifstream in(csv);
  std::string line;
  EXPECT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = split_csv_line(line);
  EXPECT_GE(header.size(), 2u);
  if (header.size() < 2) return {};
  EXPECT_EQ(header[header.size() - 2], "non_foot_contact");
  EXPECT_EQ(header.back(), "non_foot_contact_bodies");
  std::string first_row_bodies;
  double first_row_t = -1.0;
  while (first_row_t < 0.0 && std::getline(in, line)) {
    const std::vector<std::string> row = split_csv_line(line);
    EXPECT_EQ(row.size(), header.size()) << line;
    if (row.size() != header.size()) break;
    if (row[row.size() - 2] == "1") {
      first_row_t = std::stod(row[0]);
      first_row_bodies = row.back();
    } else {
      EXPECT_EQ(row.back(), "");
    }
  }
  EXPECT_NEAR(first_row_t, sum.first_non_foot_contact_s, 1e-3);
  EXPECT_NE(first_row_bodies.find(first), std::string::npos) << first_row_bodies;
  std::string all;
  for (const std::string& b : r.non_foot_contact_bodies) all += b + " ";
  std::printf("%s: first non-foot contact %s at %.3f s; on the ground during the run: %s\n",
              tag.c_str(), first.c_str(), sum.first_non_foot_contact_s, all.c_str());
  std::vector<std::string> out{first};
  out.insert(out.end(), r.non_foot_contact_bodies.begin(), r.non_foot_contact_bodies.end());
  return out;
}

TEST(Physics, LimpRobotFallsAndTheTruthNamesTheBodyOnTheGround) {
  const auto bodies = run_limp_and_check_named("duration_s: 3.0\nstart: standing\n", "limp");
  EXPECT_FALSE(bodies.empty());
}

TEST(Physics, LimpRobotPushedForwardLandsOnALegAndTheTruthSaysWhich) {
  // Pushed forward as it goes limp, the robot folds at the knees (they bend forward) and lands on
  // them: only the leg shapes can tell that apart from a clean fall onto the trunk.
  const auto bodies = run_limp_and_check_named(
      "duration_s: 3.0\nstart: standing\n"
      "pushes: [{t_s: 0.05, body: torso, force_N: [80, 0, 0], duration_s: 0.3}]\n",
      "limp_pushed");
  ASSERT_FALSE(bodies.empty());
  const std::string& first = bodies.front();
  EXPECT_TRUE(first.find("thigh") != std::string::npos || first.find("shank") != std::string::npos)
      << "first on the ground: " << first;
}

TEST(Physics, PostureHoldStandsTenSecondsWithinOneCentimetre) {
  Lockstep l(test::scenario("duration_s: 10.0\nstart: standing\n"));
  Simulator& sim = l.runner->simulator();
  const auto start = sim.truth().base_pos_m;
  double worst = 0.0;
  int self = 0;
  while (l.runner->step()) {
    worst = std::max(worst, dist3(sim.truth().base_pos_m, start));
    self += self_contacts(sim);
  }
  const ScenarioReport r = l.runner->report();
  EXPECT_FALSE(r.fell);
  // Only the soles touch the ground; the leg shapes neither reach it nor each other.
  EXPECT_TRUE(r.non_foot_contact_bodies.empty());
  EXPECT_FALSE(r.first_non_foot_contact.has_value());
  EXPECT_EQ(self, 0);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(r.time_s, 10.0, 1e-9);
  // Every command got its reply, every cycle.
  EXPECT_EQ(r.drive_replies_sent, r.drive_frames_received);
  EXPECT_GE(r.drive_frames_received, 12u * 5000u - 12u);
  RecordProperty("real_time_factor", std::to_string(r.real_time_factor));
  std::printf(
      "posture hold 10 s: worst pelvis excursion %.4f m, real-time factor %.1f, cycle p99 "
      "%.1f us\n",
      worst, r.real_time_factor, r.cycle_time_us ? r.cycle_time_us->p99 : -1.0);
  EXPECT_GT(r.real_time_factor, 2.0);  // much faster than real time (20+ on an idle core)
}

TEST(Sensors, AnkleForceSensorsCarryTheWeightAboveTheFeet) {
  Lockstep l(test::scenario("duration_s: 3.0\nstart: standing\n"));
  Simulator& sim = l.runner->simulator();
  const mjModel* m = sim.model().model();
  const double m_feet =
      m->body_mass[sim.model().body_id("l_foot")] + m->body_mass[sim.model().body_id("r_foot")];
  const double expected = (sim.model().total_mass_kg() - m_feet) * kG;
  double sum_meas = 0.0, sum_true = 0.0;
  int n = 0;
  while (l.runner->step()) {
    if (sim.now_ns() < 2'000'000'000) continue;
    const hal::RobotState& st = l.runner->core().state();
    ASSERT_EQ(st.num_ft, 2u);
    ASSERT_TRUE(st.ft[0].valid && st.ft[1].valid);
    sum_meas += st.ft[0].force_N[2] + st.ft[1].force_N[2];  // as the firmware decoded them
    sum_true += sim.true_ft(0).force_N[2] + sim.true_ft(1).force_N[2];
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sum_meas / n, expected, 0.02 * expected);
  EXPECT_NEAR(sum_true / n, expected, 0.005 * expected);
  std::printf("F/T vertical sum %.2f N (noise-free %.2f N), (m - m_feet) g = %.2f N\n",
              sum_meas / n, sum_true / n, expected);
}

TEST(Sensors, AnkleWrenchEqualsContactsPlusFootWeightAboutTheSensor) {
  // Standing still, the foot is in equilibrium: what it pushes into the ankle is what the ground
  // and gravity push into it. Checks the F/T torque (transform to the sensor origin and frame),
  // not just the vertical force.
  Lockstep l(test::scenario("duration_s: 1.0\nstart: standing\n"));
  l.runner->run();
  Simulator& sim = l.runner->simulator();
  const mjModel* m = sim.model().model();
  const mjData* d = sim.model().data();
  const char* feet[2] = {"l_foot", "r_foot"};
  const char* sensors[2] = {"l_ft_sensor", "r_ft_sensor"};
  for (int i = 0; i < 2; ++i) {
    const int foot = sim.model().body_id(feet[i]);
    const int sensor = sim.model().body_id(sensors[i]);
    const Eigen::Vector3d p(d->xpos[3 * sensor], d->xpos[3 * sensor + 1], d->xpos[3 * sensor + 2]);
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const bool g1 = m->geom_bodyid[con.geom1] == foot, g2 = m->geom_bodyid[con.geom2] == foot;
      if (!g1 && !g2) continue;
      mjtNum local[6];
      mj_contactForce(m, d, c, local);
      Eigen::Vector3d fw;
      for (int k = 0; k < 3; ++k) {
        fw[k] = con.frame[k] * local[0] + con.frame[3 + k] * local[1] + con.frame[6 + k] * local[2];
      }
      if (g1) fw = -fw;  // the force acts on geom2
      const Eigen::Vector3d r(con.pos[0], con.pos[1], con.pos[2]);
      f += fw;
      tau += (r - p).cross(fw);
    }
    const Eigen::Vector3d w(0.0, 0.0, -m->body_mass[foot] * kG);
    const Eigen::Vector3d c(d->xipos[3 * foot], d->xipos[3 * foot + 1], d->xipos[3 * foot + 2]);
    f += w;
    tau += (c - p).cross(w);
    // Sensor frame to world.
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(a, b) = d->xmat[9 * sensor + 3 * a + b];
    const hal::FtSample ft = sim.true_ft(static_cast<std::size_t>(i));
    const Eigen::Vector3d f_meas = r * Eigen::Vector3d(ft.force_N[0], ft.force_N[1], ft.force_N[2]);
    const Eigen::Vector3d t_meas =
        r * Eigen::Vector3d(ft.torque_Nm[0], ft.torque_Nm[1], ft.torque_Nm[2]);
    EXPECT_LT((f_meas - f).norm(), 0.5)
        << feet[i] << " force " << f_meas.transpose() << " vs " << f.transpose();
    EXPECT_LT((t_meas - tau).norm(), 0.05)
        << feet[i] << " torque " << t_meas.transpose() << " vs " << tau.transpose();
    EXPECT_GT(f_meas.z(), 100.0);
  }
}

TEST(Sensors, ImuReadsGravityWithinItsNoise) {
  Lockstep l(test::scenario("duration_s: 2.0\nstart: standing\n"));
  Simulator& sim = l.runner->simulator();
  const ImuSimParams& p = l.runner->scenario().sim.imu;
  const int imu_body = sim.model().body_id("imu_link");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  while (l.runner->step()) {
    if (sim.now_ns() < 1'000'000'000) continue;
    const hal::ImuState& imu = l.runner->core().state().imu;
    ASSERT_TRUE(imu.valid);
    const mjtNum* xq = sim.model().data()->xquat + 4 * imu_body;
    const Eigen::Quaterniond truth(xq[0], xq[1], xq[2], xq[3]);
    const Eigen::Vector3d expected =
        truth.conjugate() * Eigen::Vector3d(0, 0, kG) +
        Eigen::Vector3d(p.accel_bias_mps2[0], p.accel_bias_mps2[1], p.accel_bias_mps2[2]);
    const Eigen::Vector3d a(imu.accel_mps2[0], imu.accel_mps2[1], imu.accel_mps2[2]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], expected[k], 5.0 * p.accel_noise_mps2 + 0.01);
    mean += a - expected;
    // AHRS roll and pitch follow the truth; its yaw only drifts slowly.
    const Eigen::Quaterniond est(imu.world_q_imu_wxyz[0], imu.world_q_imu_wxyz[1],
                                 imu.world_q_imu_wxyz[2], imu.world_q_imu_wxyz[3]);
    EXPECT_LT(est.angularDistance(truth), 0.02);
    ++n;
  }
  ASSERT_GT(n, 100);
  mean /= n;
  EXPECT_LT(mean.norm(), 0.01);  // white noise averages out
}

TEST(Sensors, ScenarioEncoderNoiseReachesTheFirmwareWithItsStd) {
  // A scenario's `drives:` override of sim.yaml's encoder noise, as the firmware decodes it; the
  // other drives keep sim.yaml's 0.1 mrad (below the 0.38 mrad MIT position quantum).
  Lockstep l(test::scenario(
      "duration_s: 6.0\nstart: standing\ndrives: {l_knee: {encoder_noise_rad: 0.003}}\n"));
  Simulator& sim = l.runner->simulator();
  const std::size_t noisy = *l.robot.joint_index("l_knee");
  const std::size_t quiet = *l.robot.joint_index("r_knee");
  double s1[2] = {0.0, 0.0}, s2[2] = {0.0, 0.0};
  int n = 0;
  while (l.runner->step()) {
    if (sim.now_ns() < 1'000'000'000) continue;
    // The firmware's reading is two periods older than the simulator's state; standing still the
    // joint moves microradians in that time, against milliradians of noise.
    const hal::RobotState& st = l.runner->core().state();
    for (int k = 0; k < 2; ++k) {
      const std::size_t j = k == 0 ? noisy : quiet;
      ASSERT_TRUE(st.joints[j].fresh);
      const double e = st.joints[j].q_rad - sim.joint_position_rad(j);
      s1[k] += e;
      s2[k] += e * e;
    }
    ++n;
  }
  ASSERT_GT(n, 2000);
  double sd[2];
  for (int k = 0; k < 2; ++k) {
    const double mean = s1[k] / n;
    sd[k] = std::sqrt(std::max(0.0, s2[k] / n - mean * mean));
  }
  EXPECT_NEAR(sd[0], 0.003, 0.08 * 0.003);
  EXPECT_LT(sd[1], 0.0004);
  EXPECT_EQ(l.runner->core().state().joints[noisy].rejected_frames, 0u);
  EXPECT_FALSE(l.runner->report().fell);
  std::printf("encoder noise through the firmware: l_knee std %.5f rad (0.003 set), r_knee %.5f\n",
              sd[0], sd[1]);
}

TEST(Gantry, HoldsTheHangingRobotUntilRelease) {
  SimOnly s(test::scenario("duration_s: 1.5\nstart: gantry\ngantry: {release_s: 1.0}\n"));
  const double hang_z = s.sim->truth().base_pos_m[2];
  while (s.sim->now_ns() < 900'000'000) s.sim->step_period();
  EXPECT_NEAR(s.sim->truth().base_pos_m[2], hang_z, 0.005);
  EXPECT_FALSE(s.sim->truth().left.in_contact);  // feet clear of the floor
  EXPECT_FALSE(s.sim->truth().right.in_contact);
  EXPECT_LT(s.sim->truth().left.sole_pos_m[2], 0.05);
  EXPECT_GT(s.sim->truth().left.sole_pos_m[2], 0.0);
  s.run();  // released: it drops onto its (limp, straight) legs
  EXPECT_TRUE(s.sim->truth().left.in_contact || s.sim->truth().right.in_contact);
  EXPECT_EQ(s.sim->summary().gantry_catches, 0u);  // no catch height: no catching
}

TEST(Gantry, CatchesALimpRobotWhichEndsHanging) {
  // Standing with bent knees, nobody commanding the drives: they go limp after 25 ms, the robot
  // folds up, and the harness catches it when the pelvis passes 0.45 m.
  SimOnly s(test::scenario(
      "duration_s: 6.0\nstart: standing\ngantry: {release_s: 0.0, catch_height_m: 0.45}\n"));
  s.run();
  const auto& t = s.sim->truth();
  EXPECT_GE(s.sim->summary().gantry_catches, 1u);
  EXPECT_LT(s.sim->summary().min_pelvis_height_m, 0.45);
  EXPECT_GT(s.sim->summary().min_pelvis_height_m, 0.25);
  // Hanging again, not lying on the floor: pelvis near the hanging height (straight legs plus
  // clearance, 0.625 m), nothing but possibly a toe touching the ground, at rest.
  EXPECT_NEAR(t.base_pos_m[2], 0.625, 0.05);
  EXPECT_FALSE(t.non_foot_contact);
  EXPECT_LT(std::abs(t.pelvis_vel_mps[2]), 0.05);
  std::printf("gantry catch: lowest pelvis %.3f m, final %.3f m\n",
              s.sim->summary().min_pelvis_height_m, t.base_pos_m[2]);
}

ScenarioReport run_to_report(const std::string& yaml, const std::string& csv) {
  LockstepOptions o;
  o.ground_truth_csv = csv;
  return run_lockstep(test::scenario(yaml, "determinism"), make_posture_hold, o);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kBusyScenario = R"(
duration_s: 3.0
seed: 11
pushes: [{t_s: 1.0, body: torso, force_N: [40, 20, 0], duration_s: 0.2}]
localization: {rate_hz: 20, noise_m: 0.01, noise_rad: 0.01, outlier_rate: 0.1, latency_s: 0.05}
terrain: {friction: 0.8, softness: 0.2}
mismatch: {mass_scale: {torso: 1.05}, joint_zero_offset_rad: {r_knee: 0.01}}
faults: [{t_s: 2.5, kind: silent, joint: l_hip_yaw}]
drives: {default: {latency_steps: 1}}
)";

TEST(Determinism, SameScenarioAndSeedGiveTheSameReport) {
  const std::string dir = ::testing::TempDir();
  ScenarioReport a = run_to_report(kBusyScenario, dir + "det_a.csv");
  ScenarioReport b = run_to_report(kBusyScenario, dir + "det_b.csv");
  a.ground_truth_csv = b.ground_truth_csv = "";
  EXPECT_EQ(report_to_json(a, false), report_to_json(b, false));
  const std::string csv_a = slurp(dir + "det_a.csv");
  EXPECT_GT(csv_a.size(), 1000u);
  EXPECT_TRUE(csv_a == slurp(dir + "det_b.csv")) << "ground-truth CSVs differ";
  EXPECT_GT(a.localization_produced, 50u);
  EXPECT_GT(a.localization_outliers, 0u);
}

TEST(Determinism, WhatTheFirmwareSeesIsReproducibleAndDependsOnTheSeed) {
  auto run = [](const std::string& yaml) {
    Lockstep l(test::scenario(yaml));
    std::vector<double> seen;
    while (l.runner->step()) {
      const hal::RobotState& st = l.runner->core().state();
      seen.push_back(st.imu.accel_mps2[0]);
      seen.push_back(st.joints[3].q_rad);
      seen.push_back(st.ft[0].force_N[2]);
    }
    return seen;
  };
  // The whole run: cut short, its push and fault would fall after the end (a scenario error).
  std::string yaml = kBusyScenario;
  const auto a = run(yaml);
  EXPECT_TRUE(a == run(yaml));
  yaml.replace(yaml.find("seed: 11"), 8, "seed: 12");
  EXPECT_FALSE(a == run(yaml));  // other noise draws
}

// Holds the posture-hold target, lifting the left foot (hip, knee, ankle folded so the sole stays
// level) between two times; the gantry keeps the robot up meanwhile.
class FootLift final : public firmware::Controller {
 public:
  FootLift(const firmware::RobotConfig& rc, double up_s, double down_s)
      : rc_(rc),
        up_ns_(static_cast<std::int64_t>(up_s * 1e9)),
        down_ns_(static_cast<std::int64_t>(down_s * 1e9)) {}
  void step(std::int64_t now_ns, const hal::RobotState&, hal::RobotCommand& cmd) override {
    cmd.num_joints = rc_.joints.size();
    const bool lifted = now_ns >= up_ns_ && now_ns < down_ns_;
    for (std::size_t i = 0; i < rc_.joints.size(); ++i) {
      hal::JointCommand& j = cmd.joints[i];
      if (first_) {
        j.request = hal::DriveRequest::kEnterMotorMode;
        continue;
      }
      j.request = hal::DriveRequest::kCommand;
      j.q_rad = rc_.posture_hold.q_rad[i];
      const std::string& name = rc_.joints[i].name;
      if (lifted && name == "l_hip_pitch") j.q_rad -= 0.3;
      if (lifted && name == "l_knee") j.q_rad += 0.6;
      if (lifted && name == "l_ankle_pitch") j.q_rad -= 0.3;
      j.kp_Nm_per_rad = rc_.joints[i].gains.kp_Nm_per_rad;
      j.kd_Nm_s_per_rad = rc_.joints[i].gains.kd_Nm_s_per_rad;
    }
    first_ = false;
  }

 private:
  const firmware::RobotConfig& rc_;
  std::int64_t up_ns_, down_ns_;
  bool first_ = true;
};

double quat_yaw(const std::array<double, 4>& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

TEST(Drift, TouchdownMovesTheRobotAboutTheStanceFootUnseenByTheImu) {
  const firmware::RobotConfig robot = test::robot_config();
  const Scenario sc = test::scenario(R"(
duration_s: 2.5
start: standing
gantry: {release_on_command: true}
drift: {per_step_m: [0.02, 0.01], per_step_rad: 0.05}
sensors: {imu: {gyro_bias_radps: [0, 0, 0], gyro_noise_radps: 0.0}}
)");
  FootLift ctl(robot, 0.5, 1.2);
  LockstepRunner runner(sc, robot, ctl, nullptr);
  Simulator& sim = runner.simulator();
  bool seen = false;
  while (!seen && runner.step()) {
    if (sim.summary().drift_events == 0) continue;
    // The drift was applied at the end of this period, from the ground truth sampled at its
    // start (2 ms earlier: the robot barely moves in between).
    seen = true;
    EXPECT_EQ(sim.summary().drift_events, 1u);
    const GroundTruthSample before = sim.truth();
    const double ahrs_yaw_before = quat_yaw(runner.core().state().imu.world_q_imu_wxyz);
    // The stance foot is the right one; after the event the base sits where rotating about it
    // and shifting in the heading frame puts it.
    const double a = 0.05;
    const double cx = before.right.sole_pos_m[0], cy = before.right.sole_pos_m[1];
    const double px = before.base_pos_m[0] - cx, py = before.base_pos_m[1] - cy;
    const double h = before.yaw_rad + a;
    const double ex =
        cx + std::cos(a) * px - std::sin(a) * py + std::cos(h) * 0.02 - std::sin(h) * 0.01;
    const double ey =
        cy + std::sin(a) * px + std::cos(a) * py + std::sin(h) * 0.02 + std::cos(h) * 0.01;
    runner.step();  // ground truth of the next period: after the drift
    const GroundTruthSample after = sim.truth();
    EXPECT_NEAR(after.base_pos_m[0], ex, 0.005);
    EXPECT_NEAR(after.base_pos_m[1], ey, 0.005);
    EXPECT_NEAR(after.yaw_rad - before.yaw_rad, a, 0.005);
    runner.step();  // the firmware now holds IMU samples taken after the drift
    // The IMU's AHRS yaw does not see the world moving.
    const double ahrs_yaw_after = quat_yaw(runner.core().state().imu.world_q_imu_wxyz);
    EXPECT_NEAR(ahrs_yaw_after, ahrs_yaw_before, 0.005);
  }
  EXPECT_TRUE(seen) << "no touchdown with drift; touchdowns: " << sim.summary().touchdowns;
}

struct RecordingSink final : firmware::CommandSink {
  bool submit(std::int64_t now_ns, const firmware::Command& c, const char**) override {
    got.push_back({now_ns, c});
    return true;
  }
  std::vector<std::pair<std::int64_t, firmware::Command>> got;
};

TEST(Commands, LocalizationAndWalkPlanReachTheCommandSink) {
  RecordingSink sink;
  Lockstep l(test::scenario(R"(
duration_s: 2.0
walk:
  footsteps: [{side: left, x: 0.1, y: 0.1}, {side: right, x: 0.2, y: -0.1}]
  step_duration_s: 0.8
  start_s: 0.1
localization: {rate_hz: 10, latency_s: 0.2, dropouts: [[1.0, 1.5]]}
)"),
             &sink);
  const ScenarioReport r = l.runner->run();
  int plans = 0, poses = 0;
  for (const auto& [now, c] : sink.got) {
    if (const auto* p = std::get_if<firmware::FootstepPlanCommand>(&c)) {
      ++plans;
      EXPECT_EQ(p->num_steps, 2u);
      EXPECT_GE(now, 100'000'000);
    } else if (const auto* loc = std::get_if<firmware::LocalizationPoseCommand>(&c)) {
      ++poses;
      EXPECT_GE(now - loc->stamp_ns, 200'000'000);  // delivered after its latency ...
      EXPECT_LT(now - loc->stamp_ns, 202'000'000);  // ... within one control period
      const double t = static_cast<double>(loc->stamp_ns) * 1e-9;
      EXPECT_FALSE(t >= 1.0 && t < 1.5);
      EXPECT_NEAR(loc->world_frame_pose.x_m, 0.0, 0.01);  // standing at the origin, no noise
      EXPECT_NEAR(loc->world_frame_pose.yaw_rad, 0.0, 0.01);
    }
  }
  EXPECT_EQ(plans, 1);
  EXPECT_EQ(poses, 13);  // taken at 0.0 .. 1.8 s minus [1.0, 1.5): 0.0–0.9, 1.5–1.7 delivered
  EXPECT_TRUE(r.walk_command_delivered);
  EXPECT_EQ(r.localization_delivered, 13u);
}

TEST(Faults, SilentDriveStopsAnsweringAndGoesLimp) {
  Lockstep l(test::scenario(
      "duration_s: 1.5\ngantry: {release_on_command: true}\nfaults: [{t_s: 1.0, kind: silent, "
      "joint: r_knee}]\n"));
  const std::size_t knee = *l.robot.joint_index("r_knee");
  while (l.runner->simulator().now_ns() < 990'000'000) l.runner->step();
  EXPECT_TRUE(l.runner->core().state().joints[knee].fresh);
  l.runner->run();
  EXPECT_FALSE(l.runner->core().state().joints[knee].fresh);
  EXPECT_GT(l.runner->core().state().joints[knee].missed_reads, 100u);
  EXPECT_TRUE(l.runner->simulator().drive(knee).timed_out());
  EXPECT_TRUE(l.runner->core().state().joints[knee ^ 1].fresh);  // the others still answer
}

TEST(Performance, SimulatorPeriodsAllocateNothing) {
  // Everything a busy scenario makes the simulator do per period: drives with latency, sensors,
  // a push, localization in flight, the ground-truth CSV. The firmware's cycle runs in between,
  // outside the count (its own allocation test is tests/firmware/alloc_test.cpp).
  LockstepOptions o;
  o.ground_truth_csv = std::string(::testing::TempDir()) + "alloc.csv";
  Lockstep l(test::scenario(R"(
duration_s: 2.0
pushes: [{t_s: 0.5, body: torso, force_N: [30, 0, 0], duration_s: 0.5}]
localization: {rate_hz: 50, noise_m: 0.01, latency_s: 0.05}
drives: {default: {latency_steps: 2}}
)"),
             nullptr, o);
  for (int i = 0; i < 100; ++i) l.runner->step();  // warm-up: stdio buffers, first frames
  Simulator& sim = l.runner->simulator();
  std::size_t allocations = 0, estimates = 0;
  for (int i = 0; i < 500; ++i) {
    l.runner->core().run_once(sim.now_ns());
    stride::test::AllocationCount count;
    sim.step_period();
    while (sim.poll_localization()) ++estimates;
    allocations += count.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(estimates, 20u);
  EXPECT_TRUE(l.runner->core().state().joints[0].fresh);  // the firmware ran, replies came
}

TEST(Perturbations, PushMovesTheRobot) {
  Lockstep l(
      test::scenario("duration_s: 2.0\npushes: [{t_s: 0.5, body: torso, force_N: [60, 0, 0], "
                     "duration_s: 0.2}]\n"));
  Simulator& sim = l.runner->simulator();
  const double x0 = sim.truth().com_m[0];
  double max_dx = 0.0;
  while (l.runner->step()) max_dx = std::max(max_dx, sim.truth().com_m[0] - x0);
  EXPECT_GT(max_dx, 0.005);
}

// MuJoCo answers a non-finite state by resetting it to the model's reference pose and carrying on;
// the run must end at that step instead, with an error in the report, and nothing of the reset
// state may reach the ground truth.
TEST(Divergence, ANonFiniteStateEndsTheRunWithAnError) {
  Lockstep l(test::scenario("duration_s: 2.0\n"));
  Simulator& sim = l.runner->simulator();
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(l.runner->step());
  EXPECT_FALSE(sim.summary().diverged);
  const double z_before = sim.truth().base_pos_m[2];
  const std::int64_t t_nan = sim.now_ns();
  sim.model().data()->qvel[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(l.runner->step());  // the run is over
  EXPECT_TRUE(sim.done());
  EXPECT_EQ(sim.now_ns(), t_nan);  // the diverging step was not counted as simulated
  const ScenarioReport r = l.runner->run();
  ASSERT_TRUE(r.error.has_value());
  EXPECT_NE(r.error->find("the physics diverged at t = 0.1000 s"), std::string::npos) << *r.error;
  EXPECT_NE(r.error->find("QVEL"), std::string::npos) << *r.error;
  EXPECT_NEAR(r.time_s, 0.1, 1e-9);
  // Still the standing robot's height, not the reset pose's.
  EXPECT_NEAR(r.min_pelvis_height_m, z_before, 0.01);
  EXPECT_NE(report_to_json(r).find("\"error\": \"the physics diverged"), std::string::npos);
}

TEST(Divergence, AHealthyRunReportsNoError) {
  // The least friction a scenario may ask for still simulates: standing, the feet do not need it.
  Lockstep l(test::scenario("duration_s: 1.0\nterrain: {friction: 0.05}\n"));
  const ScenarioReport r = l.runner->run();
  EXPECT_FALSE(r.error.has_value()) << *r.error;
  EXPECT_NEAR(r.time_s, 1.0, 1e-9);
  EXPECT_FALSE(r.fell);
  EXPECT_NE(report_to_json(r).find("\"error\": null"), std::string::npos);
}

TEST(Contacts, ShortWalkTouchesTheGroundWithTheSolesOnly) {
  // The walking controller stepping with the leg shapes in place: a swing leg that scuffed the
  // floor with its ankle or shin, or leg shapes rubbing each other, would show up here.
  const Scenario sc = test::scenario(R"(
duration_s: 6.0
start: standing
walk:
  footsteps:
    - {side: left, x: 0.15, y: 0.10}
    - {side: right, x: 0.30, y: -0.10}
    - {side: left, x: 0.45, y: 0.10}
    - {side: right, x: 0.45, y: -0.10}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 0.5
)");
  const firmware::RobotConfig robot = test::robot_config();
  ControllerBundle bundle = make_walking_controller(robot, sc);
  LockstepRunner runner(sc, robot, *bundle.controller, bundle.sink);
  Simulator& sim = runner.simulator();
  int self = 0;
  while (runner.step()) self += self_contacts(sim);
  const ScenarioReport r = runner.report();
  EXPECT_FALSE(r.fell) << "fell at " << r.fell_at_s.value_or(-1.0) << " s";
  EXPECT_TRUE(r.non_foot_contact_bodies.empty())
      << "first: " << (r.first_non_foot_contact ? r.first_non_foot_contact->body : "");
  EXPECT_EQ(self, 0);
  EXPECT_GE(r.touchdowns, 4u);
  std::printf("short walk: %llu touchdowns, final x %.3f m, self-contacts %d\n",
              static_cast<unsigned long long>(r.touchdowns), r.final_base.x_m, self);
}

}  // namespace
}  // namespace stride::sim
