#include "bellman/worlds/cassandra_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/same_model.h"

namespace bellman {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// P(s'|s,a) of a model, 0 where nothing is stored.
double P(const Mdp& mdp, int s, int a, int next) {
  const int64_t row = mdp.row(s, a);
  for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
       ++k) {
    if (mdp.next_states()[k] == next) return mdp.probabilities()[k];
  }
  return 0.0;
}

double R(const Mdp& mdp, int s, int a, int next) {
  const int64_t row = mdp.row(s, a);
  for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
       ++k) {
    if (mdp.next_states()[k] == next) return mdp.rewards()[k];
  }
  return 0.0;
}

std::vector<double> Start(const Mdp& mdp) {
  return {mdp.start_distribution().begin(), mdp.start_distribution().end()};
}

// The source root: BELLMAN_SOURCE_DIR under CTest, else found from this
// file's path.
std::filesystem::path SourceDir() {
  const char* root = std::getenv("BELLMAN_SOURCE_DIR");
  return root != nullptr
             ? std::filesystem::path(root)
             : std::filesystem::path(__FILE__).parent_path().parent_path();
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseCassandra(text, "t.mdp");
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

// The example of the header, written from the format's documentation: the
// MDP of mdp/mdp.h with costs.
TEST(CassandraFormatTest, ReadsTheDocumentedExample) {
  const ModelFile file = ParseCassandra(R"(discount: 0.95
values: cost               # every R below is a cost: reward = -value
states: far near goal
actions: walk rest
start: far
T: walk : far : near 0.5
T: walk : far : goal 0.5
T: walk : near
0.0 0.0 1.0
T: rest
1.0 0.0 0.0
1.0 0.0 0.0
0.0 0.0 1.0
T: * : goal : goal 1.0      # overrides the rows above for the goal
R: walk : far : goal : * -1.0
R: walk : near : goal : * -1.0
)",
                                        "walk.mdp");
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 1, 0.5, 0.0);
  builder.AddTransition(0, 0, 2, 0.5, 1.0);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  builder.AddTransition(0, 1, 0, 1.0, 0.0);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  builder.SetTerminal(2);
  builder.SetStateNames({"far", "near", "goal"});
  builder.SetActionNames({"walk", "rest"});
  testing::ExpectSameModel(std::move(builder).Build(), file.mdp);
  EXPECT_EQ(file.discount, 0.95);
  ASSERT_EQ(file.warnings.size(), 1u);
  EXPECT_EQ(file.warnings[0],
            "walk.mdp: values: cost, so the rewards are the costs negated (a "
            "value is minus an expected cost)");
}

TEST(CassandraFormatTest, EveryTransitionFormAndLaterLinesOverride) {
  const Mdp mdp = ParseCassandra(R"(states: 3
actions: 4
T: 0
identity
T: 1
uniform
T: 2 : 0
uniform
T: 2 : * 
0.25 0.25 0.5
T: 3 : * : 2 1.0
T: 3 : 0 : 2 0.0
T: 3 : 0 : 0 1.0
T: 2 : 1
0 1 0
)",
                                 "t.mdp")
                      .mdp;
  for (int s = 0; s < 3; ++s) {
    for (int next = 0; next < 3; ++next) {
      EXPECT_EQ(P(mdp, s, 0, next), s == next ? 1.0 : 0.0);
      EXPECT_DOUBLE_EQ(P(mdp, s, 1, next), 1.0 / 3.0);
    }
  }
  // The row for every state overrode the uniform row of state 0; state 1's
  // own row came last.
  EXPECT_EQ(P(mdp, 0, 2, 2), 0.5);
  EXPECT_EQ(P(mdp, 1, 2, 1), 1.0);
  EXPECT_EQ(P(mdp, 1, 2, 2), 0.0);
  EXPECT_EQ(P(mdp, 2, 2, 0), 0.25);
  EXPECT_EQ(P(mdp, 0, 3, 0), 1.0);
  EXPECT_EQ(P(mdp, 0, 3, 2), 0.0);
  EXPECT_EQ(P(mdp, 1, 3, 2), 1.0);
  EXPECT_EQ(mdp.num_terminal_states(), 0);
}

