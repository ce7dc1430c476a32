#include "bellman/algorithms/evaluation_methods.h"

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

void Stage(const EvaluationInputs& inputs, const std::string& stage) {
  if (inputs.on_stage) inputs.on_stage(stage);
}

// The transitions the batch methods learn from: samples, or the model's
// expectation under the uniform nu.
TransitionTable BatchTransitions(const Mdp& mdp, const StochasticPolicy& pi,
                                 const EvaluationInputs& inputs) {
  if (inputs.expected) {
    Stage(inputs, "tabulating the model's transitions...");
    return ExpectedTransitions(mdp, pi, UniformOverNonTerminal(mdp));
  }
  Stage(inputs, "collecting samples...");
  const OnlineTdOptions& sampling = inputs.online;
  Rng rng(sampling.seed);
  const ReplayBuffer buffer =
      CollectSamples(mdp, pi, sampling.state_distribution, sampling.samples,
                     sampling.horizon, rng);
  return TabulateTransitions(buffer.transitions());
}

// What to choose instead of `failed`, whose LSTD matrix on `table` is
// singular: the richest polynomial whose design over the table's states has
// full column rank (not `failed` itself: full rank makes the matrix regular
// for almost every gamma, not all), else tabular, which always fits.
std::string FeaturesThatFit(const Mdp& mdp, const TransitionTable& table,
                            const FeatureSpec& failed) {
  const std::vector<int> states = SampledStates(table, mdp.num_states());
  const std::string where =
      "over the " +
      internal::Counted(static_cast<long long>(states.size()), "state") +
      " of these transitions";
  for (const RankedFeatures& candidate : RankCompactFeatures(mdp, states)) {
    if (candidate.rank.full() &&
        candidate.spec.ToString() != failed.ToString()) {
      return "choose " + candidate.spec.ToString() +
             ", the richest polynomial whose design has full rank " + where +
             ", or tabular";
    }
  }
  return std::string("choose tabular: no polynomial") +
         (mdp.grid() ? " has a design of full rank " + where
                     : " fits a model without a grid");
}

TdResult EvaluateExactly(const Mdp& mdp, const StochasticPolicy& pi,
                         const EvaluationInputs& inputs) {
  const EvaluationResult exact =
      EvaluatePolicyExact(mdp, pi, inputs.online.gamma);
  TdResult result;
  result.values = exact.values;
  result.summary = exact.summary;
  result.state_weights = UniformOverNonTerminal(mdp);
  return result;
}

TdResult EvaluateByOnlineTd(const Mdp& mdp, const StochasticPolicy& pi,
                            const EvaluationInputs& inputs) {
  Stage(inputs, "online TD...");
  return RunOnlineTd(mdp, pi, BuildValueFunction(inputs.features, mdp),
                     inputs.online);
}

TdResult EvaluateByFittedTd(const Mdp& mdp, const StochasticPolicy& pi,
                            const EvaluationInputs& inputs) {
  const AnyValueFunction f = BuildValueFunction(inputs.features, mdp);
  const TransitionTable table = BatchTransitions(mdp, pi, inputs);
  Stage(inputs, "fitted TD...");
  FittedTdOptions fitted = inputs.fitted;
  fitted.gamma = inputs.online.gamma;
  fitted.seed = inputs.online.seed;
  TdResult result = RunFittedTd(mdp, table, f, fitted);
  if (inputs.expected) result.samples = 0;
  return result;
}

TdResult EvaluateByLstd(const Mdp& mdp, const StochasticPolicy& pi,
                        const EvaluationInputs& inputs) {
  const AnyValueFunction f = BuildValueFunction(inputs.features, mdp);
  const TransitionTable table = BatchTransitions(mdp, pi, inputs);
  Stage(inputs, "solving LSTD...");
  LstdOptions lstd = inputs.lstd;
  lstd.gamma = inputs.online.gamma;
  TdResult result = RunLstd(mdp, table, std::get<LinearValueFunction>(f), lstd);
  if (result.summary.termination == Termination::kFailed) {
    result.summary.message +=
        "; " + FeaturesThatFit(mdp, table, inputs.features);
  }
  if (inputs.expected) result.samples = 0;
  return result;
}

const EvaluationMethod kMethods[] = {
    {.name = "exact",
     .description = "sparse LU of V^pi",
     .run = EvaluateExactly},
    {.name = "td",
     .description = "online TD(0), eq. 18-19",
     .run = EvaluateByOnlineTd,
     .uses_features = true,
     .draws_samples = true},
    {.name = "fitted-td",
     .description = "batch regression on a fixed buffer with Ceres, target "
                    "held per outer step",
     .run = EvaluateByFittedTd,
     .uses_features = true,
     .draws_samples = true,
     .takes_expected = true},
    {.name = "lstd",
     .description = "closed form, linear features",
     .run = EvaluateByLstd,
     .uses_features = true,
     .draws_samples = true,
     .takes_expected = true,
     .linear_features = true},
};

}  // namespace

std::span<const EvaluationMethod> EvaluationMethods() { return kMethods; }

std::vector<std::string> EvaluationMethodNames() {
  std::vector<std::string> names;
  for (const EvaluationMethod& method : kMethods) names.push_back(method.name);
  return names;
}

const EvaluationMethod& FindEvaluationMethod(std::string_view name) {
  for (const EvaluationMethod& method : kMethods) {
    if (name == method.name) return method;
  }
  throw InvalidInput(
      UnknownNameMessage("evaluation method", name, EvaluationMethodNames()));
}

TdResult RunEvaluation(const EvaluationMethod& method, const Mdp& mdp,
                       const StochasticPolicy& policy,
                       const EvaluationInputs& inputs) {
  if (method.linear_features && !inputs.features.linear()) {
    throw InvalidInput(std::string(method.name) +
                       " needs linear features, not '" +
                       inputs.features.ToString() + "'");
  }
  return method.run(mdp, policy, inputs);
}

}  // namespace bellman
