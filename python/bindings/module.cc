#include <pybind11/pybind11.h>

#include "bellman/mdp/base/error.h"
#include "bellman/python/bindings/bindings.h"

// bellman._bellman: the C++ API for the package in python/bellman, which adds
// the Python conveniences (array shapes, scipy, Gymnasium) over it.
PYBIND11_MODULE(_bellman, module) {
  namespace py = pybind11;
  module.doc() = "Bellman's C++ core; use the package `bellman`, not this.";
  // Bad input is a ValueError naming the place, as Python code expects; it is
  // the only exception the C++ API throws for what a caller passed.
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const bellman::InvalidInput& error) {
      PyErr_SetString(PyExc_ValueError, error.what());
    }
  });
  bellman::python::BindModels(module);
  bellman::python::BindPlanning(module);
  bellman::python::BindLearning(module);
  bellman::python::BindToolbox(module);
}
