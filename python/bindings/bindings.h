#ifndef BELLMAN_PYTHON_BINDINGS_BINDINGS_H_
#define BELLMAN_PYTHON_BINDINGS_BINDINGS_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <span>

// The pieces of the extension module bellman._bellman, one function per file,
// called in order by module.cc.
namespace bellman::python {

namespace py = pybind11;

void BindModels(py::module_& module);
void BindPlanning(py::module_& module);
void BindLearning(py::module_& module);
void BindToolbox(py::module_& module);

// A read-only numpy view of `data`, which `owner` (a Python object wrapping the
// C++ object that holds the memory) keeps alive: no copy.
template <typename T>
py::array_t<T> ReadOnlyView(std::span<const T> data, py::handle owner) {
  py::array_t<T> view({static_cast<py::ssize_t>(data.size())}, {sizeof(T)},
                      data.data(), owner);
  py::detail::array_proxy(view.ptr())->flags &=
      ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

// A vector member of `Owner` (the C++ object behind `self`) as a read-only
// view that keeps `self` alive.
template <auto kMember, typename Owner>
auto MemberView(py::object self) {
  const auto& array = self.cast<const Owner&>().*kMember;
  return ReadOnlyView(std::span(array.data(), array.size()), self);
}

}  // namespace bellman::python

#endif  // BELLMAN_PYTHON_BINDINGS_BINDINGS_H_
