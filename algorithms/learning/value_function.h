#ifndef BELLMAN_ALGORITHMS_LEARNING_VALUE_FUNCTION_H_
#define BELLMAN_ALGORITHMS_LEARNING_VALUE_FUNCTION_H_

#include <cmath>
#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// Value functions f(s; theta) with their gradient in theta, the function
// approximators of the course's section 2.2. Two concrete types share one
// compile-time interface (the concept below), so the TD loops are templates
// that inline f and its gradient: no virtual call per sample.
//
//   LinearValueFunction   f(s; theta) = phi(s)' theta for a feature matrix Phi
//                         (tabular one-hot, grid polynomials, radial basis
//                         functions, or a matrix read from a file).
//   NeuralValueFunction   one hidden layer of tanh units over input features.
//
// A value function knows nothing of terminal states: algorithms mask them (a
// terminal state's value is 0 by definition, and the TD target multiplies
// f(s') by 1 - done).

// The interface every TD algorithm is written against.
//   Value(s, theta)                                f(s; theta)
//   AccumulateGradient(s, theta, scale, gradient)  gradient += scale * grad f
// kGradientDependsOnParameters is false for linear f, whose gradient phi(s)
// does not depend on theta; a mini-batch update can then be applied term by
// term without a gradient buffer.
template <typename F>
concept DifferentiableValueFunction = requires(const F& f, int s,
                                               std::span<const double> theta,
                                               double scale,
                                               std::span<double> gradient) {
  { f.num_states() } -> std::same_as<int>;
  { f.num_parameters() } -> std::same_as<int>;
  { f.Value(s, theta) } -> std::same_as<double>;
  { f.AccumulateGradient(s, theta, scale, gradient) } -> std::same_as<void>;
  { F::kGradientDependsOnParameters } -> std::convertible_to<bool>;
};

// A sparse S x d matrix in row-major CSR, one row of features per state. For
// S = 3, d = 2 (state 1 has no nonzero feature):
//
//   Phi = [ 1   0.5 ]     row_offsets = [0, 2, 2, 3]
//         [ 0   0   ]     columns     = [0, 1, 1]
//         [ 0   2   ]     values      = [1, 0.5, 2]
//
// Tabular features are the sparse identity (one entry per row), so a tabular
// value or update costs O(1); dense families store every entry.
class FeatureMatrix {
 public:
  // Throws InvalidInput when the arrays do not describe an S x d CSR matrix
  // (offsets not starting at 0 or decreasing, a column out of range) or hold a
  // value that is not finite.
  FeatureMatrix(int num_states, int num_features,
                std::vector<int32_t> row_offsets, std::vector<int32_t> columns,
                std::vector<double> values);
  // A dense S x d matrix given row-major; zeros are not stored.
  static FeatureMatrix FromDense(int num_states, int num_features,
                                 const std::vector<double>& phi_s_j);
  // The S x S identity: one-hot (tabular) features.
  static FeatureMatrix Identity(int num_states);

  int num_states() const { return num_states_; }
  int num_features() const { return num_features_; }
  int32_t row_begin(int s) const { return row_offsets_[s]; }
  int32_t row_end(int s) const { return row_offsets_[s + 1]; }
  int32_t column(int32_t k) const { return columns_[k]; }
  double value(int32_t k) const { return values_[k]; }
  // |phi(s)|^2.
  double SquaredNorm(int s) const {
    double sum = 0.0;
    for (int32_t k = row_offsets_[s]; k < row_offsets_[s + 1]; ++k) {
      sum += values_[k] * values_[k];
    }
    return sum;
  }
  // phi(s)' x.
  double Dot(int s, const double* x) const {
    double sum = 0.0;
    for (int32_t k = row_offsets_[s]; k < row_offsets_[s + 1]; ++k) {
      sum += values_[k] * x[columns_[k]];
    }
    return sum;
  }

 private:
  int num_states_;
  int num_features_;
  std::vector<int32_t> row_offsets_;
  std::vector<int32_t> columns_;
  std::vector<double> values_;
};

// f(s; theta) = phi(s)' theta, grad f(s; theta) = phi(s).
class LinearValueFunction {
 public:
  static constexpr bool kGradientDependsOnParameters = false;

