// Unknown keys in an mdle-case/1 are errors (with the nearest valid key),
// the planner's enumerations are checked, and world.min_obstacle_width is
// parsed, written back and checked against every obstacle (WidthDefect,
// against a brute-force check on random shapes).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/world.h"

namespace {

using mdle::InputError;
using namespace mdle::geometry;
using nlohmann::json;

json Base() {
  return json::parse(R"({
    "format": "mdle-case/1",
    "world": {"bounds": [0, 0, 10, 10],
              "obstacles": [{"polygon": [[1, 1], [3, 1], [3, 3], [1, 3]]},
                            {"circle": {"center": [7, 7], "radius": 1}}]},
    "robot": {"sensors": {"eye": {"rays": 9}}},
    "start": {"x": 5, "y": 5, "theta": 0},
    "goal": {"x": 9, "y": 1},
    "planner": {"lambda": 0.1, "weights": {"eye": 1}}
  })");
}

std::string ErrorOf(const json& j) {
  try {
    (void)ParseCase(j, "case.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// `j` with `key` = 1 added to the object at JSON pointer `where`.
json With(const std::string& where, const std::string& key) {
  json j = Base();
  j[json::json_pointer(where)][key] = 1;
  return j;
}

TEST(CaseKeys, BaseIsValid) { EXPECT_EQ(ErrorOf(Base()), ""); }

// A misspelt key at every level names its path and the nearest valid key.
TEST(CaseKeys, UnknownKeyAtEveryLevelSuggestsTheNearest) {
  EXPECT_EQ(ErrorOf(With("", "planer")), "case.json: planer: unknown key (did you mean \"planner\"?)");
  EXPECT_EQ(ErrorOf(With("/world", "obstacle")),
            "case.json: world.obstacle: unknown key (did you mean \"obstacles\"?)");
  EXPECT_EQ(ErrorOf(With("/world", "min_obstacle_widht")),
            "case.json: world.min_obstacle_widht: unknown key (did you mean \"min_obstacle_width\"?)");
  EXPECT_EQ(ErrorOf(With("/robot", "sensers")),
            "case.json: robot.sensers: unknown key (did you mean \"sensors\"?)");
  EXPECT_EQ(ErrorOf(With("/robot/sensors", "rmax")),
            "case.json: robot.sensors.rmax: unknown key (did you mean \"r_max\"?)");
  EXPECT_EQ(ErrorOf(With("/robot/sensors/eye", "ray")),
            "case.json: robot.sensors.eye.ray: unknown key (did you mean \"rays\"?)");
  EXPECT_EQ(ErrorOf(With("/start", "thet")), "case.json: start.thet: unknown key (did you mean \"theta\"?)");
  EXPECT_EQ(ErrorOf(With("/goal", "tolerence")),
            "case.json: goal.tolerence: unknown key (did you mean \"tolerance\"?)");
  EXPECT_EQ(ErrorOf(With("/planner", "lamda")),
            "case.json: planner.lamda: unknown key (did you mean \"lambda\"?)");
  EXPECT_EQ(ErrorOf(With("/planner", "free_disc")),
            "case.json: planner.free_disc: unknown key (did you mean \"free_disk\"?)");
  EXPECT_EQ(ErrorOf(With("/planner/weights", "goals")),
            "case.json: planner.weights.goals: unknown key (did you mean \"goal\"?)");
  json j = Base();
  j["world"]["obstacles"][1]["circle"]["centre"] = j["world"]["obstacles"][1]["circle"]["center"];
  j["world"]["obstacles"][1]["circle"].erase("center");
  EXPECT_EQ(ErrorOf(j), "case.json: world.obstacles[1].circle.centre: unknown key (did you mean \"center\"?)");
}

// A key far from every valid one lists them all.
TEST(CaseKeys, FarOffKeyListsTheValidKeys) {
  EXPECT_EQ(ErrorOf(With("/robot", "banana")),
            "case.json: robot.banana: unknown key (valid keys: model, radius, v_max, omega_max, wheelbase, "
            "steer_max, sensors, r_crit)");
  EXPECT_EQ(ErrorOf(With("", "comment")),
            "case.json: comment: unknown key (valid keys: format, name, world, robot, start, goal, planner)");
  EXPECT_EQ(ErrorOf(With("/planner/weights", "charge")),
            "case.json: planner.weights.charge: unknown key (valid keys: eye, body, tail, robot, goal)");
  EXPECT_EQ(ErrorOf(With("/world/obstacles/0", "colour")),
            "case.json: world.obstacles[0].colour: unknown key (valid keys: polygon)");
  // The suggestion threshold is max(2, len/3): "speed" is 4 edits from "theta".
  EXPECT_EQ(ErrorOf(With("/start", "speed")), "case.json: start.speed: unknown key (valid keys: x, y, theta)");
  EXPECT_EQ(ErrorOf(With("/start", "xy")), "case.json: start.xy: unknown key (did you mean \"x\"?)");
}

// Every planner key that is read elsewhere is accepted, values kept verbatim.
TEST(CaseKeys, EveryPlannerKeyIsAccepted) {
  json j = Base();
  j["planner"] = json::parse(R"({"lambda": 0.2, "max_time": 60, "optimiser": "nlopt", "k": 1, "f_s": 2,
    "gamma": 1.5, "weights": {"eye": 1, "body": 1, "tail": 1, "robot": 1, "goal": 1},
    "control_point": "ray", "disk_margin": 0.1, "alphabet": "plans/x.mdle", "free_disk": "paper",
    "strategy": "paper", "learning": "paper"})");
  const Case c = ParseCase(j, "case.json");
  EXPECT_EQ(c.planner, j["planner"]);
  EXPECT_TRUE(c.extra.empty());
}

TEST(CaseKeys, PlannerEnumerations) {
  json j = Base();
  j["planner"]["free_disk"] = "exact";
  EXPECT_EQ(ErrorOf(j), "case.json: planner.free_disk: must be \"paper\" or \"sound\", got \"exact\"");
  j["planner"]["free_disk"] = 1;
  EXPECT_EQ(ErrorOf(j), "case.json: planner.free_disk: expected a string, got number");
  j["planner"]["free_disk"] = "sound";
  EXPECT_NE(ErrorOf(j).find("case.json: planner.free_disk: \"sound\" needs world.min_obstacle_width"),
            std::string::npos)
      << ErrorOf(j);
  j["world"]["min_obstacle_width"] = 0.5;
  EXPECT_EQ(ErrorOf(j), "");
  j["planner"]["strategy"] = "bug2";
  EXPECT_EQ(ErrorOf(j), "case.json: planner.strategy: must be \"paper\", \"tangent\" or \"map\", got \"bug2\"");
  j["planner"]["strategy"] = "paper";
  j["planner"]["learning"] = "none";
  EXPECT_EQ(ErrorOf(j), "case.json: planner.learning: must be \"paper\" or \"graph\", got \"none\"");
  j["planner"]["learning"] = "graph";
  EXPECT_EQ(ErrorOf(j), "");
}

// Every bundled case still loads.
TEST(CaseKeys, EveryBundledCaseLoads) {
  int n = 0;
  for (const char* dir : {"", "/worlds"})
    for (const auto& e : std::filesystem::directory_iterator(std::string(MDLE_CASES_DIR) + dir)) {
      if (e.path().extension() != ".json") continue;
      EXPECT_NO_THROW((void)LoadCase(e.path().string())) << e.path();
      ++n;
    }
  EXPECT_GE(n, 10);
}

TEST(MinObstacleWidth, ParsedWrittenBackAndChecked) {
  json j = Base();
  EXPECT_EQ(ParseCase(j).min_obstacle_width, 0.0);
  EXPECT_FALSE(ToJson(ParseCase(j))["world"].contains("min_obstacle_width"));
  j["world"]["min_obstacle_width"] = 0.75;
  const Case c = ParseCase(j, "case.json");
  EXPECT_EQ(c.min_obstacle_width, 0.75);
  EXPECT_EQ(TaskOf(c).min_obstacle_width, 0.75);
  const json out = ToJson(c);
  EXPECT_EQ(out["world"]["min_obstacle_width"], 0.75);
  const Case back = ParseCase(out, "back.json");
  EXPECT_EQ(back.min_obstacle_width, 0.75);
  EXPECT_EQ(ToJson(back), out);

  for (const json& bad : {json(0), json(-1), json("wide")}) {
    j["world"]["min_obstacle_width"] = bad;
    EXPECT_EQ(ErrorOf(j).rfind("case.json: world.min_obstacle_width: ", 0), 0u) << ErrorOf(j);
  }
  // The 2 x 2 square honours 2 but the circle of radius 1 too; 2.5 is too wide for both.
  j["world"]["min_obstacle_width"] = 2;
  EXPECT_EQ(ErrorOf(j), "");
  j["world"]["min_obstacle_width"] = 2.5;
  EXPECT_EQ(ErrorOf(j),
            "case.json: world.obstacles[0]: narrower than world.min_obstacle_width 2.5: no disk of "
            "diameter 2.5 fits inside it");
  j["world"]["min_obstacle_width"] = 1.5;
  j["world"]["obstacles"][0]["polygon"] = json::parse("[[3, 1], [5, 1], [5, 3], [3, 3], [1, 2]]");
  const std::string e = ErrorOf(j);
  EXPECT_EQ(e.rfind("case.json: world.obstacles[0]: narrower than world.min_obstacle_width 1.5: vertex 4 (1, 2) "
                    "lies ",
                    0),
            0u)
      << e;
}

TEST(WidthDefect, Circles) {
  const double w = 0.3;
  EXPECT_EQ(WidthDefect(Obstacle::MakeCircle({1, 1}, w / 2), w), std::nullopt);
  EXPECT_EQ(WidthDefect(Obstacle::MakeCircle({1, 1}, 2), w), std::nullopt);
  const auto d = WidthDefect(Obstacle::MakeCircle({1, 1}, std::nextafter(w / 2, 0.0)), w);
  ASSERT_TRUE(d);
  EXPECT_NE(d->find("radius 0.15 is less than half of 0.3"), std::string::npos) << *d;
}

Obstacle Rect(double x0, double y0, double x1, double y1) {
  return Obstacle::MakePolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

TEST(WidthDefect, ConvexPolygons) {
  const double w = 0.5;
  // A square of side w: the one centre is its middle, the corners lie w/sqrt(2) from it.
  EXPECT_EQ(WidthDefect(Rect(1, 1, 1 + w, 1 + w), w), std::nullopt);
  EXPECT_EQ(WidthDefect(Rect(1, 1, 1 + 3 * w, 1 + w), w), std::nullopt);  // a bar of width w
  // Clockwise: the same.
  EXPECT_EQ(WidthDefect(Obstacle::MakePolygon({{1, 1}, {1, 1 + w}, {1 + w, 1 + w}, {1 + w, 1}}), w),
            std::nullopt);
  // Thin rectangle w/2 x 10: no disk fits.
  const auto thin = WidthDefect(Rect(0, 0, 10, w / 2), w);
  ASSERT_TRUE(thin);
  EXPECT_EQ(*thin, "no disk of diameter 0.5 fits inside it");
  // A long spike: disks fit near the base, the tip is far from them.
  const auto spike = WidthDefect(Obstacle::MakePolygon({{0, 0}, {10, 0.5}, {0, 1}}), w);
  ASSERT_TRUE(spike);
  EXPECT_EQ(spike->rfind("vertex 1 (10, 0.5) lies ", 0), 0u) << *spike;
  // A corner of 60 degrees is the threshold (its nearest centre lies w away):
  // 40 degrees is too sharp even for a fat triangle.
  const double t = 20 * M_PI / 180;
  const auto sharp = WidthDefect(Obstacle::MakePolygon({{0, 0}, {4, -4 * std::tan(t)}, {4, 4 * std::tan(t)}}), w);
  ASSERT_TRUE(sharp);
  EXPECT_EQ(sharp->rfind("vertex 0 (0, 0) lies ", 0), 0u) << *sharp;
}

TEST(WidthDefect, NonConvexPolygons) {
  const double w = 1;
  auto L = [](double a) {  // arms of width a, length 4
    return Obstacle::MakePolygon({{0, 0}, {4, 0}, {4, a}, {a, a}, {a, 4}, {0, 4}});
  };
  EXPECT_EQ(WidthDefect(L(w), w), std::nullopt);
  EXPECT_EQ(WidthDefect(L(1.5 * w), w), std::nullopt);
  const auto thin = WidthDefect(L(0.6 * w), w);
  ASSERT_TRUE(thin);
  EXPECT_NE(thin->find("no disk of diameter 1 fits"), std::string::npos) << *thin;
  // Clockwise L: the same.
  EXPECT_EQ(WidthDefect(Obstacle::MakePolygon({{0, 4}, {w, 4}, {w, w}, {4, w}, {4, 0}, {0, 0}}), w),
            std::nullopt);
  // A plus sign of arm width w, and a U.
  EXPECT_EQ(WidthDefect(Obstacle::MakePolygon({{1, 0}, {2, 0}, {2, 1}, {3, 1}, {3, 2}, {2, 2}, {2, 3},
                                               {1, 3}, {1, 2}, {0, 2}, {0, 1}, {1, 1}}),
                        w),
            std::nullopt);
  EXPECT_EQ(WidthDefect(Obstacle::MakePolygon({{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}),
                        w),
            std::nullopt);
  // An L with a thin spike off one arm is rejected at the spike's tip.
  const auto spike = WidthDefect(
      Obstacle::MakePolygon({{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0.6, 4}, {0.5, 7}, {0.4, 4}, {0, 4}}), w);
  ASSERT_TRUE(spike);
  EXPECT_NE(spike->find("6 (0.5, 7)"), std::string::npos) << *spike;
}

// ---- brute force ----

struct Shape {
  bool circle = false;
  Point c = Point::Zero();
  double r = 0;
  std::vector<Point> v;  // CCW
};

double SegDist(const Point& p, const Point& a, const Point& b) {
  const Point d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - a - t * d).norm();
}

bool Inside(const Shape& s, const Point& p) {
  if (s.circle) return (p - s.c).norm() <= s.r;
  for (size_t i = 0; i < s.v.size(); ++i) {
    const Point e = s.v[(i + 1) % s.v.size()] - s.v[i], q = p - s.v[i];
    if (e.x() * q.y() - e.y() * q.x() < 0) return false;
  }
  return true;
}

// Distance from p (inside) to the boundary.
double Clear(const Shape& s, const Point& p) {
  if (s.circle) return s.r - (p - s.c).norm();
  double d = INFINITY;
  for (size_t i = 0; i < s.v.size(); ++i) d = std::min(d, SegDist(p, s.v[i], s.v[(i + 1) % s.v.size()]));
  return d;
}

// max over sampled boundary points p of min |p - q| over grid centres q
// (spacing h) with clearance >= radius; +inf when no centre is found.
double BruteReach(const Shape& s, double radius, double h) {
  double x0, y0, x1, y1;
  std::vector<Point> ps;
  if (s.circle) {
    x0 = s.c.x() - s.r, x1 = s.c.x() + s.r, y0 = s.c.y() - s.r, y1 = s.c.y() + s.r;
    for (int k = 0; k < 64; ++k) ps.push_back(s.c + s.r * Point(std::cos(k * 0.0982), std::sin(k * 0.0982)));
  } else {
    x0 = y0 = INFINITY, x1 = y1 = -INFINITY;
    for (const Point& p : s.v)
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    for (size_t i = 0; i < s.v.size(); ++i)
      for (int k = 0; k < 8; ++k) ps.push_back(s.v[i] + (k / 8.0) * (s.v[(i + 1) % s.v.size()] - s.v[i]));
  }
  std::vector<Point> qs;
  for (double x = x0; x <= x1 + h; x += h)
    for (double y = y0; y <= y1 + h; y += h)
      if (const Point q(x, y); Inside(s, q) && Clear(s, q) >= radius) qs.push_back(q);
  if (qs.empty()) return INFINITY;
  double reach = 0;
  for (const Point& p : ps) {
    double d = INFINITY;
    for (const Point& q : qs) d = std::min(d, (p - q).squaredNorm());
    reach = std::max(reach, std::sqrt(d));
  }
  return reach;
}

// 2,000 random convex polygons and circles: WidthDefect agrees with the
// brute force wherever the brute force is clear of the threshold.
TEST(WidthDefect, AgreesWithBruteForce) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> u(0, 1);
  int decided = 0, accepted = 0, rejected = 0;
  const int kShapes = 2000;
  for (int n = 0; n < kShapes; ++n) {
    Shape s;
    Obstacle o;
    const double w = 0.1 + 0.7 * u(rng);
    if (n % 4 == 0) {
      s.circle = true;
      s.c = {u(rng), u(rng)};
      s.r = 0.05 + 0.45 * u(rng);
      o = Obstacle::MakeCircle(s.c, s.r);
    } else {
      // Vertices at sorted angles on a random rotated ellipse: convex.
      const int m = 3 + static_cast<int>(u(rng) * 6);
      const double a = 0.15 + 0.45 * u(rng), b = 0.1 + 0.5 * u(rng), rot = 6.283 * u(rng);
      std::vector<double> t;
      for (int k = 0; k < m; ++k) t.push_back(6.283185307 * u(rng));
      std::sort(t.begin(), t.end());
      for (double tk : t) {
        const Point e(a * std::cos(tk), b * std::sin(tk));
        s.v.push_back({std::cos(rot) * e.x() - std::sin(rot) * e.y(), std::sin(rot) * e.x() + std::cos(rot) * e.y()});
      }
      if (PolygonDefect(s.v)) continue;
      double area = 0;
      for (size_t i = 0; i < s.v.size(); ++i)
        area += s.v[i].x() * s.v[(i + 1) % s.v.size()].y() - s.v[i].y() * s.v[(i + 1) % s.v.size()].x();
      if (area < 1e-3) continue;
      o = Obstacle::MakePolygon(s.v);
      if (u(rng) < 0.5) std::reverse(o.polygon.begin(), o.polygon.end());  // orientation must not matter
    }
    const double h = 0.02;
    const bool got = !WidthDefect(o, w);
    // Grid centres with full clearance are true centres: reach <= w proves honour.
    const double strict = BruteReach(s, w / 2, h);
    // Every true centre has a grid centre within h with clearance >= w/2 - h:
    // reach > w + h (or none found) proves a defect.
    const double loose = BruteReach(s, w / 2 - h, h);
    if (strict <= w * (1 - 1e-6)) {
      ++decided, ++accepted;
      EXPECT_TRUE(got) << "shape " << n << " w " << w << " reach " << strict << ": " << WidthDefect(o, w).value_or("");
    } else if (loose > w + h) {
      ++decided, ++rejected;
      EXPECT_FALSE(got) << "shape " << n << " w " << w << " loose reach " << loose;
    }
  }
  std::printf("brute force: %d decided (%d accepted, %d rejected) of %d shapes\n", decided, accepted, rejected,
              kShapes);
  EXPECT_GE(decided, kShapes * 8 / 10);
  EXPECT_GE(accepted, kShapes / 10);
  EXPECT_GE(rejected, kShapes / 10);
}

}  // namespace
