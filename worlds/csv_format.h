#ifndef BELLMAN_WORLDS_CSV_FORMAT_H_
#define BELLMAN_WORLDS_CSV_FORMAT_H_

#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// A finite MDP as a CSV of s,a,s',p,r rows, read from .csv files. The MDP
// drawn in mdp/mdp.h:
//
//   s,a,s',p,r
//   start,far,1
//   far,walk,near,0.5,0
//   far,walk,goal,0.5,1
//   near,walk,goal,1,1
//   far,rest,far,1,0
//   near,rest,far,1,0
//
// - The first line (after any comment lines) is the header, exactly
//   `s,a,s',p,r`, so that a file with its columns in another order is refused
//   rather than misread.
// - A row of five fields is a transition: in state s, action a leads to s'
//   with probability p (in [0, 1]) and pays r (any finite number). Rows may
//   come in any order; rows with the same s, a and s' are merged as in the
//   JSON format (probabilities add, the reward is their weighted mean).
// - A row of three fields, `start,STATE,P`, gives rho(STATE) = P. States that
//   no start row names start with probability 0; without start rows, all the
//   mass is on the first state. rho must sum to 1 within the tolerance.
// - States and actions are names or indices from 0, each kind one or the
//   other throughout the file: a field that is a non-negative integer is an
//   index, another number ("-1", "1.5") an error, anything else a name. Names
//   are numbered in the order they first appear (start rows first, then s and
//   s' of each row in turn); with indices, S is one more than the largest state
//   index and A one more than the largest action index, and every index below
//   them must appear in a row (a start row will do), so that a typo cannot ask
//   for 10^9 states.
// - A state with no transition rows is terminal (absorbing, value 0). Every
//   other state has rows for every action, each summing to 1 within the
//   row-sum tolerance (MdpBuilder's check, naming state, action and sum).
// - A field may be quoted, "a,b" (a quote inside doubled: ""), for names with
//   commas; spaces around a field are dropped; blank lines and lines starting
//   with # are skipped; \r\n ends a line like \n. A control code (a byte
//   below 0x20 but tab, or 0x7f) is an error at its line: names print as
//   they are, and a binary file fails at once.
// Every error throws InvalidInput "file:line: ..." quoting the field at
// fault:
//   walk.csv:4: expected a probability in [0, 1], got '1.5'
Mdp ParseMdpCsv(std::string_view text, const std::string& source,
                double row_sum_tolerance = 1e-9);
Mdp ReadMdpCsv(const std::string& path, double row_sum_tolerance = 1e-9);

// The model as such a CSV: the header, one start row per state in order
// (which fixes their numbering), then the transitions state by state. Names
// are written where they are distinct and none is a non-negative integer or
// empty, else indices (and a line in `warnings`). Numbers are written as
// ExactNumber writes them, so reading gives back the same doubles. A model with
// an action unavailable in some state (Mdp, "Action sets") is refused with
// InvalidInput: the format cannot say so.
std::string WriteMdpCsv(const Mdp& mdp, std::vector<std::string>* warnings);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_CSV_FORMAT_H_
