// LakeMap::Parse on arbitrary text: it may refuse the text (InvalidInput) but
// must not crash, and a map it accepts must satisfy the map's invariants.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "bellman/mdp/base/error.h"
#include "bellman/worlds/frozen_lake.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const bellman::LakeMap map = bellman::LakeMap::Parse(text, "fuzz.txt");
    if (map.rows <= 0 || map.cols <= 0 ||
        map.cells.size() != static_cast<size_t>(map.rows) * map.cols) {
      std::abort();
    }
    // What ToText writes, Parse reads back unchanged (`bellman map` relies on
    // it).
    const bellman::LakeMap again =
        bellman::LakeMap::Parse(map.ToText(), "fuzz.txt");
    if (again.rows != map.rows || again.cells != map.cells) std::abort();
    bellman::BuildFrozenLake(map);
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
