#ifndef BELLMAN_TOOLS_ATOMIC_FILE_H_
#define BELLMAN_TOOLS_ATOMIC_FILE_H_

#include <memory>
#include <string>
#include <string_view>

namespace bellman {

// Writes `contents` to `path` so that a reader sees either the previous file or
// the whole new one, never a part: the bytes go to a temporary file in the same
// folder (`path` + ".tmp." + 6 random characters), which is flushed and then
// renamed over `path`. Throws InvalidInput naming the path and the system's
// reason when the folder is missing or not writable; the temporary file is
// removed on any failure.
//
// While the temporary file exists, SIGINT, SIGTERM and SIGHUP remove it before
// they end the process as they would have (the same signal, re-raised), so
// Ctrl-C leaves the previous file intact and nothing else behind. SIGKILL
// cannot be caught: it leaves the previous file intact too, but may leave the
// temporary file.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// A folder being filled, which appears whole or not at all: it is made
// beside its target as ".NAME.partial-XXXXXX" (random), files are written
// into it with Write(), and Keep() puts it in place of the target. Until then
// it is removed with its files by the destructor (an error) and by SIGINT,
// SIGTERM and SIGHUP (unless they are ignored), which then end the process as
// they would have. SIGKILL cannot be caught: the next PendingFolder for the
// same target removes such a folder once no process holds its lock (and it is
// a minute old). One at a time, flat, of at most kMaxPendingFolderFiles files.
inline constexpr int kMaxPendingFolderFiles = 256;
class HandlersInstalled;
class PendingFolder {
 public:
  // Creates the folder beside `target`, whose parent must exist. Throws
  // InvalidInput naming the path and the system's reason.
  explicit PendingFolder(const std::string& target);
  ~PendingFolder();
  PendingFolder(const PendingFolder&) = delete;
  PendingFolder& operator=(const PendingFolder&) = delete;

  const std::string& path() const { return path_; }
  // Writes the file `name` (no folders) in the folder, atomically.
  void Write(const std::string& name, std::string_view contents);
  // Puts the folder in place of the target, replacing a folder there (and
  // what is in it) by an atomic exchange where the filesystem has one, and
  // keeps it. Signals wait until it is done.
  void Keep();

 private:
  void Release();

  std::string target_;
  std::string path_;
  bool kept_ = false;
  std::unique_ptr<HandlersInstalled> handlers_;
};

// While it lives, SIGINT, SIGTERM and SIGHUP (unless ignored) also erase the
// line a progress display has drawn on stderr, when MarkDrawn(true) says
// there is one, before they end the process as above: the shell's prompt then
// starts on a clean line after Ctrl-C. Objects of this class and of
// PendingFolder end in the reverse order of their making.
class TerminalLineCleanup {
 public:
  TerminalLineCleanup();
  ~TerminalLineCleanup();
  TerminalLineCleanup(const TerminalLineCleanup&) = delete;
  TerminalLineCleanup& operator=(const TerminalLineCleanup&) = delete;
  static void MarkDrawn(bool drawn);

 private:
  std::unique_ptr<HandlersInstalled> handlers_;
};

// Writes to `path` atomically, or to standard output when `path` is empty or
// "-".
void WriteOutput(const std::string& path, std::string_view contents);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_ATOMIC_FILE_H_
