// Models into Python and out: the Mdp class with its arrays as numpy views,
// the builder behind bellman.from_arrays and friends, and every model source of
// the command line (worlds, lake maps, random lakes, files).
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/csr_arrays.h"
#include "bellman/mdp/mdp.h"
#include "bellman/python/bindings/bindings.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/model_file.h"
#include "bellman/worlds/model_sources.h"
#include "bellman/worlds/world_registry.h"

namespace bellman::python {
namespace {

using Indices = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;
using Reals = py::array_t<double, py::array::c_style | py::array::forcecast>;

// One action's transitions as a CSR matrix of S rows: scipy's indptr, indices
// and data, with the reward of each stored entry beside its probability.
struct ActionRows {
  Indices indptr;
  Indices indices;
  Reals probabilities;
  Reals rewards;
};

// The arrays of one action as spans, once they are known to be 1-D (the
// only shape a span cannot check).
CsrActionArrays Spans(const ActionRows& rows, int a,
                      const std::string& context) {
  if (rows.indptr.ndim() != 1 || rows.indices.ndim() != 1 ||
      rows.probabilities.ndim() != 1 || rows.rewards.ndim() != 1) {
    throw InvalidInput(internal::StrFormat(
        "%s[%d]: indptr, indices, data and rewards must be 1-dimensional",
        context.c_str(), a));
  }
  return {{rows.indptr.data(), static_cast<size_t>(rows.indptr.shape(0))},
          {rows.indices.data(), static_cast<size_t>(rows.indices.shape(0))},
          {rows.probabilities.data(),
           static_cast<size_t>(rows.probabilities.shape(0))},
          {rows.rewards.data(), static_cast<size_t>(rows.rewards.shape(0))}};
}

std::shared_ptr<Mdp> BuildFromRows(
    int num_states, const std::vector<ActionRows>& actions,
    std::vector<int64_t> terminal, std::optional<Reals> start,
    std::vector<std::string> state_names, std::vector<std::string> action_names,
    double row_sum_tolerance, const std::string& context) {
  CsrModel model;
  model.num_states = num_states;
  model.context = context;
  model.row_sum_tolerance = row_sum_tolerance;
  for (size_t a = 0; a < actions.size(); ++a) {
    model.actions.push_back(Spans(actions[a], static_cast<int>(a), context));
  }
  model.terminal = std::move(terminal);
  if (start) {
    if (start->ndim() != 1) {
      throw InvalidInput(internal::StrFormat(
          "%s: the start distribution must be 1-dimensional, got %zd "
          "dimensions",
          context.c_str(), start->ndim()));
    }
    model.start.assign(start->data(), start->data() + start->shape(0));
  }
  model.state_names = std::move(state_names);
  model.action_names = std::move(action_names);
  // Only C++ memory is touched from here on: the arrays are held by
  // `actions`, whose Python objects the caller keeps.
  py::gil_scoped_release released;
  return std::make_shared<Mdp>(BuildMdpFromCsr(model));
}

// Python's name of an option, "hole_probability", for the command line's
// "hole-probability".
std::string PythonName(std::string name) {
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

// A Python value as the parameter's declared type; anything else names the
// option and the type it takes.
ParameterValue Converted(const Parameter& parameter, py::handle value,
                         const std::string& owner) {
  const auto refuse = [&]() -> ParameterValue {
    const std::string type = parameter.TypeName();
    const bool vowel = type.find_first_of("aeiou") == 0;
    throw InvalidInput(owner + ": " + PythonName(parameter.name) + " takes " +
                       (vowel ? "an " : "a ") + type + " value, got " +
                       py::repr(value).cast<std::string>());
  };
  const bool is_bool = py::isinstance<py::bool_>(value);
  const bool is_integer =
      !is_bool &&
      py::isinstance(value, py::module_::import("numbers").attr("Integral"));
  const bool is_real =
      !is_bool &&
      py::isinstance(value, py::module_::import("numbers").attr("Real"));
  switch (parameter.value.index()) {
    case 0:  // real
      if (!is_real) return refuse();
      return value.cast<double>();
    case 1: {  // integer
      if (!is_integer) return refuse();
      const auto number = value.cast<long long>();
      if (number < INT32_MIN || number > INT32_MAX) return refuse();
      return static_cast<int>(number);
    }
    case 2: {  // seed
      if (!is_integer || value.cast<py::int_>() < py::int_(0)) return refuse();
      return value.cast<uint64_t>();
    }
    case 3:  // flag
      if (!is_bool) return refuse();
      return value.cast<bool>();
    default:  // text: a path or a name
      if (py::isinstance<py::str>(value)) return value.cast<std::string>();
      if (py::isinstance(value, py::module_::import("os").attr("PathLike"))) {
        return py::module_::import("os")
            .attr("fspath")(value)
            .cast<std::string>();
      }
      return refuse();
  }
}

const Parameter* Declared(const std::vector<Parameter>& parameters,
                          const std::string& name) {
  for (const Parameter& parameter : parameters) {
    if (PythonName(parameter.name) == name) return &parameter;
  }
  return nullptr;
}

// The command line's model sources with keyword arguments: one source chosen
// by its option (world=, map=, random_size=, mdp=, gym=, ...; none: the
// default world), and only the options that apply to it.
//
// Returns the model, the discount its file declares (None if none) and the
// reader's warnings.
py::tuple LoadModel(const py::dict& given) {
  const ModelSource* chosen = nullptr;
  for (const ModelSource& source : ModelSources()) {
    if (!given.contains(PythonName(source.choice.name))) continue;
    if (chosen != nullptr) {
      throw InvalidInput("choose one model source, not " +
                         PythonName(chosen->choice.name) + "= and " +
                         PythonName(source.choice.name) + "=");
    }
    chosen = &source;
  }
  const ModelSource& source = chosen ? *chosen : ModelSources().front();
  const std::string owner =
      "model source " + PythonName(source.choice.name) + "=";
  ParameterValues choice;
  if (chosen) {
    choice.Set(source.choice.name,
               Converted(source.choice,
                         given[PythonName(source.choice.name).c_str()], owner));
  } else {
    choice.Set(source.choice.name, source.choice.value);
  }
  std::vector<Parameter> taken = source.Options(choice);
  ParameterValues values = CheckedValues(taken, {}, owner);
  values.Set(source.choice.name, choice.Value(source.choice.name));
  for (const auto& [key, value] : given) {
    const std::string name = key.cast<std::string>();
    if (name == PythonName(source.choice.name)) continue;
    const Parameter* parameter = Declared(taken, name);
    if (parameter == nullptr) {
      std::vector<std::string> names;
      for (const Parameter& option : taken) {
        names.push_back(PythonName(option.name));
      }
      throw InvalidInput(owner + " takes no option " + name +
                         (names.empty()
                              ? std::string("; it takes none")
                              : "; it takes " + JoinWith(names, "and")));
    }
    ParameterValues one;
    one.Set(parameter->name, Converted(*parameter, value, owner));
    // CheckedValues checks the range and the type against the declaration.
    values.Set(parameter->name,
               CheckedValues({*parameter}, one, owner).Value(parameter->name));
  }
  std::optional<ModelFile> file;
  {
    py::gil_scoped_release released;
    file.emplace(source.build(values));
  }
  return py::make_tuple(std::make_shared<Mdp>(std::move(file->mdp)),
                        file->discount, file->warnings);
}

// One of the model's arrays as a read-only view that keeps the model alive.
template <auto kArray>
auto ModelView(py::object self) {
  return ReadOnlyView((self.cast<const Mdp&>().*kArray)(), self);
}

// A JSON reader of worlds/mdp_json.h, as a function returning a shared model.
template <Mdp (*kParse)(std::string_view, const std::string&, double)>
std::shared_ptr<Mdp> Parsed(const std::string& text, const std::string& source,
                            double row_sum_tolerance) {
  return std::make_shared<Mdp>(kParse(text, source, row_sum_tolerance));
}

}  // namespace

void BindModels(py::module_& module) {
  py::class_<ActionRows>(module, "_ActionRows")
      .def(py::init<Indices, Indices, Reals, Reals>(), py::arg("indptr"),
           py::arg("indices"), py::arg("probabilities"), py::arg("rewards"));

  py::class_<Mdp, std::shared_ptr<Mdp>>(module, "Mdp", R"doc(
A finite MDP, read-only once built. Transitions are one CSR matrix of A*S
rows, action-major: row a*S + s holds P(.|s,a); the arrays below are views of
the model's own memory (no copy), valid as long as the model is.
)doc")
      .def_property_readonly("num_states", &Mdp::num_states)
      .def_property_readonly("num_actions", &Mdp::num_actions)
      .def_property_readonly("num_shown_states", &Mdp::num_shown_states,
                             "States of the world itself; a Gymnasium "
                             "table's extra sink state comes after them.")
      .def_property_readonly("num_entries", &Mdp::num_entries)
      .def_property_readonly("row_offsets", ModelView<&Mdp::row_offsets>)
      .def_property_readonly("next_states", ModelView<&Mdp::next_states>)
      .def_property_readonly("probabilities", ModelView<&Mdp::probabilities>)
      .def_property_readonly(
          "rewards",
          [](const Mdp& mdp) {
            const EntryRewards rewards = mdp.rewards();
            py::array_t<double> entries(rewards.size());
            std::copy(rewards.begin(), rewards.end(), entries.mutable_data());
            return entries;
          },
          "r(s,a,s') by entry, beside next_states: a new array, as a model "
          "whose rewards depend on s' alone keeps one per state.")
      .def_property_readonly("expected_rewards",
                             ModelView<&Mdp::expected_rewards>,
                             "r(s,a) by row a*S + s.")
      .def_property_readonly("terminal_flags", ModelView<&Mdp::terminal_flags>)
      .def_property_readonly("start", ModelView<&Mdp::start_distribution>,
                             "The start distribution rho.")
      .def_property_readonly("state_names",
                             [](const Mdp& mdp) {
                               std::vector<std::string> names;
                               for (int s = 0; s < mdp.num_states(); ++s) {
                                 names.push_back(mdp.state_name(s));
                               }
                               return names;
                             })
      .def_property_readonly("action_names", [](const Mdp& mdp) {
        std::vector<std::string> names;
        for (int a = 0; a < mdp.num_actions(); ++a) {
          names.push_back(mdp.action_name(a));
        }
        return names;
      });

  module.def("_build_from_rows", &BuildFromRows, py::arg("num_states"),
             py::arg("actions"), py::arg("terminal"), py::arg("start"),
             py::arg("state_names"), py::arg("action_names"),
             py::arg("row_sum_tolerance"), py::arg("context"));
  module.def("_load_model", &LoadModel, py::arg("options"));
  module.def("_world_names", &BuiltinWorldNames);
  // JSON texts, as the files of --mdp and --gym hold them; `source` names the
  // input in messages.
  module.def("_parse_mdp_json", Parsed<ParseMdpJson>, py::arg("text"),
             py::arg("source"), py::arg("row_sum_tolerance"));
  module.def("_parse_gym_json", Parsed<ParseGymJson>, py::arg("text"),
             py::arg("source"), py::arg("row_sum_tolerance"));
}

}  // namespace bellman::python
