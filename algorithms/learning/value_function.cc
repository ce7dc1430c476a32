#include "bellman/algorithms/learning/value_function.h"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <numeric>
#include <sstream>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/quoted_field.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr const char* kFamilies =
    "tabular, poly:DEGREE, rbf:K[:WIDTH], file:PATH, nn:HIDDEN";

// A whole word as a finite double, or false.
bool ParseDouble(std::string_view word, double* value) {
  const char* end = word.data() + word.size();
  const auto [stop, error] = std::from_chars(word.data(), end, *value);
  return error == std::errc() && stop == end && std::isfinite(*value);
}

bool ParsePositiveInt(std::string_view word, int* value) {
  const char* end = word.data() + word.size();
  const auto [stop, error] = std::from_chars(word.data(), end, *value);
  return error == std::errc() && stop == end && *value > 0;
}

std::vector<std::string> SplitColons(const std::string& text) {
  std::vector<std::string> parts;
  size_t begin = 0;
  while (true) {
    const size_t colon = text.find(':', begin);
    parts.push_back(text.substr(begin, colon - begin));
    if (colon == std::string::npos) return parts;
    begin = colon + 1;
  }
}

const GridLayout& RequireGrid(const FeatureSpec& spec, const Mdp& mdp) {
  if (!mdp.grid()) {
    throw InvalidInput("features '" + spec.ToString() +
                       "' need a grid world; this model has no grid (use "
                       "tabular or file:PATH)");
  }
  return *mdp.grid();
}

// A coordinate in [0, 1]: 0 for the first row (or column), 1 for the last.
double Unit(int index, int count) {
  return count > 1 ? static_cast<double>(index) / (count - 1) : 0.0;
}

// On a grid of one row (or one column) that coordinate is the same in every
// cell: its powers would copy the constant, so only the coordinates that vary
// take part.
bool RowsVary(const GridLayout& grid) { return grid.rows > 1; }
bool ColsVary(const GridLayout& grid) { return grid.cols > 1; }

FeatureMatrix PolynomialFeatures(int degree, const GridLayout& grid) {
  // (i, j) of x^i y^j, by total degree, then by falling i.
  std::vector<std::pair<int, int>> exponents;
  for (int total = 0; total <= degree; ++total) {
    for (int i = total; i >= 0; --i) {
      const int j = total - i;
      if ((i > 0 && !RowsVary(grid)) || (j > 0 && !ColsVary(grid))) continue;
      exponents.emplace_back(i, j);
    }
  }
  const int S = grid.rows * grid.cols;
  const int d = static_cast<int>(exponents.size());
  std::vector<double> phi_s_j(static_cast<size_t>(S) * d);
  for (int s = 0; s < S; ++s) {
    const double x = 2.0 * Unit(s / grid.cols, grid.rows) - 1.0;
    const double y = 2.0 * Unit(s % grid.cols, grid.cols) - 1.0;
    double* row = &phi_s_j[static_cast<size_t>(s) * d];
    for (int j = 0; j < d; ++j) {
      row[j] =
          std::pow(x, exponents[j].first) * std::pow(y, exponents[j].second);
    }
  }
  return FeatureMatrix::FromDense(S, d, phi_s_j);
}

FeatureMatrix RadialBasisFeatures(int k, double width, const GridLayout& grid) {
  const int row_centres = RowsVary(grid) ? k : 1;
  const int col_centres = ColsVary(grid) ? k : 1;
  const int S = grid.rows * grid.cols;
  const int d = row_centres * col_centres + 1;
  // A centre's coordinate along an axis of one cell is that cell's, 0.
  const auto centre = [k](int i, bool varies) {
    return !varies ? 0.0 : (k > 1 ? Unit(i, k) : 0.5);
  };
  std::vector<double> phi_s_j(static_cast<size_t>(S) * d);
  for (int s = 0; s < S; ++s) {
    const double u = Unit(s / grid.cols, grid.rows);
    const double v = Unit(s % grid.cols, grid.cols);
    double* row = &phi_s_j[static_cast<size_t>(s) * d];
    row[0] = 1.0;
    for (int i = 0; i < row_centres; ++i) {
      for (int j = 0; j < col_centres; ++j) {
        const double du = u - centre(i, RowsVary(grid));
        const double dv = v - centre(j, ColsVary(grid));
        row[1 + i * col_centres + j] =
            std::exp(-(du * du + dv * dv) / (2.0 * width * width));
      }
    }
  }
  return FeatureMatrix::FromDense(S, d, phi_s_j);
}

