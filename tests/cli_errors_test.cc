// The catalogue of bad input, docs/errors.md, is this test's data: every row of
// its tables is run as it is written there, from the repository's root, and
// must give exactly the exit code and the line on stderr that the row shows.
// A row added to the document is a test; a message changed in the code fails
// until the document says the same.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bellman/backends/lp_registry.h"
#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

namespace fs = std::filesystem;

// Stands for text that depends on the machine (its memory, say) in a message.
constexpr std::string_view kWildcard = "{*}";
// Stands for the LP backends compiled in, as messages list them, so that a row
// holds in a build with any of them left out.
constexpr std::string_view kBackends = "{backends}";

// `message` with every kBackends replaced by the registry's list.
std::string WithBackends(std::string message) {
  const std::string backends = AvailableLpBackendList();
  for (size_t at = message.find(kBackends); at != std::string::npos;
       at = message.find(kBackends, at + backends.size())) {
    message.replace(at, kBackends.size(), backends);
  }
  return message;
}

struct CatalogueRow {
  int line = 0;         // in docs/errors.md
  std::string input;    // what the user gave, in words
  std::string command;  // after "bellman ", shell words
  int exit_code = -1;
  // The whole line on stderr, kWildcard for any text, kBackends filled in.
  std::string message;
};

// gtest names the rows: "line_42_missing_map_file".
void PrintTo(const CatalogueRow& row, std::ostream* out) {
  *out << "docs/errors.md:" << row.line << ": bellman " << row.command;
}

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

// The cells of a Markdown table row; "\|" is a '|' inside a cell.
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (size_t k = 1; k < line.size(); ++k) {
    if (line[k] == '\\' && k + 1 < line.size() && line[k + 1] == '|') {
      cell += '|';
      ++k;
    } else if (line[k] == '|') {
      cells.push_back(Trim(cell));
      cell.clear();
    } else {
      cell += line[k];
    }
  }
  return cells;
}

// The text of a code span: `text`, or `` text `` when it holds backticks.
bool CodeSpan(const std::string& cell, std::string* text) {
  for (const std::string fence : {"`` ", "`"}) {
    const std::string closing(fence.rbegin(), fence.rend());
    if (cell.size() >= fence.size() + closing.size() &&
        cell.compare(0, fence.size(), fence) == 0 &&
        cell.compare(cell.size() - closing.size(), closing.size(), closing) ==
            0) {
      *text = cell.substr(fence.size(),
                          cell.size() - fence.size() - closing.size());
      return true;
    }
  }
  return false;
}

// Every row | input | `bellman ...` | exit code | `message` | of the document.
std::vector<CatalogueRow> ReadCatalogue() {
  std::ifstream in(SourceDir() / "docs" / "errors.md");
  std::vector<CatalogueRow> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.rfind("| ", 0) != 0) continue;
    const std::vector<std::string> cells = Cells(line);
    CatalogueRow row;
    std::string command;
    if (cells.size() != 4 || !CodeSpan(cells[1], &command) ||
        command.rfind("bellman ", 0) != 0) {
      continue;  // a header, or a table of another kind
    }
    row.line = number;
    row.input = cells[0];
    row.command = command.substr(std::string("bellman ").size());
    row.exit_code = std::atoi(cells[2].c_str());
    if (CodeSpan(cells[3], &row.message)) {
      row.message = WithBackends(row.message);
    } else {
      row.message = "(not a code span)";
    }
    rows.push_back(row);
  }
  return rows;
}

// True if `text` is `pattern` with each kWildcard standing for any text.
bool Matches(std::string_view text, std::string_view pattern) {
  const size_t wildcard = pattern.find(kWildcard);
  if (wildcard == std::string_view::npos) return text == pattern;
  if (text.substr(0, wildcard) != pattern.substr(0, wildcard)) return false;
  const std::string_view rest = pattern.substr(wildcard + kWildcard.size());
  for (size_t skip = wildcard; skip <= text.size(); ++skip) {
    if (Matches(text.substr(skip), rest)) return true;
  }
  return false;
}

std::string RowName(const ::testing::TestParamInfo<CatalogueRow>& info) {
  std::string name = "line_" + std::to_string(info.param.line) + "_";
  for (const char c : info.param.input) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (name.back() != '_') {
      name += '_';
    }
  }
  while (name.back() == '_') name.pop_back();
  return name;
}

class CatalogueTest : public CliTest,
                      public ::testing::WithParamInterface<CatalogueRow> {
 protected:
  // The rows name their files relative to the repository, as a user in it
  // would.
  void SetUp() override {
    CliTest::SetUp();
    previous_dir_ = fs::current_path();
    fs::current_path(SourceDir());
  }
  void TearDown() override {
    fs::current_path(previous_dir_);
    CliTest::TearDown();
  }

  fs::path previous_dir_;
};

TEST_P(CatalogueTest, GivesTheDocumentedExitCodeAndMessage) {
  const CatalogueRow& row = GetParam();
  const CommandResult result = Run(row.command);
  EXPECT_EQ(result.exit_code, row.exit_code) << result.err;
  // One line on stderr: the message, or a warning when the run succeeds.
  ASSERT_FALSE(result.err.empty());
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
      << result.err;
  EXPECT_EQ(result.err.back(), '\n');
  const std::string message = result.err.substr(0, result.err.size() - 1);
  EXPECT_TRUE(Matches(message, row.message))
      << "stderr:   " << message << "\ndocument: " << row.message;
  // A failure prints nothing else; a warning comes with the result.
  if (row.exit_code == 0) {
    EXPECT_NE(result.out, "");
  } else {
    EXPECT_EQ(result.out, "");
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, CatalogueTest,
                         ::testing::ValuesIn(ReadCatalogue()), RowName);

// Guards against a document the reader above no longer understands, which
// would otherwise pass by testing nothing.
TEST(CatalogueDocumentTest, HasEveryRow) {
  EXPECT_GE(ReadCatalogue().size(), 85u);
}

TEST(CatalogueMatchTest, BackendsStandForTheRegistrysList) {
  const std::string backends = AvailableLpBackendList();
  EXPECT_EQ(WithBackends("available: {backends}"), "available: " + backends);
  EXPECT_EQ(WithBackends("{backends}; {backends}"), backends + "; " + backends);
  EXPECT_EQ(WithBackends("no placeholder"), "no placeholder");
}

TEST(CatalogueMatchTest, WildcardStandsForAnyText) {
  EXPECT_TRUE(Matches("needs 3.2 TB (24.6 GB)", "needs {*} ({*})"));
  EXPECT_TRUE(Matches("abc", "abc"));
  EXPECT_TRUE(Matches("abc", "{*}"));
  EXPECT_FALSE(Matches("abc", "ab"));
  EXPECT_FALSE(Matches("needs 3.2 TB", "needs {*} ({*})"));
}

}  // namespace
}  // namespace bellman
