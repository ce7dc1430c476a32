#include "bellman/algorithms/learning/td.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <memory>
#include <tuple>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/sweeps.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr auto kStateDistributionNames = MakeNameTable<StateDistribution>(
    "state distribution", {{StateDistribution::kUniform, "uniform"},
                           {StateDistribution::kOnPolicy, "on-policy"},
                           {StateDistribution::kReplay, "replay"}});
constexpr auto kStepScheduleNames = MakeNameTable<StepSchedule>(
    "step schedule", {{StepSchedule::kConstant, "constant"},
                      {StepSchedule::kDecaying, "decaying"}});
constexpr auto kRegressionLossNames = MakeNameTable<RegressionLoss>(
    "loss", {{RegressionLoss::kSquared, "squared"},
             {RegressionLoss::kHuber, "huber"},
             {RegressionLoss::kSoftL1, "soft-l1"}});

bool GammaIsValid(double gamma, std::string* error) {
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    *error =
        "gamma must be in [0, 1) for TD, got " + internal::FormatNumber(gamma);
    return false;
  }
  return true;
}

bool PositiveFinite(double value, const char* name, std::string* error) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    *error = std::string(name) + " must be a number > 0, got " +
             internal::FormatNumber(value);
    return false;
  }
  return true;
}

void CheckFits(const Mdp& mdp, const AnyValueFunction& f) {
  const int states =
      std::visit([](const auto& function) { return function.num_states(); }, f);
  if (states != mdp.num_states()) {
    throw InvalidInput(internal::StrFormat(
        "the value function has features for %d states, the "
        "model has %d",
        states, mdp.num_states()));
  }
}

std::vector<int> NonTerminalStates(const Mdp& mdp) {
  std::vector<int> states;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!mdp.is_terminal(s)) states.push_back(s);
  }
  if (states.empty()) {
    throw InvalidInput("every state is terminal: there is nothing to evaluate");
  }
  return states;
}

std::vector<double> Frequencies(std::span<const Transition> transitions,
                                int num_states) {
  std::vector<double> nu(num_states, 0.0);
  for (const Transition& t : transitions) nu[t.state] += 1.0;
  for (double& weight : nu) weight /= static_cast<double>(transitions.size());
  return nu;
}

bool AllFinite(std::span<const double> values) {
  return std::all_of(values.begin(), values.end(),
                     [](double x) { return std::isfinite(x); });
}

// theta_{n+1} = theta_n - mu_n g_n for `updates` mini-batches from `draw`.
// Linear f: the gradient phi(s) does not depend on theta, so every TD error
// of the batch is taken at theta_n first and the batch is then applied term
// by term, O(nonzero features) per sample; a network needs the gradient
// buffer. Returns the updates made: fewer than `updates` when theta stopped
// being finite, which a step size too large does within a few updates.
// theta is checked where progress is reported and at the end, not per
// sample: a parameter that overflows stays infinite or NaN under further
// updates, so the check can wait.
template <DifferentiableValueFunction F, typename Draw>
int64_t OnlineUpdates(const F& f, const OnlineTdOptions& options,
                      int64_t updates, Draw&& draw,
                      std::vector<double>& theta) {
  const int B = options.batch_size;
  std::vector<Transition> batch(B);
  std::vector<double> delta(B);
  std::vector<double> gradient(F::kGradientDependsOnParameters ? theta.size()
                                                               : 0);
  const double inverse_decay = 1.0 / options.decay_updates;
  const bool constant = options.schedule == StepSchedule::kConstant;
  const bool reports = static_cast<bool>(options.on_progress);
  const int64_t report_every = std::max<int64_t>(1, kOnlineProgressSamples / B);
  for (int64_t n = 0; n < updates; ++n) {
    if (n > 0 && n % report_every == 0) {
      if (!AllFinite(theta)) return n;
      if (reports) options.on_progress(n * B);
    }
    const double mu = constant
                          ? options.step_size
                          : options.step_size /
                                (1.0 + static_cast<double>(n) * inverse_decay);
    for (int i = 0; i < B; ++i) {
      Transition& t = batch[i];
      draw(t);
      const double next = t.done ? 0.0 : f.Value(t.next_state, theta);
      delta[i] = f.Value(t.state, theta) - t.reward - options.gamma * next;
    }
    if constexpr (F::kGradientDependsOnParameters) {
      std::fill(gradient.begin(), gradient.end(), 0.0);
      for (int i = 0; i < B; ++i) {
        f.AccumulateGradient(batch[i].state, theta, delta[i], gradient);
      }
      const double scale = mu / B;
      for (size_t j = 0; j < theta.size(); ++j) theta[j] -= scale * gradient[j];
    } else {
      const double scale = -mu / B;
      for (int i = 0; i < B; ++i) {
        f.AccumulateGradient(batch[i].state, theta, scale * delta[i], theta);
      }
    }
  }
  if (reports) options.on_progress(updates * B);
  return updates;
}

