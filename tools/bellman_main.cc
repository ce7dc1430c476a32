#include <string>
#include <vector>

#include "bellman/tools/subcommands.h"

int main(int argc, char** argv) {
  return bellman::RunBellman(std::vector<std::string>(argv + 1, argv + argc));
}
