#include "bellman/algorithms/learning/value_function.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bellman/algorithms/learning/td.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

std::string WriteTemporary(const std::string& name,
                           const std::string& contents) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << contents;
  return path.string();
}

// A file of S rows with d = 3 features each: (1, s, s^2 / S).
std::string FeatureFileText(int num_states) {
  std::string text = "# constant, index, index squared over S\n";
  for (int s = 0; s < num_states; ++s) {
    text += "1 " + std::to_string(s) + " " +
            std::to_string(static_cast<double>(s) * s / num_states) + "\n";
  }
  return text;
}

std::vector<double> RandomVector(int size, uint64_t seed, double scale) {
  Rng rng(seed);
  std::vector<double> x(size);
  for (double& value : x) value = scale * (2.0 * UniformDouble(rng) - 1.0);
  return x;
}

TEST(FeatureSpec, ParsesEveryFamilyAndPrintsItBack) {
  EXPECT_EQ(ParseFeatureSpec("tabular").ToString(), "tabular");
  EXPECT_EQ(ParseFeatureSpec("poly:3").degree, 3);
  EXPECT_EQ(ParseFeatureSpec("poly:3").ToString(), "poly:3");
  const FeatureSpec rbf = ParseFeatureSpec("rbf:4");
  EXPECT_EQ(rbf.centres_per_side, 4);
  // The default width is the centre spacing 1 / (K - 1).
  EXPECT_EQ(rbf.ToString(), "rbf:4:0.333333333333");
  EXPECT_EQ(ParseFeatureSpec("rbf:4:0.5").ToString(), "rbf:4:0.5");
  EXPECT_EQ(ParseFeatureSpec("file:a:b.txt").path, "a:b.txt");
  EXPECT_EQ(ParseFeatureSpec("nn:16").hidden_units, 16);
  EXPECT_FALSE(ParseFeatureSpec("nn:16").linear());
}

TEST(FeatureSpec, RejectsMalformedSpecsNamingThem) {
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {"poly:0", "degree must be a positive integer"},
      {"poly:-1", "degree must be a positive integer"},
      {"poly", "degree must be a positive integer"},
      {"poly:2x", "degree must be a positive integer"},
      {"rbf:0", "positive number of centres"},
      {"rbf:4:0", "width must be a positive number"},
      {"rbf:4:nan", "width must be a positive number"},
      {"nn:0", "hidden units"},
      {"file:", "needs a path"},
      {"tabular:2", "takes no parameter"},
      {"splines:3", "unknown family"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    try {
      ParseFeatureSpec(c.text);
      ADD_FAILURE() << "accepted";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message));
      EXPECT_THAT(e.what(), HasSubstr(std::string("'") + c.text + "'"));
    }
  }
}

TEST(FeatureSpec, GridFamiliesNeedAGrid) {
  const Mdp no_grid = testing::RandomMdp(10, 2, 3, 1, 7);
  for (const char* text : {"poly:2", "rbf:3"}) {
    EXPECT_THROW(
        {
          try {
            BuildFeatures(ParseFeatureSpec(text), no_grid);
          } catch (const InvalidInput& e) {
            EXPECT_THAT(e.what(), HasSubstr("need a grid world"));
            throw;
          }
        },
        InvalidInput);
  }
  // Tabular, file and network features fit any model.
  EXPECT_EQ(BuildFeatures(ParseFeatureSpec("tabular"), no_grid).num_features(),
            10);
  const AnyValueFunction nn =
      BuildValueFunction(ParseFeatureSpec("nn:4"), no_grid);
  // One-hot inputs: H (S + 2) + 1 parameters.
  EXPECT_EQ(std::get<NeuralValueFunction>(nn).num_parameters(), 4 * 12 + 1);
}

