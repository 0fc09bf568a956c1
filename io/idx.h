#pragma once
// The IDX format of the MNIST files (`*-images-idx3-ubyte`, `*-labels-idx1-ubyte`): a big-endian
// header (magic 0x0000TTDD: type TT = 0x08 for unsigned bytes, DD dimensions, then one uint32 per
// dimension) followed by the raw bytes. Files may be gzipped; the reader detects that itself.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace shoal {

// A stack of 8-bit images: pixels are (count x rows x cols), rows top to bottom.
struct IdxImages {
  int32_t count = 0, rows = 0, cols = 0;
  std::vector<uint8_t> pixels;
};

// Reads an idx3-ubyte image file (plain or gzip). FileError naming the path on a missing file, a
// corrupt gzip stream, a wrong magic number, or a size that disagrees with the header (truncated
// data or trailing bytes).
IdxImages read_idx_images(const std::string& path);

// Reads an idx1-ubyte label file (plain or gzip), with the same errors as read_idx_images.
std::vector<uint8_t> read_idx_labels(const std::string& path);

// The same checks on bytes already in memory (not compressed); `source` names them in errors.
// The file readers above decompress and then call these.
IdxImages parse_idx_images(std::span<const uint8_t> bytes, const std::string& source);
std::vector<uint8_t> parse_idx_labels(std::span<const uint8_t> bytes, const std::string& source);

// Writers (used by the MNIST converter and by tests to make fixtures). gzip = true writes a
// gzip stream. FileError naming the path when the file cannot be written or the image stack is
// inconsistent.
void write_idx_images(const std::string& path, const IdxImages& images, bool gzip = false);
void write_idx_labels(const std::string& path, std::span<const uint8_t> labels, bool gzip = false);

}  // namespace shoal
