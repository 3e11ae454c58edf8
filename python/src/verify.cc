// The disk-union certifier and the independent re-check (verify/certify.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "automata/error.h"
#include "automata/input_file.h"
#include "automata/plan_io.h"
#include "geometry/sensors.h"
#include "python/src/bindings.h"
#include "verify/certify.h"

namespace mdle::python {
namespace {

py::tuple Verify(const std::shared_ptr<automata::Program>& program, const std::shared_ptr<geometry::DiskNetwork>& disks,
                 std::optional<std::vector<double>> initial_box, const std::string& timing,
                 std::optional<std::map<std::string, double>> disturbance, std::optional<double> sensor_error,
                 int budget_ms, const std::shared_ptr<geometry::Case>& world) {
  const auto at = [](const char* f) { return SourceLocation{}.Field(f); };
  MDLE_THROW_UNLESS(budget_ms >= 1, at("budget_ms"), "must be a positive number of milliseconds");
  verify::CertifyOptions options;
  options.timing = verify::ParseTiming(timing, at("timing"));
  options.budget_ms = budget_ms;
  const auto& model = *program->model;
  if (initial_box) {
    MDLE_THROW_UNLESS(static_cast<int>(initial_box->size()) == model.num_states(), at("initial_box"),
                      "expects one half width per state of the " + model.name());
    for (double h : *initial_box)
      MDLE_THROW_UNLESS(std::isfinite(h) && h >= 0, at("initial_box"), "half widths must be finite and non-negative");
    options.initial_half_widths = *initial_box;
  }
  if (disturbance) {
    const auto& controls = model.control_names();
    std::vector<double> d(controls.size(), 0.0);
    for (const auto& [name, bound] : *disturbance) {
      const auto it = std::find(controls.begin(), controls.end(), name);
      MDLE_THROW_UNLESS(it != controls.end(), at("disturbance"), "the " + model.name() + " has no control '" + name + "'");
      MDLE_THROW_UNLESS(std::isfinite(bound) && bound >= 0, at("disturbance"), "bounds must be finite and >= 0");
      d[static_cast<std::size_t>(it - controls.begin())] = bound;
    }
    options.disturbance = d;
  }
  if (sensor_error) {
    MDLE_THROW_UNLESS(std::isfinite(*sensor_error) && *sensor_error >= 0, at("sensor_error"), "must be finite and >= 0");
    options.sensor_error = *sensor_error;
  }
  if (world) {
    // As `mdle verify --case` (cli/cmd_verify.cc).
    options.sensing = geometry::MakeSensingFunction(world->world, world->robot);
    options.sensor_bounds = verify::SensorBounds::kAnyReading;
    const geometry::World w = world->world;
    options.disk_is_free = [w](const geometry::Point& c, double r) { return geometry::ExactDiskIsFree(w, c, r); };
    options.robot_radius = world->robot.radius;
    options.case_json = geometry::ToJson(*world);
  }
  std::string report, cert;
  verify::Verdict verdict = verify::Verdict::kUnknown;
  double min_margin = 0;
  {
    py::gil_scoped_release release;
    const verify::Certificate c = verify::Certify(*program, disks->PlainDisks(), options);
    verdict = c.verdict;
    min_margin = c.min_margin;
    // Report and certificate stay JSON text until asked for: the GIL is held
    // only to build the tuple.
    report = verify::ReportToJson(c).dump();
    cert = verify::CertificateToJson(c).dump();
  }
  return py::make_tuple(verify::to_string(verdict), min_margin, report, cert);
}

// The same work as Verify, `calls` times in C++ with the GIL released: the
// C++ side of bench/python_bench.py's overhead figure, in the same process.
double TimeVerify(const std::shared_ptr<automata::Program>& program, const std::shared_ptr<geometry::DiskNetwork>& disks,
                  std::vector<double> initial_box, int calls) {
  MDLE_THROW_UNLESS(calls >= 1, SourceLocation{}.Field("calls"), "must be >= 1");
  verify::CertifyOptions options;
  options.initial_half_widths = std::move(initial_box);
  py::gil_scoped_release release;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < calls; ++k) {
    const verify::Certificate c = verify::Certify(*program, disks->PlainDisks(), options);
    nlohmann::ordered_json report = verify::ReportToJson(c);
    std::string cert = verify::CertificateToJson(c).dump();
    MDLE_DEMAND(!cert.empty() && !report.empty());
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / calls;
}

py::dict RecheckDict(const nlohmann::json& doc, const std::string& file) {
  verify::RecheckResult r;
  {
    py::gil_scoped_release release;
    r = verify::Recheck(doc, file);
  }
  py::dict d;
  d["valid"] = r.valid;
  d["claimed"] = verify::to_string(r.claimed);
  d["pieces_checked"] = r.pieces_checked;
  d["failures"] = r.failures;
  return d;
}

}  // namespace

void RegisterVerify(py::module_& m) {
  m.def("verify", &Verify, py::arg("program"), py::arg("disks"), py::arg("initial_box"), py::arg("timing"),
        py::arg("disturbance"), py::arg("sensor_error"), py::arg("budget_ms"), py::arg("world"),
        "Certifies a program in a disk union: (verdict, min_margin, the report of mdle verify --json and the mdle-cert/2 document, as JSON text).");
  m.def("recheck",
        [](const py::handle& doc, const std::string& file) {
          return RecheckDict(nlohmann::json(FromPython(doc, file.empty() ? "certificate" : file)), file);
        },
        py::arg("doc"), py::arg("file"), "Re-checks an mdle-cert/2 document: {valid, claimed, pieces_checked, failures}.");
  m.def("recheck_file",
        [](const std::string& path) {
          nlohmann::json doc;
          {
            py::gil_scoped_release release;
            doc = automata::ParseJsonText(automata::ReadInputFile(path), path);
          }
          return RecheckDict(doc, path);
        },
        py::arg("path"), "Re-checks an mdle-cert/2 file.");
  m.def("_time_verify", &TimeVerify, py::arg("program"), py::arg("disks"), py::arg("initial_box"), py::arg("calls"),
        "Milliseconds per verify done in C++ alone (bench/python_bench.py).");
}

}  // namespace mdle::python