TEST(FeatureFile, ReadsOneRowPerState) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  const std::string path =
      WriteTemporary("bellman_features_ok.txt", FeatureFileText(16));
  const FeatureMatrix phi =
      BuildFeatures(ParseFeatureSpec("file:" + path), lake);
  EXPECT_EQ(phi.num_states(), 16);
  EXPECT_EQ(phi.num_features(), 3);
  const std::vector<double> theta = {2.0, 3.0, 4.0};
  // phi(5)' theta = 2 + 3 * 5 + 4 * 25 / 16.
  EXPECT_DOUBLE_EQ(phi.Dot(5, theta.data()), 2.0 + 15.0 + 100.0 / 16.0);
}

TEST(FeatureFile, RejectsFilesThatDoNotFitTheModel) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  const struct {
    const char* name;
    std::string contents;
    const char* message;
  } cases[] = {
      {"rows.txt", FeatureFileText(15),
       "15 rows of features for a model of 16"},
      {"nan.txt", "1 2\n1 nan\n", ":2: 'nan' is not a finite number"},
      {"inf.txt", "1 inf\n", ":1: 'inf' is not a finite number"},
      {"ragged.txt", "1 2\n1 2 3\n", ":2: 3 features on this row, 2 on"},
      {"word.txt", "1 x\n", ":1: 'x' is not a finite number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path =
        WriteTemporary(std::string("bellman_features_") + c.name, c.contents);
    try {
      BuildFeatures(ParseFeatureSpec("file:" + path), lake);
      ADD_FAILURE() << "accepted";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message));
    }
  }
  EXPECT_THROW(BuildFeatures(ParseFeatureSpec("file:/nonexistent/f.txt"), lake),
               InvalidInput);
}

// Analytic values of the grid families on the 8x8 lake.
TEST(GridFeatures, MatchTheirDefinitions) {
  const Mdp lake = BuildFrozenLake(FrozenLake8x8Map());
  // poly:2 at the bottom-left cell (row 7 -> x = 1, col 0 -> y = -1):
  // 1, x, y, x^2, xy, y^2.
  const FeatureMatrix poly = BuildFeatures(ParseFeatureSpec("poly:2"), lake);
  ASSERT_EQ(poly.num_features(), 6);
  const double expected[] = {1, 1, -1, 1, -1, 1};
  for (int j = 0; j < 6; ++j) {
    std::vector<double> unit(6, 0.0);
    unit[j] = 1.0;
    EXPECT_DOUBLE_EQ(poly.Dot(56, unit.data()), expected[j]) << j;
  }
  // rbf:8 puts a centre on every cell, so the bump of cell (i, j) is 1 there
  // and exp(-(1/7)^2 / (2 (1/7)^2)) = exp(-1/2) one cell away.
  const FeatureMatrix rbf = BuildFeatures(ParseFeatureSpec("rbf:8"), lake);
  ASSERT_EQ(rbf.num_features(), 65);
  std::vector<double> bump(65, 0.0);
  bump[1 + 3 * 8 + 5] = 1.0;  // centre (3, 5)
  EXPECT_DOUBLE_EQ(rbf.Dot(3 * 8 + 5, bump.data()), 1.0);
  EXPECT_NEAR(rbf.Dot(3 * 8 + 6, bump.data()), std::exp(-0.5), 1e-15);
  // Tabular is one-hot.
  const FeatureMatrix tabular =
      BuildFeatures(ParseFeatureSpec("tabular"), lake);
  const std::vector<double> theta = RandomVector(64, 3, 1.0);
  for (int s = 0; s < 64; ++s)
    EXPECT_EQ(tabular.Dot(s, theta.data()), theta[s]);
}

// Entry (s, j) of Phi.
double Entry(const FeatureMatrix& phi, int s, int j) {
  for (int32_t k = phi.row_begin(s); k < phi.row_end(s); ++k) {
    if (phi.column(k) == j) return phi.value(k);
  }
  return 0.0;
}

