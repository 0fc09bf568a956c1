#pragma once
// PNG output through libpng: 8-bit grayscale or RGB images, rows top to bottom.

#include <cstdint>
#include <string>
#include <vector>

namespace shoal {

// An 8-bit image; channels is 1 (gray) or 3 (RGB); pixels are (height x width x channels).
struct Image {
  int32_t width = 0, height = 0, channels = 1;
  std::vector<uint8_t> pixels;

  Image() = default;
  Image(int32_t w, int32_t h, int32_t c, uint8_t fill = 0)
      : width(w), height(h), channels(c), pixels(static_cast<std::size_t>(w) * h * c, fill) {}
  uint8_t* at(int32_t x, int32_t y) {
    return pixels.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
  const uint8_t* at(int32_t x, int32_t y) const {
    return pixels.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
};

// Writes img to path; FileError naming the path on failure (bad dimensions, unwritable file).
void write_png(const std::string& path, const Image& img);

// Reads an 8-bit gray or RGB PNG (palette and 16-bit files are converted); FileError naming the
// path when the file is missing or not a PNG.
Image read_png(const std::string& path);

}  // namespace shoal
