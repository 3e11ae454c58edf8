// Reading, validating and writing `mdle-case/1` files.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <vector>

#include "automata/input_file.h"
#include "geometry/world.h"

namespace mdle::geometry {
namespace {

using nlohmann::json;

std::string TypeName(const json& j) { return j.type_name(); }

std::string Show(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

double Number(const json& j, const SourceLocation& at) {
  MDLE_THROW_UNLESS(j.is_number(), at, "expected a number, got " + TypeName(j));
  const double x = j.get<double>();
  MDLE_THROW_UNLESS(std::isfinite(x), at, "must be finite");
  return x;
}

double Positive(const json& j, const SourceLocation& at) {
  const double x = Number(j, at);
  MDLE_THROW_UNLESS(x > 0, at, "must be positive, got " + Show(x));
  return x;
}

double NonNegative(const json& j, const SourceLocation& at) {
  const double x = Number(j, at);
  MDLE_THROW_UNLESS(x >= 0, at, "must not be negative, got " + Show(x));
  return x;
}

const json& Object(const json& j, const SourceLocation& at) {
  MDLE_THROW_UNLESS(j.is_object(), at, "expected an object, got " + TypeName(j));
  return j;
}

size_t Levenshtein(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Every key of object j is one of `known`; else an InputError at the key's
// path with the nearest known key (Levenshtein distance at most
// max(2, len/3)) or, failing that, the list of known keys.
void CheckKeys(const json& j, const SourceLocation& at, std::initializer_list<const char*> known) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (ok) continue;
    const std::string& key = it.key();
    const char* nearest = nullptr;
    size_t best = 0;
    for (const char* k : known) {
      const size_t d = Levenshtein(key, k);
      if (!nearest || d < best) nearest = k, best = d;
    }
    if (nearest && best <= std::max<size_t>(2, key.size() / 3))
      throw InputError(at.Field(key), "unknown key (did you mean \"" + std::string(nearest) + "\"?)");
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw InputError(at.Field(key), "unknown key (valid keys: " + list + ")");
  }
}

// A string field that is one of the given words.
std::string OneOf(const json& j, const SourceLocation& at, std::initializer_list<const char*> words) {
  MDLE_THROW_UNLESS(j.is_string(), at, "expected a string, got " + TypeName(j));
  const std::string s = j.get<std::string>();
  std::string allowed;
  std::size_t i = 0;
  for (const char* w : words) {
    if (i > 0) allowed += i + 1 == words.size() ? " or " : ", ";
    allowed += "\"" + std::string(w) + "\"";
    if (s == w) return s;
    ++i;
  }
  MDLE_THROW_UNLESS(false, at, "must be " + allowed + ", got \"" + s + "\"");
  return s;
}

const json& Required(const json& j, const char* key, const SourceLocation& at) {
  MDLE_THROW_UNLESS(j.contains(key), at.Field(key), "missing required field");
  return j.at(key);
}

Point PointOf(const json& j, const SourceLocation& at) {
  MDLE_THROW_UNLESS(j.is_array() && j.size() == 2, at, "expected [x, y]");
  return {Number(j[0], at.Field("[0]")), Number(j[1], at.Field("[1]"))};
}

int Count(const json& j, const SourceLocation& at) {
  MDLE_THROW_UNLESS(j.is_number_integer(), at, "expected an integer, got " + TypeName(j));
  const auto n = j.get<long long>();
  MDLE_THROW_UNLESS(n >= 0 && n <= 100000, at, "must be between 0 and 100000, got " + std::to_string(n));
  return static_cast<int>(n);
}

SensorFan ParseFan(const json& j, const SourceLocation& at, SensorFan fan) {
  Object(j, at);
  CheckKeys(j, at, {"rays", "fov_deg"});
  if (j.contains("rays")) fan.rays = Count(j["rays"], at.Field("rays"));
  if (j.contains("fov_deg")) {
    fan.fov_deg = Positive(j["fov_deg"], at.Field("fov_deg"));
    MDLE_THROW_UNLESS(fan.fov_deg <= 360, at.Field("fov_deg"),
                      "must be at most 360, got " + Show(fan.fov_deg));
  }
  return fan;
}

Sensors ParseSensors(const json& j, const SourceLocation& at) {
  Sensors s;
  Object(j, at);
  CheckKeys(j, at, {"r_max", "eye", "body", "tail", "noise_sigma", "seed"});
  if (j.contains("r_max")) s.r_max = Positive(j["r_max"], at.Field("r_max"));
  if (j.contains("eye")) s.eye = ParseFan(j["eye"], at.Field("eye"), s.eye);
  if (j.contains("body")) s.body = ParseFan(j["body"], at.Field("body"), s.body);
  if (j.contains("tail")) s.tail = ParseFan(j["tail"], at.Field("tail"), s.tail);
  if (j.contains("noise_sigma"))
    s.noise_sigma = NonNegative(j["noise_sigma"], at.Field("noise_sigma"));
  if (j.contains("seed")) {
    MDLE_THROW_UNLESS(j["seed"].is_number_unsigned() ||
                          (j["seed"].is_number_integer() && j["seed"].get<long long>() >= 0),
                      at.Field("seed"), "expected a non-negative integer");
    s.seed = j["seed"].get<std::uint64_t>();
  }
  return s;
}

Robot ParseRobot(const json& j, const SourceLocation& at) {
  Robot r;
  Object(j, at);
  CheckKeys(j, at,
            {"model", "radius", "v_max", "omega_max", "wheelbase", "steer_max", "sensors", "r_crit"});
  if (j.contains("model")) {
    MDLE_THROW_UNLESS(j["model"].is_string(), at.Field("model"),
                      "expected a string, got " + TypeName(j["model"]));
    r.model = j["model"].get<std::string>();
    MDLE_THROW_UNLESS(r.model == "unicycle" || r.model == "car", at.Field("model"),
                      "unknown model \"" + r.model + "\" (known: unicycle, car)");
  }
  if (j.contains("radius")) r.radius = Positive(j["radius"], at.Field("radius"));
  if (j.contains("v_max")) r.v_max = Positive(j["v_max"], at.Field("v_max"));
  if (j.contains("omega_max")) r.omega_max = Positive(j["omega_max"], at.Field("omega_max"));
  if (j.contains("wheelbase")) r.wheelbase = Positive(j["wheelbase"], at.Field("wheelbase"));
  if (j.contains("steer_max")) r.steer_max = Positive(j["steer_max"], at.Field("steer_max"));
  if (j.contains("sensors")) r.sensors = ParseSensors(j["sensors"], at.Field("sensors"));
  if (j.contains("r_crit")) r.r_crit = NonNegative(j["r_crit"], at.Field("r_crit"));
  return r;
}

World ParseWorld(const json& j, const SourceLocation& at, double* min_obstacle_width) {
  Object(j, at);
  CheckKeys(j, at, {"bounds", "obstacles", "min_obstacle_width"});
  *min_obstacle_width = 0.0;
  if (j.contains("min_obstacle_width"))
    *min_obstacle_width = Positive(j["min_obstacle_width"], at.Field("min_obstacle_width"));
  const json& jb = Required(j, "bounds", at);
  const SourceLocation bat = at.Field("bounds");
  MDLE_THROW_UNLESS(jb.is_array() && jb.size() == 4, bat, "expected [x0, y0, x1, y1]");
  const Box bounds{Number(jb[0], bat.Field("[0]")), Number(jb[1], bat.Field("[1]")),
                   Number(jb[2], bat.Field("[2]")), Number(jb[3], bat.Field("[3]"))};
  std::vector<Obstacle> obstacles;
  if (j.contains("obstacles")) {
    const json& jo = j["obstacles"];
    const SourceLocation oat = at.Field("obstacles");
    MDLE_THROW_UNLESS(jo.is_array(), oat, "expected an array, got " + TypeName(jo));
    for (size_t i = 0; i < jo.size(); ++i) {
      const SourceLocation iat = oat.Field("[" + std::to_string(i) + "]");
      const json& o = Object(jo[i], iat);
      if (o.contains("polygon")) {
        CheckKeys(o, iat, {"polygon"});
        const json& jp = o["polygon"];
        const SourceLocation pat = iat.Field("polygon");
        MDLE_THROW_UNLESS(jp.is_array(), pat, "expected an array of [x, y], got " + TypeName(jp));
        std::vector<Point> v;
        for (size_t k = 0; k < jp.size(); ++k)
          v.push_back(PointOf(jp[k], pat.Field("[" + std::to_string(k) + "]")));
        obstacles.push_back(Obstacle::MakePolygon(std::move(v)));
      } else if (o.contains("circle")) {
        CheckKeys(o, iat, {"circle"});
        const SourceLocation cat = iat.Field("circle");
        const json& jc = Object(o["circle"], cat);
        CheckKeys(jc, cat, {"center", "radius"});
        const Point c = PointOf(Required(jc, "center", cat), cat.Field("center"));
        const double r = Number(Required(jc, "radius", cat), cat.Field("radius"));
        obstacles.push_back(Obstacle::MakeCircle(c, r));
      } else {
        throw InputError(iat, "expected {\"polygon\": ...} or {\"circle\": ...}");
      }
    }
  }
  return World(bounds, std::move(obstacles), at);
}

void CheckFree(const World& w, const Point& p, const SourceLocation& at) {
  MDLE_THROW_UNLESS(ExactInsideBounds(w, p), at, "outside the bounds");
  const auto hit = ExactObstacleAt(w, p);
  MDLE_THROW_UNLESS(!hit, at, "inside obstacle world.obstacles[" + std::to_string(hit.value_or(0)) + "]");
}

json PointJson(const Point& p) { return json::array({p.x(), p.y()}); }

json FanJson(const SensorFan& f) { return {{"rays", f.rays}, {"fov_deg", f.fov_deg}}; }

}  // namespace

void ValidateWorld(const Box& b, const std::vector<Obstacle>& obstacles, const SourceLocation& where) {
  const SourceLocation bat = where.Field("bounds");
  for (double x : {b.xmin, b.ymin, b.xmax, b.ymax})
    MDLE_THROW_UNLESS(std::isfinite(x), bat, "must be finite");
  MDLE_THROW_UNLESS(b.xmax > b.xmin, bat,
                    "x1 must exceed x0 (x0 = " + Show(b.xmin) + ", x1 = " + Show(b.xmax) + ")");
  MDLE_THROW_UNLESS(b.ymax > b.ymin, bat,
                    "y1 must exceed y0 (y0 = " + Show(b.ymin) + ", y1 = " + Show(b.ymax) + ")");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const SourceLocation iat = where.Field("obstacles").Field("[" + std::to_string(i) + "]");
    const Obstacle& o = obstacles[i];
    if (o.kind == Obstacle::Kind::kCircle) {
      const SourceLocation cat = iat.Field("circle");
      MDLE_THROW_UNLESS(std::isfinite(o.circle.center.x()) && std::isfinite(o.circle.center.y()),
                        cat.Field("center"), "must be finite");
      MDLE_THROW_UNLESS(std::isfinite(o.circle.radius), cat.Field("radius"), "must be finite");
      MDLE_THROW_UNLESS(o.circle.radius > 0, cat.Field("radius"),
                        "must be positive, got " + Show(o.circle.radius));
    } else {
      const SourceLocation pat = iat.Field("polygon");
      for (size_t k = 0; k < o.polygon.size(); ++k)
        MDLE_THROW_UNLESS(std::isfinite(o.polygon[k].x()) && std::isfinite(o.polygon[k].y()),
                          pat.Field("[" + std::to_string(k) + "]"), "must be finite");
      const auto defect = PolygonDefect(o.polygon);
      MDLE_THROW_UNLESS(!defect, pat, defect.value_or(""));
    }
  }
}

