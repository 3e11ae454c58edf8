// Worlds and tasks (mdle-case/1), disk unions (mdle-disks/1), the range
// sensors, and the reactive planner run on a case (planner/simulate.h).
#include <cmath>
#include <utility>

#include "automata/error.h"
#include "automata/plan_io.h"
#include "geometry/generate.h"
#include "geometry/sensors.h"
#include "planner/planner.h"
#include "planner/simulate.h"
#include "python/src/bindings.h"

namespace mdle::python {
namespace {

using geometry::Case;
using geometry::DiskNetwork;

py::array_t<double> Vector(const std::vector<double>& v) {
  py::array_t<double> out(v.size());
  auto a = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) a(i) = v[i];
  return out;
}

py::array_t<double> Rows4(const std::vector<std::array<double, 4>>& rows) {
  py::array_t<double> out({rows.size(), std::size_t{4}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t k = 0; k < 4; ++k) a(i, k) = rows[i][k];
  return out;
}

std::shared_ptr<DiskNetwork> DisksFromArrays(const py::array_t<double, py::array::c_style | py::array::forcecast>& centres,
                                             const py::array_t<double, py::array::c_style | py::array::forcecast>& radii,
                                             const py::object& links) {
  const SourceLocation at = SourceLocation{}.Field("centres");
  MDLE_THROW_UNLESS(centres.ndim() == 2 && centres.shape(1) == 2, at,
                    "expects an (n, 2) array of disk centres");
  MDLE_THROW_UNLESS(radii.ndim() == 1 && radii.shape(0) == centres.shape(0), SourceLocation{}.Field("radii"),
                    "expects an (n,) array, one radius per centre");
  // Through the mdle-disks/1 reader, so arrays are checked as files are.
  nlohmann::json doc = {{"format", "mdle-disks/1"}, {"disks", nlohmann::json::array()}};
  auto c = centres.unchecked<2>();
  auto r = radii.unchecked<1>();
  for (py::ssize_t i = 0; i < centres.shape(0); ++i)
    doc["disks"].push_back({{"center", {c(i, 0), c(i, 1)}}, {"radius", r(i)}});
  doc["links"] = links.is_none() ? nlohmann::json::array() : nlohmann::json(FromPython(links, "links"));
  DiskNetwork parsed = geometry::ParseDisks(doc, "");
  if (!links.is_none()) return std::make_shared<DiskNetwork>(std::move(parsed));
  return std::make_shared<DiskNetwork>(parsed.disks());  // the links computed from the disks
}

py::list Plan(const std::shared_ptr<Case>& c, int runs, const std::string& optimiser, const std::string& file) {
  MDLE_THROW_UNLESS(runs >= 1, SourceLocation{}.Field("runs"), "runs must be >= 1");
  std::vector<planner::RunResult> results;
  {
    py::gil_scoped_release release;
    // As `mdle run CASE --runs N` (cli/cmd_run.cc).
    const geometry::Task task = geometry::TaskOf(*c);
    planner::PlannerOptions options = planner::PlannerOptions::FromCase(task, file);
    if (!optimiser.empty()) options.optimiser = optimiser;
    planner::PlannerAlphabet alphabet = planner::AlphabetForCase(task, file, options.lambda);
    const planner::ReactivePlanner planner(task, std::move(alphabet), options);
    results = planner::Simulate(planner, *c, runs);
  }
  py::list out;
  for (const auto& r : results) {
    py::dict d = ToPython(planner::FiguresToJson(r.figures, true));
    d["trajectory"] = Rows4(r.trajectory);
    d["executed"] = r.executed.plan.behaviours.empty()
                        ? py::none()
                        : py::cast(std::make_shared<automata::Program>(r.executed));
    std::vector<geometry::FreeDisk> disks;
    for (const auto& disk : r.certificate_disks) disks.push_back(geometry::FreeDisk{disk, {}, disk.radius});
    d["certificate_disks"] = disks.empty() ? py::none() : py::cast(std::make_shared<DiskNetwork>(std::move(disks)));
    out.append(d);
  }
  return out;
}

}  // namespace

void RegisterWorld(py::module_& m) {
  py::class_<Case, std::shared_ptr<Case>>(m, "Case", "A world and a task (mdle-case/1); see mdle.Case.")
      .def("to_json_text", [](const Case& c) { return geometry::ToJson(c).dump(); },
           "The case with every default written out, as JSON text.")
      .def_property_readonly("name", [](const Case& c) { return c.name; })
      .def_property_readonly("model", [](const Case& c) { return c.robot.model; })
      .def_property_readonly("start", [](const Case& c) { return std::vector<double>{c.start.x, c.start.y, c.start.theta}; })
      .def_property_readonly("goal", [](const Case& c) { return std::vector<double>{c.goal.x, c.goal.y, c.goal.tolerance}; })
      .def_property_readonly("bounds", [](const Case& c) {
        const auto& b = c.world.bounds();
        return std::vector<double>{b.xmin, b.ymin, b.xmax, b.ymax};
      });
  m.def("load_case", [](const std::string& path) { return std::make_shared<Case>(geometry::LoadCase(path)); },
        py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Reads an mdle-case/1 file.");
  m.def("case_from_json", [](const py::handle& doc, const std::string& file) {
        const nlohmann::json j(FromPython(doc, "doc"));
        py::gil_scoped_release release;
        return std::make_shared<Case>(geometry::ParseCase(j, file));
      }, py::arg("doc"), py::arg("file"), "Builds a case from an mdle-case/1 document.");
  m.def("generate_case",
        [](std::uint64_t seed, double width, double height, int obstacles, double circle_fraction,
           double min_radius, double max_radius, double min_gap, const std::string& model) {
          geometry::GenerateOptions o;
          o.seed = seed;
          o.width = width;
          o.height = height;
          o.obstacles = obstacles;
          o.circle_fraction = circle_fraction;
          o.min_radius = min_radius;
          o.max_radius = max_radius;
          o.min_gap = min_gap;
          o.model = model;
          return std::make_shared<Case>(geometry::GenerateCase(o));
        },
        py::arg("seed"), py::arg("width"), py::arg("height"), py::arg("obstacles"), py::arg("circle_fraction"),
        py::arg("min_radius"), py::arg("max_radius"), py::arg("min_gap"), py::arg("model"),
        py::call_guard<py::gil_scoped_release>(), "A seeded random case (geometry/generate.h).");

  py::class_<DiskNetwork, std::shared_ptr<DiskNetwork>>(m, "Disks", "Disks and their links (mdle-disks/1); see mdle.Disks.")
      .def("__len__", &DiskNetwork::size)
      .def("centres", [](const DiskNetwork& n) {
        py::array_t<double> out({n.size(), std::size_t{2}});
        auto a = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < n.size(); ++i) {
          a(i, 0) = n.disks()[i].disk.center.x();
          a(i, 1) = n.disks()[i].disk.center.y();
        }
        return out;
      })
      .def("radii", [](const DiskNetwork& n) {
        std::vector<double> r;
        for (const auto& d : n.disks()) r.push_back(d.disk.radius);
        return Vector(r);
      })
      .def("links", [](const DiskNetwork& n) { return n.links(); })
      .def("to_json_text", [](const DiskNetwork& n) { return geometry::ToJson(n).dump(); });
  m.def("disks_from_arrays", &DisksFromArrays, py::arg("centres"), py::arg("radii"), py::arg("links"),
        "Disks from an (n, 2) array of centres and (n,) radii; links computed when None.");
  m.def("load_disks", [](const std::string& path) { return std::make_shared<DiskNetwork>(geometry::LoadDisks(path)); },
        py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Reads an mdle-disks/1 file.");
  m.def("disks_from_json", [](const py::handle& doc, const std::string& file) {
        const nlohmann::json j(FromPython(doc, "doc"));
        py::gil_scoped_release release;
        return std::make_shared<DiskNetwork>(geometry::ParseDisks(j, file));
      }, py::arg("doc"), py::arg("file"), "Builds disks from an mdle-disks/1 document.");

  m.def("sense",
        [](const std::shared_ptr<Case>& c, double x, double y, double theta, bool reversing) {
          const SourceLocation at = SourceLocation{}.Field("pose");
          MDLE_THROW_UNLESS(std::isfinite(x) && std::isfinite(y) && std::isfinite(theta), at, "must be finite");
          // As `mdle sense`: a pose outside the free space is bad input.
          MDLE_THROW_UNLESS(geometry::ExactInsideBounds(c->world, {x, y}), at, "outside the bounds");
          const auto inside = geometry::ExactObstacleAt(c->world, {x, y});
          MDLE_THROW_UNLESS(!inside, at, "inside obstacle world.obstacles[" + std::to_string(inside.value_or(0)) + "]");
          geometry::Scan scan;
          {
            py::gil_scoped_release release;
            scan = geometry::Sense(c->world, c->robot.sensors, geometry::Pose{x, y, theta}, reversing);
          }
          py::dict d;
          d["eye"] = Vector(scan.eye);
          d["body"] = Vector(scan.body);
          d["tail"] = Vector(scan.tail);
          d["ofd"] = scan.ofd;
          d["reversing"] = scan.reversing;
          return d;
        },
        py::arg("case"), py::arg("x"), py::arg("y"), py::arg("theta"), py::arg("reversing"),
        "The range sensors at a pose: {eye, body, tail, ofd, reversing}.");

  m.def("plan", &Plan, py::arg("case"), py::arg("runs"), py::arg("optimiser"), py::arg("file"),
        "Runs the reactive planner: per run the fields of mdle run --json, trajectory (t, x, y, theta).");
}

}  // namespace mdle::python