TdResult FinishOnline(const Mdp& mdp, const AnyValueFunction& f,
                      std::vector<double> theta, std::vector<double> nu,
                      int64_t updates, const OnlineTdOptions& options,
                      const char* algorithm, const Stopwatch& stopwatch) {
  TdResult result;
  result.values = ValuesOf(f, mdp, theta);
  result.parameters = std::move(theta);
  result.state_weights = std::move(nu);
  result.samples = updates * options.batch_size;
  Summary& summary = result.summary;
  summary.algorithm = algorithm;
  summary.iterations = static_cast<int>(std::min<int64_t>(updates, INT32_MAX));
  summary.seconds = stopwatch.Seconds();
  // A network's tanh can map infinite weights to finite values, so both are
  // checked.
  if (!AllFinite(result.parameters) || !AllFinite(result.values)) {
    summary.termination = Termination::kDiverged;
    summary.message = DivergedMessage(
        "values", internal::Counted(updates, "update"), "lower the step size");
    return result;
  }
  summary.termination = Termination::kConverged;
  summary.message = internal::StrFormat(
      "%s of %s (nu %s, step %s %s)",
      internal::Counted(updates, "update").c_str(),
      internal::Counted(options.batch_size, "sample").c_str(),
      StateDistributionName(options.state_distribution),
      StepScheduleName(options.schedule),
      internal::FormatNumber(options.step_size).c_str());
  return result;
}

void CheckOnline(const Mdp& mdp, const AnyValueFunction& f,
                 const OnlineTdOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckFits(mdp, f);
  CheckValueRange(mdp, options.gamma);
}

TdResult OnlineTdFromBuffer(const Mdp& mdp, const ReplayBuffer& buffer,
                            const AnyValueFunction& f,
                            const OnlineTdOptions& options,
                            const Stopwatch& stopwatch) {
  Rng rng(options.seed);
  std::vector<double> theta = InitialParameters(f, options.seed);
  const int64_t updates = std::visit(
      [&](const auto& function) {
        return OnlineUpdates(
            function, options, options.samples / options.batch_size,
            [&](Transition& t) { t = buffer.Sample(rng); }, theta);
      },
      f);
  return FinishOnline(mdp, f, std::move(theta),
                      Frequencies(buffer.transitions(), mdp.num_states()),
                      updates, options, "online-td", stopwatch);
}

// Ceres's loss for `loss` (nullptr: the squared loss), owned by the caller.
std::unique_ptr<ceres::LossFunction> MakeLoss(RegressionLoss loss,
                                              double scale) {
  switch (loss) {
    case RegressionLoss::kSquared:
      return nullptr;
    case RegressionLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RegressionLoss::kSoftL1:
      return std::make_unique<ceres::SoftLOneLoss>(scale);
  }
  return nullptr;
}

// e = phi(s)' theta - y with one size-1 parameter block per nonzero feature of
// s, so Ceres sees the sparsity of Phi (a tabular problem's Jacobian has one
// entry per row).
class LinearResidual final : public ceres::CostFunction {
 public:
  LinearResidual(const FeatureMatrix& phi, int s, const double* target)
      : phi_(phi), s_(s), target_(target) {
    set_num_residuals(1);
    for (int32_t k = phi.row_begin(s); k < phi.row_end(s); ++k) {
      mutable_parameter_block_sizes()->push_back(1);
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double value = 0.0;
    const int32_t begin = phi_.row_begin(s_);
    for (int32_t k = begin; k < phi_.row_end(s_); ++k) {
      value += phi_.value(k) * parameters[k - begin][0];
    }
    residuals[0] = value - *target_;
    if (jacobians != nullptr) {
      for (int32_t k = begin; k < phi_.row_end(s_); ++k) {
        if (jacobians[k - begin] != nullptr) {
          jacobians[k - begin][0] = phi_.value(k);
        }
      }
    }
    return std::isfinite(residuals[0]);
  }

 private:
  const FeatureMatrix& phi_;
  int s_;
  const double* target_;
};

// e = f(s; theta) - y for a network: one parameter block, a dense row.
class NeuralResidual final : public ceres::CostFunction {
 public:
  NeuralResidual(const NeuralValueFunction& f, int s, const double* target)
      : f_(f), s_(s), target_(target) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(f.num_parameters());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::span<const double> theta(parameters[0], f_.num_parameters());
    residuals[0] = f_.Value(s_, theta) - *target_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      const std::span<double> row(jacobians[0], f_.num_parameters());
      std::fill(row.begin(), row.end(), 0.0);
      f_.AccumulateGradient(s_, theta, 1.0, row);
    }
    return std::isfinite(residuals[0]);
  }

 private:
  const NeuralValueFunction& f_;
  int s_;
  const double* target_;
};

