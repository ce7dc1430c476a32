// Loaded with LD_PRELOAD by the engine's tests: a process that starts MPI
// exits at once with code 99 and says so, which shows whether a command
// started MPI at all.
#include <unistd.h>

namespace {
[[noreturn]] void Trap() {
  static const char kMessage[] = "MPI started\n";
  static_cast<void>(write(2, kMessage, sizeof kMessage - 1));
  _exit(99);
}
}  // namespace

extern "C" {
int MPI_Init(int*, char***) { Trap(); }
int MPI_Init_thread(int*, char***, int, int*) { Trap(); }
}
