#include "geometry/world.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace {

using mdle::InputError;
using namespace mdle::geometry;
using nlohmann::json;

std::string CasePath(const std::string& name) {
  return std::string(MDLE_CASES_DIR) + "/worlds/" + name + ".json";
}

json Base() {
  return json::parse(R"({
    "format": "mdle-case/1",
    "world": {"bounds": [0, 0, 10, 10],
              "obstacles": [{"polygon": [[1, 1], [3, 1], [3, 3], [1, 3]]},
                            {"circle": {"center": [7, 7], "radius": 1}}]},
    "start": {"x": 5, "y": 5, "theta": 0},
    "goal": {"x": 9, "y": 1}
  })");
}

// The message of the InputError that ParseCase throws for `j`, or "" if none.
std::string ErrorOf(const json& j) {
  try {
    (void)ParseCase(j, "t.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A minimal case gets every default of DESIGN.md.
TEST(CaseTest, DefaultsFillEverythingButTheRequiredFields) {
  const Case c = ParseCase(Base(), "t.json");
  EXPECT_EQ(c.format, "mdle-case/1");
  EXPECT_EQ(c.robot.model, "unicycle");
  EXPECT_EQ(c.robot.radius, 0.15);
  EXPECT_EQ(c.robot.v_max, 1.0);
  EXPECT_EQ(c.robot.omega_max, 1.5);
  EXPECT_EQ(c.robot.wheelbase, 0.5);
  EXPECT_EQ(c.robot.steer_max, 0.6);
  EXPECT_EQ(c.robot.r_crit, 0.4);
  EXPECT_EQ(c.robot.sensors.r_max, 2.0);
  EXPECT_EQ(c.robot.sensors.eye, (SensorFan{9, 90.0}));
  EXPECT_EQ(c.robot.sensors.body.rays, 6);
  EXPECT_EQ(c.robot.sensors.tail, (SensorFan{3, 60.0}));
  EXPECT_EQ(c.goal.tolerance, 0.25);
  EXPECT_EQ(c.lambda, 0.1);
  EXPECT_EQ(c.max_time, 600.0);
  EXPECT_FALSE(c.optimiser.has_value());
  EXPECT_EQ(c.world.obstacles().size(), 2u);
}

// The bundled worlds load, keep planner options verbatim, and survive ToJson -> ParseCase unchanged.
TEST(CaseTest, BundledWorldsRoundTripThroughJson) {
  for (const char* name : {"circle", "corridor", "rotated_rectangle"}) {
    const Case c = LoadCase(CasePath(name));
    const json j = ToJson(c);
    const Case d = ParseCase(j, "again");
    EXPECT_EQ(ToJson(d), j) << name;
    EXPECT_EQ(d.robot, c.robot);
    EXPECT_EQ(d.start, c.start);
    EXPECT_EQ(d.goal, c.goal);
  }
  const Case r = LoadCase(CasePath("rotated_rectangle"));
  EXPECT_EQ(r.lambda, 0.2);
  EXPECT_EQ(r.max_time, 120.0);
  EXPECT_EQ(r.optimiser, "nlopt");
  EXPECT_EQ(r.planner["optimiser"], "nlopt");
  EXPECT_EQ(r.robot.sensors.r_max, 4.0);
}

// Each validation failure names the file and the field.
TEST(CaseTest, EveryValidationErrorNamesItsField) {
  json j = Base();
  j["world"]["obstacles"][0]["polygon"] = json::parse("[[0,0],[1,1]]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[0].polygon: needs at least 3 vertices, has 2");

  j = Base();
  j["world"]["obstacles"][1] = json::parse(R"({"polygon": [[0,0],[1,1],[1,0],[0,1]]})");
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[1].polygon: self-intersecting at vertex 2");

  j = Base();
  j["world"]["obstacles"][0]["polygon"] = json::parse("[[0,0],[2,0],[1,0],[1,1]]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[0].polygon: self-intersecting at vertex 1");

  j = Base();
  j["world"]["obstacles"][0]["polygon"] = json::parse("[[0,0],[2,0],[2,2],[2,0]]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[0].polygon: repeated vertex 3");

  j = Base();
  j["world"]["obstacles"][0]["polygon"] = json::parse("[[0,0],[1,1],[2,2]]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[0].polygon: zero area");

  j = Base();
  j["world"]["obstacles"][1]["circle"]["radius"] = -1;
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[1].circle.radius: must be positive, got -1");
  j["world"]["obstacles"][1]["circle"]["radius"] = 0;
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[1].circle.radius: must be positive, got 0");

  j = Base();
  j["world"]["obstacles"][0]["polygon"][2][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf(j), "t.json: world.obstacles[0].polygon[2][1]: must be finite");
  j = Base();
  j["start"]["theta"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorOf(j), "t.json: start.theta: must be finite");

  j = Base();
  j["world"]["bounds"][2] = "ten";
  EXPECT_EQ(ErrorOf(j), "t.json: world.bounds[2]: expected a number, got string");
  j = Base();
  j["robot"] = json::parse(R"({"sensors": {"eye": {"rays": 2.5}}})");
  EXPECT_EQ(ErrorOf(j), "t.json: robot.sensors.eye.rays: expected an integer, got number");
  j = Base();
  j["robot"] = json::parse(R"({"model": "tank"})");
  EXPECT_EQ(ErrorOf(j), "t.json: robot.model: unknown model \"tank\" (known: unicycle, car)");
  j = Base();
  j["robot"] = json::parse(R"({"radiu": 1})");
  EXPECT_EQ(ErrorOf(j),
            "t.json: robot.radiu: unknown key (did you mean \"radius\"?)");

  j = Base();
  j["format"] = "mdle-case/2";
  EXPECT_EQ(ErrorOf(j), "t.json: format: unknown format \"mdle-case/2\" (expected \"mdle-case/1\")");
  j = Base();
  j.erase("world");
  EXPECT_EQ(ErrorOf(j), "t.json: world: missing required field");

  j = Base();
  j["start"] = json::parse(R"({"x": 2, "y": 2})");
  EXPECT_EQ(ErrorOf(j), "t.json: start: inside obstacle world.obstacles[0]");
  j = Base();
  j["start"] = json::parse(R"({"x": 3, "y": 2})");  // on the square's edge: obstacles are closed
  EXPECT_EQ(ErrorOf(j), "t.json: start: inside obstacle world.obstacles[0]");
  j = Base();
  j["goal"] = json::parse(R"({"x": 7, "y": 8})");  // on the circle
  EXPECT_EQ(ErrorOf(j), "t.json: goal: inside obstacle world.obstacles[1]");
  j = Base();
  j["goal"] = json::parse(R"({"x": 11, "y": 5})");
  EXPECT_EQ(ErrorOf(j), "t.json: goal: outside the bounds");
  j = Base();
  j["goal"] = json::parse(R"({"x": 10, "y": 5})");  // on the wall
  EXPECT_EQ(ErrorOf(j), "t.json: goal: outside the bounds");

  j = Base();
  j["world"]["bounds"] = json::parse("[5, 0, 5, 10]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.bounds: x1 must exceed x0 (x0 = 5, x1 = 5)");
  j["world"]["bounds"] = json::parse("[0, 3, 10, 1]");
  EXPECT_EQ(ErrorOf(j), "t.json: world.bounds: y1 must exceed y0 (y0 = 3, y1 = 1)");
}

// A syntax error is reported at file:line:column.
TEST(CaseTest, MalformedJsonGivesLineAndColumn) {
  try {
    (void)ParseJsonText("{\n  \"format\": \"mdle-case/1\",\n  \"world\": ]\n}", "bad.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "bad.json");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 12);
    EXPECT_EQ(std::string(e.what()).rfind("bad.json:3:12: malformed JSON: syntax error", 0), 0u)
        << e.what();
  }
}

// A World built in code is validated the same way, without a file.
TEST(WorldTest, ProgrammaticWorldIsValidated) {
  EXPECT_THROW(World(Box{0, 0, 1, 1}, {Obstacle::MakeCircle({0.5, 0.5}, 0)}), InputError);
  try {
    World(Box{0, 0, 1, 1}, {Obstacle::MakePolygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}})});
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "obstacles[0].polygon: self-intersecting at vertex 2");
  }
}

