#include "bellman/mdp/csr_arrays.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// The header's example: S = 3, one action; state 2 is absorbing, and marked
// terminal here, with its self-loop paying 0 listed as dense arrays list it.
struct Example {
  std::vector<int64_t> indptr = {0, 2, 3, 4};
  std::vector<int64_t> indices = {0, 1, 2, 2};
  std::vector<double> probabilities = {0.5, 0.5, 1, 1};
  std::vector<double> rewards = {1, 2, 3, 0};

  CsrModel Model() const {
    CsrModel model;
    model.num_states = 3;
    model.actions.push_back({indptr, indices, probabilities, rewards});
    model.terminal = {2};
    return model;
  }
};

std::string ErrorOf(const CsrModel& model) {
  try {
    BuildMdpFromCsr(model);
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

TEST(BuildMdpFromCsrTest, KeepsTheRowsAndEmptiesTheTerminalOne) {
  const Example example;
  const Mdp mdp = BuildMdpFromCsr(example.Model());
  ASSERT_EQ(mdp.num_states(), 3);
  const std::vector<int32_t> offsets(mdp.row_offsets().begin(),
                                     mdp.row_offsets().end());
  EXPECT_EQ(offsets, (std::vector<int32_t>{0, 2, 3, 3}));
  // r(0) = 0.5 * 1 + 0.5 * 2, r(1) = 3, the terminal state 0.
  EXPECT_DOUBLE_EQ(mdp.expected_rewards()[0], 1.5);
  EXPECT_DOUBLE_EQ(mdp.expected_rewards()[1], 3.0);
  EXPECT_DOUBLE_EQ(mdp.expected_rewards()[2], 0.0);
  EXPECT_EQ(mdp.terminal_flags()[2], 1);
}

TEST(BuildMdpFromCsrTest, NamesWhatIsWrongBeforeReadingOutsideTheArrays) {
  {
    Example example;
    example.indptr = {0, 3, 2, 4};
    EXPECT_EQ(ErrorOf(example.Model()), "P[0]: indptr decreases at state 1");
  }
  {
    Example example;
    example.indptr = {0, 2, 3, 9};
    EXPECT_EQ(ErrorOf(example.Model()),
              "P[0]: indptr must run from 0 to the 4 entries, got 0 to 9");
  }
  {
    Example example;
    example.indptr.pop_back();
    EXPECT_EQ(ErrorOf(example.Model()),
              "P[0]: indptr has 3 entries, not S + 1 = 4");
  }
  {
    Example example;
    example.rewards.pop_back();
    EXPECT_THAT(ErrorOf(example.Model()),
                HasSubstr("differ in length (4, 4, 3)"));
  }
  {
    Example example;
    example.indices[1] = 3;
    EXPECT_EQ(ErrorOf(example.Model()),
              "P: state 0, action 0: next state 3 out of range [0, 3)");
  }
  {
    Example example;
    CsrModel model = example.Model();
    model.terminal = {-1};
    EXPECT_EQ(ErrorOf(model), "P: terminal state -1 out of range [0, 3)");
  }
}

TEST(BuildMdpFromCsrTest, ATerminalRowOnlyStaysPutForNothing) {
  {
    Example example;
    example.rewards[3] = 1.0;
    EXPECT_THAT(ErrorOf(example.Model()),
                HasSubstr("state 2 is terminal but action 0 leads to state 2 "
                          "with probability 1 and reward 1"));
  }
  {
    // A negative probability offset by one above 1 still sums to 1.
    Example example;
    example.indptr = {0, 2, 3, 5};
    example.indices = {0, 1, 2, 2, 2};
    example.probabilities = {0.5, 0.5, 1, -1, 2};
    example.rewards = {1, 2, 3, 0, 0};
    EXPECT_THAT(ErrorOf(example.Model()),
                HasSubstr("state 2, action 0, next state 2: probability -1 "
                          "is not a number in [0, 1]"));
  }
}

}  // namespace
}  // namespace bellman