std::string ReadTextFile(const std::string& path) { return automata::ReadInputFile(path); }

json ParseJsonText(const std::string& text, const std::string& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is the 1-based offset of the offending character.
    SourceLocation at{file, 0, 0, {}};
    const size_t end = std::min(text.size(), e.byte > 0 ? e.byte - 1 : 0);
    at.line = 1;
    size_t line_start = 0;
    for (size_t i = 0; i < end; ++i)
      if (text[i] == '\n') {
        ++at.line;
        line_start = i + 1;
      }
    at.column = static_cast<int>(end - line_start) + 1;
    std::string what = e.what();
    const size_t p = what.find("parse error");
    const size_t colon = p == std::string::npos ? std::string::npos : what.find(": ", p);
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(at, "malformed JSON: " + what);
  } catch (const json::exception& e) {
    // A number that overflows a double (out_of_range.406) has no byte offset.
    std::string what = e.what();
    const size_t p = what.find("] ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw InputError(SourceLocation{file, 0, 0, {}}, "malformed JSON: " + what);
  }
}

Case LoadCase(const std::string& path) { return ParseCase(ParseJsonText(ReadTextFile(path), path), path); }

Case ParseCase(const json& j, const std::string& file) {
  const SourceLocation root{file, 0, 0, {}};
  MDLE_THROW_UNLESS(j.is_object(), root, "expected an object, got " + TypeName(j));
  Case c;
  const json& jf = Required(j, "format", root);
  MDLE_THROW_UNLESS(jf.is_string(), root.Field("format"), "expected a string, got " + TypeName(jf));
  MDLE_THROW_UNLESS(jf.get<std::string>() == "mdle-case/1", root.Field("format"),
                    "unknown format \"" + jf.get<std::string>() + "\" (expected \"mdle-case/1\")");
  CheckKeys(j, root, {"format", "name", "world", "robot", "start", "goal", "planner"});
  if (j.contains("name")) {
    MDLE_THROW_UNLESS(j["name"].is_string(), root.Field("name"),
                      "expected a string, got " + TypeName(j["name"]));
    c.name = j["name"].get<std::string>();
  }
  c.world = ParseWorld(Required(j, "world", root), root.Field("world"), &c.min_obstacle_width);
  if (c.min_obstacle_width > 0) ValidateMinObstacleWidth(c.world, c.min_obstacle_width, root.Field("world"));
  if (j.contains("robot")) c.robot = ParseRobot(j["robot"], root.Field("robot"));

  const SourceLocation sat = root.Field("start");
  const json& js = Object(Required(j, "start", root), sat);
  CheckKeys(js, sat, {"x", "y", "theta"});
  c.start.x = Number(Required(js, "x", sat), sat.Field("x"));
  c.start.y = Number(Required(js, "y", sat), sat.Field("y"));
  if (js.contains("theta")) c.start.theta = Number(js["theta"], sat.Field("theta"));
  CheckFree(c.world, {c.start.x, c.start.y}, sat);

  const SourceLocation gat = root.Field("goal");
  const json& jg = Object(Required(j, "goal", root), gat);
  CheckKeys(jg, gat, {"x", "y", "tolerance"});
  c.goal.x = Number(Required(jg, "x", gat), gat.Field("x"));
  c.goal.y = Number(Required(jg, "y", gat), gat.Field("y"));
  if (jg.contains("tolerance")) c.goal.tolerance = Positive(jg["tolerance"], gat.Field("tolerance"));
  CheckFree(c.world, {c.goal.x, c.goal.y}, gat);

  if (j.contains("planner")) {
    const SourceLocation pat = root.Field("planner");
    c.planner = Object(j["planner"], pat);
    CheckKeys(c.planner, pat,
              {"lambda", "max_time", "optimiser", "k", "f_s", "gamma", "weights", "control_point",
               "disk_margin", "alphabet", "free_disk", "strategy", "learning"});
    if (c.planner.contains("weights") && c.planner["weights"].is_object())
      CheckKeys(c.planner["weights"], pat.Field("weights"), {"eye", "body", "tail", "robot", "goal"});
    if (c.planner.contains("free_disk")) {
      const SourceLocation fat = pat.Field("free_disk");
      const std::string rule = OneOf(c.planner["free_disk"], fat, {"paper", "sound"});
      MDLE_THROW_UNLESS(rule != "sound" || c.min_obstacle_width > 0, fat,
                        "\"sound\" needs world.min_obstacle_width to be declared (the free-disk proof "
                        "relies on it)");
    }
    if (c.planner.contains("strategy")) (void)OneOf(c.planner["strategy"], pat.Field("strategy"), {"paper", "tangent", "map"});
    if (c.planner.contains("learning")) (void)OneOf(c.planner["learning"], pat.Field("learning"), {"paper", "graph"});
    if (c.planner.contains("lambda")) c.lambda = NonNegative(c.planner["lambda"], pat.Field("lambda"));
    if (c.planner.contains("max_time"))
      c.max_time = Positive(c.planner["max_time"], pat.Field("max_time"));
    if (c.planner.contains("optimiser")) {
      MDLE_THROW_UNLESS(c.planner["optimiser"].is_string(), pat.Field("optimiser"),
                        "expected a string, got " + TypeName(c.planner["optimiser"]));
      c.optimiser = c.planner["optimiser"].get<std::string>();
    }
  }
  return c;
}

