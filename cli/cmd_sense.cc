// mdle sense CASE --pose x,y,theta [--json] [--svg SVG]: the range sensors of
// paper section 3.1 read at one pose of a case's world.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/common.h"
#include "geometry/sensors.h"
#include "geometry/svg.h"
#include "geometry/world.h"

namespace mdle::cli {
namespace {

struct SenseArgs {
  std::string case_file, pose, svg;
  bool json = false, reversing = false;
};

std::string Row(const std::vector<double>& v) {
  std::string s;
  char buf[32];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%8.4f", x);
    s += buf;
  }
  return s;
}

int RunSense(const SenseArgs& a) {
  using namespace mdle::geometry;
  const Case c = LoadCase(a.case_file);
  const std::vector<double> p = ParseNumberList(a.pose, "--pose", 3, 3);
  const Pose pose{p[0], p[1], p[2]};
  const SourceLocation at{"", 0, 0, "--pose"};
  MDLE_THROW_UNLESS(ExactInsideBounds(c.world, {pose.x, pose.y}), at, "outside the bounds");
  const auto inside = ExactObstacleAt(c.world, {pose.x, pose.y});
  MDLE_THROW_UNLESS(!inside, at,
                    "inside obstacle world.obstacles[" + std::to_string(inside.value_or(0)) + "]");
  const Scan scan = Sense(c.world, c.robot.sensors, pose, a.reversing);
  if (!a.svg.empty()) {
    SvgPicture pic(c.world.bounds());
    pic.SetTitle((c.name.empty() ? a.case_file : c.name) + ": sensors at (" + a.pose + ")");
    pic.AddWorld(c.world);
    pic.AddDisks({Disk{{pose.x, pose.y}, scan.ofd}}, "obstacle-free disk (readings)");
    pic.AddRays(scan, pose);
    pic.AddRobot(pose, c.robot.radius);
    pic.AddMarker({c.goal.x, c.goal.y}, MarkerKind::kGoal, "goal", std::nullopt, c.goal.tolerance);
    WriteFileAtomically(a.svg, pic.ToString());
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["eye"] = scan.eye;
    j["body"] = scan.body;
    j["tail"] = scan.tail;
    j["ofd"] = scan.ofd;
    j["reversing"] = scan.reversing;
    std::cout << Dump(j) << "\n";
  } else {
    std::cout << "pose " << a.pose << " in " << a.case_file << " (r_max " << c.robot.sensors.r_max
              << ")\n";
    std::cout << "eye :" << Row(scan.eye) << "\n";
    std::cout << "body:" << Row(scan.body) << "\n";
    std::cout << "tail:" << Row(scan.tail) << (a.reversing ? "" : "   (off: not reversing)") << "\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", scan.ofd);
    std::cout << "ofd : " << buf << "\n";
  }
  return kDone;
}

}  // namespace

void RegisterSenseCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("sense", "Read the range sensors of a case's robot at a pose");
  auto args = std::make_shared<SenseArgs>();
  sub->add_option("CASE", args->case_file, "mdle-case/1 file")->required();
  sub->add_option("--pose", args->pose, "x,y,theta (theta in radians)")->required();
  sub->add_flag("--json", args->json, "print {\"eye\":[...],\"body\":[...],\"tail\":[...],\"ofd\":rho}");
  sub->add_flag("--reversing", args->reversing, "the tail sensors are on (they count in ofd)");
  sub->add_option("--svg", args->svg, "draw the world, the rays and the obstacle-free disk as SVG");
  sub->footer(
      "Each reading is the distance from the robot's centre to the first obstacle or wall\n"
      "along the ray, capped at r_max. eye: front fan; body: both sides (left rays first);\n"
      "tail: rear fan. The tail readings are always printed, but count in ofd (= min of the\n"
      "active readings, paper section 3.1) only with --reversing.\n"
      "Exit codes: 0 done, 2 bad usage or input.\n"
      "Example:\n  mdle sense cases/worlds/corridor.json --pose 5,2,0 --json");
  SetAction(sub, [args]() { return RunSense(*args); });
}

}  // namespace mdle::cli
