#include "bellman/mdp/mdp_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp.h"

namespace bellman {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// One unit in the last place of 1.0.
constexpr double kEps = std::numeric_limits<double>::epsilon();

template <typename T>
std::vector<T> ToVector(std::span<const T> values) {
  return std::vector<T>(values.begin(), values.end());
}
std::vector<double> ToVector(const EntryRewards& values) {
  return std::vector<double>(values.begin(), values.end());
}

// One stored outcome of a CSR row.
struct StoredOutcome {
  int next_state;
  double probability;
  double reward;
  bool operator==(const StoredOutcome&) const = default;
};

std::ostream& operator<<(std::ostream& os, const StoredOutcome& o) {
  return os << "{next " << o.next_state << ", p " << o.probability << ", r "
            << o.reward << "}";
}

std::vector<StoredOutcome> RowOf(const Mdp& mdp, int s, int a) {
  std::vector<StoredOutcome> row;
  const int64_t r = mdp.row(s, a);
  for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1]; ++k) {
    row.push_back(
        {mdp.next_states()[k], mdp.probabilities()[k], mdp.rewards()[k]});
  }
  return row;
}

void ExpectIdenticalMdps(const Mdp& a, const Mdp& b) {
  ASSERT_EQ(a.num_states(), b.num_states());
  ASSERT_EQ(a.num_actions(), b.num_actions());
  EXPECT_EQ(ToVector(a.row_offsets()), ToVector(b.row_offsets()));
  EXPECT_EQ(ToVector(a.next_states()), ToVector(b.next_states()));
  EXPECT_EQ(ToVector(a.probabilities()), ToVector(b.probabilities()));
  EXPECT_EQ(ToVector(a.rewards()), ToVector(b.rewards()));
  EXPECT_EQ(ToVector(a.expected_rewards()), ToVector(b.expected_rewards()));
  EXPECT_EQ(ToVector(a.terminal_flags()), ToVector(b.terminal_flags()));
  EXPECT_EQ(ToVector(a.start_distribution()), ToVector(b.start_distribution()));
}

