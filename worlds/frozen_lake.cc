#include "bellman/worlds/frozen_lake.h"

#include <algorithm>
#include <cmath>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"

namespace bellman {
namespace {

// Row and column offsets of a move in each LakeAction direction.
constexpr int kRowStep[kNumLakeActions] = {0, 1, 0, -1};
constexpr int kColStep[kNumLakeActions] = {-1, 0, 1, 0};

// The largest map accepted: 2^27 cells keeps 4 actions x 3 outcomes per cell
// inside the model's int32 indexing.
constexpr int64_t kMaxCells = int64_t{1} << 27;

bool IsCell(char c) { return c == 'S' || c == 'F' || c == 'H' || c == 'G'; }

}  // namespace

GridLayout LakeGridLayout(const LakeMap& map) {
  constexpr Rgb kIce{0.86, 0.92, 0.97};
  std::vector<CellKind> kinds = {
      {.symbol = 'F', .name = "frozen", .fill = kIce},
      {.symbol = 'S', .name = "start", .fill = kIce, .mark = CellMark::kFlag},
      {.symbol = 'H',
       .name = "hole",
       .fill = {0.16, 0.23, 0.36},
       .mark = CellMark::kDot,
       .always_visible = true},
      {.symbol = 'G',
       .name = "goal",
       .legend = "goal (terminal)",
       .fill = {0.99, 0.80, 0.22},
       .mark = CellMark::kBorder,
       .goal = true}};
  return {map.rows, map.cols, map.cells, std::move(kinds), LakeActionArrows()};
}

std::vector<ActionArrow> LakeActionArrows() {
  static const char* const kGlyphs[kNumLakeActions] = {"←", "↓", "→", "↑"};
  static constexpr char kAscii[kNumLakeActions] = {'<', 'v', '>', '^'};
  std::vector<ActionArrow> arrows;
  for (int a = 0; a < kNumLakeActions; ++a) {
    arrows.push_back({kGlyphs[a], kAscii[a], static_cast<double>(kColStep[a]),
                      static_cast<double>(kRowStep[a])});
  }
  return arrows;
}

int LakeMap::start_state() const {
  for (int s = 0; s < num_cells(); ++s) {
    if (cells[s] == 'S') return s;
  }
  return 0;
}

std::string LakeMap::ToText() const {
  std::string text;
  text.reserve(static_cast<size_t>(rows) * (cols + 1));
  for (int r = 0; r < rows; ++r) {
    text.append(cells.data() + static_cast<size_t>(r) * cols, cols);
    text.push_back('\n');
  }
  return text;
}

LakeMap LakeMap::Parse(std::string_view text, const std::string& source) {
  text = WithoutByteOrderMark(text);
  LakeMap map;
  int line_number = 0;
  int first_row_line = 0;
  int start_line = 0;
  size_t start_column = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const size_t comment = line.find('#');
    if (comment != std::string_view::npos) line = line.substr(0, comment);

    int row_cells = 0;
    size_t last_column = 0;
    for (size_t column = 0; column < line.size(); ++column) {
      const char c = line[column];
      if (c == ' ' || c == '\t') continue;
      if (!IsCell(c)) {
        const bool printable = c >= 0x20 && c < 0x7f;
        throw InvalidInput(internal::StrFormat(
            "%s:%d:%zu: unknown cell %s (expected S, F, H or G)",
            source.c_str(), line_number, column + 1,
            printable ? internal::StrFormat("'%c'", c).c_str()
                      : internal::StrFormat("byte 0x%02x",
                                            static_cast<unsigned char>(c))
                            .c_str()));
      }
      if (c == 'S') {
        if (start_line > 0) {
          throw InvalidInput(internal::StrFormat(
              "%s:%d:%zu: a second start cell 'S' (the first is at "
              "%d:%zu); the map "
              "needs exactly one",
              source.c_str(), line_number, column + 1, start_line,
              start_column));
        }
        start_line = line_number;
        start_column = column + 1;
      }
      if (map.rows > 0 && row_cells == map.cols) {
        throw InvalidInput(internal::StrFormat(
            "%s:%d:%zu: row is longer than the first row (line %d), which has "
            "%d "
            "cells; rows must all be the same length",
            source.c_str(), line_number, column + 1, first_row_line, map.cols));
      }
      map.cells.push_back(c);
      ++row_cells;
      last_column = column + 1;
    }
    if (row_cells == 0) continue;
    if (map.rows == 0) {
      map.cols = row_cells;
      first_row_line = line_number;
    } else if (row_cells != map.cols) {
      throw InvalidInput(internal::StrFormat(
          "%s:%d:%zu: row ends after %d cells but the first row "
          "(line %d) has %d; "
          "rows must all be the same length",
          source.c_str(), line_number, last_column + 1, row_cells,
          first_row_line, map.cols));
    }
    ++map.rows;
    if (static_cast<int64_t>(map.cells.size()) > kMaxCells) {
      throw InvalidInput(internal::StrFormat(
          "%s:%d: the map has more than %lld cells", source.c_str(),
          line_number, static_cast<long long>(kMaxCells)));
    }
  }
  if (map.rows == 0) throw InvalidInput(source + ": the map has no rows");
  if (start_line == 0) {
    throw InvalidInput(
        source + ": the map needs exactly one start cell 'S', found none");
  }
  if (std::find(map.cells.begin(), map.cells.end(), 'G') == map.cells.end()) {
    throw InvalidInput(
        source + ": the map needs at least one goal cell 'G', found none");
  }
  return map;
}

