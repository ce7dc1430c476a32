#include "tools/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <optional>

#include "mdp/error.h"

namespace bellman {
namespace {

[[noreturn]] void FailWriting(const std::string& path, int error) {
  throw InvalidInput("cannot write " + path + ": " + std::strerror(error));
}

constexpr int kCleanedUpSignals[] = {SIGINT, SIGTERM, SIGHUP};

// What a signal handler must remove: the temporary file, and the pending
// folder with the files recorded in it. A signal handler may only read memory
// that no other code changes under it: the names and counts are written while
// these signals are blocked, the flags are sig_atomic_t, and the handler
// reads nothing else.
char pending_temporary[PATH_MAX];
volatile sig_atomic_t temporary_pending = 0;
char pending_folder[PATH_MAX];
int pending_folder_fd = -1;
char pending_folder_files[kMaxPendingFolderFiles][NAME_MAX + 1];
volatile sig_atomic_t pending_folder_file_count = 0;
volatile sig_atomic_t folder_pending = 0;
volatile sig_atomic_t terminal_line_drawn = 0;

extern "C" void RemovePending(int signal_number) {
  // unlink, unlinkat, rmdir, write, signal and raise are async-signal-safe.
  if (terminal_line_drawn) {
    constexpr char kErase[] = "\r\033[K";
    [[maybe_unused]] const ssize_t ignored =
        write(STDERR_FILENO, kErase, sizeof(kErase) - 1);
  }
  if (temporary_pending) unlink(pending_temporary);
  if (folder_pending) {
    for (int k = 0; k < pending_folder_file_count; ++k) {
      unlinkat(pending_folder_fd, pending_folder_files[k], 0);
    }
    rmdir(pending_folder);
  }
  signal(signal_number, SIG_DFL);
  raise(signal_number);
}

}  // namespace

// Installs RemovePending for the signals above for the lifetime of the
// object, then puts back what was there before.
class HandlersInstalled {
 public:
  // A signal that was ignored stays ignored (nohup, a background job of a
  // shell): the user asked for the run to survive it. While the handler runs
  // the other two wait, so that it is not entered twice.
  HandlersInstalled() {
    struct sigaction action = {};
    action.sa_handler = RemovePending;
    sigemptyset(&action.sa_mask);
    for (const int signal_number : kCleanedUpSignals) {
      sigaddset(&action.sa_mask, signal_number);
    }
    for (int k = 0; k < kNumSignals; ++k) {
      sigaction(kCleanedUpSignals[k], nullptr, &previous_[k]);
      if (previous_[k].sa_handler != SIG_IGN) {
        sigaction(kCleanedUpSignals[k], &action, nullptr);
      }
    }
  }
  ~HandlersInstalled() {
    for (int k = 0; k < kNumSignals; ++k) {
      sigaction(kCleanedUpSignals[k], &previous_[k], nullptr);
    }
  }
  HandlersInstalled(const HandlersInstalled&) = delete;
  HandlersInstalled& operator=(const HandlersInstalled&) = delete;

 private:
  static constexpr int kNumSignals = std::size(kCleanedUpSignals);
  struct sigaction previous_[kNumSignals];
};

namespace {

// Blocks the signals above for the lifetime of the object.
class SignalsBlocked {
 public:
  SignalsBlocked() {
    sigset_t blocked;
    sigemptyset(&blocked);
    for (const int signal_number : kCleanedUpSignals) {
      sigaddset(&blocked, signal_number);
    }
    sigprocmask(SIG_BLOCK, &blocked, &previous_);
  }
  ~SignalsBlocked() { sigprocmask(SIG_SETMASK, &previous_, nullptr); }
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

 private:
  sigset_t previous_;
};

// A temporary file next to `path`, registered with the signal handler from its
// creation until Release().
class PendingTemporary {
 public:
  explicit PendingTemporary(const std::string& path)
      : name_(path + ".tmp.XXXXXX") {
    if (name_.size() >= sizeof(pending_temporary)) {
      FailWriting(path, ENAMETOOLONG);
    }
    const SignalsBlocked blocked;
    fd_ = mkstemp(name_.data());
    if (fd_ < 0) FailWriting(path, errno);
    std::memcpy(pending_temporary, name_.c_str(), name_.size() + 1);
    temporary_pending = 1;
    handlers_.emplace();
  }
  // Removes the file unless it was renamed into place.
  ~PendingTemporary() {
    if (fd_ >= 0) close(fd_);
    if (!renamed_) unlink(name_.c_str());
    const SignalsBlocked blocked;
    temporary_pending = 0;
    handlers_.reset();
  }
  PendingTemporary(const PendingTemporary&) = delete;
  PendingTemporary& operator=(const PendingTemporary&) = delete;