// One row per state the model shows (Mdp::num_shown_states), as the user
// writes it; the model's own states are terminal, valued 0 whatever their
// features, and get a row of zeros.
FeatureMatrix FileFeatures(const std::string& path, const Mdp& mdp) {
  const int num_states = mdp.num_shown_states();
  const std::string text = ReadTextFile(path, "feature");
  std::istringstream lines(text);
  std::string line;
  std::vector<double> phi_s_j;
  int num_features = -1;
  int rows = 0;
  for (int line_number = 1; std::getline(lines, line); ++line_number) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string word;
    int count = 0;
    while (words >> word) {
      double value = 0.0;
      if (!ParseDouble(word, &value)) {
        throw InvalidInput(internal::StrFormat(
            "%s:%d: %s is not a finite number", path.c_str(), line_number,
            internal::QuotedField(word).c_str()));
      }
      phi_s_j.push_back(value);
      ++count;
    }
    if (count == 0) continue;
    if (num_features < 0) num_features = count;
    if (count != num_features) {
      throw InvalidInput(
          internal::StrFormat("%s:%d: %d features on this row, %d on the first",
                              path.c_str(), line_number, count, num_features));
    }
    ++rows;
  }
  if (rows != num_states) {
    throw InvalidInput(internal::StrFormat(
        "%s: %d rows of features for a model of %d states (one row per state)",
        path.c_str(), rows, num_states));
  }
  phi_s_j.resize(static_cast<size_t>(mdp.num_states()) * num_features, 0.0);
  return FeatureMatrix::FromDense(mdp.num_states(), num_features, phi_s_j);
}

// One-hot features of the states the model shows; its own states (terminal)
// get none, so that there is one parameter per shown state.
FeatureMatrix TabularFeatures(const Mdp& mdp) {
  const int shown = mdp.num_shown_states();
  std::vector<int32_t> row_offsets(mdp.num_states() + 1);
  for (int s = 0; s <= mdp.num_states(); ++s) {
    row_offsets[s] = std::min(s, shown);
  }
  std::vector<int32_t> columns(shown);
  std::iota(columns.begin(), columns.end(), 0);
  return FeatureMatrix(mdp.num_states(), shown, std::move(row_offsets),
                       std::move(columns), std::vector<double>(shown, 1.0));
}

// Inputs of the network: (row, col) scaled to [-1, 1] on a grid.
FeatureMatrix GridCoordinates(const GridLayout& grid) {
  const int S = grid.rows * grid.cols;
  std::vector<double> x_s_i(static_cast<size_t>(S) * 2);
  for (int s = 0; s < S; ++s) {
    x_s_i[2 * s] = 2.0 * Unit(s / grid.cols, grid.rows) - 1.0;
    x_s_i[2 * s + 1] = 2.0 * Unit(s % grid.cols, grid.cols) - 1.0;
  }
  return FeatureMatrix::FromDense(S, 2, x_s_i);
}

}  // namespace

FeatureMatrix::FeatureMatrix(int num_states, int num_features,
                             std::vector<int32_t> row_offsets,
                             std::vector<int32_t> columns,
                             std::vector<double> values)
    : num_states_(num_states),
      num_features_(num_features),
      row_offsets_(std::move(row_offsets)),
      columns_(std::move(columns)),
      values_(std::move(values)) {
  if (num_states <= 0 || num_features <= 0) {
    throw InvalidInput(internal::StrFormat(
        "feature matrix: %d x %d has no entries", num_states, num_features));
  }
  if (row_offsets_.size() != static_cast<size_t>(num_states) + 1 ||
      row_offsets_.front() != 0 ||
      static_cast<size_t>(row_offsets_.back()) != columns_.size() ||
      columns_.size() != values_.size()) {
    throw InvalidInput("feature matrix: the CSR arrays do not fit together");
  }
  for (int s = 0; s < num_states; ++s) {
    if (row_offsets_[s + 1] < row_offsets_[s]) {
      throw InvalidInput(internal::StrFormat(
          "feature matrix: row offsets decrease at state %d", s));
    }
  }
  for (size_t k = 0; k < columns_.size(); ++k) {
    if (columns_[k] < 0 || columns_[k] >= num_features) {
      throw InvalidInput(
          internal::StrFormat("feature matrix: column %d out of range",
                              static_cast<int>(columns_[k])));
    }
    if (!std::isfinite(values_[k])) {
      throw InvalidInput("feature matrix: a value is not finite");
    }
  }
}

