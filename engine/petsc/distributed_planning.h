#ifndef BELLMAN_ENGINE_PETSC_DISTRIBUTED_PLANNING_H_
#define BELLMAN_ENGINE_PETSC_DISTRIBUTED_PLANNING_H_

#include <functional>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/engine/petsc/distributed_model.h"

namespace bellman::petsc {

// What a distributed planner returns: the summary (the same on every rank)
// and this rank's part of the values and the policy.
struct DistributedResult {
  Summary summary;
  OwnedVec values;                // layout of V
  std::vector<int> local_policy;  // one action per owned state
};

// Runs options.algorithm, value-iteration or inexact-policy-iteration (others
// are refused with InvalidInput), on every rank, collectively, with the
// rules, stopping tests and certified bounds of the in-memory planner of the
// same name (planning.h): the same answer to the solvers' accuracy.
//   value-iteration: V <- T V by one product with P a sweep (whose ghost
//     values of V travel once), stopping on the change as Plan() does.
//   inexact-policy-iteration: inexact_policy_iteration.h's steps and
//     constants, each evaluation (I - gamma P_pi) V = r_pi by a PETSc KSP
//     (GMRES unless PETSc's options choose another, any PC likewise), from
//     T_pi V_k, stopped once ||T_pi V - V||_inf <= the forcing target: the
//     sup norm of the true residual, whatever norm the KSP tracks.
// `options_read` is called once on every rank, once every PETSc object of the
// run has read its options (before the first sweep, or after the first
// evaluation, when the KSP's preconditioner has set itself up): the point at
// which unused options are known. on_iteration is called on every rank.
// options.threads is ignored: one thread a rank.
DistributedResult PlanDistributed(const DistributedModel& model,
                                  const PlanningOptions& options,
                                  const std::function<void()>& options_read);

// The whole of `local` (a rank's part, in rank order) on rank 0, empty on the
// others. Collective.
std::vector<double> GatherValues(Vec values);
std::vector<int> GatherPolicy(const std::vector<int>& local_policy);

}  // namespace bellman::petsc

#endif  // BELLMAN_ENGINE_PETSC_DISTRIBUTED_PLANNING_H_
