// Regressions found by fuzzing the geometry loaders and queries.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>

#include "geometry/predicates.h"
#include "geometry/world.h"

namespace {

using namespace mdle::geometry;

// An obstacle reaching far past the walls (a vertex at y = 1e13) is still seen
// everywhere inside them: its grid cells were once computed by an overflowing
// double-to-int cast (fuzz_case, UBSan), which dropped it from the index.
TEST(GeometryRegression, ObstacleFarOutsideTheBoundsIsIndexed) {
  const Case c = ParseCase(nlohmann::json::parse(R"({
    "format": "mdle-case/1",
    "world": {"bounds": [0, 0, 10, 10],
              "obstacles": [{"polygon": [[4, 4], [6, 4], [6, 1e13], [4, 1e13]]}]},
    "start": {"x": 1, "y": 1, "theta": 0}, "goal": {"x": 9, "y": 1}})"), "far.json");
  // Inside the strip, well above its bottom edge: no clearance.
  EXPECT_EQ(Clearance(c.world, Point(5, 8)), 0.0);
  // A ray from (1, 8) along +x meets the strip's left side at x = 4.
  const RayHit hit = RayCast(c.world, Point(1, 8), Point(1, 0), 20);
  EXPECT_TRUE(hit.hit);
  EXPECT_EQ(hit.obstacle, 0);
  EXPECT_DOUBLE_EQ(hit.distance, 3.0);
  // Beside it, the nearest thing is the strip's side, 1 m away (to rounding:
  // the side is 1e13 long, so its projection loses about 1e-6).
  EXPECT_NEAR(Clearance(c.world, Point(3, 8)), 1.0, 1e-5);
}

}  // namespace

namespace {

// A number that overflows a double is malformed JSON naming the file (nlohmann
// throws out_of_range, not parse_error, for it: fuzz_disks, once an uncaught exception).
TEST(GeometryRegression, NumberOverflowIsMalformedJson) {
  try {
    (void)mdle::geometry::ParseJsonText(R"({"disks": [{"radius": 2e400}]})", "d.json");
    FAIL() << "no error";
  } catch (const mdle::InputError& e) {
    EXPECT_STREQ(e.what(), "d.json: malformed JSON: number overflow parsing '2e400'");
  }
}

}  // namespace

namespace {

// A world 1e190 long and 8 high still gets a valid grid: its cell counts were
// once an overflowing double-to-int cast (fuzz_case, UBSan).
TEST(GeometryRegression, VeryThinWorldGetsAGrid) {
  const Case c = mdle::geometry::ParseCase(nlohmann::json::parse(R"({
    "format": "mdle-case/1",
    "world": {"bounds": [0, 0, 1e190, 8],
              "obstacles": [{"polygon": [[5, 0], [6, 0], [6, 3], [5, 3]]}]},
    "start": {"x": 1, "y": 2, "theta": 0}, "goal": {"x": 11, "y": 6}})"), "thin.json");
  const RayHit hit = RayCast(c.world, Point(1, 2), Point(1, 0), 20);
  EXPECT_TRUE(hit.hit);
  EXPECT_EQ(hit.obstacle, 0);
  EXPECT_DOUBLE_EQ(hit.distance, 4.0);
  EXPECT_EQ(Clearance(c.world, Point(5.5, 1)), 0.0);
}

}  // namespace

namespace {

using namespace mdle::geometry;

// A query box reaching y = 2e16 (a tampered certificate's piece, fuzz_cert,
// UBSan) finds the disks it meets: its grid cells were once an overflowing
// double-to-int cast. So do boxes far below, at the double range's end, and
// disks with huge coordinates.
TEST(GeometryRegression, FarQueryBoxesFindTheirDisks) {
  const DiskUnion u({Disk{Point(0, 0), 1.5}, Disk{Point(1.5, 0), 1.5}});
  EXPECT_EQ(u.Candidates(Box{0.49, -0.02, 1.01, 1.9999833334166696e16}).size(), 2u);
  EXPECT_EQ(u.Candidates(Box{-1e308, -1e308, 1e308, 1e308}).size(), 2u);
  EXPECT_TRUE(u.Candidates(Box{-1e308, -1e308, -1e300, -1e300}).empty());
  EXPECT_NE(BoxInUnion(Box{0.49, -0.02, 1.01, 2e16}, u.disks(), 12).status, BoxStatus::kInside);
  const DiskUnion wide({Disk{Point(-1e307, 0), 1}, Disk{Point(1e307, 0), 1}});
  const std::vector<int> c = wide.Candidates(Box{1e307 - 0.5, -0.5, 1e307 + 0.5, 0.5});
  ASSERT_FALSE(c.empty());
  EXPECT_TRUE(std::find(c.begin(), c.end(), 1) != c.end());
}

// Six disks of a learned run's world model (paper_fig6, free_disk sound),
// two of them equal to rounding: a floating-point coverage test lets each
// cover the other's exit point and calls a 4.5 m segment covered that leaves
// the union by 0.33 m (the planner once took that hop). The exact test, and
// dense sampling written here, say it leaves; the interval filter alone
// cannot decide and must not be read as a yes.
TEST(GeometryRegression, NearCoincidentDisksDoNotCoverAGap) {
  const Point a(5.3895443191736119, 8.7103395490035265), b(9.8661320846313032, 8.1690732582287602);
  const std::vector<Disk> disks{{Point(5.7973942582809661, 8.7269201097802043), 0.069555495773161127},
                                {Point(5.4492126451234233, 8.6929319292063969), 0.069555495773161127},
                                {Point(5.5643426699280125, 8.7119384706080929), 0.069555495773161349},
                                {Point(5.6516877196252846, 8.7251358638070915), 0.069555495773161127},
                                {Point(5.7383703202470615, 8.7254546188597395), 0.069555495773161127},
                                {Point(5.797394258280967, 8.7269201097802043), 0.069555495773161127}};
  const DiskUnion u(disks);
  EXPECT_FALSE(u.ContainsSegment(a, b));
  EXPECT_FALSE(u.ContainsSegmentIfCertain(a, b).value_or(false));
  // Dense sampling: some point of the segment lies in no disk.
  double worst = 1e9;
  for (int i = 0; i <= 4000; ++i) {
    const Point p = a + (b - a) * (i / 4000.0);
    double best = -1e9;
    for (const Disk& d : disks) best = std::max(best, d.radius - (p - d.center).norm());
    worst = std::min(worst, best);
  }
  EXPECT_LT(worst, -0.3);
}

}  // namespace