constexpr int kStallSteps = 50;

// Ceres sums squared TD errors, so fitted TD keeps values below
// kLargestValue / this, about 1e153: an error of twice that still squares to
// a finite cost.
constexpr double kSquaredErrorHeadroom = 1e154;

// The regression of every outer step: one residual block per item, weighted
// by its share of the buffer through a ScaledLoss, so the objective is the
// mean of rho over the buffer. An item is one distinct transition, except for
// the squared loss, where all transitions from a state s make one item with
// the mean target: sum_i w_i (f(s) - y_i)^2 = W_s (f(s) - ybar_s)^2 + a term
// without theta. That is the same argmin with a cost that does not carry the
// targets' own variance, which matters because Ceres accepts a step by its
// cost decrease: steps below eps * cost are noise, which caps the gradient it
// can reach near sqrt(eps * cost). The targets are read through pointers and
// rewritten between solves.
struct FittedProblem {
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<int> item_of_entry;
  std::vector<int> item_states;
  std::vector<double> item_weights;  // sum of w_i / W over the item
  std::vector<double> targets;       // one per item
  std::unique_ptr<ceres::Problem> problem;
};

void GroupIntoItems(const TransitionTable& table, bool by_state, int num_states,
                    FittedProblem& fitted) {
  std::vector<int> item_of_state(num_states, -1);
  for (const WeightedTransition& entry : table.entries) {
    int item = by_state ? item_of_state[entry.state] : -1;
    if (item < 0) {
      item = static_cast<int>(fitted.item_states.size());
      fitted.item_states.push_back(entry.state);
      fitted.item_weights.push_back(0.0);
      if (by_state) item_of_state[entry.state] = item;
    }
    fitted.item_of_entry.push_back(item);
    fitted.item_weights[item] += entry.weight / table.total_weight;
  }
  fitted.targets.assign(fitted.item_states.size(), 0.0);
}

template <DifferentiableValueFunction F>
void AddResiduals(const F& f, std::vector<double>& theta,
                  FittedProblem& fitted) {
  for (size_t item = 0; item < fitted.item_states.size(); ++item) {
    const int s = fitted.item_states[item];
    auto* scaled =
        new ceres::ScaledLoss(fitted.loss.get(), fitted.item_weights[item],
                              ceres::DO_NOT_TAKE_OWNERSHIP);
    if constexpr (F::kGradientDependsOnParameters) {
      fitted.problem->AddResidualBlock(
          new NeuralResidual(f, s, &fitted.targets[item]), scaled,
          theta.data());
    } else {
      const FeatureMatrix& phi = f.features();
      std::vector<double*> blocks;
      for (int32_t k = phi.row_begin(s); k < phi.row_end(s); ++k) {
        blocks.push_back(&theta[phi.column(k)]);
      }
      // A state without features has a constant residual: nothing to fit.
      if (blocks.empty()) {
        delete scaled;
        continue;
      }
      fitted.problem->AddResidualBlock(
          new LinearResidual(phi, s, &fitted.targets[item]), scaled, blocks);
    }
  }
}

// y_i = r_i + gamma (1 - done_i) f(s'_i; theta) into the items' (mean)
// targets, and the projected Bellman residual at theta against them, summed
// over the distinct transitions as it is defined.
template <DifferentiableValueFunction F>
double UpdateTargetsAndResidual(const F& f, const TransitionTable& table,
                                const std::vector<double>& theta, double gamma,
                                FittedProblem& fitted,
                                std::vector<double>& gradient) {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  std::fill(fitted.targets.begin(), fitted.targets.end(), 0.0);
  for (size_t u = 0; u < table.entries.size(); ++u) {
    const WeightedTransition& entry = table.entries[u];
    const double w = entry.weight / table.total_weight;
    const double target =
        entry.reward +
        (entry.done ? 0.0 : gamma * f.Value(entry.next_state, theta));
    const int item = fitted.item_of_entry[u];
    fitted.targets[item] += w / fitted.item_weights[item] * target;
    const double e = f.Value(entry.state, theta) - target;
    double rho[3] = {e * e, 1.0, 0.0};
    if (fitted.loss != nullptr) fitted.loss->Evaluate(e * e, rho);
    f.AccumulateGradient(entry.state, theta, w * rho[1] * e, gradient);
  }
  double largest = 0.0;
  for (const double g : gradient)
    largest = internal::MaxKeepingNaN(largest, std::abs(g));
  return largest;
}

