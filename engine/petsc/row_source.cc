#include "bellman/engine/petsc/row_source.h"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

#include "bellman/mdp/base/error.h"

namespace bellman::petsc {

StateRange OwnedStates(int64_t num_states, int rank, int ranks) {
  const int64_t base = num_states / ranks;
  const int64_t extra = num_states % ranks;
  StateRange range;
  range.first = rank * base + std::min<int64_t>(rank, extra);
  range.end = range.first + base + (rank < extra ? 1 : 0);
  return range;
}

RowSource LakeRowSource(LakeMap map, FrozenLakeDynamics dynamics) {
  std::string error;
  if (!dynamics.IsValid(&error)) throw InvalidInput(error);
  RowSource source;
  source.num_states = map.num_cells();
  source.num_actions = kNumLakeActions;
  auto lake = std::make_shared<const LakeMap>(std::move(map));
  source.rows = [lake, dynamics](StateRange states) {
    LocalRows rows;
    rows.states = states;
    rows.num_actions = kNumLakeActions;
    const int64_t count = states.size() * kNumLakeActions;
    rows.offsets.reserve(count + 1);
    rows.columns.reserve(count * kMaxLakeOutcomes);
    rows.probabilities.reserve(count * kMaxLakeOutcomes);
    rows.expected_rewards.reserve(count);
    LakeOutcome outcomes[kMaxLakeOutcomes];
    for (int64_t s = states.first; s < states.end; ++s) {
      for (int a = 0; a < kNumLakeActions; ++a) {
        const int n =
            LakeOutcomes(*lake, dynamics, static_cast<int>(s), a, outcomes);
        // The sum in the model's order, as MdpBuilder takes it.
        double reward = 0.0;
        for (int k = 0; k < n; ++k) {
          reward += outcomes[k].probability * outcomes[k].reward;
        }
        rows.expected_rewards.push_back(reward);
        // By next state (three at most: an insertion sort).
        for (int i = 1; i < n; ++i) {
          for (int j = i;
               j > 0 && outcomes[j].next_state < outcomes[j - 1].next_state;
               --j) {
            std::swap(outcomes[j], outcomes[j - 1]);
          }
        }
        const size_t row_start = rows.columns.size();
        for (int k = 0; k < n; ++k) {
          if (rows.columns.size() > row_start &&
              rows.columns.back() == outcomes[k].next_state) {
            rows.probabilities.back() += outcomes[k].probability;
          } else {
            rows.columns.push_back(outcomes[k].next_state);
            rows.probabilities.push_back(outcomes[k].probability);
          }
        }
        rows.offsets.push_back(static_cast<PetscInt>(rows.columns.size()));
      }
    }
    return rows;
  };
  return source;
}

}  // namespace bellman::petsc