Task TaskOf(const Case& c) {
  Task t;
  t.name = c.name;
  t.robot = c.robot;
  t.start = c.start;
  t.goal = c.goal;
  t.planner = c.planner;
  t.lambda = c.lambda;
  t.max_time = c.max_time;
  t.optimiser = c.optimiser;
  t.min_obstacle_width = c.min_obstacle_width;
  return t;
}

json ToJson(const World& w) {
  json obstacles = json::array();
  for (const Obstacle& o : w.obstacles()) {
    if (o.kind == Obstacle::Kind::kCircle) {
      obstacles.push_back({{"circle", {{"center", PointJson(o.circle.center)}, {"radius", o.circle.radius}}}});
    } else {
      json poly = json::array();
      for (const Point& p : o.polygon) poly.push_back(PointJson(p));
      obstacles.push_back({{"polygon", poly}});
    }
  }
  const Box& b = w.bounds();
  return {{"bounds", {b.xmin, b.ymin, b.xmax, b.ymax}}, {"obstacles", obstacles}};
}

json ToJson(const Robot& r) {
  const Sensors& s = r.sensors;
  return {{"model", r.model},
          {"radius", r.radius},
          {"v_max", r.v_max},
          {"omega_max", r.omega_max},
          {"wheelbase", r.wheelbase},
          {"steer_max", r.steer_max},
          {"sensors",
           {{"r_max", s.r_max},
            {"eye", FanJson(s.eye)},
            {"body", FanJson(s.body)},
            {"tail", FanJson(s.tail)},
            {"noise_sigma", s.noise_sigma},
            {"seed", s.seed}}},
          {"r_crit", r.r_crit}};
}

json ToJson(const Case& c) {
  json j = c.extra.is_object() ? c.extra : json::object();
  j["format"] = c.format;
  j["name"] = c.name;
  j["world"] = ToJson(c.world);
  if (c.min_obstacle_width > 0) j["world"]["min_obstacle_width"] = c.min_obstacle_width;
  j["robot"] = ToJson(c.robot);
  j["start"] = {{"x", c.start.x}, {"y", c.start.y}, {"theta", c.start.theta}};
  j["goal"] = {{"x", c.goal.x}, {"y", c.goal.y}, {"tolerance", c.goal.tolerance}};
  json planner = c.planner.is_object() ? c.planner : json::object();
  planner["lambda"] = c.lambda;
  planner["max_time"] = c.max_time;
  if (c.optimiser) planner["optimiser"] = *c.optimiser;
  j["planner"] = planner;
  return j;
}

}  // namespace mdle::geometry
