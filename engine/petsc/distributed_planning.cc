#include "bellman/engine/petsc/distributed_planning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "bellman/algorithms/planning/inexact_policy_iteration.h"
#include "bellman/engine/petsc/runtime.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::petsc {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The largest over every rank. A NaN (values past overflow) would not survive
// MPI_MAX: it goes in as infinity, which the planners read the same way.
double GlobalMax(double local) {
  if (std::isnan(local)) local = kInfinity;
  double global = 0.0;
  Check(
      MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  return global;
}

// max(x, y) that keeps a NaN in either.
double MaxKeepingNan(double x, double y) { return x >= y || x != x ? x : y; }

// q = r + gamma P v: every Q(s, a) of the owned states, the ghost values of v
// (the owned states' successors on other ranks) received once.
void Backups(const DistributedModel& model, Vec v, double gamma, Vec q) {
  Check(MatMult(model.transitions(), v, q));
  Check(VecAYPX(q, gamma, model.rewards()));
}

// A read-only view of a vector's local part.
class LocalValues {
 public:
  explicit LocalValues(Vec v) : v_(v) { Check(VecGetArrayRead(v_, &data_)); }
  ~LocalValues() { VecRestoreArrayRead(v_, &data_); }
  LocalValues(const LocalValues&) = delete;
  LocalValues& operator=(const LocalValues&) = delete;
  const PetscScalar* data() const { return data_; }

 private:
  Vec v_;
  const PetscScalar* data_ = nullptr;
};

// A writable one.
class LocalArray {
 public:
  explicit LocalArray(Vec v) : v_(v) { Check(VecGetArray(v_, &data_)); }
  ~LocalArray() { VecRestoreArray(v_, &data_); }
  LocalArray(const LocalArray&) = delete;
  LocalArray& operator=(const LocalArray&) = delete;
  PetscScalar* data() const { return data_; }

 private:
  Vec v_;
  PetscScalar* data_ = nullptr;
};

// What one pass over the owned states' Q-values found, on this rank.
struct LocalScan {
  double residual = 0.0;         // max |max_a Q(s, a) - v(s)|
  double policy_residual = 0.0;  // max |Q(s, policy(s)) - v(s)|
};

// From q (Backups of v): the true maximum of each state's Q-values into
// `best` (when not null), and into `policy` (when not null) the action
// GreedySweep keeps: from action 0, or policy[s] when `keep_current`, an
// action replaces the best so far only if better by more than
// `tie_tolerance`; `chosen` (when not null) receives Q(s, policy[s]).
LocalScan Scan(const DistributedModel& model, Vec q, Vec v,
               double tie_tolerance, bool keep_current, int* policy,
               double* best, double* chosen) {
  const LocalValues q_values(q);
  const LocalValues v_values(v);
  const PetscScalar* q_s = q_values.data();
  const PetscScalar* v_s = v_values.data();
  const int A = model.num_actions();
  const int64_t n = model.states().size();
  LocalScan scan;
  for (int64_t s = 0; s < n; ++s, q_s += A) {
    double max_q = q_s[0];
    for (int a = 1; a < A; ++a) max_q = MaxKeepingNan(max_q, q_s[a]);
    scan.residual = MaxKeepingNan(scan.residual, std::abs(max_q - v_s[s]));
    if (best != nullptr) best[s] = max_q;
    if (policy == nullptr) continue;
    const int start = keep_current ? policy[s] : 0;
    int kept = start;
    for (int a = 0; a < A; ++a) {
      if (q_s[a] > q_s[kept] + tie_tolerance) kept = a;
    }
    policy[s] = kept;
    if (chosen != nullptr) chosen[s] = q_s[kept];
    scan.policy_residual =
        MaxKeepingNan(scan.policy_residual, std::abs(q_s[kept] - v_s[s]));
  }
  return scan;
}

// rho of BackupRoundingBound at v.
double Rounding(const DistributedModel& model, Vec v, double gamma) {
  PetscReal largest_value = 0.0;
  Check(VecNorm(v, NORM_INFINITY, &largest_value));
  return internal::BackupRoundingBound(
      model.longest_row(), model.largest_reward(), largest_value, gamma);
}

void RecordIteration(const PlanningOptions& options, int iteration,
                     double change, Summary& summary) {
  summary.iterations = iteration;
  summary.last_change = change;
  summary.change_history.push_back(change);
  if (options.on_iteration) options.on_iteration(iteration, change);
}

// The summary's bounds and message, as FinishPlanning gives them, for the
// values and policy of `result`: a policy the planner kept (IPI's, certified
// with its values) is measured as it is; an empty one becomes the greedy
// policy of the values, ties to the lowest action.
void Finish(const DistributedModel& model, const PlanningOptions& options,
            const Stopwatch& stopwatch, const char* unit_noun,
            DistributedResult& result) {
  OwnedVec q = model.NewRowVector();
  Backups(model, result.values.get(), options.gamma, q.get());
  const bool kept = !result.local_policy.empty();
  if (!kept) result.local_policy.assign(model.states().size(), 0);
  const LocalScan scan =
      Scan(model, q.get(), result.values.get(),
           kept ? kInfinity : options.tie_tolerance, /*keep_current=*/kept,
           result.local_policy.data(), /*best=*/nullptr, /*chosen=*/nullptr);
  const double residual = GlobalMax(scan.residual);
  const double policy_residual = GlobalMax(scan.policy_residual);
  const double rho = Rounding(model, result.values.get(), options.gamma);
  internal::FinishSummary(
      options, PlanningAlgorithmName(options.algorithm), stopwatch, unit_noun,
      residual,
      [&](Summary& summary) {
        internal::SetCertifiedBounds(options.gamma, residual, policy_residual,
                                     rho, summary);
      },
      result.summary);
}

DistributedResult ValueIteration(const DistributedModel& model,
                                 const PlanningOptions& options,
                                 const std::function<void()>& options_read) {
  const Stopwatch stopwatch;
  const double gamma = options.gamma;
  DistributedResult result;
  result.values = model.NewStateVector();
  Check(VecSet(result.values.get(), 0.0));
  OwnedVec next = model.NewStateVector();
  OwnedVec q = model.NewRowVector();
  options_read();
  // ||V_k - V*|| after a sweep that changed V by `change` (planning.h).
  const auto sweep_bound = [&](double change) {
    return (gamma * change + Rounding(model, result.values.get(), gamma)) /
           (1.0 - gamma);
  };
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    Backups(model, result.values.get(), gamma, q.get());
    double local_change = 0.0;
    {
      const LocalArray best(next.get());
      local_change = Scan(model, q.get(), result.values.get(), 0.0,
                          /*keep_current=*/false, /*policy=*/nullptr,
                          best.data(), /*chosen=*/nullptr)
                         .residual;
    }
    std::swap(result.values, next);
    const double change = GlobalMax(local_change);
    RecordIteration(options, iteration, change, summary);
    if (!std::isfinite(change)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    // The rounding term needs a pass over v: only once the rest passes.
    if (options.epsilon > 0.0
            ? gamma * change / (1.0 - gamma) <= options.epsilon &&
                  sweep_bound(change) <= options.epsilon
            : change < options.tolerance) {
      summary.termination = Termination::kConverged;
      break;
    }
  }
  if (summary.iterations >= 1 && gamma < 1.0 &&
      summary.termination != Termination::kDiverged) {
    summary.value_error_bound = sweep_bound(summary.last_change);
  }
  Finish(model, options, stopwatch, "sweep", result);
  return result;
}

// One policy evaluation after another, each by the same KSP on the system
// (I - gamma P_pi) V = r_pi of the policy at hand.
class Evaluator {
 public:
  Evaluator(const DistributedModel& model, double gamma)
      : model_(model), gamma_(gamma) {
    Check(KSPCreate(PETSC_COMM_WORLD, ksp_.out()));
    Check(KSPSetType(ksp_.get(), KSPGMRES));
    // The true residual's norm, which the sup-norm test below can screen
    // with; PETSc's options may choose otherwise.
    Check(KSPSetNormType(ksp_.get(), KSP_NORM_UNPRECONDITIONED));
    Check(KSPSetTolerances(ksp_.get(), PETSC_DEFAULT, PETSC_DEFAULT,
                           PETSC_DEFAULT, kInexactMaxKrylovIterations));
    Check(KSPSetInitialGuessNonzero(ksp_.get(), PETSC_TRUE));
    // PETSc's default on several ranks, block Jacobi with ILU(0) in each
    // rank's diagonal block, also on one: its own default there, ILU of the
    // whole matrix, has no factorisation for an MPI matrix.
    PC preconditioner = nullptr;
    Check(KSPGetPC(ksp_.get(), &preconditioner));
    Check(PCSetType(preconditioner, PCBJACOBI));
    Check(KSPSetFromOptions(ksp_.get()));
    Check(KSPSetConvergenceTest(ksp_.get(), Converged, this, nullptr));
    rhs_ = model.NewStateVector();
    work_ = model.NewStateVector();
    residual_ = model.NewStateVector();
  }

  // Solves for the values of `policy` (this rank's actions) from `v`, which
  // receives them, until ||T_pi V - V||_inf <= target. Returns the KSP's
  // iterations.
  int Solve(const int* policy, double target, Vec v) {
    target_ = target;
    OwnedMat matrix = EvaluationMatrix(policy);
    Check(KSPSetOperators(ksp_.get(), matrix.get(), matrix.get()));
    Check(KSPSolve(ksp_.get(), rhs_.get(), v));
    PetscInt iterations = 0;
    Check(KSPGetIterationNumber(ksp_.get(), &iterations));
    return static_cast<int>(iterations);
  }

  std::string KspName() const {
    KSPType type = nullptr;
    Check(KSPGetType(ksp_.get(), &type));
    return type;
  }

 private:
  // I - gamma P_pi, the rows of pi's actions with the diagonal merged in, and
  // r_pi into rhs_.
  OwnedMat EvaluationMatrix(const int* policy) {
    const Mat transitions = model_.transitions();
    PetscInt first_row = 0;
    Check(MatGetOwnershipRange(transitions, &first_row, nullptr));
    const StateRange states = model_.states();
    const int A = model_.num_actions();
    std::vector<PetscInt> offsets = {0};
    std::vector<PetscInt> columns;
    std::vector<PetscScalar> entries;
    offsets.reserve(states.size() + 1);
    columns.reserve(states.size() * (model_.longest_row() + 1));
    entries.reserve(columns.capacity());
    const LocalValues rewards(model_.rewards());
    {
      const LocalArray rhs(rhs_.get());
      for (int64_t s = 0; s < states.size(); ++s) {
        const PetscInt row = first_row + s * A + policy[s];
        rhs.data()[s] = rewards.data()[s * A + policy[s]];
        PetscInt count = 0;
        const PetscInt* next = nullptr;
        const PetscScalar* probabilities = nullptr;
        Check(MatGetRow(transitions, row, &count, &next, &probabilities));
        const PetscInt diagonal = states.first + s;
        bool placed = false;
        for (PetscInt k = 0; k < count; ++k) {
          if (!placed && next[k] >= diagonal) {
            placed = true;
            columns.push_back(diagonal);
            entries.push_back(1.0);
          }
          if (next[k] == diagonal) {
            entries.back() -= gamma_ * probabilities[k];
          } else {
            columns.push_back(next[k]);
            entries.push_back(-gamma_ * probabilities[k]);
          }
        }
        if (!placed) {
          columns.push_back(diagonal);
          entries.push_back(1.0);
        }
        Check(MatRestoreRow(transitions, row, &count, &next, &probabilities));
        offsets.push_back(static_cast<PetscInt>(columns.size()));
      }
    }
    OwnedMat matrix;
    Check(MatCreateMPIAIJWithArrays(
        PETSC_COMM_WORLD, states.size(), states.size(), model_.num_states(),
        model_.num_states(), offsets.data(), columns.data(), entries.data(),
        matrix.out()));
    return matrix;
  }

  // Stops on the sup norm of the true residual b - A x = T_pi x - x, the
  // in-memory solver's rule. Building it costs a product; a 2-norm of the
  // true residual above sqrt(S) target rules the sup norm out without one.
  static PetscErrorCode Converged(KSP ksp, PetscInt, PetscReal norm,
                                  KSPConvergedReason* reason, void* context) {
    auto& self = *static_cast<Evaluator*>(context);
    *reason = KSP_CONVERGED_ITERATING;
    if (PetscIsInfOrNanReal(norm)) {
      *reason = KSP_DIVERGED_NANORINF;
      return 0;
    }
    KSPNormType type = KSP_NORM_NONE;
    PetscCall(KSPGetNormType(ksp, &type));
    if (type == KSP_NORM_UNPRECONDITIONED &&
        norm > std::sqrt(static_cast<double>(self.model_.num_states())) *
                   self.target_) {
      return 0;
    }
    Vec residual = nullptr;
    PetscCall(KSPBuildResidual(ksp, self.work_.get(), self.residual_.get(),
                               &residual));
    PetscReal sup = 0.0;
    PetscCall(VecNorm(residual, NORM_INFINITY, &sup));
    if (sup <= self.target_) *reason = KSP_CONVERGED_ATOL;
    return 0;
  }

  const DistributedModel& model_;
  const double gamma_;
  OwnedKsp ksp_;
  OwnedVec rhs_;
  OwnedVec work_;
  OwnedVec residual_;
  double target_ = 0.0;
};

// inexact_policy_iteration.h's algorithm, step for step, without its sparse
// LU rescue: an evaluation that overflows ends the run as diverged.
DistributedResult InexactPolicyIteration(
    const DistributedModel& model, const PlanningOptions& options,
    const std::function<void()>& options_read) {
  const Stopwatch stopwatch;
  const double gamma = options.gamma;
  const double threshold = options.epsilon > 0.0 && gamma < 1.0
                               ? options.epsilon * (1.0 - gamma)
                               : options.tolerance;
  const double margin =
      std::min(options.tie_tolerance, kInexactMarginFraction * threshold);
  std::vector<int> policy(model.states().size(), 0);
  DistributedResult result;
  result.values = model.NewStateVector();
  Vec v = result.values.get();
  Check(VecSet(v, 0.0));
  OwnedVec q = model.NewRowVector();
  Evaluator evaluator(model, gamma);
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  long long krylov_iterations = 0;
  bool options_checked = false;
  OwnedVec next = model.NewStateVector();
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    Backups(model, v, gamma, q.get());
    double local_residual = 0.0;
    {
      const LocalArray chosen(next.get());
      local_residual = Scan(model, q.get(), v, margin, /*keep_current=*/true,
                            policy.data(), /*best=*/nullptr, chosen.data())
                           .residual;
    }
    const double residual = GlobalMax(local_residual);
    RecordIteration(options, iteration, residual, summary);
    if (!std::isfinite(residual)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    const bool converged =
        options.epsilon > 0.0
            ? residual / (1.0 - gamma) <= options.epsilon &&
                  (residual + Rounding(model, v, gamma)) / (1.0 - gamma) <=
                      options.epsilon
            : residual < options.tolerance;
    if (converged) {
      summary.termination = Termination::kConverged;
      result.local_policy = policy;
      break;
    }
    // From T_pi V_k, as the in-memory solver starts.
    Check(VecCopy(next.get(), v));
    const double target =
        std::max(kInexactForcing * residual, kInexactFinalFraction * threshold);
    krylov_iterations += evaluator.Solve(policy.data(), target, v);
    if (!options_checked) {
      options_read();
      options_checked = true;
    }
  }
  if (!options_checked) options_read();
  PetscReal largest = 0.0;
  Check(VecNorm(v, NORM_INFINITY, &largest));
  if (summary.termination == Termination::kIterationLimit &&
      !std::isfinite(largest)) {
    summary.termination = Termination::kDiverged;
  }
  Finish(model, options, stopwatch, "improvement step", result);
  if (summary.answered()) {
    summary.message +=
        "; " + internal::Counted(krylov_iterations,
                                 evaluator.KspName() + " iteration");
  }
  return result;
}

}  // namespace