  int fd() const { return fd_; }
  // Closes the file; returns 0 or the error.
  int Close() {
    const int result = close(fd_);
    fd_ = -1;
    return result == 0 ? 0 : errno;
  }
  // Renames the closed file to `path`; returns 0 or the error.
  int RenameTo(const std::string& path) {
    if (std::rename(name_.c_str(), path.c_str()) != 0) return errno;
    renamed_ = true;
    temporary_pending = 0;
    return 0;
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool renamed_ = false;
  std::optional<HandlersInstalled> handlers_;
};

}  // namespace

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  struct stat existing;
  if (stat(path.c_str(), &existing) == 0 && S_ISDIR(existing.st_mode)) {
    FailWriting(path, EISDIR);
  }
  PendingTemporary temporary(path);
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = write(temporary.fd(), contents.data() + written,
                            contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      FailWriting(path, errno);
    }
    written += static_cast<size_t>(n);
  }
  // mkstemp creates the file 0600; an output file should be as readable as any
  // other file the user creates.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(temporary.fd(), 0666 & ~mask);
  if (fsync(temporary.fd()) != 0) FailWriting(path, errno);
  if (const int error = temporary.Close(); error != 0) {
    FailWriting(path, error);
  }
  if (const int error = temporary.RenameTo(path); error != 0) {
    FailWriting(path, error);
  }
}

namespace {

constexpr const char* kPreviousSuffix = ".previous";

// A staging folder older than this that no process holds locked is
// abandoned. The age closes the moment between another process creating its
// folder and locking it.
constexpr auto kAbandonedAge = std::chrono::minutes(1);

bool EndsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() &&
         text.compare(text.size() - end.size(), end.size(), end) == 0;
}

// Cleans up after a process that was killed (SIGKILL, a crash) while it
// filled a staging folder of `target`: an unlocked staging folder is removed,
// and a previous target parked beside it while the two were swapped goes back
// in place if the target is missing.
void RemoveAbandonedStaging(const std::filesystem::path& target,
                            const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path parent =
      target.has_parent_path() ? target.parent_path() : fs::path(".");
  for (const fs::directory_entry& entry :
       fs::directory_iterator(parent, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_directory(error)) continue;
    if (EndsWith(name, kPreviousSuffix) && !fs::exists(target, error)) {
      fs::rename(entry.path(), target, error);
      continue;
    }
    const auto modified = fs::last_write_time(entry.path(), error);
    if (error || fs::file_time_type::clock::now() - modified < kAbandonedAge) {
      continue;
    }
    const int fd =
        open(entry.path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      std::error_code ignored;
      fs::remove_all(entry.path(), ignored);
    }
    close(fd);
  }
}

}  // namespace

PendingFolder::PendingFolder(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path target_path(target);
  if (target_path.filename().empty()) {
    throw InvalidInput("'" + target + "' has no folder name at its end");
  }
  target_ = target_path.string();
  // Appended piece by piece: the one-expression form makes GCC 12 warn,
  // wrongly, of an overlapping copy (-Wrestrict).
  std::string prefix = ".";
  prefix += target_path.filename().string();
  prefix += ".partial-";
  RemoveAbandonedStaging(target_path, prefix);
  std::string path = (target_path.parent_path() / (prefix + "XXXXXX")).string();
  if (path.size() + 1 > sizeof(pending_folder)) {
    throw InvalidInput(target +
                       ": cannot create: " + std::strerror(ENAMETOOLONG));
  }
  const SignalsBlocked blocked;
  if (folder_pending) {
    throw InvalidInput(target + ": another folder is being written");
  }
  if (mkdtemp(path.data()) == nullptr) {
    throw InvalidInput(path + ": cannot create: " + std::strerror(errno));
  }
  const int fd = open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  // The lock says the folder is in use, to other processes cleaning up.
  if (fd < 0 || flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (fd >= 0) close(fd);
    rmdir(path.c_str());
    throw InvalidInput(path + ": cannot open: " + std::strerror(error));
  }
  // mkdtemp makes the folder 0700; a report should be as readable as any
  // other folder the user creates.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0777 & ~mask);
  path_ = path;
  pending_folder_fd = fd;
  std::memcpy(pending_folder, path.c_str(), path.size() + 1);
  pending_folder_file_count = 0;
  folder_pending = 1;
  handlers_ = std::make_unique<HandlersInstalled>();
}

