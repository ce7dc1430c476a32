#include "bellman/worlds/parameters.h"

#include <stdexcept>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

std::string Parameter::DefaultText() const {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          return internal::FormatNumber(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return v;
        } else {
          return std::to_string(v);
        }
      },
      value);
}

std::string Parameter::TypeName() const {
  static const char* const kNames[] = {"real", "integer", "seed", "flag",
                                       "text"};
  return kNames[value.index()];
}

ParameterValues::ParameterValues(const std::vector<Parameter>& parameters) {
  for (const Parameter& parameter : parameters) {
    values_[parameter.name] = parameter.value;
  }
}

void ParameterValues::Set(const std::string& name, ParameterValue value) {
  values_[name] = std::move(value);
}

bool ParameterValues::Has(std::string_view name) const {
  return values_.find(name) != values_.end();
}

std::vector<std::string> ParameterValues::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, value] : values_) names.push_back(name);
  return names;
}

const ParameterValue& ParameterValues::Value(std::string_view name) const {
  const auto found = values_.find(name);
  if (found == values_.end()) {
    throw std::logic_error("no parameter '" + std::string(name) + "'");
  }
  return found->second;
}

template <typename T>
const T& ParameterValues::Get(std::string_view name) const {
  const T* value = std::get_if<T>(&Value(name));
  if (value == nullptr) {
    throw std::logic_error("parameter '" + std::string(name) +
                           "' read as another type");
  }
  return *value;
}

double ParameterValues::Real(std::string_view name) const {
  return Get<double>(name);
}
int ParameterValues::Integer(std::string_view name) const {
  return Get<int>(name);
}
uint64_t ParameterValues::Seed(std::string_view name) const {
  return Get<uint64_t>(name);
}
bool ParameterValues::Flag(std::string_view name) const {
  return Get<bool>(name);
}
const std::string& ParameterValues::Text(std::string_view name) const {
  return Get<std::string>(name);
}

ParameterValues CheckedValues(const std::vector<Parameter>& parameters,
                              const ParameterValues& given,
                              const std::string& owner) {
  ParameterValues values(parameters);
  for (const std::string& name : given.Names()) {
    const Parameter* declared = nullptr;
    for (const Parameter& parameter : parameters) {
      if (parameter.name == name) declared = &parameter;
    }
    if (declared == nullptr) {
      throw InvalidInput(owner + " has no option --" + name);
    }
    const ParameterValue& value = given.Value(name);
    if (value.index() != declared->value.index()) {
      const std::string type = declared->TypeName();
      throw InvalidInput(owner + ": --" + name + " takes " +
                         (type == "integer" ? "an " : "a ") + type + " value");
    }
    const double* real = std::get_if<double>(&value);
    const int* integer = std::get_if<int>(&value);
    const bool ranged =
        declared->min > -std::numeric_limits<double>::infinity() ||
        declared->max < std::numeric_limits<double>::infinity();
    const double number = real ? *real : integer ? *integer : 0.0;
    if ((real || integer) && ranged &&
        !(number >= declared->min && number <= declared->max)) {
      throw InvalidInput(internal::StrFormat(
          "%s: --%s must be in [%s, %s], got %s", owner.c_str(), name.c_str(),
          internal::FormatNumber(declared->min).c_str(),
          internal::FormatNumber(declared->max).c_str(),
          internal::FormatNumber(number).c_str()));
    }
    values.Set(name, value);
  }
  return values;
}

}  // namespace bellman
