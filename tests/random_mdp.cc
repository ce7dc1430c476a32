#include "bellman/tests/random_mdp.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp_builder.h"

namespace bellman::testing {

Mdp RandomMdp(int num_states, int num_actions, int branching, int num_terminal,
              uint64_t seed) {
  Rng rng(seed);
  MdpBuilder builder(num_states, num_actions);
  const int first_terminal = num_states - num_terminal;
  for (int a = 0; a < num_actions; ++a) {
    for (int s = 0; s < first_terminal; ++s) {
      std::vector<int> targets;
      while (static_cast<int>(targets.size()) <
             std::min(branching, num_states)) {
        const int next = static_cast<int>(UniformIndex(rng, num_states));
        if (std::find(targets.begin(), targets.end(), next) == targets.end()) {
          targets.push_back(next);
        }
      }
      // -log(U) is Exp(1); normalised exponentials are Dirichlet(1, ..., 1).
      std::vector<double> weights;
      double total = 0.0;
      for (size_t k = 0; k < targets.size(); ++k) {
        weights.push_back(-std::log(1.0 - UniformDouble(rng)));
        total += weights.back();
      }
      for (size_t k = 0; k < targets.size(); ++k) {
        builder.AddTransition(s, a, targets[k], weights[k] / total,
                              2.0 * UniformDouble(rng) - 1.0);
      }
    }
  }
  for (int s = first_terminal; s < num_states; ++s) builder.SetTerminal(s);
  return std::move(builder).Build();
}

Mdp Corridor(int n) {
  MdpBuilder builder(n, 1);
  for (int s = 0; s + 1 < n; ++s) {
    builder.AddTransition(s, 0, s + 1, 1.0, s + 1 == n - 1 ? 1.0 : 0.0);
  }
  builder.SetTerminal(n - 1);
  return std::move(builder).Build();
}

Mdp PayingCorridor(int n, double reward) {
  MdpBuilder builder(n, 1);
  for (int s = 0; s + 1 < n; ++s)
    builder.AddTransition(s, 0, s + 1, 1.0, reward);
  builder.SetTerminal(n - 1);
  return std::move(builder).Build();
}

Mdp StorageExample() {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 0, 0.25, 0.0);
  builder.AddTransition(0, 0, 1, 0.75, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, -1.0);
  builder.SetTerminal(1);
  return std::move(builder).Build();
}

}  // namespace bellman::testing
