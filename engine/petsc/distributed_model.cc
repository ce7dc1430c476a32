#include "bellman/engine/petsc/distributed_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "bellman/engine/petsc/runtime.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::petsc {

DistributedModel::DistributedModel(LocalRows rows, int64_t num_states)
    : num_states_(num_states),
      num_actions_(rows.num_actions),
      states_(rows.states) {
  const int64_t global_rows = num_states * rows.num_actions;
  if (global_rows > std::numeric_limits<PetscInt>::max()) {
    throw InvalidInput(internal::StrFormat(
        "%lld states x %d actions are more rows than this PETSc indexes "
        "(%lld; a PETSc built with --with-64-bit-indices indexes more)",
        static_cast<long long>(num_states), rows.num_actions,
        static_cast<long long>(std::numeric_limits<PetscInt>::max())));
  }
  const PetscInt local_rows = states_.size() * num_actions_;
  const PetscInt local_states = states_.size();
  int64_t longest = 0;
  double largest = 0.0;
  for (PetscInt row = 0; row < local_rows; ++row) {
    longest =
        std::max<int64_t>(longest, rows.offsets[row + 1] - rows.offsets[row]);
    largest = std::max(largest, std::abs(rows.expected_rewards[row]));
  }
  Check(MPI_Allreduce(&longest, &longest_row_, 1, MPI_INT64_T, MPI_MAX,
                      PETSC_COMM_WORLD));
  Check(MPI_Allreduce(&largest, &largest_reward_, 1, MPI_DOUBLE, MPI_MAX,
                      PETSC_COMM_WORLD));
  // PETSc copies the arrays into its own split of the local block (columns
  // of owned states) and the off-block part (the ghosts' columns).
  Check(MatCreateMPIAIJWithArrays(
      PETSC_COMM_WORLD, local_rows, local_states, global_rows, num_states,
      rows.offsets.data(), rows.columns.data(), rows.probabilities.data(),
      transitions_.out()));
  rows.offsets = {};
  rows.columns = {};
  rows.probabilities = {};
  Check(MatCreateVecs(transitions_.get(), nullptr, rewards_.out()));
  PetscScalar* rewards = nullptr;
  Check(VecGetArray(rewards_.get(), &rewards));
  std::copy(rows.expected_rewards.begin(), rows.expected_rewards.end(),
            rewards);
  Check(VecRestoreArray(rewards_.get(), &rewards));
}

OwnedVec DistributedModel::NewStateVector() const {
  OwnedVec v;
  Check(MatCreateVecs(transitions_.get(), v.out(), nullptr));
  return v;
}

OwnedVec DistributedModel::NewRowVector() const {
  OwnedVec v;
  Check(MatCreateVecs(transitions_.get(), nullptr, v.out()));
  return v;
}

}  // namespace bellman::petsc
