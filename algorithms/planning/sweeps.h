#ifndef BELLMAN_ALGORITHMS_PLANNING_SWEEPS_H_
#define BELLMAN_ALGORITHMS_PLANNING_SWEEPS_H_

#include <cstdint>
#include <vector>

#include "bellman/algorithms/planning/backup.h"

namespace bellman {
// The planners' sweeps over the CSR arrays, threaded by OpenMP: shared by the
// algorithms' .cc files and the benchmarks; not part of the interface.
//
// `threads` is a PlanningOptions::threads value (0: every core). Every kernel
// gives the same bits for every thread count: each state is computed by one
// thread, with the sums over its row in the row's order; what the threads
// combine is a maximum (exact in any order; MaxKeepingNaN, so a NaN anywhere
// is the result) or a count; and Gauss-Seidel visits the states in an order
// fixed by the model alone (GaussSeidelOrder). A planner built on them
// therefore answers the same for every --threads.
//
// Arrays are indexed by state and have model.num_states entries; `v` and the
// array written never alias, except where a kernel says it updates in place.
// Nothing is allocated per sweep, and a model below kMinEntriesForThreads
// stored transitions runs on the calling thread with no OpenMP region.
namespace internal {

// Below this many stored transitions a sweep runs on one thread: starting and
// joining a team costs about as much as a sweep of that size. Measured on
// random lakes, a hand-written 2-thread OpenMP sweep against 1 thread, the
// fastest of 2000 sweeps each (2 cores shared with other work): 3,054 entries
// (16²) 3.9 against 3.5 us; 12,270 (32²) 7.0 against 9.2 us; 27,630 (48²)
// 11.7 against 18.7 us; 49,134 (64²) 19.4 against 33.5 us. On a loaded
// machine the median 2-thread sweep costs a scheduler time slice more (tens of
// ms) at any size, which no threshold avoids: --threads 1 does.
inline constexpr int64_t kMinEntriesForThreads = 20'000;

// The threads a sweep over `model` runs on when `requested` are asked for:
// ThreadCount(requested), but 1 for a model below kMinEntriesForThreads.
int SweepThreads(const CsrView& model, int requested);

// Value iteration's synchronous (Jacobi) sweep: next = T v, the optimality
// backup max_a Q(s, a). Returns ||next - v||_inf.
double OptimalSweep(const CsrView& model, const double* v, double gamma,
                    int threads, double* next);

// ||T v - v||_inf, the Bellman optimality residual; nothing written.
double OptimalResidual(const CsrView& model, const double* v, double gamma,
                       int threads);

// What GreedySweep found: ||T v - v||_inf (from the true maximum of each
// state's Q-values, not the tie-broken one) and how many states changed
// action.
struct GreedyStepResult {
  double residual = 0.0;
  int64_t switched = 0;
};

// The greedy step at v, in one pass. For each state, starting from action 0
// (or from policy[s] when `keep_current`, policy iteration's rule), an action
// replaces the best so far only if its Q-value is larger by more than
// `tie_tolerance`; policy[s] receives the action kept (it must hold an action
// on entry: `switched` counts the states whose action differs from it). When
// `chosen_values`
// is not null it receives Q(s, policy[s]) = (T_pi v)(s) for the new policy.
// A terminal state's Q-values are all 0, so it keeps its starting action. An
// unavailable action's Q-value is -infinity (Mdp::backup_rewards), so every
// kernel's maximum ranges over the available actions with no test of its
// own, and an unavailable starting action is always replaced.
GreedyStepResult GreedySweep(const CsrView& model, const double* v,
                             double gamma, double tie_tolerance,
                             bool keep_current, int threads, int* policy,
                             double* chosen_values);

// The policy backup next = T_pi v, next[s] = Q(s, policy[s]): modified policy
// iteration's evaluation sweeps and iterative policy evaluation (one
// matrix-vector product with P_pi, plus r_pi). Returns ||next - v||_inf.
double PolicySweep(const CsrView& model, const int* policy, const double* v,
                   double gamma, int threads, double* next);

// The same for a stochastic policy: next[s] = sum_a pi(a|s) Q(s, a), the sum
// in action order with actions of probability 0 left out. `pi_s_a` is
// row-major, num_states x num_actions. Returns ||next - v||_inf.
double StochasticPolicySweep(const CsrView& model, const double* pi_s_a,
                             const double* v, double gamma, int threads,
                             double* next);

// The order of a threaded Gauss-Seidel sweep, computed once per model (one
// pass over the transitions). The states are cut into contiguous blocks of
// at least the model's bandwidth, max |s' - s| over its transitions, so that a
// block reads only itself and its two neighbours; the even blocks are swept
// first, in parallel, then the odd ones. Within a block the states go in
// increasing order. A sweep is thus the serial in-place sweep over the states
// in the order (even blocks, odd blocks), whatever the thread count: a
// Gauss-Seidel method with all its guarantees. On an n x m grid world the
// bandwidth is a row, and the blocks are bands of rows (at most 256 of them).
// A model whose transitions reach across it (bandwidth near S, as in dense
// random models), or below kMinEntriesForThreads, is one block: the course's
// natural-order sweep on one thread.
class GaussSeidelOrder {
 public:
  explicit GaussSeidelOrder(const CsrView& model);

  // Block b holds the states b * block_size() up to the next block's start
  // or num_states.
  int block_size() const { return block_size_; }
  int num_blocks() const { return num_blocks_; }

 private:
  int block_size_ = 0;
  int num_blocks_ = 1;
};

// One Gauss-Seidel sweep in `order`, updating v in place: each state's new
// value max_a Q(s, a) is read by the states after it. Returns the largest
// |new - old| of the sweep.
double GaussSeidelSweep(const CsrView& model, const GaussSeidelOrder& order,
                        double gamma, int threads, double* v);

}  // namespace internal
}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_SWEEPS_H_