  explicit LinearValueFunction(FeatureMatrix features)
      : features_(std::move(features)) {}

  int num_states() const { return features_.num_states(); }
  int num_parameters() const { return features_.num_features(); }
  const FeatureMatrix& features() const { return features_; }

  double Value(int s, std::span<const double> theta) const {
    return features_.Dot(s, theta.data());
  }
  void AccumulateGradient(int s, std::span<const double> /*theta*/,
                          double scale, std::span<double> gradient) const {
    for (int32_t k = features_.row_begin(s); k < features_.row_end(s); ++k) {
      gradient[features_.column(k)] += scale * features_.value(k);
    }
  }
  // theta_0 = 0, so f = 0 before any update.
  std::vector<double> InitialParameters() const {
    return std::vector<double>(num_parameters(), 0.0);
  }

 private:
  FeatureMatrix features_;
};

// f(s; theta) = b2 + sum_h w2[h] tanh(b1[h] + sum_i W1[h][i] x_i(s)), with H
// hidden units over the input features x(s) (a FeatureMatrix with n columns:
// the cell's (row, col) scaled to [-1, 1] on a grid, one-hot states
// otherwise). theta is
// laid out as [W1 (H x n, row-major), b1 (H), w2 (H), b2], H (n + 2) + 1
// numbers. The gradient is computed in one pass without a scratch buffer.
class NeuralValueFunction {
 public:
  static constexpr bool kGradientDependsOnParameters = true;

  // Throws InvalidInput unless 0 < hidden_units <= kMaxHiddenUnits.
  NeuralValueFunction(FeatureMatrix inputs, int hidden_units);

  static constexpr int kMaxHiddenUnits = 4096;

  int num_states() const { return inputs_.num_states(); }
  int num_parameters() const { return hidden_units_ * (num_inputs_ + 2) + 1; }
  int hidden_units() const { return hidden_units_; }
  const FeatureMatrix& inputs() const { return inputs_; }

  double Value(int s, std::span<const double> theta) const {
    const double* w1 = theta.data();
    const double* b1 = w1 + static_cast<size_t>(hidden_units_) * num_inputs_;
    const double* w2 = b1 + hidden_units_;
    double value = w2[hidden_units_];  // b2
    for (int h = 0; h < hidden_units_; ++h) {
      value += w2[h] * std::tanh(b1[h] + inputs_.Dot(s, w1 + h * num_inputs_));
    }
    return value;
  }
  void AccumulateGradient(int s, std::span<const double> theta, double scale,
                          std::span<double> gradient) const {
    const size_t b1_offset = static_cast<size_t>(hidden_units_) * num_inputs_;
    const size_t w2_offset = b1_offset + hidden_units_;
    const double* w1 = theta.data();
    const double* b1 = w1 + b1_offset;
    const double* w2 = w1 + w2_offset;
    for (int h = 0; h < hidden_units_; ++h) {
      const double z = std::tanh(b1[h] + inputs_.Dot(s, w1 + h * num_inputs_));
      // d tanh(a) / da = 1 - tanh(a)^2.
      const double back = scale * w2[h] * (1.0 - z * z);
      gradient[w2_offset + h] += scale * z;
      gradient[b1_offset + h] += back;
      double* w1_gradient = gradient.data() + h * num_inputs_;
      for (int32_t k = inputs_.row_begin(s); k < inputs_.row_end(s); ++k) {
        w1_gradient[inputs_.column(k)] += back * inputs_.value(k);
      }
    }
    gradient[w2_offset + hidden_units_] += scale;
  }
  // Glorot-uniform weights drawn from `seed` (W1 in +-sqrt(6 / (n + H)), w2 in
  // +-sqrt(6 / (H + 1))), biases 0.
  std::vector<double> InitialParameters(uint64_t seed) const;

 private:
  FeatureMatrix inputs_;
  int num_inputs_;
  int hidden_units_;
};

// Either concrete value function; algorithms dispatch on it once per run.
using AnyValueFunction = std::variant<LinearValueFunction, NeuralValueFunction>;

