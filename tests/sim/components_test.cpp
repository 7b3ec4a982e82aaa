// Small parts of the simulator: random streams, the AHRS, the localization source, the JSON
// writer and the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "stride/sim/json_writer.hpp"
#include "stride/sim/localization_source.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/rng.hpp"
#include "stride/sim/sim_sensors.hpp"

namespace stride::sim {
namespace {

TEST(Rng, SameSeedSameStreamDifferentStreamsDiffer) {
  Rng a(5, 1), b(5, 1), c(5, 2), d(6, 1);
  double sum = 0.0, sq = 0.0;
  const int n = 20000;
  bool differs_c = false, differs_d = false;
  for (int i = 0; i < n; ++i) {
    const double x = a.gaussian();
    EXPECT_EQ(x, b.gaussian());
    differs_c = differs_c || x != c.gaussian();
    differs_d = differs_d || x != d.gaussian();
    sum += x;
    sq += x * x;
  }
  EXPECT_TRUE(differs_c);
  EXPECT_TRUE(differs_d);
  EXPECT_NEAR(sum / n, 0.0, 0.03);
  EXPECT_NEAR(sq / n, 1.0, 0.05);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

Eigen::Vector3d rpy_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(-r(2, 0)), std::atan2(r(1, 0), r(0, 0))};
}

TEST(SimImu, AhrsCorrectsRollPitchFromGravityButNotYaw) {
  ImuSimParams p;
  p.ahrs_kp_per_s = 1.0;
  p.ahrs_ki_per_s2 = 0.0;
  SimImu imu(p, Rng(1, 1), 9.81);
  // Start 0.2 rad off in roll and 0.1 in yaw; the robot is level and still.
  imu.reset(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())));
  for (int i = 0; i < 20000; ++i) imu.update({0, 0, 0}, {0, 0, 9.81}, 0.0005);  // 10 s
  const Eigen::Vector3d rpy = rpy_of(imu.ahrs_world_q_imu());
  EXPECT_NEAR(rpy[0], 0.0, 0.005);
  EXPECT_NEAR(rpy[1], 0.0, 0.005);
  EXPECT_NEAR(rpy[2], 0.1, 0.01);  // yaw is not observable without a magnetometer
}

TEST(SimImu, YawIntegratesTheGyroBias) {
  ImuSimParams p;
  p.gyro_bias_radps = {0.0, 0.0, 0.01};
  SimImu imu(p, Rng(1, 1), 9.81);
  imu.reset(Eigen::Quaterniond::Identity());
  for (int i = 0; i < 20000; ++i) imu.update({0, 0, 0}, {0, 0, 9.81}, 0.0005);
  const Eigen::Vector3d rpy = rpy_of(imu.ahrs_world_q_imu());
  EXPECT_NEAR(rpy[2], 0.1, 1e-3);
  EXPECT_NEAR(rpy[0], 0.0, 1e-3);
  EXPECT_NEAR(imu.sample().gyro_radps[2], 0.01, 1e-12);
  EXPECT_NEAR(imu.sample().accel_mps2[2], 9.81, 1e-12);
}

TEST(SimImu, TracksATiltFromTheGyro) {
  ImuSimParams p;
  SimImu imu(p, Rng(1, 1), 9.81);
  imu.reset(Eigen::Quaterniond::Identity());
  // Pitch up at 0.1 rad/s for 2 s; the accelerometer sees gravity tilt accordingly.
  double pitch = 0.0;
  for (int i = 0; i < 4000; ++i) {
    pitch += 0.1 * 0.0005;
    const Eigen::Vector3d acc(-9.81 * std::sin(pitch), 0.0, 9.81 * std::cos(pitch));
    imu.update({0, 0.1, 0}, acc, 0.0005);
  }
  EXPECT_NEAR(rpy_of(imu.ahrs_world_q_imu())[1], 0.2, 0.002);
}

