#include "render/image.h"

#include <fcntl.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace droplet::render {

Image::Image(int width_px, int height_px, Rgb fill)
    : width(width_px),
      height(height_px),
      rgb(static_cast<std::size_t>(std::max(width_px, 0)) * std::max(height_px, 0) * 3) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb Image::at(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  if (!contains(x, y)) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

void Image::blend(int x, int y, Rgb c, double alpha) {
  if (!contains(x, y) || alpha <= 0.0) return;
  alpha = std::min(alpha, 1.0);
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  auto mix = [alpha](std::uint8_t under, std::uint8_t over) {
    return static_cast<std::uint8_t>(std::lround(under + alpha * (over - under)));
  };
  rgb[i] = mix(rgb[i], c.r);
  rgb[i + 1] = mix(rgb[i + 1], c.g);
  rgb[i + 2] = mix(rgb[i + 2], c.b);
}

void Image::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width);
  y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) set(x, y, c);
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw ImageError(path.string() + ": empty image");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  png.flags = PNG_IMAGE_FLAG_FAST;
  // Into memory first (size, then data), then written whole.
  png_alloc_size_t size = 0;
  std::vector<char> bytes;
  bool ok = png_image_write_to_memory(&png, nullptr, &size, 0, image.rgb.data(), image.width * 3,
                                      nullptr) != 0;
  if (ok) {
    bytes.resize(size);
    ok = png_image_write_to_memory(&png, bytes.data(), &size, 0, image.rgb.data(), image.width * 3,
                                   nullptr) != 0;
  }
  if (!ok) {
    const std::string message = png.message;
    png_image_free(&png);
    throw ImageError(path.string() + ": cannot write PNG: " + message);
  }
  write_file_whole(path, std::string_view(bytes.data(), size));
}

void write_file_whole(const std::filesystem::path& path, std::string_view bytes) {
  const std::string temporary = path.string() + ".tmp";
  auto fail = [&](const char* what, int error) {
    ::unlink(temporary.c_str());
    throw ImageError(path.string() + ": " + what + ": " + std::strerror(error));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw ImageError(path.string() + ": cannot open for writing: " + std::strerror(errno));
  std::size_t at = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      fail("write failed", error);
    }
    at += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail("write failed", errno);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename into place", errno);
}

Image read_png(const std::filesystem::path& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    const std::string message = png.message;
    png_image_free(&png);
    throw ImageError(path.string() + ": cannot read PNG: " + message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, image.rgb.data(), image.width * 3, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw ImageError(path.string() + ": cannot read PNG: " + message);
  }
  return image;
}

}  // namespace droplet::render