// Runs `build` and checks that it throws InvalidInput whose message contains
// every one of `parts`.
void ExpectInvalidInput(const std::function<void()>& build,
                        const std::vector<std::string>& parts) {
  try {
    build();
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    for (const std::string& part : parts)
      EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(MdpBuilderTest, DuplicateOutcomesAreSummedAndKeepTheExpectedReward) {
  // Two outcomes of (0, 0) lead to state 1: p 0.25 paying 1 and p 0.5 paying 4.
  // Merged: p 0.75 with the p-weighted mean reward (0.25*1 + 0.5*4)/0.75 = 3,
  // so that r(0,0) = 0.25*1 + 0.5*4 + 0.25*(-2) = 1.75 is unchanged. All values
  // are dyadic or exact quotients, so equality is exact.
  MdpBuilder builder(3, 1);
  builder.AddTransition(0, 0, 1, 0.25, 1.0);
  builder.AddTransition(0, 0, 2, 0.25, -2.0);
  builder.AddTransition(0, 0, 1, 0.5, 4.0);
  builder.SetTerminal(1);
  builder.SetTerminal(2);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_THAT(RowOf(mdp, 0, 0), ElementsAre(StoredOutcome{1, 0.75, 3.0},
                                            StoredOutcome{2, 0.25, -2.0}));
  EXPECT_EQ(mdp.expected_reward(0, 0), 0.25 * 1.0 + 0.5 * 4.0 + 0.25 * -2.0);
}

TEST(MdpBuilderTest, ZeroProbabilityOutcomesAreDroppedAndDoNotShiftTheReward) {
  MdpBuilder builder(3, 1);
  builder.AddTransition(0, 0, 1, 0.0, 5.0);  // alone: dropped entirely
  builder.AddTransition(0, 0, 2, 1.0, 0.5);
  builder.AddTransition(0, 0, 2, 0.0,
                        100.0);  // merged with weight 0: no effect
  builder.SetTerminal(1);
  builder.SetTerminal(2);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_EQ(mdp.num_entries(), 1);
  EXPECT_THAT(RowOf(mdp, 0, 0), ElementsAre(StoredOutcome{2, 1.0, 0.5}));
  EXPECT_EQ(mdp.expected_reward(0, 0), 0.5);
}

TEST(MdpBuilderTest, EntriesAreSortedByNextState) {
  MdpBuilder builder(5, 1);
  builder.AddTransition(0, 0, 3, 0.125, 3.0);
  builder.AddTransition(0, 0, 1, 0.25, 1.0);
  builder.AddTransition(0, 0, 4, 0.125, 4.0);
  builder.AddTransition(0, 0, 0, 0.5, 0.0);
  for (int s = 1; s < 5; ++s) builder.SetTerminal(s);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_THAT(
      RowOf(mdp, 0, 0),
      ElementsAre(StoredOutcome{0, 0.5, 0.0}, StoredOutcome{1, 0.25, 1.0},
                  StoredOutcome{3, 0.125, 3.0}, StoredOutcome{4, 0.125, 4.0}));
}

// The worked example drawn in mdp/mdp.h, added in a scrambled order: the arrays
// must be exactly the ones the header shows.
TEST(MdpBuilderTest, ReproducesTheCsrExampleOfTheHeader) {
  MdpBuilder builder(3, 2);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  builder.AddTransition(0, 0, 2, 0.5, 1.0);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  builder.AddTransition(0, 1, 0, 1.0, 0.0);
  builder.AddTransition(0, 0, 1, 0.5, 0.0);
  builder.SetTerminal(2);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_THAT(ToVector(mdp.row_offsets()), ElementsAre(0, 2, 3, 3, 4, 5, 5));
  EXPECT_THAT(ToVector(mdp.next_states()), ElementsAre(1, 2, 2, 0, 0));
  EXPECT_THAT(ToVector(mdp.probabilities()),
              ElementsAre(0.5, 0.5, 1.0, 1.0, 1.0));
  EXPECT_THAT(ToVector(mdp.rewards()), ElementsAre(0.0, 1.0, 1.0, 0.0, 0.0));
  EXPECT_THAT(ToVector(mdp.expected_rewards()),
              ElementsAre(0.5, 1.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_EQ(mdp.num_terminal_states(), 1);
  EXPECT_TRUE(mdp.is_terminal(2));
}

// A random model's raw outcomes, in row order: 8 states (6 and 7 terminal), 3
// actions, 1 to 4 targets per row, some outcomes split in two pieces with
// different rewards, some zero-probability outcomes. No (s, a, s') appears more
// than twice with non-zero probability: two floating-point additions commute
// exactly, so merging gives bit-identical sums whatever the order the pieces
// came in.
struct RawOutcome {
  int s, a, next;
  double probability, reward;
};

std::vector<RawOutcome> RandomRawOutcomes(uint64_t seed) {
  constexpr int kStates = 8, kActions = 3, kFirstTerminal = 6;
  Rng rng(seed);
  std::vector<RawOutcome> outcomes;
  for (int a = 0; a < kActions; ++a) {
    for (int s = 0; s < kFirstTerminal; ++s) {
      const int targets = 1 + static_cast<int>(UniformIndex(rng, 4));
      std::vector<double> weights(targets);
      double total = 0.0;
      for (double& w : weights) total += w = 0.05 + UniformDouble(rng);
      for (int k = 0; k < targets; ++k) {
        // Distinct targets: k-th target is (s + 2k + 1) mod 8.
        const int next = (s + 2 * k + 1) % kStates;
        const double p = weights[k] / total;
        const double split = UniformDouble(rng);
        if (split < 0.4) {
          const double u = UniformDouble(rng);
          outcomes.push_back(
              {s, a, next, p * u, 2.0 * UniformDouble(rng) - 1.0});
          outcomes.push_back(
              {s, a, next, p - p * u, 2.0 * UniformDouble(rng) - 1.0});
        } else {
          outcomes.push_back({s, a, next, p, 2.0 * UniformDouble(rng) - 1.0});
        }
        if (split > 0.8)
          outcomes.push_back({s, a, (next + 1) % kStates, 0.0, 7.0});
      }
    }
  }
  return outcomes;
}

Mdp BuildFrom(const std::vector<RawOutcome>& outcomes) {
  MdpBuilder builder(8, 3);
  for (const RawOutcome& o : outcomes) {
    builder.AddTransition(o.s, o.a, o.next, o.probability, o.reward);
  }
  builder.SetTerminal(6);
  builder.SetTerminal(7);
  return std::move(builder).Build();
}

// Fisher-Yates.
std::vector<RawOutcome> Shuffled(std::vector<RawOutcome> outcomes,
                                 uint64_t seed) {
  Rng rng(seed);
  for (size_t i = outcomes.size() - 1; i > 0; --i) {
    std::swap(outcomes[i], outcomes[UniformIndex(rng, i + 1)]);
  }
  return outcomes;
}

class MdpBuilderOrderTest : public ::testing::TestWithParam<uint64_t> {};

TEST_P(MdpBuilderOrderTest, ShuffledInputGivesTheSameMdpAsRowOrderedInput) {
  const std::vector<RawOutcome> in_order = RandomRawOutcomes(GetParam());
  const std::vector<RawOutcome> shuffled =
      Shuffled(in_order, GetParam() + 1000);
  bool out_of_row_order = false;
  for (size_t i = 1; i < shuffled.size(); ++i) {
    const auto row = [](const RawOutcome& o) { return o.a * 8 + o.s; };
    out_of_row_order |= row(shuffled[i]) < row(shuffled[i - 1]);
  }
  ASSERT_TRUE(out_of_row_order) << "the shuffle must exercise the sorting path";
  ExpectIdenticalMdps(BuildFrom(in_order), BuildFrom(shuffled));
}

// The same model against the definition: per (s, a, s'), p = sum of the pieces
// and r = their p-weighted mean; r(s,a) = sum of p r over the raw pieces. Rows
// sum to 1 up to rounding, so the rescaling moves values by a few ulps: 1e-14
// absolute.
void ExpectTheDefinition(const std::vector<RawOutcome>& outcomes,
                         const Mdp& mdp) {
  std::map<std::pair<int, int>, std::map<int, std::pair<double, double>>> rows;
  std::map<std::pair<int, int>, double> expected_reward;
  for (const RawOutcome& o : outcomes) {
    auto& [p, pr] = rows[{o.s, o.a}][o.next];
    p += o.probability;
    pr += o.probability * o.reward;
    expected_reward[{o.s, o.a}] += o.probability * o.reward;
  }
  for (const auto& [sa, row] : rows) {
    const auto [s, a] = sa;
    std::vector<StoredOutcome> expected;
    for (const auto& [next, p_pr] : row) {
      if (p_pr.first > 0.0) {
        expected.push_back({next, p_pr.first, p_pr.second / p_pr.first});
      }
    }
    const std::vector<StoredOutcome> stored = RowOf(mdp, s, a);
    ASSERT_EQ(stored.size(), expected.size())
        << "state " << s << " action " << a;
    for (size_t k = 0; k < stored.size(); ++k) {
      EXPECT_EQ(stored[k].next_state, expected[k].next_state);
      EXPECT_NEAR(stored[k].probability, expected[k].probability, 1e-14);
      EXPECT_NEAR(stored[k].reward, expected[k].reward, 1e-14);
    }
    EXPECT_NEAR(mdp.expected_reward(s, a), expected_reward[sa], 1e-14);
  }
}

TEST_P(MdpBuilderOrderTest, MergedModelMatchesTheDefinition) {
  const std::vector<RawOutcome> outcomes = RandomRawOutcomes(GetParam());
  ExpectTheDefinition(outcomes, BuildFrom(outcomes));
}

// The raw outcomes with rewards that depend on the next state alone, zero
// probability pieces included: r(s,a,s') = 0.1 s' - 0.3.
std::vector<RawOutcome> RewardsOfTheNextState(
    std::vector<RawOutcome> outcomes) {
  for (RawOutcome& o : outcomes) o.reward = 0.1 * o.next - 0.3;
  return outcomes;
}

// Such rewards are kept once per state, and every entry reads its own, bit
// for bit (a merged entry's mean of equal rewards is that reward, not a
// rounded quotient), in row order or not.
TEST_P(MdpBuilderOrderTest, RewardsOfTheNextStateAloneAreKeptOncePerState) {
  const std::vector<RawOutcome> outcomes =
      RewardsOfTheNextState(RandomRawOutcomes(GetParam()));
  for (const std::vector<RawOutcome>& order :
       {outcomes, Shuffled(outcomes, GetParam() + 1000)}) {
    const Mdp mdp = BuildFrom(order);
    EXPECT_EQ(mdp.rewards().by_next_state().size(), 8u);
    ASSERT_EQ(mdp.rewards().size(), mdp.num_entries());
    for (int64_t k = 0; k < mdp.num_entries(); ++k) {
      EXPECT_EQ(mdp.rewards()[k], 0.1 * mdp.next_states()[k] - 0.3);
    }
    ExpectTheDefinition(order, mdp);
  }
}

// One outcome whose reward differs from an earlier one's into the same state,
// early, midway or last, in row order or not: from then on the rewards are
// kept per entry, and the model is the definition's all the same.
TEST_P(MdpBuilderOrderTest, ADifferingRewardKeepsTheRewardsPerEntry) {
  const std::vector<RawOutcome> base =
      RewardsOfTheNextState(RandomRawOutcomes(GetParam()));
  for (const size_t changed : {size_t{1}, base.size() / 2, base.size() - 1}) {
    std::vector<RawOutcome> outcomes = base;
    // The first outcome from `changed` on (else the last before it) of
    // positive probability into a state entered before it.
    const auto qualifies = [&](size_t i) {
      if (outcomes[i].probability == 0.0) return false;
      for (size_t j = 0; j < i; ++j) {
        if (outcomes[j].next == outcomes[i].next) return true;
      }
      return false;
    };
    size_t at = changed;
    while (at < outcomes.size() && !qualifies(at)) ++at;
    if (at == outcomes.size()) {
      at = changed;
      while (at > 0 && !qualifies(at)) --at;
    }
    ASSERT_TRUE(qualifies(at)) << "no outcome to change";
    outcomes[at].reward += 0.5;
    for (const std::vector<RawOutcome>& order :
         {outcomes, Shuffled(outcomes, GetParam() + 2000)}) {
      const Mdp mdp = BuildFrom(order);
      EXPECT_TRUE(mdp.rewards().by_next_state().empty());
      ExpectTheDefinition(order, mdp);
    }
  }
}

// Zero-probability outcomes with another reward force the per-entry form but
// change no entry (they lead where (0, 0) has no other outcome, so they are
// dropped unmerged): the two forms give the same model to the last bit.
TEST_P(MdpBuilderOrderTest, BothFormsOfTheRewardsGiveTheSameModel) {
  const std::vector<RawOutcome> by_state =
      RewardsOfTheNextState(RandomRawOutcomes(GetParam()));
  std::vector<RawOutcome> forced = by_state;
  forced.push_back({0, 0, 0, 0.0, 99.0});
  forced.push_back({0, 0, 2, 0.0, 99.0});
  const Mdp per_state = BuildFrom(by_state);
  const Mdp per_entry = BuildFrom(forced);
  ASSERT_FALSE(per_state.rewards().by_next_state().empty());
  ASSERT_TRUE(per_entry.rewards().by_next_state().empty());
  ExpectIdenticalMdps(per_state, per_entry);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MdpBuilderOrderTest,
                         ::testing::Values(1, 2, 3, 42));

// ---------------------------------------------------------------------------------
// Validation: every error names the place and the offending value.

// A valid model: 5 states (4 terminal), 2 actions, (s, a) -> s+1 w.p. 0.5 and
// stays w.p. 0.5, except the rows listed in `skip`.
void AddValidRows(MdpBuilder& builder,
                  std::vector<std::pair<int, int>> skip = {}) {
  for (int a = 0; a < 2; ++a) {
    for (int s = 0; s < 4; ++s) {
      if (std::find(skip.begin(), skip.end(), std::pair{s, a}) != skip.end())
        continue;
      builder.AddTransition(s, a, s, 0.5, 0.0);
      builder.AddTransition(s, a, s + 1, 0.5, 1.0);
    }
  }
  builder.SetTerminal(4);
}

struct BuildErrorCase {
  std::string name;
  std::function<void()> build;
  std::vector<std::string> message_parts;
};

std::ostream& operator<<(std::ostream& os, const BuildErrorCase& c) {
  return os << c.name;
}

std::vector<BuildErrorCase> BuildErrorCases() {
  return {
      {"ValidModelBuilds",  // the baseline: must not throw, see the test body
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         std::move(b).Build();
       },
       {}},
      {"StateOutOfRange",
       [] { MdpBuilder(5, 2).AddTransition(5, 0, 0, 1.0, 0.0); },
       {"state 5 out of range [0, 5)"}},
      {"NegativeState",
       [] { MdpBuilder(5, 2).AddTransition(-1, 0, 0, 1.0, 0.0); },
       {"state -1 out of range"}},
      {"ActionOutOfRange",
       [] { MdpBuilder(5, 2).AddTransition(1, 2, 0, 1.0, 0.0); },
       {"state 1: action 2 out of range [0, 2)"}},
      {"NextStateOutOfRange",
       [] { MdpBuilder(5, 2).AddTransition(1, 1, 9, 1.0, 0.0); },
       {"state 1, action 1: next state 9 out of range [0, 5)"}},
      {"NegativeProbability",
       [] { MdpBuilder(5, 2).AddTransition(3, 1, 2, -0.25, 0.0); },
       {"state 3, action 1, next state 2: probability -0.25"}},
      {"NaNProbability",
       [] { MdpBuilder(5, 2).AddTransition(3, 1, 2, kNaN, 0.0); },
       {"state 3, action 1, next state 2: probability", "nan"}},
      {"InfiniteProbability",
       [] { MdpBuilder(5, 2).AddTransition(3, 1, 2, kInf, 0.0); },
       {"state 3, action 1, next state 2: probability inf"}},
      {"InfiniteReward",
       [] { MdpBuilder(5, 2).AddTransition(3, 1, 2, 1.0, -kInf); },
       {"state 3, action 1, next state 2: reward -inf is not finite"}},
      {"NaNReward",
       [] { MdpBuilder(5, 2).AddTransition(3, 1, 2, 1.0, kNaN); },
       {"state 3, action 1, next state 2: reward", "nan", "not finite"}},
      {"RowSumsBelowOne",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b, {{3, 1}});
         b.AddTransition(3, 1, 0, 0.5, 0.0);
         b.AddTransition(3, 1, 4, 0.4, 0.0);
         std::move(b).Build();
       },
       {"state 3, action 1", "sum to 0.9"}},
      {"RowSumsAboveOne",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b, {{2, 0}});
         b.AddTransition(2, 0, 0, 0.75, 0.0);
         b.AddTransition(2, 0, 0, 0.75, 0.0);  // duplicates add up to 1.5
         std::move(b).Build();
       },
       {"state 2, action 0", "sum to 1.5"}},
      {"RowOfOnlyZeros",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b, {{1, 1}});
         b.AddTransition(1, 1, 2, 0.0, 0.0);
         std::move(b).Build();
       },
       {"state 1, action 1", "sum to 0"}},
      {"MissingRow",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b, {{1, 0}});
         std::move(b).Build();
       },
       {"state 1, action 0: no outcomes"}},
      {"TransitionOutOfTerminalState",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.AddTransition(4, 1, 0, 1.0, 0.0);
         std::move(b).Build();
       },
       {"state 4 is terminal", "action 1"}},
      {"TerminalOutOfRange",
       [] { MdpBuilder(5, 2).SetTerminal(5); },
       {"terminal state 5 out of range"}},
      {"StartStateOutOfRange",
       [] { MdpBuilder(5, 2).SetStartState(-2); },
       {"start state -2 out of range"}},
      {"StartDistributionWrongLength",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetStartDistribution({0.5, 0.5});
         std::move(b).Build();
       },
       {"start distribution has 2 entries for 5 states"}},
      {"StartDistributionNegative",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetStartDistribution({1.5, -0.5, 0, 0, 0});
         std::move(b).Build();
       },
       {"start probability of state 1 is -0.5"}},
      {"StartDistributionNaN",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetStartDistribution({0.5, 0.5, kNaN, 0, 0});
         std::move(b).Build();
       },
       {"start probability of state 2", "nan"}},
      {"StartDistributionNotSummingToOne",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetStartDistribution({0.5, 0.25, 0, 0, 0});
         std::move(b).Build();
       },
       {"start distribution sums to 0.75"}},
      {"NoStates",
       [] { MdpBuilder(0, 2); },
       {"at least one state", "0 states"}},
      {"NoActions", [] { MdpBuilder(5, 0); }, {"0 actions"}},
      {"WrongNumberOfStateNames",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetStateNames({"a", "b"});
         std::move(b).Build();
       },
       {"2 state names for 5 states"}},
      {"WrongNumberOfActionNames",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetActionNames({"x", "y", "z"});
         std::move(b).Build();
       },
       {"3 action names for 2 actions"}},
      {"GridDoesNotMatchStates",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetGrid(GridLayout{2, 2, {'S', 'F', 'F', 'G'}});
         std::move(b).Build();
       },
       {"grid layout 2x2 does not match 5 states"}},
      {"HiddenStateNotTerminal",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetNumShownStates(3);
         std::move(b).Build();
       },
       {"state 3 is not shown, so it must be terminal"}},
      {"HiddenStateWithStartMass",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetNumShownStates(4);
         b.SetStartDistribution({0.5, 0, 0, 0, 0.5});
         std::move(b).Build();
       },
       {"state 4 is not shown", "no start probability"}},
      {"NoShownStates",
       [] { MdpBuilder(5, 2).SetNumShownStates(0); },
       {"0 shown states for a model of 5 states"}},
      {"MoreShownStatesThanStates",
       [] { MdpBuilder(5, 2).SetNumShownStates(6); },
       {"6 shown states for a model of 5 states"}},
      {"GridMustCoverTheShownStates",
       [] {
         MdpBuilder b(5, 2);
         AddValidRows(b);
         b.SetNumShownStates(4);
         b.SetGrid(GridLayout{1, 5, {'S', 'F', 'F', 'F', 'G'}});
         std::move(b).Build();
       },
       {"grid layout 1x5 does not match 4 states"}},
      {"NegativeTolerance",
       [] { MdpBuilder(5, 2).SetRowSumTolerance(-1e-9); },
       {"row-sum tolerance"}},
      {"ToleranceThatWouldRescaleRowsFarFromOne",
       [] { MdpBuilder(5, 2).SetRowSumTolerance(2e-3); },
       {"row-sum tolerance must be in [0, 0.001], got 0.002"}},
      {"ContextPrefixesTheMessage",
       [] {
         MdpBuilder b(5, 2);
         b.SetContext("model.json");
         b.AddTransition(7, 0, 0, 1.0, 0.0);
       },
       {"model.json: state 7 out of range"}},
  };
}

