#include "io/png.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace shoal {
namespace {

using shoal::testing::error_message;
using shoal::testing::write_temp_file;

TEST(Png, RoundTripsGrayAndRgb) {
  for (int channels : {1, 3}) {
    Image img(7, 5, channels);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = static_cast<uint8_t>(i * 37);
    const auto path = write_temp_file("img.png", "");
    write_png(path, img);
    const Image back = read_png(path);
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.pixels, img.pixels);
  }
}

TEST(Png, ErrorsNameThePath) {
  EXPECT_THAT(error_message<FileError>([] { read_png("/nonexistent/x.png"); }),
              ::testing::HasSubstr("/nonexistent/x.png: cannot read PNG"));
  const auto junk = write_temp_file("junk.png", "not a png");
  EXPECT_THAT(error_message<FileError>([&] { read_png(junk); }),
              ::testing::HasSubstr(junk + ": cannot read PNG"));
  Image bad(3, 3, 2);
  EXPECT_THAT(error_message<FileError>([&] { write_png("/tmp/x.png", bad); }),
              ::testing::HasSubstr("cannot write a 3x3x2 image"));
}

}  // namespace
}  // namespace shoal
