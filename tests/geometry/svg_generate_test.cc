#include <gtest/gtest.h>

#include "geometry/disks.h"
#include "geometry/generate.h"
#include "geometry/svg.h"

namespace {

using namespace mdle::geometry;

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// A picture holds one element per obstacle, disk and ray, a legend entry per label, a scale bar and the title.
TEST(SvgTest, PictureHasEveryLayerLegendAndScaleBar) {
  const Case c = LoadCase(std::string(MDLE_CASES_DIR) + "/worlds/corridor.json");
  SvgPicture pic(c.world.bounds());
  pic.SetTitle("corridor <sense>");
  pic.AddWorld(c.world);
  pic.AddDisks({Disk{{5, 2}, 0.5}, Disk{{6, 2}, 0.5}});
  const Scan scan = Sense(c.world, c.robot.sensors, {5, 2, 0});
  pic.AddRays(scan, {5, 2, 0});
  pic.AddTrajectory({{0.5, 2}, {5, 2}, {9.5, 2}}, "plan");
  pic.AddMarker({0.5, 2}, MarkerKind::kStart, "start", 0.0);
  pic.AddMarker({9.5, 2}, MarkerKind::kGoal, "goal", std::nullopt, 0.25);
  const std::string s = pic.ToString();
  EXPECT_EQ(Count(s, "class=\"obstacle\""), 2);
  EXPECT_EQ(Count(s, "fill-opacity=\"0.18\""), 2);
  EXPECT_EQ(Count(s, "<polyline"), 1);
  EXPECT_EQ(Count(s, "class=\"walls\""), 1);
  EXPECT_NE(s.find("corridor &lt;sense&gt;"), std::string::npos);
  EXPECT_NE(s.find(">2 m</text>"), std::string::npos);  // a fifth of 10 m
  for (const char* label : {"obstacles", "free disks", "sensor rays", "plan", "start", "goal"})
    EXPECT_EQ(Count(s, std::string(">") + label + "</text>"), 1) << label;
  EXPECT_EQ(s.rfind("</svg>\n"), s.size() - 7);
}

// The generator is deterministic by seed, produces valid cases, and the solvability check sees walls.
TEST(GenerateTest, SeededWorldsAreValidAndRepeatable) {
  GenerateOptions o;
  o.seed = 5;
  o.obstacles = 60;
  const Case a = GenerateCase(o), b = GenerateCase(o);
  EXPECT_EQ(ToJson(a), ToJson(b));
  EXPECT_EQ(a.world.obstacles().size(), 60u);
  const Case re = ParseCase(ToJson(a));  // validates start, goal and every obstacle
  EXPECT_EQ(re.world.obstacles().size(), 60u);
  o.seed = 6;
  EXPECT_NE(ToJson(GenerateCase(o)), ToJson(a));
  o.obstacles = 0;
  EXPECT_TRUE(ProbablySolvable(GenerateCase(o)));
  Case blocked = GenerateCase(o);
  blocked.world = World(blocked.world.bounds(),
                        {Obstacle::MakePolygon({{0, 10}, {20, 10}, {20, 10.5}, {0, 10.5}})});
  EXPECT_FALSE(ProbablySolvable(blocked));
}

}  // namespace