FeatureMatrix FeatureMatrix::FromDense(int num_states, int num_features,
                                       const std::vector<double>& phi_s_j) {
  std::vector<int32_t> row_offsets = {0};
  std::vector<int32_t> columns;
  std::vector<double> values;
  for (int s = 0; s < num_states; ++s) {
    for (int j = 0; j < num_features; ++j) {
      const double value = phi_s_j[static_cast<size_t>(s) * num_features + j];
      if (value == 0.0) continue;
      columns.push_back(j);
      values.push_back(value);
    }
    row_offsets.push_back(static_cast<int32_t>(columns.size()));
  }
  return FeatureMatrix(num_states, num_features, std::move(row_offsets),
                       std::move(columns), std::move(values));
}

FeatureMatrix FeatureMatrix::Identity(int num_states) {
  std::vector<int32_t> row_offsets(num_states + 1);
  std::vector<int32_t> columns(num_states);
  for (int s = 0; s <= num_states; ++s) row_offsets[s] = s;
  for (int s = 0; s < num_states; ++s) columns[s] = s;
  return FeatureMatrix(num_states, num_states, std::move(row_offsets),
                       std::move(columns),
                       std::vector<double>(num_states, 1.0));
}

NeuralValueFunction::NeuralValueFunction(FeatureMatrix inputs, int hidden_units)
    : inputs_(std::move(inputs)),
      num_inputs_(inputs_.num_features()),
      hidden_units_(hidden_units) {
  if (hidden_units <= 0 || hidden_units > kMaxHiddenUnits) {
    throw InvalidInput(
        internal::StrFormat("a network needs 1 to %d hidden units, got %d",
                            kMaxHiddenUnits, hidden_units));
  }
}

std::vector<double> NeuralValueFunction::InitialParameters(
    uint64_t seed) const {
  Rng rng(seed);
  std::vector<double> theta(num_parameters(), 0.0);
  const double w1_limit = std::sqrt(6.0 / (num_inputs_ + hidden_units_));
  const double w2_limit = std::sqrt(6.0 / (hidden_units_ + 1));
  const size_t w1_size = static_cast<size_t>(hidden_units_) * num_inputs_;
  for (size_t i = 0; i < w1_size; ++i) {
    theta[i] = w1_limit * (2.0 * UniformDouble(rng) - 1.0);
  }
  const size_t w2_offset = w1_size + hidden_units_;
  for (int h = 0; h < hidden_units_; ++h) {
    theta[w2_offset + h] = w2_limit * (2.0 * UniformDouble(rng) - 1.0);
  }
  return theta;
}

std::string FeatureSpec::ToString() const {
  switch (family) {
    case FeatureFamily::kTabular:
      return "tabular";
    case FeatureFamily::kPolynomial:
      return internal::StrFormat("poly:%d", degree);
    case FeatureFamily::kRadialBasis: {
      const double w =
          width > 0.0
              ? width
              : (centres_per_side > 1 ? 1.0 / (centres_per_side - 1) : 1.0);
      return internal::StrFormat("rbf:%d:%s", centres_per_side,
                                 internal::FormatNumber(w).c_str());
    }
    case FeatureFamily::kFile:
      return "file:" + path;
    case FeatureFamily::kNeural:
      return internal::StrFormat("nn:%d", hidden_units);
  }
  return "unknown";
}

