// Checkpoints: round trip, and every way a file can be wrong gives a FileError that says how.

#include "learners/nn/checkpoint.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "io/text_file.h"
#include "learners/nn/linear.h"
#include "tests/learners/nn/nn_test_util.h"
#include "tests/test_util.h"

namespace shoal::nn {
namespace {

using shoal::testing::error_message;

struct Model {
  ParamLayout layout;
  Linear fc{layout, "fc", 3, 2};
  Linear head{layout, "head", 2, 1};
};

Checkpoint sample_checkpoint(const Model& m, std::vector<float>& params) {
  params = testing::random_params(m.layout.size(), 5);
  Checkpoint ckpt;
  ckpt.meta = {{"kind", "test"}, {"steps", 42}};
  add_parameters(ckpt, "policy/", m.layout, params);
  const std::vector<float> moments{1.0f, 2.0f, 3.0f};
  add_array(ckpt, "adam.m", moments);
  return ckpt;
}

TEST(Checkpoint, RoundTripsThroughAFile) {
  Model m;
  std::vector<float> params;
  const Checkpoint ckpt = sample_checkpoint(m, params);
  const std::string path = shoal::testing::write_temp_file("a.ckpt", "");
  save_checkpoint(path, ckpt);
  const Checkpoint back = load_checkpoint(path);
  EXPECT_EQ(back.meta["steps"], 42);
  std::vector<float> restored(m.layout.size(), 0.0f);
  read_parameters(back, "policy/", m.layout, restored, path);
  for (const TensorInfo& t : m.layout.tensors()) {
    for (std::int64_t i = 0; i < t.size(); ++i) {
      EXPECT_EQ(restored[t.offset + i], params[t.offset + i]) << t.name;
    }
  }
  std::vector<float> moments(3);
  read_array(back, "adam.m", moments, path);
  EXPECT_EQ(moments[2], 3.0f);
}

std::vector<std::byte> bytes_of(const Checkpoint& c) { return serialize_checkpoint(c); }

TEST(Checkpoint, CorruptedByteFailsTheChecksum) {
  Model m;
  std::vector<float> params;
  std::vector<std::byte> bytes = bytes_of(sample_checkpoint(m, params));
  bytes[bytes.size() / 2] ^= std::byte{0x10};
  EXPECT_NE(error_message<FileError>([&] { parse_checkpoint(bytes, "x.ckpt"); }).find("checksum"),
            std::string::npos);
}

TEST(Checkpoint, TruncatedWrongMagicAndWrongVersionAreNamed) {
  Model m;
  std::vector<float> params;
  const std::vector<std::byte> good = bytes_of(sample_checkpoint(m, params));
  std::vector<std::byte> cut(good.begin(), good.end() - 7);
  EXPECT_NE(error_message<FileError>([&] { parse_checkpoint(cut, "x.ckpt"); }).find("x.ckpt"),
            std::string::npos);
  std::vector<std::byte> magic = good;
  magic[0] = std::byte{'X'};
  EXPECT_NE(error_message<FileError>([&] { parse_checkpoint(magic, "x"); }).find("SHOALCKP"),
            std::string::npos);
  std::vector<std::byte> version = good;
  version[8] = std::byte{9};
  EXPECT_NE(error_message<FileError>([&] { parse_checkpoint(version, "x"); }).find("version 9"),
            std::string::npos);
  EXPECT_THROW(parse_checkpoint({}, "empty"), FileError);
}

TEST(Checkpoint, MismatchedModelIsAnErrorAndChangesNothing) {
  Model m;
  std::vector<float> params;
  const Checkpoint ckpt = sample_checkpoint(m, params);
  ParamLayout other;
  Linear fc(other, "fc", 3, 2);
  Linear head(other, "head", 2, 2);  // head.w is 2 x 2 here, 1 x 2 in the file
  std::vector<float> target(other.size(), 7.0f);
  const std::string msg =
      error_message<FileError>([&] { read_parameters(ckpt, "policy/", other, target, "m.ckpt"); });
  EXPECT_NE(msg.find("policy/head.w"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1 x 2"), std::string::npos) << msg;
  for (float x : target) EXPECT_EQ(x, 7.0f);
  EXPECT_THROW(read_parameters(ckpt, "value/", m.layout, target, "m.ckpt"), FileError);
}

TEST(Checkpoint, MissingFileIsNamed) {
  EXPECT_NE(error_message<FileError>([] {
              load_checkpoint("/nonexistent/m.ckpt");
            }).find("/nonexistent/m.ckpt"),
            std::string::npos);
}

// A folder opens as a stream and fails only on reading; it is the same clear error (what
// `shoal a3c eval DIRECTORY` meets), and so is a folder given as a text file.
TEST(Checkpoint, DirectoryIsAFileErrorNotAStreamException) {
  const std::string dir = ::testing::TempDir();
  EXPECT_NE(error_message<FileError>([&] { load_checkpoint(dir); }).find("is a directory"),
            std::string::npos);
  EXPECT_NE(error_message<FileError>([&] { read_text_file(dir); }).find("is a directory"),
            std::string::npos);
}

}  // namespace
}  // namespace shoal::nn
