// The compiled part of the Python module: stallflutter._core (the package's __init__.py wraps it;
// docs/python.md).
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "stallflutter's compiled bindings; use the package stallflutter (its __init__.py), not this module.";
  stallflutter::python::bind_case(m);
  stallflutter::python::bind_analyses(m);
}
