#ifndef BELLMAN_WORLDS_PARAMETERS_H_
#define BELLMAN_WORLDS_PARAMETERS_H_

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace bellman {

// The value of a parameter; its alternative is the parameter's type: a real
// number, an integer, a seed (0 to 2^64 - 1), a flag, or text (a file, a
// name).
using ParameterValue = std::variant<double, int, uint64_t, bool, std::string>;

// One option that a world or a model source declares. The command line offers
// it as --name, with the help and default below; `bellman worlds` lists a
// world's.
struct Parameter {
  std::string name{};      // the option's name without "--", e.g. "slip"
  ParameterValue value{};  // its type, and its default
  std::string help{};
  std::string value_name{};  // --help's name of the value ("FILE"), or "arg"
  bool has_default = true;   // false: the value stays empty (0) until given
  // The accepted values of a number: integers are refused outside them as
  // the command line is parsed, reals by CheckedValues (World::Build); both
  // messages name the option. A real left at (-inf, inf) is checked by what
  // reads it (the lake's by BuildFrozenLake, with its own messages).
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();

  // "0.5", "1", "true", or the text.
  std::string DefaultText() const;
  // "real", "integer", "seed", "flag" or "text".
  std::string TypeName() const;
};

// Values by parameter name, read with the accessor of the parameter's type. A
// missing name or another type is a programming error (std::logic_error).
class ParameterValues {
 public:
  ParameterValues() = default;
  // The defaults of `parameters`.
  explicit ParameterValues(const std::vector<Parameter>& parameters);

  void Set(const std::string& name, ParameterValue value);
  bool Has(std::string_view name) const;
  std::vector<std::string> Names() const;
  const ParameterValue& Value(std::string_view name) const;
  // For binding an option to its value: the address stays valid while this
  // object lives.
  ParameterValue& Slot(const std::string& name) { return values_[name]; }

  double Real(std::string_view name) const;
  int Integer(std::string_view name) const;
  uint64_t Seed(std::string_view name) const;
  bool Flag(std::string_view name) const;
  const std::string& Text(std::string_view name) const;

 private:
  template <typename T>
  const T& Get(std::string_view name) const;
  std::map<std::string, ParameterValue, std::less<>> values_;
};

// The defaults of `parameters` with `given` over them. Throws InvalidInput,
// naming `owner` ("world 'chain'") and the option, for a value of no declared
// parameter, of another type, or a number outside its range.
ParameterValues CheckedValues(const std::vector<Parameter>& parameters,
                              const ParameterValues& given,
                              const std::string& owner);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_PARAMETERS_H_
