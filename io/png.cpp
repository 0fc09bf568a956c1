#include "io/png.h"

#include <png.h>

#include "core/error.h"

namespace shoal {
// libpng's simplified API is used throughout: it reports failures as status codes with a
// message, instead of the longjmp of the classic API, which does not mix with C++ exceptions.

void write_png(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0 || (img.channels != 1 && img.channels != 3) ||
      img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * img.channels)
    throw FileError(path + ": cannot write a " + std::to_string(img.width) + "x" +
                    std::to_string(img.height) + "x" + std::to_string(img.channels) +
                    " image with " + std::to_string(img.pixels.size()) + " bytes");
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  info.width = static_cast<png_uint_32>(img.width);
  info.height = static_cast<png_uint_32>(img.height);
  info.format = img.channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&info, path.c_str(), 0, img.pixels.data(), 0, nullptr))
    throw FileError(path + ": cannot write PNG: " + info.message);
}

Image read_png(const std::string& path) {
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&info, path.c_str()))
    throw FileError(path + ": cannot read PNG: " + info.message);
  const bool gray = (info.format & PNG_FORMAT_FLAG_COLOR) == 0;
  info.format = gray ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  Image img(static_cast<int32_t>(info.width), static_cast<int32_t>(info.height), gray ? 1 : 3);
  if (!png_image_finish_read(&info, nullptr, img.pixels.data(), 0, nullptr)) {
    png_image_free(&info);
    throw FileError(path + ": cannot decode PNG: " + info.message);
  }
  return img;
}

}  // namespace shoal
