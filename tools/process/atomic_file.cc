#include "bellman/tools/process/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <linux/magic.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/vfs.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <optional>
#include <stdexcept>

#include "bellman/mdp/base/error.h"

namespace bellman {
namespace {

[[noreturn]] void FailWriting(const std::string& path, int error) {
  throw InvalidInput("cannot write " + path + ": " + std::strerror(error));
}

constexpr int kCleanedUpSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kNumCleanedUpSignals = std::size(kCleanedUpSignals);

// More than any command writes at once (its outputs, and a report's file).
constexpr int kMaxPendingTemporaries = 16;

// What a signal handler must remove: the temporary files, and the pending
// folder with the files recorded in it. A signal handler may only read memory
// that no other code changes under it: the names and counts are written while
// these signals are blocked, the flags are sig_atomic_t, and the handler
// reads nothing else.
char pending_temporaries[kMaxPendingTemporaries][PATH_MAX];
volatile sig_atomic_t temporary_pending[kMaxPendingTemporaries] = {};
char pending_folder[PATH_MAX];
int pending_folder_fd = -1;
char pending_folder_files[kMaxPendingFolderFiles][NAME_MAX + 1];
volatile sig_atomic_t pending_folder_file_count = 0;
volatile sig_atomic_t folder_pending = 0;
volatile sig_atomic_t terminal_line_drawn = 0;
// The thread that installed the handler, the one that writes the outputs.
// The sweeps' worker threads do not block the signals, so the kernel may
// hand one of them a signal meant for the process; the handler then passes it
// on to this thread, which holds it while it blocks the signals (recording a
// file) and would otherwise go on creating a file the handler had already
// cleaned up.
pthread_t writing_thread;

extern "C" void RemovePending(int signal_number) {
  // pthread_self, pthread_kill, unlink, unlinkat, rmdir, write, signal and
  // raise are async-signal-safe.
  if (!pthread_equal(pthread_self(), writing_thread)) {
    pthread_kill(writing_thread, signal_number);
    return;
  }
  if (terminal_line_drawn) {
    constexpr char kErase[] = "\r\033[K";
    [[maybe_unused]] const ssize_t ignored =
        write(STDERR_FILENO, kErase, sizeof(kErase) - 1);
  }
  for (int k = 0; k < kMaxPendingTemporaries; ++k) {
    if (temporary_pending[k]) unlink(pending_temporaries[k]);
  }
  if (folder_pending) {
    for (int k = 0; k < pending_folder_file_count; ++k) {
      unlinkat(pending_folder_fd, pending_folder_files[k], 0);
    }
    rmdir(pending_folder);
  }
  signal(signal_number, SIG_DFL);
  raise(signal_number);
}

// The handlers in place before the first HandlersInstalled, and how many of
// those live: the last one to end puts them back, whatever the order.
int handlers_installed = 0;
struct sigaction previous_handlers[kNumCleanedUpSignals];

}  // namespace

// Installs RemovePending for the signals above for the lifetime of the
// object, then puts back what was there before.
class HandlersInstalled {
 public:
  // A signal that was ignored stays ignored (nohup, a background job of a
  // shell): the user asked for the run to survive it. While the handler runs
  // the other two wait, so that it is not entered twice.
  HandlersInstalled() {
    if (handlers_installed++ > 0) return;
    writing_thread = pthread_self();
    struct sigaction action = {};
    action.sa_handler = RemovePending;
    sigemptyset(&action.sa_mask);
    for (const int signal_number : kCleanedUpSignals) {
      sigaddset(&action.sa_mask, signal_number);
    }
    for (int k = 0; k < kNumCleanedUpSignals; ++k) {
      sigaction(kCleanedUpSignals[k], nullptr, &previous_handlers[k]);
      if (previous_handlers[k].sa_handler != SIG_IGN) {
        sigaction(kCleanedUpSignals[k], &action, nullptr);
      }
    }
  }
  ~HandlersInstalled() {
    if (--handlers_installed > 0) return;
    for (int k = 0; k < kNumCleanedUpSignals; ++k) {
      sigaction(kCleanedUpSignals[k], &previous_handlers[k], nullptr);
    }
  }
  HandlersInstalled(const HandlersInstalled&) = delete;
  HandlersInstalled& operator=(const HandlersInstalled&) = delete;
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
    pthread_sigmask(SIG_BLOCK, &blocked, &previous_);
  }
  ~SignalsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

