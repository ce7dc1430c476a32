#include "bellman/engine/petsc/row_source.h"

#include <gtest/gtest.h>

#include <map>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman::petsc {
namespace {

TEST(OwnedStatesTest, SplitsEveryStateOnceAsPetscDoes) {
  for (const int ranks : {1, 2, 3, 4, 7}) {
    int64_t next = 0;
    for (int rank = 0; rank < ranks; ++rank) {
      const StateRange range = OwnedStates(10, rank, ranks);
      EXPECT_EQ(range.first, next);
      // PetscSplitOwnership: 10 / ranks each, one more on the first 10 % ranks.
      EXPECT_EQ(range.size(), 10 / ranks + (rank < 10 % ranks ? 1 : 0));
      next = range.end;
    }
    EXPECT_EQ(next, 10);
  }
}

// The oracle: BuildFrozenLake's model of the same map, read through the
// Mdp's own arrays (action major, outcomes merged by MdpBuilder). Every split
// into ranges gives its rows, in state-major order, whatever the range.
TEST(LakeRowSourceTest, EveryRangeHoldsTheInMemoryModelsRows) {
  const LakeMap map = RandomLakeMap(7, 9, 0.3, 11);
  FrozenLakeDynamics dynamics;
  dynamics.success_probability = 0.6;
  dynamics.reward_frozen = -0.04;
  dynamics.holes_terminal = true;
  const Mdp mdp = BuildFrozenLake(map, dynamics);
  const RowSource source = LakeRowSource(map, dynamics);
  ASSERT_EQ(source.num_states, mdp.num_states());
  ASSERT_EQ(source.num_actions, mdp.num_actions());
  for (const int ranks : {1, 2, 5}) {
    for (int rank = 0; rank < ranks; ++rank) {
      const StateRange states = OwnedStates(source.num_states, rank, ranks);
      const LocalRows rows = source.rows(states);
      ASSERT_EQ(rows.offsets.size(), states.size() * mdp.num_actions() + 1);
      for (int64_t s = states.first; s < states.end; ++s) {
        for (int a = 0; a < mdp.num_actions(); ++a) {
          SCOPED_TRACE(::testing::Message()
                       << "state " << s << " action " << a);
          const int64_t local = (s - states.first) * mdp.num_actions() + a;
          const int64_t row = mdp.row(static_cast<int>(s), a);
          std::map<int, double> expected;
          for (int32_t k = mdp.row_offsets()[row];
               k < mdp.row_offsets()[row + 1]; ++k) {
            expected[mdp.next_states()[k]] += mdp.probabilities()[k];
          }
          std::map<int, double> actual;
          for (PetscInt k = rows.offsets[local]; k < rows.offsets[local + 1];
               ++k) {
            if (k > rows.offsets[local]) {
              EXPECT_LT(rows.columns[k - 1], rows.columns[k]);
            }
            actual[static_cast<int>(rows.columns[k])] = rows.probabilities[k];
          }
          ASSERT_EQ(actual.size(), expected.size());
          for (const auto& [next, probability] : expected) {
            // MdpBuilder rescales a row to sum to 1 exactly: a few ulps.
            EXPECT_NEAR(actual[next], probability, 1e-15) << "next " << next;
          }
          EXPECT_NEAR(rows.expected_rewards[local],
                      mdp.expected_reward(static_cast<int>(s), a), 1e-15);
        }
      }
    }
  }
}

}  // namespace
}  // namespace bellman::petsc
