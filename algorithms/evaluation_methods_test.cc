#include "bellman/algorithms/evaluation_methods.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// V^pi by Gaussian elimination on the dense export, sharing no code with any
// method: (I - gamma P_pi) V = r_pi, with terminal states fixed at 0.
std::vector<double> DenseValues(const Mdp& mdp, const StochasticPolicy& pi,
                                double gamma) {
  const DenseTransitions t = mdp.ToDense();
  const int S = t.num_states();
  std::vector<std::vector<double>> a(S, std::vector<double>(S + 1, 0.0));
  for (int s = 0; s < S; ++s) {
    a[s][s] = 1.0;
    if (mdp.is_terminal(s)) continue;
    for (int action = 0; action < t.num_actions(); ++action) {
      const double p = pi.probability(s, action);
      a[s][S] += p * mdp.expected_reward(s, action);
      for (int n = 0; n < S; ++n) {
        if (!mdp.is_terminal(n)) a[s][n] -= gamma * p * t(s, action, n);
      }
    }
  }
  for (int c = 0; c < S; ++c) {
    int pivot = c;
    for (int r = c + 1; r < S; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[pivot][c])) pivot = r;
    }
    std::swap(a[c], a[pivot]);
    for (int r = 0; r < S; ++r) {
      if (r == c) continue;
      const double factor = a[r][c] / a[c][c];
      for (int k = c; k <= S; ++k) a[r][k] -= factor * a[c][k];
    }
  }
  std::vector<double> v(S);
  for (int s = 0; s < S; ++s) v[s] = a[s][S] / a[s][s];
  return v;
}

class EveryEvaluationMethodTest
    : public ::testing::TestWithParam<EvaluationMethod> {};

// Tabular features on the 4x4 lake under the uniform policy, from the model's
// expected transitions where the method takes them, else from 10^6 samples
// (seed 1). Expected transitions make a tabular batch method exact up to its
// stopping rule (fitted TD stops at a projected residual of 1e-8, and its
// values were measured within 1.3e-6 of V^pi; 1e-5 allows for the Ceres
// inner solves). Online TD with the default decaying steps was measured 0.073
// from V^pi in the sup norm at this seed (0.21 at 2 10^5 samples); 0.15 keeps
// a margin and still fails a method that returns the wrong policy's values or
// zeros (V^pi reaches -2.5, checked below).
TEST_P(EveryEvaluationMethodTest, LearnsVPiOfTheUniformPolicy) {
  const EvaluationMethod& method = GetParam();
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  EvaluationInputs inputs;
  inputs.expected = method.takes_expected;
  inputs.online.samples = 1000000;
  inputs.online.seed = 1;
  const TdResult result = RunEvaluation(method, mdp, pi, inputs);
  ASSERT_TRUE(result.summary.answered()) << result.summary.message;
  const std::vector<double> v_pi = DenseValues(mdp, pi, inputs.online.gamma);
  ASSERT_LT(*std::min_element(v_pi.begin(), v_pi.end()), -1.0);
  const double tolerance = DrawsSamples(method, inputs.expected) ? 0.15 : 1e-5;
  EXPECT_LE(testing::MaxAbsDifference(result.values, v_pi), tolerance);
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryEvaluationMethodTest,
                         ::testing::ValuesIn(EvaluationMethods().begin(),
                                             EvaluationMethods().end()),
                         [](const auto& info) {
                           std::string name;
                           for (char c : std::string(info.param.name)) {
                             if (c != '-') name += c;
                           }
                           return name;
                         });

TEST(EvaluationMethodRegistryTest, NamesAreUniqueAndFoundAgain) {
  std::set<std::string> seen;
  for (const EvaluationMethod& method : EvaluationMethods()) {
    EXPECT_TRUE(seen.insert(method.name).second) << method.name;
    EXPECT_EQ(&FindEvaluationMethod(method.name), &method);
  }
}

TEST(EvaluationMethodRegistryTest, AnUnknownNameListsEveryMethod) {
  try {
    FindEvaluationMethod("monte-carlo");
    FAIL() << "no exception";
  } catch (const InvalidInput& error) {
    EXPECT_THAT(error.what(), HasSubstr("unknown evaluation method "
                                        "'monte-carlo'; available: "));
    for (const EvaluationMethod& method : EvaluationMethods()) {
      EXPECT_THAT(error.what(), HasSubstr(method.name));
    }
  }
}

}  // namespace
}  // namespace bellman