// On a corridor the row is the same in every cell: poly:D is the D + 1 powers
// of the column's coordinate, rbf:K a constant and K bumps along it; a column
// of cells is the same with the row's.
TEST(GridFeatures, OnACorridorUseTheCoordinateThatVaries) {
  const Mdp corridor = BuildFrozenLake(LakeMap::FromRows({"SFFFFFG"}));
  const FeatureMatrix poly =
      BuildFeatures(ParseFeatureSpec("poly:3"), corridor);
  ASSERT_EQ(poly.num_features(), 4);
  for (int col = 0; col < 7; ++col) {
    const double y = 2.0 * col / 6.0 - 1.0;
    EXPECT_EQ(Entry(poly, col, 0), 1.0);
    EXPECT_DOUBLE_EQ(Entry(poly, col, 1), y);
    EXPECT_DOUBLE_EQ(Entry(poly, col, 2), y * y);
    EXPECT_DOUBLE_EQ(Entry(poly, col, 3), y * y * y);
  }
  const Mdp column = BuildFrozenLake(LakeMap::FromRows({"S", "F", "F", "G"}));
  const FeatureMatrix column_poly =
      BuildFeatures(ParseFeatureSpec("poly:2"), column);
  ASSERT_EQ(column_poly.num_features(), 3);
  // Row 0 -> x = -1, row 3 -> x = 1.
  EXPECT_DOUBLE_EQ(Entry(column_poly, 0, 1), -1.0);
  EXPECT_DOUBLE_EQ(Entry(column_poly, 1, 2), 1.0 / 9.0);
  EXPECT_DOUBLE_EQ(Entry(column_poly, 3, 1), 1.0);
  // rbf:3 on 1 x 7: centres at v = 0, 1/2, 1, width 1/2; cell 2 has v = 1/3.
  const FeatureMatrix rbf = BuildFeatures(ParseFeatureSpec("rbf:3"), corridor);
  ASSERT_EQ(rbf.num_features(), 4);
  EXPECT_EQ(Entry(rbf, 2, 0), 1.0);
  for (int j = 0; j < 3; ++j) {
    const double dv = 1.0 / 3.0 - 0.5 * j;
    EXPECT_NEAR(Entry(rbf, 2, 1 + j), std::exp(-dv * dv / 0.5), 1e-15) << j;
  }
}

// The rank of poly:3 on the 3x3 lake, worked by hand: on three values x^3 = x
// and y^3 = y, so the ten monomials span {1, x, y, x^2, xy, y^2, x^2 y, x y^2}:
// rank 8 over the nine cells. Without the corner G still 8: a combination
// vanishing on 8 cells is a multiple of the corner's indicator, x(1+x)y(1+y)/4,
// which needs x^2 y^2. poly:2's six monomials stay independent.
TEST(RankOfDesign, CountsTheIndependentFeaturesOverTheStatesGiven) {
  const Mdp lake = BuildFrozenLake(LakeMap::FromRows({"SFF", "FHF", "FFG"}));
  const FeatureMatrix poly3 = BuildFeatures(ParseFeatureSpec("poly:3"), lake);
  const std::vector<int> all = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<int> non_terminal = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(RankOfDesign(poly3, all).rank, 8);
  EXPECT_EQ(RankOfDesign(poly3, all).features, 10);
  EXPECT_FALSE(RankOfDesign(poly3, non_terminal).full());
  EXPECT_EQ(RankOfDesign(poly3, non_terminal).rank, 8);
  EXPECT_TRUE(RankOfDesign(BuildFeatures(ParseFeatureSpec("poly:2"), lake),
                           non_terminal)
                  .full());
  // One state fixes one number.
  const std::vector<int> start = {0};
  EXPECT_EQ(RankOfDesign(poly3, start).rank, 1);
  // Tabular: one feature per state given, the others untouched.
  const DesignRank tabular = RankOfDesign(FeatureMatrix::Identity(9), {{2, 7}});
  EXPECT_EQ(tabular.features, 2);
  EXPECT_TRUE(tabular.full());
  // Two equal columns; and a column only states left out touch, which does
  // not count.
  const FeatureMatrix twins = FeatureMatrix::FromDense(3, 3,
                                                       {1, 1, 0,  //
                                                        2, 2, 0,  //
                                                        0, 0, 5});
  const std::vector<int> first_two = {0, 1};
  EXPECT_EQ(RankOfDesign(twins, first_two).features, 2);
  EXPECT_EQ(RankOfDesign(twins, first_two).rank, 1);
  const DesignRank every_row = RankOfDesign(twins, {{0, 1, 2}});
  EXPECT_EQ(every_row.features, 3);
  EXPECT_EQ(every_row.rank, 2);
}

