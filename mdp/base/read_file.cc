#include "bellman/mdp/base/read_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

std::string ReadWholeFile(const std::string& path, const char* kind) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(
      std::fopen(path.c_str(), "rb"), &std::fclose);
  if (file == nullptr) {
    throw InvalidInput(internal::StrFormat("%s: cannot open %s file: %s",
                                           path.c_str(), kind,
                                           std::strerror(errno)));
  }
  std::string text;
  char buffer[1 << 16];
  size_t read;
  while ((read = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) {
    text.append(buffer, read);
  }
  // A directory opens fine on Linux and fails only here, with EISDIR.
  if (std::ferror(file.get())) {
    throw InvalidInput(internal::StrFormat("%s: cannot read %s file: %s",
                                           path.c_str(), kind,
                                           std::strerror(errno)));
  }
  return text;
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark) {
    text.remove_prefix(kByteOrderMark.size());
  }
  return text;
}

}  // namespace bellman
