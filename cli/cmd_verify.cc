// `mdle verify PLAN --disks DISKS [--case CASE] [--initial-box dx,dy,dtheta]
// [--timing executed|any] [--json] [--svg SVG] [-o CERT]` and `mdle recheck
// CERT [--json]`: the disk-union certifier (verify/certify.h).
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "automata/plan_io.h"
#include "cli/common.h"
#include "geometry/disks.h"
#include "geometry/svg.h"
#include "geometry/world.h"
#include "verify/certify.h"

namespace mdle::cli {
namespace {

struct VerifyArgs {
  std::string plan, disks, case_path, initial_box, timing = "executed", svg, out;
  bool json = false;
};

void DrawSvg(const verify::Certificate& cert, const geometry::Case* world, const std::string& path) {
  geometry::Box view{1e300, 1e300, -1e300, -1e300};
  auto grow = [&view](double x0, double y0, double x1, double y1) {
    view.xmin = std::min(view.xmin, x0);
    view.ymin = std::min(view.ymin, y0);
    view.xmax = std::max(view.xmax, x1);
    view.ymax = std::max(view.ymax, y1);
  };
  if (world != nullptr) {
    const auto& b = world->world.bounds();
    grow(b.xmin, b.ymin, b.xmax, b.ymax);
  } else {
    for (const auto& d : cert.disks())
      grow(d.center.x() - d.radius, d.center.y() - d.radius, d.center.x() + d.radius,
           d.center.y() + d.radius);
  }
  geometry::SvgPicture pic(view);
  pic.SetTitle(std::string("mdle verify: ") + verify::to_string(cert.verdict));
  if (world != nullptr) pic.AddWorld(world->world);
  pic.AddDisks(cert.disks());
  std::vector<geometry::Box> boxes;
  for (const auto& p : cert.pieces) boxes.push_back({p.lo[0], p.lo[1], p.hi[0], p.hi[1]});
  pic.AddBoxes(boxes, "enclosures");
  if (!cert.program->start.empty())
    pic.AddMarker({cert.program->start[0], cert.program->start[1]}, geometry::MarkerKind::kStart,
                  "start", cert.program->start.size() > 2 ? std::optional<double>(cert.program->start[2])
                                                         : std::nullopt);
  if (cert.witness) pic.AddMarker(cert.witness->point, geometry::MarkerKind::kCross, "witness");
  if (cert.unknown && !cert.unknown->lo.empty() && std::isfinite(cert.unknown->lo[0]) &&
      std::isfinite(cert.unknown->hi[0]) && std::isfinite(cert.unknown->lo[1]) &&
      std::isfinite(cert.unknown->hi[1]))
    pic.AddBoxes({{cert.unknown->lo[0], cert.unknown->lo[1], cert.unknown->hi[0], cert.unknown->hi[1]}},
                 "too coarse", "#d62728");
  pic.Save(path);
}

int RunVerify(const VerifyArgs& a) {
  const automata::Program program = automata::LoadProgram(a.plan);
  const geometry::DiskNetwork network = geometry::LoadDisks(a.disks);
  verify::CertifyOptions options;
  options.timing = verify::ParseTiming(a.timing, SourceLocation{"--timing", 0, 0, ""});
  if (!a.initial_box.empty())
    options.initial_half_widths = ParseNumberList(a.initial_box, "--initial-box", 3, 3);
  std::unique_ptr<geometry::Case> world;
  if (!a.case_path.empty()) {
    world = std::make_unique<geometry::Case>(geometry::LoadCase(a.case_path));
    options.sensing = geometry::MakeSensingFunction(world->world, world->robot);
    options.sensor_bounds = verify::SensorBounds::kAnyReading;
    const geometry::World w = world->world;
    options.disk_is_free = [w](const geometry::Point& c, double r) {
      return geometry::ExactDiskIsFree(w, c, r);
    };
    options.robot_radius = world->robot.radius;
    options.case_json = geometry::ToJson(*world);
  }
  const verify::Certificate cert = verify::Certify(program, network.PlainDisks(), options);
  if (!a.out.empty()) WriteFileAtomically(a.out, Dump(verify::CertificateToJson(cert), 1) + "\n");
  if (!a.svg.empty()) DrawSvg(cert, world.get(), a.svg);
  if (a.json) {
    std::cout << Dump(verify::ReportToJson(cert)) << "\n";
  } else {
    std::cout << verify::FormatReport(cert);
  }
  switch (cert.verdict) {
    case verify::Verdict::kCertified: return kDone;
    case verify::Verdict::kViolated: return kNotReached;
    case verify::Verdict::kUnknown: return kInconclusive;
  }
  return kInconclusive;
}

int RunRecheck(const std::string& path, bool json) {
  const nlohmann::json doc = automata::ParseJsonText(ReadFile(path), path);
  const verify::RecheckResult r = verify::Recheck(doc, path);
  if (json) {
    nlohmann::ordered_json j;
    j["valid"] = r.valid;
    j["claimed"] = verify::to_string(r.claimed);
    j["pieces_checked"] = r.pieces_checked;
    j["failures"] = r.failures;
    std::cout << Dump(j) << "\n";
  } else {
    std::cout << (r.valid ? "valid: the certificate re-checks (" : "invalid (")
              << r.pieces_checked << " pieces checked)\n";
    for (const auto& f : r.failures) std::cout << "  " << f << "\n";
  }
  return r.valid ? kDone : kNotReached;
}

}  // namespace

void RegisterVerifyCommands(CLI::App& app) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* v = app.add_subcommand(
      "verify", "Prove a plan's trajectories stay inside a union of disks (certified / violated / unknown)");
  v->add_option("PLAN", args->plan, "mdle-plan/1 or .mdle program (or a run's executed plan)")->required();
  v->add_option("--disks", args->disks, "mdle-disks/1 file")->required();
  v->add_option("--case", args->case_path, "mdle-case/1: sensors for the run, and prove the disks free of obstacles");
  v->add_option("--initial-box", args->initial_box, "half widths dx,dy,dtheta around the start");
  v->add_option("--timing", args->timing, "executed (the run's durations) or any (every switching time)")
      ->check(CLI::IsMember({"executed", "any"}));
  v->add_flag("--json", args->json, "machine-readable report");
  v->add_option("--svg", args->svg, "draw the enclosures over the disks");
  v->add_option("-o,--out", args->out, "write the mdle-cert/1 certificate");
  v->footer("Example: mdle verify out/fig6/plan.json --disks out/fig6/disks.json -o cert.json\n"
            "Exit codes: 0 certified, 1 violated, 2 bad input, 3 unknown.");
  SetAction(v, [args] { return RunVerify(*args); });

  auto cert = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* r = app.add_subcommand("recheck", "Re-check an mdle-cert/1 certificate from scratch");
  r->add_option("CERT", *cert, "mdle-cert/1 file")->required();
  r->add_flag("--json", *json, "machine-readable result");
  r->footer("Example: mdle recheck out/fig6/certificate.json\n"
            "Exit codes: 0 valid certified certificate, 1 it fails, 2 bad input.");
  SetAction(r, [cert, json] { return RunRecheck(*cert, *json); });
}

}  // namespace mdle::cli
