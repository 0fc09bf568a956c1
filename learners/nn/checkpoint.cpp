#include "learners/nn/checkpoint.h"

#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"

namespace shoal::nn {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'O', 'A', 'L', 'C', 'K', 'P'};
// A name or metadata block larger than this is a corrupted length, not data.
constexpr std::uint64_t kMaxText = 1u << 24;

template <typename T>
void put(std::vector<std::byte>& out, T value) {
  const auto* p = reinterpret_cast<const std::byte*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

void put_bytes(std::vector<std::byte>& out, const void* data, std::size_t n) {
  const auto* p = static_cast<const std::byte*>(data);
  out.insert(out.end(), p, p + n);
}

std::uint32_t crc_of(std::span<const std::byte> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large buffers in pieces.
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + done), static_cast<uInt>(n));
    done += n;
  }
  return static_cast<std::uint32_t>(crc);
}

// Reads little fields from the checked byte range, failing with the source name and offset.
class Reader {
 public:
  Reader(std::span<const std::byte> bytes, const std::string& source)
      : bytes_(bytes), source_(source) {}

  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  std::string text(std::uint64_t n, const char* what) {
    if (n > kMaxText) fail(std::string(what) + " length " + std::to_string(n) + " is too large");
    need(n, what);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }

  void floats(std::vector<float>& out, std::uint64_t n, const char* what) {
    if (n > (bytes_.size() - pos_) / sizeof(float)) {
      fail(std::string(what) + " needs " + std::to_string(n) + " floats but only " +
           std::to_string((bytes_.size() - pos_) / sizeof(float)) + " remain");
    }
    out.resize(n);
    // An empty vector's data() may be null, and memcpy from or to null is UB even for 0 bytes.
    if (n > 0) std::memcpy(out.data(), bytes_.data() + pos_, n * sizeof(float));
    pos_ += n * sizeof(float);
  }

  std::size_t pos() const { return pos_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(source_ + ": checkpoint " + what + " (at byte " + std::to_string(pos_) + ")");
  }

