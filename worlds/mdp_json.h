#ifndef BELLMAN_WORLDS_MDP_JSON_H_
#define BELLMAN_WORLDS_MDP_JSON_H_

#include <string>
#include <string_view>

#include "mdp/mdp.h"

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
//                   Every non-terminal state has all A actions.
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
//                   Terminal states are absorbing with value 0 and take no
//                   transitions: one as the s of a transition is an error.
//                   Repeats are allowed.
//   "start"         optional, array of S probabilities: the start
//                   distribution rho (default: all mass on state 0). It must
//                   sum to 1 within the tolerance.
//   "state_names"   optional, array of S strings (default "s0", "s1", ...).
//   "action_names"  optional, array of A strings (default "a0", "a1", ...).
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
// Semantics:
// - Outcomes with the same s2 are merged as in the Bellman format (FrozenLake
//   lists the same s2 once per slip direction that bumps into a wall).
// - Every s2 reached with done = true becomes terminal (absorbing, value 0).
//   If a state is reached with done = true somewhere and done = false
//   elsewhere, the table is ambiguous and terminal wins.
// - The rows of terminal states are checked for form but not used: Gymnasium
//   lists them as self-loops with done = true, and since its episode ends on
//   arrival they never matter.
// - The table holds no start distribution; the model starts in state 0,
//   where FrozenLake's S is on Gymnasium's maps.
//
// Errors throw InvalidInput naming the file and the place, P[s][a][k] for
// outcome k of action a in state s:
//   lake.json: P[3][1][0]: next state 16 out of range [0, 16)
Mdp ParseGymJson(std::string_view text, const std::string& source,
                 double row_sum_tolerance = 1e-9);
Mdp ReadGymJson(const std::string& path, double row_sum_tolerance = 1e-9);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_MDP_JSON_H_
