#ifndef BELLMAN_TOOLS_CLI_POLICY_SOURCE_H_
#define BELLMAN_TOOLS_CLI_POLICY_SOURCE_H_

#include <string>

#include "bellman/mdp/policy.h"

namespace bellman {

// A deterministic policy as a user writes it: one action per state (terminal
// states included), as a JSON array, as a JSON object with a "policy" array
// (what `bellman solve --format json` writes), or as whitespace-separated
// integers; a UTF-8 byte order mark at the start is skipped. `source` names
// the text in messages (a path). Throws InvalidInput
// naming the entry at fault, or the count, against a model of `num_states`
// states and `num_actions` actions.
DeterministicPolicy ParsePolicy(const std::string& text,
                                const std::string& source, int num_states,
                                int num_actions);

// ParsePolicy on the contents of the file at `path`: one action per state the
// model shows (Mdp::num_shown_states), extended over its own states.
DeterministicPolicy ReadPolicyFile(const std::string& path, const Mdp& mdp);

// The policy a command works with, and where it came from in words.
struct ChosenPolicy {
  DeterministicPolicy policy;
  std::string source;
};

// The policy in `policy_file`, or when that is empty the optimal policy by
// value iteration at the course's defaults with discount `gamma`.
ChosenPolicy ChoosePolicy(const std::string& policy_file, const Mdp& mdp,
                          double gamma);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_CLI_POLICY_SOURCE_H_