PendingFolder::~PendingFolder() {
  if (kept_) return;
  const SignalsBlocked blocked;
  std::error_code error;
  std::filesystem::remove_all(path_, error);
  Release();
}

void PendingFolder::Release() {
  const SignalsBlocked blocked;
  close(pending_folder_fd);
  pending_folder_fd = -1;
  folder_pending = 0;
  pending_folder_file_count = 0;
  handlers_.reset();
}

void PendingFolder::Write(const std::string& name, std::string_view contents) {
  if (name.empty() || name.size() > NAME_MAX ||
      name.find('/') != std::string::npos) {
    throw InvalidInput("'" + name + "' is not a file name");
  }
  {
    // Recorded before it exists: a signal while it is written removes the
    // temporary file, and unlinking the name that is not there yet is
    // harmless.
    const SignalsBlocked blocked;
    if (pending_folder_file_count == kMaxPendingFolderFiles) {
      throw InvalidInput(path_ + ": more than " +
                         std::to_string(kMaxPendingFolderFiles) + " files");
    }
    std::memcpy(pending_folder_files[pending_folder_file_count], name.c_str(),
                name.size() + 1);
    pending_folder_file_count = pending_folder_file_count + 1;
  }
  WriteFileAtomically(path_ + "/" + name, contents);
}

void PendingFolder::Keep() {
  namespace fs = std::filesystem;
  // Signals wait until the folder is in place, so that none can leave the
  // target missing.
  const SignalsBlocked blocked;
  // Each file was synced on its own; the folder's names must be on disk too
  // before it replaces the target, or a power cut could leave an empty report.
  // EINVAL: a filesystem that cannot sync a folder, which leaves nothing to do.
  if (fsync(pending_folder_fd) != 0 && errno != EINVAL) {
    throw InvalidInput(path_ + ": cannot write: " + std::strerror(errno));
  }
  std::error_code error;
  if (!fs::exists(target_, error)) {
    if (std::rename(path_.c_str(), target_.c_str()) != 0) {
      throw InvalidInput(target_ + ": cannot write: " + std::strerror(errno));
    }
  } else if (renameat2(AT_FDCWD, path_.c_str(), AT_FDCWD, target_.c_str(),
                       RENAME_EXCHANGE) != 0) {
    // Filesystems without the atomic exchange: the previous target is parked
    // beside the staging folder for the moment of the swap, where a later run
    // puts it back should this process die in that moment.
    const std::string previous = path_ + kPreviousSuffix;
    if (std::rename(target_.c_str(), previous.c_str()) != 0) {
      throw InvalidInput(target_ + ": cannot replace: " + std::strerror(errno));
    }
    if (std::rename(path_.c_str(), target_.c_str()) != 0) {
      const int failure = errno;
      if (std::rename(previous.c_str(), target_.c_str()) != 0) {
        throw InvalidInput(target_ +
                           ": cannot write: " + std::strerror(failure) +
                           "; the previous one is " + previous);
      }
      throw InvalidInput(target_ + ": cannot write: " + std::strerror(failure));
    }
    fs::remove_all(previous, error);
  }
  // After an exchange the previous target is at the staging name.
  fs::remove_all(path_, error);
  kept_ = true;
  Release();
}

TerminalLineCleanup::TerminalLineCleanup()
    : handlers_(std::make_unique<HandlersInstalled>()) {}

TerminalLineCleanup::~TerminalLineCleanup() {
  terminal_line_drawn = 0;
  handlers_.reset();
}

void TerminalLineCleanup::MarkDrawn(bool drawn) {
  terminal_line_drawn = drawn ? 1 : 0;
}

void WriteOutput(const std::string& path, std::string_view contents) {
  if (path.empty() || path == "-") {
    std::cout << contents;
    std::cout.flush();
    if (!std::cout) throw InvalidInput("cannot write to standard output");
    return;
  }
  WriteFileAtomically(path, contents);
}

}  // namespace bellman