TEST(CassandraFormatTest, EveryRewardFormWithWildcards) {
  // Without observations, `R: a : s : s' v` is the row form of one value.
  const Mdp mdp = ParseCassandra(R"(states: a b
actions: x y
T: * uniform
R: * : * : * : * 1
R: x : a : b 2
R: y : b
5 6
R: y : b : a : * 7
)",
                                 "t.mdp")
                      .mdp;
  EXPECT_EQ(R(mdp, 0, 0, 0), 1.0);
  EXPECT_EQ(R(mdp, 0, 0, 1), 2.0);
  EXPECT_EQ(R(mdp, 1, 1, 0), 7.0);
  EXPECT_EQ(R(mdp, 1, 1, 1), 6.0);
  EXPECT_EQ(R(mdp, 1, 0, 1), 1.0);
}

TEST(CassandraFormatTest, PomdpRewardsAreTheirExpectationUnderO) {
  // R depends on the observation of b: 0.25 * 4 + 0.75 * 8 = 7.
  const ModelFile file = ParseCassandra(R"(discount: 0.5
values: reward
states: a b
actions: go
observations: dark light
start: uniform
T: go
0.0 1.0
0.0 1.0
O: go : a
uniform
O: go : b : dark 0.25
O: go : b : light 0.75
R: go : a : b
4 8
R: go : b : b : * 2
)",
                                        "t.pomdp");
  EXPECT_EQ(R(file.mdp, 0, 0, 1), 7.0);
  EXPECT_EQ(R(file.mdp, 1, 0, 1), 2.0);
  EXPECT_THAT(Start(file.mdp), ElementsAre(0.5, 0.5));
  ASSERT_EQ(file.warnings.size(), 1u);
  EXPECT_EQ(file.warnings[0],
            "t.pomdp: a POMDP: its 2 observations are ignored and the states "
            "taken as observed (the underlying MDP); rewards that depend on "
            "the observation count at their expectation under O");
}

TEST(CassandraFormatTest, StartForms) {
  const auto start = [&](const std::string& line) {
    return Start(ParseCassandra("states: a b c d\nactions: 1\n" + line +
                                    "\nT: 0\nuniform\n",
                                "t.mdp")
                     .mdp);
  };
  EXPECT_THAT(start("start: 0.1 0.2 0.3 0.4"), ElementsAre(0.1, 0.2, 0.3, 0.4));
  EXPECT_THAT(start("start: uniform"), ElementsAre(0.25, 0.25, 0.25, 0.25));
  EXPECT_THAT(start("start: c"), ElementsAre(0, 0, 1, 0));
  EXPECT_THAT(start("start: 3"), ElementsAre(0, 0, 0, 1));
  EXPECT_THAT(start("start include: a d"), ElementsAre(0.5, 0, 0, 0.5));
  EXPECT_THAT(start("start exclude: a"),
              ElementsAre(0, 1.0 / 3, 1.0 / 3, 1.0 / 3));
  // As published files write include.
  EXPECT_THAT(start("start: b c"), ElementsAre(0, 0.5, 0.5, 0));
  EXPECT_THAT(start(""), ElementsAre(1, 0, 0, 0));
}

TEST(CassandraFormatTest, LooserVariantsOfPublishedFiles) {
  const ModelFile file = ParseCassandra(
      "\xEF\xBB\xBF# a comment\r\ndiscount:0.9\r\nstates : a b\r\n"
      "actions : go\r\nT : go : a : b 1\r\nT : go : b : b 1.\r\n"
      "R : go : a : b : * .5e1\r\n",
      "t.mdp");
  EXPECT_EQ(R(file.mdp, 0, 0, 1), 5.0);
  EXPECT_TRUE(file.mdp.is_terminal(1));
  EXPECT_EQ(file.discount, 0.9);
}

// As published POMDP files lay out their preamble: one name a line, with
// comments and tabs between them, and the observations after the actions.
TEST(CassandraFormatTest, NamesOverSeveralLinesWithComments) {
  const ModelFile file = ParseCassandra(
      "discount: 1.0\nvalues: cost\nstates:\n\tnew-bridge\n\tworn-out\t\n"
      "actions:\n# repairs\n\tleave\n\n\trepair\nobservations: 2\n"
      "T: leave\n0.5\t0.5\t\n0.0\t1.0\nT: repair\n1.0 0.0\n1.0 0.0\n"
      "O: * uniform\nR: repair : * : * : * 10\nR: leave : worn-out : * : * 3\n",
      "bridge.POMDP");
  EXPECT_EQ(file.mdp.state_name(1), "worn-out");
  EXPECT_EQ(file.mdp.action_name(1), "repair");
  EXPECT_EQ(file.discount, 1.0);
  EXPECT_EQ(R(file.mdp, 1, 0, 1), -3.0);
  EXPECT_EQ(R(file.mdp, 0, 1, 0), -10.0);
  EXPECT_EQ(file.warnings.size(), 2u);
}