class MdpBuilderErrorTest : public ::testing::TestWithParam<BuildErrorCase> {};

TEST_P(MdpBuilderErrorTest, ThrowsInvalidInputNamingTheProblem) {
  const BuildErrorCase& c = GetParam();
  if (c.message_parts.empty()) {
    EXPECT_NO_THROW(c.build());
  } else {
    ExpectInvalidInput(c.build, c.message_parts);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, MdpBuilderErrorTest,
                         ::testing::ValuesIn(BuildErrorCases()),
                         [](const auto& info) { return info.param.name; });

// ---------------------------------------------------------------------------------
// Row-sum tolerance.

// (0, 0) with outcomes 0.5 and 0.5 + excess; state 1 terminal.
MdpBuilder OneRowSummingTo(double excess) {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 0, 0.5, 0.0);
  builder.AddTransition(0, 0, 1, 0.5 + excess, 1.0);
  builder.SetTerminal(1);
  return builder;
}

TEST(MdpBuilderToleranceTest,
     DefaultToleranceRejectsASumOfOnePlusTenToTheMinusSeven) {
  ExpectInvalidInput(
      [] { OneRowSummingTo(1e-7).Build(); },
      {"state 0, action 0", "sum to 1.0000001", "tolerance 1e-09"});
}

TEST(MdpBuilderToleranceTest, LooserToleranceAcceptsAndRescalesToSumOne) {
  MdpBuilder builder = OneRowSummingTo(1e-7);
  builder.SetRowSumTolerance(1e-6);
  const Mdp mdp = std::move(builder).Build();
  const std::vector<StoredOutcome> row = RowOf(mdp, 0, 0);
  ASSERT_EQ(row.size(), 2u);
  const double sum = 0.5 + (0.5 + 1e-7);
  // Each probability is p / sum, rounded once: within 1 ulp relative.
  EXPECT_NEAR(row[0].probability, 0.5 / sum, kEps * 0.5);
  EXPECT_NEAR(row[1].probability, (0.5 + 1e-7) / sum, kEps * 0.5);
  // The rescaled pair sums to 1 up to the rounding of two divisions and one
  // addition: at most 2 ulps of 1.
  EXPECT_NEAR(row[0].probability + row[1].probability, 1.0, 2 * kEps);
  // The reward of each outcome is untouched by rescaling.
  EXPECT_EQ(row[1].reward, 1.0);
}

