// ParseGymJson on arbitrary bytes: InvalidInput or a valid model, never a
// crash or another exception.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mdp/error.h"
#include "worlds/mdp_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    bellman::ParseGymJson(text, "fuzz.json");
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
