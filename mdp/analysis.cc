#include "mdp/analysis.h"

#include <cmath>
#include <vector>

#include "mdp/error.h"
#include "mdp/strings.h"

namespace bellman {
namespace {

// The set X of EveryPolicyTerminates, as flags.
std::vector<uint8_t> StatesThatCanAvoidTermination(const Mdp& mdp) {
  const int S = mdp.num_states();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  std::vector<uint8_t> inside(S);
  for (int s = 0; s < S; ++s) inside[s] = !mdp.is_terminal(s);
  bool changed = true;
  while (changed) {
    changed = false;
    for (int s = 0; s < S; ++s) {
      if (!inside[s]) continue;
      bool some_action_stays = false;
      for (int a = 0; a < mdp.num_actions() && !some_action_stays; ++a) {
        const int64_t row = mdp.row(s, a);
        bool stays = true;
        for (int32_t k = offsets[row]; k < offsets[row + 1] && stays; ++k) {
          stays = inside[next[k]] != 0;
        }
        some_action_stays = stays;
      }
      if (!some_action_stays) {
        inside[s] = 0;
        changed = true;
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
    throw InvalidInput(
        StrFormat("gamma = 1 needs every policy to reach a terminal state, but "
                  "from %d states "
                  "(first: %s) some policy never does; use gamma < 1",
                  count, mdp.state_name(first).c_str()));
  }
}

}  // namespace bellman