template <DifferentiableValueFunction F>
void FitByCeres(const F& f, const TransitionTable& table,
                const FittedTdOptions& options, std::vector<double>& theta,
                TdResult& result) {
  FittedProblem fitted;
  fitted.loss = MakeLoss(options.loss, options.loss_scale);
  GroupIntoItems(table, options.loss == RegressionLoss::kSquared,
                 f.num_states(), fitted);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  fitted.problem = std::make_unique<ceres::Problem>(problem_options);
  AddResiduals(f, theta, fitted);

  ceres::Solver::Options solver;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = f.num_parameters() <= kDenseParameterLimit
                                  ? ceres::DENSE_QR
                                  : ceres::SPARSE_NORMAL_CHOLESKY;
  solver.function_tolerance = kCeresFunctionTolerance;
  solver.gradient_tolerance = kCeresGradientTolerance;
  solver.parameter_tolerance = kCeresParameterTolerance;
  solver.max_num_iterations = options.max_inner_iterations;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;

  Summary& summary = result.summary;
  std::vector<double> gradient(theta.size());
  for (int k = 0;; ++k) {
    const double residual = UpdateTargetsAndResidual(
        f, table, theta, options.gamma, fitted, gradient);
    result.residual_history.push_back(residual);
    if (options.on_progress) options.on_progress(k, residual);
    summary.iterations = k;
    summary.last_change = residual;
    // A network can leave the range of a double between outer steps while
    // Ceres still calls its answer usable.
    if (!std::isfinite(residual)) {
      summary.termination = Termination::kDiverged;
      summary.message = DivergedMessage("projected Bellman residuals",
                                        internal::Counted(k, "outer step"),
                                        "use other features");
      return;
    }
    if (residual < options.tolerance) {
      summary.termination = Termination::kConverged;
      summary.message = internal::StrFormat(
          "converged in %s (%s): projected Bellman residual %.3g < %s",
          internal::Counted(k, "outer step").c_str(),
          internal::Counted(result.inner_iterations, "Ceres iteration").c_str(),
          residual, internal::FormatNumber(options.tolerance).c_str());
      return;
    }
    // The residual shrinks by about gamma per outer step; when it has not
    // shrunk in kStallSteps steps, more steps only repeat themselves.
    if (k >= kStallSteps &&
        residual >= result.residual_history[k - kStallSteps]) {
      summary.termination = Termination::kIterationLimit;
      summary.message = internal::StrFormat(
          "stalled after %s at projected Bellman residual %.3g, "
          "above the tolerance %s: the outer steps no longer reduce it (the "
          "rounding of Ceres's cost, or a network's oscillation)",
          internal::Counted(k, "outer step").c_str(), residual,
          internal::FormatNumber(options.tolerance).c_str());
      return;
    }
    if (k == options.max_outer_iterations) {
      summary.termination = Termination::kIterationLimit;
      summary.message = internal::StrFormat(
          "stopped after %s: projected Bellman residual %.3g, "
          "tolerance %s",
          internal::Counted(k, "outer step").c_str(), residual,
          internal::FormatNumber(options.tolerance).c_str());
      return;
    }
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver, fitted.problem.get(), &ceres_summary);
    result.inner_iterations +=
        static_cast<int>(ceres_summary.iterations.size());
    if (!ceres_summary.IsSolutionUsable()) {
      summary.termination = Termination::kFailed;
      summary.message =
          internal::StrFormat("Ceres failed in outer step %d: %s", k + 1,
                              ceres_summary.BriefReport().c_str());
      return;
    }
  }
}

// The rows of a linear f that some s of the table touches, numbered 0..m-1;
// -1 for the others.
std::vector<int> ActiveFeatures(const FeatureMatrix& phi,
                                const TransitionTable& table, int* count) {
  std::vector<int> index(phi.num_features(), -1);
  *count = 0;
  for (const WeightedTransition& entry : table.entries) {
    for (int32_t k = phi.row_begin(entry.state); k < phi.row_end(entry.state);
         ++k) {
      if (index[phi.column(k)] < 0) index[phi.column(k)] = (*count)++;
    }
  }
  return index;
}

