// End-to-end tests of `bellman solve --engine petsc`, on 1, 2 and 4 ranks of
// mpirun (oversubscribed: the answers, not the speed, are under test).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// mpirun as CI runs it: as root, with more ranks than cores.
std::string Mpirun(int ranks) {
  return std::string(BELLMAN_MPIEXEC) +
         " --allow-run-as-root --oversubscribe -n " + std::to_string(ranks) +
         " ";
}

class EngineTest : public CliTest {
 protected:
  nlohmann::json Solve(const std::string& command_line) {
    const CommandResult result = RunShell(command_line);
    EXPECT_EQ(result.exit_code, 0) << command_line << "\n" << result.err;
    EXPECT_EQ(result.err, "") << command_line;
    return nlohmann::json::parse(result.out);
  }
};

// The oracle is the in-memory engine (its own sweeps and solvers, on the
// model BuildFrozenLake makes): both answers are certified within epsilon
// 1e-9 of V*, so they are within 2e-9 of each other; 1e-7 leaves room for
// nothing but a wrong answer. Actions are compared where the best action
// leads the second by more than 1e-6 (the in-memory action gaps): elsewhere
// either choice is optimal within the answers' accuracy.
void ExpectSameAnswer(const nlohmann::json& expected,
                      const nlohmann::json& actual, int ranks) {
  SCOPED_TRACE(::testing::Message() << ranks << " ranks");
  EXPECT_EQ(actual["ranks"], ranks);
  EXPECT_EQ(actual["engine"], "petsc");
  EXPECT_TRUE(actual["converged"].get<bool>()) << actual["message"];
  for (const char* field :
       {"world", "num_states", "num_actions", "action_names", "grid", "gamma",
        "algorithm", "epsilon"}) {
    EXPECT_EQ(actual[field], expected[field]) << field;
  }
  EXPECT_LE(actual["bound"].get<double>(), expected["epsilon"].get<double>());
  const auto& values = actual["values"];
  const auto& expected_values = expected["values"];
  ASSERT_EQ(values.size(), expected_values.size());
  int compared_actions = 0;
  for (size_t s = 0; s < values.size(); ++s) {
    EXPECT_NEAR(values[s].get<double>(), expected_values[s].get<double>(), 1e-7)
        << "state " << s;
    if (expected["action_gaps"][s].get<double>() > 1e-6) {
      EXPECT_EQ(actual["policy"][s], expected["policy"][s]) << "state " << s;
      ++compared_actions;
    }
  }
  EXPECT_GT(compared_actions, static_cast<int>(values.size()) / 2);
}

TEST_F(EngineTest, SameAnswersAsInMemoryOnOneTwoAndFourRanks) {
  for (const std::string algorithm :
       {"value-iteration", "inexact-policy-iteration"}) {
    SCOPED_TRACE(algorithm);
    const std::string model =
        " solve --random-size 24 --map-seed 5 --hole-probability 0.25 "
        "--gamma 0.97 --epsilon 1e-9 --format json --algorithm " +
        algorithm;
    const nlohmann::json expected =
        Solve(std::string(BELLMAN_BINARY) + model + " --q-values");
    for (const int ranks : {1, 2, 4}) {
      ExpectSameAnswer(
          expected,
          Solve(Mpirun(ranks) + BELLMAN_BINARY + model + " --engine petsc"),
          ranks);
    }
  }
}

TEST_F(EngineTest, MapFilesAndWorldsWithTheirDynamics) {
  const std::string map =
      (SourceDir() / "tests/data/errors/lake4x4.txt").string();
  for (const std::string& model :
       {" --map " + map + " --success-probability 0.8 --reward-frozen -0.04",
        std::string(" --world frozenlake8x8 --holes-terminal")}) {
    SCOPED_TRACE(model);
    const std::string solve =
        " solve --gamma 0.9 --epsilon 1e-9 --format json" + model;
    ExpectSameAnswer(
        Solve(std::string(BELLMAN_BINARY) + solve + " --q-values"),
        Solve(Mpirun(2) + BELLMAN_BINARY + solve + " --engine petsc"), 2);
  }
}

// Without mpirun the process is a job of one rank; and without --engine
// petsc no MPI starts at all (the trap library ends any process that calls
// MPI_Init or MPI_Init_thread with exit code 99).
TEST_F(EngineTest, MpiStartsOnlyForTheEngine) {
  const std::string trap =
      std::string("LD_PRELOAD=") + BELLMAN_MPI_INIT_TRAP + " " + BELLMAN_BINARY;
  EXPECT_EQ(RunShell(trap + " solve --random-size 16").exit_code, 0);
  EXPECT_EQ(RunShell(trap + " solve --random-size 16 --engine petsc").exit_code,
            99);
  const CommandResult alone =
      Run("solve --random-size 16 --engine petsc --format json");
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  EXPECT_EQ(nlohmann::json::parse(alone.out)["ranks"], 1);
}