LakeMap LakeMap::FromFile(const std::string& path) {
  return Parse(ReadTextFile(path, "map"), path);
}

LakeMap LakeMap::FromRows(const std::vector<std::string>& rows) {
  std::string text;
  for (const std::string& row : rows) text += row + "\n";
  return Parse(text, "map");
}

LakeMap FrozenLake8x8Map() {
  return LakeMap::FromRows({"SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF",
                            "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"});
}

LakeMap FrozenLake4x4Map() {
  return LakeMap::FromRows({"SFFF", "FHFH", "FFFH", "HFFG"});
}

bool GoalReachableAvoidingHoles(const LakeMap& map) {
  std::vector<uint8_t> seen(map.cells.size(), 0);
  std::vector<int> frontier = {map.start_state()};
  seen[frontier[0]] = 1;
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    if (map.cells[s] == 'G') return true;
    const int row = s / map.cols;
    const int col = s % map.cols;
    for (int a = 0; a < kNumLakeActions; ++a) {
      const int r = row + kRowStep[a];
      const int c = col + kColStep[a];
      if (r < 0 || r >= map.rows || c < 0 || c >= map.cols) continue;
      const int next = r * map.cols + c;
      if (seen[next] || map.cells[next] == 'H') continue;
      seen[next] = 1;
      frontier.push_back(next);
    }
  }
  return false;
}

LakeMap RandomLakeMap(int rows, int cols, double hole_probability,
                      uint64_t seed, int max_attempts) {
  if (rows <= 0 || cols <= 0 || static_cast<int64_t>(rows) * cols < 2) {
    throw InvalidInput(internal::StrFormat(
        "a random lake needs at least 2 cells, got %dx%d", rows, cols));
  }
  if (static_cast<int64_t>(rows) * cols > kMaxCells) {
    throw InvalidInput(
        internal::StrFormat("a %dx%d lake has more than %lld cells", rows, cols,
                            static_cast<long long>(kMaxCells)));
  }
  if (!(hole_probability >= 0.0 && hole_probability < 1.0)) {
    throw InvalidInput("hole probability must be in [0, 1), got " +
                       internal::FormatNumber(hole_probability));
  }
  Rng rng(seed);
  LakeMap map;
  map.rows = rows;
  map.cols = cols;
  map.cells.resize(static_cast<size_t>(rows) * cols);
  // Past the percolation threshold a large lake almost never joins S to G:
  // the draws stop at kDrawnCells cells in all, about a second of work.
  constexpr int64_t kDrawnCells = 100'000'000;
  const int draws = static_cast<int>(std::max<int64_t>(
      1, std::min<int64_t>(max_attempts, kDrawnCells / static_cast<int64_t>(
                                                           map.cells.size()))));
  for (int attempt = 0; attempt < draws; ++attempt) {
    for (char& c : map.cells)
      c = UniformDouble(rng) < hole_probability ? 'H' : 'F';
    map.cells.front() = 'S';
    map.cells.back() = 'G';
    if (GoalReachableAvoidingHoles(map)) return map;
  }
  throw InvalidInput(internal::StrFormat(
      "no %dx%d lake with hole probability %s joined S to G "
      "in %d draws; lower the hole probability",
      rows, cols, internal::FormatNumber(hole_probability).c_str(), draws));
}

