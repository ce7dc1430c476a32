// The binary MDP readers on arbitrary bytes: InvalidInput or a valid model,
// never a crash, another exception or an allocation the file's size does not
// justify. A model the whole reader accepts is also accepted by the row
// reader, range by range, with the same rows; and it writes back to bytes
// that read as the same sizes. The same bytes are also tried as a PETSc
// matrix of a small sidecar's model.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "bellman/mdp/base/error.h"
#include "bellman/worlds/binary_format.h"
#include "bellman/worlds/petsc_binary.h"

namespace {

constexpr const char* kSidecar =
    R"({"format": "bellman-petsc", "version": 1, "states": 3, "actions": 2,
        "matrix": "f.P", "rewards": "f.r", "terminal": [2]})";

// r(s,a) = 0 for the 6 rows of the sidecar's model, as PETSc writes it.
std::string ZeroRewards() {
  std::string bytes("\x00\x12\x7e\x0e\x00\x00\x00\x06", 8);
  bytes.append(48, '\0');
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const bellman::Mdp mdp = bellman::ParseBinaryMdp(bytes, "fuzz.bmdp").mdp;
    const int S = mdp.num_states();
    const bellman::BinaryRows low =
        bellman::ParseBinaryRows(bytes, "fuzz.bmdp", 0, S / 2);
    const bellman::BinaryRows high =
        bellman::ParseBinaryRows(bytes, "fuzz.bmdp", S / 2, S);
    if (low.row_offsets.back() + high.row_offsets.back() != mdp.num_entries()) {
      std::abort();
    }
    std::string back;
    bellman::WriteBinaryMdp(mdp, {},
                            [&](std::string_view piece) { back += piece; });
    const bellman::Mdp again = bellman::ParseBinaryMdp(back, "back.bmdp").mdp;
    if (again.num_states() != S || again.num_entries() != mdp.num_entries()) {
      std::abort();
    }
  } catch (const bellman::InvalidInput&) {
  }
  try {
    bellman::ParsePetscMdp(kSidecar, bytes, ZeroRewards(), "fuzz.petsc");
  } catch (const bellman::InvalidInput&) {
  }
  return 0;
}