// Calls add(i, j, value) for every term of the m x m matrix A / W (active
// indices) and add_b(i, value) for b / W.
template <typename AddA, typename AddB>
void AccumulateLstd(const FeatureMatrix& phi, const TransitionTable& table,
                    const std::vector<int>& index, double gamma, AddA add_a,
                    AddB add_b) {
  for (const WeightedTransition& entry : table.entries) {
    const double w = entry.weight / table.total_weight;
    for (int32_t k = phi.row_begin(entry.state); k < phi.row_end(entry.state);
         ++k) {
      const int i = index[phi.column(k)];
      const double wphi = w * phi.value(k);
      add_b(i, wphi * entry.reward);
      for (int32_t l = phi.row_begin(entry.state); l < phi.row_end(entry.state);
           ++l) {
        add_a(i, index[phi.column(l)], wphi * phi.value(l));
      }
      if (entry.done) continue;
      // A feature of s' that no s touches has theta = 0: its term vanishes.
      for (int32_t l = phi.row_begin(entry.next_state);
           l < phi.row_end(entry.next_state); ++l) {
        const int j = index[phi.column(l)];
        if (j >= 0) add_a(i, j, -gamma * wphi * phi.value(l));
      }
    }
  }
}

// Solves the active system; false when A (+ ridge) is singular.
bool SolveLstd(const FeatureMatrix& phi, const TransitionTable& table,
               const std::vector<int>& index, int m, const LstdOptions& options,
               Eigen::VectorXd* x) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  const auto add_b = [&](int i, double value) { b[i] += value; };
  if (m <= kDenseParameterLimit) {
    Eigen::MatrixXd a = options.ridge * Eigen::MatrixXd::Identity(m, m);
    AccumulateLstd(
        phi, table, index, options.gamma,
        [&](int i, int j, double value) { a(i, j) += value; }, add_b);
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() < m) return false;
    *x = qr.solve(b);
    // A matrix of full numerical rank can still be too ill-conditioned for
    // its solution to fit a double.
    return x->allFinite();
  }
  std::vector<Eigen::Triplet<double, int>> triplets;
  for (int i = 0; i < m; ++i) triplets.emplace_back(i, i, options.ridge);
  AccumulateLstd(
      phi, table, index, options.gamma,
      [&](int i, int j, double value) { triplets.emplace_back(i, j, value); },
      add_b);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> a(m, m);
  a.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double, Eigen::ColMajor, int>,
                  Eigen::COLAMDOrdering<int>>
      lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success) return false;
  *x = lu.solve(b);
  return lu.info() == Eigen::Success && x->allFinite();
}

}  // namespace

const char* StateDistributionName(StateDistribution nu) {
  return kStateDistributionNames.Name(nu);
}
std::vector<std::string> StateDistributionNames() {
  return kStateDistributionNames.Names();
}
StateDistribution ParseStateDistribution(const std::string& name) {
  return kStateDistributionNames.Parse(name);
}

const char* StepScheduleName(StepSchedule schedule) {
  return kStepScheduleNames.Name(schedule);
}
std::vector<std::string> StepScheduleNames() {
  return kStepScheduleNames.Names();
}
StepSchedule ParseStepSchedule(const std::string& name) {
  return kStepScheduleNames.Parse(name);
}

const char* RegressionLossName(RegressionLoss loss) {
  return kRegressionLossNames.Name(loss);
}
std::vector<std::string> RegressionLossNames() {
  return kRegressionLossNames.Names();
}
RegressionLoss ParseRegressionLoss(const std::string& name) {
  return kRegressionLossNames.Parse(name);
}

bool OnlineTdOptions::IsValid(std::string* error) const {
  if (!GammaIsValid(gamma, error)) return false;
  if (samples <= 0 || samples > kMaxSamples) {
    *error = internal::StrFormat(
        "the number of samples must be in 1..%lld, got %lld",
        static_cast<long long>(kMaxSamples), static_cast<long long>(samples));
    return false;
  }
  if (batch_size <= 0 || batch_size > samples) {
    *error = internal::StrFormat(
        "the batch size must be in 1..samples (%lld), got %d",
        static_cast<long long>(samples), batch_size);
    return false;
  }
  if (!PositiveFinite(step_size, "the step size", error)) return false;
  if (!PositiveFinite(decay_updates, "the step decay n0", error)) return false;
  if (horizon <= 0) {
    *error = internal::StrFormat("the horizon must be > 0, got %d", horizon);
    return false;
  }
  if (buffer_size < 0 || buffer_size > kMaxSamples) {
    *error = internal::StrFormat("the buffer size must be in 0..%lld, got %lld",
                                 static_cast<long long>(kMaxSamples),
                                 static_cast<long long>(buffer_size));
    return false;
  }
  return true;
}

