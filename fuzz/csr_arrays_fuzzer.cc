// BuildMdpFromCsr, the check behind the Python module's from_arrays, on
// arrays decoded from the bytes: shapes that disagree (indptr of the wrong
// length, data shorter than indices), index pointers that start elsewhere or
// decrease, next states and terminal states out of range, probabilities and
// rewards of every magnitude with NaN and infinities, start distributions of
// any length. Every input must end in InvalidInput or a model whose rows are
// distributions, never a read outside the arrays.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "bellman/fuzz/fuzz_bytes.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/csr_arrays.h"

namespace {

constexpr double kValues[] = {0,
                              1,
                              0.5,
                              0.25,
                              1.0 / 3,
                              2.0 / 3,
                              -0.5,
                              2,
                              1 + 1e-10,
                              1e-300,
                              -0.0,
                              1e300,
                              std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::quiet_NaN()};

// A length near `expected`, usually equal to it.
size_t Length(bellman::fuzz::FuzzBytes& bytes, size_t expected) {
  const uint8_t byte = bytes.Next();
  if (byte < 192) return expected;
  return byte % 4 == 0 ? 0 : expected + byte % 4 - 2 + (expected < 2 ? 2 : 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bellman;
  fuzz::FuzzBytes bytes(data, size, kValues);
  const int num_states = bytes.Next() % 9;  // 0 is refused
  const int num_actions = bytes.Next() % 4;
  // The arrays the spans view, as numpy would hold them.
  std::vector<std::vector<int64_t>> indptrs(num_actions);
  std::vector<std::vector<int64_t>> indices(num_actions);
  std::vector<std::vector<double>> probabilities(num_actions);
  std::vector<std::vector<double>> rewards(num_actions);
  CsrModel model;
  model.num_states = num_states;
  for (int a = 0; a < num_actions; ++a) {
    // Per state 0 to 3 outcomes, or a byte's worth of disorder.
    indptrs[a].push_back(bytes.Next() < 240 ? 0 : 1);
    for (int s = 0; s < num_states; ++s) {
      const uint8_t step = bytes.Next();
      indptrs[a].push_back(indptrs[a].back() + (step < 250 ? step % 4 : -1));
    }
    indptrs[a].resize(Length(bytes, indptrs[a].size()), 0);
    // As many entries as the index pointer ends at, when that is a count.
    const int64_t last = indptrs[a].empty() ? 0 : indptrs[a].back();
    const size_t entries = Length(bytes, last > 0 ? last : 0);
    for (size_t k = 0; k < entries; ++k) {
      indices[a].push_back(static_cast<int64_t>(bytes.Next() % 11) - 1);
    }
    for (size_t k = Length(bytes, entries); k > 0; --k) {
      probabilities[a].push_back(bytes.Value());
    }
    for (size_t k = Length(bytes, entries); k > 0; --k) {
      rewards[a].push_back(bytes.Value());
    }
    model.actions.push_back(
        {indptrs[a], indices[a], probabilities[a], rewards[a]});
  }
  for (int k = bytes.Next() % 3; k > 0; --k) {
    model.terminal.push_back(static_cast<int64_t>(bytes.Next() % 11) - 1);
  }
  if (bytes.Next() % 2 == 1) {
    for (size_t k = Length(bytes, num_states); k > 0; --k) {
      model.start.push_back(bytes.Value());
    }
  }
  try {
    const Mdp mdp = BuildMdpFromCsr(model);
    if (mdp.num_states() != num_states || mdp.num_actions() != num_actions) {
      std::abort();
    }
    const auto offsets = mdp.row_offsets();
    for (int row = 0; row < num_states * num_actions; ++row) {
      const int s = row % num_states;
      if (mdp.terminal_flags()[s] && offsets[row + 1] != offsets[row]) {
        std::abort();
      }
      double sum = 0.0;
      for (int64_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        const double p = mdp.probabilities()[k];
        if (!(p >= 0.0 && p <= 1.0)) std::abort();
        if (!std::isfinite(mdp.rewards()[k])) std::abort();
        const int next = mdp.next_states()[k];
        if (next < 0 || next >= num_states) std::abort();
        sum += p;
      }
      if (!mdp.terminal_flags()[s] && std::abs(sum - 1.0) > 1e-6) {
        std::abort();
      }
    }
  } catch (const InvalidInput&) {
  }
  return 0;
}
