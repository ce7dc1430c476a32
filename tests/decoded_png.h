#ifndef BELLMAN_TESTS_DECODED_PNG_H_
#define BELLMAN_TESTS_DECODED_PNG_H_

#include <cairo.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "bellman/mdp/grid_layout.h"

namespace bellman::testing {

// A PNG file's bytes decoded with cairo's own reader, to look at its pixels.
class DecodedPng {
 public:
  explicit DecodedPng(const std::string& bytes) {
    ReadState state{&bytes};
    surface_ = cairo_image_surface_create_from_png_stream(&Read, &state);
  }
  DecodedPng(const DecodedPng&) = delete;
  DecodedPng& operator=(const DecodedPng&) = delete;
  ~DecodedPng() { cairo_surface_destroy(surface_); }

  bool ok() const {
    return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS;
  }
  int width() const { return cairo_image_surface_get_width(surface_); }
  int height() const { return cairo_image_surface_get_height(surface_); }
  // The pixel that holds (x, y).
  Rgb Pixel(double x, double y) const {
    const unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    const uint32_t pixel = *reinterpret_cast<const uint32_t*>(
        data + static_cast<int>(y) * stride + static_cast<int>(x) * 4);
    return {(pixel >> 16 & 0xFF) / 255.0, (pixel >> 8 & 0xFF) / 255.0,
            (pixel & 0xFF) / 255.0};
  }

 private:
  struct ReadState {
    const std::string* bytes;
    size_t offset = 0;
  };
  static cairo_status_t Read(void* closure, unsigned char* data,
                             unsigned int length) {
    auto* state = static_cast<ReadState*>(closure);
    if (state->offset + length > state->bytes->size()) {
      return CAIRO_STATUS_READ_ERROR;
    }
    std::copy_n(state->bytes->data() + state->offset, length, data);
    state->offset += length;
    return CAIRO_STATUS_SUCCESS;
  }

  cairo_surface_t* surface_;
};

// Relative luminance of sRGB components.
inline double Luminance(Rgb c) {
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_DECODED_PNG_H_