// Exact clearance: a disk touching the circle obstacle is free, one ulp more is not.
TEST(WorldTest, ExactDiskIsFreeDecidesTangencyExactly) {
  const Case c = LoadCase(CasePath("circle"));
  const World& w = c.world;
  EXPECT_TRUE(ExactDiskIsFree(w, {2.5, 5}, 1.5));
  EXPECT_FALSE(ExactDiskIsFree(w, {2.5, 5}, std::nextafter(1.5, 2.0)));
  EXPECT_EQ(ExactCompareClearance(w, {2.5, 5}, 1.5), 0);
  EXPECT_EQ(ExactFreeRadius(w, {2.5, 5}, 10.0), 1.5);
  EXPECT_EQ(ExactFreeRadius(w, {2.5, 5}, 0.25), 0.25);
  EXPECT_EQ(ExactFreeRadius(w, {5, 5}, 1.0), 0.0);  // inside the obstacle
  // walls: 0.5 from x = 0
  EXPECT_EQ(ExactFreeRadius(w, {0.5, 5}, 10.0), 0.5);
  EXPECT_DOUBLE_EQ(Clearance(w, {2.5, 5}), 1.5);
  EXPECT_EQ(Clearance(w, {5, 5.5}), 0.0);
}

// The free radius next to a rotated rectangle is the largest double proven free.
TEST(WorldTest, ExactFreeRadiusIsLargestProvenDouble) {
  const Case c = LoadCase(CasePath("rotated_rectangle"));
  const Point p(6.8, 2.6);
  const double r = ExactFreeRadius(c.world, p, 10.0);
  EXPECT_NEAR(r, 2.0, 1e-14);
  EXPECT_TRUE(ExactDiskIsFree(c.world, p, r));
  EXPECT_FALSE(ExactDiskIsFree(c.world, p, std::nextafter(r, 10.0)));
  EXPECT_NEAR(Clearance(c.world, p), 2.0, 1e-14);
}

