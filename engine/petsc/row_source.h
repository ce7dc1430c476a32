#ifndef BELLMAN_ENGINE_PETSC_ROW_SOURCE_H_
#define BELLMAN_ENGINE_PETSC_ROW_SOURCE_H_

#include <petscsys.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "bellman/worlds/frozen_lake.h"

namespace bellman::petsc {

// The states one rank owns, [first, end): PETSc's split (PetscSplitOwnership),
// the first num_states % ranks ranks one state more than the rest.
struct StateRange {
  int64_t first = 0;
  int64_t end = 0;
  int64_t size() const { return end - first; }
};
StateRange OwnedStates(int64_t num_states, int rank, int ranks);

// The rows of a range of states, in the distributed engine's order: state
// major, row (s - first_state) * num_actions + a for P(. | s, a). A terminal
// state has rows without entries and reward 0 (its value is 0).
struct LocalRows {
  StateRange states;
  int num_actions = 0;
  // CSR: row i's entries are offsets[i] .. offsets[i + 1] - 1, its columns
  // global next states, ascending and each once (a source merges an outcome
  // named twice), with the probability of each.
  std::vector<PetscInt> offsets = {0};
  std::vector<PetscInt> columns;
  std::vector<PetscScalar> probabilities;
  // r(s, a) = sum over s' of P(s' | s, a) r(s, a, s'), one per row.
  std::vector<PetscScalar> expected_rewards;
};

// Where the distributed engine's model comes from: its sizes, and the rows of
// any range of states, which a rank asks for its own range only, so that no
// rank holds the whole model. A reader of a row-range file format is one
// more of these.
struct RowSource {
  int64_t num_states = 0;
  int num_actions = 0;
  // Throws InvalidInput on bad input; called once per rank.
  std::function<LocalRows(StateRange states)> rows;
};

// The lake of `map` with `dynamics`, the model BuildFrozenLake makes: the same
// outcomes (LakeOutcomes) of the same states and actions, and the same
// expected rewards. The map itself is on every rank (a byte per cell).
RowSource LakeRowSource(LakeMap map, FrozenLakeDynamics dynamics);

}  // namespace bellman::petsc

#endif  // BELLMAN_ENGINE_PETSC_ROW_SOURCE_H_
