#include "tools/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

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
};

// Not kept: gone with its files, as after an error.
TEST_F(PendingFolderTest, IsRemovedUnlessKept) {
  const fs::path staging = root_ / "staging";
  {
    PendingFolder folder(staging.string());
    folder.Write("a.txt", "a");
    folder.Write("b.txt", "b");
    EXPECT_EQ(ReadFile(staging / "a.txt"), "a");
  }
  EXPECT_FALSE(fs::exists(staging));
}

// KeepAs puts the folder in place of the target, whose old files go with it.
TEST_F(PendingFolderTest, KeepAsReplacesTheTarget) {
  const fs::path target = root_ / "report";
  fs::create_directories(target);
  std::ofstream(target / "old.txt") << "old";
  {
    PendingFolder folder((root_ / "staging").string());
    folder.Write("new.txt", "new");
    folder.KeepAs(target.string());
  }
  EXPECT_EQ(ReadFile(target / "new.txt"), "new");
  EXPECT_FALSE(fs::exists(target / "old.txt"));
  EXPECT_FALSE(fs::exists(root_ / "staging"));
  EXPECT_FALSE(fs::exists(root_ / "staging.previous"));
}

// Only file names, one folder at a time, and a folder that does not exist yet.
TEST_F(PendingFolderTest, RefusesWhatItCannotClean) {
  fs::create_directories(root_ / "exists");
  EXPECT_THROW(PendingFolder((root_ / "exists").string()), InvalidInput);
  PendingFolder folder((root_ / "staging").string());
  EXPECT_THROW(folder.Write("sub/a.txt", "a"), InvalidInput);
  EXPECT_THROW(folder.Write("", "a"), InvalidInput);
  EXPECT_THROW(PendingFolder((root_ / "second").string()), InvalidInput);
  EXPECT_FALSE(fs::exists(root_ / "second"));
}

}  // namespace
}  // namespace bellman