 private:
  sigset_t previous_;
};

// The name of a temporary file beside `target`: its name, cut short where
// the suffix would take it past the system's limit on a name, + ".tmp." + 6
// characters for mkstemp.
std::string TemporaryName(const std::string& target) {
  constexpr std::string_view kSuffix = ".tmp.XXXXXX";
  const size_t slash = target.find_last_of('/');
  const size_t name_start = slash == std::string::npos ? 0 : slash + 1;
  const size_t name_size =
      std::min(target.size() - name_start, NAME_MAX - kSuffix.size());
  return target.substr(0, name_start + name_size) + std::string(kSuffix);
}

// A temporary file next to `target`, registered with the signal handler from
// its creation until it is renamed into place or removed. `shown` names the
// output in messages.
class PendingTemporary {
 public:
  PendingTemporary(const std::string& shown, const std::string& target)
      : name_(TemporaryName(target)) {
    if (name_.size() >= PATH_MAX) FailWriting(shown, ENAMETOOLONG);
    // The handler goes in first: while this thread blocks the signals, the
    // kernel may hand one to another thread (a sweep's worker), and that
    // thread must find the handler, not the default that ends the process
    // with the file just created left behind.
    handlers_.emplace();
    const SignalsBlocked blocked;
    while (slot_ < kMaxPendingTemporaries && temporary_pending[slot_]) ++slot_;
    if (slot_ == kMaxPendingTemporaries) {
      throw InvalidInput("cannot write " + shown + ": more than " +
                         std::to_string(kMaxPendingTemporaries) +
                         " files at once");
    }
    fd_ = mkstemp(name_.data());
    if (fd_ < 0) FailWriting(shown, errno);
    std::memcpy(pending_temporaries[slot_], name_.c_str(), name_.size() + 1);
    temporary_pending[slot_] = 1;
  }
  // Removes the file unless it was renamed into place.
  ~PendingTemporary() {
    if (fd_ >= 0) close(fd_);
    if (!renamed_) unlink(name_.c_str());
    const SignalsBlocked blocked;
    temporary_pending[slot_] = 0;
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
    temporary_pending[slot_] = 0;
    return 0;
  }

 private:
  std::string name_;
  int slot_ = 0;
  int fd_ = -1;
  bool renamed_ = false;
  std::optional<HandlersInstalled> handlers_;
};

// SIGPIPE held back for the lifetime of the object, in this thread: a write
// to a pipe without a reader then fails with EPIPE, which is reported, rather
// than ending the process without a word. A SIGPIPE raised meanwhile is
// discarded, unless one was already pending before.
class PipeSignalHeld {
 public:
  PipeSignalHeld() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &previous_);
  }
  ~PipeSignalHeld() {
    if (!was_pending_) {
      const timespec no_wait = {};
      while (sigtimedwait(&pipe_, nullptr, &no_wait) == SIGPIPE) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  PipeSignalHeld(const PipeSignalHeld&) = delete;
  PipeSignalHeld& operator=(const PipeSignalHeld&) = delete;

 private:
  sigset_t pipe_;
  sigset_t previous_;
  bool was_pending_ = false;
};

// Writes all of `contents` to `fd`, through short writes, interruptions and
// a descriptor left non-blocking by the caller's caller; returns 0 or the
// error. A write that takes nothing is an I/O error, not a loop.
int WriteAll(int fd, std::string_view contents) {
  const PipeSignalHeld held;
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n =
        write(fd, contents.data() + written, contents.size() - written);
    if (n > 0) {
      written += static_cast<size_t>(n);
    } else if (n == 0) {
      return EIO;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      pollfd ready = {fd, POLLOUT, 0};
      poll(&ready, 1, -1);
    } else if (errno != EINTR) {
      return errno;
    }
  }
  return 0;
}

