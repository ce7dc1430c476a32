#ifndef BELLMAN_TOOLS_ATOMIC_FILE_H_
#define BELLMAN_TOOLS_ATOMIC_FILE_H_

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

// Writes to `path` atomically, or to standard output when `path` is empty or
// "-".
void WriteOutput(const std::string& path, std::string_view contents);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_ATOMIC_FILE_H_
