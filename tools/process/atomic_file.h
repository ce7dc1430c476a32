#ifndef BELLMAN_TOOLS_PROCESS_ATOMIC_FILE_H_
#define BELLMAN_TOOLS_PROCESS_ATOMIC_FILE_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace bellman {

// The files a command writes (its --output, its --plot picture), all of them
// or none. Add() each output before any work: it checks there what can be
// checked early, so that a long run does not end in "cannot write":
// - the path is followed through symbolic links (chains of them, and a
//   dangling link, whose target is then created) to the file it names;
// - a folder there is refused, and so is a socket;
// - the folder a new or replaced file goes into must exist and be writable
//   (not on a read-only filesystem), and an existing file or device must be
//   writable by this process (a file the user made read-only is not
//   replaced behind their back; root writes what the shell would let it),
//   and another user's file in a sticky folder such as /tmp, which the
//   renaming could not replace, is refused;
// - two outputs that reach the same file are refused: the same spelling,
//   ./x and x, a link and its target, two hard links to one file, or a file
//   and the standard output the shell redirected to it. The null device
//   keeps nothing and may take any number of outputs.
// Set() gives each output its bytes once the work is done, and Write() puts
// them in place:
// 1. every regular file (and every path that does not exist yet) is written
//    to a temporary file in its folder (its name + ".tmp." + 6 random
//    characters, the name cut short if the whole would be too long), flushed
//    to disk (fsync) and closed;
// 2. then the outputs that are written directly, in the order they were
//    added: devices (/dev/null stays a device), FIFOs (opened as a shell's
//    redirection opens them: the writer waits for a reader), and the
//    descriptors of /dev/stdout, /dev/stderr and /proc/self/fd/N, which are
//    written at their end as the descriptor's own writes would be; after
//    them the standard output ("-", or no path);
// 3. last, with SIGINT, SIGTERM and SIGHUP held back, every temporary file is
//    renamed over its target, in one go. (A rename fails only when its
//    folder changed during the run; the files renamed before it stay.)
// Write() follows the paths again first: what Add() found may have changed
// during the work.
// Every failure (a full disk, /dev/full's ENOSPC, a reader gone (EPIPE: not
// a SIGPIPE), an I/O error, a failing fsync or close) throws InvalidInput
// "cannot write PATH: <the system's reason>" ("cannot write to standard
// output: ..." for "-"), and the temporary files are removed: a failure in
// step 1 or 2 leaves every regular file as it was. What a device or a pipe
// was given before a failure cannot be taken back; the standard output comes
// last of those, so that a full device leaves it empty, and before the
// renames, so that a closed pipe leaves every file as it was.
//
// A replaced file keeps its permission bits (a result made private with
// chmod 600 stays private; setuid, setgid and sticky bits are not kept: the
// file holds data) and its owner and group where the system allows it (root
// does; another user keeps their own), but not its ACLs or extended
// attributes. A new file is 0666 less the umask. A
// hard-linked file is replaced like any other: the name given gets the new
// bytes, and its other names keep the old ones (writing it in place instead
// could leave it half written).
//
// While a temporary file exists, SIGINT, SIGTERM and SIGHUP (unless they are
// ignored) remove every one before they end the process as they would have
// (the same signal, re-raised), so Ctrl-C leaves the previous files intact
// and nothing else behind. SIGKILL cannot be caught: it leaves the previous
// files intact too, but may leave a temporary file.
class OutputFiles {
 public:
  OutputFiles();
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  // Adds the output of `option` (its name in messages, e.g. "--plot"), to
  // `path`; "-" or an empty path is the standard output. Throws InvalidInput
  // as described above.
  void Add(const std::string& option, const std::string& path);
  // The path `option` was added with.
  const std::string& path(const std::string& option) const;
  // The bytes of the output of `option`, which must have been added.
  void Set(const std::string& option, std::string contents);
  // The same for bytes too large to hold in memory beside what they come
  // from: Write() calls `write` once for each output, and `write` hands the
  // bytes to the sink it is given in pieces, in order.
  using Writer =
      std::function<void(const std::function<void(std::string_view)>& sink)>;
  void SetWriter(const std::string& option, Writer write);
  // Writes every output, each of which must have been Set().
  void Write();

 private:
  struct Output;
  size_t IndexOf(const std::string& option) const;
  std::vector<Output> outputs_;
};

// One output, `path` ("-" or empty: the standard output), with `contents`,
// written as OutputFiles writes it; `option` names it in messages.
void WriteOutput(const std::string& option, const std::string& path,
                 std::string_view contents);

// A folder being filled, which appears whole or not at all: it is made
// beside its target as ".NAME.partial-XXXXXX" (random), files are written
// into it with Write(), and Keep() puts it in place of the target. Until then
// it is removed with its files by the destructor (an error) and by SIGINT,
// SIGTERM and SIGHUP (unless they are ignored), which then end the process as
// they would have. SIGKILL cannot be caught: the next PendingFolder for the
// same target removes such a folder once no process holds its lock (and it is
// a minute old). One at a time, flat, of at most kMaxPendingFolderFiles files.
// A target that is a symbolic link (or a chain of them) stays one: the
// folder it leads to is the one replaced, and the new folder is made beside
// that one.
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
// starts on a clean line after Ctrl-C. Objects of this class, of
// OutputFiles and of PendingFolder may end in any order.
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

}  // namespace bellman

#endif  // BELLMAN_TOOLS_PROCESS_ATOMIC_FILE_H_
