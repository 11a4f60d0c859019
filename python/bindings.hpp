#pragma once
/// @file
/// What the files of the module share: the loaded case as Python sees it, and the binders each
/// file defines (module.cpp calls them). pybind11 stays in python/.

#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "case_file.hpp"

namespace stallflutter::python {

/// A case as load_case read it, with the --set overrides it was read with (in order), so that
/// Case.with_ reads the same file (or text) again with more of them: one code path with the
/// command line.
struct LoadedCase {
  Case value;
  std::vector<std::string> overrides;  ///< "key=value", as given to --set
  /// A case made from text (Case.from_dict): the text, read as if from value.source_path; empty
  /// for a case read from its file.
  std::optional<std::string> text;
};

/// _core.Case, _core.load_case, and the translation of the library's exceptions: a case error
/// or a bad option (CaseError, UsageError, OutputError) is ValueError with its one-line message,
/// a solver failure (SolverFailure) the Python class given to _core._set_solver_error.
void bind_case(pybind11::module_& m);

/// _core.simulate, _core.floquet, _core.linear, _core.sweep and _core.command.
void bind_analyses(pybind11::module_& m);

}  // namespace stallflutter::python
