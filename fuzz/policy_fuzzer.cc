// ParsePolicy on arbitrary text against the 8x8 lake's 64 states and 4
// actions: InvalidInput or a policy of 64 actions in range, never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "bellman/mdp/base/error.h"
#include "bellman/tools/cli/policy_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr int kStates = 64;
  constexpr int kActions = 4;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const bellman::DeterministicPolicy policy =
        bellman::ParsePolicy(text, "fuzz.policy", kStates, kActions);
    if (policy.size() != kStates) std::abort();
    for (const int action : policy) {
      if (action < 0 || action >= kActions) std::abort();
    }
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
