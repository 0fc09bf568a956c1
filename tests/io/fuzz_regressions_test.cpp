// Inputs that the parser fuzzers (tests/fuzz, docs/fuzzing.md) or their review found to be
// mishandled, kept as regression tests: each must now give a clear FileError. The same bytes
// are in tests/fuzz/regressions/<target>/ for the fuzzers' replay.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/error.h"
#include "io/idx.h"
#include "learners/nn/checkpoint.h"
#include "test_util.h"

namespace shoal {
namespace {

using shoal::testing::error_message;

std::vector<uint8_t> be32s(std::initializer_list<uint32_t> words) {
  std::vector<uint8_t> out;
  for (uint32_t w : words)
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(w >> s));
  return out;
}

// 2^29 x 2^29 x 64 = 2^64 wrapped to 0 in the old size check, so a bare header was accepted
// as 2^29 images with no pixels behind them.
TEST(FuzzRegressions, IdxHeaderWhoseSizesOverflowIsTruncated) {
  const auto bytes = be32s({0x803, 1u << 29, 1u << 29, 64});
  const auto msg = error_message<FileError>([&] { parse_idx_images(bytes, "wrap.idx3"); });
  EXPECT_NE(msg.find("wrap.idx3: truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("over 2^64"), std::string::npos) << msg;
}

// What fuzz_idx found in under a minute on the old code (tests/fuzz/regressions/fuzz_idx/
// crash-775ba2ca...): 0x00eb0000 x 0x03000000 x 0x03000000 images is 0xeb x 9 x 2^64, also 0 mod
// 2^64, and every size is under the 2^30 per-dimension limit.
TEST(FuzzRegressions, IdxFuzzerFoundWrappingHeader) {
  const auto bytes = be32s({0x803, 0x00eb0000, 0x03000000, 0x03000000});
  const auto msg = error_message<FileError>([&] { parse_idx_images(bytes, "crash.idx3"); });
  EXPECT_NE(msg.find("crash.idx3: truncated: the header promises over 2^64 data bytes"),
            std::string::npos)
      << msg;
}

// The in-memory entry points check what the file readers check.
TEST(FuzzRegressions, IdxInMemoryParsersCheckTheHeader) {
  auto good = be32s({0x803, 2, 1, 3});
  for (int k = 0; k < 6; ++k) good.push_back(static_cast<uint8_t>(k));
  const auto img = parse_idx_images(good, "mem");
  EXPECT_EQ(img.count, 2);
  EXPECT_EQ(img.pixels.size(), 6u);
  good.pop_back();
  EXPECT_NE(error_message<FileError>([&] { parse_idx_images(good, "mem"); }).find("truncated"),
            std::string::npos);
  const auto labels = be32s({0x801, 0});
  EXPECT_TRUE(parse_idx_labels(labels, "mem").empty());
  EXPECT_NE(error_message<FileError>([&] { parse_idx_labels(good, "mem"); }).find("magic"),
            std::string::npos);
}

// fuzz_checkpoint's first input (tests/fuzz/regressions/fuzz_checkpoint/crash-75b38395...): a
// tensor of shape 0 x 5. Parsing it called memcpy on an empty vector's null data(), which is UB
// (UBSan stops there in the asan preset). Empty tensors now parse and read back as empty.
TEST(FuzzRegressions, CheckpointWithAnEmptyTensorRoundTrips) {
  nn::Checkpoint ckpt;
  ckpt.meta = {{"optimizer", "adam"}};
  ckpt.tensors.push_back({"empty", 0, 5, {}});
  nn::add_array(ckpt, "none", {});
  nn::add_array(ckpt, "m", std::vector<float>{1.0f, 2.0f});
  const auto back = nn::parse_checkpoint(nn::serialize_checkpoint(ckpt), "empty.ckpt");
  ASSERT_EQ(back.tensors.size(), 3u);
  EXPECT_EQ(back.tensors[0].rows, 0);
  EXPECT_EQ(back.tensors[0].cols, 5);
  EXPECT_TRUE(back.tensors[0].data.empty());
  std::vector<float> none;
  nn::read_array(back, "none", none, "empty.ckpt");
  std::vector<float> m(2);
  nn::read_array(back, "m", m, "empty.ckpt");
  EXPECT_EQ(m[1], 2.0f);
}

}  // namespace
}  // namespace shoal
