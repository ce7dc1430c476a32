// bellman convert, and --mdp reading each format by its extension.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// The MDP of mdp/mdp.h with costs, as the Cassandra format's documentation
// writes it; V(far) = 0.5 * 1 + 0.5 * 0.95 * 1 = 0.975 at its discount 0.95.
constexpr const char* kWalkMdp = R"(discount: 0.95
values: cost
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
T: * : goal : goal 1.0
R: walk : far : goal : * -1.0
R: walk : near : goal : * -1.0
)";

class CliConvertTest : public CliTest {
 protected:
  // solve's JSON on `args`.
  nlohmann::json Solve(const std::string& args) {
    const CommandResult result =
        Run("solve --format json --tolerance 1e-12 " + args);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return nlohmann::json::parse(result.out);
  }
  std::string Path(const std::string& name) { return (dir_ / name).string(); }
};

TEST_F(CliConvertTest, TheFileDiscountIsTheDefaultGammaAndCostsAreNegated) {
  Write("walk.mdp", kWalkMdp);
  const CommandResult result =
      Run("solve --format json --mdp " + Path("walk.mdp"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json solved = nlohmann::json::parse(result.out);
  EXPECT_EQ(solved["gamma"], 0.95);
  EXPECT_NEAR(solved["values"][0].get<double>(), 0.975, 1e-3);
  EXPECT_EQ(result.err, "bellman: warning: " + Path("walk.mdp") +
                            ": values: cost, so the rewards are the costs "
                            "negated (a value is minus an expected cost)\n");
  EXPECT_EQ(Solve("--mdp " + Path("walk.mdp") + " --gamma 0.5")["gamma"], 0.5);
}

TEST_F(CliConvertTest, ExtensionsInAnyCaseChooseTheReader) {
  Write("walk.MDP", kWalkMdp);
  Write("walk.PoMdP", "observations: 1\n" + std::string(kWalkMdp));
  const double far = Solve("--mdp " + Path("walk.MDP"))["values"][0];
  EXPECT_EQ(Solve("--mdp " + Path("walk.PoMdP"))["values"][0], far);
  ASSERT_EQ(
      Run("convert --mdp " + Path("walk.MDP") + " --output " + Path("walk.CSV"))
          .exit_code,
      0);
  EXPECT_EQ(Solve("--gamma 0.95 --mdp " + Path("walk.CSV"))["values"][0], far);
}

TEST_F(CliConvertTest, ObservationsLineAfterTransitionsIsRefused) {
  Write("late.pomdp", std::string(kWalkMdp) + "observations: 2\n");
  const CommandResult result = Run("solve --mdp " + Path("late.pomdp"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.err, "bellman solve: error: " + Path("late.pomdp") +
                            ":17: observations: after the first O: or R: "
                            "(line 15), whose rows it sizes\n");
}

// Each format written from a lake and read back solves to the lake's values.
TEST_F(CliConvertTest, SolvingAConvertedLakeGivesTheLakesValues) {
  const nlohmann::json lake = Solve("--world frozenlake4x4");
  for (const std::string& name : std::vector<std::string>{
           "lake.json", "lake.mdp", "lake.csv", "lake.bmdp", "lake.petsc"}) {
    const CommandResult converted =
        Run("convert --world frozenlake4x4 --output " + Path(name) +
            (name == "lake.mdp" ? " --gamma 0.9" : ""));
    ASSERT_EQ(converted.exit_code, 0) << converted.err;
    const nlohmann::json solved = Solve("--gamma 0.9 --mdp " + Path(name));
    ASSERT_EQ(solved["values"].size(), lake["values"].size());
    for (size_t s = 0; s < lake["values"].size(); ++s) {
      // The same model solved by the same sweeps: equal up to the rounding
      // of the rows' renormalisation.
      EXPECT_NEAR(solved["values"][s].get<double>(),
                  lake["values"][s].get<double>(), 1e-12)
          << name << " state " << s;
    }
    EXPECT_EQ(solved["policy"], lake["policy"]) << name;
  }
}

// read -> write -> read: the second writing is the first, byte for byte,
// through every pair of formats.
TEST_F(CliConvertTest, RoundTripsThroughEveryFormat) {
  Write("walk.mdp", kWalkMdp);
  ASSERT_EQ(Run("convert --mdp " + Path("walk.mdp") + " --to json -o " +
                Path("a.json"))
                .exit_code,
            0);
  for (const std::string& via :
       std::vector<std::string>{"cassandra", "csv", "json", "bmdp"}) {
    const std::string extension = via == "cassandra" ? ".mdp" : "." + via;
    const std::string middle = Path("via_" + via + extension);
    const std::string gamma = via == "cassandra" ? " --gamma 0.95" : "";
    ASSERT_EQ(Run("convert --mdp " + Path("a.json") + " --to " + via + gamma +
                  " -o " + middle)
                  .exit_code,
              0);
    // CSV has no discount: --gamma gives back the one a.json carries.
    const CommandResult back = Run("convert --mdp " + middle + " --to json" +
                                   (via == "csv" ? " --gamma 0.95" : ""));
    ASSERT_EQ(back.exit_code, 0) << back.err;
    EXPECT_EQ(back.out, ReadFile(Path("a.json"))) << via;
  }
}

TEST_F(CliConvertTest, RefusalsLeaveTheOutputAsItWas) {
  Write("walk.mdp", kWalkMdp);
  Write("old.mdp", "kept");
  const auto error = [&](const std::string& args) {
    const CommandResult result = Run("convert " + args);
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_EQ(ReadFile(Path("old.mdp")), "kept");
    return result.err;
  };
  EXPECT_EQ(error("--world frozenlake4x4 --output " + Path("old.mdp")),
            "bellman convert: error: frozenlake4x4 declares no discount, "
            "which a Cassandra file needs: give --gamma\n");
  EXPECT_EQ(error("--mdp " + Path("walk.mdp")),
            "bellman convert: error: --to is needed: json, cassandra, csv, "
            "bmdp or petsc (an --output whose extension is .json, .mdp, "
            ".pomdp, .csv, .bmdp or .petsc chooses it)\n");
  EXPECT_EQ(error("--mdp " + Path("walk.mdp") + " --to xml"),
            "bellman convert: error: --to must be json, cassandra, csv, bmdp "
            "or petsc, got 'xml'\n");
  EXPECT_EQ(error("--mdp " + Path("walk.mdp") + " --to csv --gamma 0.5"),
            "bellman convert: error: --gamma applies only with --to "
            "json, cassandra, bmdp or petsc; the csv format has no discount\n");
  EXPECT_EQ(
      error("--mdp " + Path("walk.mdp") + " --to petsc -o " + Path("old.mdp")),
      "bellman convert: error: the PETSc format's sidecar is a file "
      "STEM.petsc, beside STEM.P and STEM.r; got '" +
          Path("old.mdp") + "'\n");
}

// JSON -> bmdp -> JSON is the identity on the JSON text, a file's discount
// travels in the header, and solving the binary file gives the JSON's
// answer.
TEST_F(CliConvertTest, TheBinaryFormatKeepsEverything) {
  Write("walk.mdp", kWalkMdp);
  ASSERT_EQ(
      Run("convert --mdp " + Path("walk.mdp") + " -o " + Path("walk.bmdp"))
          .exit_code,
      0);
  const nlohmann::json from_text = Solve("--mdp " + Path("walk.mdp"));
  const nlohmann::json from_binary = Solve("--mdp " + Path("walk.bmdp"));
  EXPECT_EQ(from_binary["gamma"], 0.95);
  EXPECT_EQ(from_binary["values"], from_text["values"]);
  ASSERT_EQ(Run("convert --mdp " + Path("walk.bmdp") + " --to cassandra -o " +
                Path("back.mdp"))
                .exit_code,
            0);
  ASSERT_EQ(
      Run("convert --mdp " + Path("back.mdp") + " -o " + Path("back.bmdp"))
          .exit_code,
      0);
  EXPECT_EQ(ReadFile(Path("back.bmdp")), ReadFile(Path("walk.bmdp")));
}

// PETSc's files keep r(s,a), not r(s,a,s'): the walk's values survive, and
// the files written from the files read back are the same bytes.
TEST_F(CliConvertTest, ThePetscFilesRoundTrip) {
  Write("walk.mdp", kWalkMdp);
  const CommandResult converted =
      Run("convert --mdp " + Path("walk.mdp") + " -o " + Path("walk.petsc"));
  ASSERT_EQ(converted.exit_code, 0) << converted.err;
  EXPECT_THAT(converted.err, HasSubstr("which the PETSc files keep as their "
                                       "expectation r(s,a)"));
  const nlohmann::json from_text = Solve("--mdp " + Path("walk.mdp"));
  const nlohmann::json from_petsc = Solve("--mdp " + Path("walk.petsc"));
  EXPECT_EQ(from_petsc["gamma"], 0.95);
  ASSERT_EQ(from_petsc["values"].size(), from_text["values"].size());
  for (size_t s = 0; s < from_text["values"].size(); ++s) {
    EXPECT_NEAR(from_petsc["values"][s].get<double>(),
                from_text["values"][s].get<double>(), 1e-12);
  }
  ASSERT_EQ(
      Run("convert --mdp " + Path("walk.petsc") + " -o " + Path("again.petsc"))
          .exit_code,
      0);
  EXPECT_EQ(ReadFile(Path("again.P")), ReadFile(Path("walk.P")));
  EXPECT_EQ(ReadFile(Path("again.r")), ReadFile(Path("walk.r")));
  EXPECT_THAT(ReadFile(Path("again.petsc")),
              HasSubstr("\"matrix\": \"again.P\""));
}

TEST_F(CliConvertTest, HelpTeachesTheFormats) {
  const CommandResult help = Run("convert --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("T: go : here : there 1.0"));
  EXPECT_THAT(help.out, HasSubstr("s,a,s',p,r"));
  EXPECT_THAT(help.out, HasSubstr("\"transitions\""));
}

}  // namespace
}  // namespace bellman