TEST(CassandraFormatTest, LocatedErrors) {
  const std::string head = "states: a b\nactions: go\n";
  EXPECT_EQ(ErrorOf(head + "T: go : c : a 1.0\n"),
            "t.mdp:3: unknown state 'c' (expected a state name, an index in "
            "[0, 2) or *)");
  EXPECT_EQ(ErrorOf(head + "T: go : 2 : a 1.0\n"),
            "t.mdp:3: state 2 out of range [0, 2)");
  EXPECT_EQ(ErrorOf(head + "T: go : a : a 1.5\n"),
            "t.mdp:3: probability '1.5' outside [0, 1]");
  EXPECT_EQ(ErrorOf(head + "T: go : a : a 0.9\nT: go : b : b 1\n"),
            "t.mdp: state 0, action 0: probabilities sum to 0.9, not 1 "
            "(tolerance 1e-09)");
  EXPECT_EQ(ErrorOf(head + "T: go\n1 0\n0\n"),
            "t.mdp:5: expected 4 numbers (a matrix of T, one row per "
            "state), got the end of the file after 3");
  EXPECT_EQ(ErrorOf(head + "T: go : a\n1 0 0\n"),
            "t.mdp:4: expected a statement (discount:, values:, states:, "
            "actions:, observations:, start:, T:, O: or R:), got '0' (a row "
            "or matrix above has more numbers than it needs?)");
  EXPECT_EQ(ErrorOf("discount: 1.5\n"),
            "t.mdp:1: discount must be a number in [0, 1], got '1.5'");
  EXPECT_EQ(ErrorOf("values: gain\n"),
            "t.mdp:1: values: must be reward or cost, got 'gain'");
  EXPECT_EQ(ErrorOf(head + "states: 3\n"),
            "t.mdp:3: states: given twice (first on line 1)");
  EXPECT_EQ(ErrorOf("T: 0 : 0 : 0 1.0\n"),
            "t.mdp:1: T: before states: and actions:, which the preamble "
            "declares first");
  EXPECT_EQ(ErrorOf("states: 1st 2nd\n"),
            "t.mdp:1: state name '1st' begins with a digit, a sign or a point; "
            "names cannot, so "
            "that indices stay apart");
  EXPECT_EQ(ErrorOf("states: a a\n"), "t.mdp:1: state name 'a' given twice");
  EXPECT_EQ(ErrorOf(head + "T: go : a : a nan\n"),
            "t.mdp:3: expected a probability, got 'nan'");
  EXPECT_EQ(ErrorOf("states: 2\n"),
            "t.mdp: no actions: line; a Cassandra file declares its states: "
            "and actions: first");
  EXPECT_EQ(ErrorOf(head + "start: 0.5 0.2\nT: go identity\n"),
            "t.mdp: start distribution sums to 0.7, not 1 (tolerance 1e-09)");
  EXPECT_EQ(ErrorOf(head + "start: c\n"),
            "t.mdp:3: unknown start state 'c' (expected a state name or an "
            "index in [0, 2))");
  EXPECT_EQ(ErrorOf(head + "T: go identity\nR: go : a : a : dark 1\n"),
            "t.mdp:4: expected * for the observation of a file without "
            "observations:, got 'dark'");
  EXPECT_EQ(ErrorOf(head + "observations: 2\nT: go identity\nR: go : a : a\n1 "
                           "2\n"),
            "t.mdp: R of action go in state a to a depends on the "
            "observation, but its row O: go : a sums to 0, not 1 (tolerance "
            "1e-09)");
  EXPECT_EQ(ErrorOf(head + "Q: go\n"),
            "t.mdp:3: ':' in the list of actions: after 'Q'; is that a "
            "misspelt statement (discount:, values:, states:, actions:, "
            "observations:, start:, T:, O: or R:)?");
  EXPECT_EQ(ErrorOf(head + "T: go identity\nQ: go\n"),
            "t.mdp:4: expected a statement (discount:, values:, states:, "
            "actions:, observations:, start:, T:, O: or R:), got 'Q'");
  EXPECT_EQ(ErrorOf(head + "T: go : a : a 1\nT go\n"),
            "t.mdp:4: expected ':' after 'T', got 'go'");
}

