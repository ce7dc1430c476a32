#ifndef BELLMAN_MDP_BASE_READ_FILE_H_
#define BELLMAN_MDP_BASE_READ_FILE_H_

#include <string>
#include <string_view>

namespace bellman {

// The whole contents of the file at `path`. Throws InvalidInput naming the
// path, what the file was for (`kind`: "map", "MDP", "policy") and the system's
// reason when it is missing, unreadable or a directory: "lake.txt: cannot open
// map file: No such file or directory". What is not a regular file (a pipe,
// a device) is read up to 1 GiB: more is refused.
std::string ReadWholeFile(const std::string& path, const char* kind);

// ReadWholeFile for the text formats. What is not a regular file is also
// refused at its first NUL byte, which no text has: /dev/zero and
// /dev/urandom end at once, not at 1 GiB.
std::string ReadTextFile(const std::string& path, const char* kind);

// `text` without the UTF-8 byte order mark that Windows editors put at the
// start of a file, if it has one. The readers of text formats skip it before
// anything else, so that it counts in no column number.
std::string_view WithoutByteOrderMark(std::string_view text);

}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_READ_FILE_H_
