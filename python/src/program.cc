// Programs: reading and writing them, running them (automata/executor.h),
// and choosing their scalings (optimise/optimise.h).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "automata/error.h"
#include "automata/execution_io.h"
#include "automata/executor.h"
#include "automata/plan_io.h"
#include "geometry/sensors.h"
#include "optimise/backend.h"
#include "optimise/optimise.h"
#include "python/src/bindings.h"
#include "verify/certify.h"

namespace mdle::python {
namespace {

// Rows t, x_1..x_n of every sample, as an (N, n + 1) float64 array.
py::array_t<double> TrajectoryArray(const automata::ExecutionResult& r, std::size_t n) {
  py::array_t<double> out({r.trajectory.size(), n + 1});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
    a(i, 0) = r.trajectory[i].t;
    for (std::size_t k = 0; k < n; ++k) a(i, k + 1) = k < r.trajectory[i].x.size() ? r.trajectory[i].x[k] : NAN;
  }
  return out;
}

py::dict RunDict(const automata::Program& p, const automata::ExecutionResult& r) {
  py::dict d = ToPython(automata::ExecutionToJson(p, r));
  d["trajectory"] = TrajectoryArray(r, static_cast<std::size_t>(p.model->num_states()));
  return d;
}

struct Executed {
  automata::ExecutionResult forward;
  std::optional<automata::Program> back;
  std::optional<automata::ExecutionResult> back_result;
};

// As `mdle exec [--retrace]`: the retrace replays the executed atoms reversed.
Executed Run(const automata::Program& program, automata::ExecuteOptions options, bool retrace) {
  Executed e;
  if (retrace) options = automata::ForRetrace(options);
  e.forward = automata::Execute(program, options);
  if (retrace) {
    e.back = automata::Retrace(program, e.forward, options.sensing);
    if (e.back->plan.behaviours.empty()) {
      e.back_result = automata::ExecutionResult{};
      e.back_result->final_state = e.forward.final_state;
    } else {
      e.back_result = automata::Execute(*e.back, automata::RetraceOptions(options));
    }
  }
  return e;
}

py::dict Execute(const ProgramPtr& program, std::optional<std::vector<double>> start,
                 const CasePtr& world, bool retrace, double sample_dt) {
  automata::ExecuteOptions options;
  MDLE_THROW_UNLESS(std::isfinite(sample_dt) && sample_dt >= 0, SourceLocation{}.Field("sample_dt"),
                    "must be a finite number >= 0 (0: only the switches)");
  options.sample_dt = sample_dt;
  if (start) {
    MDLE_THROW_UNLESS(static_cast<int>(start->size()) == program->model->num_states(),
                      SourceLocation{}.Field("start"),
                      "expects " + std::to_string(program->model->num_states()) + " numbers, one per state of the " +
                          program->model->name());
    for (double v : *start) MDLE_THROW_UNLESS(std::isfinite(v), SourceLocation{}.Field("start"), "must be finite");
    options.start = *start;
  }
  if (world) options.sensing = geometry::MakeSensingFunction(world->world, world->robot);
  Executed e;
  {
    py::gil_scoped_release release;
    e = Run(*program, options, retrace);
  }
  py::dict d = RunDict(*program, e.forward);
  if (e.back_result) {
    py::dict r = RunDict(*program, *e.back_result);
    const auto& s = start ? *start : program->start;
    r["miss"] = std::hypot(e.back_result->final_state[0] - s[0], e.back_result->final_state[1] - s[1]);
    d["retrace"] = r;
  }
  return d;
}

ProgramPtr FromText(const std::string& text, const std::string& file) {
  return std::make_shared<automata::Program>(
      automata::LooksLikeJson(text) ? automata::ParseProgramJson(text, file)
                                    : automata::ParseProgramText(text, file));
}

py::tuple Optimise(const ProgramPtr& program, std::vector<double> target, double tolerance,
                   const DisksPtr& disks, const std::string& backend, int search_words, int starts,
                   double time_limit) {
  const auto at = [](const char* f) { return SourceLocation{}.Field(f); };
  MDLE_THROW_UNLESS(target.size() == 2 || target.size() == 3, at("target"), "expects (x, y) or (x, y, theta)");
  for (double v : target) MDLE_THROW_UNLESS(std::isfinite(v), at("target"), "must be finite");
  MDLE_THROW_UNLESS(tolerance > 0 && std::isfinite(tolerance), at("tolerance"), "must be a positive number");
  MDLE_THROW_UNLESS(search_words >= 0 && search_words <= 8, at("search_words"), "must be in 0..8");
  MDLE_THROW_UNLESS(starts >= 1 && starts <= 1000, at("starts"), "must be in 1..1000");
  MDLE_THROW_UNLESS(time_limit > 0 && std::isfinite(time_limit), at("time_limit"),
                    "must be a positive number of seconds");
  const auto known = optimise::BackendNames();
  MDLE_THROW_UNLESS(std::find(known.begin(), known.end(), backend) != known.end(), at("backend"),
                    "unknown backend '" + backend + "' (ipopt, nlopt, nlopt-cobyla)");
  optimise::Target t;
  t.x = target[0];
  t.y = target[1];
  if (target.size() == 3) t.theta = target[2];
  t.tolerance = tolerance;
  optimise::OptimiseOptions options;
  options.backend = backend;
  options.search_words = search_words;
  options.starts = starts;
  options.time_limit_s = time_limit;
  optimise::ScalingResult r;
  std::string certificate = "none";
  automata::Program scaled;
  {
    py::gil_scoped_release release;
    optimise::ScalingProblem problem = optimise::ProblemFromProgram(*program, t);
    if (disks) problem.disks = disks->PlainDisks();
    r = optimise::OptimiseScaling(problem, options);
    scaled = optimise::ScaledProgram(*program, r);
    // As `mdle optimise --disks`: certified before it is called optimal.
    if (r.answer && r.ok() && !problem.disks.empty()) {
      const verify::Certificate cert = verify::Certify(scaled, problem.disks, {});
      certificate = verify::to_string(cert.verdict);
      if (cert.verdict != verify::Verdict::kCertified) {
        r.status = optimise::Status::kUncertified;
        r.message = "the optimised plan is not certified inside the disks (" + certificate + ")";
      }
    }
  }
  // The fields of `mdle optimise --json`.
  py::dict d = ToPython(optimise::ScalingResultToJson(*program, r, certificate)).cast<py::dict>();
  py::object plan = py::none();
  if (r.answer) plan = py::cast(std::make_shared<automata::Program>(std::move(scaled)));
  return py::make_tuple(d, plan);
}

}  // namespace

