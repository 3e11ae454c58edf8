#include "geometry/disks.h"

#include "geometry/free_disk.h"
#include "geometry/world_model.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace {

using namespace mdle::geometry;
using nlohmann::json;

FreeDisk FD(double x, double y, double r) {
  FreeDisk d;
  d.disk = {{x, y}, r};
  d.rho = r;
  return d;
}

std::string ErrorOf(const json& j) {
  try {
    (void)ParseDisks(j, "d.json");
  } catch (const mdle::InputError& e) {
    return e.what();
  }
  return "";
}

// The world model's clean-up on a known chain removes exactly the contained
// disks (exact: 0.4 + 0.1 in 0.5 is not contained), and its file links the
// disks whose open disks overlap (tangent ones share no passage).
TEST(DisksTest, CleanUpRemovesContainedDisksOnAChain) {
  WorldModel m;
  for (const FreeDisk& d : {FD(0, 0, 1), FD(0.5, 0, 0.4), FD(1.5, 0, 1), FD(1.5, 0, 1), FD(2.5, 0, 1),
                            FD(2.4, 0, 0.5), FD(4, 0, 0.6), FD(-2, 0, 1), FD(0.4, 5, 0.1), FD(0, 5, 0.5)})
    m.Add(d.disk, {}, 0);
  EXPECT_EQ(m.RemoveContained(), 3);
  std::vector<int> removed;
  for (int i = 0; i < m.size(); ++i)
    if (m.nodes()[i].removed) removed.push_back(i);
  EXPECT_EQ(removed, (std::vector<int>{1, 3, 5}));
  ASSERT_EQ(m.live(), 7);
  const DiskNetwork n = ParseDisks(m.ToJson(), "m.json");
  ASSERT_EQ(n.size(), 7u);
  EXPECT_EQ(n.disks()[1].disk, (Disk{{1.5, 0}, 1}));
  EXPECT_EQ(n.disks()[5].disk, (Disk{{0.4, 5}, 0.1}));  // pokes out of (0,5,0.5) as rationals
  EXPECT_EQ(n.links(), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}, {5, 6}}));
  const std::vector<Disk> live = m.Shrunk(0.0);
  EXPECT_EQ(WorldModel::ShortestChain(live, {0, 0}, {4, 0}), (std::vector<int>{0, 1, 2, 3}));
}

// The local world of a run is its nodes in visiting order.
TEST(DisksTest, LocalWorldsOfTwoRuns) {
  WorldModel m;
  m.Add(Disk{{0, 0}, 1}, {}, 0);
  m.Add(Disk{{1, 0}, 1}, {}, 0);
  m.Add(Disk{{1, 1.5}, 1}, {}, 1);
  m.Add(Disk{{3, 0}, 1}, {}, 0);
  EXPECT_EQ(m.LocalWorld(0), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(m.LocalWorld(1), (std::vector<int>{2}));
}

// mdle-disks/1 round-trips bit for bit, and a file with only centre and radius loads.
TEST(DisksTest, DisksFileRoundTripsExactly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-10, 10), R(0.1, 3);
  std::vector<FreeDisk> v;
  for (int i = 0; i < 50; ++i) {
    FreeDisk d = FD(U(rng), U(rng), R(rng));
    d.origin = i % 2 ? DiskOrigin::kVerified : DiskOrigin::kReadings;
    d.verified = i % 3 == 0;
    d.readings = {R(rng), R(rng)};
    v.push_back(d);
  }
  const DiskNetwork n(v);
  const std::string path = ::testing::TempDir() + "/disks.json";
  SaveDisks(n, path);
  const DiskNetwork m = LoadDisks(path);
  ASSERT_EQ(m.size(), n.size());
  for (size_t i = 0; i < n.size(); ++i) {
    EXPECT_EQ(m.disks()[i].disk, n.disks()[i].disk);
    EXPECT_EQ(m.disks()[i].readings, n.disks()[i].readings);
    EXPECT_EQ(m.disks()[i].origin, n.disks()[i].origin);
    EXPECT_EQ(m.disks()[i].verified, n.disks()[i].verified);
  }
  EXPECT_EQ(m.links(), n.links());
  const DiskNetwork bare = ParseDisks(json::parse(
      R"({"format":"mdle-disks/1","disks":[{"center":[0,0],"radius":1},{"center":[1.5,0],"radius":1}]})"));
  EXPECT_EQ(bare.links(), (std::vector<std::pair<int, int>>{{0, 1}}));
  EXPECT_EQ(bare.disks()[0].origin, DiskOrigin::kReadings);
}

