#include "bellman/worlds/csv_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/same_model.h"
#include "bellman/worlds/mdp_json.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text) {
  try {
    ParseMdpCsv(text, "t.csv");
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

// The MDP of mdp/mdp.h, as built by hand.
Mdp WalkModel() {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 1, 0.5, 0.0);
  builder.AddTransition(0, 0, 2, 0.5, 1.0);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  builder.AddTransition(0, 1, 0, 1.0, 0.0);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  builder.SetTerminal(2);
  builder.SetStateNames({"far", "near", "goal"});
  builder.SetActionNames({"walk", "rest"});
  return std::move(builder).Build();
}

// The example of the header, written from the format's documentation.
TEST(CsvFormatTest, ReadsTheDocumentedExample) {
  const Mdp mdp = ParseMdpCsv(R"(s,a,s',p,r
start,far,1
far,walk,near,0.5,0
far,walk,goal,0.5,1
near,walk,goal,1,1
far,rest,far,1,0
near,rest,far,1,0
)",
                              "walk.csv");
  testing::ExpectSameModel(WalkModel(), mdp);
}

TEST(CsvFormatTest, IndicesQuotesCommentsAndStartRows) {
  const Mdp mdp = ParseMdpCsv(
      "# a comment\r\ns, a, s', p, r\r\n\r\nstart,1,0.25\nstart,0,0.75\n"
      "0,0,1,1,2\n1,0,2,0.5,-1\n1,0,2,0.5,3\n",
      "t.csv");
  ASSERT_EQ(mdp.num_states(), 3);
  EXPECT_EQ(mdp.num_actions(), 1);
  EXPECT_TRUE(mdp.is_terminal(2));
  EXPECT_EQ(mdp.start_distribution()[0], 0.75);
  // Two rows of one outcome merge: probabilities add, rewards average.
  EXPECT_EQ(mdp.expected_reward(1, 0), 1.0);
  const Mdp named = ParseMdpCsv(
      "s,a,s',p,r\n\"far, away\",\"say \"\"go\"\"\",goal,1,1\n", "t.csv");
  EXPECT_EQ(named.state_name(0), "far, away");
  EXPECT_EQ(named.action_name(0), "say \"go\"");
  EXPECT_TRUE(named.is_terminal(1));
}

TEST(CsvFormatTest, LocatedErrors) {
  EXPECT_EQ(ErrorOf("s,a,p\n"),
            "t.csv:1: expected the header s,a,s',p,r, got 's,a,p'");
  EXPECT_EQ(ErrorOf(""),
            "t.csv: no header line; a CSV MDP starts with s,a,s',p,r");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n"), "t.csv: no transition rows");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,1,1.5,0\n"),
            "t.csv:2: expected a probability in [0, 1], got '1.5'");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,1,1,x\n"),
            "t.csv:2: expected a reward (a finite number), got 'x'");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,1,1\n"),
            "t.csv:2: expected 5 fields s,a,s',p,r (or 3: start,STATE,P), "
            "got 4");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,far,1,0\n"),
            "t.csv:2: state 'far' is a name, but line 2 gave an index; use "
            "names or indices for every state, not both");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,1,0.5,0\n"),
            "t.csv: state 0, action 0: probabilities sum to 0.5, not 1 "
            "(tolerance 1e-09)");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\nstart,0,1\nstart,0,1\n0,0,1,1,0\n"),
            "t.csv:3: a second start row for state '0' (the first is on line "
            "2)");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n\"far,0,1,1,0\n"),
            "t.csv:2: a quoted field has no closing quote");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n,0,1,1,0\n"), "t.csv:2: empty state field");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n2000000000,0,0,1,0\n"),
            "t.csv: state 1 appears in no row, but the largest state index is "
            "2000000000; with indices, every one from 0 to the largest "
            "appears");
}

TEST(CsvFormatTest, RoundTripGivesTheSameModel) {
  for (const uint64_t seed : {4u, 5u}) {
    const Mdp original = testing::RandomMdp(9, 2, 4, 3, seed);
    std::vector<std::string> warnings;
    testing::ExpectSameModel(
        original, ParseMdpCsv(WriteMdpCsv(original, &warnings), "back.csv"));
    EXPECT_TRUE(warnings.empty());
  }
  std::vector<std::string> warnings;
  testing::ExpectSameModel(
      WalkModel(), ParseMdpCsv(WriteMdpCsv(WalkModel(), &warnings), "w.csv"));
}

TEST(CsvFormatTest, IntegerNamesAreWrittenAsIndices) {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.SetTerminal(1);
  builder.SetStateNames({"7", "goal"});
  std::vector<std::string> warnings;
  const std::string text = WriteMdpCsv(std::move(builder).Build(), &warnings);
  EXPECT_THAT(text, HasSubstr("\n0,a0,1,1,1\n"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("'7' cannot be a name"));
}

TEST(MdpJsonWriterTest, RoundTripGivesTheSameModel) {
  for (const uint64_t seed : {6u, 7u}) {
    const Mdp original = testing::RandomMdp(8, 3, 3, 1, seed);
    testing::ExpectSameModel(original,
                             ParseMdpJson(WriteMdpJson(original), "back.json"));
  }
  testing::ExpectSameModel(WalkModel(),
                           ParseMdpJson(WriteMdpJson(WalkModel()), "w.json"));
}

TEST(CsvFormatTest, RefusesNumbersThatAreNotIndices) {
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n-1,0,0,1,1\n"),
            "t.csv:2: state index '-1' is negative");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,0,1.5,1,1\n"),
            "t.csv:2: state '1.5' is a number but not an index (digits only: "
            "0, 1, 2, ...)");
  EXPECT_EQ(ErrorOf("s,a,s',p,r\n0,-2,0,1,1\n"),
            "t.csv:2: action index '-2' is negative");
}

TEST(CsvFormatTest, RefusesControlBytesAtTheirLine) {
  EXPECT_EQ(ErrorOf(std::string("s,a,s',p,r\na,go,b,1,0\nb,go\x01,a,1,0\n")),
            "t.csv:3: byte 0x01 is a control code; a CSV file is text");
  EXPECT_EQ(ErrorOf(std::string("s,a,s',p,r\n\x7f"
                                "ELF,0,0,1,0\n")),
            "t.csv:2: byte 0x7f is a control code; a CSV file is text");
}

}  // namespace
}  // namespace bellman