 private:
  void need(std::uint64_t n, const char* what) const {
    if (n > bytes_.size() - pos_) {
      fail(std::string("is truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(bytes_.size() - pos_) + " remain");
    }
  }

  std::span<const std::byte> bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

std::string shape_text(std::int64_t rows, std::int64_t cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

}  // namespace

const CheckpointTensor* Checkpoint::find(const std::string& name) const {
  for (const CheckpointTensor& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

void add_parameters(Checkpoint& ckpt, const std::string& prefix, const ParamLayout& layout,
                    std::span<const float> params) {
  if (static_cast<std::int64_t>(params.size()) != layout.size()) {
    throw InvalidArgument("add_parameters: " + std::to_string(params.size()) +
                          " values for a layout of " + std::to_string(layout.size()));
  }
  for (const TensorInfo& t : layout.tensors()) {
    const float* p = params.data() + t.offset;
    ckpt.tensors.push_back({prefix + t.name, t.rows, t.cols, std::vector<float>(p, p + t.size())});
  }
}

void add_array(Checkpoint& ckpt, const std::string& name, std::span<const float> values) {
  ckpt.tensors.push_back({name, static_cast<std::int64_t>(values.size()), 1,
                          std::vector<float>(values.begin(), values.end())});
}

void read_parameters(const Checkpoint& ckpt, const std::string& prefix, const ParamLayout& layout,
                     std::span<float> params, const std::string& source) {
  if (static_cast<std::int64_t>(params.size()) != layout.size()) {
    throw InvalidArgument("read_parameters: " + std::to_string(params.size()) +
                          " values for a layout of " + std::to_string(layout.size()));
  }
  // Check every tensor before writing any, so a mismatched file changes nothing.
  std::vector<const CheckpointTensor*> found;
  for (const TensorInfo& t : layout.tensors()) {
    const CheckpointTensor* c = ckpt.find(prefix + t.name);
    if (c == nullptr)
      throw FileError(source + ": checkpoint has no tensor '" + prefix + t.name + "'");
    if (c->rows != t.rows || c->cols != t.cols) {
      throw FileError(source + ": checkpoint tensor '" + c->name + "' is " +
                      shape_text(c->rows, c->cols) + ", the model expects " +
                      shape_text(t.rows, t.cols));
    }
    found.push_back(c);
  }
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (found[k]->data.empty()) continue;  // memcpy with a null data() is UB even for 0 bytes
    std::memcpy(params.data() + layout.tensors()[k].offset, found[k]->data.data(),
                found[k]->data.size() * sizeof(float));
  }
}

void read_array(const Checkpoint& ckpt, const std::string& name, std::span<float> values,
                const std::string& source) {
  const CheckpointTensor* c = ckpt.find(name);
  if (c == nullptr) throw FileError(source + ": checkpoint has no tensor '" + name + "'");
  if (c->data.size() != values.size()) {
    throw FileError(source + ": checkpoint tensor '" + name + "' has " +
                    std::to_string(c->data.size()) + " values, expected " +
                    std::to_string(values.size()));
  }
  if (!values.empty()) std::memcpy(values.data(), c->data.data(), values.size() * sizeof(float));
}

void add_bytes(Checkpoint& ckpt, const std::string& name, std::span<const std::byte> bytes) {
  std::vector<float> words((bytes.size() + sizeof(float) - 1) / sizeof(float), 0.0f);
  if (!bytes.empty()) std::memcpy(words.data(), bytes.data(), bytes.size());
  ckpt.tensors.push_back({name, static_cast<std::int64_t>(words.size()), 1, std::move(words)});
  ckpt.meta["byte_sizes"][name] = bytes.size();
}

bool has_bytes(const Checkpoint& ckpt, const std::string& name) {
  return ckpt.meta.contains("byte_sizes") && ckpt.meta["byte_sizes"].contains(name) &&
         ckpt.find(name) != nullptr;
}

std::vector<std::byte> read_bytes(const Checkpoint& ckpt, const std::string& name,
                                  const std::string& source) {
  if (!has_bytes(ckpt, name))
    throw FileError(source + ": checkpoint has no byte array '" + name + "'");
  const auto size = ckpt.meta["byte_sizes"][name].get<std::uint64_t>();
  const CheckpointTensor* c = ckpt.find(name);
  if (c->data.size() != (size + sizeof(float) - 1) / sizeof(float))
    throw FileError(source + ": checkpoint byte array '" + name + "' of " + std::to_string(size) +
                    " bytes is stored in " + std::to_string(c->data.size()) + " words");
  std::vector<std::byte> bytes(size);
  if (size > 0) std::memcpy(bytes.data(), c->data.data(), size);
  return bytes;
}

std::vector<std::byte> serialize_checkpoint(const Checkpoint& ckpt) {
  std::vector<std::byte> body;
  const std::string meta = ckpt.meta.dump();
  put<std::uint32_t>(body, static_cast<std::uint32_t>(meta.size()));
  put_bytes(body, meta.data(), meta.size());
  put<std::uint32_t>(body, static_cast<std::uint32_t>(ckpt.tensors.size()));
  for (const CheckpointTensor& t : ckpt.tensors) {
    put<std::uint32_t>(body, static_cast<std::uint32_t>(t.name.size()));
    put_bytes(body, t.name.data(), t.name.size());
    put<std::int64_t>(body, t.rows);
    put<std::int64_t>(body, t.cols);
    put_bytes(body, t.data.data(), t.data.size() * sizeof(float));
  }
  std::vector<std::byte> out;
  put_bytes(out, kMagic, sizeof(kMagic));
  put<std::uint32_t>(out, kCheckpointVersion);
  put<std::uint64_t>(out, body.size());
  out.insert(out.end(), body.begin(), body.end());
  put<std::uint32_t>(out, crc_of(out));
  return out;
}

Checkpoint parse_checkpoint(std::span<const std::byte> bytes, const std::string& source) {
  Reader r(bytes, source);
  // Header, then the checksum over everything but its own 4 bytes, before reading the body.
  const std::string magic = r.text(sizeof(kMagic), "magic");
  if (std::memcmp(magic.data(), kMagic, sizeof(kMagic)) != 0) {
    r.fail("does not start with SHOALCKP (not a shoal checkpoint)");
  }
  const auto version = r.get<std::uint32_t>("version");
  if (version != kCheckpointVersion) {
    r.fail("version " + std::to_string(version) + ", this build reads version " +
           std::to_string(kCheckpointVersion));
  }
  const auto body_size = r.get<std::uint64_t>("body size");
  const std::size_t header = r.pos();
  if (body_size > bytes.size() - header || bytes.size() - header - body_size != 4) {
    r.fail("body size " + std::to_string(body_size) + " does not match the file size " +
           std::to_string(bytes.size()) + " (truncated or trailing bytes)");
  }
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + header + body_size, 4);
  if (crc_of(bytes.first(header + body_size)) != stored_crc) {
    r.fail("checksum mismatch: the file is corrupted");
  }

  Checkpoint ckpt;
  Reader body(bytes.subspan(header, body_size), source);
  const std::string meta = body.text(body.get<std::uint32_t>("meta length"), "meta");
  ckpt.meta = nlohmann::json::parse(meta, nullptr, /*allow_exceptions=*/false);
  if (ckpt.meta.is_discarded()) body.fail("metadata is not valid JSON");
  const auto count = body.get<std::uint32_t>("tensor count");
  for (std::uint32_t k = 0; k < count; ++k) {
    CheckpointTensor t;
    t.name = body.text(body.get<std::uint32_t>("name length"), "tensor name");
    t.rows = body.get<std::int64_t>("rows");
    t.cols = body.get<std::int64_t>("cols");
    if (t.rows < 0 || t.cols < 0 || (t.cols > 0 && t.rows > INT64_MAX / t.cols)) {
      body.fail("tensor '" + t.name + "' has shape " + shape_text(t.rows, t.cols));
    }
    body.floats(t.data, static_cast<std::uint64_t>(t.rows * t.cols), "tensor data");
    ckpt.tensors.push_back(std::move(t));
  }
  if (body.pos() != body_size) body.fail("has unread bytes after the last tensor");
  return ckpt;
}

void save_checkpoint(const std::string& path, const Checkpoint& ckpt) {
  const std::vector<std::byte> bytes = serialize_checkpoint(ckpt);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(tmp + ": cannot open for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw FileError(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw FileError(path + ": cannot replace with " + tmp + ": " + ec.message());
}

Checkpoint load_checkpoint(const std::string& path) {
  // A folder opens as a stream on Linux and fails only on the first read.
  if (std::filesystem::is_directory(path))
    throw FileError(path + ": is a directory; expected a checkpoint file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open checkpoint");
  std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_checkpoint(
      std::span<const std::byte>(reinterpret_cast<const std::byte*>(data.data()), data.size()),
      path);
}

}  // namespace shoal::nn
