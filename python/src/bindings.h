#pragma once
/// @file What the `_mdle` extension's files share: JSON <-> Python, the
/// wrapped types, and one registration function per file.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "automata/plan.h"
#include "geometry/disks.h"
#include "geometry/world.h"

namespace mdle::python {

namespace py = pybind11;

/// A JSON value as the Python value `json.loads` gives (non-finite numbers: None).
py::object ToPython(const nlohmann::ordered_json& j);
py::object ToPython(const nlohmann::json& j);
/// A Python value (dict, list, str of JSON, numbers) as JSON, through `json.dumps`.
/// A str is parsed as JSON text. Key order is kept (an alphabet's order is the program's). @throws InputError naming `what` if it is not JSON.
nlohmann::ordered_json FromPython(const py::handle& value, const std::string& what);

/// The Python-side holders: immutable once built, shared with results.
using ProgramPtr = std::shared_ptr<automata::Program>;
using CasePtr = std::shared_ptr<geometry::Case>;
using DisksPtr = std::shared_ptr<geometry::DiskNetwork>;

/// A path given as str or os.PathLike.
std::string PathString(const py::handle& path);

void RegisterProgram(py::module_& m);  // program.cc: Program, load_program, execute, optimise
void RegisterWorld(py::module_& m);    // world.cc: Case, Disks, sense, generate_case, plan
void RegisterVerify(py::module_& m);   // verify.cc: verify, recheck

}  // namespace mdle::python
