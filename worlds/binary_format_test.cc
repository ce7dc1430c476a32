#include "bellman/worlds/binary_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/same_model.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string Bytes(const Mdp& mdp, std::optional<double> discount = {}) {
  std::string bytes;
  WriteBinaryMdp(mdp, discount,
                 [&](std::string_view piece) { bytes.append(piece); });
  return bytes;
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ParseBinaryMdp(bytes, "t.bmdp");
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

std::string RowsErrorOf(const std::string& bytes, int first, int end) {
  try {
    ParseBinaryRows(bytes, "t.bmdp", first, end);
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

// Little-endian bytes written out by shifts, sharing nothing with the
// writer.
void Append(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>(value >> (8 * i));
}
void AppendDouble(std::string& out, double value) {
  Append(out, std::bit_cast<uint64_t>(value), 8);
}
// Overwrites the `bytes`-byte little-endian number at `offset`.
void Poke(std::string& file, size_t offset, uint64_t value, int bytes) {
  std::string encoded;
  Append(encoded, value, bytes);
  file.replace(offset, bytes, encoded);
}

// The layout of binary_format.h, byte by byte, for that example.
TEST(BinaryFormat, WritesTheDocumentedLayout) {
  std::string expected(
      "\x89"
      "BMDP\r\n\x1a",
      8);
  Append(expected, 1, 4);      // version
  Append(expected, 1 | 2, 4);  // entry rewards, a discount
  Append(expected, 2, 8);      // S
  Append(expected, 2, 8);      // A
  Append(expected, 3, 8);      // E
  Append(expected, 2, 8);      // shown states
  AppendDouble(expected, 0.9);
  Append(expected, 0, 8);
  for (const uint64_t offset : {0, 2, 2, 3, 3}) Append(expected, offset, 8);
  for (const uint64_t next : {0, 1, 1}) Append(expected, next, 4);
  Append(expected, 0, 4);  // padding to 8
  for (const double p : {0.25, 0.75, 1.0}) AppendDouble(expected, p);
  for (const double r : {0.0, 1.0, -1.0}) AppendDouble(expected, r);
  Append(expected, 0, 1);  // terminal flags
  Append(expected, 1, 1);
  Append(expected, 0, 6);
  AppendDouble(expected, 1.0);  // rho
  AppendDouble(expected, 0.0);
  EXPECT_EQ(Bytes(testing::StorageExample(), 0.9), expected);
}

TEST(BinaryFormat, ReadsBackTheSameModel) {
  for (const Mdp& mdp :
       {testing::RandomMdp(50, 3, 4, 5, 7), testing::StorageExample(),
        BuildFrozenLake(FrozenLake8x8Map())}) {
    const std::string bytes = Bytes(mdp, 0.95);
    const ModelFile back = ParseBinaryMdp(bytes, "t.bmdp");
    testing::ExpectSameModel(mdp, back.mdp);
    EXPECT_EQ(back.discount, 0.95);
    EXPECT_EQ(back.mdp.num_shown_states(), mdp.num_shown_states());
  }
  // Rows whose probabilities sum to 1 exactly survive the builder's
  // renormalisation unchanged: writing the model read back gives the same
  // bytes.
  for (const Mdp& mdp :
       {testing::StorageExample(), BuildFrozenLake(FrozenLake8x8Map())}) {
    const std::string bytes = Bytes(mdp);
    EXPECT_EQ(Bytes(ParseBinaryMdp(bytes, "t.bmdp").mdp), bytes);
  }
  EXPECT_FALSE(
      ParseBinaryMdp(Bytes(testing::StorageExample()), "t.bmdp").discount);
}

TEST(BinaryFormat, KeepsNamesAndOneRewardPerRow) {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 1, 0.5, 2.0);
  builder.AddTransition(0, 0, 2, 0.5, 2.0);
  builder.AddTransition(1, 0, 2, 1.0, -1.0);
  builder.AddTransition(0, 1, 0, 1.0, 0.5);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  builder.SetTerminal(2);
  builder.SetStateNames({"far", "near", "goal"});
  builder.SetActionNames({"walk", "rest"});
  const Mdp mdp = std::move(builder).Build();
  ASSERT_TRUE(RowsPayOneReward(mdp));
  const std::string bytes = Bytes(mdp);
  // One reward per row: 6 doubles, not 5 entries' worth plus the rows.
  EXPECT_EQ(bytes[12] & 1, 0);
  testing::ExpectSameModel(mdp, ParseBinaryMdp(bytes, "t.bmdp").mdp);
  EXPECT_FALSE(RowsPayOneReward(testing::StorageExample()));
}

// Every partition of the states into ranges gives the model's own rows,
// reordered state-major: the oracle is the Mdp's arrays.
TEST(BinaryFormat, RowRangesAreTheModelsRows) {
  const Mdp mdp = testing::RandomMdp(37, 3, 4, 4, 11);
  const std::string bytes = Bytes(mdp);
  const int A = mdp.num_actions();
  for (const auto& [first, end] : std::vector<std::pair<int, int>>{
           {0, 37}, {0, 10}, {10, 37}, {5, 5}, {36, 37}, {12, 20}}) {
    const BinaryRows rows = ParseBinaryRows(bytes, "t.bmdp", first, end);
    ASSERT_EQ(rows.row_offsets.size(),
              static_cast<size_t>((end - first) * A + 1));
    for (int s = first; s < end; ++s) {
      EXPECT_EQ(rows.terminal[s - first], mdp.is_terminal(s) ? 1 : 0);
      EXPECT_EQ(rows.start[s - first], mdp.start_distribution()[s]);
      for (int a = 0; a < A; ++a) {
        const int64_t local = static_cast<int64_t>(s - first) * A + a;
        const int64_t row = mdp.row(s, a);
        const int32_t begin = mdp.row_offsets()[row];
        const int32_t size = mdp.row_offsets()[row + 1] - begin;
        ASSERT_EQ(rows.row_offsets[local + 1] - rows.row_offsets[local], size);
        for (int32_t k = 0; k < size; ++k) {
          EXPECT_EQ(rows.next_states[rows.row_offsets[local] + k],
                    mdp.next_states()[begin + k]);
          EXPECT_EQ(rows.probabilities[rows.row_offsets[local] + k],
                    mdp.probabilities()[begin + k]);
        }
        // The same sum of p r in the same order as the builder's.
        EXPECT_EQ(rows.expected_rewards[local], mdp.expected_reward(s, a));
      }
    }
  }
  EXPECT_EQ(RowsErrorOf(bytes, 30, 38),
            "t.bmdp: the rows of states [30, 38) were asked of a model of 37 "
            "states");
}

// The fixed part of testing::StorageExample(): section starts in bytes.
constexpr size_t kOffsets = 64, kNext = 104, kProbabilities = 120,
                 kRewards = 144, kTerminal = 168, kStart = 176, kEnd = 192;

TEST(BinaryFormat, RefusesBadHeaders) {
  const std::string good = Bytes(testing::StorageExample());
  ASSERT_EQ(good.size(), kEnd);
  EXPECT_EQ(ErrorOf(""),
            "t.bmdp: an empty file, not a Bellman binary MDP "
            "(.bmdp) file");
  EXPECT_EQ(ErrorOf("{\"states\": 2}"),
            "t.bmdp: not a Bellman binary MDP (.bmdp) file: it starts 7b 22 "
            "73 74 61 74 65 73, not the magic 89 42 4d 44 50 0d 0a 1a");
  EXPECT_EQ(ErrorOf(good.substr(0, 20)),
            "t.bmdp: truncated: the file ends at byte 20, inside the 64-byte "
            "header");
  std::string bad = good;
  Poke(bad, 8, 2, 4);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: format version 2; this Bellman reads "
            "version 1");
  bad = good;
  Poke(bad, 12, 0x31, 4);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: header: unknown flags 0x30 (the known ones are 0xf)");
  bad = good;
  Poke(bad, 16, 0, 8);
  EXPECT_EQ(ErrorOf(bad), "t.bmdp: header: 0 states, not in [1, 2^31 - 1]");
  bad = good;
  Poke(bad, 24, uint64_t{1} << 40, 8);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: header: 1099511627776 actions, not in [1, 2^31 - 1]");
  bad = good;
  Poke(bad, 40, 3, 8);
  EXPECT_EQ(ErrorOf(bad), "t.bmdp: header: 3 shown states, not in [1, 2]");
  bad = Bytes(testing::StorageExample(), 0.5);
  Poke(bad, 48, std::bit_cast<uint64_t>(1.5), 8);
  EXPECT_EQ(ErrorOf(bad), "t.bmdp: header: discount 1.5 is not in [0, 1]");
  bad = good;
  Poke(bad, 56, 1, 8);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: header: bytes 56 to 63 are reserved and must be 0");
}

