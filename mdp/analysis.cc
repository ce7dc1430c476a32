#include "mdp/analysis.h"

#include <cmath>
#include <vector>

#include "mdp/error.h"
#include "mdp/strings.h"

namespace bellman {
namespace {

// The set X of EveryPolicyTerminates, as flags, in O(entries): a state leaves X
// once every one of its actions has an outcome outside X, and a state's leaving
// can only spoil the actions that lead to it, found through the transposed
// transitions.
std::vector<uint8_t> StatesThatCanAvoidTermination(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  const int64_t num_rows = static_cast<int64_t>(S) * A;

  // Predecessor rows of each state: CSR of the transpose, by next state.
  std::vector<int32_t> incoming_offsets(S + 1, 0);
  for (int32_t target : next) ++incoming_offsets[target + 1];
  for (int s = 0; s < S; ++s) incoming_offsets[s + 1] += incoming_offsets[s];
  std::vector<int32_t> incoming_rows(next.size());
  {
    std::vector<int32_t> fill(incoming_offsets.begin(),
                              incoming_offsets.end() - 1);
    for (int64_t row = 0; row < num_rows; ++row) {
      for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        incoming_rows[fill[next[k]]++] = static_cast<int32_t>(row);
      }
    }
  }

  std::vector<uint8_t> inside(S);
  std::vector<uint8_t> row_leaves(num_rows, 0);
  std::vector<int> actions_that_stay(S, A);
  std::vector<int> left;  // states that have left X, not yet propagated
  for (int s = 0; s < S; ++s) {
    inside[s] = !mdp.is_terminal(s);
    if (!inside[s]) left.push_back(s);
  }
  while (!left.empty()) {
    const int target = left.back();
    left.pop_back();
    for (int32_t k = incoming_offsets[target]; k < incoming_offsets[target + 1];
         ++k) {
      const int32_t row = incoming_rows[k];
      if (row_leaves[row]) continue;
      row_leaves[row] = 1;
      const int s = static_cast<int>(row % S);
      if (inside[s] && --actions_that_stay[s] == 0) {
        inside[s] = 0;
        left.push_back(s);
      }
    }
  }
  return inside;
}

}  // namespace

bool EveryPolicyTerminates(const Mdp& mdp) {
  for (uint8_t flag : StatesThatCanAvoidTermination(mdp)) {
    if (flag) return false;
  }
  return true;
}

std::vector<uint8_t> ReachableFromStart(const Mdp& mdp) {
  const int S = mdp.num_states();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  const auto start = mdp.start_distribution();
  std::vector<uint8_t> reached(S, 0);
  std::vector<int> frontier;
  for (int s = 0; s < S; ++s) {
    if (start[s] > 0.0) {
      reached[s] = 1;
      frontier.push_back(s);
    }
  }
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const int64_t row = static_cast<int64_t>(a) * S + s;
      // Entries with p = 0 are never stored, so each one is a possible move.
      for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        if (!reached[next[k]]) {
          reached[next[k]] = 1;
          frontier.push_back(next[k]);
        }
      }
    }
  }
  return reached;
}

void CheckDiscount(const Mdp& mdp, double gamma) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in [0, 1), got " + FormatNumber(gamma));
  }
  if (gamma < 1.0) return;
  const std::vector<uint8_t> inside = StatesThatCanAvoidTermination(mdp);
  int count = 0;
  int first = -1;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!inside[s]) continue;
    if (first < 0) first = s;
    ++count;
  }
  if (count > 0) {
    throw InvalidInput(StrFormat(
        "gamma = 1 needs every policy to reach a terminal state, but "
        "from %s "
        "(first: %s) some policy never does; use gamma < 1",
        Counted(count, "state").c_str(), mdp.state_name(first).c_str()));
  }
}

}  // namespace bellman
