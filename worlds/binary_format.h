#ifndef BELLMAN_WORLDS_BINARY_FORMAT_H_
#define BELLMAN_WORLDS_BINARY_FORMAT_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/binary_io.h"
#include "bellman/worlds/model_file.h"

namespace bellman {

// Bellman's binary MDP format (.bmdp): the model's own CSR arrays, so that a
// file is written and read at the speed of the disk, and a process can read
// the rows of a range of states alone (ReadBinaryRows) without reading or
// allocating the rest. docs/formats.md has the same layout with a worked
// example.
//
// Every number is little-endian. The file is a 64-byte header, then the
// sections below in this order, each starting at a multiple of 8 bytes (the
// bytes that pad a section to it are zero); R = S * A rows, row a * S + s
// holding P(.|s,a) (action-major, as in Mdp), E entries:
//
//   bytes  header field
//   0-7    magic 89 42 4D 44 50 0D 0A 1A ("\x89BMDP\r\n\x1a")
//   8-11   u32 version, 1
//   12-15  u32 flags: 1 per-entry rewards (else one reward per row),
//          2 a discount, 4 state names, 8 action names; other bits 0
//   16-23  u64 S, number of states, 1 <= S <= 2^31 - 1
//   24-31  u64 A, number of actions, 1 <= A <= 2^31 - 1
//   32-39  u64 E, number of stored transitions
//   40-47  u64 shown states (Mdp::num_shown_states), 1 .. S
//   48-55  f64 discount in [0, 1] (0 without flag 2)
//   56-63  u64 0, reserved
//
//   section            type  count
//   row offsets        u64   R + 1   row r is entries offsets[r] ..
//                                    offsets[r + 1] - 1; offsets[0] = 0,
//                                    offsets[R] = E, never decreasing
//   next states        u32   E       each row's strictly increasing, < S
//   probabilities      f64   E       in (0, 1]; each row sums to 1
//   rewards            f64   E       with flag 1: r(s,a,s') per entry
//                              R     without: r(s,a), paid on every entry
//   terminal flags     u8    S       0 or 1; a terminal state's rows are
//                                    empty, every other row is not
//   start distribution f64   S       rho, sums to 1
//   state names        (flag 4) S strings, each a u32 byte count and the
//                      bytes, unpadded
//   action names       (flag 8) A strings, the same way
//
// and the file ends there. Finding the rows of states [s0, s1): the entries
// of action a's rows are offsets[a*S + s0] .. offsets[a*S + s1], two offsets
// read at byte 64 + 8 (a*S + s0) and 64 + 8 (a*S + s1); each section's start
// follows from S, A, E and the flags alone.
//
// The writer keeps one reward per row when every entry of each row pays the
// same (a model whose rewards are r(s,a)), which reads back as the same
// model; otherwise per-entry rewards.

// What the header says.
struct BinaryMdpHeader {
  int num_states = 0;
  int num_actions = 0;
  int64_t num_entries = 0;
  int num_shown_states = 0;
  bool entry_rewards = false;  // else one reward per row
  std::optional<double> discount;
  bool state_names = false;
  bool action_names = false;
};

// Whether every entry of each row pays one reward, r(s,a) (a Cassandra
// model's `R: a : s`), so that one reward a row keeps the model.
bool RowsPayOneReward(const Mdp& mdp);

// Writes `mdp` (and its names; not its grid, which the format does not hold)
// in pieces of about 1 MB to `sink`: the model is never copied.
void WriteBinaryMdp(const Mdp& mdp, std::optional<double> discount,
                    const ByteSink& sink);

// Reads a whole file into an Mdp, through MdpBuilder's checks. Each error
// throws InvalidInput naming the file and the place:
//   lake.bmdp: not a Bellman binary MDP (.bmdp) file: it starts 7b 22 73 74
//     ..., not the magic 89 42 4d 44 50 0d 0a 1a
//   lake.bmdp: truncated: the file ends at byte 1000, inside the
//     probabilities (bytes 520 to 1320)
//   lake.bmdp: header: 5000000000 states, more than 2^31 - 1
//   lake.bmdp: state 3, action 1: next state 9 out of range [0, 5)
//     (next states[17], byte 1232)
//   lake.bmdp: state 3, action 1: probabilities sum to 0.9, not 1
//     (tolerance 1e-09)        (ProbabilitySumError)
// The header's sizes are checked against the file's size before anything is
// allocated, and a model larger than this machine's memory is refused
// (CheckFitsInMemory).
ModelFile ReadBinaryMdp(const std::string& path,
                        double row_sum_tolerance = 1e-9);
ModelFile ParseBinaryMdp(std::string_view bytes, const std::string& source,
                         double row_sum_tolerance = 1e-9);

BinaryMdpHeader ReadBinaryMdpHeader(const std::string& path);

// The rows of states [first_state, end_state) of a .bmdp file, for a process
// that holds only its own part of a model: everything is indexed as in the
// whole model (global next states), except that rows are state-major, the
// order of a distributed matrix's rows s*A + a. For n = end_state -
// first_state states, local row (s - first_state) * A + a is (s, a):
struct BinaryRows {
  BinaryMdpHeader header;
  int first_state = 0;
  int end_state = 0;
  std::vector<int64_t> row_offsets;      // n*A + 1, from 0
  std::vector<int32_t> next_states;      // global state indices
  std::vector<double> probabilities;     // as stored (each row sums to 1
                                         // within the tolerance)
  std::vector<double> expected_rewards;  // n*A: r(s,a)
  std::vector<uint8_t> terminal;         // n
  std::vector<double> start;             // n: this range's part of rho
};
// Reads the header, the 2A row offsets that bound the range's entries, and
// those entries, and checks them as ReadBinaryMdp does (in-range and
// increasing next states, probabilities in (0, 1] summing to 1, finite
// rewards, empty rows exactly for terminal states, offsets that never
// decrease). Memory and reading are proportional to the range, with pieces
// of about 1 MB besides. A range's start probabilities are checked to be in
// [0, 1]; that rho sums to 1 is for the caller to check over all ranges.
// 0 <= first_state <= end_state <= S; an empty range is allowed.
BinaryRows ReadBinaryRows(const std::string& path, int first_state,
                          int end_state, double row_sum_tolerance = 1e-9);
BinaryRows ParseBinaryRows(std::string_view bytes, const std::string& source,
                           int first_state, int end_state,
                           double row_sum_tolerance = 1e-9);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_BINARY_FORMAT_H_
