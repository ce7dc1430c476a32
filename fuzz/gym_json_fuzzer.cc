// ParseGymJson on arbitrary bytes: InvalidInput or a valid model, never a
// crash or another exception. A model it returns shows one state per state of
// the table, and on small tables its optimal values are those of Gymnasium's
// own backup r + gamma (1 - terminated) V(s2), computed here from the JSON
// text alone.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/worlds/mdp_json.h"

namespace {

constexpr double kGamma = 0.5;
constexpr int kSweeps = 200;  // 0.5^200: far below the tolerance below

// Value iteration on the model's CSR arrays: terminal rows are empty.
std::vector<double> ModelValues(const bellman::Mdp& mdp) {
  const int S = mdp.num_states();
  std::vector<double> v(S, 0.0), next(S, 0.0);
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s)) continue;
      double best = -INFINITY;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        const int64_t row = mdp.row(s, a);
        double q = 0.0;
        for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
             ++k) {
          q += mdp.probabilities()[k] *
               (mdp.rewards()[k] + kGamma * v[mdp.next_states()[k]]);
        }
        best = std::max(best, q);
      }
      next[s] = best;
    }
    v.swap(next);
  }
  return v;
}

// Gymnasium's backup over the table as written, every state with its rows.
std::vector<double> GymnasiumValues(const nlohmann::json& table, int S, int A) {
  std::vector<double> v(S, 0.0), next(S, 0.0);
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    for (int s = 0; s < S; ++s) {
      double best = -INFINITY;
      for (int a = 0; a < A; ++a) {
        double q = 0.0;
        for (const nlohmann::json& outcome :
             table[std::to_string(s)][std::to_string(a)]) {
          const double p = outcome[0].get<double>();
          const int s2 = static_cast<int>(outcome[1].get<double>());
          const double r = outcome[2].get<double>();
          const bool terminated = outcome[3].get<bool>();
          q += p * (r + (terminated ? 0.0 : kGamma * v[s2]));
        }
        best = std::max(best, q);
      }
      next[s] = best;
    }
    v.swap(next);
  }
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const bellman::Mdp mdp = bellman::ParseGymJson(text, "fuzz.json");
    const nlohmann::json table = nlohmann::json::parse(text);
    const int S = static_cast<int>(table.size());
    const int A = mdp.num_actions();
    if (mdp.num_shown_states() != S || mdp.num_states() > S + 1) std::abort();
    if (S > 64 || A > 8) return 0;
    double largest_reward = 0.0;
    for (const auto& state : table.items()) {
      for (const auto& action : state.value().items()) {
        for (const nlohmann::json& outcome : action.value()) {
          largest_reward =
              std::max(largest_reward, std::abs(outcome[2].get<double>()));
        }
      }
    }
    if (largest_reward > 1e100) return 0;
    const std::vector<double> model = ModelValues(mdp);
    const std::vector<double> gymnasium = GymnasiumValues(table, S, A);
    // The importer rescales rows that sum to 1 within 1e-9; the oracle uses
    // them as written.
    const double tolerance = 1e-6 * (1.0 + largest_reward / (1.0 - kGamma));
    for (int s = 0; s < S; ++s) {
      if (!(std::abs(model[s] - gymnasium[s]) <= tolerance)) std::abort();
    }
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
