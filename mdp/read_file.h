#ifndef BELLMAN_MDP_READ_FILE_H_
#define BELLMAN_MDP_READ_FILE_H_

#include <string>

namespace bellman {

// The whole contents of the file at `path`. Throws InvalidInput naming the
// path, what the file was for (`kind`: "map", "MDP", "policy") and the system's
// reason when it is missing, unreadable or a directory: "lake.txt: cannot open
// map file: No such file or directory".
std::string ReadWholeFile(const std::string& path, const char* kind);

}  // namespace bellman

#endif  // BELLMAN_MDP_READ_FILE_H_
