#include "bellman/backends/lp_problem.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

std::string Label(const char* kind, int index, const std::string& name) {
  std::string label = internal::StrFormat("%s %d", kind, index);
  if (!name.empty()) label += " ('" + name + "')";
  return label;
}

// Shared by columns and rows; `what` is the label used in the message.
void CheckBounds(const std::string& what, double lower, double upper) {
  if (std::isnan(lower) || std::isnan(upper)) {
    throw InvalidInput("LP " + what + ": bound is NaN");
  }
  if (lower == LpProblem::kInfinity || upper == -LpProblem::kInfinity) {
    throw InvalidInput(
        internal::StrFormat("LP %s: bounds [%s, %s] admit no finite value",
                            what.c_str(), internal::FormatNumber(lower).c_str(),
                            internal::FormatNumber(upper).c_str()));
  }
  if (lower > upper) {
    throw InvalidInput(
        internal::StrFormat("LP %s: lower bound %s exceeds upper bound %s",
                            what.c_str(), internal::FormatNumber(lower).c_str(),
                            internal::FormatNumber(upper).c_str()));
  }
}

}  // namespace

int LpProblem::AddColumn(double lower, double upper, double cost,
                         std::string name) {
  cost_.push_back(cost);
  col_lower_.push_back(lower);
  col_upper_.push_back(upper);
  col_name_.push_back(std::move(name));
  return num_cols() - 1;
}

int LpProblem::AddRow(double lower, double upper, std::span<const LpTerm> terms,
                      std::string name) {
  const int row = num_rows();
  row_lower_.push_back(lower);
  row_upper_.push_back(upper);
  row_name_.push_back(std::move(name));
  for (const LpTerm& term : terms) {
    entry_row_.push_back(row);
    entry_col_.push_back(term.col);
    entry_value_.push_back(term.value);
  }
  return row;
}

int LpProblem::AddRow(double lower, double upper,
                      std::initializer_list<LpTerm> terms, std::string name) {
  return AddRow(lower, upper,
                std::span<const LpTerm>(terms.begin(), terms.size()),
                std::move(name));
}

void LpProblem::AddEntry(int row, int col, double value) {
  entry_row_.push_back(row);
  entry_col_.push_back(col);
  entry_value_.push_back(value);
}

void LpProblem::CheckCol(int col, const char* what) const {
  if (col < 0 || col >= num_cols()) {
    throw InvalidInput(
        internal::StrFormat("LpProblem::%s: column %d out of range [0, %d)",
                            what, col, num_cols()));
  }
}

void LpProblem::CheckRow(int row, const char* what) const {
  if (row < 0 || row >= num_rows()) {
    throw InvalidInput(internal::StrFormat(
        "LpProblem::%s: row %d out of range [0, %d)", what, row, num_rows()));
  }
}

void LpProblem::set_cost(int col, double cost) {
  CheckCol(col, "set_cost");
  cost_[col] = cost;
}

void LpProblem::set_col_bounds(int col, double lower, double upper) {
  CheckCol(col, "set_col_bounds");
  col_lower_[col] = lower;
  col_upper_[col] = upper;
}

void LpProblem::set_row_bounds(int row, double lower, double upper) {
  CheckRow(row, "set_row_bounds");
  row_lower_[row] = lower;
  row_upper_[row] = upper;
}

std::string LpProblem::ColLabel(int col) const {
  return Label("column", col, col_name_.at(col));
}

std::string LpProblem::RowLabel(int row) const {
  return Label("row", row, row_name_.at(row));
}