// The folder that holds `path`, as a path.
std::string FolderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Where a path leads once its symbolic links are followed. A link of /proc
// (/proc/self/fd/1, which /dev/stdout leads to) names an open descriptor,
// not a path: the chain ends there, at the link.
struct PathEnd {
  std::string path;
  bool exists = false;      // `status` is then lstat's of `path`
  bool descriptor = false;  // a link of /proc; `status` is stat's
  struct stat status = {};
};

// Follows the links from `path` (at most 40, the system's own limit);
// returns 0 or the error.
int FollowLinks(const std::string& path, PathEnd* end) {
  constexpr int kMaxLinks = 40;
  end->path = path;
  for (int links = 0;; ++links) {
    if (lstat(end->path.c_str(), &end->status) != 0) {
      if (errno != ENOENT) return errno;
      end->exists = false;
      return 0;
    }
    end->exists = true;
    if (!S_ISLNK(end->status.st_mode)) return 0;
    if (links == kMaxLinks) return ELOOP;
    const std::string folder = FolderOf(end->path);
    struct statfs filesystem;
    if (statfs(folder.c_str(), &filesystem) == 0 &&
        filesystem.f_type == PROC_SUPER_MAGIC) {
      end->descriptor = true;
      return stat(end->path.c_str(), &end->status) == 0 ? 0 : errno;
    }
    char link[PATH_MAX];
    const ssize_t size = readlink(end->path.c_str(), link, sizeof(link));
    if (size < 0) return errno;
    if (static_cast<size_t>(size) == sizeof(link)) return ENAMETOOLONG;
    std::string next(link, static_cast<size_t>(size));
    while (next.size() > 1 && next.back() == '/') next.pop_back();
    // Relative to the folder of the link, as the system reads it; no
    // lexical clean-up, which would read "dir/.." wrongly where dir is a
    // link itself.
    end->path = next.front() == '/' ? next : folder + "/" + next;
  }
}

mode_t CurrentUmask() {
  const mode_t mask = umask(0);
  umask(mask);
  return mask;
}

// The null device keeps nothing: any number of outputs may go there.
bool IsNullDevice(const struct stat& status) {
  return S_ISCHR(status.st_mode) && status.st_rdev == makedev(1, 3);
}

}  // namespace

// Where an output goes and how it is written, found by Resolve().
struct OutputFiles::Output {
  enum class Kind {
    kFile,            // a regular file or a new one: staged and renamed
    kDirect,          // a device or a FIFO, opened and written
    kStandardOutput,  // "-" or no path
  };
  std::string option;
  std::string path;  // as given
  std::string contents;
  Writer writer;  // when set, in place of `contents`
  bool set = false;

  // Filled by Resolve().
  Kind kind = Kind::kFile;
  std::string target;  // `path` with its links followed
  bool exists = false;
  bool descriptor = false;  // a descriptor of /proc: written at its end
  // The file's, or the standard output's; for a new file its folder's, and
  // its `name` in that folder.
  struct stat status = {};
  std::string name;

  // How a message about two outputs calls it.
  std::string Described() const {
    return kind == Kind::kStandardOutput ? "the standard output"
                                         : option + " " + path;
  }
  [[noreturn]] void Fail(int error) const {
    if (kind == Kind::kStandardOutput) {
      throw InvalidInput(std::string("cannot write to standard output: ") +
                         std::strerror(error));
    }
    FailWriting(path, error);
  }
  // Hands the bytes to `sink`, in one piece or the writer's.
  void Emit(const std::function<void(std::string_view)>& sink) const {
    if (writer) {
      writer(sink);
    } else {
      sink(contents);
    }
  }
  bool SameFileAs(const Output& other) const {
    return status.st_dev == other.status.st_dev &&
           status.st_ino == other.status.st_ino && name == other.name &&
           !IsNullDevice(status);
  }