TEST(LocalizationSource, RateLatencyStampsDropoutsAndOutliers) {
  LocalizationSpec spec;
  spec.enabled = true;
  spec.rate_hz = 10.0;
  spec.latency_s = 0.15;
  spec.dropouts = {{1.0, 2.0}};
  LocalizationSource src(spec, Rng(3, 20));
  std::vector<firmware::LocalizationPoseCommand> got;
  std::vector<std::int64_t> delivered_at;
  for (std::int64_t t = 0; t <= 3'000'000'000; t += 2'000'000) {
    src.observe(t, firmware::Pose2d{static_cast<double>(t) * 1e-9, 0.0, 0.0});
    while (auto c = src.poll(t)) {
      got.push_back(*c);
      delivered_at.push_back(t);
    }
  }
  // Taken at 0.0 .. 3.0 every 0.1 s, none in [1.0, 2.0); delivered 0.15 s later, so by t = 3 s
  // those of 0.0 .. 0.9 and 2.0 .. 2.8: 19.
  ASSERT_EQ(got.size(), 19u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double stamp = static_cast<double>(got[i].stamp_ns) * 1e-9;
    EXPECT_FALSE(stamp >= 1.0 && stamp < 2.0);
    EXPECT_EQ(delivered_at[i] - got[i].stamp_ns, 150'000'000);
    EXPECT_DOUBLE_EQ(got[i].world_frame_pose.x_m, stamp);  // no noise: the truth of its stamp
  }

  spec.dropouts.clear();
  spec.latency_s = 0.0;
  spec.noise_m = 0.01;
  spec.outlier_rate = 0.1;
  spec.outlier_m = 1.0;
  LocalizationSource noisy(spec, Rng(3, 20));
  int big = 0, n = 0;
  double sq = 0.0;
  for (std::int64_t t = 0; t < 200'000'000'000; t += 100'000'000) {
    noisy.observe(t, firmware::Pose2d{});
    while (auto c = noisy.poll(t)) {
      ++n;
      const double e = c->world_frame_pose.x_m;
      if (std::abs(e) > 0.1) {
        ++big;
      } else {
        sq += e * e;
      }
    }
  }
  EXPECT_EQ(n, 2000);
  EXPECT_NEAR(static_cast<double>(noisy.outliers()) / n, 0.1, 0.02);
  EXPECT_NEAR(static_cast<double>(big) / n, 0.09, 0.02);  // ~90 % of outliers exceed 0.1 m
  EXPECT_NEAR(std::sqrt(sq / (n - big)), 0.01, 0.003);    // small outliers inflate it a bit
}

// Errors of every estimate a source delivers about a fixed true pose, yaw wrapped.
struct PoseErrors {
  std::vector<double> x, y, yaw;
};
PoseErrors collect_errors(const LocalizationSpec& spec, const firmware::Pose2d& truth, int n) {
  LocalizationSource src(spec, Rng(5, 20));
  PoseErrors e;
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / spec.rate_hz));
  for (std::int64_t t = 0; static_cast<int>(e.x.size()) < n; t += period) {
    src.observe(t, truth);
    while (auto c = src.poll(t)) {
      e.x.push_back(c->world_frame_pose.x_m - truth.x_m);
      e.y.push_back(c->world_frame_pose.y_m - truth.y_m);
      e.yaw.push_back(std::remainder(c->world_frame_pose.yaw_rad - truth.yaw_rad, 2.0 * M_PI));
    }
  }
  return e;
}
double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

TEST(LocalizationSource, PositionAndHeadingNoiseHaveTheConfiguredStd) {
  constexpr int kN = 5000;  // sampling error of a std: σ/sqrt(2N) = 1 %
  LocalizationSpec spec;
  spec.enabled = true;
  spec.rate_hz = 20.0;
  spec.noise_m = 0.02;
  spec.noise_rad = 0.03;
  // Near ±π, so that a perturbation wrapping the heading is still measured as the small one.
  const firmware::Pose2d truth{1.5, -0.7, 3.13};
  const PoseErrors e = collect_errors(spec, truth, kN);
  EXPECT_NEAR(std_of(e.x), 0.02, 0.05 * 0.02);
  EXPECT_NEAR(std_of(e.y), 0.02, 0.05 * 0.02);
  EXPECT_NEAR(std_of(e.yaw), 0.03, 0.05 * 0.03);
  EXPECT_NEAR(mean_of(e.yaw), 0.0, 4.0 * 0.03 / std::sqrt(kN));
  EXPECT_NEAR(mean_of(e.x), 0.0, 4.0 * 0.02 / std::sqrt(kN));
  std::printf("localization noise 0.02 m, 0.03 rad: std x %.4f y %.4f yaw %.4f\n", std_of(e.x),
              std_of(e.y), std_of(e.yaw));

  // Heading noise alone leaves the position exact, and the reverse.
  spec.noise_m = 0.0;
  const PoseErrors yaw_only = collect_errors(spec, truth, 500);
  EXPECT_EQ(std_of(yaw_only.x), 0.0);
  EXPECT_NEAR(std_of(yaw_only.yaw), 0.03, 0.2 * 0.03);
  spec.noise_m = 0.02;
  spec.noise_rad = 0.0;
  const PoseErrors xy_only = collect_errors(spec, truth, 500);
  EXPECT_LT(std_of(xy_only.yaw), 1e-12);
  EXPECT_NEAR(std_of(xy_only.x), 0.02, 0.2 * 0.02);
}