bool FrozenLakeDynamics::IsValid(std::string* error) const {
  if (!(success_probability >= 0.0 && success_probability <= 1.0)) {
    *error = "success probability must be in [0, 1], got " +
             internal::FormatNumber(success_probability);
    return false;
  }
  for (double reward :
       {reward_start, reward_frozen, reward_hole, reward_goal}) {
    if (!std::isfinite(reward)) {
      *error = "cell rewards must be finite numbers, got " +
               internal::FormatNumber(reward);
      return false;
    }
  }
  return true;
}

bool IsTerminalLakeCell(const FrozenLakeDynamics& dynamics, char cell) {
  return cell == 'G' || (cell == 'H' && dynamics.holes_terminal);
}

int LakeOutcomes(const LakeMap& map, const FrozenLakeDynamics& dynamics, int s,
                 int a, LakeOutcome* outcomes) {
  if (IsTerminalLakeCell(dynamics, map.cells[s])) return 0;
  const int directions[3] = {a, (a + kNumLakeActions - 1) % kNumLakeActions,
                             (a + 1) % kNumLakeActions};
  const double slip = (1.0 - dynamics.success_probability) / 2.0;
  const double probabilities[3] = {dynamics.success_probability, slip, slip};
  const int row = s / map.cols;
  const int col = s % map.cols;
  int count = 0;
  for (int k = 0; k < 3; ++k) {
    if (probabilities[k] == 0.0) continue;
    int r = row + kRowStep[directions[k]];
    int c = col + kColStep[directions[k]];
    if (r < 0 || r >= map.rows || c < 0 || c >= map.cols) {
      r = row;
      c = col;
    }
    const int next = r * map.cols + c;
    double reward = dynamics.reward_frozen;
    switch (map.cells[next]) {
      case 'S':
        reward = dynamics.reward_start;
        break;
      case 'H':
        reward = dynamics.reward_hole;
        break;
      case 'G':
        reward = dynamics.reward_goal;
        break;
    }
    outcomes[count++] = {next, probabilities[k], reward};
  }
  return count;
}

Mdp BuildFrozenLake(const LakeMap& map, const FrozenLakeDynamics& dynamics) {
  std::string error;
  if (!dynamics.IsValid(&error)) throw InvalidInput(error);
  const int S = map.num_cells();
  MdpBuilder builder(S, kNumLakeActions);
  builder.Reserve(static_cast<int64_t>(S) * kNumLakeActions * 3);
  // Action-major order (every state for action 0, then action 1, ...) is the
  // model's row order, so the builder compacts in place without a second copy.
  LakeOutcome outcomes[kMaxLakeOutcomes];
  for (int a = 0; a < kNumLakeActions; ++a) {
    for (int s = 0; s < S; ++s) {
      const int count = LakeOutcomes(map, dynamics, s, a, outcomes);
      for (int k = 0; k < count; ++k) {
        builder.AddTransition(s, a, outcomes[k].next_state,
                              outcomes[k].probability, outcomes[k].reward);
      }
    }
  }
  for (int s = 0; s < S; ++s) {
    if (IsTerminalLakeCell(dynamics, map.cells[s])) builder.SetTerminal(s);
  }
  builder.SetStartState(map.start_state());
  builder.SetActionNames(std::vector<std::string>(kLakeActionNames.begin(),
                                                  kLakeActionNames.end()));
  builder.SetGrid(LakeGridLayout(map));
  return std::move(builder).Build();
}

}  // namespace bellman