// What RankCompactFeatures ranks: the three polynomials on a grid, richest
// first; nothing without a grid.
TEST(RankCompactFeatures, RanksThePolynomialsOfAGrid) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  std::vector<int> states;
  for (int s = 0; s < 15; ++s) states.push_back(s);
  const std::vector<RankedFeatures> ranked = RankCompactFeatures(lake, states);
  ASSERT_EQ(ranked.size(), 3u);
  const int features[] = {10, 6, 3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(ranked[k].spec.ToString(), internal::StrFormat("poly:%d", 3 - k));
    EXPECT_EQ(ranked[k].rank.features, features[k]);
    EXPECT_TRUE(ranked[k].rank.full());
  }
  EXPECT_TRUE(
      RankCompactFeatures(testing::RandomMdp(5, 2, 2, 1, 3), {{0, 1}}).empty());
}

// The rank says when LSTD can work: on every lake of a family of small ones
// (1x2 up to 4x4, holes terminal or not, so that terminal holes remove rows)
// and every degree, LSTD on the model's expected transitions under the
// uniform policy fails exactly when the design over its states (the
// non-terminal ones) is short of full rank. Two factorisations of different
// matrices (QR of Phi, QR or LU of A) that share no code.
TEST(RankOfDesign, FallsShortExactlyWhereLstdIsSingular) {
  const std::vector<std::vector<std::string>> maps = {
      {"SG"},
      {"S", "G"},
      {"SFG"},
      {"SFFFFFG"},
      {"S", "F", "F", "G"},
      {"SH", "HG"},
      {"SFF", "FHF", "FFG"},
      {"SHH", "HHH", "HHG"},
      {"SFFF", "FHFH", "FFFH", "HFFG"}};
  int deficient = 0;
  int full = 0;
  for (const auto& rows : maps) {
    for (const bool holes_terminal : {false, true}) {
      FrozenLakeDynamics dynamics;
      dynamics.holes_terminal = holes_terminal;
      const Mdp lake = BuildFrozenLake(LakeMap::FromRows(rows), dynamics);
      const StochasticPolicy uniform(lake.num_states(), lake.num_actions());
      const TransitionTable table =
          ExpectedTransitions(lake, uniform, UniformOverNonTerminal(lake));
      const std::vector<int> states = SampledStates(table, lake.num_states());
      for (int degree = 1; degree <= 3; ++degree) {
        SCOPED_TRACE(internal::StrFormat(
            "%s%s, poly:%d", rows[0].c_str(),
            holes_terminal ? " (holes terminal)" : "", degree));
        const FeatureMatrix phi = BuildFeatures(
            ParseFeatureSpec(internal::StrFormat("poly:%d", degree)), lake);
        const bool rank_full = RankOfDesign(phi, states).full();
        const TdResult lstd =
            RunLstd(lake, table, LinearValueFunction(phi), LstdOptions{});
        EXPECT_EQ(lstd.summary.termination != Termination::kFailed, rank_full);
        ++(rank_full ? full : deficient);
      }
    }
  }
  // Both sides of the law are seen.
  EXPECT_GT(deficient, 10);
  EXPECT_GT(full, 10);
}

