#ifndef BELLMAN_ENGINE_PETSC_DISTRIBUTED_MODEL_H_
#define BELLMAN_ENGINE_PETSC_DISTRIBUTED_MODEL_H_

#include <petscksp.h>

#include <cstdint>
#include <utility>

#include "bellman/engine/petsc/row_source.h"

namespace bellman::petsc {

// A PETSc object destroyed with its owner: Owned<Vec, VecDestroy>.
template <typename Handle, PetscErrorCode (*Destroy)(Handle*)>
class Owned {
 public:
  Owned() = default;
  ~Owned() { Reset(); }
  Owned(Owned&& other) noexcept
      : handle_(std::exchange(other.handle_, nullptr)) {}
  Owned& operator=(Owned&& other) noexcept {
    Reset();
    handle_ = std::exchange(other.handle_, nullptr);
    return *this;
  }
  Handle get() const { return handle_; }
  // For the creating call: Check(VecCreate(comm, owned.out())).
  Handle* out() {
    Reset();
    return &handle_;
  }
  void Reset() {
    if (handle_ != nullptr) Destroy(&handle_);
    handle_ = nullptr;
  }

 private:
  Handle handle_ = nullptr;
};
using OwnedVec = Owned<Vec, VecDestroy>;
using OwnedMat = Owned<Mat, MatDestroy>;
using OwnedKsp = Owned<KSP, KSPDestroy>;

// The model spread over the ranks of PETSC_COMM_WORLD, each holding the rows
// of its own states (OwnedStates): P as one (S A) x S matrix whose rows are
// state major (row s A + a), split so that a rank's rows are those of its
// states and its columns (the layout of V) those states, and r beside it.
class DistributedModel {
 public:
  // Collective. Throws InvalidInput when the rows cannot be indexed by
  // PETSc's integers (this PETSc's PetscInt is 32-bit unless built with
  // --with-64-bit-indices).
  DistributedModel(LocalRows rows, int64_t num_states);

  int64_t num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  StateRange states() const { return states_; }
  Mat transitions() const { return transitions_.get(); }
  Vec rewards() const { return rewards_.get(); }
  // Over every rank: the most entries in one row and the largest |r(s, a)|,
  // which bound the rounding of a backup (BackupRoundingBound).
  int64_t longest_row() const { return longest_row_; }
  double largest_reward() const { return largest_reward_; }

  // A vector in the layout of V (one entry per owned state).
  OwnedVec NewStateVector() const;
  // A vector in the layout of the rows (one entry per owned state-action).
  OwnedVec NewRowVector() const;

 private:
  int64_t num_states_ = 0;
  int num_actions_ = 0;
  StateRange states_;
  OwnedMat transitions_;
  OwnedVec rewards_;
  int64_t longest_row_ = 0;
  double largest_reward_ = 0.0;
};

}  // namespace bellman::petsc

#endif  // BELLMAN_ENGINE_PETSC_DISTRIBUTED_MODEL_H_
