#ifndef BELLMAN_WORLDS_CASSANDRA_FORMAT_H_
#define BELLMAN_WORLDS_CASSANDRA_FORMAT_H_

#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/model_file.h"

namespace bellman {

// The Cassandra text format of pomdp-solve (its pomdp-file-spec), read from
// .mdp and .pomdp files. The MDP drawn in mdp/mdp.h, with costs instead of
// rewards:
//
//   discount: 0.95
//   values: cost               # every R below is a cost: reward = -value
//   states: far near goal
//   actions: walk rest
//   start: far
//   T: walk : far : near 0.5
//   T: walk : far : goal 0.5
//   T: walk : near
//   0.0 0.0 1.0
//   T: rest
//   1.0 0.0 0.0
//   1.0 0.0 0.0
//   0.0 0.0 1.0
//   T: * : goal : goal 1.0      # overrides the rows above for the goal
//   R: walk : far : goal : * -1.0
//   R: walk : near : goal : * -1.0
//
// The preamble (before any T:, O: or R:, in any order, each at most once):
//   discount: X      in [0, 1], optional: `bellman solve` takes it as
//                    the default of --gamma.
//   values: reward   (the default) or `cost`: the model's rewards are then
//                    the file's values negated.
//   states: N | NAME ...        required; N states 0 .. N-1, or one per name
//                               (names are unique and start with no digit,
//                               sign or point: `states: -2` is an error).
//   actions: N | NAME ...       required.
//   observations: N | NAME ...  optional (POMDP files).
//   start: ...       optional, rho (default: all mass on state 0), one of
//                    `start: p0 p1 ... p(N-1)` (a distribution),
//                    `start: uniform`, `start: STATE`,
//                    `start include: STATE ...` (uniform over them),
//                    `start exclude: STATE ...` (uniform over the others),
//                    and, as some published files write it, `start: STATE
//                    STATE ...` for include.
// Then, in any order, each a statement of its own:
//   T: a : s : s' p          P(s'|s,a) = p
//   T: a : s                 then N probabilities (the row P(.|s,a)) or
//                            `uniform`
//   T: a                     then N x N probabilities (row s, column s'),
//                            `uniform` or `identity`
//   R: a : s : s' : o v      the value of (s, a, s') when o is observed
//   R: a : s : s'            then one value per observation
//   R: a : s                 then N rows of one value per observation
//   O: a : s' : o p, O: a : s' (a row, `uniform`), O: a (a matrix, `uniform`)
// where a, s, s', o are a name, an index from 0, or `*` (every one). A later
// statement overrides what earlier ones said of the same entries; entries no
// statement gives are 0. A file without observations has one implicit
// observation: `R: a : s : s' v` is the row form with its one value, and
// `R: a : s : s' : * v` means the same.
//
// The underlying MDP. Observations are read and then ignored: the states are
// taken as observed, and ParseCassandra returns a warning saying so for a file
// with `observations:`. Where R depends on the observation, the reward of
// (s, a, s') is its expectation sum_o O(o|s',a) R(a,s,s',o), and those O rows
// must then sum to 1 within the tolerance. A state whose every action stays
// put with probability 1 and reward 0 is terminal (how the format writes an
// absorbing goal; its value is 0 either way).
//
// Looser than pomdp-solve, as files in other toolboxes are written: numbers
// need no digit around the point (1, .5, 1e-3), spaces may stand before the
// colons (`T : a : s`), and carriage returns end lines like newlines.
//
// Each row of P must sum to 1 within the row-sum tolerance (MdpBuilder's
// check, naming state, action and sum). Every other error throws InvalidInput
// starting with "file:line: " and quoting the token at fault:
//   tiny.mdp:7: unknown state 'farr' (expected a state name, an index in
//   [0, 3) or *)
// A control code (a byte below 0x20 but whitespace, or 0x7f) is an error at
// its line, so that a binary file fails at its first such byte; a quoted
// token shows other bytes that are not UTF-8 as \xNN.
ModelFile ParseCassandra(std::string_view text, const std::string& source,
                         double row_sum_tolerance = 1e-9);
ModelFile ReadCassandra(const std::string& path,
                        double row_sum_tolerance = 1e-9);

// The model in this format, with `discount:` X, `values: reward`, the names
// where each is one word the format can read back (else indices, and a line
// in `warnings`), `start:` and one `T:` and `R:` line per stored transition
// (R only where the reward is not 0); a terminal state is written as its
// self-loop with reward 0, which ParseCassandra reads back as terminal.
// Numbers are written as ExactNumber writes them, so reading gives back the
// same doubles. A model with an
// action unavailable in some state (Mdp, "Action sets") is refused with
// InvalidInput: the format cannot say so.
std::string WriteCassandra(const Mdp& mdp, double discount,
                           std::vector<std::string>* warnings);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_CASSANDRA_FORMAT_H_