// Each mdle-disks/1 validation error names its field.
TEST(DisksTest, DisksFileValidationErrors) {
  json j = json::parse(R"({"format":"mdle-disks/1","disks":[{"center":[0,0],"radius":1},
                           {"center":[1,0],"radius":1}],"links":[[0,1]]})");
  EXPECT_EQ(ErrorOf(j), "");
  json k = j;
  k["disks"][1]["radius"] = -1;
  EXPECT_EQ(ErrorOf(k), "d.json: disks[1].radius: must be positive");
  k = j;
  k["disks"][0]["center"][1] = std::nan("");
  EXPECT_EQ(ErrorOf(k), "d.json: disks[0].center[1]: must be finite");
  k = j;
  k["links"][0][1] = 2;
  EXPECT_EQ(ErrorOf(k), "d.json: links[0]: index out of range (2 disks)");
  k = j;
  k["links"][0] = json::parse("[1,1]");
  EXPECT_EQ(ErrorOf(k), "d.json: links[0]: a disk cannot link to itself");
  k = j;
  k["format"] = "mdle-disks/2";
  EXPECT_EQ(ErrorOf(k), "d.json: format: unknown format \"mdle-disks/2\" (expected \"mdle-disks/1\")");
  k = j;
  k["disks"][0].erase("radius");
  EXPECT_EQ(ErrorOf(k), "d.json: disks[0].radius: missing required field");
}

// Sound mode: a verified disk never meets an obstacle (checked against long-double distances), and one ulp more would.
TEST(DisksTest, VerifiedFreeDiskNeverContainsAnObstacle) {
  const World w(Box{0, 0, 10, 10},
                {Obstacle::MakePolygon({{6, 7}, {2.8, 4.6}, {4, 3}, {7.2, 5.4}}),
                 Obstacle::MakeCircle({8.1, 2.3}, 0.7), Obstacle::MakeCircle({2.2, 8.3}, 1.1)});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.01, 9.99);
  int verified = 0;
  for (int k = 0; k < 400; ++k) {
    const Point c(U(rng), U(rng));
    const FreeDisk d = VerifiedFreeDisk(w, c, 3.0);
    EXPECT_EQ(d.origin, DiskOrigin::kVerified);
    if (!d.verified) {
      EXPECT_TRUE(ExactObstacleAt(w, c).has_value());
      continue;
    }
    ++verified;
    const long double r = d.disk.radius;
    for (const Obstacle& o : w.obstacles()) {
      if (o.kind == Obstacle::Kind::kCircle) {
        const long double dx = (long double)c.x() - o.circle.center.x();
        const long double dy = (long double)c.y() - o.circle.center.y();
        EXPECT_GE(std::sqrt(dx * dx + dy * dy) - o.circle.radius, r * (1 - 1e-15L));
      } else {
        for (size_t i = 0; i < o.polygon.size(); ++i) {
          const Point& a = o.polygon[i];
          const Point& b = o.polygon[(i + 1) % o.polygon.size()];
          for (int s = 0; s <= 200; ++s) {
            const long double t = s / 200.0L;
            const long double px = a.x() + t * (b.x() - a.x()), py = a.y() + t * (b.y() - a.y());
            EXPECT_GE(std::hypot(px - c.x(), py - c.y()), r * (1 - 1e-15L));
          }
        }
      }
    }
    EXPECT_TRUE(ExactDiskIsFree(w, c, d.disk.radius));
    if (d.disk.radius < 3.0) EXPECT_FALSE(ExactDiskIsFree(w, c, std::nextafter(d.disk.radius, 4.0)));
  }
  EXPECT_GT(verified, 300);
}

// Paper mode: a disk from readings can hold an obstacle in a blind spot (footnote 4); Verify says so.
TEST(DisksTest, ReadingsDiskCanMissAnObstacleInABlindSpot) {
  const World w(Box{0, 0, 10, 10}, {Obstacle::MakeCircle({5.0, 6.0}, 0.05)});
  Sensors s;
  s.eye = {1, 10};  // one ray straight ahead
  s.body = {0, 60};
  s.tail = {0, 60};
  const Scan scan = Sense(w, s, {5, 5, 0});
  FreeDisk d;
  d.rho = PaperFreeRadius(scan, s.r_max);
  d.disk = Disk{{5, 5}, d.rho};
  EXPECT_EQ(d.rho, 2.0);
  EXPECT_EQ(d.origin, DiskOrigin::kReadings);
  EXPECT_FALSE(Verify(d, w));
  const FreeDisk v = VerifiedFreeDisk(w, {5, 5}, d.rho);
  EXPECT_NEAR(v.disk.radius, 0.95, 1e-15);
  EXPECT_TRUE(v.verified);
}

}  // namespace