void LpProblem::Validate() const {
  if (!std::isfinite(objective_offset_)) {
    throw InvalidInput("LP objective offset is " +
                       internal::FormatNumber(objective_offset_));
  }
  for (int col = 0; col < num_cols(); ++col) {
    if (!std::isfinite(cost_[col])) {
      throw InvalidInput(
          internal::StrFormat("LP %s: cost is %s", ColLabel(col).c_str(),
                              internal::FormatNumber(cost_[col]).c_str()));
    }
    CheckBounds(ColLabel(col), col_lower_[col], col_upper_[col]);
  }
  for (int row = 0; row < num_rows(); ++row) {
    CheckBounds(RowLabel(row), row_lower_[row], row_upper_[row]);
  }
  for (int k = 0; k < num_entries(); ++k) {
    const int row = entry_row_[k];
    const int col = entry_col_[k];
    if (row < 0 || row >= num_rows()) {
      throw InvalidInput(internal::StrFormat(
          "LP entry %d (row %d, column %d): row out of range [0, %d)", k, row,
          col, num_rows()));
    }
    if (col < 0 || col >= num_cols()) {
      throw InvalidInput(internal::StrFormat(
          "LP entry %d in %s: column %d out of range [0, %d)", k,
          RowLabel(row).c_str(), col, num_cols()));
    }
    if (!std::isfinite(entry_value_[k])) {
      throw InvalidInput(
          internal::StrFormat("LP entry %d in %s, %s: coefficient is %s", k,
                              RowLabel(row).c_str(), ColLabel(col).c_str(),
                              internal::FormatNumber(entry_value_[k]).c_str()));
    }
  }
}

LpColumnMatrix LpProblem::ColumnMatrix() const {
  const int m = num_rows();
  const int n = num_cols();
  const int nnz = num_entries();
  for (int k = 0; k < nnz; ++k) {
    if (entry_row_[k] < 0 || entry_row_[k] >= m || entry_col_[k] < 0 ||
        entry_col_[k] >= n) {
      throw InvalidInput(internal::StrFormat(
          "LP entry %d (row %d, column %d) out of range for a %d x %d matrix",
          k, entry_row_[k], entry_col_[k], m, n));
    }
  }

  // Two stable counting sorts, by row and then by column, leave each column's
  // entries in increasing row order, so duplicates end up adjacent.
  std::vector<int> row_start(m + 1, 0);
  for (int k = 0; k < nnz; ++k) ++row_start[entry_row_[k] + 1];
  for (int i = 0; i < m; ++i) row_start[i + 1] += row_start[i];
  std::vector<int> by_row(nnz);
  for (int k = 0; k < nnz; ++k) by_row[row_start[entry_row_[k]]++] = k;

  std::vector<int> col_start(n + 1, 0);
  for (int k = 0; k < nnz; ++k) ++col_start[entry_col_[k] + 1];
  for (int j = 0; j < n; ++j) col_start[j + 1] += col_start[j];
  std::vector<int> next(col_start.begin(), col_start.end() - 1);
  std::vector<int> sorted(nnz);
  for (const int k : by_row) sorted[next[entry_col_[k]]++] = k;

  LpColumnMatrix matrix;
  matrix.col_start.assign(n + 1, 0);
  matrix.row_index.reserve(nnz);
  matrix.value.reserve(nnz);
  for (int j = 0; j < n; ++j) {
    for (int p = col_start[j]; p < col_start[j + 1];) {
      const int row = entry_row_[sorted[p]];
      double sum = 0.0;
      for (; p < col_start[j + 1] && entry_row_[sorted[p]] == row; ++p) {
        sum += entry_value_[sorted[p]];
      }
      if (sum != 0.0) {
        matrix.row_index.push_back(row);
        matrix.value.push_back(sum);
      }
    }
    matrix.col_start[j + 1] = static_cast<int>(matrix.row_index.size());
  }
  return matrix;
}

double LpProblem::ObjectiveValue(std::span<const double> x) const {
  double value = objective_offset_;
  for (int col = 0; col < num_cols(); ++col) value += cost_[col] * x[col];
  return value;
}

std::vector<double> LpProblem::RowActivities(std::span<const double> x) const {
  std::vector<double> activity(num_rows(), 0.0);
  for (int k = 0; k < num_entries(); ++k) {
    activity[entry_row_[k]] += entry_value_[k] * x[entry_col_[k]];
  }
  return activity;
}

double LpProblem::MaxBoundViolation(std::span<const double> x) const {
  double violation = 0.0;
  const auto update = [&violation](double value, double lower, double upper) {
    violation = std::max({violation, lower - value, value - upper});
  };
  for (int col = 0; col < num_cols(); ++col) {
    update(x[col], col_lower_[col], col_upper_[col]);
  }
  const std::vector<double> activity = RowActivities(x);
  for (int row = 0; row < num_rows(); ++row) {
    update(activity[row], row_lower_[row], row_upper_[row]);
  }
  return violation;
}

}  // namespace bellman
