#include "bellman/mdp/csr_arrays.h"

#include <cmath>
#include <cstdint>
#include <string>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"

namespace bellman {
namespace {

// That the arrays of action `a` form a CSR matrix of S rows at all, before
// any of its indices is followed.
void CheckCsr(const CsrActionArrays& rows, int a, int num_states,
              const std::string& context) {
  const auto fail = [&](const std::string& what) {
    throw InvalidInput(internal::StrFormat("%s[%d]: ", context.c_str(), a) +
                       what);
  };
  if (rows.indptr.size() != static_cast<size_t>(num_states) + 1) {
    fail(internal::StrFormat("indptr has %zu entries, not S + 1 = %d",
                             rows.indptr.size(), num_states + 1));
  }
  const size_t entries = rows.indices.size();
  if (rows.probabilities.size() != entries || rows.rewards.size() != entries) {
    fail(internal::StrFormat(
        "indices, data and rewards differ in length (%zu, %zu, %zu)", entries,
        rows.probabilities.size(), rows.rewards.size()));
  }
  const std::span<const int64_t> indptr = rows.indptr;
  if (indptr[0] != 0 || indptr[num_states] != static_cast<int64_t>(entries)) {
    fail(internal::StrFormat(
        "indptr must run from 0 to the %zu entries, got %lld to %lld", entries,
        static_cast<long long>(indptr[0]),
        static_cast<long long>(indptr[num_states])));
  }
  for (int s = 0; s < num_states; ++s) {
    if (indptr[s + 1] < indptr[s]) {
      fail(internal::StrFormat("indptr decreases at state %d", s));
    }
  }
}

// A terminal state takes no outcomes; the only ones it may list are its
// absorbing self-loop with reward 0, probabilities summing to 1.
void CheckTerminalRow(const MdpBuilder& builder, const CsrActionArrays& rows,
                      int s, int a, const std::string& context) {
  double sum = 0.0;
  for (int64_t k = rows.indptr[s]; k < rows.indptr[s + 1]; ++k) {
    const double p = rows.probabilities[k];
    const int64_t next = rows.indices[k];
    const double r = rows.rewards[k];
    if (!(p >= 0.0 && p <= 1.0)) {
      throw InvalidInput(internal::StrFormat(
          "%s: state %d, action %d, next state %lld: probability %s is not a "
          "number in [0, 1]",
          context.c_str(), s, a, static_cast<long long>(next),
          internal::FormatNumber(p).c_str()));
    }
    if (p == 0.0) continue;
    if (next != s || r != 0.0) {
      throw InvalidInput(internal::StrFormat(
          "%s: state %d is terminal but action %d leads to state %lld with "
          "probability %s and reward %s; a terminal state only stays put, for "
          "nothing",
          context.c_str(), s, a, static_cast<long long>(next),
          internal::FormatNumber(p).c_str(),
          internal::FormatNumber(r).c_str()));
    }
    sum += p;
  }
  if (rows.indptr[s + 1] > rows.indptr[s]) builder.CheckRowSum(s, a, sum);
}

}  // namespace

Mdp BuildMdpFromCsr(const CsrModel& model) {
  const int num_states = model.num_states;
  const int num_actions = static_cast<int>(model.actions.size());
  const std::string& context = model.context;
  MdpBuilder builder(num_states, num_actions);  // checks S, A > 0
  builder.SetContext(context);
  builder.SetRowSumTolerance(model.row_sum_tolerance);
  std::vector<uint8_t> is_terminal(num_states, 0);
  for (const int64_t s : model.terminal) {
    if (s < 0 || s >= num_states) {
      throw InvalidInput(internal::StrFormat(
          "%s: terminal state %lld out of range [0, %d)", context.c_str(),
          static_cast<long long>(s), num_states));
    }
    builder.SetTerminal(static_cast<int>(s));
    is_terminal[s] = 1;
  }
  int64_t entries = 0;
  for (int a = 0; a < num_actions; ++a) {
    CheckCsr(model.actions[a], a, num_states, context);
    entries += static_cast<int64_t>(model.actions[a].indices.size());
  }
  if (!model.start.empty()) {
    if (model.start.size() != static_cast<size_t>(num_states)) {
      throw InvalidInput(internal::StrFormat(
          "%s: the start distribution has %zu entries, not S = %d",
          context.c_str(), model.start.size(), num_states));
    }
    builder.SetStartDistribution(model.start);
  }
  if (!model.state_names.empty()) builder.SetStateNames(model.state_names);
  if (!model.action_names.empty()) builder.SetActionNames(model.action_names);
  builder.Reserve(entries);
  // Action-major, state by state: the builder's row order, its fast path.
  for (int a = 0; a < num_actions; ++a) {
    const CsrActionArrays& rows = model.actions[a];
    for (int s = 0; s < num_states; ++s) {
      if (is_terminal[s]) {
        CheckTerminalRow(builder, rows, s, a, context);
        continue;
      }
      for (int64_t k = rows.indptr[s]; k < rows.indptr[s + 1]; ++k) {
        const int64_t next = rows.indices[k];
        if (next < 0 || next >= num_states) {
          throw InvalidInput(internal::StrFormat(
              "%s: state %d, action %d: next state %lld out of range [0, %d)",
              context.c_str(), s, a, static_cast<long long>(next), num_states));
        }
        builder.AddTransition(s, a, static_cast<int>(next),
                              rows.probabilities[k], rows.rewards[k]);
      }
    }
  }
  return std::move(builder).Build();
}

}  // namespace bellman