bool FittedTdOptions::IsValid(std::string* error) const {
  if (!GammaIsValid(gamma, error)) return false;
  if (!PositiveFinite(loss_scale, "the loss scale", error)) return false;
  if (!PositiveFinite(tolerance, "the tolerance", error)) return false;
  if (max_outer_iterations < 1 || max_inner_iterations < 1) {
    *error = internal::StrFormat(
        "fitted TD needs at least one outer and one inner iteration, got %d "
        "and %d",
        max_outer_iterations, max_inner_iterations);
    return false;
  }
  if (num_threads < 1) {
    *error = internal::StrFormat("the number of threads must be >= 1, got %d",
                                 num_threads);
    return false;
  }
  return true;
}

bool LstdOptions::IsValid(std::string* error) const {
  if (!GammaIsValid(gamma, error)) return false;
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) {
    *error =
        "the ridge must be a number >= 0, got " + internal::FormatNumber(ridge);
    return false;
  }
  return true;
}

TransitionTable TabulateTransitions(std::span<const Transition> transitions) {
  std::vector<WeightedTransition> sorted;
  sorted.reserve(transitions.size());
  for (const Transition& t : transitions) {
    sorted.push_back({t.state, t.next_state, t.reward, t.done, 1.0});
  }
  const auto key = [](const WeightedTransition& t) {
    return std::tie(t.state, t.next_state, t.reward, t.done);
  };
  std::sort(sorted.begin(), sorted.end(),
            [&](const auto& x, const auto& y) { return key(x) < key(y); });
  TransitionTable table;
  for (const WeightedTransition& t : sorted) {
    if (!table.entries.empty() && key(table.entries.back()) == key(t)) {
      table.entries.back().weight += 1.0;
    } else {
      table.entries.push_back(t);
    }
  }
  table.total_weight = static_cast<double>(transitions.size());
  return table;
}

TransitionTable ExpectedTransitions(const Mdp& mdp,
                                    const StochasticPolicy& policy,
                                    std::span<const double> nu) {
  policy.Validate(mdp);
  if (nu.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(internal::StrFormat("nu has %zu weights for %d states",
                                           nu.size(), mdp.num_states()));
  }
  const internal::CsrView model(mdp);
  const EntryRewards rewards = mdp.rewards();
  TransitionTable table;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s) || !(nu[s] > 0.0)) continue;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const double weight = nu[s] * policy.probability(s, a);
      if (weight == 0.0) continue;
      const int64_t row = model.row(s, a);
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        const int next = model.next_states[k];
        table.entries.push_back({s, next, rewards[k], mdp.is_terminal(next),
                                 weight * model.probabilities[k]});
        table.total_weight += table.entries.back().weight;
      }
    }
  }
  if (table.entries.empty()) {
    throw InvalidInput("nu puts no weight on a non-terminal state");
  }
  return table;
}

ReplayBuffer CollectSamples(const Mdp& mdp, const StochasticPolicy& policy,
                            StateDistribution nu, int64_t count, int horizon,
                            Rng& rng) {
  if (count <= 0 || count > kMaxSamples) {
    throw InvalidInput(internal::StrFormat(
        "the number of samples must be in 1..%lld, "
        "got %lld",
        static_cast<long long>(kMaxSamples), static_cast<long long>(count)));
  }
  policy.Validate(mdp);
  ReplayBuffer buffer(static_cast<size_t>(count));
  if (nu != StateDistribution::kUniform) {
    CollectTransitions(mdp, policy, count, horizon, rng, &buffer);
    return buffer;
  }
  if (horizon <= 0) {
    throw InvalidInput(
        internal::StrFormat("the horizon must be > 0, got %d", horizon));
  }
  const std::vector<int> states = NonTerminalStates(mdp);
  for (int64_t n = 0; n < count; ++n) {
    const int s = states[UniformIndex(rng, states.size())];
    const int a = policy.Sample(s, rng);
    const Outcome outcome = mdp.Step(s, a, rng);
    buffer.Add({s, a, outcome.reward, outcome.next_state, outcome.done});
  }
  return buffer;
}

std::vector<double> UniformOverNonTerminal(const Mdp& mdp) {
  const std::vector<int> states = NonTerminalStates(mdp);
  std::vector<double> nu(mdp.num_states(), 0.0);
  for (const int s : states) nu[s] = 1.0 / static_cast<double>(states.size());
  return nu;
}

std::vector<double> StateFrequencies(const TransitionTable& table,
                                     int num_states) {
  std::vector<double> nu(num_states, 0.0);
  for (const WeightedTransition& entry : table.entries) {
    nu[entry.state] += entry.weight / table.total_weight;
  }
  return nu;
}

std::vector<int> SampledStates(const TransitionTable& table, int num_states) {
  std::vector<uint8_t> sampled(num_states, 0);
  for (const WeightedTransition& entry : table.entries) {
    sampled[entry.state] = 1;
  }
  std::vector<int> states;
  for (int s = 0; s < num_states; ++s) {
    if (sampled[s]) states.push_back(s);
  }
  return states;
}

