#ifndef BELLMAN_TESTS_READ_FILE_H_
#define BELLMAN_TESTS_READ_FILE_H_

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bellman {

// The whole file as bytes; empty when it cannot be read.
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

}  // namespace bellman

#endif  // BELLMAN_TESTS_READ_FILE_H_