DistributedResult PlanDistributed(const DistributedModel& model,
                                  const PlanningOptions& options,
                                  const std::function<void()>& options_read) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  switch (options.algorithm) {
    case PlanningAlgorithm::kValueIteration:
      return ValueIteration(model, options, options_read);
    case PlanningAlgorithm::kInexactPolicyIteration:
      return InexactPolicyIteration(model, options, options_read);
    default:
      throw InvalidInput(std::string("--engine petsc does not run ") +
                         PlanningAlgorithmName(options.algorithm));
  }
}

std::vector<double> GatherValues(Vec values) {
  VecScatter scatter = nullptr;
  Vec whole = nullptr;
  Check(VecScatterCreateToZero(values, &scatter, &whole));
  Check(
      VecScatterBegin(scatter, values, whole, INSERT_VALUES, SCATTER_FORWARD));
  Check(VecScatterEnd(scatter, values, whole, INSERT_VALUES, SCATTER_FORWARD));
  PetscInt size = 0;
  Check(VecGetLocalSize(whole, &size));
  std::vector<double> gathered;
  {
    const LocalValues local(whole);
    gathered.assign(local.data(), local.data() + size);
  }
  Check(VecScatterDestroy(&scatter));
  Check(VecDestroy(&whole));
  return gathered;
}

std::vector<int> GatherPolicy(const std::vector<int>& local_policy) {
  int rank = 0;
  int ranks = 1;
  Check(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  Check(MPI_Comm_size(PETSC_COMM_WORLD, &ranks));
  const int count = static_cast<int>(local_policy.size());
  std::vector<int> counts(rank == 0 ? ranks : 0);
  Check(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0,
                   PETSC_COMM_WORLD));
  std::vector<int> displacements(counts.size(), 0);
  for (size_t r = 1; r < counts.size(); ++r) {
    displacements[r] = displacements[r - 1] + counts[r - 1];
  }
  std::vector<int> whole(rank == 0 ? displacements.back() + counts.back() : 0);
  Check(MPI_Gatherv(local_policy.data(), count, MPI_INT, whole.data(),
                    counts.data(), displacements.data(), MPI_INT, 0,
                    PETSC_COMM_WORLD));
  return whole;
}

}  // namespace bellman::petsc