TdResult RunOnlineTd(const Mdp& mdp, const StochasticPolicy& policy,
                     const AnyValueFunction& f,
                     const OnlineTdOptions& options) {
  CheckOnline(mdp, f, options);
  policy.Validate(mdp);
  const Stopwatch stopwatch;
  if (options.state_distribution == StateDistribution::kReplay) {
    Rng rng(options.seed);
    const int64_t size =
        options.buffer_size > 0 ? options.buffer_size : options.samples;
    const ReplayBuffer buffer = CollectSamples(
        mdp, policy, StateDistribution::kReplay, size, options.horizon, rng);
    // The sampling stream continues from a seed of its own, so that the
    // buffer and the draws from it do not share one.
    OnlineTdOptions draws = options;
    draws.seed = rng();
    return OnlineTdFromBuffer(mdp, buffer, f, draws, stopwatch);
  }
  Rng rng(options.seed);
  std::vector<double> theta = InitialParameters(f, options.seed);
  const int64_t planned = options.samples / options.batch_size;
  int64_t updates = 0;
  std::vector<double> nu;
  if (options.state_distribution == StateDistribution::kUniform) {
    const std::vector<int> states = NonTerminalStates(mdp);
    updates = std::visit(
        [&](const auto& function) {
          return OnlineUpdates(
              function, options, planned,
              [&](Transition& t) {
                const int s = states[UniformIndex(rng, states.size())];
                const Outcome outcome = mdp.Step(s, policy.Sample(s, rng), rng);
                t.state = s;
                t.reward = outcome.reward;
                t.next_state = outcome.next_state;
                t.done = outcome.done;
              },
              theta);
        },
        f);
    nu = UniformOverNonTerminal(mdp);
  } else {
    const ReplayBuffer stream =
        CollectSamples(mdp, policy, StateDistribution::kOnPolicy,
                       planned * options.batch_size, options.horizon, rng);
    int64_t next = 0;
    updates = std::visit(
        [&](const auto& function) {
          return OnlineUpdates(
              function, options, planned,
              [&](Transition& t) { t = stream[next++]; }, theta);
        },
        f);
    nu = Frequencies(stream.transitions(), mdp.num_states());
  }
  return FinishOnline(mdp, f, std::move(theta), std::move(nu), updates, options,
                      "online-td", stopwatch);
}

TdResult RunOnlineTdOnBuffer(const Mdp& mdp, const ReplayBuffer& buffer,
                             const AnyValueFunction& f,
                             const OnlineTdOptions& options) {
  CheckOnline(mdp, f, options);
  if (buffer.empty()) throw InvalidInput("online TD: the buffer is empty");
  return OnlineTdFromBuffer(mdp, buffer, f, options, Stopwatch());
}

TdResult RunFittedTd(const Mdp& mdp, const TransitionTable& table,
                     const AnyValueFunction& f,
                     const FittedTdOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckFits(mdp, f);
  CheckValueRange(mdp, options.gamma, kEndlessHorizon, kSquaredErrorHeadroom);
  if (table.entries.empty()) throw InvalidInput("fitted TD: no transitions");
  // Ceres logs a failed evaluation to stderr through glog; the failure is
  // reported in the Summary instead, so only fatal messages stay on.
  FLAGS_minloglevel = google::GLOG_FATAL;
  const Stopwatch stopwatch;
  TdResult result;
  result.summary.algorithm = "fitted-td";
  std::vector<double> theta = InitialParameters(f, options.seed);
  std::visit(
      [&](const auto& function) {
        FitByCeres(function, table, options, theta, result);
      },
      f);
  result.values = ValuesOf(f, mdp, theta);
  result.parameters = std::move(theta);
  result.state_weights = StateFrequencies(table, mdp.num_states());
  result.samples = static_cast<int64_t>(table.total_weight);
  result.summary.seconds = stopwatch.Seconds();
  if (result.summary.answered() && !AllFinite(result.values)) {
    result.summary.termination = Termination::kDiverged;
    result.summary.message = DivergedMessage(
        "values", internal::Counted(result.summary.iterations, "outer step"),
        "use other features");
  }
  return result;
}

