// End-to-end tests of `bellman simulate`, and of stochastic policy files in
// `evaluate`, `irl` and `simulate`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

constexpr double kGamma = 0.9;

// pi(.|s) on the 4x4 lake: a mix that differs by state, so that a row read
// into the wrong state or action changes the answer.
std::vector<std::vector<double>> MixedRows() {
  std::vector<std::vector<double>> rows;
  for (int s = 0; s < 16; ++s) {
    std::vector<double> row = {0.1, 0.4, 0.4, 0.1};
    row[s % 4] += 0.2;
    row[(s + 1) % 4] -= 0.1;
    row[(s + 2) % 4] -= 0.1;
    rows.push_back(row);
  }
  return rows;
}

std::string RowsText(const std::vector<std::vector<double>>& rows) {
  std::string text;
  for (const std::vector<double>& row : rows) {
    for (size_t a = 0; a < row.size(); ++a) {
      text += (a ? " " : "") + std::to_string(row[a]);
    }
    text += "\n";
  }
  return text;
}

// V^pi by Gaussian elimination on the dense (I - gamma P_pi) V = r_pi of the
// model's dense export, sharing no code with the sparse LU under test.
std::vector<double> DenseValues(const std::vector<std::vector<double>>& pi) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const DenseTransitions t = mdp.ToDense();
  const int S = mdp.num_states();
  std::vector<std::vector<double>> m(S, std::vector<double>(S + 1, 0.0));
  for (int s = 0; s < S; ++s) {
    m[s][s] = 1.0;
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < 4; ++a) {
      m[s][S] += pi[s][a] * mdp.expected_reward(s, a);
      for (int s2 = 0; s2 < S; ++s2) {
        m[s][s2] -= kGamma * pi[s][a] * t(s, a, s2);
      }
    }
  }
  for (int c = 0; c < S; ++c) {
    int pivot = c;
    for (int r = c + 1; r < S; ++r) {
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    }
    std::swap(m[c], m[pivot]);
    for (int r = 0; r < S; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (int k = c; k <= S; ++k) m[r][k] -= f * m[c][k];
    }
  }
  std::vector<double> v(S);
  for (int s = 0; s < S; ++s) v[s] = m[s][S] / m[s][s];
  return v;
}

TEST_F(CliTest, EvaluateReadsAStochasticPolicyAndMatchesADenseSolve) {
  const std::vector<std::vector<double>> rows = MixedRows();
  const std::vector<double> dense = DenseValues(rows);
  const std::string text = Write("pi.txt", RowsText(rows)).string();
  nlohmann::json json_rows = rows;
  const std::string json =
      Write("pi.json", nlohmann::json{{"policy", json_rows}}.dump()).string();
  for (const std::string& file : {text, json}) {
    SCOPED_TRACE(file);
    const CommandResult result =
        Run("evaluate --world frozenlake4x4 --method exact --format json "
            "--policy " +
            file);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const std::vector<double> values =
        nlohmann::json::parse(result.out)["exact_values"];
    ASSERT_EQ(values.size(), dense.size());
    for (size_t s = 0; s < dense.size(); ++s) {
      EXPECT_NEAR(values[s], dense[s], 1e-12) << "state " << s;
    }
  }
}

TEST_F(CliTest, SimulateAStochasticPolicyAgainstItsExactValue) {
  const std::vector<std::vector<double>> rows = MixedRows();
  const std::vector<double> dense = DenseValues(rows);
  const std::string file = Write("pi.txt", RowsText(rows)).string();
  const CommandResult result =
      Run("simulate --world frozenlake4x4 --episodes 20000 --max-steps 300 "
          "--seed 5 --format json --policy " +
          file);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  const nlohmann::json& ret = json["return"];
  // The start is state 0 with probability 1.
  EXPECT_NEAR(ret["exact"].get<double>(), dense[0], 1e-12);
  EXPECT_LE(std::abs(ret["exact"].get<double>() -
                     ret["exact_truncated"].get<double>()),
            ret["truncation_bound"].get<double>() + 1e-15);
  // The mean lies within 4.5 standard errors of its expectation: a false
  // failure has probability about 7e-6 by the central limit theorem.
  const double standard_error =
      ret["standard_deviation"].get<double>() / std::sqrt(20000.0);
  EXPECT_NEAR(ret["mean"].get<double>(), ret["exact_truncated"].get<double>(),
              4.5 * standard_error);
  const nlohmann::json& success = json["success"];
  EXPECT_EQ(success["definition"], "entering a goal G");
  const double rate = success["rate"];
  const double exact = success["exact"];
  EXPECT_NEAR(rate, exact, 4.5 * std::sqrt(exact * (1 - exact) / 20000.0));
  EXPECT_EQ(json["episodes"], 20000);
  EXPECT_EQ(json["max_steps"], 300);
}

TEST_F(CliTest, SimulatePrintsTheRatesAndTheSameSeedTheSameBytes) {
  const CommandResult text = Run("simulate --world frozenlake4x4");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("Success (entering a goal G within 1000 "
                                  "steps)"));
  EXPECT_THAT(text.out, HasSubstr("95% interval"));
  EXPECT_THAT(text.out, HasSubstr("exact value rho . V^pi"));
  EXPECT_EQ(text.err, "");
  const std::string json = "simulate --world frozenlake4x4 --format json";
  EXPECT_EQ(Run(json).out, Run(json).out);
  EXPECT_NE(Run(json + " --seed 9").out, Run(json).out);
}

// Action names are the model's: the lake's left, down, right, up.
TEST_F(CliTest, PolicyFilesTakeActionNames) {
  const std::string names =
      Write("names.txt",
            "down right down left down left down left right "
            "down down left left right right left\n")
          .string();
  const std::string indices =
      Write("indices.txt", "1 2 1 0 1 0 1 0 2 1 1 0 0 2 2 0\n").string();
  const std::string base =
      "evaluate --world frozenlake4x4 --method exact --format json --policy ";
  const CommandResult by_name = Run(base + names);
  ASSERT_EQ(by_name.exit_code, 0) << by_name.err;
  EXPECT_EQ(nlohmann::json::parse(by_name.out)["exact_values"],
            nlohmann::json::parse(Run(base + indices).out)["exact_values"]);
  EXPECT_EQ(Run("irl --world frozenlake4x4 --policy " + names).exit_code, 0);
}

TEST_F(CliTest, IrlRefusesAPolicyThatSpreadsAState) {
  const std::string file = Write("pi.txt", RowsText(MixedRows())).string();
  ExpectFailure("irl --world frozenlake4x4 --policy " + file, 1,
                file +
                    ": state 0 spreads its probability over several "
                    "actions (left 0.3, down 0.3, right 0.3, up 0.1); "
                    "inverse RL (Ng & Russell) needs one action per state");
}

TEST_F(CliTest, SimulateRefusesBadSettings) {
  ExpectFailure("simulate --episodes 1", 1, "--episodes must be an integer");
  ExpectFailure("simulate --confidence 1", 1,
                "the confidence must be in (0, 1), got 1");
  // The default policy is planned at gamma = 1 only on a stochastic
  // shortest path, which the course's lake is not.
  ExpectFailure("simulate --gamma 1", 1,
                "gamma = 1 needs every policy that never reaches a terminal "
                "state to lose without bound");
  ExpectFailure("simulate --max-steps 0", 1, "--max-steps must be an integer");
}

}  // namespace
}  // namespace bellman
