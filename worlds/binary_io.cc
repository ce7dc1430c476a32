#include "bellman/worlds/binary_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::internal {

ByteSource ByteSource::File(const std::string& path, const char* kind) {
  ByteSource source;
  source.name_ = path;
  int fd;
  do {
    fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    throw InvalidInput(internal::StrFormat("%s: cannot open %s file: %s",
                                           path.c_str(), kind,
                                           std::strerror(errno)));
  }
  struct stat status;
  if (fstat(fd, &status) != 0 || S_ISDIR(status.st_mode)) {
    const int error = S_ISDIR(status.st_mode) ? EISDIR : errno;
    close(fd);
    throw InvalidInput(internal::StrFormat("%s: cannot read %s file: %s",
                                           path.c_str(), kind,
                                           std::strerror(error)));
  }
  if (!S_ISREG(status.st_mode)) {
    // A pipe has no size to check a header against until it is read.
    close(fd);
    source.owned_ = ReadWholeFile(path, kind);
    source.bytes_ = source.owned_;
    source.size_ = source.owned_.size();
    return source;
  }
  source.fd_ = fd;
  source.size_ = static_cast<uint64_t>(status.st_size);
  return source;
}

ByteSource ByteSource::Memory(std::string_view bytes, std::string name) {
  ByteSource source;
  source.name_ = std::move(name);
  source.bytes_ = bytes;
  source.size_ = bytes.size();
  return source;
}

ByteSource::~ByteSource() {
  if (fd_ >= 0) close(fd_);
}

ByteSource::ByteSource(ByteSource&& other) noexcept
    : name_(std::move(other.name_)),
      fd_(other.fd_),
      owned_(std::move(other.owned_)),
      bytes_(other.bytes_),
      size_(other.size_) {
  other.fd_ = -1;
  // A moved std::string may keep its bytes in place (short strings), so the
  // view is pointed at this object's copy.
  if (!owned_.empty()) bytes_ = owned_;
}

void ByteSource::Read(uint64_t offset, void* destination, size_t count) const {
  if (count == 0) return;  // an empty range's destination may be null
  if (fd_ < 0) {
    std::memcpy(destination, bytes_.data() + offset, count);
    return;
  }
  char* out = static_cast<char*>(destination);
  size_t done = 0;
  while (done < count) {
    const ssize_t n =
        pread(fd_, out + done, count - done, static_cast<off_t>(offset + done));
    if (n > 0) {
      done += static_cast<size_t>(n);
    } else if (n == 0) {
      throw InvalidInput(internal::StrFormat(
          "%s: cannot read MDP file: it ended at byte %llu, but had %llu "
          "bytes when it was opened (was it changed meanwhile?)",
          name_.c_str(), static_cast<unsigned long long>(offset + done),
          static_cast<unsigned long long>(size_)));
    } else if (errno != EINTR) {
      throw InvalidInput(internal::StrFormat(
          "%s: cannot read MDP file: %s", name_.c_str(), std::strerror(errno)));
    }
  }
}

void ChunkedWriter::PadTo8() {
  const uint64_t written = flushed_ + buffer_.size();
  buffer_.append(static_cast<size_t>((8 - written % 8) % 8), '\0');
}

void ChunkedWriter::Flush() {
  if (buffer_.empty()) return;
  sink_(buffer_);
  flushed_ += buffer_.size();
  buffer_.clear();
}

}  // namespace bellman::internal