  // Finds the target and checks that it can be written.
  void Resolve() {
    if (path.empty() || path == "-") {
      kind = Kind::kStandardOutput;
      const int flags = fcntl(STDOUT_FILENO, F_GETFL);
      if (flags < 0) Fail(errno);
      if ((flags & O_ACCMODE) == O_RDONLY) Fail(EBADF);
      if (fstat(STDOUT_FILENO, &status) != 0) Fail(errno);
      return;
    }
    PathEnd end;
    if (const int error = FollowLinks(path, &end); error != 0) Fail(error);
    target = end.path;
    exists = end.exists;
    descriptor = end.descriptor;
    status = end.status;
    name.clear();
    const std::string folder = FolderOf(target);
    if (TemporaryName(target).size() >= PATH_MAX) Fail(ENAMETOOLONG);
    if (!exists) {
      kind = Kind::kFile;
      name = target.substr(target.find_last_of('/') + 1);
      if (stat(folder.c_str(), &status) != 0) Fail(errno);
      if (!S_ISDIR(status.st_mode)) Fail(ENOTDIR);
      if (faccessat(AT_FDCWD, folder.c_str(), W_OK | X_OK, AT_EACCESS) != 0) {
        Fail(errno);
      }
      return;
    }
    if (S_ISDIR(status.st_mode)) Fail(EISDIR);
    if (S_ISSOCK(status.st_mode)) {
      throw InvalidInput("cannot write " + path +
                         ": a socket, not a file, device or pipe");
    }
    kind = S_ISREG(status.st_mode) && !descriptor ? Kind::kFile : Kind::kDirect;
    if (faccessat(AT_FDCWD, target.c_str(), W_OK, AT_EACCESS) != 0) {
      Fail(errno);
    }
    if (kind != Kind::kFile) return;
    if (faccessat(AT_FDCWD, folder.c_str(), W_OK | X_OK, AT_EACCESS) != 0) {
      Fail(errno);
    }
    // In a sticky folder (/tmp) only the file's owner, the folder's or root
    // may rename over a file.
    struct stat folder_status;
    if (stat(folder.c_str(), &folder_status) != 0) Fail(errno);
    const uid_t user = geteuid();
    if ((folder_status.st_mode & S_ISVTX) != 0 && user != 0 &&
        status.st_uid != user && folder_status.st_uid != user) {
      Fail(EPERM);
    }
  }

  // Writes the contents to a temporary file beside the target, with the
  // mode (and owner) the target will have, flushed to disk and closed.
  std::unique_ptr<PendingTemporary> Stage() const {
    auto temporary = std::make_unique<PendingTemporary>(path, target);
    const int fd = temporary->fd();
    if (exists) {
      // Best effort: a user who is not root cannot give a file away.
      if (fchown(fd, status.st_uid, status.st_gid) != 0) {
        [[maybe_unused]] const int ignored = fchown(fd, -1, status.st_gid);
      }
      fchmod(fd, status.st_mode & 0777);
    } else {
      // mkstemp creates the file 0600; an output file should be as readable
      // as any other file the user creates.
      fchmod(fd, 0666 & ~CurrentUmask());
    }
    Emit([&](std::string_view piece) {
      if (const int error = WriteAll(fd, piece); error != 0) Fail(error);
    });
    if (fsync(fd) != 0) Fail(errno);
    if (const int error = temporary->Close(); error != 0) Fail(error);
    return temporary;
  }

  // Opens the device, FIFO or descriptor and writes the contents.
  void WriteDirectly() const {
    int fd = -1;
    do {
      fd = open(target.c_str(),
                O_WRONLY | O_NOCTTY | O_CLOEXEC | (descriptor ? O_APPEND : 0));
    } while (fd < 0 && errno == EINTR);
    if (fd < 0) Fail(errno);
    int write_error = 0;
    Emit([&](std::string_view piece) {
      if (write_error == 0) write_error = WriteAll(fd, piece);
    });
    // After EINTR the descriptor is closed all the same (Linux).
    const int close_error = close(fd) == 0 || errno == EINTR ? 0 : errno;
    if (write_error != 0) Fail(write_error);
    if (close_error != 0) Fail(close_error);
  }