TEST(MdpBuilderToleranceTest, DefaultToleranceAcceptsTenDigitProbabilities) {
  // Three outcomes printed with 10 digits: 0.3333333333 * 3 = 0.9999999999.
  MdpBuilder builder(4, 1);
  for (int next = 1; next <= 3; ++next) {
    builder.AddTransition(0, 0, next, 0.3333333333, 0.0);
  }
  for (int s = 1; s <= 3; ++s) builder.SetTerminal(s);
  const Mdp mdp = std::move(builder).Build();
  for (const StoredOutcome& o : RowOf(mdp, 0, 0)) {
    EXPECT_NEAR(o.probability, 1.0 / 3.0, 2 * kEps);
  }
}

// ---------------------------------------------------------------------------------
// Shown states.

TEST(MdpBuilderShownStatesTest, AllStatesAreShownUnlessToldOtherwise) {
  MdpBuilder builder(5, 2);
  AddValidRows(builder);
  EXPECT_EQ(std::move(builder).Build().num_shown_states(), 5);
}

TEST(MdpBuilderShownStatesTest, AHiddenTerminalStateIsKeptAsAnyTerminal) {
  MdpBuilder builder(5, 2);
  AddValidRows(builder);
  builder.SetNumShownStates(4);
  builder.SetGrid(GridLayout{2,
                             2,
                             {'S', 'F', 'F', 'G'},
                             {{.symbol = 'F', .name = "free"},
                              {.symbol = 'S', .name = "start"},
                              {.symbol = 'G', .name = "goal"}},
                             {{"←", '<', -1, 0}, {"→", '>', 1, 0}}});
  const Mdp mdp = std::move(builder).Build();
  EXPECT_EQ(mdp.num_states(), 5);
  EXPECT_EQ(mdp.num_shown_states(), 4);
  EXPECT_TRUE(mdp.is_terminal(4));
  EXPECT_THAT(RowOf(mdp, 3, 1), ElementsAre(StoredOutcome{3, 0.5, 0.0},
                                            StoredOutcome{4, 0.5, 1.0}));
}

