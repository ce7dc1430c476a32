#ifndef BELLMAN_TESTS_CLI_FIXTURE_H_
#define BELLMAN_TESTS_CLI_FIXTURE_H_

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bellman/tests/read_file.h"

// The fixture of the end-to-end tests: runs the `bellman` binary
// (BELLMAN_BINARY, set by CMake) in a fresh folder per test.
namespace bellman {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// The repository: BELLMAN_SOURCE_DIR when CTest runs the test; otherwise (a
// test binary run by hand, or CMake listing the tests) this file's own path
// tells.
inline std::filesystem::path SourceDir() {
  if (const char* dir = std::getenv("BELLMAN_SOURCE_DIR")) return dir;
  return std::filesystem::path(__FILE__).parent_path().parent_path();
}

// A model file of tests/data/json.
inline std::string JsonDataFile(const std::string& name) {
  return (SourceDir() / "tests/data/json" / name).string();
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A parameterised test's name has a '/': kept, it would make dir_ a
    // subfolder, and TearDown would leave its parent behind.
    std::string test_name =
        ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(test_name.begin(), test_name.end(), '/', '_');
    dir_ = std::filesystem::temp_directory_path() /
           ("bellman_cli_" + std::to_string(::getpid()) + "_" + test_name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs `bellman ARGS` through the shell (ARGS are shell words).
  CommandResult Run(const std::string& args) {
    return RunShell(std::string(BELLMAN_BINARY) + " " + args);
  }

  // Runs a shell command line, its output captured the same way.
  CommandResult RunShell(const std::string& command_line) {
    const std::filesystem::path out = dir_ / "stdout";
    const std::filesystem::path err = dir_ / "stderr";
    const std::string command = command_line + " >" + out.string() + " 2>" +
                                err.string() + " </dev/null";
    const int status = std::system(command.c_str());
    CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = ReadFile(out);
    result.err = ReadFile(err);
    return result;
  }

  // Runs `command_line` in dir_, in the background, and sends it SIGTERM
  // once a file matching the shell pattern `appears` exists (looked for
  // every 50 ms, for at most 30 s): `out` is then its exit status, "143\n"
  // when the signal ended it.
  CommandResult TerminateOnceExists(const std::string& command_line,
                                    const std::string& appears) {
    return RunShell("cd " + dir_.string() + " && (" + command_line +
                    " & pid=$!; tries=0; until ls " + appears +
                    " >/dev/null 2>&1 || [ $tries -ge 600 ]; do sleep 0.05; "
                    "tries=$((tries + 1)); done; kill -TERM $pid; wait $pid; "
                    "echo $?)");
  }

  // Runs `bellman ARGS` with stderr on a pseudo-terminal (script(1), from
  // util-linux), as a person at a terminal would: what the terminal showed,
  // stdout and stderr together, comes back in `out`. ARGS must not contain a
  // single quote.
  CommandResult RunOnTerminal(const std::string& args) {
    return RunShell("script -qfec '" + std::string(BELLMAN_BINARY) + " " +
                    args + "' /dev/null");
  }

  std::filesystem::path Write(const std::string& name,
                              const std::string& contents) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }

  // A failed run: the exit code, one line on stderr containing `message`,
  // nothing on stdout.
  void ExpectFailure(const std::string& args, int exit_code,
                     const std::string& message) {
    SCOPED_TRACE(args);
    const CommandResult result = Run(args);
    EXPECT_EQ(result.exit_code, exit_code);
    EXPECT_THAT(result.err, ::testing::HasSubstr(message));
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
        << result.err;
    EXPECT_EQ(result.out, "");
  }

  std::filesystem::path dir_;
};

}  // namespace bellman

#endif  // BELLMAN_TESTS_CLI_FIXTURE_H_
