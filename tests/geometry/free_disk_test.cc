// The sound free-disk rule (geometry/free_disk.h) against the world it never
// sees: on random worlds that honour the declared width, from random poses,
// with random sensor fans, the disk it gives is free (exact predicates).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "geometry/free_disk.h"
#include "geometry/sensors.h"
#include "geometry/world.h"

namespace {

using namespace mdle::geometry;
constexpr double kPi = std::numbers::pi;

TEST(SoundFreeDisk, IsFreeOnRandomWorldsThatHonourTheWidth) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, positive = 0, wide = 0, paper_wrong = 0, over_wrong = 0;
  for (int world = 0; world < 60; ++world) {
    const double w = 0.1 + 0.7 * u(rng);
    std::vector<Obstacle> obstacles;
    const int n = 10 + static_cast<int>(50 * u(rng));
    for (int i = 0; i < n; ++i) {
      const Point c(1 + 8 * u(rng), 1 + 8 * u(rng));
      if (u(rng) < 0.5) {
        obstacles.push_back(Obstacle::MakeCircle(c, w / 2 * (1 + 0.5 * u(rng))));
      } else {
        // A rotated rectangle with both sides at least w.
        const double a = w * (1 + 0.5 * u(rng)), b = w * (1 + 2 * u(rng)), t = kPi * u(rng);
        const Point e1(std::cos(t), std::sin(t)), e2(-std::sin(t), std::cos(t));
        obstacles.push_back(Obstacle::MakePolygon({c - a / 2 * e1 - b / 2 * e2, c + a / 2 * e1 - b / 2 * e2,
                                                   c + a / 2 * e1 + b / 2 * e2, c - a / 2 * e1 + b / 2 * e2}));
      }
    }
    const World wd(Box{0, 0, 10, 10}, obstacles);
    for (const Obstacle& o : wd.obstacles()) ASSERT_FALSE(WidthDefect(o, w)) << "world " << world;
    Sensors s;
    s.r_max = 0.5 + 3 * u(rng);
    // Sparse fans (wide gaps where small obstacles hide) in half the
    // worlds, dense ones (every gap narrow, no blind sector) in the others.
    const bool dense = world % 2 == 0;
    s.eye = {(dense ? 9 : 1) + static_cast<int>(6 * u(rng)), 30 + 120 * u(rng)};
    s.body = {(dense ? 8 : 0) + static_cast<int>(5 * u(rng)), (dense ? 90 : 20) + 80 * u(rng)};
    s.tail = {(dense ? 5 : 0) + static_cast<int>(4 * u(rng)), (dense ? 100 : 20) + 100 * u(rng)};
    for (int k = 0; k < 100; ++k) {
      const Pose pose{0.2 + 9.6 * u(rng), 0.2 + 9.6 * u(rng), 2 * kPi * u(rng)};
      const Point c(pose.x, pose.y);
      if (ExactCompareClearance(wd, c, 0.05) <= 0) continue;  // the robot's body is free
      const Scan scan = Sense(wd, s, pose, false);
      const double rho = SoundFreeRadius(scan, c, s.r_max, w, {Disk{c, 0.05}});
      ++checked;
      EXPECT_GE(rho, 0.0);
      EXPECT_LE(rho, s.r_max);
      // The same test catches rules that are not sound: the paper's (the
      // least reading) and this one with three times the declared width.
      const double paper = PaperFreeRadius(scan, s.r_max);
      paper_wrong += paper > 0 && !ExactDiskIsFree(wd, c, paper);
      const double over = SoundFreeRadius(scan, c, s.r_max, 3 * w, {Disk{c, 0.05}});
      over_wrong += over > 0 && !ExactDiskIsFree(wd, c, over);
      wide += rho > 0.1;
      if (rho > 0) {
        ++positive;
        EXPECT_TRUE(ExactDiskIsFree(wd, c, rho))
            << "world " << world << " pose (" << pose.x << ", " << pose.y << ", " << pose.theta
            << ") w " << w << " rho " << rho;
      }
    }
  }
  std::printf("sound free disks: %d poses, %d with rho > 0.1; not free: paper rule %d, "
              "3x the width %d\n", checked, wide, paper_wrong, over_wrong);
  EXPECT_GT(checked, 4000);
  EXPECT_GT(wide, checked / 6);
  EXPECT_GT(over_wrong, 0);  // and an over-declared width (fixed seed: 2 poses)
  EXPECT_GT(paper_wrong, 50);  // the test sees disks that are not free
}

// Memory: a disk known free covers a blind sector; without it the blind
// side limits rho to what is known.
TEST(SoundFreeDisk, BlindSectorsNeedMemory) {
  Scan scan;
  for (int i = 0; i < 5; ++i) {  // rays over the front half only
    RayReading r;
    r.angle = -kPi / 4 + kPi / 2 * i / 4;
    r.range = 2.0;
    scan.rays.push_back(r);
  }
  const Point c(0, 0);
  EXPECT_NEAR(SoundFreeRadius(scan, c, 2.0, 0.3, {Disk{c, 0.1}}), 0.1 * (1 - 1e-9), 1e-6);
  EXPECT_GT(SoundFreeRadius(scan, c, 2.0, 0.3, {Disk{c, 0.1}, Disk{Point(0, 0), 1.5}}), 0.3);
  EXPECT_NEAR(SectorInDisk(Point(0, 0), 0, kPi / 2, Disk{Point(0, 0), 1.0}), 1.0, 1e-6);
  EXPECT_EQ(SectorInDisk(Point(2, 0), 0, kPi / 2, Disk{Point(0, 0), 1.0}), 0.0);
}

}  // namespace
