#include "io/idx.h"

#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace shoal {
namespace {

constexpr uint32_t kUByte = 0x08;

// The whole file, decompressed if it is a gzip stream (zlib passes plain files through as is).
std::vector<uint8_t> read_all(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr)
    throw FileError(path + ": cannot open file for reading (" + std::strerror(errno) + ")");
  std::vector<uint8_t> bytes;
  uint8_t buf[1 << 16];
  for (;;) {
    const int n = gzread(f, buf, sizeof(buf));
    if (n < 0) {
      int code = 0;
      const std::string msg = gzerror(f, &code);
      gzclose(f);
      throw FileError(path + ": cannot read: " + msg);
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buf, buf + n);
  }
  // A gzip stream cut short reads as a clean end of data; gzclose_r reports it.
  const int rc = gzclose(f);
  if (rc != Z_OK) throw FileError(path + ": corrupt or truncated gzip stream");
  return bytes;
}

uint32_t be32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

void put_be32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

// Checks the header of an IDX file of unsigned bytes with `dims` dimensions and returns the
// dimensions; the data must be exactly their product.
std::vector<uint32_t> parse_header(const std::string& path, std::span<const uint8_t> bytes,
                                   uint32_t dims, const char* what) {
  const uint32_t expected_magic = kUByte << 8 | dims;
  if (bytes.size() < 4)
    throw FileError(path + ": truncated: " + std::to_string(bytes.size()) +
                    " bytes, too short for an IDX header");
  const uint32_t magic = be32(bytes.data());
  if (magic != expected_magic)
    throw FileError(path + ": wrong magic number " + hex32(magic) + ", expected " +
                    hex32(expected_magic) + " (" + what + ")");
  const std::size_t header = 4 + 4 * std::size_t{dims};
  if (bytes.size() < header)
    throw FileError(path + ": truncated: " + std::to_string(bytes.size()) +
                    " bytes, the header alone needs " + std::to_string(header));
  // The product of the dimensions saturates: a header whose sizes overflow 64 bits must not
  // wrap around to a small number that happens to match the data.
  std::vector<uint32_t> shape(dims);
  uint64_t total = 1;
  for (uint32_t d = 0; d < dims; ++d) {
    shape[d] = be32(bytes.data() + 4 + 4 * d);
    if (__builtin_mul_overflow(total, uint64_t{shape[d]}, &total)) total = UINT64_MAX;
  }
  const uint64_t have = bytes.size() - header;
  if (have < total)
    throw FileError(path + ": truncated: the header promises " +
                    (total == UINT64_MAX ? std::string("over 2^64") : std::to_string(total)) +
                    " data bytes, the file holds " + std::to_string(have));
  if (have > total)
    throw FileError(path + ": " + std::to_string(have - total) +
                    " unexpected bytes after the data the header describes");
  return shape;
}

void write_all(const std::string& path, const std::vector<uint8_t>& bytes, bool gzip) {
  gzFile f = gzopen(path.c_str(), gzip ? "wb6" : "wbT");
  if (f == nullptr)
    throw FileError(path + ": cannot open file for writing (" + std::strerror(errno) + ")");
  const int n = gzwrite(f, bytes.data(), static_cast<unsigned>(bytes.size()));
  const int rc = gzclose(f);
  if (n != static_cast<int>(bytes.size()) || rc != Z_OK) throw FileError(path + ": write failed");
}

}  // namespace

IdxImages read_idx_images(const std::string& path) {
  return parse_idx_images(read_all(path), path);
}

std::vector<uint8_t> read_idx_labels(const std::string& path) {
  return parse_idx_labels(read_all(path), path);
}

IdxImages parse_idx_images(std::span<const uint8_t> bytes, const std::string& path) {
  const auto shape = parse_header(path, bytes, 3, "idx3-ubyte images");
  constexpr uint32_t kMax = 1u << 30;
  if (shape[0] >= kMax || shape[1] >= kMax || shape[2] >= kMax)
    throw FileError(path + ": image count or size out of range");
  IdxImages img;
  img.count = static_cast<int32_t>(shape[0]);
  img.rows = static_cast<int32_t>(shape[1]);
  img.cols = static_cast<int32_t>(shape[2]);
  img.pixels.assign(bytes.begin() + 16, bytes.end());
  return img;
}

std::vector<uint8_t> parse_idx_labels(std::span<const uint8_t> bytes, const std::string& path) {
  parse_header(path, bytes, 1, "idx1-ubyte labels");
  return {bytes.begin() + 8, bytes.end()};
}

void write_idx_images(const std::string& path, const IdxImages& images, bool gzip) {
  const auto expected = static_cast<std::size_t>(images.count) * images.rows * images.cols;
  if (images.count < 0 || images.rows < 0 || images.cols < 0 || images.pixels.size() != expected)
    throw FileError(path + ": cannot write " + std::to_string(images.count) + " images of " +
                    std::to_string(images.rows) + "x" + std::to_string(images.cols) + " from " +
                    std::to_string(images.pixels.size()) + " bytes");
  std::vector<uint8_t> out;
  out.reserve(16 + expected);
  put_be32(out, kUByte << 8 | 3);
  put_be32(out, static_cast<uint32_t>(images.count));
  put_be32(out, static_cast<uint32_t>(images.rows));
  put_be32(out, static_cast<uint32_t>(images.cols));
  out.insert(out.end(), images.pixels.begin(), images.pixels.end());
  write_all(path, out, gzip);
}

void write_idx_labels(const std::string& path, std::span<const uint8_t> labels, bool gzip) {
  std::vector<uint8_t> out;
  out.reserve(8 + labels.size());
  put_be32(out, kUByte << 8 | 1);
  put_be32(out, static_cast<uint32_t>(labels.size()));
  out.insert(out.end(), labels.begin(), labels.end());
  write_all(path, out, gzip);
}

}  // namespace shoal
