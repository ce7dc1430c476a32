#include "bellman/mdp/mdp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// Models the views are checked on. FrozenLake is checked the same way in
// worlds/frozen_lake_test.cc (this executable does not link the worlds).
struct NamedModel {
  std::string name;
  std::function<Mdp()> build;
};

std::ostream& operator<<(std::ostream& os, const NamedModel& m) {
  return os << m.name;
}

std::vector<NamedModel> ViewModels() {
  return {
      {"Random20States3Actions",
       [] { return testing::RandomMdp(20, 3, 4, 2, 1); }},
      {"Random50States5Actions",
       [] { return testing::RandomMdp(50, 5, 8, 5, 7); }},
      {"RandomWithoutTerminals",
       [] { return testing::RandomMdp(10, 2, 3, 0, 3); }},
      {"Corridor6", [] { return testing::Corridor(6); }},
  };
}

class MdpViewTest : public ::testing::TestWithParam<NamedModel> {};

// The dense T[s][a][s'] is the sparse row of (s, a) scattered into a vector,
// and an identity row for a terminal state. The builder merges duplicates, so
// each s' appears once in the sparse row and the comparison is exact.
TEST_P(MdpViewTest, DenseExportEqualsTheSparseModel) {
  const Mdp mdp = GetParam().build();
  const DenseTransitions dense = mdp.ToDense();
  ASSERT_EQ(dense.num_states(), mdp.num_states());
  ASSERT_EQ(dense.num_actions(), mdp.num_actions());
  const int S = mdp.num_states();
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      std::vector<double> expected(S, 0.0);
      if (mdp.is_terminal(s)) {
        expected[s] = 1.0;
      } else {
        const int64_t r = mdp.row(s, a);
        for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1];
             ++k) {
          expected[mdp.next_states()[k]] = mdp.probabilities()[k];
        }
      }
      double sum = 0.0;
      for (int next = 0; next < S; ++next) {
        EXPECT_EQ(dense(s, a, next), expected[next])
            << "s " << s << " a " << a << " s' " << next;
        sum += dense(s, a, next);
      }
      // A distribution, up to the rounding of adding at most S terms.
      EXPECT_NEAR(sum, 1.0, 1e-14) << "s " << s << " a " << a;
    }
  }
}

// Stored rows: strictly increasing next states (sorted, merged), positive
// probabilities, r(s,a) the p-weighted sum of the stored rewards, empty
// terminal rows.
TEST_P(MdpViewTest, CsrRowsAreSortedMergedAndConsistent) {
  const Mdp mdp = GetParam().build();
  ASSERT_EQ(mdp.row_offsets().size(),
            static_cast<size_t>(mdp.num_states()) * mdp.num_actions() + 1);
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const int64_t r = mdp.row(s, a);
      const int32_t begin = mdp.row_offsets()[r],
                    end = mdp.row_offsets()[r + 1];
      if (mdp.is_terminal(s)) {
        EXPECT_EQ(begin, end);
        EXPECT_EQ(mdp.expected_reward(s, a), 0.0);
        continue;
      }
      double pr = 0.0;
      for (int32_t k = begin; k < end; ++k) {
        EXPECT_GT(mdp.probabilities()[k], 0.0);
        if (k > begin) {
          EXPECT_LT(mdp.next_states()[k - 1], mdp.next_states()[k]);
        }
        pr += mdp.probabilities()[k] * mdp.rewards()[k];
      }
      EXPECT_NEAR(mdp.expected_reward(s, a), pr, 1e-15);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, MdpViewTest, ::testing::ValuesIn(ViewModels()),
                         [](const auto& info) { return info.param.name; });

// ---------------------------------------------------------------------------------
// Sampling.

// N seeded draws; each empirical frequency must lie within 5 standard errors
// sqrt(p (1 - p) / N) of p. For a correct sampler one such check fails with
// probability about 5.7e-7 (two-sided normal tail at 5 sigma); over the few
// dozen checks below the chance that a seed trips any is below 1e-4, and the
// seeds are fixed, so the outcome is deterministic.
constexpr int kDraws = 200000;
constexpr double kSigmas = 5.0;

