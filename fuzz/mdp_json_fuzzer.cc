// ParseMdpJsonFile on arbitrary bytes: InvalidInput or a valid model, never a
// crash or another exception. A model it returns has the file's states, all of
// them shown, and its terminal states are those listed, with empty rows
// whatever self-loops the file gave them; an action not available in a
// state has an empty row there, and no state is left without an action; its
// discount is the file's, in [0, 1]. The gamma = 1 analysis of the model
// refuses or passes, never worse.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/worlds/mdp_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const bellman::ModelFile file =
        bellman::ParseMdpJsonFile(text, "fuzz.json");
    const bellman::Mdp& mdp = file.mdp;
    const nlohmann::json document = nlohmann::json::parse(text);
    if (document.contains("discount") != file.discount.has_value() ||
        (file.discount &&
         (*file.discount != document["discount"].get<double>() ||
          !(*file.discount >= 0.0 && *file.discount <= 1.0)))) {
      std::abort();
    }
    const int S = mdp.num_states();
    if (document["states"].get<double>() != S || mdp.num_shown_states() != S) {
      std::abort();
    }
    std::vector<uint8_t> listed(S, 0);
    if (document.contains("terminal")) {
      for (const nlohmann::json& s : document["terminal"]) {
        listed[static_cast<int>(s.get<double>())] = 1;
      }
    }
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s) != (listed[s] != 0)) std::abort();
      // An unavailable action has an empty row, and every non-terminal state
      // keeps an available one.
      int available = 0;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        const int64_t row = mdp.row(s, a);
        const bool empty = mdp.row_offsets()[row] == mdp.row_offsets()[row + 1];
        if (!mdp.is_available(s, a) && !empty) std::abort();
        available += mdp.is_available(s, a);
      }
      if (available == 0) std::abort();
      if (!mdp.is_terminal(s)) continue;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        const int64_t row = mdp.row(s, a);
        if (mdp.row_offsets()[row] != mdp.row_offsets()[row + 1]) std::abort();
      }
    }
    // gamma = 1's analysis refuses or passes; where it passes, the proper
    // policy it rests on ends from every state.
    try {
      bellman::CheckStochasticShortestPath(mdp);
      const bellman::DeterministicPolicy proper = bellman::ProperPolicy(mdp);
      if (!bellman::PolicyTerminates(
              mdp, [&](int s, int a) { return proper[s] == a; })) {
        std::abort();
      }
    } catch (const bellman::InvalidInput&) {
    }
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
