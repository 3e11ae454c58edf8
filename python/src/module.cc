// The `_mdle` extension: mdle's libraries for Python (python/mdle wraps it).
#include <exception>
#include <stdexcept>

#include "automata/error.h"
#include "automata/plan_io.h"
#include "python/src/bindings.h"

namespace mdle::python {

py::object ToPython(const nlohmann::ordered_json& j) {
  static const py::handle loads = py::object(py::module_::import("json").attr("loads")).release();
  return loads(j.dump());
}

py::object ToPython(const nlohmann::json& j) {
  static const py::handle loads = py::object(py::module_::import("json").attr("loads")).release();
  return loads(j.dump());
}

nlohmann::ordered_json FromPython(const py::handle& value, const std::string& what) {
  std::string text;
  if (py::isinstance<py::str>(value)) {
    // JSON text: errors name the line and column.
    return automata::ParseOrderedJsonText(value.cast<std::string>(), what);
  } else {
    try {
      text = py::module_::import("json").attr("dumps")(value, py::arg("allow_nan") = false).cast<std::string>();
    } catch (const py::error_already_set& e) {
      SourceLocation at;
      at.field = what;
      throw InputError(at, std::string("not a JSON value: ") + e.what());
    }
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    SourceLocation at;
    at.field = what;
    throw InputError(at, "not valid JSON text");
  }
  return j;
}

std::string PathString(const py::handle& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

}  // namespace mdle::python

namespace {
namespace py = pybind11;

PYBIND11_MODULE(_mdle, m) {
  m.doc() = "mdle's C++ libraries (automata, geometry, optimise, verify, planner); use the mdle package.";
  // InputError is a ValueError with the location of the bad input;
  // InternalError is a bug in mdle, never the caller's fault.
  // Handles, not objects: they live as long as the interpreter, and are
  // never destroyed after it.
  static const py::handle input_error =
      py::exception<mdle::InputError>(m, "InputError", PyExc_ValueError).release();
  static const py::handle internal_error =
      py::exception<mdle::InternalError>(m, "InternalError", PyExc_RuntimeError).release();
  input_error.attr("__doc__") =
      "Bad input: a malformed file, field or argument.\n\n"
      "Attributes: message (without the location), file, line, column (0 when unknown) and\n"
      "field (a JSON field path or an argument name; '' when unknown). str() gives\n"
      "'file:line:column: message' as the mdle command prints it.";
  internal_error.attr("__doc__") = "An internal invariant of mdle failed: a bug in mdle, not in the input.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mdle::InputError& e) {
      py::object error = input_error(e.what());
      error.attr("message") = e.message();
      error.attr("file") = e.where().file;
      error.attr("line") = e.where().line;
      error.attr("column") = e.where().column;
      error.attr("field") = e.where().field;
      PyErr_SetObject(input_error.ptr(), error.ptr());
    } catch (const mdle::InternalError& e) {
      PyErr_SetString(internal_error.ptr(), e.what());
    } catch (const py::error_already_set&) {
      throw;
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      // Anything else escaping the libraries is a bug: say so, do not crash.
      PyErr_SetString(internal_error.ptr(), (std::string("internal error: ") + e.what()).c_str());
    }
  });
  mdle::python::RegisterProgram(m);
  mdle::python::RegisterWorld(m);
  mdle::python::RegisterVerify(m);
}

}  // namespace