double FrequencyBound(double p) {
  return kSigmas * std::sqrt(p * (1 - p) / kDraws);
}

struct StepCase {
  uint64_t model_seed;
  int s, a;
};

class MdpStepTest : public ::testing::TestWithParam<StepCase> {};

TEST_P(MdpStepTest, FrequenciesMatchTheTransitionProbabilitiesAndRewardsMatch) {
  const StepCase& c = GetParam();
  // 6 outcomes per row, 2 terminal states among 20.
  const Mdp mdp = testing::RandomMdp(20, 3, 6, 2, c.model_seed);
  ASSERT_FALSE(mdp.is_terminal(c.s));
  const int64_t r = mdp.row(c.s, c.a);
  std::vector<double> p(mdp.num_states(), 0.0), reward(mdp.num_states(), 0.0);
  for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1]; ++k) {
    p[mdp.next_states()[k]] = mdp.probabilities()[k];
    reward[mdp.next_states()[k]] = mdp.rewards()[k];
  }
  Rng rng(c.model_seed * 7919 + c.s);
  std::vector<int> count(mdp.num_states(), 0);
  for (int i = 0; i < kDraws; ++i) {
    const Outcome o = mdp.Step(c.s, c.a, rng);
    ASSERT_GE(o.next_state, 0);
    ASSERT_LT(o.next_state, mdp.num_states());
    ++count[o.next_state];
    // The reward is r(s, a, s') of the outcome drawn, and done flags terminals.
    ASSERT_EQ(o.reward, reward[o.next_state]);
    ASSERT_EQ(o.done, mdp.is_terminal(o.next_state));
  }
  for (int next = 0; next < mdp.num_states(); ++next) {
    if (p[next] == 0.0) {
      EXPECT_EQ(count[next], 0) << "impossible next state " << next;
    } else {
      EXPECT_NEAR(static_cast<double>(count[next]) / kDraws, p[next],
                  FrequencyBound(p[next]))
          << "next state " << next;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Rows, MdpStepTest,
                         ::testing::Values(StepCase{1, 0, 0}, StepCase{1, 5, 2},
                                           StepCase{2, 17, 1},
                                           StepCase{3, 9, 0}),
                         [](const auto& info) {
                           return "Seed" +
                                  std::to_string(info.param.model_seed) +
                                  "State" + std::to_string(info.param.s) +
                                  "Action" + std::to_string(info.param.a);
                         });

TEST(MdpSamplingTest, StepFromATerminalStateStaysWithRewardZero) {
  const Mdp mdp = testing::Corridor(4);
  Rng rng(5);
  for (int a = 0; a < mdp.num_actions(); ++a) {
    const Outcome o = mdp.Step(3, a, rng);
    EXPECT_EQ(o.next_state, 3);
    EXPECT_EQ(o.reward, 0.0);
    EXPECT_TRUE(o.done);
  }
}

TEST(MdpSamplingTest, StartStateFrequenciesMatchTheStartDistribution) {
  MdpBuilder builder(5, 1);
  for (int s = 0; s < 5; ++s) builder.AddTransition(s, 0, s, 1.0, 0.0);
  const std::vector<double> rho = {0.1, 0.0, 0.3, 0.6, 0.0};
  builder.SetStartDistribution(rho);
  const Mdp mdp = std::move(builder).Build();
  Rng rng(2024);
  std::vector<int> count(5, 0);
  for (int i = 0; i < kDraws; ++i) ++count[mdp.SampleStartState(rng)];
  for (int s = 0; s < 5; ++s) {
    if (rho[s] == 0.0) {
      EXPECT_EQ(count[s], 0) << "state " << s << " has no start mass";
    } else {
      EXPECT_NEAR(static_cast<double>(count[s]) / kDraws, rho[s],
                  FrequencyBound(rho[s]))
          << "state " << s;
    }
  }
}

// A trajectory of 1000 steps (actions cycling, restarting from rho at
// terminals).
std::vector<int> Trajectory(const Mdp& mdp, uint64_t seed) {
  Rng rng(seed);
  std::vector<int> states;
  int s = mdp.SampleStartState(rng);
  for (int t = 0; t < 1000; ++t) {
    const Outcome o = mdp.Step(s, t % mdp.num_actions(), rng);
    states.push_back(o.next_state);
    s = o.done ? mdp.SampleStartState(rng) : o.next_state;
  }
  return states;
}

TEST(MdpSamplingTest, SameSeedGivesTheSameSequenceAndAnotherSeedDoesNot) {
  const Mdp mdp = testing::RandomMdp(30, 3, 5, 3, 11);
  EXPECT_EQ(Trajectory(mdp, 99), Trajectory(mdp, 99));
  // Two independent 1000-step trajectories over 30 states coincide with
  // probability far below 1e-100.
  EXPECT_NE(Trajectory(mdp, 99), Trajectory(mdp, 100));
}

// ---------------------------------------------------------------------------------
// Other views.

// The worked example of the storage in mdp.h, array for array.
TEST(MdpTest, StoresTheHeadersExampleAsItsDiagramDraws) {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 1, 0.75, 1.0);
  builder.AddTransition(0, 0, 0, 0.25, 0.0);
  builder.AddTransition(0, 1, 1, 1.0, -1.0);
  builder.SetTerminal(1);
  const Mdp mdp = std::move(builder).Build();
  const auto list = [](auto span) {
    return std::vector<double>(span.begin(), span.end());
  };
  EXPECT_EQ(list(mdp.next_states()), (std::vector<double>{0, 1, 1}));
  EXPECT_EQ(list(mdp.probabilities()), (std::vector<double>{0.25, 0.75, 1}));
  EXPECT_EQ(list(mdp.rewards()), (std::vector<double>{0, 1, -1}));
  EXPECT_EQ(list(mdp.row_offsets()), (std::vector<double>{0, 2, 2, 3, 3}));
  EXPECT_EQ(list(mdp.expected_rewards()),
            (std::vector<double>{0.75, 0, -1, 0}));
}

