#ifndef BELLMAN_MDP_CSR_ARRAYS_H_
#define BELLMAN_MDP_CSR_ARRAYS_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// A model from one CSR matrix of S rows per action, the layout of a
// scipy.sparse.csr_matrix: row s of action a lists its outcomes k in
// [indptr[s], indptr[s + 1]), each a next state indices[k] with its
// probability and the reward of that transition. For S = 3, one action:
//
//   P = | 0.5 0.5  0  |   indptr        = {0, 2, 3, 4}
//       |  0   0   1  |   indices       = {0, 1, 2, 2}
//       |  0   0   1  |   probabilities = {0.5, 0.5, 1, 1}
//
// The arrays are the caller's (numpy's, from Python), read as they are, so
// every index is checked before it is followed: a malformed indptr would
// otherwise read outside them.
struct CsrActionArrays {
  std::span<const int64_t> indptr;  // S + 1 entries, from 0, not decreasing
  std::span<const int64_t> indices;
  std::span<const double> probabilities;
  std::span<const double> rewards;  // r(s, a, s') of each stored entry
};

struct CsrModel {
  int num_states = 0;
  std::vector<CsrActionArrays> actions;  // A of them
  // States whose value is 0 by definition: their rows may be empty or list
  // only an absorbing self-loop paying 0, which dense arrays cannot leave
  // out; the model stores them empty.
  std::vector<int64_t> terminal;
  std::vector<double> start;  // rho, S entries; empty: all mass on state 0
  std::vector<std::string> state_names;   // empty: the default names
  std::vector<std::string> action_names;  // empty: the default names
  double row_sum_tolerance = 1e-9;
  // Prefix of every error message, the arrays' name ("P").
  std::string context = "P";
};

// Checks the arrays as MdpBuilder checks any model (indices in range,
// probabilities in [0, 1], finite rewards, each row summing to 1) and builds
// it. Throws InvalidInput naming the place: "P[1]: indptr decreases at
// state 3", "P: state 2, action 1: probabilities sum to 0.9, not 1 ...".
// Touches no Python object, so the bindings call it with the GIL released.
Mdp BuildMdpFromCsr(const CsrModel& model);

}  // namespace bellman

#endif  // BELLMAN_MDP_CSR_ARRAYS_H_
