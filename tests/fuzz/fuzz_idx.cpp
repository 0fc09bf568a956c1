// libFuzzer target: the IDX reader (io/idx) on bytes in memory. The first byte picks images or
// labels. Any bytes must either give a result that agrees with its header or throw FileError.
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/error.h"
#include "fuzz_util.h"
#include "io/idx.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace shoal;
  if (size < 1) return 0;
  const std::span<const uint8_t> bytes(data + 1, size - 1);
  try {
    if (data[0] & 1) {
      const auto labels = parse_idx_labels(bytes, "fuzz");
      SHOAL_FUZZ_CHECK(labels.size() + 8 == bytes.size());
    } else {
      const auto img = parse_idx_images(bytes, "fuzz");
      SHOAL_FUZZ_CHECK(img.count >= 0 && img.rows >= 0 && img.cols >= 0);
      // The pixels are exactly count x rows x cols, computed without overflow.
      const unsigned __int128 expected =
          static_cast<unsigned __int128>(img.count) * img.rows * img.cols;
      SHOAL_FUZZ_CHECK(expected == img.pixels.size());
      SHOAL_FUZZ_CHECK(img.pixels.size() + 16 == bytes.size());
    }
  } catch (const FileError&) {
  }
  return 0;
}
