#include "bellman/algorithms/planning/q_values.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/test_models.h"

namespace bellman {
namespace {

// Two states and a terminal one. By hand, at v = (10, 20, 0), gamma 0.5:
//   Q(0,0) = 1 + 0.5 * 10                           = 6
//   Q(0,1) = 0 + 0.5 * 20                           = 10
//   Q(1,0) = 0.5 * 2 + 0.5 * (0.5 * 10 + 0.5 * 20) = 8.5
//   Q(1,1) = 3 + 0.5 * 0 (the terminal state)       = 3
//   Q(2,.) = 0 (terminal)
// gaps 4, 5.5 and 0. The values are not V*: Q is a function of any v.
Mdp TwoStates() {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 0, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, 0.0);
  builder.AddTransition(1, 0, 0, 0.5, 2.0);
  builder.AddTransition(1, 0, 1, 0.5, 0.0);
  builder.AddTransition(1, 1, 2, 1.0, 3.0);
  builder.SetTerminal(2);
  builder.SetStartState(0);
  return std::move(builder).Build();
}

TEST(QValuesTest, MatchesAHandComputation) {
  const Mdp mdp = TwoStates();
  const std::vector<double> v = {10.0, 20.0, 0.0};
  const std::vector<double> q = QValues(mdp, v, 0.5);
  const std::vector<double> expected = {6.0, 10.0, 8.5, 3.0, 0.0, 0.0};
  ASSERT_EQ(q.size(), expected.size());
  // Sums of a few binary fractions: exact in floating point.
  for (size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q[i], expected[i]) << i;
  EXPECT_EQ(ActionGaps(mdp, q), (std::vector<double>{4.0, 5.5, 0.0}));
}

// TwoStates with action 1 taken from state 0: its Q is NaN (null in JSON),
// and state 0, with one action left, has a gap of 0; state 1 keeps 5.5.
TEST(QValuesTest, AnUnavailableActionHasNoQValueAndNoPartInTheGap) {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 0, 1.0, 1.0);
  builder.SetUnavailable(0, 1);
  builder.AddTransition(1, 0, 0, 0.5, 2.0);
  builder.AddTransition(1, 0, 1, 0.5, 0.0);
  builder.AddTransition(1, 1, 2, 1.0, 3.0);
  builder.SetTerminal(2);
  const Mdp mdp = std::move(builder).Build();
  const std::vector<double> q =
      QValues(mdp, std::vector<double>{10.0, 20.0, 0.0}, 0.5);
  EXPECT_EQ(q[0], 6.0);
  EXPECT_TRUE(std::isnan(q[1]));
  EXPECT_EQ(q[2], 8.5);
  EXPECT_EQ(q[3], 3.0);
  EXPECT_EQ(ActionGaps(mdp, q), (std::vector<double>{0.0, 5.5, 0.0}));
  // Q-values of v = 0 on a model whose rewards are all negative: an
  // unavailable action (an empty row) must not pass for the best at 0.
  MdpBuilder costs(2, 2);
  costs.AddTransition(0, 1, 1, 1.0, -1.0);
  costs.SetUnavailable(0, 0);
  costs.SetTerminal(1);
  const Mdp cost_model = std::move(costs).Build();
  EXPECT_EQ(GreedyActions(cost_model, std::vector<double>{0.0, 0.0}, 0.9, 0),
            (std::vector<int>{1}));
  EXPECT_EQ(PolicyFromValueFunction(cost_model, std::vector<double>{0.0, 0.0},
                                    0.9)[0],
            1);
}

TEST(QValuesTest, RefusesValuesOfTheWrongLength) {
  const Mdp mdp = TwoStates();
  EXPECT_THROW(QValues(mdp, std::vector<double>{1.0, 2.0}, 0.9), InvalidInput);
  EXPECT_THROW(ActionGaps(mdp, std::vector<double>(5, 0.0)), InvalidInput);
}

// The gap explains the greedy policy's ties: 0 exactly where GreedyActions
// (greedy.h, which shares no code with ActionGaps) finds more than one best
// action, above the tie tolerance everywhere else, on every built-in lake at
// V* (to 1e-12). Gymnasium's 8x8 lake has seven such states, beside its
// terminal holes, where two actions reach the same outcomes.
TEST(QValuesTest, GapIsZeroExactlyOnTheTiedStatesOfTheLakes) {
  int tied_nonterminal = 0;
  for (const testing::NamedModel& model : testing::WorldModels()) {
    const Mdp mdp = model.build();
    PlanningOptions options;
    options.tolerance = 1e-12;
    const PlanningResult solved = Plan(mdp, options);
    const std::vector<double> q = QValues(mdp, solved.values, options.gamma);
    const std::vector<double> gaps = ActionGaps(mdp, q);
    for (int s = 0; s < mdp.num_states(); ++s) {
      const bool tied =
          GreedyActions(mdp, solved.values, options.gamma, s).size() > 1;
      if (tied || mdp.is_terminal(s)) {
        EXPECT_EQ(gaps[s], 0.0) << model.name << " " << s;
        tied_nonterminal += tied && !mdp.is_terminal(s);
      } else {
        EXPECT_GT(gaps[s], kDefaultTieTolerance) << model.name << " " << s;
      }
    }
  }
  EXPECT_GT(tied_nonterminal, 0) << "no tie to explain: the test is vacuous";
}

}  // namespace
}  // namespace bellman