// The families a user chooses from, written as `--features` reads them:
//   tabular        one-hot: one parameter per state (f can equal V^pi exactly)
//   poly:D         monomials x^i y^j, i + j <= D, of the cell's row and column
//                  scaled to [-1, 1] (a constant included): (D+1)(D+2)/2
//   rbf:K[:W]      a constant plus K x K Gaussian bumps exp(-|u - c|^2 / 2W^2)
//                  over the grid, u the cell's (row, col) scaled to [0, 1],
//                  centres c evenly spaced on [0, 1]^2; the width W in the same
//                  units, by default the centre spacing 1/(K-1) (1 for K = 1)
//   file:PATH      S rows of d numbers, row s the features of state s
//   nn:H           a network with H tanh units over the cell's (row, col)
//                  scaled to [-1, 1] on a grid, one-hot states otherwise
// poly and rbf need a grid world. S counts the states the model shows
// (Mdp::num_shown_states): its own states, terminal, have all features 0.
// poly and rbf need a grid world. On a grid of one row (a corridor) or one
// column the coordinate that does not vary takes no part, as its powers and
// bumps would only repeat the constant: poly:D has the D + 1 powers of the
// other coordinate, rbf:K a constant and K bumps along it.
enum class FeatureFamily {
  kTabular,
  kPolynomial,
  kRadialBasis,
  kFile,
  kNeural
};

struct FeatureSpec {
  FeatureFamily family = FeatureFamily::kTabular;
  int degree = 0;            // poly
  int centres_per_side = 0;  // rbf
  double width = 0.0;        // rbf; 0: the centre spacing
  std::string path;          // file
  int hidden_units = 0;      // nn

  bool linear() const { return family != FeatureFamily::kNeural; }
  // The spec as ParseFeatureSpec reads it, with the rbf width made explicit.
  std::string ToString() const;
};

// Parses "tabular", "poly:3", "rbf:4", "rbf:4:0.5", "file:features.txt" or
// "nn:16". Throws InvalidInput naming the text and what is wrong with it.
FeatureSpec ParseFeatureSpec(const std::string& text);

// The feature matrix of a linear family on `mdp`. Throws InvalidInput for
// features that do not fit the world: a grid family on a model without a grid,
// a file whose row count is not S (shown states) or whose rows differ in
// length, a number in a file that is not finite (the message gives
// file:line).
FeatureMatrix BuildFeatures(const FeatureSpec& spec, const Mdp& mdp);

// The rank of the design a linear TD method solves with: the rows of phi at
// `states` (each listed once), over the features those rows touch (a feature
// none of them touches has no column in TD's systems; its parameter stays
// 0). Short of full rank, two parameter vectors give the same values on these
// states, and LSTD's matrix is singular. A full rank design says nothing of
// the states left out (a terminal state's f is never read).
struct DesignRank {
  int features = 0;  // the features the rows touch
  int rank = 0;      // numerical, by column-pivoted Householder QR
  bool full() const { return rank == features; }
};
// Dense: O(|states| d^2) time and |states| d doubles for d touched features,
// for the compact families (tabular features have full rank by construction).
DesignRank RankOfDesign(const FeatureMatrix& phi, std::span<const int> states);

// The compact families a TD study tries on `mdp`, richest first, each with the
// rank of its design over `states`: poly:3, poly:2, poly:1 on a grid, none
// without one. A polynomial of degree D needs D + 1 distinct values of a
// coordinate among the states (3 rows give x^3 = x), so small lakes, lakes
// whose terminal holes leave few states and corridors (which have the powers
// of one coordinate only) take a lower degree; tabular features, one per
// state, always fit.
struct RankedFeatures {
  FeatureSpec spec;
  DesignRank rank;
};
std::vector<RankedFeatures> RankCompactFeatures(const Mdp& mdp,
                                                std::span<const int> states);

// The value function of any family; the network's input features are the
// normalised grid coordinates on a grid, one-hot states otherwise.
AnyValueFunction BuildValueFunction(const FeatureSpec& spec, const Mdp& mdp);

// theta_0: zeros for linear f, the seeded initialisation for the network.
std::vector<double> InitialParameters(const AnyValueFunction& f, uint64_t seed);

// f(s; theta) for every state, 0 at terminal states (where V is 0 by
// definition and the TD targets never read f).
std::vector<double> ValuesOf(const AnyValueFunction& f, const Mdp& mdp,
                             std::span<const double> theta);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LEARNING_VALUE_FUNCTION_H_
