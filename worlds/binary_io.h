#ifndef BELLMAN_WORLDS_BINARY_IO_H_
#define BELLMAN_WORLDS_BINARY_IO_H_

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

namespace bellman {

// Where a writer puts its bytes, piece by piece, so that a large file never
// needs to be held whole in memory (tools/process/atomic_file.h takes one).
using ByteSink = std::function<void(std::string_view)>;

namespace internal {

// The bytes of a binary model file, read at any offset: a file read with
// pread, so that a reader of a few rows touches only those, or bytes in
// memory (tests and the fuzz targets). `Size()` is known before anything is
// read, which is what lets the readers check a header's sizes against the
// file before they allocate.
class ByteSource {
 public:
  // Opens `path`; InvalidInput "PATH: cannot open KIND file: REASON" as
  // ReadWholeFile says it. Something that is not a regular file (a pipe) is
  // read whole into memory.
  static ByteSource File(const std::string& path, const char* kind = "MDP");
  static ByteSource Memory(std::string_view bytes, std::string name);
  ~ByteSource();
  ByteSource(ByteSource&& other) noexcept;
  ByteSource(const ByteSource&) = delete;
  ByteSource& operator=(const ByteSource&) = delete;
  ByteSource& operator=(ByteSource&&) = delete;

  const std::string& name() const { return name_; }
  uint64_t Size() const { return size_; }
  // Copies bytes [offset, offset + count), which the caller has checked lie
  // inside the file, into `destination`. Throws InvalidInput on a read error
  // (and on a file that shrank since it was opened).
  void Read(uint64_t offset, void* destination, size_t count) const;

 private:
  ByteSource() = default;
  std::string name_;
  int fd_ = -1;
  std::string owned_;       // a pipe's bytes
  std::string_view bytes_;  // when not read from fd_
  uint64_t size_ = 0;
};

// `values` converted in place between the host's byte order and `order`.
template <typename T>
void SwapToOrder(std::span<T> values, std::endian order) {
  static_assert(std::is_trivially_copyable_v<T>);
  if constexpr (sizeof(T) > 1) {
    if (order == std::endian::native) return;
    for (T& value : values) {
      unsigned char bytes[sizeof(T)];
      std::memcpy(bytes, &value, sizeof(T));
      for (size_t i = 0; i < sizeof(T) / 2; ++i) {
        std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
      }
      std::memcpy(&value, bytes, sizeof(T));
    }
  }
}

// Reads `count` values of type T at `offset` in byte order `order`.
template <typename T>
void ReadValues(const ByteSource& source, uint64_t offset, std::endian order,
                T* values, size_t count) {
  source.Read(offset, values, count * sizeof(T));
  SwapToOrder(std::span<T>(values, count), order);
}

// Gathers small writes into pieces of about 1 MB for a ByteSink, converting
// numbers to the file's byte order on the way.
class ChunkedWriter {
 public:
  ChunkedWriter(const ByteSink& sink, std::endian order)
      : sink_(sink), order_(order) {}
  ~ChunkedWriter() = default;
  ChunkedWriter(const ChunkedWriter&) = delete;
  ChunkedWriter& operator=(const ChunkedWriter&) = delete;

  template <typename T>
  void Put(T value) {
    PutArray(std::span<const T>(&value, 1));
  }
  template <typename T>
  void PutArray(std::span<const T> values) {
    for (size_t done = 0; done < values.size();) {
      const size_t room =
          buffer_.size() >= kPiece ? 0 : (kPiece - buffer_.size()) / sizeof(T);
      if (room == 0) {
        Flush();
        continue;
      }
      const size_t count = std::min(room, values.size() - done);
      const size_t at = buffer_.size();
      buffer_.resize(at + count * sizeof(T));
      if (order_ == std::endian::native) {
        std::memcpy(buffer_.data() + at, values.data() + done,
                    count * sizeof(T));
      } else {
        // One value at a time: the buffer's bytes need not be aligned for T.
        for (size_t i = 0; i < count; ++i) {
          T value = values[done + i];
          SwapToOrder(std::span<T>(&value, 1), order_);
          std::memcpy(buffer_.data() + at + i * sizeof(T), &value, sizeof(T));
        }
      }
      done += count;
    }
  }
  void PutBytes(std::string_view bytes) {
    PutArray(std::span<const char>(bytes.data(), bytes.size()));
  }
  // Zero bytes up to the next multiple of 8 of everything written so far.
  void PadTo8();
  // Hands what is gathered to the sink; needed once at the end.
  void Flush();

 private:
  static constexpr size_t kPiece = size_t{1} << 20;
  const ByteSink& sink_;
  std::endian order_;
  std::string buffer_;
  uint64_t flushed_ = 0;
};

}  // namespace internal
}  // namespace bellman

#endif  // BELLMAN_WORLDS_BINARY_IO_H_
