// libFuzzer target: checkpoint loading (learners/nn/checkpoint). The first byte picks the mode:
// even, the rest is a whole file; odd, the rest is a body that the target wraps in a valid
// magic, version, size and CRC-32, so that the fuzzer gets past the CRC into the body parser.
// Any bytes must either throw FileError or give a checkpoint that serialises to bytes which
// parse back to the same metadata and tensors.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "core/error.h"
#include "fuzz_util.h"
#include "learners/nn/checkpoint.h"

namespace {

template <class T>
void put(std::vector<std::byte>& out, T v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

// "SHOALCKP" | u32 version | u64 body size | body | u32 crc32 of everything before it.
std::vector<std::byte> wrap(std::span<const std::byte> body) {
  std::vector<std::byte> out;
  for (char c : std::string_view("SHOALCKP")) out.push_back(static_cast<std::byte>(c));
  put<std::uint32_t>(out, shoal::nn::kCheckpointVersion);
  put<std::uint64_t>(out, body.size());
  out.insert(out.end(), body.begin(), body.end());
  const auto crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(out.data()),
                         static_cast<uInt>(out.size()));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(crc));
  return out;
}

bool same(const shoal::nn::Checkpoint& a, const shoal::nn::Checkpoint& b) {
  if (a.meta.dump() != b.meta.dump() || a.tensors.size() != b.tensors.size()) return false;
  for (std::size_t k = 0; k < a.tensors.size(); ++k) {
    const auto &x = a.tensors[k], &y = b.tensors[k];
    if (x.name != y.name || x.rows != y.rows || x.cols != y.cols || x.data.size() != y.data.size())
      return false;
    if (!x.data.empty() && std::memcmp(x.data.data(), y.data.data(), x.data.size() * 4) != 0)
      return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace shoal;
  if (size < 1) return 0;
  const std::span<const std::byte> rest(reinterpret_cast<const std::byte*>(data + 1), size - 1);
  std::vector<std::byte> file;
  if (data[0] & 1)
    file = wrap(rest);
  else
    file.assign(rest.begin(), rest.end());
  nn::Checkpoint ckpt;
  try {
    ckpt = nn::parse_checkpoint(file, "fuzz");
  } catch (const FileError&) {
    return 0;
  }
  for (const auto& t : ckpt.tensors) {
    SHOAL_FUZZ_CHECK(t.rows >= 0 && t.cols >= 0);
    SHOAL_FUZZ_CHECK(static_cast<unsigned __int128>(t.rows) * t.cols == t.data.size());
  }
  const auto again = nn::parse_checkpoint(nn::serialize_checkpoint(ckpt), "round trip");
  SHOAL_FUZZ_CHECK(same(ckpt, again));
  return 0;
}
