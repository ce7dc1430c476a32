#include "bellman/worlds/binary_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/model_sources.h"

namespace bellman {
namespace {

using internal::ByteSource;
using internal::StrFormat;
using ull = unsigned long long;

constexpr char kMagic[8] = {'\x89', 'B', 'M', 'D', 'P', '\r', '\n', '\x1a'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kEntryRewards = 1;
constexpr uint32_t kDiscount = 2;
constexpr uint32_t kStateNames = 4;
constexpr uint32_t kActionNames = 8;
constexpr uint32_t kKnownFlags =
    kEntryRewards | kDiscount | kStateNames | kActionNames;
constexpr uint64_t kHeaderBytes = 64;
constexpr uint64_t kMaxCount = std::numeric_limits<int32_t>::max();
// Rows and entries are read in pieces of about this many, so that reading
// a huge model needs little memory beyond the model itself.
constexpr int kStatesPerPiece = 1 << 16;
constexpr int64_t kEntriesPerPiece = 1 << 16;

// Where each section starts, from the header's sizes.
struct Layout {
  uint64_t offsets = kHeaderBytes;
  uint64_t next_states = 0;
  uint64_t probabilities = 0;
  uint64_t rewards = 0;
  uint64_t terminal = 0;
  uint64_t start = 0;
  uint64_t names = 0;  // the end of the fixed part
};

// One row as the file holds it, checked.
struct RowView {
  int s = 0;
  int a = 0;
  std::span<const uint32_t> next_states;
  std::span<const double> probabilities;
  // Per entry, or one reward repeated for every entry.
  std::span<const double> entry_rewards;
  double row_reward = 0.0;
  double reward(size_t k) const {
    return entry_rewards.empty() ? row_reward : entry_rewards[k];
  }
};

class BinaryReader {
 public:
  BinaryReader(const ByteSource& source, double row_sum_tolerance)
      : source_(source), tolerance_(row_sum_tolerance) {
    ReadHeader();
  }

  const BinaryMdpHeader& header() const { return header_; }
  const Layout& layout() const { return layout_; }
  uint64_t num_rows() const { return rows_; }

  [[noreturn]] void Fail(const std::string& message) const {
    throw InvalidInput(source_.name() + ": " + message);
  }

  // Offsets [row, row + count), checked against each other, the entry count
  // and the ends of the array.
  std::vector<uint64_t> ReadOffsets(uint64_t row, size_t count) const {
    std::vector<uint64_t> offsets(count);
    internal::ReadValues(source_, layout_.offsets + 8 * row,
                         std::endian::little, offsets.data(), count);
    const uint64_t E = static_cast<uint64_t>(header_.num_entries);
    for (size_t i = 0; i < count; ++i) {
      const uint64_t at = row + i;
      const ull byte = layout_.offsets + 8 * at;
      if (at == 0 && offsets[i] != 0) {
        Fail(StrFormat("row offsets[0] is %llu, not 0 (byte %llu)",
                       static_cast<ull>(offsets[i]), byte));
      }
      if (at == rows_ && offsets[i] != E) {
        Fail(
            StrFormat("row offsets[%llu] is %llu, not the header's %llu "
                      "entries (byte %llu)",
                      static_cast<ull>(at), static_cast<ull>(offsets[i]),
                      static_cast<ull>(E), byte));
      }
      if (offsets[i] > E) {
        Fail(
            StrFormat("row offsets[%llu] is %llu, past the header's %llu "
                      "entries (byte %llu)",
                      static_cast<ull>(at), static_cast<ull>(offsets[i]),
                      static_cast<ull>(E), byte));
      }
      if (i > 0 && offsets[i] < offsets[i - 1]) {
        Fail(
            StrFormat("row offsets[%llu] is %llu, less than the %llu before "
                      "it (byte %llu): offsets never decrease",
                      static_cast<ull>(at), static_cast<ull>(offsets[i]),
                      static_cast<ull>(offsets[i - 1]), byte));
      }
    }
    return offsets;
  }

  // The terminal flags of states [first, end), each 0 or 1.
  std::vector<uint8_t> ReadTerminal(int first, int end) const {
    std::vector<uint8_t> flags(static_cast<size_t>(end - first));
    source_.Read(layout_.terminal + first, flags.data(), flags.size());
    for (size_t i = 0; i < flags.size(); ++i) {
      if (flags[i] > 1) {
        Fail(
            StrFormat("terminal flag of state %d is %d, not 0 or 1 (byte "
                      "%llu)",
                      first + static_cast<int>(i), flags[i],
                      static_cast<ull>(layout_.terminal + first + i)));
      }
    }
    return flags;
  }

  // The start probabilities of states [first, end), each in [0, 1].
  std::vector<double> ReadStart(int first, int end) const {
    std::vector<double> start(static_cast<size_t>(end - first));
    internal::ReadValues(source_, layout_.start + 8 * uint64_t(first),
                         std::endian::little, start.data(), start.size());
    for (size_t i = 0; i < start.size(); ++i) {
      if (!(start[i] >= 0.0 && start[i] <= 1.0)) {
        Fail(
            StrFormat("start probability of state %d is %s, not a number in "
                      "[0, 1] (byte %llu)",
                      first + static_cast<int>(i),
                      internal::FormatNumber(start[i]).c_str(),
                      static_cast<ull>(layout_.start + 8 * (first + i))));
      }
    }
    return start;
  }

  // Calls visit(RowView) for the rows of action `a` and states [first, end)
  // in order, each checked; `terminal[s - first]` is state s's flag.
  template <typename Visit>
  void ForEachRow(int a, int first, int end, std::span<const uint8_t> terminal,
                  Visit&& visit) const {
    const uint64_t S = static_cast<uint64_t>(header_.num_states);
    std::vector<uint32_t> next;
    std::vector<double> probabilities, rewards;
    for (int piece = first; piece < end; piece += kStatesPerPiece) {
      const int piece_end = std::min(end, piece + kStatesPerPiece);
      const std::vector<uint64_t> offsets = ReadOffsets(
          a * S + piece, static_cast<size_t>(piece_end - piece) + 1);
      // Groups of whole rows of at most kEntriesPerPiece entries (or one
      // longer row), read in one go.
      int s = piece;
      while (s < piece_end) {
        int group_end = s + 1;
        while (group_end < piece_end &&
               offsets[group_end + 1 - piece] - offsets[s - piece] <=
                   static_cast<uint64_t>(kEntriesPerPiece)) {
          ++group_end;
        }
        const uint64_t begin = offsets[s - piece];
        const size_t count =
            static_cast<size_t>(offsets[group_end - piece] - begin);
        next.resize(count);
        probabilities.resize(count);
        internal::ReadValues(source_, layout_.next_states + 4 * begin,
                             std::endian::little, next.data(), count);
        internal::ReadValues(source_, layout_.probabilities + 8 * begin,
                             std::endian::little, probabilities.data(), count);
        if (header_.entry_rewards) {
          rewards.resize(count);
          internal::ReadValues(source_, layout_.rewards + 8 * begin,
                               std::endian::little, rewards.data(), count);
        } else {
          rewards.resize(static_cast<size_t>(group_end - s));
          internal::ReadValues(source_, layout_.rewards + 8 * (a * S + s),
                               std::endian::little, rewards.data(),
                               rewards.size());
        }
        for (int state = s; state < group_end; ++state) {
          const uint64_t row_begin = offsets[state - piece];
          const size_t from = static_cast<size_t>(row_begin - begin);
          const size_t size =
              static_cast<size_t>(offsets[state + 1 - piece] - row_begin);
          RowView row{.s = state,
                      .a = a,
                      .next_states = {next.data() + from, size},
                      .probabilities = {probabilities.data() + from, size}};
          if (header_.entry_rewards) {
            row.entry_rewards = {rewards.data() + from, size};
          } else {
            row.row_reward = rewards[state - s];
          }
          CheckRow(row, row_begin, terminal[state - first] != 0);
          visit(row);
        }
        s = group_end;
      }
    }
  }

 private:
  void ReadHeader();
  void CheckRow(const RowView& row, uint64_t first_entry, bool terminal) const;

  const ByteSource& source_;
  double tolerance_;
  BinaryMdpHeader header_;
  Layout layout_;
  uint64_t rows_ = 0;
};

void BinaryReader::ReadHeader() {
  const uint64_t size = source_.Size();
  char magic[8] = {};
  source_.Read(0, magic, std::min<uint64_t>(size, 8));
  if (size < 8 || !std::equal(magic, magic + 8, kMagic)) {
    std::string start;
    for (uint64_t i = 0; i < std::min<uint64_t>(size, 8); ++i) {
      start += StrFormat(" %02x", static_cast<unsigned char>(magic[i]));
    }
    Fail(size == 0 ? "an empty file, not a Bellman binary MDP (.bmdp) file"
                   : "not a Bellman binary MDP (.bmdp) file: it starts" +
                         start + ", not the magic 89 42 4d 44 50 0d 0a 1a");
  }
  if (size < kHeaderBytes) {
    Fail(
        StrFormat("truncated: the file ends at byte %llu, inside the %llu-byte "
                  "header",
                  static_cast<ull>(size), static_cast<ull>(kHeaderBytes)));
  }
  uint32_t words[2];
  uint64_t counts[4];
  double discount;
  uint64_t reserved;
  internal::ReadValues(source_, 8, std::endian::little, words, 2);
  internal::ReadValues(source_, 16, std::endian::little, counts, 4);
  internal::ReadValues(source_, 48, std::endian::little, &discount, 1);
  internal::ReadValues(source_, 56, std::endian::little, &reserved, 1);
  const uint32_t version = words[0];
  const uint32_t flags = words[1];
  if (version != kVersion) {
    Fail(StrFormat("format version %u; this Bellman reads version %u", version,
                   kVersion));
  }
  if ((flags & ~kKnownFlags) != 0) {
    Fail(StrFormat("header: unknown flags 0x%x (the known ones are 0x%x)",
                   flags & ~kKnownFlags, kKnownFlags));
  }
  const auto [S, A, E, shown] =
      std::tuple(counts[0], counts[1], counts[2], counts[3]);
  if (S < 1 || S > kMaxCount) {
    Fail(StrFormat("header: %llu states, not in [1, 2^31 - 1]",
                   static_cast<ull>(S)));
  }
  if (A < 1 || A > kMaxCount) {
    Fail(StrFormat("header: %llu actions, not in [1, 2^31 - 1]",
                   static_cast<ull>(A)));
  }
  if (shown < 1 || shown > S) {
    Fail(StrFormat("header: %llu shown states, not in [1, %llu]",
                   static_cast<ull>(shown), static_cast<ull>(S)));
  }
  rows_ = S * A;  // < 2^62
  // No more entries than a dense matrix has, which keeps every size below
  // 2^93 bytes: exact in the 128-bit sums below.
  if (E / S > rows_) {
    Fail(StrFormat(
        "header: %llu entries, more than %llu rows of %llu states "
        "can hold",
        static_cast<ull>(E), static_cast<ull>(rows_), static_cast<ull>(S)));
  }
  if ((flags & kDiscount) != 0 && !(discount >= 0.0 && discount <= 1.0)) {
    Fail("header: discount " + internal::FormatNumber(discount) +
         " is not in [0, 1]");
  }
  if (reserved != 0) Fail("header: bytes 56 to 63 are reserved and must be 0");

  // The sections in order, and where the file ends among them.
  using u128 = unsigned __int128;
  const u128 reward_count = (flags & kEntryRewards) ? E : rows_;
  const struct {
    const char* name;
    u128 bytes;
  } sections[] = {{"row offsets", 8 * (u128(rows_) + 1)},
                  {"next states", 4 * u128(E)},
                  {"probabilities", 8 * u128(E)},
                  {"rewards", 8 * reward_count},
                  {"terminal flags", u128(S)},
                  {"start distribution", 8 * u128(S)}};
  u128 at = kHeaderBytes;
  uint64_t* starts[] = {&layout_.offsets,       &layout_.next_states,
                        &layout_.probabilities, &layout_.rewards,
                        &layout_.terminal,      &layout_.start};
  for (size_t k = 0; k < std::size(sections); ++k) {
    const u128 end = at + sections[k].bytes;
    if (end > size) {
      Fail(StrFormat(
          "truncated: the file ends at byte %llu, inside the %s "
          "(bytes %.0Lf to %.0Lf) of %llu states, %llu actions "
          "and %llu entries",
          static_cast<ull>(size), sections[k].name,
          static_cast<long double>(at), static_cast<long double>(end),
          static_cast<ull>(S), static_cast<ull>(A), static_cast<ull>(E)));
    }
    *starts[k] = static_cast<uint64_t>(at);
    at = (end + 7) / 8 * 8;
  }
  layout_.names = layout_.start + 8 * S;

  header_.num_states = static_cast<int>(S);
  header_.num_actions = static_cast<int>(A);
  header_.num_entries = static_cast<int64_t>(E);
  header_.num_shown_states = static_cast<int>(shown);
  header_.entry_rewards = (flags & kEntryRewards) != 0;
  if ((flags & kDiscount) != 0) header_.discount = discount;
  header_.state_names = (flags & kStateNames) != 0;
  header_.action_names = (flags & kActionNames) != 0;
}

void BinaryReader::CheckRow(const RowView& row, uint64_t first_entry,
                            bool terminal) const {
  const size_t size = row.next_states.size();
  if (terminal) {
    if (size > 0) {
      Fail(
          StrFormat("state %d is terminal but has %zu entries for action %d "
                    "(from entry %llu); a terminal state's rows are empty",
                    row.s, size, row.a, static_cast<ull>(first_entry)));
    }
    return;
  }
  if (size == 0) {
    Fail(
        StrFormat("state %d, action %d: no entries, but only a terminal "
                  "state's rows are empty",
                  row.s, row.a));
  }
  const uint64_t S = static_cast<uint64_t>(header_.num_states);
  double sum = 0.0;
  for (size_t k = 0; k < size; ++k) {
    const ull entry = first_entry + k;
    const uint32_t next = row.next_states[k];
    if (next >= S) {
      Fail(
          StrFormat("state %d, action %d: next state %u out of range [0, "
                    "%llu) (next states[%llu], byte %llu)",
                    row.s, row.a, next, static_cast<ull>(S), entry,
                    static_cast<ull>(layout_.next_states + 4 * entry)));
    }
    if (k > 0 && next <= row.next_states[k - 1]) {
      Fail(
          StrFormat("state %d, action %d: next state %u after %u (next "
                    "states[%llu], byte %llu): a row's next states increase",
                    row.s, row.a, next, row.next_states[k - 1], entry,
                    static_cast<ull>(layout_.next_states + 4 * entry)));
    }
    const double p = row.probabilities[k];
    if (!(p > 0.0 && p <= 1.0)) {
      Fail(StrFormat(
          "state %d, action %d: probability %s of next state %u "
          "is not in (0, 1] (probabilities[%llu], byte %llu)",
          row.s, row.a, internal::FormatNumber(p).c_str(), next, entry,
          static_cast<ull>(layout_.probabilities + 8 * entry)));
    }
    sum += p;
    if (!std::isfinite(row.reward(k))) {
      const ull index = row.entry_rewards.empty()
                            ? static_cast<ull>(row.a) * S + row.s
                            : entry;
      Fail(
          StrFormat("state %d, action %d: reward %s is not finite "
                    "(rewards[%llu], byte %llu)",
                    row.s, row.a, internal::FormatNumber(row.reward(k)).c_str(),
                    index, static_cast<ull>(layout_.rewards + 8 * index)));
    }
  }
  if (!(std::abs(sum - 1.0) <= tolerance_)) {
    throw ProbabilitySumError(
        source_.name() +
        StrFormat(": state %d, action %d: probabilities sum to %s, not 1 "
                  "(tolerance %s)",
                  row.s, row.a, internal::FormatNumber(sum).c_str(),
                  internal::FormatNumber(tolerance_).c_str()));
  }
}

// The names after the fixed part, and nothing after them.
void ReadNames(const ByteSource& source, const BinaryReader& reader,
               MdpBuilder& builder) {
  const BinaryMdpHeader& header = reader.header();
  const uint64_t begin = reader.layout().names;
  std::string bytes(static_cast<size_t>(source.Size() - begin), '\0');
  source.Read(begin, bytes.data(), bytes.size());
  size_t at = 0;
  const auto read_names = [&](int count, const char* what) {
    // Each name takes at least its 4-byte length: the count is checked
    // against the bytes left before anything is reserved.
    if (uint64_t(count) * 4 > bytes.size() - at) {
      reader.Fail(
          StrFormat("truncated: the file ends at byte %llu, before "
                    "the %d %s names it declares (from byte %llu)",
                    static_cast<ull>(source.Size()), count, what,
                    static_cast<ull>(begin + at)));
    }
    std::vector<std::string> names;
    names.reserve(static_cast<size_t>(count));
    for (int i = 0; i < count; ++i) {
      uint32_t length = 0;
      if (bytes.size() - at >= 4) {
        std::memcpy(&length, bytes.data() + at, 4);
        internal::SwapToOrder(std::span<uint32_t>(&length, 1),
                              std::endian::little);
      }
      if (bytes.size() - at < 4 || bytes.size() - at - 4 < length) {
        reader.Fail(
            StrFormat("truncated: the file ends at byte %llu, inside "
                      "%s name %d (from byte %llu)",
                      static_cast<ull>(source.Size()), what, i,
                      static_cast<ull>(begin + at)));
      }
      names.emplace_back(bytes.data() + at + 4, length);
      at += 4 + length;
    }
    return names;
  };
  if (header.state_names) {
    builder.SetStateNames(read_names(header.num_states, "state"));
  }
  if (header.action_names) {
    builder.SetActionNames(read_names(header.num_actions, "action"));
  }
  if (at != bytes.size()) {
    reader.Fail(StrFormat("%llu bytes after the end of the model at byte %llu",
                          static_cast<ull>(bytes.size() - at),
                          static_cast<ull>(begin + at)));
  }
}

ModelFile ReadWhole(const ByteSource& source, double row_sum_tolerance) {
  const BinaryReader reader(source, row_sum_tolerance);
  const BinaryMdpHeader& header = reader.header();
  const int S = header.num_states;
  const int A = header.num_actions;
  if (header.num_entries >= static_cast<int64_t>(kMaxCount)) {
    reader.Fail(
        StrFormat("%lld entries, more than one process's model holds "
                  "(2^31 - 1); the engines that read a file in row "
                  "ranges can take it",
                  static_cast<long long>(header.num_entries)));
  }
  // Checked first: bytes that no section holds need not be read.
  if (!header.state_names && !header.action_names &&
      source.Size() > reader.layout().names) {
    reader.Fail(
        StrFormat("%llu bytes after the end of the model at byte %llu",
                  static_cast<ull>(source.Size() - reader.layout().names),
                  static_cast<ull>(reader.layout().names)));
  }
  // The builder's 20 bytes an entry, the rows' offsets and rewards, a
  // planner's few vectors a state, and the names twice (read, then kept).
  const double names_bytes =
      static_cast<double>(source.Size() - reader.layout().names);
  CheckFitsInMemory(20.0 * header.num_entries +
                        16.0 * static_cast<double>(reader.num_rows()) +
                        48.0 * S + 2.0 * names_bytes,
                    source.name(),
                    StrFormat("its model of %d states and %lld transitions", S,
                              static_cast<long long>(header.num_entries)));
  MdpBuilder builder(S, A);
  builder.SetContext(source.name());
  builder.SetRowSumTolerance(row_sum_tolerance);
  builder.Reserve(header.num_entries);
  const std::vector<uint8_t> terminal = reader.ReadTerminal(0, S);
  for (int s = 0; s < S; ++s) {
    if (terminal[s]) builder.SetTerminal(s);
  }
  for (int a = 0; a < A; ++a) {
    reader.ForEachRow(a, 0, S, terminal, [&](const RowView& row) {
      for (size_t k = 0; k < row.next_states.size(); ++k) {
        builder.AddTransition(row.s, row.a,
                              static_cast<int>(row.next_states[k]),
                              row.probabilities[k], row.reward(k));
      }
    });
  }
  builder.SetStartDistribution(reader.ReadStart(0, S));
  builder.SetNumShownStates(header.num_shown_states);
  ReadNames(source, reader, builder);
  return ModelFile(std::move(builder).Build(), header.discount, {});
}

BinaryRows ReadRows(const ByteSource& source, int first_state, int end_state,
                    double row_sum_tolerance) {
  const BinaryReader reader(source, row_sum_tolerance);
  BinaryRows rows;
  rows.header = reader.header();
  const int S = rows.header.num_states;
  const int A = rows.header.num_actions;
  if (!(0 <= first_state && first_state <= end_state && end_state <= S)) {
    throw InvalidInput(StrFormat(
        "%s: the rows of states [%d, %d) were asked of a model of %d states",
        source.name().c_str(), first_state, end_state, S));
  }
  rows.first_state = first_state;
  rows.end_state = end_state;
  const int n = end_state - first_state;
  const int64_t num_rows = static_cast<int64_t>(n) * A;
  const std::string range =
      StrFormat("the rows of states [%d, %d)", first_state, end_state);
  // The range's rows and states before any of them is allocated (a file of
  // empty rows holds billions of them in little disk); its entries once the
  // offsets have counted them.
  CheckFitsInMemory(24.0 * num_rows + 9.0 * n, source.name(), range);
  rows.terminal = reader.ReadTerminal(first_state, end_state);
  rows.start = reader.ReadStart(first_state, end_state);
  // Each row's length from the offsets of its action's block, into place
  // state-major; the sum gives the range's entries before they are
  // allocated.
  rows.row_offsets.assign(static_cast<size_t>(num_rows) + 1, 0);
  for (int a = 0; a < A; ++a) {
    const std::vector<uint64_t> offsets = reader.ReadOffsets(
        static_cast<uint64_t>(a) * S + first_state, static_cast<size_t>(n) + 1);
    for (int i = 0; i < n; ++i) {
      rows.row_offsets[static_cast<size_t>(i) * A + a + 1] =
          static_cast<int64_t>(offsets[i + 1] - offsets[i]);
    }
  }
  for (int64_t r = 0; r < num_rows; ++r) {
    rows.row_offsets[r + 1] += rows.row_offsets[r];
  }
  const int64_t entries = rows.row_offsets.back();
  CheckFitsInMemory(12.0 * entries + 16.0 * num_rows + 9.0 * n, source.name(),
                    range);
  rows.next_states.resize(static_cast<size_t>(entries));
  rows.probabilities.resize(static_cast<size_t>(entries));
  rows.expected_rewards.assign(static_cast<size_t>(num_rows), 0.0);
  for (int a = 0; a < A; ++a) {
    reader.ForEachRow(
        a, first_state, end_state, rows.terminal, [&](const RowView& row) {
          const int64_t local =
              static_cast<int64_t>(row.s - first_state) * A + row.a;
          int64_t at = rows.row_offsets[local];
          double reward = 0.0;
          for (size_t k = 0; k < row.next_states.size(); ++k, ++at) {
            rows.next_states[at] = static_cast<int32_t>(row.next_states[k]);
            rows.probabilities[at] = row.probabilities[k];
            reward += row.probabilities[k] * row.reward(k);
          }
          rows.expected_rewards[local] = reward;
        });
  }
  return rows;
}

// Whether a name differs from the one the model gives when it has none.
bool HasOwnNames(int count, const std::function<std::string(int)>& name,
                 char prefix) {
  for (int i = 0; i < count; ++i) {
    if (name(i) != StrFormat("%c%d", prefix, i)) return true;
  }
  return false;
}

}  // namespace

bool RowsPayOneReward(const Mdp& mdp) {
  const std::span<const int32_t> offsets = mdp.row_offsets();
  const EntryRewards rewards = mdp.rewards();
  for (size_t row = 0; row + 1 < offsets.size(); ++row) {
    for (int32_t k = offsets[row] + 1; k < offsets[row + 1]; ++k) {
      if (rewards[k] != rewards[offsets[row]]) return false;
    }
  }
  return true;
}

void WriteBinaryMdp(const Mdp& mdp, std::optional<double> discount,
                    const ByteSink& sink) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const bool entry_rewards = !RowsPayOneReward(mdp);
  const bool state_names = HasOwnNames(
      S, [&](int s) { return mdp.state_name(s); }, 's');
  const bool action_names = HasOwnNames(
      A, [&](int a) { return mdp.action_name(a); }, 'a');
  internal::ChunkedWriter out(sink, std::endian::little);
  out.PutBytes(std::string_view(kMagic, 8));
  out.Put<uint32_t>(kVersion);
  out.Put<uint32_t>(
      (entry_rewards ? kEntryRewards : 0) | (discount ? kDiscount : 0) |
      (state_names ? kStateNames : 0) | (action_names ? kActionNames : 0));
  out.Put<uint64_t>(static_cast<uint64_t>(S));
  out.Put<uint64_t>(static_cast<uint64_t>(A));
  out.Put<uint64_t>(static_cast<uint64_t>(mdp.num_entries()));
  out.Put<uint64_t>(static_cast<uint64_t>(mdp.num_shown_states()));
  out.Put<double>(discount.value_or(0.0));
  out.Put<uint64_t>(0);
  for (const int32_t offset : mdp.row_offsets()) {
    out.Put<uint64_t>(static_cast<uint64_t>(offset));
  }
  // Next states are >= 0: the same bits as u32.
  const std::span<const int32_t> next = mdp.next_states();
  out.PutArray(std::span<const uint32_t>(
      reinterpret_cast<const uint32_t*>(next.data()), next.size()));
  out.PadTo8();
  out.PutArray(mdp.probabilities());
  if (entry_rewards) {
    // The model may keep them per next state: written through a piece at a
    // time.
    const EntryRewards rewards = mdp.rewards();
    std::array<double, 4096> piece;
    for (int64_t k = 0; k < rewards.size(); k += piece.size()) {
      const int64_t count = std::min<int64_t>(piece.size(), rewards.size() - k);
      for (int64_t i = 0; i < count; ++i) piece[i] = rewards[k + i];
      out.PutArray(std::span<const double>(piece.data(), count));
    }
  } else {
    const std::span<const int32_t> offsets = mdp.row_offsets();
    for (size_t row = 0; row + 1 < offsets.size(); ++row) {
      out.Put<double>(
          offsets[row] < offsets[row + 1] ? mdp.rewards()[offsets[row]] : 0.0);
    }
  }
  out.PutArray(mdp.terminal_flags());
  out.PadTo8();
  out.PutArray(mdp.start_distribution());
  const auto put_name = [&](const std::string& name) {
    out.Put<uint32_t>(static_cast<uint32_t>(name.size()));
    out.PutBytes(name);
  };
  if (state_names) {
    for (int s = 0; s < S; ++s) put_name(mdp.state_name(s));
  }
  if (action_names) {
    for (int a = 0; a < A; ++a) put_name(mdp.action_name(a));
  }
  out.Flush();
}

ModelFile ReadBinaryMdp(const std::string& path, double row_sum_tolerance) {
  return ReadWhole(ByteSource::File(path), row_sum_tolerance);
}

ModelFile ParseBinaryMdp(std::string_view bytes, const std::string& source,
                         double row_sum_tolerance) {
  return ReadWhole(ByteSource::Memory(bytes, source), row_sum_tolerance);
}

BinaryMdpHeader ReadBinaryMdpHeader(const std::string& path) {
  return BinaryReader(ByteSource::File(path), 1e-9).header();
}

BinaryRows ReadBinaryRows(const std::string& path, int first_state,
                          int end_state, double row_sum_tolerance) {
  return ReadRows(ByteSource::File(path), first_state, end_state,
                  row_sum_tolerance);
}

BinaryRows ParseBinaryRows(std::string_view bytes, const std::string& source,
                           int first_state, int end_state,
                           double row_sum_tolerance) {
  return ReadRows(ByteSource::Memory(bytes, source), first_state, end_state,
                  row_sum_tolerance);
}

}  // namespace bellman