void RegisterProgram(py::module_& m) {
  py::class_<automata::Program, std::shared_ptr<automata::Program>>(
      m, "Program", "A motion program (model, start, lambda, alphabet, plan); see mdle.Program.")
      .def("to_text", [](const automata::Program& p) { return automata::FormatProgram(p); },
           "The program in the .mdle language.")
      .def("to_json_text", [](const automata::Program& p) { return automata::FormatProgramJson(p); },
           "The program as mdle-plan/1 JSON text.")
      .def_property_readonly("model", [](const automata::Program& p) { return p.model->name(); })
      .def_property_readonly("state_names", [](const automata::Program& p) { return p.model->state_names(); })
      .def_property_readonly("control_names", [](const automata::Program& p) { return p.model->control_names(); })
      .def_property_readonly("start", [](const automata::Program& p) { return p.start; })
      .def_property_readonly("lambda_", [](const automata::Program& p) { return p.lambda; })
      .def_property_readonly("atoms", [](const automata::Program& p) { return automata::CountAtoms(p.plan); })
      .def_property_readonly("file", [](const automata::Program& p) { return p.file; });

  m.def("load_program", [](const std::string& path) {
        return std::make_shared<automata::Program>(automata::LoadProgram(path));
      }, py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Reads a .mdle or mdle-plan/1 file.");
  m.def("program_from_text", [](const std::string& text, const std::string& file) {
        return FromText(text, file);
      }, py::arg("text"), py::arg("file"), py::call_guard<py::gil_scoped_release>(),
      "Parses .mdle text or mdle-plan/1 JSON text.");
  m.def("program_from_json", [](const py::handle& doc, const std::string& file) {
        const nlohmann::ordered_json j = FromPython(doc, file.empty() ? "doc" : file);
        py::gil_scoped_release release;
        return std::make_shared<automata::Program>(automata::ProgramFromJson(j, file));
      }, py::arg("doc"), py::arg("file"), "Builds a program from an mdle-plan/1 document.");
  m.def("execute",
        &Execute,
        py::arg("program"), py::arg("start"), py::arg("world"), py::arg("retrace"), py::arg("sample_dt"),
        "Runs a program; a dict of its figures with the trajectory as an array.");
  m.def("optimise",
        &Optimise,
        py::arg("program"), py::arg("target"), py::arg("tolerance"), py::arg("disks"), py::arg("backend"),
        py::arg("search_words"), py::arg("starts"), py::arg("time_limit"),
        "Chooses the scalings; (the fields of mdle optimise --json, the scaled program or None).");
}

}  // namespace mdle::python
