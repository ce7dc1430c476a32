#ifndef BELLMAN_MDP_BASE_ERROR_H_
#define BELLMAN_MDP_BASE_ERROR_H_

#include <stdexcept>
#include <string>

namespace bellman {

// The one exception type Bellman raises, for input it cannot accept: a
// malformed file, an MDP whose rows do not sum to 1, options out of range. The
// message names the place (file:line:column, state and action, option name) so
// that a tool can print it as it is on one line. Solver outcomes (an LP that is
// infeasible, an iteration limit) are statuses in the results, never
// exceptions.
class InvalidInput : public std::runtime_error {
 public:
  explicit InvalidInput(const std::string& message)
      : std::runtime_error(message) {}
};

// A distribution (a row of P, the start distribution) that does not sum to 1
// within the tolerance its builder was given: an InvalidInput that a tool
// letting the user set the tolerance can recognise and name its option in.
class ProbabilitySumError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_ERROR_H_
