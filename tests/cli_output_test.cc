// Where the commands' outputs go: through links to their targets, into
// devices and FIFOs in place, all of a command's outputs or none, and never
// two on one file.
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

namespace fs = std::filesystem;

// The names in `folder`, sorted.
std::vector<std::string> Names(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Every command that writes a result and a picture refuses to put both on
// one file, before any work: the lake it names does not exist, and that is
// not what it says.
TEST_F(CliTest, TwoOutputsOnOneFileAreRefusedFirst) {
  const std::string missing = (dir_ / "missing.txt").string();
  const std::string picture = (dir_ / "x.svg").string();
  const std::string same_picture = (dir_ / "." / "x.svg").string();
  for (const std::string command : {"solve", "evaluate", "irl", "pg"}) {
    ExpectFailure(command + " --map " + missing + " --output " + picture +
                      " --plot " + same_picture,
                  1,
                  "error: --output " + picture + " and --plot " + same_picture +
                      " are the same file; give each output its own\n");
  }
  EXPECT_FALSE(fs::exists(picture));
}

// The result on a full device: an error, and the picture that would have
// gone with it is not written (the previous one stays), nor left behind as a
// temporary file.
TEST_F(CliTest, AFailedOutputWritesNoPicture) {
  const fs::path picture = Write("values.svg", "previous picture");
  ExpectFailure("solve --world frozenlake4x4 --plot " + picture.string() +
                    " --output /dev/full",
                1, "error: cannot write /dev/full: No space left on device\n");
  EXPECT_EQ(ReadFile(picture), "previous picture");
  // A picture on a full device (a picture's name must say its format): the
  // result is not printed, nor written.
  fs::create_symlink("/dev/full", dir_ / "full.svg");
  ExpectFailure("evaluate --world frozenlake4x4 --method exact --plot " +
                    (dir_ / "full.svg").string(),
                1,
                "cannot write " + (dir_ / "full.svg").string() +
                    ": No space left on device");
  ExpectFailure("evaluate --world frozenlake4x4 --method exact --plot " +
                    (dir_ / "full.svg").string() + " --output " +
                    (dir_ / "result.txt").string(),
                1, "No space left on device");
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{"full.svg", "stderr",
                                                   "stdout", "values.svg"}));
}

// The null device is written in place: it is still the null device after.
TEST_F(CliTest, TheNullDeviceStaysADevice) {
  const CommandResult result = Run("map --output /dev/null");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, "");
  struct stat status;
  ASSERT_EQ(stat("/dev/null", &status), 0);
  EXPECT_TRUE(S_ISCHR(status.st_mode));
  EXPECT_EQ(status.st_rdev, makedev(1, 3));
}

// A link is followed, to a file that exists or to one it creates, and stays
// a link; the file it leads to holds the whole result.
TEST_F(CliTest, OutputsGoThroughLinks) {
  fs::create_directories(dir_ / "results");
  Write("results/values.json", "previous");
  fs::create_symlink("results/values.json", dir_ / "link.json");
  fs::create_symlink("results/new.svg", dir_ / "dangling.svg");
  const CommandResult result =
      Run("solve --world frozenlake4x4 --format json --output " +
          (dir_ / "link.json").string() + " --plot " +
          (dir_ / "dangling.svg").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "dangling.svg"));
  const nlohmann::json json =
      nlohmann::json::parse(ReadFile(dir_ / "results" / "values.json"));
  EXPECT_EQ(json["values"].size(), 16u);
  EXPECT_NE(ReadFile(dir_ / "results" / "new.svg").find("</svg>"),
            std::string::npos);
}

// A FIFO's reader gets the whole result, the same as on standard output;
// /dev/stdout is standard output itself (here the fixture's file).
TEST_F(CliTest, FifosAndDevStdoutAreWrittenInPlace) {
  const CommandResult listing = Run("worlds");
  ASSERT_EQ(listing.exit_code, 0);
  const fs::path fifo = dir_ / "fifo";
  const CommandResult through_fifo = RunShell(
      "cd " + dir_.string() + " && mkfifo fifo && { cat fifo > got & " +
      BELLMAN_BINARY + " worlds --output fifo; wait; }");
  EXPECT_EQ(through_fifo.exit_code, 0) << through_fifo.err;
  EXPECT_EQ(ReadFile(dir_ / "got"), listing.out);
  struct stat status;
  ASSERT_EQ(lstat(fifo.c_str(), &status), 0);
  EXPECT_TRUE(S_ISFIFO(status.st_mode));
  const CommandResult through_stdout = Run("worlds --output /dev/stdout");
  EXPECT_EQ(through_stdout.exit_code, 0) << through_stdout.err;
  EXPECT_EQ(through_stdout.out, listing.out);
}

// SIGTERM while the result waits for a FIFO's reader, with the picture
// staged: the signal ends the run, the picture's temporary file goes with
// it, and the previous picture stays.
TEST_F(CliTest, ASignalWhileWaitingForAReaderChangesNoFile) {
  Write("values.svg", "previous");
  const std::string solve = std::string(BELLMAN_BINARY) +
                            " solve --world frozenlake4x4 --plot values.svg "
                            "--output fifo";
  ASSERT_EQ(mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  const CommandResult interrupted =
      TerminateOnceExists(solve, "values.svg.tmp.*");
  EXPECT_EQ(interrupted.out, "143\n") << interrupted.err;
  EXPECT_EQ(ReadFile(dir_ / "values.svg"), "previous");
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{"fifo", "stderr", "stdout",
                                                   "values.svg"}));
}

}  // namespace
}  // namespace bellman
