#include "bellman/algorithms/planning/q_values.h"

#include <cmath>
#include <limits>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

void CheckLength(const char* what, size_t length, size_t expected) {
  if (length != expected) {
    throw InvalidInput(internal::StrFormat("%s has %zu entries, expected %zu",
                                           what, length, expected));
  }
}

}  // namespace

std::vector<double> QValues(const Mdp& mdp, std::span<const double> v,
                            double gamma) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  const int A = model.num_actions;
  CheckLength("the value function", v.size(), static_cast<size_t>(S));
  std::vector<double> q_s_a(static_cast<size_t>(S) * A);
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      q_s_a[static_cast<size_t>(s) * A + a] =
          mdp.is_available(s, a)
              ? model.ActionValue(model.row(s, a), v.data(), gamma)
              : std::numeric_limits<double>::quiet_NaN();
    }
  }
  return q_s_a;
}

std::vector<double> ActionGaps(const Mdp& mdp, std::span<const double> q_s_a,
                               double tie_tolerance) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  CheckLength("the Q-values", q_s_a.size(), static_cast<size_t>(S) * A);
  std::vector<double> gaps(S, 0.0);
  if (A < 2) return gaps;
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    double best = -std::numeric_limits<double>::infinity();
    double second = best;
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) continue;
      const double q = q_s_a[static_cast<size_t>(s) * A + a];
      if (q > best) {
        second = best;
        best = q;
      } else if (q > second) {
        second = q;
      }
    }
    // A state with one available action has no second best: gap 0, as with
    // one action.
    const double gap = best - second;
    gaps[s] = gap > tie_tolerance && std::isfinite(gap) ? gap : 0.0;
  }
  return gaps;
}

}  // namespace bellman
