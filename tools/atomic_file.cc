#include "tools/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>

#include "mdp/error.h"

namespace bellman {
namespace {

[[noreturn]] void FailWriting(const std::string& path, int error) {
  throw InvalidInput("cannot write " + path + ": " + std::strerror(error));
}

constexpr int kCleanedUpSignals[] = {SIGINT, SIGTERM, SIGHUP};

// The temporary file a signal handler must remove. A signal handler may only
// read memory that no other code changes under it: the name is written while
// these signals are blocked, and the handler reads nothing else.
char pending_temporary[PATH_MAX];
volatile sig_atomic_t temporary_pending = 0;

extern "C" void RemovePendingTemporary(int signal_number) {
  // unlink, signal and raise are async-signal-safe.
  if (temporary_pending) unlink(pending_temporary);
  signal(signal_number, SIG_DFL);
  raise(signal_number);
}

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
    struct sigaction action = {};
    action.sa_handler = RemovePendingTemporary;
    sigemptyset(&action.sa_mask);
    for (int k = 0; k < kNumSignals; ++k) {
      sigaction(kCleanedUpSignals[k], &action, &previous_[k]);
    }
  }
  // Removes the file unless it was renamed into place.
  ~PendingTemporary() {
    if (fd_ >= 0) close(fd_);
    if (!renamed_) unlink(name_.c_str());
    const SignalsBlocked blocked;
    temporary_pending = 0;
    for (int k = 0; k < kNumSignals; ++k) {
      sigaction(kCleanedUpSignals[k], &previous_[k], nullptr);
    }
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
  static constexpr int kNumSignals = std::size(kCleanedUpSignals);
  std::string name_;
  int fd_ = -1;
  bool renamed_ = false;
  struct sigaction previous_[kNumSignals];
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