// ---------------------------------------------------------------------------------
// Start distribution.

TEST(MdpBuilderStartTest, DefaultStartIsState0) {
  MdpBuilder builder(5, 2);
  AddValidRows(builder);
  EXPECT_THAT(ToVector(std::move(builder).Build().start_distribution()),
              ElementsAre(1.0, 0.0, 0.0, 0.0, 0.0));
}

TEST(MdpBuilderStartTest, SetStartStatePutsAllMassThere) {
  MdpBuilder builder(5, 2);
  AddValidRows(builder);
  builder.SetStartState(3);
  EXPECT_THAT(ToVector(std::move(builder).Build().start_distribution()),
              ElementsAre(0.0, 0.0, 0.0, 1.0, 0.0));
}

TEST(MdpBuilderStartTest, StartDistributionIsKeptAndRescaled) {
  MdpBuilder builder(5, 2);
  AddValidRows(builder);
  // Sums to 1 + 4e-10, inside the default tolerance; rescaled by that sum.
  builder.SetStartDistribution({0.25, 0.0, 0.5 + 4e-10, 0.25, 0.0});
  const std::vector<double> start =
      ToVector(std::move(builder).Build().start_distribution());
  const double sum = 1.0 + 4e-10;
  EXPECT_NEAR(start[0], 0.25 / sum, kEps);
  EXPECT_EQ(start[1], 0.0);
  EXPECT_NEAR(start[2], (0.5 + 4e-10) / sum, kEps);
  EXPECT_NEAR(start[3], 0.25 / sum, kEps);
}

