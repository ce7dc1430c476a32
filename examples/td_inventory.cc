// TD policy evaluation on the inventory world of inventory.h: the value of a
// reorder rule fitted from sampled days, by fitted TD (Ceres) and by LSTD, with
// tabular features. Exits 1 unless the two agree within what fitted TD's
// stopping rule allows (both have the same fixed point on the same samples)
// and the fitted values obey the bound the Bellman error puts on their
// distance to the exact V^pi.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "bellman/bellman.h"
#include "inventory.h"

namespace {

// Order up to `level` items when fewer than `reorder_point` are left.
bellman::DeterministicPolicy ReorderRule(const bellman::Mdp& mdp,
                                         int reorder_point, int level) {
  bellman::DeterministicPolicy policy(mdp.num_states(), 0);
  for (int s = 0; s < reorder_point; ++s) policy[s] = level - s;
  return policy;
}

int Run() {
  const bellman::Mdp mdp = inventory::Build(inventory::Settings{});
  const double gamma = 0.95;
  const bellman::StochasticPolicy policy =
      bellman::StochasticPolicy::FromDeterministic(
          ReorderRule(mdp, /*reorder_point=*/3, /*level=*/8),
          mdp.num_actions());

  // 200000 days from states drawn uniformly, seeded: the same run everywhere.
  bellman::Rng rng(7);
  const bellman::ReplayBuffer days = bellman::CollectSamples(
      mdp, policy, bellman::StateDistribution::kUniform, 200000,
      /*horizon=*/1000, rng);
  const bellman::TransitionTable table =
      bellman::TabulateTransitions(days.transitions());

  const bellman::FeatureSpec tabular = bellman::ParseFeatureSpec("tabular");
  bellman::FittedTdOptions fitted_options;
  fitted_options.gamma = gamma;
  const bellman::TdResult fitted = bellman::RunFittedTd(
      mdp, table, bellman::BuildValueFunction(tabular, mdp), fitted_options);
  bellman::LstdOptions lstd_options;
  lstd_options.gamma = gamma;
  const bellman::TdResult lstd = bellman::RunLstd(
      mdp, table,
      bellman::LinearValueFunction(bellman::BuildFeatures(tabular, mdp)),
      lstd_options);
  std::printf("%s\n%s\n", fitted.summary.BriefReport().c_str(),
              lstd.summary.BriefReport().c_str());
  if (!fitted.summary.converged() || !lstd.summary.converged()) return 1;

  // With tabular features fitted TD's projected residual R is
  // max_s nu(s) |f(s) - (T f)(s)| on the sampled model, whose fixed point LSTD
  // solves; so |f - f_LSTD| <= R / (nu_min (1 - gamma)), plus LSTD's rounding
  // (1e-9 of the values).
  double nu_min = 1.0;
  double scale = 1.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    nu_min = std::min(nu_min, fitted.state_weights[s]);
    scale = std::max(scale, std::abs(lstd.values[s]));
  }
  const double allowed =
      fitted.summary.last_change / (nu_min * (1.0 - gamma)) + 1e-9 * scale;
  double distance = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    distance = std::max(distance, std::abs(fitted.values[s] - lstd.values[s]));
  }
  std::printf("fitted TD vs LSTD: %.3g (allowed %.3g)\n", distance, allowed);

  const bellman::PredictionAssessment assessment = bellman::AssessPrediction(
      mdp, policy, fitted.values, bellman::UniformOverNonTerminal(mdp), gamma);
  std::printf(
      "fitted TD vs exact V^pi: %.3g (Bellman error %.3g, bound %.3g)\n",
      assessment.sup_error, assessment.bellman_error, assessment.bound);
  std::printf("\nstock  V^pi exact  fitted TD\n");
  for (int s = 0; s < mdp.num_states(); ++s) {
    std::printf("%5d  %10.4f  %9.4f\n", s, assessment.exact_values[s],
                fitted.values[s]);
  }
  return distance <= allowed && assessment.bound_holds ? 0 : 1;
}

}  // namespace

int main() {
  try {
    return Run();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "td_inventory: %s\n", error.what());
    return 1;
  }
}
