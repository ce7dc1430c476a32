#include "bellman/tools/process/atomic_file.h"

#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/read_file.h"

namespace bellman {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, root_.
class TempFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("bellman_outputs_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;

  // The names in `folder` (root_ by default).
  std::vector<std::string> Entries(const fs::path& folder = {}) const {
    std::vector<std::string> names;
    for (const auto& entry :
         fs::directory_iterator(folder.empty() ? root_ : folder)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path WriteFile(const std::string& name, const std::string& contents) {
    const fs::path path = root_ / name;
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }
};

class PendingFolderTest : public TempFolderTest {
 protected:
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

// A target that is a link to a folder stays a link: the folder it leads to
// is replaced, by a folder made beside that one.
TEST_F(PendingFolderTest, ReplacesTheFolderALinkLeadsTo) {
  const fs::path real = root_ / "reports" / "real";
  fs::create_directories(real);
  std::ofstream(real / "old.txt") << "old";
  const fs::path link = root_ / "report";
  fs::create_directory_symlink("reports/real", link);
  {
    PendingFolder folder(link.string());
    EXPECT_EQ(fs::path(folder.path()).parent_path(), root_ / "reports");
    folder.Write("new.txt", "new");
    folder.Keep();
  }
  ASSERT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::read_symlink(link), "reports/real");
  EXPECT_EQ(ReadFile(real / "new.txt"), "new");
  EXPECT_FALSE(fs::exists(real / "old.txt"));
  EXPECT_EQ(Entries(), (std::vector<std::string>{"report", "reports"}));
  EXPECT_EQ(Entries(root_ / "reports"), std::vector<std::string>{"real"});
}

class OutputFilesTest : public TempFolderTest {
 protected:
  // The message of the InvalidInput that `write` throws, or "" if none.
  template <typename Write>
  static std::string ErrorOf(const Write& write) {
    try {
      write();
    } catch (const InvalidInput& error) {
      return error.what();
    }
    return "";
  }

  // Runs `write` with standard output on `fd`, then puts it back. stdio's
  // buffer is emptied first, so that none of the test's own output lands
  // there.
  template <typename Write>
  static std::string ErrorWithStandardOutputOn(int fd, const Write& write) {
    std::fflush(stdout);
    const int saved = dup(STDOUT_FILENO);
    dup2(fd, STDOUT_FILENO);
    const std::string error = ErrorOf(write);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    // A failed write leaves both streams in error, for the next test.
    std::cout.clear();
    std::clearerr(stdout);
    return error;
  }

  // What `check` returns when run by the user nobody, in a child process
  // that gives up root's rights first; "(failed)" if the child could not.
  static std::string AsNobody(const std::function<std::string()>& check) {
    constexpr uid_t kNobody = 65534;
    int pipe_ends[2];
    if (pipe(pipe_ends) != 0) return "(failed)";
    std::fflush(nullptr);
    const pid_t child = fork();
    if (child == 0) {
      close(pipe_ends[0]);
      if (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 ||
          setuid(kNobody) != 0) {
        _exit(1);
      }
      const std::string result = check();
      const bool sent = write(pipe_ends[1], result.data(), result.size()) ==
                        static_cast<ssize_t>(result.size());
      _exit(sent ? 0 : 1);
    }
    close(pipe_ends[1]);
    std::string result;
    char buffer[4096];
    for (ssize_t n; (n = read(pipe_ends[0], buffer, sizeof(buffer))) > 0;) {
      result.append(buffer, static_cast<size_t>(n));
    }
    close(pipe_ends[0]);
    int status = 0;
    waitpid(child, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? result : "(failed)";
  }

  // The names of temporary files in `folder`.
  static std::vector<std::string> Temporaries(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp.") != std::string::npos) names.push_back(name);
    }
    return names;
  }

  static mode_t ModeOf(const fs::path& path) {
    struct stat status;
    EXPECT_EQ(lstat(path.c_str(), &status), 0) << path;
    return status.st_mode;
  }

  // "--output A and --plot B are the same file; ...", or "" when the two
  // are accepted.
  static std::string Collision(const std::string& output,
                               const std::string& plot) {
    OutputFiles outputs;
    outputs.Add("--output", output);
    return ErrorOf([&] { outputs.Add("--plot", plot); });
  }
};

// A replaced file keeps its permissions, less setuid, setgid and sticky
// bits; a new one is 0666 less the umask.
TEST_F(OutputFilesTest, ReplacedFilesKeepTheirPermissions) {
  const fs::path private_file = WriteFile("private.json", "old");
  chmod(private_file.c_str(), 0640);
  const fs::path program = WriteFile("program", "old");
  chmod(program.c_str(), 04755);
  const mode_t previous_mask = umask(027);
  OutputFiles outputs;
  outputs.Add("--output", private_file.string());
  outputs.Add("--plot", program.string());
  outputs.Add("--new", (root_ / "new.json").string());
  outputs.Set("--output", "new private");
  outputs.Set("--plot", "new program");
  outputs.Set("--new", "new");
  outputs.Write();
  umask(previous_mask);
  EXPECT_EQ(ReadFile(private_file), "new private");
  EXPECT_EQ(ReadFile(program), "new program");
  EXPECT_EQ(ReadFile(root_ / "new.json"), "new");
  EXPECT_EQ(ModeOf(private_file), S_IFREG | 0640);
  EXPECT_EQ(ModeOf(program), S_IFREG | 0755);
  EXPECT_EQ(ModeOf(root_ / "new.json"), S_IFREG | 0640);
  EXPECT_EQ(Entries(),
            (std::vector<std::string>{"new.json", "private.json", "program"}));
}

// a -> sub/b -> real.json, the second link relative to its own folder: the
// bytes go to sub/real.json, and both links stay links.
TEST_F(OutputFilesTest, WritesThroughAChainOfLinks) {
  fs::create_directories(root_ / "sub");
  WriteFile("sub/real.json", "old");
  fs::create_symlink("sub/b", root_ / "a");
  fs::create_symlink("real.json", root_ / "sub" / "b");
  WriteOutput("--output", (root_ / "a").string(), "new");
  EXPECT_EQ(ReadFile(root_ / "sub" / "real.json"), "new");
  EXPECT_EQ(fs::read_symlink(root_ / "a"), "sub/b");
  EXPECT_EQ(fs::read_symlink(root_ / "sub" / "b"), "real.json");
  EXPECT_EQ(Entries(), (std::vector<std::string>{"a", "sub"}));
  EXPECT_EQ(Entries(root_ / "sub"),
            (std::vector<std::string>{"b", "real.json"}));
}

// A name as long as the system allows leaves no room for the temporary
// file's suffix: the temporary name is cut short, and the file is written.
TEST_F(OutputFilesTest, WritesANameOfTheLongestLength) {
  const std::string name(NAME_MAX, 'n');
  WriteOutput("--output", (root_ / name).string(), "long");
  EXPECT_EQ(ReadFile(root_ / name), "long");
  EXPECT_EQ(Entries(), std::vector<std::string>{name});
}

// A dangling link's target is created, in the target's folder; a target in
// a missing folder is refused, and nothing is made.
TEST_F(OutputFilesTest, CreatesTheTargetOfADanglingLink) {
  fs::create_directories(root_ / "results");
  fs::create_symlink("results/x.json", root_ / "link");
  WriteOutput("--output", (root_ / "link").string(), "new");
  EXPECT_TRUE(fs::is_symlink(root_ / "link"));
  EXPECT_EQ(ReadFile(root_ / "results" / "x.json"), "new");
  EXPECT_EQ(Entries(root_ / "results"), std::vector<std::string>{"x.json"});

  const fs::path nowhere = root_ / "nowhere";
  fs::create_symlink("missing/x.json", nowhere);
  EXPECT_EQ(ErrorOf([&] { WriteOutput("--output", nowhere.string(), "x"); }),
            "cannot write " + nowhere.string() + ": No such file or directory");
  EXPECT_EQ(Entries(),
            (std::vector<std::string>{"link", "nowhere", "results"}));
}

// What cannot take bytes: a folder, a link to one, a loop of links.
TEST_F(OutputFilesTest, RefusesFoldersAndLoops) {
  fs::create_directories(root_ / "folder");
  fs::create_directory_symlink("folder", root_ / "to_folder");
  fs::create_symlink("loop_b", root_ / "loop_a");
  fs::create_symlink("loop_a", root_ / "loop_b");
  OutputFiles outputs;
  for (const std::string name : {"folder", "to_folder"}) {
    const std::string path = (root_ / name).string();
    EXPECT_EQ(ErrorOf([&] { outputs.Add("--output", path); }),
              "cannot write " + path + ": Is a directory");
  }
  const std::string loop = (root_ / "loop_a").string();
  EXPECT_EQ(ErrorOf([&] { outputs.Add("--output", loop); }),
            "cannot write " + loop + ": Too many levels of symbolic links");
  EXPECT_TRUE(fs::is_symlink(root_ / "to_folder"));
  EXPECT_TRUE(fs::is_empty(root_ / "folder"));
}

// /dev/null, named or behind a link, is written in place and stays the null
// device; no temporary file is made beside it.
TEST_F(OutputFilesTest, TheNullDeviceStaysADevice) {
  fs::create_symlink("/dev/null", root_ / "discard");
  WriteOutput("--output", "/dev/null", "to the null device");
  WriteOutput("--output", (root_ / "discard").string(), "through a link");
  struct stat status;
  ASSERT_EQ(stat("/dev/null", &status), 0);
  EXPECT_TRUE(S_ISCHR(status.st_mode));
  EXPECT_EQ(status.st_rdev, makedev(1, 3));
  EXPECT_TRUE(fs::is_symlink(root_ / "discard"));
  EXPECT_EQ(Temporaries("/dev"), std::vector<std::string>());
}

// /dev/full takes nothing: an error naming it and the system's reason, and
// the file staged with it is not renamed into place, nor left behind.
TEST_F(OutputFilesTest, AFullDeviceChangesNoFile) {
  const fs::path kept = WriteFile("kept.json", "old");
  OutputFiles outputs;
  outputs.Add("--output", kept.string());
  outputs.Add("--plot", "/dev/full");
  outputs.Set("--output", "new");
  outputs.Set("--plot", "picture");
  EXPECT_EQ(ErrorOf([&] { outputs.Write(); }),
            "cannot write /dev/full: No space left on device");
  EXPECT_EQ(ReadFile(kept), "old");
  EXPECT_EQ(Entries(), std::vector<std::string>{"kept.json"});
}

// A writer's pieces arrive in order, in every kind of output; a writer that
// fails leaves the file as it was and no temporary file.
TEST_F(OutputFilesTest, AWriterStreamsItsPieces) {
  const fs::path kept = WriteFile("kept.bin", "old");
  const auto pieces = [](const std::function<void(std::string_view)>& sink) {
    for (int k = 0; k < 3; ++k) sink(std::string(1 << 20, 'a' + k));
  };
  OutputFiles outputs;
  outputs.Add("--output", kept.string());
  outputs.Add("--plot", "/dev/null");
  outputs.SetWriter("--output", pieces);
  outputs.SetWriter("--plot", pieces);
  outputs.Write();
  EXPECT_EQ(ReadFile(kept), std::string(1 << 20, 'a') +
                                std::string(1 << 20, 'b') +
                                std::string(1 << 20, 'c'));
  OutputFiles failing;
  failing.Add("--output", kept.string());
  failing.SetWriter("--output",
                    [](const std::function<void(std::string_view)>& sink) {
                      sink("partial");
                      throw InvalidInput("the model changed");
                    });
  EXPECT_EQ(ErrorOf([&] { failing.Write(); }), "the model changed");
  EXPECT_EQ(ReadFile(kept).size(), size_t{3} << 20);
  EXPECT_EQ(Entries(), std::vector<std::string>{"kept.bin"});
}

// A FIFO is written, not replaced: its reader gets every byte (more than a
// pipe holds at once), and it is still a FIFO.
TEST_F(OutputFilesTest, AFifoIsWrittenInPlace) {
  const fs::path fifo = root_ / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string contents(1 << 20, 'x');
  std::string received;
  std::thread reader([&] { received = ReadFile(fifo); });
  WriteOutput("--output", fifo.string(), contents);
  reader.join();
  EXPECT_EQ(received.size(), contents.size());
  EXPECT_EQ(received, contents);
  EXPECT_TRUE(S_ISFIFO(ModeOf(fifo)));
  EXPECT_EQ(Entries(), std::vector<std::string>{"fifo"});
}

// A pipe without a reader: EPIPE is an error, not a SIGPIPE that ends the
// process (this test would die), none is left pending, and no file changes.
TEST_F(OutputFilesTest, AClosedPipeIsAnError) {
  int pipe_ends[2];
  ASSERT_EQ(pipe(pipe_ends), 0);
  close(pipe_ends[0]);
  const fs::path kept = WriteFile("kept.json", "old");
  OutputFiles outputs;
  outputs.Add("--output", "-");
  outputs.Add("--plot", kept.string());
  outputs.Set("--output", "to nobody");
  outputs.Set("--plot", "new");
  const std::string error =
      ErrorWithStandardOutputOn(pipe_ends[1], [&] { outputs.Write(); });
  close(pipe_ends[1]);
  EXPECT_EQ(error, "cannot write to standard output: Broken pipe");
  sigset_t pending;
  sigpending(&pending);
  EXPECT_FALSE(sigismember(&pending, SIGPIPE));
  EXPECT_EQ(ReadFile(kept), "old");
  EXPECT_EQ(Entries(), std::vector<std::string>{"kept.json"});
}

// /dev/stdout is the descriptor, not a path: the shell's file is written at
// its end, after what the process wrote there already, and not replaced.
TEST_F(OutputFilesTest, DevStdoutWritesTheDescriptor) {
  const fs::path file = root_ / "shell_redirect";
  const int fd = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(write(fd, "before\n", 7), 7);
  struct stat before;
  ASSERT_EQ(fstat(fd, &before), 0);
  const std::string error = ErrorWithStandardOutputOn(
      fd, [] { WriteOutput("--output", "/dev/stdout", "result\n"); });
  close(fd);
  EXPECT_EQ(error, "");
  EXPECT_EQ(ReadFile(file), "before\nresult\n");
  struct stat after;
  ASSERT_EQ(stat(file.c_str(), &after), 0);
  EXPECT_EQ(after.st_ino, before.st_ino);
}

// Two outputs that reach one file, however they are spelt, are refused when
// the second is added.
TEST_F(OutputFilesTest, RefusesTwoOutputsOnOneFile) {
  const std::string x = (root_ / "x.svg").string();
  fs::create_directories(root_ / "sub");
  const std::string expected = "--output " + x + " and --plot " + x +
                               " are the same file; give each output its own";
  EXPECT_EQ(Collision(x, x), expected);  // x.svg does not exist yet
  EXPECT_NE(Collision(x, (root_ / "." / "x.svg").string()), "");
  EXPECT_NE(Collision(x, (root_ / "sub" / ".." / "x.svg").string()), "");
  fs::create_symlink("x.svg", root_ / "dangling");
  EXPECT_NE(Collision((root_ / "dangling").string(), x), "");
  WriteFile("x.svg", "old");
  fs::create_symlink("x.svg", root_ / "link");
  EXPECT_NE(Collision(x, (root_ / "link").string()), "");
  fs::create_hard_link(x, root_ / "hard");
  EXPECT_NE(Collision((root_ / "hard").string(), x), "");
  // The standard output, which the shell sent to x.svg.
  const int fd = open(x.c_str(), O_WRONLY | O_APPEND);
  ASSERT_GE(fd, 0);
  std::string with_standard_output;
  ErrorWithStandardOutputOn(fd,
                            [&] { with_standard_output = Collision("-", x); });
  EXPECT_EQ(with_standard_output,
            "the standard output and --plot " + x +
                " are the same file; give each output its own");
  close(fd);
  EXPECT_EQ(ReadFile(x), "old");
  // Distinct files, and the null device twice.
  EXPECT_EQ(Collision(x, (root_ / "y.svg").string()), "");
  EXPECT_EQ(Collision("/dev/null", "/dev/null"), "");
}

// One name of a hard-linked file gets the new bytes; its other names keep
// the old ones (the header says why).
TEST_F(OutputFilesTest, ReplacesOneNameOfAHardLinkedFile) {
  const fs::path first = WriteFile("first", "old");
  fs::create_hard_link(first, root_ / "second");
  WriteOutput("--output", first.string(), "new");
  EXPECT_EQ(ReadFile(first), "new");
  EXPECT_EQ(ReadFile(root_ / "second"), "old");
}

// What a user who is not root is refused, before any work: a file made
// read-only, a folder without write permission, and another user's file in
// a sticky folder (as /tmp), which only its owner may replace. Run as root,
// the checks run in a child process that has given up root's rights.
TEST_F(OutputFilesTest, RefusesWhatTheUserMayNotWrite) {
  const bool as_root = geteuid() == 0;
  const fs::path read_only = WriteFile("read_only.json", "old");
  chmod(read_only.c_str(), 0444);
  fs::create_directories(root_ / "locked");
  chmod((root_ / "locked").c_str(), 0555);
  const std::string locked = (root_ / "locked" / "x.json").string();
  fs::create_directories(root_ / "sticky");
  chmod((root_ / "sticky").c_str(), 01777);
  const fs::path others = WriteFile("sticky/others.json", "old");
  chmod(others.c_str(), 0666);
  const auto refusals = [&] {
    std::string refused;
    for (const std::string& path : {read_only.string(), locked}) {
      OutputFiles outputs;
      refused += ErrorOf([&] { outputs.Add("--output", path); }) + "\n";
    }
    if (as_root) {
      OutputFiles outputs;
      refused += ErrorOf([&] { outputs.Add("--output", others.string()); });
    }
    return refused;
  };
  const std::string expected =
      "cannot write " + read_only.string() + ": Permission denied\n" +
      "cannot write " + locked + ": Permission denied\n" +
      (as_root ? "cannot write " + others.string() + ": Operation not permitted"
               : "");
  EXPECT_EQ(as_root ? AsNobody(refusals) : refusals(), expected);
  chmod((root_ / "locked").c_str(), 0755);
  EXPECT_EQ(ReadFile(read_only), "old");
  EXPECT_EQ(ReadFile(others), "old");
}

// SIGTERM while Write() waits for a FIFO's reader, with two files staged:
// the handler removes both temporary files, the signal ends the process, and
// the previous files are as they were.
TEST_F(OutputFilesTest, ASignalRemovesEveryStagedFile) {
  const fs::path first = WriteFile("first.json", "old first");
  const fs::path second = WriteFile("second.svg", "old second");
  const fs::path fifo = root_ / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFiles outputs;
    outputs.Add("--first", first.string());
    outputs.Add("--second", second.string());
    outputs.Add("--fifo", fifo.string());
    outputs.Set("--first", "new first");
    outputs.Set("--second", "new second");
    outputs.Set("--fifo", "to a reader that never comes");
    outputs.Write();
    _exit(0);
  }
  // Both staged: the child is then waiting in open() of the FIFO.
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::minutes(1);
  while (Temporaries(root_).size() < 2 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(Temporaries(root_).size(), 2u);
  kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(ReadFile(first), "old first");
  EXPECT_EQ(ReadFile(second), "old second");
  EXPECT_EQ(Entries(),
            (std::vector<std::string>{"fifo", "first.json", "second.svg"}));
}

}  // namespace
}  // namespace bellman