// A header that claims a model of exabytes is refused by its size against
// the file's, before anything is allocated, by both readers.
TEST(BinaryFormat, HostileSizesAllocateNothing) {
  std::string bad = Bytes(testing::StorageExample());
  Poke(bad, 16, (uint64_t{1} << 31) - 1, 8);
  Poke(bad, 24, (uint64_t{1} << 31) - 1, 8);
  Poke(bad, 32, uint64_t{1} << 62, 8);
  const std::string message =
      "t.bmdp: truncated: the file ends at byte 192, inside the row offsets "
      "(bytes 64 to 36893488113059364944) of 2147483647 states, 2147483647 "
      "actions and 4611686018427387904 entries";
  EXPECT_EQ(ErrorOf(bad), message);
  EXPECT_EQ(RowsErrorOf(bad, 0, 1), message);
  bad = Bytes(testing::StorageExample());
  Poke(bad, 32, 100, 8);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: header: 100 entries, more than 4 rows of 2 states can "
            "hold");
}

TEST(BinaryFormat, TruncationNamesTheSection) {
  const std::string good = Bytes(testing::StorageExample());
  EXPECT_EQ(ErrorOf(good.substr(0, 130)),
            "t.bmdp: truncated: the file ends at byte 130, inside the "
            "probabilities (bytes 120 to 144) of 2 states, 2 actions and 3 "
            "entries");
  EXPECT_EQ(ErrorOf(good.substr(0, kEnd - 1)),
            "t.bmdp: truncated: the file ends at byte 191, inside the start "
            "distribution (bytes 176 to 192) of 2 states, 2 actions and 3 "
            "entries");
  EXPECT_EQ(ErrorOf(good + "xy"),
            "t.bmdp: 2 bytes after the end of the model at byte 192");
  // Every cut is refused with a message, never a crash.
  for (size_t size = 0; size < good.size(); ++size) {
    EXPECT_THAT(ErrorOf(good.substr(0, size)), StartsWith("t.bmdp: ")) << size;
  }
}

