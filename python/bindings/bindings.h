#ifndef BELLMAN_PYTHON_BINDINGS_BINDINGS_H_
#define BELLMAN_PYTHON_BINDINGS_BINDINGS_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bellman/backends/lp_solver.h"

// The pieces of the extension module bellman._bellman, one function per file,
// called in order by module.cc.
namespace bellman::python {

namespace py = pybind11;

void BindModels(py::module_& module);
void BindPlanning(py::module_& module);
void BindLearning(py::module_& module);
void BindToolbox(py::module_& module);

// The LP options of `bellman solve` and `bellman irl` as keyword arguments
// (None: the backend's default). Throws InvalidInput naming the argument.
LpOptions ToLpOptions(const std::optional<std::string>& method,
                      std::optional<int> iteration_limit,
                      std::optional<double> time_limit);

// A read-only numpy array over `data`, of `shape` (C order), which `owner` (a
// Python object that keeps the memory alive) holds: no copy.
template <typename T>
py::array_t<T> ReadOnlyArray(const T* data, std::vector<py::ssize_t> shape,
                             py::handle owner) {
  py::array_t<T> view(std::move(shape), data, owner);
  py::detail::array_proxy(view.ptr())->flags &=
      ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

// A read-only 1-D numpy view of `data`, kept alive by `owner`.
template <typename T>
py::array_t<T> ReadOnlyView(std::span<const T> data, py::handle owner) {
  return ReadOnlyArray(data.data(), {static_cast<py::ssize_t>(data.size())},
                       owner);
}

// A vector member of `Owner` (the C++ object behind `self`) as a read-only
// view that keeps `self` alive.
template <auto kMember, typename Owner>
auto MemberView(py::object self) {
  const auto& array = self.cast<const Owner&>().*kMember;
  return ReadOnlyView(std::span(array.data(), array.size()), self);
}

// `data` as a 2-D read-only (size / columns, columns) view kept alive by
// `owner`; `columns` > 0 divides the size.
template <typename T>
py::array_t<T> MatrixView(std::span<const T> data, int columns,
                          py::handle owner) {
  return ReadOnlyArray(
      data.data(), {static_cast<py::ssize_t>(data.size() / columns), columns},
      owner);
}

// A state-major vector member of `Owner` (index s * A + a, with A the
// owner's num_actions) as an (S, A) read-only view that keeps `self` alive.
template <auto kMember, typename Owner>
auto StateMatrixView(py::object self) {
  const Owner& owner = self.cast<const Owner&>();
  const auto& array = owner.*kMember;
  return MatrixView(std::span(array.data(), array.size()), owner.num_actions,
                    self);
}

}  // namespace bellman::python

#endif  // BELLMAN_PYTHON_BINDINGS_BINDINGS_H_
