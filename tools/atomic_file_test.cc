#include "tools/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mdp/error.h"
#include "tests/read_file.h"

namespace bellman {
namespace {

namespace fs = std::filesystem;

class PendingFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("bellman_pending_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;

  // The names in root_.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(root_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  // A folder in root_ that looks abandoned: older than a minute.
  fs::path OldFolder(const std::string& name) {
    const fs::path folder = root_ / name;
    fs::create_directories(folder);
    std::ofstream(folder / "results.json") << "{}";
    fs::last_write_time(
        folder, fs::file_time_type::clock::now() - std::chrono::minutes(5));
    return folder;
  }
};

// Not kept: gone with its files, as after an error; it was a hidden sibling
// of the target.
TEST_F(PendingFolderTest, IsRemovedUnlessKept) {
  {
    PendingFolder folder((root_ / "report").string());
    EXPECT_EQ(fs::path(folder.path()).parent_path(), root_);
    EXPECT_EQ(fs::path(folder.path())
                  .filename()
                  .string()
                  .rfind(".report.partial-", 0),
              0u);
    folder.Write("a.txt", "a");
    folder.Write("b.txt", "b");
    EXPECT_EQ(ReadFile(fs::path(folder.path()) / "a.txt"), "a");
  }
  EXPECT_EQ(Entries(), std::vector<std::string>());
}

// Keep puts the folder in place of the target, whose old files go with it.
TEST_F(PendingFolderTest, KeepReplacesTheTarget) {
  const fs::path target = root_ / "report";
  fs::create_directories(target);
  std::ofstream(target / "old.txt") << "old";
  {
    PendingFolder folder(target.string());
    folder.Write("new.txt", "new");
    folder.Keep();
  }
  EXPECT_EQ(ReadFile(target / "new.txt"), "new");
  EXPECT_FALSE(fs::exists(target / "old.txt"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"report"});
}

// What a killed process left: an unlocked staging folder over a minute old is
// removed; one that is locked (a process still filling it) or new is not; a
// previous target parked for a swap goes back when the target is missing.
TEST_F(PendingFolderTest, CleansUpAfterAKilledProcess) {
  OldFolder(".report.partial-killed");
  const fs::path busy = OldFolder(".report.partial-busy");
  const int busy_fd = open(busy.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(busy_fd, 0);
  ASSERT_EQ(flock(busy_fd, LOCK_EX), 0);
  fs::create_directories(root_ / ".report.partial-fresh");
  OldFolder(".report.partial-swapped.previous");
  {
    PendingFolder folder((root_ / "report").string());
    EXPECT_FALSE(fs::exists(root_ / ".report.partial-killed"));
    EXPECT_TRUE(fs::exists(busy));
    EXPECT_TRUE(fs::exists(root_ / ".report.partial-fresh"));
    EXPECT_TRUE(fs::exists(root_ / "report" / "results.json"));
    EXPECT_FALSE(fs::exists(root_ / ".report.partial-swapped.previous"));
  }
  close(busy_fd);
}

// Only file names, one folder at a time, and a target with a name.
TEST_F(PendingFolderTest, RefusesWhatItCannotClean) {
  EXPECT_THROW(PendingFolder(root_.string() + "/"), InvalidInput);
  PendingFolder folder((root_ / "report").string());
  EXPECT_THROW(folder.Write("sub/a.txt", "a"), InvalidInput);
  EXPECT_THROW(folder.Write("", "a"), InvalidInput);
  EXPECT_THROW(PendingFolder((root_ / "second").string()), InvalidInput);
  EXPECT_EQ(Entries().size(), 1u);
}

}  // namespace
}  // namespace bellman
