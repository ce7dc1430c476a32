// The whole `bellman` command line, RunBellman(args), on arbitrary arguments:
// every subcommand's option parsing and checking, and the runs it leads to.
// The input holds one argument per line. RunBellman must never crash, and it
// never throws (tools/subcommands.h), so any report is a finding.
//
// A fuzz run must neither touch files outside its sandbox nor start long
// work, so:
// - it runs in a fresh temporary folder, emptied after every input, and an
//   input with '/' in an argument is skipped: files can only be named inside
//   that folder;
// - standard output and error go to a null stream while the command runs
//   (libFuzzer's own reports still reach the terminal);
// - every number written with two or more significant digits (an exponent's
//   digits not counted) is skipped, except numbers of 20 or more that overflow
//   every integer option (their refusal is worth fuzzing): worlds stay at most
//   9 x 9 unless written with an exponent, which integer options refuse from
//   1e10 on, and sweeps at most 9;
// - each subcommand gets the options of kBounds appended, which keep its work
//   small whatever else the input asks: --lp-iteration-limit 0 stops an LP at
//   once however long an --l1 path is, and the learning commands sample a
//   handful of episodes (a second occurrence of one of these options is itself
//   a command-line error to explore). A subcommand without a line there is
//   not run: a new one needs its line.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tools/subcommands.h"

namespace {

// Significant digits of the longest run of digits in `word`, the leading
// zeros of each run not counted, nor the digits of an exponent (after an e or
// E that follows a digit): 1e25 and 1e-300 count 1, as their magnitudes are
// what the LP checks are fuzzed with, while 25 counts 2.
size_t LongestNumber(std::string_view word) {
  const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  size_t longest = 0;
  size_t run = 0;
  bool exponent = false;
  char previous = '\0';
  for (const char c : word) {
    if ((c == 'e' || c == 'E') && is_digit(previous)) {
      exponent = true;
      run = 0;
    } else if (exponent &&
               (is_digit(c) || ((c == '+' || c == '-') &&
                                (previous == 'e' || previous == 'E')))) {
      // A digit of the exponent.
    } else {
      exponent = false;
      if (c >= '1' && c <= '9') {
        ++run;
      } else if (c == '0') {
        if (run > 0) ++run;
      } else {
        run = 0;
      }
      longest = std::max(longest, run);
    }
    previous = c;
  }
  return longest;
}

struct Bounds {
  const char* subcommand;
  std::vector<std::string> options;
};

const Bounds kBounds[] = {
    {"solve", {"--lp-iteration-limit", "0"}},
    {"irl", {"--lp-iteration-limit", "0"}},
    {"evaluate", {"--samples", "9"}},
    // Two: the fewest episodes a gradient's variance is taken from.
    {"pg", {"--iterations", "1", "--episodes", "2", "--check-episodes", "2"}},
    {"backends", {}},
    {"worlds", {}},
    {"map", {}},
};

bool Harmless(const std::vector<std::string>& args) {
  constexpr size_t kOverflowsEveryInteger = 20;
  for (const std::string& arg : args) {
    if (arg.find('/') != std::string::npos) return false;
    const size_t digits = LongestNumber(arg);
    if (digits >= 2 && digits < kOverflowsEveryInteger) return false;
  }
  return true;
}

class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return c; }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

const std::filesystem::path& Sandbox() {
  static const std::filesystem::path* const sandbox = [] {
    std::string folder =
        (std::filesystem::temp_directory_path() / "bellman_cli_fuzz.XXXXXX")
            .string();
    if (mkdtemp(folder.data()) == nullptr) std::abort();
    std::filesystem::current_path(folder);
    return new std::filesystem::path(folder);
  }();
  return *sandbox;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args;
  size_t begin = 0;
  while (begin <= text.size() && !text.empty()) {
    size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    args.emplace_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  if (!Harmless(args)) return -1;  // not added to the corpus
  if (!args.empty()) {
    const auto bounds = std::find_if(
        std::begin(kBounds), std::end(kBounds),
        [&](const Bounds& b) { return args.front() == b.subcommand; });
    if (bounds != std::end(kBounds)) {
      args.insert(args.end(), bounds->options.begin(), bounds->options.end());
    } else {
      const std::span<const bellman::Subcommand> all = bellman::Subcommands();
      const bool is_subcommand = std::any_of(
          all.begin(), all.end(),
          [&](const bellman::Subcommand& c) { return args.front() == c.name; });
      if (is_subcommand) return -1;  // no bounds known: see kBounds
    }
  }
  const std::filesystem::path& sandbox = Sandbox();
  static NullBuffer null_buffer;
  std::streambuf* const out = std::cout.rdbuf(&null_buffer);
  std::streambuf* const err = std::cerr.rdbuf(&null_buffer);
  bellman::RunBellman(args);
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
  std::cout.clear();
  std::cerr.clear();
  for (const auto& entry : std::filesystem::directory_iterator(sandbox)) {
    std::filesystem::remove_all(entry.path());
  }
  return 0;
}
