// Case files from Python: load_case with --set overrides, and the error mapping (bindings.hpp).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <exception>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "case_file.hpp"
#include "case_table.hpp"
#include "command_support.hpp"
#include "output_files.hpp"

namespace py = pybind11;

namespace stallflutter::python {

namespace {

/// The Python class SolverError (set by __init__.py); kept for the life of the process, never
/// released (the interpreter may be finalising when a static destructor would run).
py::handle g_solver_error;

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const CaseError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const UsageError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const OutputError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const SolverFailure& e) {
    if (!g_solver_error) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
      return;
    }
    // SolverError(termination, message): the outcome and the command line's one-line message.
    const py::object error = g_solver_error(std::string("failed"), std::string(e.what()));
    PyErr_SetObject(g_solver_error.ptr(), error.ptr());
  }
}

}  // namespace

void bind_case(py::module_& m) {
  py::register_exception_translator(&translate);
  m.def(
      "_set_solver_error", [](py::object cls) { g_solver_error = cls.release(); }, py::arg("cls"),
      "Registers the exception class raised for solver failures (stallflutter.SolverError).");

  py::class_<LoadedCase>(m, "Case", "A loaded, validated case file (see stallflutter.Case).")
      .def_property_readonly(
          "path", [](const LoadedCase& c) { return c.value.source_path; }, "The case file, as given to load_case.")
      .def_property_readonly(
          "text", [](const LoadedCase& c) { return c.text; },
          "The case's TOML text when it was made from text (Case.from_dict), else None.")
      .def_property_readonly(
          "overrides", [](const LoadedCase& c) { return c.overrides; },
          "The --set overrides it was read with, in order: \"key=value\" texts.")
      .def_property_readonly(
          "name", [](const LoadedCase& c) { return c.value.model.name; }, "model.name of the case ('' if none).")
      .def_property_readonly(
          "description", [](const LoadedCase& c) { return c.value.description; }, "The case's free text.")
      .def_property_readonly(
          "speed_m_s", [](const LoadedCase& c) { return c.value.speed_m_s; },
          "flow.speed_m_s (m/s): simulate's default speed; None if the case has none.")
      .def_property_readonly(
          "strip_theory", [](const LoadedCase& c) { return static_cast<bool>(c.value.strip); },
          "Whether the case uses strip theory (aero.spanwise = \"strip\").");

  m.def(
      "load_case_text",
      [](const std::string& text, const std::string& source_path, const std::vector<std::string>& overrides) {
        return LoadedCase{load_case_text(text, source_path, overrides), overrides, text};
      },
      py::arg("text"), py::arg("source_path"), py::arg("overrides"),
      "Reads the case file text `text` as if from the file `source_path` (relative file keys from its folder) "
      "with the --set texts `overrides` applied in order and validates it. Raises ValueError.");
  m.def(
      "case_toml",
      [](const LoadedCase& c) {
        const toml::table table = c.text ? case_table_text(*c.text, c.value.source_path, c.overrides)
                                         : case_table(c.value.source_path, c.overrides);
        std::ostringstream out;
        out << table;
        return out.str();
      },
      py::arg("case"),
      "The case's file (or text) with its overrides applied, as TOML text (what Case.to_dict parses).");
  m.def(
      "load_case",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        return LoadedCase{load_case(path, overrides), overrides, std::nullopt};
      },
      py::arg("path"), py::arg("overrides"),
      "Reads the case file `path` with the --set texts `overrides` (\"key=value\") applied in order and "
      "validates it. Raises ValueError with the command line's message.");
}

}  // namespace stallflutter::python
