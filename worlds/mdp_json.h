#ifndef BELLMAN_WORLDS_MDP_JSON_H_
#define BELLMAN_WORLDS_MDP_JSON_H_

#include <optional>
#include <string>
#include <string_view>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/model_file.h"

namespace bellman {

// Bellman's JSON format for a finite MDP, so that a new MDP needs a file, not
// code.
//
//   {
//     "states": 3,
//     "actions": 2,
//     "transitions": [
//       [0, 0, 1, 0.5, 0.0],
//       [0, 0, 2, 0.5, 1.0],
//       [1, 0, 2, 1.0, 1.0],
//       [0, 1, 0, 1.0, 0.0],
//       [1, 1, 0, 1.0, 0.0]
//     ],
//     "terminal": [2],
//     "start": [1.0, 0.0, 0.0],
//     "state_names": ["far", "near", "goal"],
//     "action_names": ["walk", "rest"]
//   }
//
// is the 3-state, 2-action MDP drawn in mdp/mdp.h: "walk" from "far" reaches
// "near" or "goal" with probability 0.5 each and pays 1 on reaching the goal,
// "walk" from "near" always reaches it, "rest" goes back to "far" for nothing.
//
// Fields, in any order:
//   "states"        required, integer >= 1: S, states numbered 0 .. S-1.
//   "actions"       required, integer >= 1: A, actions numbered 0 .. A-1.
//                   Every non-terminal state has all A actions, unless
//                   "available_actions" says otherwise.
//   "transitions"   required, array of [s, a, s2, p, r]: in state s, action a
//                   leads to state s2 with probability p (0 <= p <= 1) and
//                   pays r (any finite number) on that transition. Entries may
//                   come in any order. Entries with the same (s, a, s2) are
//                   merged: probabilities add, and the reward becomes their
//                   probability-weighted mean, so r(s,a) is kept. Entries with
//                   p = 0 are dropped. For every non-terminal s and every a
//                   the probabilities must sum to 1 within the row-sum
//                   tolerance (1e-9 unless the caller says otherwise); the row
//                   is then rescaled to sum to 1 exactly.
//   "terminal"      optional, array of state indices (default: none).
//                   Terminal states are absorbing with value 0. Repeats are
//                   allowed. A terminal state needs no transitions; it may
//                   list its absorbing self-loop [s, a, s, p, 0] (as tools
//                   with no terminal flag write it), for some or all actions,
//                   each listed action's p summing to 1 within the
//                   tolerance. Any other transition from a terminal state (to
//                   another state, or paying a reward) is an error.
//   "start"         optional, array of S probabilities: the start
//                   distribution rho (default: all mass on state 0). It must
//                   sum to 1 within the tolerance.
//   "state_names"   optional, array of S strings (default "s0", "s1", ...).
//   "action_names"  optional, array of A strings (default "a0", "a1", ...).
//                   A name is what a policy file picks an action by: each is
//                   given once, not empty, and without control codes (tab and
//                   newline included), which would break the one-line
//                   messages and tables that print it.
//   "discount"      optional, a number in [0, 1]: the model's own gamma,
//                   which the commands take as the default of --gamma (as a
//                   Cassandra file's `discount:`); ParseMdpJsonFile returns
//                   it, ParseMdpJson ignores it.
//   "available_actions"
//                   optional, array of S arrays: the actions available in
//                   each state, each an index or a name of "action_names",
//                   none twice (default: every action in every state). An
//                   action not listed for a state is not available there: it
//                   takes no transitions (any given is an error), and no
//                   algorithm chooses it (mdp/mdp.h, "Action sets"). A
//                   non-terminal state must list at least one action; a
//                   terminal state's list is checked and otherwise ignored,
//                   as a terminal state takes no action. For example
//                   "available_actions": [["walk", "rest"], ["walk"], []]
//                   leaves "near" of the example above with "walk" only,
//                   once its "rest" transition [1, 1, 0, 1.0, 0.0] is taken
//                   out.
// Any other top-level key is an error, so that a misspelt optional field
// ("termnal") is not silently ignored. Duplicate keys in an object are errors
// too.
//
// Indices may be written 1 or 1.0, never 1.5. Numbers too large for a double
// (1e400) are errors, not infinities.
//
// Every error throws InvalidInput whose message starts with the file (the
// `source` of the Parse functions) and names the place:
//   lake.json:4:17: not valid JSON: syntax error while parsing array - ...
//   lake.json: "states" must be a positive integer, got "abc"
//   lake.json: transitions[3]: next state 7 out of range [0, 3)
//   lake.json: state 1, action 0: probabilities sum to 0.9, not 1 (...)
// Line and column count from 1; the column counts bytes.
//
// Memory: the whole document is held as a JSON tree while the model is built;
// the peak is about 300 bytes per transition (2 million take 0.6 GB and 3 s).
Mdp ParseMdpJson(std::string_view text, const std::string& source,
                 double row_sum_tolerance = 1e-9);
// Reads and parses a file. A missing or unreadable file names the path and why.
Mdp ReadMdpJson(const std::string& path, double row_sum_tolerance = 1e-9);
// The same, with the file's "discount" beside the model.
ModelFile ParseMdpJsonFile(std::string_view text, const std::string& source,
                           double row_sum_tolerance = 1e-9);
ModelFile ReadMdpJsonFile(const std::string& path,
                          double row_sum_tolerance = 1e-9);

// Imports a Gymnasium transition table, `env.unwrapped.P`, written with
// json.dump(env.unwrapped.P, f):
//
//   {"0": {"0": [[0.25, 0, 0.0, false], [0.5, 0, 0.0, false],
//                [0.25, 4, 0.0, false]],
//          "1": [...], "2": [...], "3": [...]},
//    "1": {...}, ...}
//
// P[s][a] is the list of outcomes [p, s2, r, done] of action a in state s.
// Python's json turns the integer keys into strings; they must be exactly
// "0" .. "S-1" for the states (in any order) and "0" .. "A-1" for the actions
// of every state.
//
// `done` is Gymnasium's `terminated`, a property of the transition: Gymnasium
// backs up r + gamma (1 - terminated) V(s2), and s2 keeps its own rows and
// value (Taxi's drop-off states are reached both ways; CliffWalking's goal
// has rows of its own that lead away). The model reproduces that backup
// exactly:
// - A state ends the episode when every outcome of every action that can
//   happen (p > 0) has done = true and reward 0 (FrozenLake's H and G, which
//   Gymnasium lists as such self-loops). Its value is 0 either way, so it
//   becomes a terminal state of the model (drawn as a goal), and every
//   outcome into it goes to it, done or not.
// - A done = true outcome into any other state goes instead to one extra
//   terminal state, the sink, after the table's own states: state S of a
//   table of S states, not shown (Mdp::num_shown_states() is S). Values,
//   policies, tables and counts show the S states of the table; policy and
//   feature files give one entry per table state. The sink is added only
//   when such an outcome exists, so FrozenLake's tables have S states.
// - Outcomes with p = 0 have no effect at all: neither their done flag nor
//   their reward counts.
// - Outcomes of one action that lead to the same state of the model (the
//   same s2, or the sink) are merged as in the Bellman format, which keeps
//   r(s,a) (FrozenLake lists the same s2 once per slip direction that bumps
//   into a wall).
// - Every action of a state that ends the episode must still sum to 1.
// - The table holds no start distribution; the model starts in state 0,
//   where FrozenLake's S is on Gymnasium's maps.
//
// Errors throw InvalidInput naming the file and the place, P[s][a][k] for
// outcome k of action a in state s:
//   lake.json: P[3][1][0]: next state 16 out of range [0, 16)
Mdp ParseGymJson(std::string_view text, const std::string& source,
                 double row_sum_tolerance = 1e-9);
Mdp ReadGymJson(const std::string& path, double row_sum_tolerance = 1e-9);

// The model in Bellman's format, every field written: the transitions one a
// line in row order (action by action, state by state), "terminal", "start",
// and the names (the defaults "s0", "(0,0)", "a0" written out), with
// "available_actions" (by index) when some action is not available somewhere.
// Numbers are the shortest text that reads back as the same double, so
// ParseMdpJson gives back the same model; "discount" after "actions" when one
// is given. The format has no grid: a lake's cells become named states.
std::string WriteMdpJson(const Mdp& mdp,
                         std::optional<double> discount = std::nullopt);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_MDP_JSON_H_
