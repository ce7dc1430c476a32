#ifndef BELLMAN_TESTS_BRUTE_FORCE_H_
#define BELLMAN_TESTS_BRUTE_FORCE_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman::testing {

// Calls `visit` with every stationary deterministic policy of `mdp`, all
// A^S of them (small models only).
inline void ForEachDeterministicPolicy(
    const Mdp& mdp, const std::function<void(const std::vector<int>&)>& visit) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  int64_t num_policies = 1;
  for (int s = 0; s < S; ++s) num_policies *= A;
  std::vector<int> policy(S);
  for (int64_t index = 0; index < num_policies; ++index) {
    int64_t code = index;
    for (int s = 0; s < S; ++s) {
      policy[s] = static_cast<int>(code % A);
      code /= A;
    }
    visit(policy);
  }
}

// Whether each state reaches a terminal state in the support graph of P_pi:
// backward reachability from the terminal states, to a fixed point. A finite
// chain is absorbed with probability 1 from a state iff that holds there and
// at every state it can reach, so pi terminates from every state iff every
// entry is true.
inline std::vector<bool> ReachesTermination(const Mdp& mdp,
                                            const std::vector<int>& policy) {
  const int S = mdp.num_states();
  std::vector<bool> reaches(S, false);
  for (int s = 0; s < S; ++s) reaches[s] = mdp.is_terminal(s);
  for (bool changed = true; changed;) {
    changed = false;
    for (int s = 0; s < S; ++s) {
      const int64_t r = mdp.row(s, policy[s]);
      for (int32_t k = mdp.row_offsets()[r];
           !reaches[s] && k < mdp.row_offsets()[r + 1]; ++k) {
        if (reaches[mdp.next_states()[k]]) reaches[s] = changed = true;
      }
    }
  }
  return reaches;
}

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_BRUTE_FORCE_H_
