#ifndef BELLMAN_BACKENDS_LP_PROBLEM_H_
#define BELLMAN_BACKENDS_LP_PROBLEM_H_

#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace bellman {

enum class LpSense { kMinimize, kMaximize };

// One coefficient of a row being added: A(row, col) += value.
struct LpTerm {
  int col;
  double value;
};

// The constraint matrix in compressed sparse column form, as solvers that load
// by column want it. Column j holds the entries k in [col_start[j],
// col_start[j+1]): A(row_index[k], j) = value[k], rows strictly increasing
// within a column. For
//
//       | 1 0 2 |
//   A = | 0 0 3 |     col_start = {0, 1, 1, 3}
//                     row_index = {0, 0, 1}
//                     value     = {1, 2, 3}
struct LpColumnMatrix {
  std::vector<int> col_start;
  std::vector<int> row_index;
  std::vector<double> value;
};

// A linear program, independent of any solver:
//
//   minimise or maximise   c'x + objective_offset
//   subject to             row_lower <= A x <= row_upper
//                          col_lower <=  x  <= col_upper
//
// Columns (variables) and rows (constraints) are numbered from 0 in the order
// they are added. A bound may be infinite (kInfinity with its sign); an
// equality row or a fixed column has lower == upper. The matrix is kept as the
// list of (row, col, value) entries in the order they were added; entries
// naming the same (row, col) add up, so a row may list a column twice.
//
// The builders do not check their arguments, so that rows may name columns
// added later; Validate() checks the whole problem, and every LpSolver calls
// it. Setters that index an existing row or column do check the index, since
// writing out of range would corrupt memory. Names are optional and serve only
// error messages.
//
// Example, max 3x + 5y subject to 3x + 2y <= 18, x, y >= 0:
//
//   LpProblem lp(LpSense::kMaximize);
//   const int x = lp.AddColumn(0, LpProblem::kInfinity, 3, "x");
//   const int y = lp.AddColumn(0, LpProblem::kInfinity, 5, "y");
//   lp.AddRow(-LpProblem::kInfinity, 18, {{x, 3}, {y, 2}}, "capacity");
class LpProblem {
 public:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  explicit LpProblem(LpSense sense = LpSense::kMinimize) : sense_(sense) {}

  LpSense sense() const { return sense_; }
  void set_sense(LpSense sense) { sense_ = sense; }
  double objective_offset() const { return objective_offset_; }
  void set_objective_offset(double offset) { objective_offset_ = offset; }

  // Adds a column with the given bounds and objective coefficient; returns its
  // index.
  int AddColumn(double lower, double upper, double cost, std::string name = {});

  // Adds the row lower <= sum_k terms[k].value * x[terms[k].col] <= upper in
  // O(terms.size()); returns its index.
  int AddRow(double lower, double upper, std::span<const LpTerm> terms,
             std::string name = {});
  int AddRow(double lower, double upper, std::initializer_list<LpTerm> terms,
             std::string name = {});

  // A(row, col) += value, for building the matrix column by column.
  void AddEntry(int row, int col, double value);

  // Throw InvalidInput if the index is out of range.
  void set_cost(int col, double cost);
  void set_col_bounds(int col, double lower, double upper);
  void set_row_bounds(int row, double lower, double upper);

  int num_cols() const { return static_cast<int>(cost_.size()); }
  int num_rows() const { return static_cast<int>(row_lower_.size()); }
  // Entries as added, before duplicates are summed.
  int num_entries() const { return static_cast<int>(entry_value_.size()); }

  const std::vector<double>& cost() const { return cost_; }
  const std::vector<double>& col_lower() const { return col_lower_; }
  const std::vector<double>& col_upper() const { return col_upper_; }
  const std::vector<double>& row_lower() const { return row_lower_; }
  const std::vector<double>& row_upper() const { return row_upper_; }
  const std::vector<int>& entry_row() const { return entry_row_; }
  const std::vector<int>& entry_col() const { return entry_col_; }
  const std::vector<double>& entry_value() const { return entry_value_; }
  // Empty when the column or row was added without a name.
  const std::string& col_name(int col) const { return col_name_.at(col); }
  const std::string& row_name(int row) const { return row_name_.at(row); }

  // Throws InvalidInput, naming the row, column or entry, on: a NaN or infinite
  // cost, coefficient or offset; a NaN bound; lower > upper; a lower bound of
  // +infinity or an upper bound of -infinity; an entry whose row or column is
  // out of range.
  void Validate() const;

  // A in compressed sparse column form, duplicates summed and entries that sum
  // to exactly zero dropped; O(num_entries + num_rows + num_cols). Throws
  // InvalidInput on an entry out of range.
  LpColumnMatrix ColumnMatrix() const;

  // For checking a solution: c'x + offset, the row activities A x, and the
  // largest amount by which x or A x leaves its bounds (0 when x is feasible).
  // x must have num_cols() values and the entries must be in range.
  double ObjectiveValue(std::span<const double> x) const;
  std::vector<double> RowActivities(std::span<const double> x) const;
  double MaxBoundViolation(std::span<const double> x) const;

  // "row 3" or "row 3 ('capacity')", for messages.
  std::string ColLabel(int col) const;
  std::string RowLabel(int row) const;

 private:
  void CheckCol(int col, const char* what) const;
  void CheckRow(int row, const char* what) const;

  LpSense sense_;
  double objective_offset_ = 0.0;
  std::vector<double> cost_;
  std::vector<double> col_lower_;
  std::vector<double> col_upper_;
  std::vector<std::string> col_name_;
  std::vector<double> row_lower_;
  std::vector<double> row_upper_;
  std::vector<std::string> row_name_;
  std::vector<int> entry_row_;
  std::vector<int> entry_col_;
  std::vector<double> entry_value_;
};

}  // namespace bellman

#endif  // BELLMAN_BACKENDS_LP_PROBLEM_H_
