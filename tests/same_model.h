#ifndef BELLMAN_TESTS_SAME_MODEL_H_
#define BELLMAN_TESTS_SAME_MODEL_H_

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "bellman/mdp/mdp.h"

namespace bellman::testing {

// Expects two models to be the same MDP entry by entry: sizes, the stored
// transitions with their exact probabilities and rewards, terminal flags,
// rho, the names and the action sets. For round trips through a file format,
// which write every double with enough digits to read it back unchanged; the
// builder then divides each row by its sum, which floating point leaves a few
// ulps from 1, so probabilities and rewards may move by that much (kUlps
// below).
inline void ExpectSameModel(const Mdp& expected, const Mdp& actual) {
  // Eight units in the last place of 1: a sum of a few terms and one
  // division.
  constexpr double kUlps = 8 * 2.220446049250313e-16;
  ASSERT_EQ(expected.num_states(), actual.num_states());
  ASSERT_EQ(expected.num_actions(), actual.num_actions());
  ASSERT_EQ(expected.num_entries(), actual.num_entries());
  for (int64_t r = 0;
       r <= expected.num_states() * int64_t{expected.num_actions()}; ++r) {
    ASSERT_EQ(expected.row_offsets()[r], actual.row_offsets()[r])
        << "row " << r;
  }
  for (int64_t k = 0; k < expected.num_entries(); ++k) {
    EXPECT_EQ(expected.next_states()[k], actual.next_states()[k]) << k;
    EXPECT_NEAR(expected.probabilities()[k], actual.probabilities()[k], kUlps)
        << k;
    EXPECT_NEAR(expected.rewards()[k], actual.rewards()[k],
                kUlps * (1.0 + std::abs(expected.rewards()[k])))
        << k;
  }
  ASSERT_EQ(expected.has_unavailable_actions(),
            actual.has_unavailable_actions());
  for (int s = 0; s < expected.num_states(); ++s) {
    for (int a = 0; a < expected.num_actions(); ++a) {
      EXPECT_EQ(expected.is_available(s, a), actual.is_available(s, a))
          << "state " << s << ", action " << a;
    }
    EXPECT_EQ(expected.is_terminal(s), actual.is_terminal(s)) << s;
    EXPECT_EQ(expected.start_distribution()[s], actual.start_distribution()[s])
        << s;
    EXPECT_EQ(expected.state_name(s), actual.state_name(s));
  }
  for (int a = 0; a < expected.num_actions(); ++a) {
    EXPECT_EQ(expected.action_name(a), actual.action_name(a));
  }
}

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_SAME_MODEL_H_
