// IDX files: round trips (plain and gzip), and the errors of a truncated file, a wrong magic
// number, trailing bytes, mismatched counts and bad labels, each naming the file.
#include "io/idx.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/mnist_files.h"
#include "test_util.h"

namespace shoal {
namespace {

using shoal::testing::error_message;
using shoal::testing::write_temp_file;

IdxImages small_images() {
  IdxImages img;
  img.count = 3;
  img.rows = 2;
  img.cols = 4;
  for (int k = 0; k < 24; ++k) img.pixels.push_back(static_cast<uint8_t>(k * 10));
  return img;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Idx, ImagesAndLabelsRoundTripPlainAndGzipped) {
  const auto dir = std::filesystem::path(write_temp_file("x", "")).parent_path();
  const IdxImages img = small_images();
  const std::vector<uint8_t> labels = {3, 1, 4};
  for (bool gz : {false, true}) {
    const std::string ip = (dir / (gz ? "i.gz" : "i")).string();
    const std::string lp = (dir / (gz ? "l.gz" : "l")).string();
    write_idx_images(ip, img, gz);
    write_idx_labels(lp, labels, gz);
    const auto back = read_idx_images(ip);
    EXPECT_EQ(back.count, 3);
    EXPECT_EQ(back.rows, 2);
    EXPECT_EQ(back.cols, 4);
    EXPECT_EQ(back.pixels, img.pixels);
    EXPECT_EQ(read_idx_labels(lp), labels);
    // The plain file is the IDX layout byte for byte: magic, dims, data.
    if (!gz) {
      const std::string raw = bytes_of(ip);
      ASSERT_EQ(raw.size(), 16u + 24u);
      EXPECT_EQ(raw.substr(0, 8), std::string("\0\0\x08\x03\0\0\0\x03", 8));
    } else {
      EXPECT_EQ(bytes_of(ip).substr(0, 2), "\x1f\x8b");  // a gzip stream
    }
  }
}

TEST(Idx, TruncatedWrongMagicAndTrailingBytesNameTheFile) {
  const auto dir = std::filesystem::path(write_temp_file("x", "")).parent_path();
  const std::string good = (dir / "good").string();
  write_idx_images(good, small_images());
  const std::string raw = bytes_of(good);

  const auto truncated = write_temp_file("truncated", raw.substr(0, raw.size() - 5));
  auto msg = error_message<FileError>([&] { read_idx_images(truncated); });
  EXPECT_NE(msg.find(truncated + ": truncated: the header promises 24 data bytes, the file "
                                 "holds 19"),
            std::string::npos)
      << msg;

  const auto header_only = write_temp_file("short", raw.substr(0, 10));
  msg = error_message<FileError>([&] { read_idx_images(header_only); });
  EXPECT_NE(msg.find(header_only + ": truncated"), std::string::npos) << msg;

  const auto trailing = write_temp_file("trailing", raw + "xy");
  msg = error_message<FileError>([&] { read_idx_images(trailing); });
  EXPECT_NE(msg.find(trailing + ": 2 unexpected bytes"), std::string::npos) << msg;

  // A label file where images are expected, and garbage.
  const std::string lp = (dir / "labels").string();
  write_idx_labels(lp, std::vector<uint8_t>{1, 2});
  msg = error_message<FileError>([&] { read_idx_images(lp); });
  EXPECT_NE(msg.find(lp + ": wrong magic number 0x00000801, expected 0x00000803"),
            std::string::npos)
      << msg;
  const auto text = write_temp_file("text", "hello world, not idx");
  msg = error_message<FileError>([&] { read_idx_labels(text); });
  EXPECT_NE(msg.find(text + ": wrong magic number 0x68656c6c"), std::string::npos) << msg;

  msg = error_message<FileError>([&] { read_idx_labels((dir / "missing").string()); });
  EXPECT_NE(msg.find("missing: cannot open"), std::string::npos) << msg;
}

TEST(Idx, TruncatedGzipStreamIsAnError) {
  const auto dir = std::filesystem::path(write_temp_file("x", "")).parent_path();
  IdxImages big;
  big.count = 50;
  big.rows = big.cols = 28;
  for (int k = 0; k < 50 * 784; ++k) big.pixels.push_back(static_cast<uint8_t>(k * 7 % 251));
  const std::string gz = (dir / "big.gz").string();
  write_idx_images(gz, big, true);
  const std::string raw = bytes_of(gz);
  const auto cut = write_temp_file("cut.gz", raw.substr(0, raw.size() / 2));
  const auto msg = error_message<FileError>([&] { read_idx_images(cut); });
  EXPECT_NE(msg.find(cut + ": "), std::string::npos) << msg;
}

TEST(MnistFiles, CountMismatchAndBadLabelsNameTheFiles) {
  const auto dir = std::filesystem::path(write_temp_file("x", "")).parent_path();
  const MnistPaths paths{(dir / "train-images-idx3-ubyte").string(),
                         (dir / "train-labels-idx1-ubyte").string()};
  write_idx_images(paths.images, small_images());
  write_idx_labels(paths.labels, std::vector<uint8_t>{1, 2});
  auto msg = error_message<FileError>([&] { load_mnist(paths); });
  EXPECT_NE(msg.find(paths.images + " holds 3 images but " + paths.labels + " holds 2 labels"),
            std::string::npos)
      << msg;

  write_idx_labels(paths.labels, std::vector<uint8_t>{1, 12, 2});
  msg = error_message<FileError>([&] { load_mnist(paths); });
  EXPECT_NE(msg.find(paths.labels + ": label 12 of image 1 is outside 0-9"), std::string::npos)
      << msg;

  write_idx_labels(paths.labels, std::vector<uint8_t>{1, 9, 2});
  const MnistSet set = load_mnist(paths);
  EXPECT_EQ(set.images.count, 3);
  EXPECT_EQ(set.labels[1], 9);
}

TEST(MnistFiles, FindsTheOfficialSpellingsAndGzip) {
  const auto dir = std::filesystem::path(write_temp_file("x", "")).parent_path() / "official";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(mnist_paths_in(dir.string(), "t10k").images.empty());
  write_idx_images((dir / "t10k-images.idx3-ubyte.gz").string(), small_images(), true);
  write_idx_labels((dir / "t10k-labels-idx1-ubyte.gz").string(), std::vector<uint8_t>{0, 1, 2},
                   true);
  const auto paths = find_mnist(dir.string(), "t10k");
  EXPECT_EQ(paths.images, (dir / "t10k-images.idx3-ubyte.gz").string());
  EXPECT_EQ(load_mnist(paths).labels.size(), 3u);
}

// The npm package's layout in miniature: src/digits/<d>.json with {"data": [...]}.
TEST(MnistFiles, ConvertsThePackageJson) {
  const auto root = std::filesystem::path(write_temp_file("x", "")).parent_path() / "package";
  std::filesystem::create_directories(root / "src" / "digits");
  for (int d = 0; d < 10; ++d) {
    nlohmann::json data = nlohmann::json::array();
    for (int k = 0; k < (d == 4 ? 2 : 1) * 784; ++k) data.push_back(k % 784 == 0 ? d / 10.0 : 0.5);
    std::ofstream(root / "src" / "digits" / (std::to_string(d) + ".json"))
        << nlohmann::json{{"data", data}}.dump();
  }
  const MnistSet set = convert_mnist_json(root.string());
  ASSERT_EQ(set.images.count, 11);
  ASSERT_EQ(set.labels.size(), 11u);
  std::vector<int> per_digit(10, 0);
  for (int32_t k = 0; k < set.images.count; ++k) {
    const int d = set.labels[k];
    ++per_digit[d];
    // round(255 * x): 0.5 -> 128 (half away from zero), d / 10 -> round(25.5 d).
    EXPECT_EQ(set.images.pixels[k * 784], std::lround(255.0 * (d / 10.0)));
    EXPECT_EQ(set.images.pixels[k * 784 + 1], 128);
  }
  EXPECT_EQ(per_digit[4], 2);

  // Round trip through the IDX writer.
  const auto out = root.parent_path() / "out";
  const auto paths = write_mnist(out.string(), "train", set);
  const MnistSet back = load_mnist(find_mnist(out.string(), "train"));
  EXPECT_EQ(back.images.pixels, set.images.pixels);
  EXPECT_EQ(back.labels, set.labels);

  // A value outside [0, 1] and a length that is not whole images are errors naming the file.
  const auto bad = root / "src" / "digits" / "3.json";
  std::ofstream(bad) << R"({"data": [0, 1.5]})";
  auto msg = error_message<FileError>([&] { convert_mnist_json(root.string()); });
  EXPECT_NE(msg.find(bad.string() + ": 2 values, not a multiple of 784"), std::string::npos) << msg;
  nlohmann::json data = nlohmann::json::array();
  for (int k = 0; k < 784; ++k) data.push_back(k == 5 ? 1.5 : 0.0);
  std::ofstream(bad) << nlohmann::json{{"data", data}}.dump();
  msg = error_message<FileError>([&] { convert_mnist_json(root.string()); });
  EXPECT_NE(msg.find(bad.string() + ": value 1.5 at index 5 is not a number in [0, 1]"),
            std::string::npos)
      << msg;
  std::ofstream(bad) << "{not json";
  msg = error_message<FileError>([&] { convert_mnist_json(root.string()); });
  EXPECT_NE(msg.find(bad.string() + ": not valid JSON"), std::string::npos) << msg;
}

}  // namespace
}  // namespace shoal