TEST_F(EngineTest, AnyKrylovSolverAndPreconditionerGivesTheSameAnswer) {
  const std::string model =
      " solve --random-size 16 --gamma 0.97 --epsilon 1e-9 --format json "
      "--algorithm inexact-policy-iteration";
  const nlohmann::json expected =
      Solve(std::string(BELLMAN_BINARY) + model + " --q-values");
  const nlohmann::json bcgs = Solve(
      Mpirun(2) + BELLMAN_BINARY + model +
      " --engine petsc --petsc-options=\"-ksp_type bcgs -pc_type jacobi\"");
  ExpectSameAnswer(expected, bcgs, 2);
  EXPECT_THAT(bcgs["message"].get<std::string>(), HasSubstr("bcgs iteration"));
  ExpectSameAnswer(expected,
                   Solve("PETSC_OPTIONS='-pc_type none' " + Mpirun(2) +
                         BELLMAN_BINARY + model + " --engine petsc"),
                   2);
}

TEST_F(EngineTest, OptionsNothingReadsAreErrors) {
  ExpectFailure(
      "solve --random-size 16 --engine petsc --petsc-options=\"-ksp_typo 3\"",
      1,
      "bellman solve: error: PETSc option -ksp_typo 3 (--petsc-options or "
      "PETSC_OPTIONS) was read by nothing: unknown, or for a solver that "
      "--algorithm value-iteration does not use\n");
  // The KSP reads -ksp_type, which value iteration has none of.
  ExpectFailure(
      "solve --random-size 16 --engine petsc --petsc-options=\"-ksp_type "
      "bcgs\"",
      1, "PETSc option -ksp_type bcgs (--petsc-options");
  ExpectFailure(
      "solve --random-size 16 --engine petsc --algorithm "
      "inexact-policy-iteration --petsc-options=\"-ksp_type nonsense\"",
      1, "bellman solve: error: PETSc: ");
}

TEST_F(EngineTest, RanksWithDifferentCommandLinesAreRefused) {
  const CommandResult result =
      RunShell(Mpirun(2) + "sh -c 'exec " + BELLMAN_BINARY +
               " solve --random-size 16 --engine petsc --gamma "
               "0.9$OMPI_COMM_WORLD_RANK'");
  EXPECT_EQ(result.exit_code, 1);
  // Then mpirun's own report of the exit code.
  const std::string line =
      "bellman solve: error: rank 1 was given another command line (or "
      "PETSC_OPTIONS) than rank 0: every rank must run the same bellman "
      "solve\n";
  EXPECT_EQ(result.err.substr(0, line.size()), line);
  EXPECT_EQ(result.err.find("bellman", line.size()), std::string::npos)
      << result.err;
  EXPECT_EQ(result.out, "");
}

// A file that only some ranks can read: the same command line, run from
// folders of which only rank 0's holds the map.
TEST_F(EngineTest, AFileThatARankCannotReadFailsEveryRank) {
  const std::string lake =
      (SourceDir() / "tests/data/errors/lake4x4.txt").string();
  const CommandResult result =
      RunShell("mkdir -p " + dir_.string() + "/rank0 " + dir_.string() +
               "/rank1 && cp " + lake + " " + dir_.string() +
               "/rank0/lake.txt && " + Mpirun(2) + "sh -c 'cd " +
               dir_.string() + "/rank$OMPI_COMM_WORLD_RANK && exec " +
               BELLMAN_BINARY + " solve --engine petsc --map lake.txt'");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.err.rfind("bellman solve: error: rank 1: lake.txt: cannot "
                             "open map file: No such file or directory\n",
                             0),
            0u)
      << result.err;
  EXPECT_EQ(result.out, "");
}

// A rank killed mid-solve: mpirun ends the others, and the job exits
// non-zero within seconds (timeout's 124 would mean it hung).
TEST_F(EngineTest, ARankThatDiesEndsTheJob) {
  const std::string solve =
      std::string(BELLMAN_BINARY) +
      " solve --random-size 128 --engine petsc --gamma 0.9999 --epsilon "
      "1e-12 --max-iterations 1000000 --quiet";
  const auto start = std::chrono::steady_clock::now();
  const CommandResult result = RunShell(
      "timeout 30 " + Mpirun(2) + "sh -c 'if [ $OMPI_COMM_WORLD_RANK = 1 ]; " +
      "then timeout -s KILL 1 " + solve + "; else exec " + solve + "; fi'");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.exit_code, 124) << "mpirun hung";
  EXPECT_LT(seconds, 20.0);
}

}  // namespace
}  // namespace bellman
