#include "geometry/sensors.h"

#include <cmath>

#include <gtest/gtest.h>

namespace {

using namespace mdle::geometry;

Case Load(const std::string& name) {
  return LoadCase(std::string(MDLE_CASES_DIR) + "/worlds/" + name + ".json");
}

// In the corridor (walls 0.5 above and below) every reading is 0.5 / |sin phi|, capped at r_max = 2.
TEST(SensorsTest, CorridorReadingsMatchAnalyticDistances) {
  const Case c = Load("corridor");
  const Scan s = Sense(c.world, c.robot.sensors, {5, 2, 0});
  ASSERT_EQ(s.eye.size(), 9u);
  ASSERT_EQ(s.body.size(), 6u);
  ASSERT_EQ(s.tail.size(), 3u);
  for (int i = 0; i < 9; ++i) {
    const double phi = (-45.0 + 11.25 * i) * M_PI / 180;
    const double expect = phi == 0 ? 2.0 : std::min(2.0, 0.5 / std::abs(std::sin(phi)));
    EXPECT_NEAR(s.eye[i], expect, 1e-12) << i;
  }
  EXPECT_NEAR(s.eye[0], std::sqrt(0.5), 1e-12);
  const double side[] = {0.5 / std::sin(M_PI / 3), 0.5, 0.5 / std::sin(M_PI / 3)};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(s.body[i], side[i % 3], 1e-12) << i;
  EXPECT_NEAR(s.tail[0], 1.0, 1e-12);
  EXPECT_EQ(s.tail[1], 2.0);
  EXPECT_NEAR(s.tail[2], 1.0, 1e-12);
  EXPECT_NEAR(s.ofd, 0.5, 1e-12);
  EXPECT_FALSE(s.rays[4].hit);  // straight ahead: nothing within r_max
  EXPECT_TRUE(s.rays[0].hit);
  EXPECT_NEAR(s.rays[0].end.y(), 1.5, 1e-12);
}

// Facing a circle of radius 1 at distance 3: d(phi) = 3 cos phi - sqrt(1 - 9 sin^2 phi) where the ray hits.
TEST(SensorsTest, CircleReadingsMatchAnalyticDistances) {
  const Case c = Load("circle");
  const Scan s = Sense(c.world, c.robot.sensors, {2, 5, 0});
  for (int i = 0; i < 9; ++i) {
    const double phi = (-45.0 + 11.25 * i) * M_PI / 180;
    const double sn = std::sin(phi);
    const double expect = 9 * sn * sn <= 1 ? 3 * std::cos(phi) - std::sqrt(1 - 9 * sn * sn) : 4.0;
    EXPECT_NEAR(s.eye[i], expect, 1e-12) << i;
  }
  EXPECT_DOUBLE_EQ(s.eye[4], 2.0);
}

// Facing the long side of a rectangle rotated by atan(3/4) at distance 2: d(phi) = 2 / cos phi.
TEST(SensorsTest, RotatedRectangleReadingsMatchAnalyticDistances) {
  Case c = Load("rotated_rectangle");
  c.robot.sensors.eye.fov_deg = 80;  // at +-45 deg the rays would graze the corners
  const Scan s = Sense(c.world, c.robot.sensors, c.start);
  for (int i = 0; i < 9; ++i) {
    const double phi = (-40.0 + 10.0 * i) * M_PI / 180;
    EXPECT_NEAR(s.eye[i], 2.0 / std::cos(phi), 1e-12) << i;
  }
  EXPECT_NEAR(s.eye[4], 2.0, 1e-12);
  EXPECT_NEAR(s.ofd, 2.0, 1e-12);
}

// Noise is a function of (seed, pose, ray): same seed same scan, another seed another scan.
TEST(SensorsTest, NoiseIsDeterministicBySeed) {
  Case c = Load("corridor");
  c.robot.sensors.noise_sigma = 0.05;
  c.robot.sensors.seed = 42;
  const Scan a = Sense(c.world, c.robot.sensors, {5, 2, 0});
  const Scan b = Sense(c.world, c.robot.sensors, {5, 2, 0});
  EXPECT_EQ(a.eye, b.eye);
  EXPECT_EQ(a.body, b.body);
  c.robot.sensors.seed = 43;
  const Scan d = Sense(c.world, c.robot.sensors, {5, 2, 0});
  EXPECT_NE(a.body, d.body);
  double mean = 0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    const Scan s = Sense(c.world, c.robot.sensors, {3 + k * 1e-3, 2, 0});
    mean += s.body[1] + s.body[4];
    n += 2;
  }
  EXPECT_NEAR(mean / n, 0.5, 0.005);  // unbiased around the true 0.5
  for (double r : a.eye) EXPECT_LE(r, 2.0);
}

// The executor's callback reports each group's minimum; tail only while reversing.
TEST(SensorsTest, SensingFunctionReportsGroupMinimaAndOfd) {
  const Case c = Load("corridor");
  const auto f = MakeSensingFunction(c.world, c.robot);
  const double state[] = {5, 2, 0};
  const auto v = f(state, false);
  EXPECT_NEAR(v.eye, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(v.body, 0.5, 1e-12);
  EXPECT_EQ(v.tail, mdle::automata::SensorValues::kNone);
  EXPECT_NEAR(v.ofd, 0.5, 1e-12);
  const auto r = f(state, true);
  EXPECT_NEAR(r.tail, 1.0, 1e-12);
  EXPECT_NEAR(r.ofd, 0.5, 1e-12);
}

}  // namespace