FeatureSpec ParseFeatureSpec(const std::string& text) {
  const std::vector<std::string> parts = SplitColons(text);
  const std::string& family = parts[0];
  const auto fail = [&](const std::string& why) -> FeatureSpec {
    throw InvalidInput("features '" + text + "': " + why);
  };
  FeatureSpec spec;
  if (family == "tabular") {
    if (parts.size() != 1) return fail("tabular takes no parameter");
    spec.family = FeatureFamily::kTabular;
  } else if (family == "poly") {
    spec.family = FeatureFamily::kPolynomial;
    if (parts.size() != 2 || !ParsePositiveInt(parts[1], &spec.degree)) {
      return fail("the degree must be a positive integer (poly:3)");
    }
    if (spec.degree > 20) return fail("degrees above 20 are not supported");
  } else if (family == "rbf") {
    spec.family = FeatureFamily::kRadialBasis;
    if (parts.size() < 2 || parts.size() > 3 ||
        !ParsePositiveInt(parts[1], &spec.centres_per_side)) {
      return fail(
          "rbf:K[:WIDTH] needs a positive number of centres per side K");
    }
    if (spec.centres_per_side > 64) return fail("at most 64 centres per side");
    if (parts.size() == 3 &&
        (!ParseDouble(parts[2], &spec.width) || !(spec.width > 0.0))) {
      return fail("the width must be a positive number");
    }
  } else if (family == "file") {
    spec.family = FeatureFamily::kFile;
    spec.path = text.size() > 5 ? text.substr(5) : "";
    if (spec.path.empty()) return fail("file:PATH needs a path");
  } else if (family == "nn") {
    spec.family = FeatureFamily::kNeural;
    if (parts.size() != 2 || !ParsePositiveInt(parts[1], &spec.hidden_units) ||
        spec.hidden_units > NeuralValueFunction::kMaxHiddenUnits) {
      return fail(
          internal::StrFormat("the hidden units must be an integer in 1..%d",
                              NeuralValueFunction::kMaxHiddenUnits));
    }
  } else {
    return fail(std::string("unknown family (expected ") + kFamilies + ")");
  }
  return spec;
}

FeatureMatrix BuildFeatures(const FeatureSpec& spec, const Mdp& mdp) {
  switch (spec.family) {
    case FeatureFamily::kTabular:
      return TabularFeatures(mdp);
    case FeatureFamily::kPolynomial:
      return PolynomialFeatures(spec.degree, RequireGrid(spec, mdp));
    case FeatureFamily::kRadialBasis: {
      const int k = spec.centres_per_side;
      const double width =
          spec.width > 0.0 ? spec.width : (k > 1 ? 1.0 / (k - 1) : 1.0);
      return RadialBasisFeatures(k, width, RequireGrid(spec, mdp));
    }
    case FeatureFamily::kFile:
      return FileFeatures(spec.path, mdp);
    case FeatureFamily::kNeural:
      break;
  }
  throw InvalidInput("features '" + spec.ToString() +
                     "' are a network, not a linear family");
}

DesignRank RankOfDesign(const FeatureMatrix& phi, std::span<const int> states) {
  DesignRank result;
  std::vector<int> column(phi.num_features(), -1);
  for (const int s : states) {
    for (int32_t k = phi.row_begin(s); k < phi.row_end(s); ++k) {
      if (column[phi.column(k)] < 0) column[phi.column(k)] = result.features++;
    }
  }
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(
      static_cast<Eigen::Index>(states.size()), result.features);
  for (size_t i = 0; i < states.size(); ++i) {
    for (int32_t k = phi.row_begin(states[i]); k < phi.row_end(states[i]);
         ++k) {
      design(static_cast<Eigen::Index>(i), column[phi.column(k)]) =
          phi.value(k);
    }
  }
  result.rank = static_cast<int>(
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(design).rank());
  return result;
}

std::vector<RankedFeatures> RankCompactFeatures(const Mdp& mdp,
                                                std::span<const int> states) {
  std::vector<RankedFeatures> ranked;
  if (!mdp.grid()) return ranked;
  for (const int degree : {3, 2, 1}) {
    FeatureSpec spec;
    spec.family = FeatureFamily::kPolynomial;
    spec.degree = degree;
    ranked.push_back({spec, RankOfDesign(BuildFeatures(spec, mdp), states)});
  }
  return ranked;
}

AnyValueFunction BuildValueFunction(const FeatureSpec& spec, const Mdp& mdp) {
  if (spec.linear()) return LinearValueFunction(BuildFeatures(spec, mdp));
  return NeuralValueFunction(
      mdp.grid() ? GridCoordinates(*mdp.grid()) : TabularFeatures(mdp),
      spec.hidden_units);
}

std::vector<double> InitialParameters(const AnyValueFunction& f,
                                      uint64_t seed) {
  if (const auto* linear = std::get_if<LinearValueFunction>(&f)) {
    return linear->InitialParameters();
  }
  return std::get<NeuralValueFunction>(f).InitialParameters(seed);
}

std::vector<double> ValuesOf(const AnyValueFunction& f, const Mdp& mdp,
                             std::span<const double> theta) {
  return std::visit(
      [&](const auto& function) {
        std::vector<double> values(mdp.num_states(), 0.0);
        for (int s = 0; s < mdp.num_states(); ++s) {
          if (!mdp.is_terminal(s)) values[s] = function.Value(s, theta);
        }
        return values;
      },
      f);
}

}  // namespace bellman