// grad f against central differences (f(theta + h e_j) - f(theta - h e_j)) /
// 2h, for every family. The difference quotient's error is h^2 f''' / 6 plus
// rounding eps |f| / h: with h = 1e-5 and |f|, |f'''| of order 10, below 1e-9;
// linear f has no curvature, so only the rounding remains.
TEST(ValueFunction, GradientMatchesFiniteDifferencesForEveryFamily) {
  const Mdp lake = BuildFrozenLake(FrozenLake8x8Map());
  const Mdp no_grid = testing::RandomMdp(12, 2, 3, 1, 5);
  const std::string file =
      WriteTemporary("bellman_features_gradient.txt", FeatureFileText(64));
  const struct {
    std::string spec;
    const Mdp* mdp;
  } cases[] = {{"tabular", &lake},   {"poly:3", &lake},       {"rbf:4", &lake},
               {"rbf:3:0.2", &lake}, {"file:" + file, &lake}, {"nn:8", &lake},
               {"nn:5", &no_grid}};
  constexpr double kStep = 1e-5;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.spec);
    const AnyValueFunction f =
        BuildValueFunction(ParseFeatureSpec(c.spec), *c.mdp);
    std::visit(
        [&](const auto& function) {
          const int P = function.num_parameters();
          std::vector<double> theta = RandomVector(P, 11, 0.8);
          for (int s = 0; s < function.num_states(); s += 5) {
            // A gradient buffer that already holds something, to check that
            // the gradient is added, scaled.
            std::vector<double> gradient(P, 1.0);
            function.AccumulateGradient(s, theta, 2.0, gradient);
            for (int j = 0; j < P; ++j) {
              const double saved = theta[j];
              theta[j] = saved + kStep;
              const double up = function.Value(s, theta);
              theta[j] = saved - kStep;
              const double down = function.Value(s, theta);
              theta[j] = saved;
              const double numeric = (up - down) / (2.0 * kStep);
              ASSERT_NEAR(gradient[j], 1.0 + 2.0 * numeric, 1e-8)
                  << "state " << s << " parameter " << j;
            }
          }
        },
        f);
  }
}

TEST(NeuralValueFunction, InitialisationIsSeededAndWithinGlorotLimits) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  const AnyValueFunction f = BuildValueFunction(ParseFeatureSpec("nn:6"), lake);
  const std::vector<double> a = InitialParameters(f, 3);
  EXPECT_EQ(a, InitialParameters(f, 3));
  EXPECT_NE(a, InitialParameters(f, 4));
  // Layout [W1 (6 x 2), b1 (6), w2 (6), b2].
  ASSERT_EQ(a.size(), 6u * 4 + 1);
  for (int i = 0; i < 12; ++i) EXPECT_LE(std::abs(a[i]), std::sqrt(6.0 / 8));
  for (int h = 0; h < 6; ++h) EXPECT_EQ(a[12 + h], 0.0);
  for (int h = 0; h < 6; ++h)
    EXPECT_LE(std::abs(a[18 + h]), std::sqrt(6.0 / 7));
  EXPECT_EQ(a[24], 0.0);
}

TEST(ValuesOf, IsZeroAtTerminalStates) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  const AnyValueFunction f =
      BuildValueFunction(ParseFeatureSpec("poly:1"), lake);
  const std::vector<double> theta = {1.0, 1.0, 1.0};
  const std::vector<double> values = ValuesOf(f, lake, theta);
  for (int s = 0; s < 16; ++s) {
    // G is the bottom-right cell: x = y = 1 would give 3.
    EXPECT_EQ(values[s],
              lake.is_terminal(s)
                  ? 0.0
                  : std::get<LinearValueFunction>(f).Value(s, theta));
  }
  EXPECT_TRUE(lake.is_terminal(15));
}

}  // namespace
}  // namespace bellman