TEST(CassandraFormatTest, RoundTripGivesTheSameModel) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    const Mdp original = testing::RandomMdp(7, 3, 3, 2, seed);
    std::vector<std::string> warnings;
    const std::string text = WriteCassandra(original, 0.9, &warnings);
    EXPECT_TRUE(warnings.empty());
    const ModelFile back = ParseCassandra(text, "back.mdp");
    testing::ExpectSameModel(original, back.mdp);
    EXPECT_EQ(back.discount, 0.9);
  }
}

TEST(CassandraFormatTest, NamesTheFormatCannotReadAreWrittenAsIndices) {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.SetTerminal(1);
  builder.SetStateNames({"far away", "goal"});
  const Mdp mdp = std::move(builder).Build();
  std::vector<std::string> warnings;
  const std::string text = WriteCassandra(mdp, 0.5, &warnings);
  EXPECT_THAT(text, HasSubstr("states: 2\n"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("'far away' cannot be a name"));
  EXPECT_EQ(ParseCassandra(text, "t.mdp").mdp.state_name(0), "s0");
}

TEST(CassandraFormatTest, RefusesASignedCountAndSignedNames) {
  EXPECT_EQ(ErrorOf("states: -2\n"),
            "t.mdp:1: states: needs a count from 1 to 2^31 - 2 or names, got "
            "'-2'");
  EXPECT_EQ(ErrorOf("states: +3\n"),
            "t.mdp:1: states: needs a count from 1 to 2^31 - 2 or names, got "
            "'+3'");
  EXPECT_EQ(ErrorOf("states: a -b\n"),
            "t.mdp:1: state name '-b' begins with a digit, a sign or a point; "
            "names cannot, so that indices stay apart");
}

// Binary bytes end the reading at the first control code, and what a
// message quotes is escaped, never sent to the terminal raw.
TEST(CassandraFormatTest, RefusesControlBytesAndEscapesWhatItQuotes) {
  EXPECT_EQ(ErrorOf(std::string("states: 2\nactions: a\x01\n")),
            "t.mdp:2: byte 0x01 is a control code; a Cassandra file is text");
  EXPECT_EQ(ErrorOf(std::string("\xff\xfe\x80 states: 2\n")),
            "t.mdp:1: expected a statement (discount:, values:, states:, "
            "actions:, observations:, start:, T:, O: or R:), got "
            "'\\xff\\xfe\\x80'");
  EXPECT_EQ(ErrorOf("caf\xc3\xa9\n"),
            "t.mdp:1: expected a statement (discount:, values:, states:, "
            "actions:, observations:, start:, T:, O: or R:), got "
            "'caf\xc3\xa9'");
}

TEST(CassandraFormatTest, NoOutcomesNamesTheStateAndAction) {
  EXPECT_EQ(ErrorOf("states: far goal\nactions: walk rest\n"
                    "T: walk : far : goal 1.0\nT: rest : far : far 1.0\n"
                    "T: rest : goal : goal 1.0\n"),
            "t.mdp: state goal, action walk: no outcomes (every non-terminal "
            "state needs a distribution over next states for every action)");
}

// The example under "Cassandra files" in README.md reads as the model it
// describes: far walks to near or goal, near to goal, rest goes back to far.
TEST(CassandraFormatTest, ReadsTheReadmeExample) {
  std::ifstream readme(SourceDir() / "README.md");
  std::stringstream whole;
  whole << readme.rdbuf();
  const std::string text = whole.str();
  const size_t section = text.find("### Cassandra files");
  ASSERT_NE(section, std::string::npos);
  const size_t begin = text.find("```text\n", section) + 8;
  const size_t end = text.find("```", begin);
  const ModelFile file =
      ParseCassandra(text.substr(begin, end - begin), "README.md");
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 1, 0.5, 0.0);
  builder.AddTransition(0, 0, 2, 0.5, 1.0);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  builder.AddTransition(0, 1, 0, 1.0, 0.0);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  builder.SetTerminal(2);
  builder.SetStateNames({"far", "near", "goal"});
  builder.SetActionNames({"walk", "rest"});
  testing::ExpectSameModel(std::move(builder).Build(), file.mdp);
  EXPECT_EQ(file.discount, 0.95);
}

}  // namespace
}  // namespace bellman