TEST(BinaryFormat, RefusesBadRowsInBothReaders) {
  const std::string good = Bytes(testing::StorageExample());
  const auto expect_both = [&](const std::string& bad,
                               const std::string& message) {
    EXPECT_EQ(ErrorOf(bad), message);
    EXPECT_EQ(RowsErrorOf(bad, 0, 2), message);
  };
  std::string bad = good;
  Poke(bad, kNext + 4, 7, 4);
  expect_both(bad,
              "t.bmdp: state 0, action 0: next state 7 out of range [0, 2) "
              "(next states[1], byte 108)");
  bad = good;
  Poke(bad, kNext + 4, 0, 4);
  expect_both(bad,
              "t.bmdp: state 0, action 0: next state 0 after 0 (next "
              "states[1], byte 108): a row's next states increase");
  bad = good;
  Poke(bad, kProbabilities, std::bit_cast<uint64_t>(-0.25), 8);
  expect_both(bad,
              "t.bmdp: state 0, action 0: probability -0.25 of next state 0 "
              "is not in (0, 1] (probabilities[0], byte 120)");
  bad = good;
  Poke(bad, kProbabilities, std::bit_cast<uint64_t>(0.5), 8);
  expect_both(bad,
              "t.bmdp: state 0, action 0: probabilities sum to 1.25, not 1 "
              "(tolerance 1e-09)");
  EXPECT_THROW(ParseBinaryMdp(bad, "t.bmdp"), ProbabilitySumError);
  bad = good;
  Poke(bad, kRewards + 16, std::bit_cast<uint64_t>(std::nan("")), 8);
  expect_both(bad,
              "t.bmdp: state 0, action 1: reward nan is not finite "
              "(rewards[2], byte 160)");
  bad = good;
  Poke(bad, kTerminal + 1, 0, 1);
  expect_both(bad,
              "t.bmdp: state 1, action 0: no entries, but only a terminal "
              "state's rows are empty");
  bad = good;
  Poke(bad, kTerminal, 1, 1);
  expect_both(bad,
              "t.bmdp: state 0 is terminal but has 2 entries for action 0 "
              "(from entry 0); a terminal state's rows are empty");
  bad = good;
  Poke(bad, kTerminal + 1, 2, 1);
  expect_both(bad,
              "t.bmdp: terminal flag of state 1 is 2, not 0 or 1 (byte "
              "169)");
  bad = good;
  Poke(bad, kOffsets + 16, 1, 8);
  expect_both(bad,
              "t.bmdp: row offsets[2] is 1, less than the 2 before it (byte "
              "80): offsets never decrease");
  bad = good;
  Poke(bad, kOffsets + 32, 2, 8);
  expect_both(bad,
              "t.bmdp: row offsets[4] is 2, not the header's 3 entries (byte "
              "96)");
  bad = good;
  Poke(bad, kStart, std::bit_cast<uint64_t>(2.0), 8);
  expect_both(bad,
              "t.bmdp: start probability of state 0 is 2, not a number in [0, "
              "1] (byte 176)");
  // The whole reader checks that rho sums to 1; a range reader cannot.
  bad = good;
  Poke(bad, kStart, std::bit_cast<uint64_t>(0.5), 8);
  EXPECT_EQ(ErrorOf(bad),
            "t.bmdp: start distribution sums to 0.5, not 1 (tolerance 1e-09)");
  EXPECT_EQ(RowsErrorOf(bad, 0, 2), "no error");
}

TEST(BinaryFormat, RefusesTruncatedNames) {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.SetTerminal(1);
  builder.SetStateNames({"here", "there"});
  const std::string good = Bytes(std::move(builder).Build());
  EXPECT_EQ(ParseBinaryMdp(good, "t.bmdp").mdp.state_name(1), "there");
  const size_t names = good.size() - 17;  // two lengths, 9 bytes of names
  EXPECT_EQ(ErrorOf(good.substr(0, good.size() - 2)),
            "t.bmdp: truncated: the file ends at byte " +
                std::to_string(good.size() - 2) +
                ", inside state name 1 (from "
                "byte " +
                std::to_string(names + 8) + ")");
  std::string bad = good;
  Poke(bad, names, 0xffffffff, 4);
  EXPECT_THAT(ErrorOf(bad), HasSubstr("inside state name 0"));
}

}  // namespace
}  // namespace bellman