// Three states, two actions; state 2 terminal. Action 1 is not available in
// state 0.
Mdp ModelWithoutAction1InState0() {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 1, 1.0, -2.0);
  builder.SetUnavailable(0, 1);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  builder.AddTransition(1, 1, 0, 0.5, 3.0);
  builder.AddTransition(1, 1, 2, 0.5, 1.0);
  builder.SetTerminal(2);
  return std::move(builder).Build();
}

TEST(MdpBuilderActionSetTest, AnUnavailablePairHasAnEmptyRowAndAMinusInfinity) {
  const Mdp mdp = ModelWithoutAction1InState0();
  ASSERT_TRUE(mdp.has_unavailable_actions());
  EXPECT_FALSE(mdp.is_available(0, 1));
  EXPECT_TRUE(mdp.is_available(0, 0));
  EXPECT_TRUE(mdp.is_available(1, 1));
  // A terminal state takes no action, so every action counts as available.
  EXPECT_TRUE(mdp.is_available(2, 0));
  EXPECT_TRUE(mdp.is_available(2, 1));
  const int64_t row = mdp.row(0, 1);
  EXPECT_EQ(mdp.row_offsets()[row], mdp.row_offsets()[row + 1]);
  EXPECT_EQ(mdp.expected_reward(0, 1), 0.0);
  EXPECT_EQ(mdp.backup_rewards()[row], -kInf);
  // Every other row keeps r(s,a): 1 * 1 and 0.5 * 3 + 0.5 * 1.
  EXPECT_EQ(mdp.backup_rewards()[mdp.row(0, 0)], -2.0);
  EXPECT_EQ(mdp.backup_rewards()[mdp.row(1, 1)], 2.0);
  EXPECT_THAT(mdp.available_actions(0), ElementsAre(0));
  EXPECT_THAT(mdp.available_actions(1), ElementsAre(0, 1));
  EXPECT_EQ(mdp.first_available_action(0), 0);
  EXPECT_THAT(ToVector(mdp.availability()), ElementsAre(1, 1, 1, 0, 1, 1));
}

