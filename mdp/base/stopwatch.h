#ifndef BELLMAN_MDP_BASE_STOPWATCH_H_
#define BELLMAN_MDP_BASE_STOPWATCH_H_

#include <chrono>

namespace bellman {

// Wall-clock seconds since construction, on the monotonic clock.
class Stopwatch {
 public:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         start_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point start_ =
      std::chrono::steady_clock::now();
};

}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_STOPWATCH_H_