TdResult RunLstd(const Mdp& mdp, const TransitionTable& table,
                 const LinearValueFunction& f, const LstdOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckFits(mdp, f);
  CheckValueRange(mdp, options.gamma);
  if (table.entries.empty()) throw InvalidInput("LSTD: no transitions");
  const Stopwatch stopwatch;
  const FeatureMatrix& phi = f.features();
  int m = 0;
  const std::vector<int> index = ActiveFeatures(phi, table, &m);
  TdResult result;
  Summary& summary = result.summary;
  summary.algorithm = "lstd";
  summary.iterations = 1;
  result.state_weights = StateFrequencies(table, mdp.num_states());
  result.samples = static_cast<int64_t>(table.total_weight);
  Eigen::VectorXd x;
  if (!SolveLstd(phi, table, index, m, options, &x)) {
    summary.termination = Termination::kFailed;
    summary.message = internal::StrFormat(
        "the LSTD matrix of %d features over %zu distinct transitions is "
        "singular (too few distinct states for the features: more samples, "
        "other features or a ridge)",
        m, table.entries.size());
    summary.seconds = stopwatch.Seconds();
    return result;
  }
  result.parameters.assign(phi.num_features(), 0.0);
  for (int j = 0; j < phi.num_features(); ++j) {
    if (index[j] >= 0) result.parameters[j] = x[index[j]];
  }
  result.values = ValuesOf(f, mdp, result.parameters);
  if (!AllFinite(result.values)) {
    summary.termination = Termination::kDiverged;
    summary.message = DivergedMessage(
        "values", "the solve of A theta = b",
        "the features make values beyond a double: use other features or a "
        "ridge");
    summary.seconds = stopwatch.Seconds();
    return result;
  }
  summary.termination = Termination::kConverged;
  summary.message = internal::StrFormat(
      "solved A theta = b for %d of %d features over %zu distinct "
      "transitions",
      m, phi.num_features(), table.entries.size());
  summary.seconds = stopwatch.Seconds();
  return result;
}

std::vector<double> ApplyPolicyOperator(const Mdp& mdp,
                                        const StochasticPolicy& policy,
                                        std::span<const double> values,
                                        double gamma, int threads) {
  std::vector<double> backed_up(mdp.num_states(), 0.0);
  // A policy's rows are one row-major array.
  internal::StochasticPolicySweep(internal::CsrView(mdp), policy.row(0).data(),
                                  values.data(), gamma, threads,
                                  backed_up.data());
  return backed_up;
}

std::vector<double> ExactTdGradient(const Mdp& mdp,
                                    const StochasticPolicy& policy,
                                    const AnyValueFunction& f,
                                    std::span<const double> theta,
                                    std::span<const double> nu, double gamma) {
  CheckFits(mdp, f);
  const std::vector<double> values = ValuesOf(f, mdp, theta);
  const std::vector<double> targets =
      ApplyPolicyOperator(mdp, policy, values, gamma);
  return std::visit(
      [&](const auto& function) {
        std::vector<double> gradient(function.num_parameters(), 0.0);
        for (int s = 0; s < mdp.num_states(); ++s) {
          if (mdp.is_terminal(s) || nu[s] == 0.0) continue;
          function.AccumulateGradient(
              s, theta, 2.0 * nu[s] * (values[s] - targets[s]), gradient);
        }
        return gradient;
      },
      f);
}

PredictionAssessment AssessPrediction(const Mdp& mdp,
                                      const StochasticPolicy& policy,
                                      std::span<const double> values,
                                      std::span<const double> nu, double gamma,
                                      int threads) {
  if (values.size() != static_cast<size_t>(mdp.num_states()) ||
      nu.size() != values.size()) {
    throw InvalidInput(internal::StrFormat(
        "assessment: %zu values and %zu weights for %d states", values.size(),
        nu.size(), mdp.num_states()));
  }
  const EvaluationResult exact = EvaluatePolicyExact(mdp, policy, gamma);
  PredictionAssessment assessment;
  assessment.exact_values = exact.values;
  const std::vector<double> backed_up =
      ApplyPolicyOperator(mdp, policy, values, gamma, threads);
  for (int s = 0; s < mdp.num_states(); ++s) {
    const double error = std::abs(values[s] - exact.values[s]);
    assessment.sup_error = internal::MaxKeepingNaN(assessment.sup_error, error);
    assessment.nu_weighted_error += nu[s] * error;
    assessment.bellman_error = internal::MaxKeepingNaN(
        assessment.bellman_error, std::abs(values[s] - backed_up[s]));
  }
  assessment.bound = assessment.bellman_error / (1.0 - gamma);
  const double slack = exact.summary.bellman_residual / (1.0 - gamma) +
                       1e-12 * (1.0 + assessment.bound);
  // An infinite bound (c / (1 - gamma) beyond a double) holds trivially and
  // says nothing, so it is not called holding; NaN errors fail the <= too.
  assessment.bound_checked = std::isfinite(assessment.bound + slack);
  assessment.bound_holds = assessment.bound_checked &&
                           assessment.sup_error <= assessment.bound + slack;
  return assessment;
}

}  // namespace bellman
