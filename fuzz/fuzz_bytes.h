#ifndef BELLMAN_FUZZ_FUZZ_BYTES_H_
#define BELLMAN_FUZZ_FUZZ_BYTES_H_

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace bellman::fuzz {

// The fuzzer's input read a byte at a time; after its end, every byte is 0.
// Numbers come from a table of the values that matter to the code under test
// (magnitudes that broke it, NaN, infinities), or raw.
class FuzzBytes {
 public:
  FuzzBytes(const uint8_t* data, size_t size, std::span<const double> values)
      : data_(data), size_(size), values_(values) {}
  uint8_t Next() { return position_ < size_ ? data_[position_++] : 0; }
  // A value of the table, or (for 255) the next 8 bytes as a double, most
  // significant first.
  double Value() {
    const uint8_t index = Next();
    if (index == 255) {
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = bits << 8 | Next();
      double value;
      std::memcpy(&value, &bits, sizeof value);
      return value;
    }
    return values_[index % values_.size()];
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
  std::span<const double> values_;
};

}  // namespace bellman::fuzz

#endif  // BELLMAN_FUZZ_FUZZ_BYTES_H_