// Exact point and segment queries: touching the corridor's wall counts as a hit.
TEST(WorldTest, ExactSegmentAndPointQueriesOnTheCorridor) {
  const Case c = LoadCase(CasePath("corridor"));
  const World& w = c.world;
  EXPECT_FALSE(ExactSegmentHitsObstacle(w, {0.5, 2}, {9.5, 2}));
  EXPECT_TRUE(ExactSegmentHitsObstacle(w, {0.5, 2}, {5, 1.5}));
  EXPECT_FALSE(ExactSegmentHitsObstacle(w, {0.5, 2}, {5, std::nextafter(1.5, 2.0)}));
  EXPECT_TRUE(ExactSegmentHitsObstacle(w, {0.5, 2}, {0.5, 4}));  // reaches the wall
  EXPECT_EQ(ExactObstacleAt(w, {5, 3}), 1);
  EXPECT_EQ(ExactObstacleAt(w, {5, 2}), std::nullopt);
  EXPECT_DOUBLE_EQ(Clearance(w, {5, 2}), 0.5);
}

// RayCast with the grid agrees with brute force and with analytic distances.
TEST(WorldTest, RayCastMatchesBruteForceAndAnalyticDistances) {
  const Case c = LoadCase(CasePath("corridor"));
  const RayHit up = RayCast(c.world, {5, 2}, {0, 1}, 2.0);
  EXPECT_TRUE(up.hit);
  EXPECT_EQ(up.obstacle, 1);
  EXPECT_DOUBLE_EQ(up.distance, 0.5);
  const RayHit east = RayCast(c.world, {5, 2}, {1, 0}, 2.0);
  EXPECT_FALSE(east.hit);
  EXPECT_EQ(east.distance, 2.0);
  const RayHit wall = RayCast(c.world, {5, 2}, {1, 0}, 20.0);
  EXPECT_EQ(wall.obstacle, -1);
  EXPECT_DOUBLE_EQ(wall.distance, 5.0);
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    const Point d(std::cos(a), std::sin(a));
    for (const Point& o : {Point(0.5, 2), Point(5, 2), Point(9.3, 3.1)}) {
      const RayHit g = RayCast(c.world, o, d, 3.0);
      const RayHit b = RayCastBruteForce(c.world, o, d, 3.0);
      EXPECT_DOUBLE_EQ(g.distance, b.distance) << k;
      EXPECT_EQ(g.obstacle, b.obstacle);
    }
  }
}

}  // namespace
