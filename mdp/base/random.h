#ifndef BELLMAN_MDP_BASE_RANDOM_H_
#define BELLMAN_MDP_BASE_RANDOM_H_

#include <cstdint>
#include <random>

namespace bellman {

// The engine every seeded computation uses. std::mt19937_64's output sequence
// is fixed by the C++ standard; the standard distributions are not (libstdc++
// and libc++ differ), so draws go through the helpers below and a seed means
// the same run everywhere.
using Rng = std::mt19937_64;

// Uniform on [0, 1) with 53 random bits.
inline double UniformDouble(Rng& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform on {0, ..., n-1}, n > 0, without modulo bias (Lemire's method).
inline uint64_t UniformIndex(Rng& rng, uint64_t n) {
  uint64_t x = rng();
  __uint128_t m = static_cast<__uint128_t>(x) * n;
  uint64_t low = static_cast<uint64_t>(m);
  if (low < n) {
    const uint64_t threshold = -n % n;
    while (low < threshold) {
      x = rng();
      m = static_cast<__uint128_t>(x) * n;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

// Draws index i with probability weights[i]; the weights sum to 1 up to
// rounding, and the last index with a positive weight takes whatever rounding
// leaves.
inline int SampleIndex(const double* weights, int n, Rng& rng) {
  const double u = UniformDouble(rng);
  double cumulative = 0.0;
  int last_possible = 0;
  for (int i = 0; i < n; ++i) {
    if (weights[i] == 0.0) continue;
    last_possible = i;
    cumulative += weights[i];
    if (u < cumulative) return i;
  }
  return last_possible;
}

}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_RANDOM_H_
