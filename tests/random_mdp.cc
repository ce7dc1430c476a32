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

Mdp RandomMaskedMdp(int num_states, int num_actions, int branching,
                    int num_terminal, uint64_t seed) {
  const Mdp base =
      RandomMdp(num_states, num_actions, branching, num_terminal, seed);
  const int jackpot = num_actions - 1;
  Rng rng(seed + 1000);
  MdpBuilder builder(num_states, num_actions);
  for (int s = 0; s < num_states; ++s) {
    if (base.is_terminal(s)) {
      builder.SetTerminal(s);
      continue;
    }
    std::vector<uint8_t> available(num_actions, 1);
    if (s == 0 || UniformDouble(rng) < 0.5) {
      available[jackpot] = 0;
      if (UniformDouble(rng) < 0.25) {
        const int kept = static_cast<int>(UniformIndex(rng, jackpot));
        for (int a = 0; a < jackpot; ++a) available[a] = a == kept;
      }
    }
    for (int a = 0; a < num_actions; ++a) {
      if (!available[a]) {
        builder.SetUnavailable(s, a);
        continue;
      }
      const int64_t row = base.row(s, a);
      for (int32_t k = base.row_offsets()[row]; k < base.row_offsets()[row + 1];
           ++k) {
        builder.AddTransition(s, a, base.next_states()[k],
                              base.probabilities()[k],
                              base.rewards()[k] + (a == jackpot ? 3.0 : 0.0));
      }
    }
  }
  return std::move(builder).Build();
}

Mdp PenalisedInsteadOfMasked(const Mdp& masked, double reward) {
  MdpBuilder builder(masked.num_states(), masked.num_actions());
  for (int s = 0; s < masked.num_states(); ++s) {
    if (masked.is_terminal(s)) builder.SetTerminal(s);
    for (int a = 0; a < masked.num_actions(); ++a) {
      if (!masked.is_available(s, a)) {
        builder.AddTransition(s, a, s, 1.0, reward);
        continue;
      }
      const int64_t row = masked.row(s, a);
      for (int32_t k = masked.row_offsets()[row];
           k < masked.row_offsets()[row + 1]; ++k) {
        builder.AddTransition(s, a, masked.next_states()[k],
                              masked.probabilities()[k], masked.rewards()[k]);
      }
    }
  }
  builder.SetStartDistribution(std::vector<double>(
      masked.start_distribution().begin(), masked.start_distribution().end()));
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
