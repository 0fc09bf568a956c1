// BatchEnv::save_state / load_state: the batch as a versioned blob.
//
// Layout (native byte order; a blob is for the machine kind that wrote it, like a core file):
//   "SHOALENV" | u32 version | str env id | str config (the spec's JSON) | i64 num_envs |
//   u8 autoreset mode | u8 was reset | u32 column count | per column: str name, u64 bytes, bytes
// where str is a u32 length and its bytes. The columns are the runner's (prefix "runner."), the
// SameStep final rows ("final.") and the env's own ("env."), each in a fixed order.
// Nothing is written until the whole blob has been read and checked against this batch.

#include <cstring>
#include <string_view>

#include "batch_envs/batch_env.h"
#include "core/error.h"

namespace shoal {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'O', 'A', 'L', 'E', 'N', 'V'};
constexpr uint32_t kStateVersion = 1;

class Writer {
 public:
  template <class T>
  void pod(T v) {
    bytes(&v, sizeof v);
  }
  void str(std::string_view s) {
    pod(static_cast<uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    out.insert(out.end(), b, b + n);
  }
  std::vector<std::byte> out;
};

// Reads the blob front to back; running off its end is an error naming what was being read.
class Reader {
 public:
  Reader(std::span<const std::byte> blob, const std::string& id) : blob_(blob), id_(id) {}
  std::span<const std::byte> take(std::size_t n, const char* what) {
    if (n > blob_.size() - pos_)
      throw InvalidArgument(id_ + ": batch state ends inside " + what + " (" +
                            std::to_string(blob_.size()) + " bytes)");
    const auto s = blob_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  T pod(const char* what) {
    T v;
    std::memcpy(&v, take(sizeof v, what).data(), sizeof v);
    return v;
  }
  std::string str(const char* what) {
    const auto n = pod<uint32_t>(what);
    const auto s = take(n, what);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  bool done() const { return pos_ == blob_.size(); }

 private:
  std::span<const std::byte> blob_;
  std::size_t pos_ = 0;
  const std::string& id_;
};

}  // namespace

// Every column of the batch in blob order, the runner's first.
void BatchEnv::visit_all_columns(const StateColumnVisitor& visit) {
#define SHOAL_EPISODE_VISIT(type, name) \
  visit("runner." #name, std::as_writable_bytes(columns_.name.span()));
  SHOAL_EPISODE_COLUMNS(SHOAL_EPISODE_VISIT)
#undef SHOAL_EPISODE_VISIT
  if (mode_ == AutoresetMode::SameStep) {
    visit("final.observation", final_obs_.span());
    visit("final.info", std::as_writable_bytes(final_info_.span()));
  }
  visit_state_columns(
      [&](const std::string& name, std::span<std::byte> bytes) { visit("env." + name, bytes); });
}

std::vector<std::byte> BatchEnv::save_state() const {
  Writer w;
  w.bytes(kMagic, sizeof kMagic);
  w.pod(kStateVersion);
  w.str(spec_.id);
  w.str(spec_.config.dump());
  w.pod(num_envs_);
  w.pod(static_cast<uint8_t>(mode_));
  w.pod(static_cast<uint8_t>(was_reset_));
  std::vector<std::pair<std::string, std::span<std::byte>>> columns;
  // Visiting only reads here; the visitor is shared with load_state, which writes.
  const_cast<BatchEnv*>(this)->visit_all_columns(
      [&](const std::string& name, std::span<std::byte> bytes) {
        columns.emplace_back(name, bytes);
      });
  w.pod(static_cast<uint32_t>(columns.size()));
  for (const auto& [name, bytes] : columns) {
    w.str(name);
    w.pod(static_cast<uint64_t>(bytes.size()));
    w.bytes(bytes.data(), bytes.size());
  }
  return std::move(w.out);
}

// What load_state copies: every column's destination and its bytes in the blob.
struct BatchEnv::StateCopy {
  std::vector<std::pair<std::span<std::byte>, std::span<const std::byte>>> columns;
  bool was_reset = false;
};

BatchEnv::StateCopy BatchEnv::plan_load(std::span<const std::byte> blob) const {
  const std::string& id = spec_.id;
  Reader r(blob, id);
  const auto magic = r.take(sizeof kMagic, "the header");
  if (std::memcmp(magic.data(), kMagic, sizeof kMagic) != 0)
    throw InvalidArgument(id + ": not a shoal batch state (no \"SHOALENV\" header)");
  const auto version = r.pod<uint32_t>("the header");
  if (version != kStateVersion)
    throw InvalidArgument(id + ": batch state of format version " + std::to_string(version) +
                          ", expected " + std::to_string(kStateVersion));
  const std::string blob_id = r.str("the env id");
  if (blob_id != id)
    throw InvalidArgument(id + ": batch state of env '" + blob_id + "', expected '" + id + "'");
  const std::string config = r.str("the config");
  if (config != spec_.config.dump())
    throw InvalidArgument(id + ": batch state of config " + config + ", expected this batch's " +
                          spec_.config.dump());
  const auto n = r.pod<int64_t>("the batch size");
  if (n != num_envs_)
    throw InvalidArgument(id + ": batch state of " + std::to_string(n) +
                          " envs, expected num_envs = " + std::to_string(num_envs_));
  const auto mode = r.pod<uint8_t>("the autoreset mode");
  if (mode != static_cast<uint8_t>(mode_))
    throw InvalidArgument(id + ": batch state of autoreset mode " +
                          autoreset_name(static_cast<AutoresetMode>(mode)) + ", expected " +
                          autoreset_name(mode_));
  StateCopy plan;
  plan.was_reset = r.pod<uint8_t>("the header") != 0;
  const auto count = r.pod<uint32_t>("the column count");
  uint32_t k = 0;
  // The visitor hands out writable spans; planning only records them.
  const_cast<BatchEnv*>(this)->visit_all_columns([&](const std::string& name,
                                                     std::span<std::byte> bytes) {
    if (k++ >= count)
      throw InvalidArgument(id + ": batch state has " + std::to_string(count) +
                            " columns, this batch more (the first missing is '" + name + "')");
    const std::string got = r.str("a column name");
    if (got != name)
      throw InvalidArgument(id + ": batch state column " + std::to_string(k - 1) + " is '" + got +
                            "', expected '" + name + "'");
    const auto size = r.pod<uint64_t>("a column size");
    if (size != bytes.size())
      throw InvalidArgument(id + ": batch state column '" + name + "' has " + std::to_string(size) +
                            " bytes, expected " + std::to_string(bytes.size()));
    plan.columns.emplace_back(bytes, r.take(bytes.size(), name.c_str()));
  });
  if (k != count || !r.done())
    throw InvalidArgument(id + ": batch state has " + std::to_string(count) +
                          " columns (or bytes after them), expected " + std::to_string(k));
  return plan;
}

void BatchEnv::check_state(std::span<const std::byte> blob) const { plan_load(blob); }

void BatchEnv::load_state(std::span<const std::byte> blob) {
  const StateCopy plan = plan_load(blob);
  for (const auto& [to, from] : plan.columns)
    if (!from.empty()) std::memcpy(to.data(), from.data(), from.size());
  was_reset_ = plan.was_reset;
  after_load_state();
}

}  // namespace shoal
