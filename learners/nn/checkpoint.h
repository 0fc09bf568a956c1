#pragma once
// Checkpoints: named float tensors plus a JSON metadata block, in a versioned binary file with a
// CRC-32 over its contents.
//
// File layout (little-endian): "SHOALCKP" | u32 version (1) | u64 body size | body | u32 crc32
// of everything before it. Body: u32 meta length, meta JSON text, u32 tensor count, then per
// tensor: u32 name length, name, i64 rows, i64 cols, rows*cols f32.
// A truncated, corrupted, wrong-version or mismatched file is a FileError naming the file and
// what was wrong; sizes are checked against the bytes present before anything is allocated.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "learners/nn/tensor.h"

namespace shoal::nn {

struct CheckpointTensor {
  std::string name;
  std::int64_t rows = 0;
  std::int64_t cols = 0;
  std::vector<float> data;
};

struct Checkpoint {
  nlohmann::json meta = nlohmann::json::object();
  std::vector<CheckpointTensor> tensors;
  // The tensor of this name, or null.
  const CheckpointTensor* find(const std::string& name) const;
};

inline constexpr std::uint32_t kCheckpointVersion = 1;

// Appends every tensor of `layout` from `params`, named "<prefix><tensor name>".
void add_parameters(Checkpoint& ckpt, const std::string& prefix, const ParamLayout& layout,
                    std::span<const float> params);
// Appends a flat array (e.g. an optimizer's moments) as one (size x 1) tensor.
void add_array(Checkpoint& ckpt, const std::string& name, std::span<const float> values);
// Fills `params` from the tensors "<prefix><name>" of `layout`. A missing tensor or a shape
// mismatch is a FileError naming `source`, the tensor and both shapes; `params` is only written
// after every tensor has been checked.
void read_parameters(const Checkpoint& ckpt, const std::string& prefix, const ParamLayout& layout,
                     std::span<float> params, const std::string& source);
// Copies the (size x 1) tensor `name` into `values` (FileError when missing or of another size).
void read_array(const Checkpoint& ckpt, const std::string& name, std::span<float> values,
                const std::string& source);

// A byte string (e.g. a batch env's saved state) carried bit for bit as a tensor of
// ceil(size / 4) float words, with its exact size in meta["byte_sizes"][name].
void add_bytes(Checkpoint& ckpt, const std::string& name, std::span<const std::byte> bytes);
bool has_bytes(const Checkpoint& ckpt, const std::string& name);
// The bytes add_bytes stored (FileError naming `source` when missing or inconsistent).
std::vector<std::byte> read_bytes(const Checkpoint& ckpt, const std::string& name,
                                  const std::string& source);

std::vector<std::byte> serialize_checkpoint(const Checkpoint& ckpt);
// Parses bytes produced by serialize_checkpoint; `source` names them in errors.
Checkpoint parse_checkpoint(std::span<const std::byte> bytes, const std::string& source);
// Writes to "<path>.tmp" then renames, so a crash never leaves a half-written checkpoint.
void save_checkpoint(const std::string& path, const Checkpoint& ckpt);
Checkpoint load_checkpoint(const std::string& path);

}  // namespace shoal::nn