  // Through std::cout, which a caller may have pointed elsewhere, after what
  // the command printed there before; a failed write leaves its reason in
  // errno.
  void WriteStandardOutput() const {
    const PipeSignalHeld held;
    errno = 0;
    Emit([](std::string_view piece) {
      std::cout.write(piece.data(), static_cast<std::streamsize>(piece.size()));
    });
    std::cout.flush();
    if (!std::cout) Fail(errno != 0 ? errno : EIO);
  }
};

OutputFiles::OutputFiles() = default;
OutputFiles::~OutputFiles() = default;

void OutputFiles::Add(const std::string& option, const std::string& path) {
  for (const Output& output : outputs_) {
    if (output.option == option) {
      throw std::logic_error("output " + option + " added twice");
    }
  }
  Output output;
  output.option = option;
  output.path = path;
  output.Resolve();
  for (const Output& other : outputs_) {
    if (output.SameFileAs(other)) {
      throw InvalidInput(other.Described() + " and " + output.Described() +
                         " are the same file; give each output its own");
    }
  }
  outputs_.push_back(std::move(output));
}

size_t OutputFiles::IndexOf(const std::string& option) const {
  for (size_t k = 0; k < outputs_.size(); ++k) {
    if (outputs_[k].option == option) return k;
  }
  throw std::logic_error("output " + option + " was not added");
}

const std::string& OutputFiles::path(const std::string& option) const {
  return outputs_[IndexOf(option)].path;
}

void OutputFiles::Set(const std::string& option, std::string contents) {
  Output& output = outputs_[IndexOf(option)];
  output.contents = std::move(contents);
  output.set = true;
}

void OutputFiles::SetWriter(const std::string& option, Writer write) {
  Output& output = outputs_[IndexOf(option)];
  output.writer = std::move(write);
  output.set = true;
}

void OutputFiles::Write() {
  // Resolved again: a link, a file or a FIFO may have come or gone during
  // the work.
  for (Output& output : outputs_) {
    if (!output.set) {
      throw std::logic_error("output " + output.option + " was not set");
    }
    output.Resolve();
  }
  std::vector<std::unique_ptr<PendingTemporary>> staged(outputs_.size());
  for (size_t k = 0; k < outputs_.size(); ++k) {
    if (outputs_[k].kind == Output::Kind::kFile) {
      staged[k] = outputs_[k].Stage();
    }
  }
  // /dev/stdout comes after what the command printed on std::cout.
  std::cout.flush();
  for (const Output& output : outputs_) {
    if (output.kind == Output::Kind::kDirect) output.WriteDirectly();
  }
  for (const Output& output : outputs_) {
    if (output.kind == Output::Kind::kStandardOutput) {
      output.WriteStandardOutput();
    }
  }
  const SignalsBlocked blocked;
  for (size_t k = 0; k < outputs_.size(); ++k) {
    if (!staged[k]) continue;
    if (const int error = staged[k]->RenameTo(outputs_[k].target); error != 0) {
      outputs_[k].Fail(error);
    }
  }
}

void WriteOutput(const std::string& option, const std::string& path,
                 std::string_view contents) {
  OutputFiles outputs;
  outputs.Add(option, path);
  outputs.Set(option, std::string(contents));
  outputs.Write();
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
  PathEnd end;
  if (const int error = FollowLinks(target, &end); error != 0) {
    throw InvalidInput(target + ": cannot follow: " + std::strerror(error));
  }
  const fs::path target_path(end.path);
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
  // Before the signals are blocked, as for a temporary file (PendingTemporary).
  handlers_ = std::make_unique<HandlersInstalled>();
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
  fchmod(fd, 0777 & ~CurrentUmask());
  path_ = path;
  pending_folder_fd = fd;
  std::memcpy(pending_folder, path.c_str(), path.size() + 1);
  pending_folder_file_count = 0;
  folder_pending = 1;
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
  WriteOutput(name, path_ + "/" + name, contents);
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

}  // namespace bellman
