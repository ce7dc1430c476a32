#ifndef BELLMAN_ALGORITHMS_PLANNING_BACKUP_H_
#define BELLMAN_ALGORITHMS_PLANNING_BACKUP_H_

#include <cmath>
#include <cstdint>

#include "bellman/mdp/mdp.h"

namespace bellman {
// The inner loops' helpers, shared by the algorithms' .cc files and the
// benchmarks; not part of the interface.
namespace internal {

// max(largest, x) for the sup-norm reductions of the sweeps: std::max and
// std::fmax drop a NaN, which would let a sweep that produced one report a
// finite change and pass for converged. This keeps a NaN of either argument,
// so one std::isfinite on the result checks the whole sweep.
inline double MaxKeepingNaN(double largest, double x) {
  return x > largest || std::isnan(x) ? x : largest;
}

// The model's CSR arrays as plain pointers, for the inner loops: no spans, no
// virtual calls, nothing allocated per state.
struct CsrView {
  explicit CsrView(const Mdp& mdp)
      : num_states(mdp.num_states()),
        num_actions(mdp.num_actions()),
        offsets(mdp.row_offsets().data()),
        next_states(mdp.next_states().data()),
        probabilities(mdp.probabilities().data()),
        expected_rewards(mdp.expected_rewards().data()),
        backup_rewards(mdp.backup_rewards().data()) {}

  int64_t row(int s, int a) const {
    return static_cast<int64_t>(a) * num_states + s;
  }

  // Q(s,a) = r(s,a) + gamma sum_s' P(s'|s,a) v(s') for the row of (s, a). A
  // terminal state's rows are empty, so its Q-values are 0; an unavailable
  // action's is -infinity (Mdp::backup_rewards), so no maximum picks it.
  double ActionValue(int64_t row, const double* v, double gamma) const {
    double expected_next = 0.0;
    for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
      expected_next += probabilities[k] * v[next_states[k]];
    }
    return backup_rewards[row] + gamma * expected_next;
  }

  // max_a Q(s,a) over the available actions.
  double OptimalBackup(int s, const double* v, double gamma) const {
    double best = ActionValue(s, v, gamma);  // row of (s, 0) is s
    for (int a = 1; a < num_actions; ++a) {
      const double q = ActionValue(row(s, a), v, gamma);
      if (q > best) best = q;
    }
    return best;
  }

  int num_states;
  int num_actions;
  const int32_t* offsets;
  const int32_t* next_states;
  const double* probabilities;
  // r(s,a), 0 for an unavailable pair: for sums over a policy's rows.
  const double* expected_rewards;
  // r(s,a), -infinity for an unavailable pair: what the backups add.
  const double* backup_rewards;
};

}  // namespace internal
}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_BACKUP_H_