TEST(LocalizationSource, OutliersPerturbTheHeadingUniformlyWithinOutlierRad) {
  constexpr int kN = 5000;
  LocalizationSpec spec;
  spec.enabled = true;
  spec.rate_hz = 20.0;
  spec.outlier_rate = 1.0;  // every estimate an outlier: their distribution alone
  spec.outlier_m = 0.4;
  spec.outlier_rad = 0.6;
  const firmware::Pose2d truth{0.0, 0.0, -3.0};
  const PoseErrors all = collect_errors(spec, truth, kN);
  // Uniform in ±a: std a / sqrt(3).
  EXPECT_NEAR(std_of(all.yaw), 0.6 / std::sqrt(3.0), 0.05 * 0.6 / std::sqrt(3.0));
  EXPECT_NEAR(std_of(all.x), 0.4 / std::sqrt(3.0), 0.05 * 0.4 / std::sqrt(3.0));
  double max_yaw = 0.0;
  for (double y : all.yaw) max_yaw = std::max(max_yaw, std::abs(y));
  EXPECT_LE(max_yaw, 0.6 + 1e-12);
  EXPECT_GT(max_yaw, 0.59);
  std::printf("heading outliers of ±0.6 rad: std %.4f rad (uniform: %.4f), largest %.4f rad\n",
              std_of(all.yaw), 0.6 / std::sqrt(3.0), max_yaw);

  // Mixed with small noise at a 20 % rate: the large heading errors are the outliers, and the
  // rest keep the configured noise.
  spec.outlier_rate = 0.2;
  spec.noise_rad = 0.01;
  const PoseErrors mixed = collect_errors(spec, truth, kN);
  std::vector<double> inliers;
  int large = 0;
  for (double y : mixed.yaw) {
    if (std::abs(y) > 0.05) {
      ++large;
    } else {
      inliers.push_back(y);
    }
  }
  // Outliers within ±0.05 rad (1/12 of them) pass for inliers and widen them a little.
  const double hidden = 0.2 * 0.05 / 0.6;
  EXPECT_NEAR(static_cast<double>(large) / kN, 0.2 - hidden, 0.02);
  const double inlier_std =
      std::sqrt((0.8 * 0.01 * 0.01 + hidden * 0.05 * 0.05 / 3.0) / (0.8 + hidden));
  EXPECT_NEAR(std_of(inliers), inlier_std, 0.06 * inlier_std);
}

TEST(JsonWriter, WritesNestedValuesNullsAndEscapes) {
  JsonWriter w;
  w.begin_object();
  w.key("a").value(1.5);
  w.key("b").value(std::optional<double>());
  w.key("c").begin_array().value(true).value("x\"y\n").end_array();
  w.key("d").begin_object().end_object();
  w.key("nan").value(std::nan(""));
  w.end_object();
  EXPECT_EQ(w.str(),
            "{\n  \"a\": 1.5,\n  \"b\": null,\n  \"c\": [\n    true,\n    \"x\\\"y\\n\"\n  ],\n"
            "  \"d\": {},\n  \"nan\": null\n}\n");
}

TEST(Report, PlanErrorsAreNullWithoutAPlan) {
  ScenarioReport r;
  r.final_base = {1.0, 0.5, 0.1};
  fill_plan_errors(r);
  EXPECT_FALSE(r.final_error_m.has_value());
  const std::string json = report_to_json(r);
  EXPECT_NE(json.find("\"final_error_m\": null"), std::string::npos);
  EXPECT_NE(json.find("\"steps_taken\": null"), std::string::npos);
  r.controller.planned_final_base = firmware::Pose2d{1.3, 0.1, -0.1};
  fill_plan_errors(r);
  EXPECT_NEAR(*r.final_error_m, 0.5, 1e-12);
  EXPECT_NEAR(*r.final_yaw_error_rad, 0.2, 1e-12);
  // Timing left out for comparisons.
  EXPECT_EQ(report_to_json(r, false).find("cycle_time_us"), std::string::npos);
  EXPECT_NE(report_to_json(r, true).find("cycle_time_us"), std::string::npos);
  EXPECT_EQ(ground_truth_csv_path("/x/out.json"), "/x/out.ground_truth.csv");
}

}  // namespace
}  // namespace stride::sim