TEST(MdpTest, DenseExportRefusesModelsAboveTwoGibibytes) {
  // 2^15 states x 1 action x 2^15 doubles = 8 GiB > 2 GiB.
  const Mdp mdp = testing::Corridor(1 << 15);
  try {
    mdp.ToDense();
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("8.0 GiB"));
  }
}

TEST(MdpTest, NamesDefaultToIndicesOrGridCoordinates) {
  MdpBuilder plain(6, 2);
  for (int a = 0; a < 2; ++a) {
    for (int s = 0; s < 6; ++s) plain.AddTransition(s, a, s, 1.0, 0.0);
  }
  MdpBuilder gridded = plain;
  MdpBuilder named = plain;
  const Mdp plain_mdp = std::move(plain).Build();
  EXPECT_EQ(plain_mdp.state_name(4), "s4");
  EXPECT_EQ(plain_mdp.action_name(1), "a1");

  gridded.SetGrid(GridLayout{2,
                             3,
                             {'S', 'F', 'F', 'F', 'H', 'G'},
                             {{.symbol = 'F', .name = "free"},
                              {.symbol = 'S', .name = "start"},
                              {.symbol = 'H', .name = "hole"},
                              {.symbol = 'G', .name = "goal"}},
                             {{"←", '<', -1, 0}, {"→", '>', 1, 0}}});
  const Mdp grid_mdp = std::move(gridded).Build();
  EXPECT_EQ(grid_mdp.state_name(5), "(1,2)");  // state = row * cols + col
  EXPECT_EQ(grid_mdp.grid()->cell(1, 1), 'H');

  named.SetStateNames({"a", "b", "c", "d", "e", "f"});
  named.SetActionNames({"stay", "wait"});
  const Mdp named_mdp = std::move(named).Build();
  EXPECT_EQ(named_mdp.state_name(2), "c");
  EXPECT_EQ(named_mdp.action_name(0), "stay");
}

}  // namespace
}  // namespace bellman