TEST(MdpBuilderActionSetTest, AModelWithEveryActionAvailableStoresNoMask) {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, 2.0);
  // Only a terminal state's action is taken away: no effect.
  builder.SetUnavailable(1, 0);
  builder.SetTerminal(1);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_FALSE(mdp.has_unavailable_actions());
  EXPECT_TRUE(mdp.availability().empty());
  EXPECT_EQ(mdp.backup_rewards().data(), mdp.expected_rewards().data());
}

TEST(MdpBuilderActionSetTest, RefusesOutcomesOfAnUnavailableAction) {
  MdpBuilder builder(2, 2);
  builder.SetContext("m.json");
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, 1.0);
  builder.SetUnavailable(0, 1);
  builder.SetTerminal(1);
  EXPECT_THAT([&] { std::move(builder).Build(); },
              ::testing::ThrowsMessage<InvalidInput>(
                  "m.json: state 0, action 1: outcomes given for an action "
                  "that is not available in that state"));
}

TEST(MdpBuilderActionSetTest, RefusesANonTerminalStateWithNoAction) {
  MdpBuilder builder(2, 2);
  builder.SetUnavailable(0, 0);
  builder.SetUnavailable(0, 1);
  builder.SetTerminal(1);
  EXPECT_THAT([&] { std::move(builder).Build(); },
              ::testing::ThrowsMessage<InvalidInput>(
                  "state 0 has no available action (a state that takes no "
                  "action must be terminal)"));
  MdpBuilder terminal(1, 2);
  terminal.SetUnavailable(0, 0);
  terminal.SetUnavailable(0, 1);
  terminal.SetTerminal(0);
  EXPECT_FALSE(std::move(terminal).Build().has_unavailable_actions());
}

TEST(MdpBuilderActionSetTest, RefusesAPairOutOfRange) {
  MdpBuilder builder(2, 2);
  EXPECT_THROW(builder.SetUnavailable(2, 0), InvalidInput);
  EXPECT_THROW(builder.SetUnavailable(0, -1), InvalidInput);
}

TEST(MdpBuilderActionSetTest, StepRefusesAnUnavailableActionAndSamplesTheRest) {
  const Mdp mdp = ModelWithoutAction1InState0();
  Rng rng(3);
  EXPECT_THAT([&] { mdp.Step(0, 1, rng); },
              ::testing::ThrowsMessage<InvalidInput>(
                  "state 0, action 1: the action is not available in that "
                  "state"));
  EXPECT_EQ(mdp.Step(0, 0, rng).next_state, 1);
  // The dense view shows the unavailable row as zeros.
  const DenseTransitions dense = mdp.ToDense();
  for (int next = 0; next < 3; ++next) EXPECT_EQ(dense(0, 1, next), 0.0);
  EXPECT_EQ(dense(0, 0, 1), 1.0);
}

}  // namespace
}  // namespace bellman
