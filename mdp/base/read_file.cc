#include "bellman/mdp/base/read_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

namespace {

std::string ReadFile(const std::string& path, const char* kind,
                     bool text_only) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(
      std::fopen(path.c_str(), "rb"), &std::fclose);
  if (file == nullptr) {
    throw InvalidInput(internal::StrFormat("%s: cannot open %s file: %s",
                                           path.c_str(), kind,
                                           std::strerror(errno)));
  }
  // A pipe (`--mdp <(...)`) is read too, but a device such as /dev/zero has
  // no end: what does not come from a regular file is cut off at a size no
  // model read whole reaches, before it takes the machine's memory.
  struct stat info;
  const bool regular =
      fstat(fileno(file.get()), &info) == 0 && S_ISREG(info.st_mode);
  constexpr size_t kMaxUnsizedRead = size_t{1} << 30;
  std::string text;
  char buffer[1 << 16];
  size_t read;
  while ((read = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) {
    if (!regular && text_only) {
      const void* nul = std::memchr(buffer, '\0', read);
      if (nul != nullptr) {
        throw InvalidInput(internal::StrFormat(
            "%s: byte %zu is NUL: not a text %s file", path.c_str(),
            text.size() + (static_cast<const char*>(nul) - buffer), kind));
      }
    }
    if (!regular && text.size() + read > kMaxUnsizedRead) {
      throw InvalidInput(internal::StrFormat(
          "%s: not a regular file, and more than 1 GiB came from it; give "
          "the %s file itself",
          path.c_str(), kind));
    }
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

}  // namespace

std::string ReadWholeFile(const std::string& path, const char* kind) {
  return ReadFile(path, kind, false);
}

std::string ReadTextFile(const std::string& path, const char* kind) {
  return ReadFile(path, kind, true);
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark) {
    text.remove_prefix(kByteOrderMark.size());
  }
  return text;
}

}  // namespace bellman
