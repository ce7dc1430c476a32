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

// A folder being filled, which appears whole or not at all: it is created
// under a temporary name, files are written into it with Write(), and
// KeepAs() renames it into place. Until then it is removed with its files by
// the destructor (an error) and by SIGINT, SIGTERM and SIGHUP, which then end
// the process as they would have. One at a time, flat, of at most
// kMaxPendingFolderFiles files; SIGKILL cannot be caught and leaves it.
inline constexpr int kMaxPendingFolderFiles = 256;
class HandlersInstalled;
class PendingFolder {
 public:
  // Creates the folder `path`, which must not exist. Throws InvalidInput
  // naming the path and the system's reason.
  explicit PendingFolder(const std::string& path);
  ~PendingFolder();
  PendingFolder(const PendingFolder&) = delete;
  PendingFolder& operator=(const PendingFolder&) = delete;

  const std::string& path() const { return path_; }
  // Writes the file `name` (no folders) in the folder, atomically.
  void Write(const std::string& name, std::string_view contents);
  // Renames the folder to `target`, replacing a folder there (and what is in
  // it), and keeps it. Signals wait until it is done.
  void KeepAs(const std::string& target);

 private:
  void Release();

  std::string path_;
  std::unique_ptr<HandlersInstalled> handlers_;
};

// Writes to `path` atomically, or to standard output when `path` is empty or
// "-".
void WriteOutput(const std::string& path, std::string_view contents);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_ATOMIC_FILE_H_
