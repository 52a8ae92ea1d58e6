// writePng: what stb_image reads back is every pixel written, in either pixel format and any
// row stride; bad paths and framebuffers are errors that name the cause.
#include <gtest/gtest.h>

#include <stb_image.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "tessera/render.h"

namespace {

using tessera::FramebufferView;
using tessera::PixelFormat;

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tessera_image_io_" + std::to_string(::getpid()) + "_" + name)).string();
}

// Random pixels, with runs and flat areas as rendered images have (long deflate matches).
std::vector<uint8_t> pixels(std::mt19937& rng, int width, int height, size_t stride) {
  std::vector<uint8_t> p(stride * size_t(height), 0xAB);  // the padding past each row too
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t* q = &p[size_t(y) * stride + size_t(x) * 4];
      const bool flat = (x / 8 + y / 8) % 3 == 0;
      for (int c = 0; c < 4; ++c) q[c] = flat ? uint8_t(40 * c + 7) : uint8_t(rng());
    }
  return p;
}

TEST(WritePng, ReadsBackEveryPixel) {
  std::mt19937 rng(2024);
  const int sizes[][2] = {{1, 1}, {1, 7}, {5, 1}, {3, 5}, {17, 9}, {64, 33}, {300, 200}};
  for (const auto& size : sizes)
    for (const PixelFormat format : {PixelFormat::kRGBA8, PixelFormat::kBGRA8}) {
      const int w = size[0], h = size[1];
      const size_t stride = size_t(w) * 4 + (w % 2 ? 12 : 0);
      std::vector<uint8_t> color = pixels(rng, w, h, stride);
      const FramebufferView fb{color.data(), w, h, stride, format};
      const std::string path = tempPath("roundtrip.png");
      const tessera::Status s = tessera::writePng(path.c_str(), fb);
      ASSERT_TRUE(s.ok()) << s.error;
      int rw = 0, rh = 0, channels = 0;
      uint8_t* back = stbi_load(path.c_str(), &rw, &rh, &channels, 4);
      std::filesystem::remove(path);
      ASSERT_NE(back, nullptr) << stbi_failure_reason();
      ASSERT_EQ(rw, w);
      ASSERT_EQ(rh, h);
      EXPECT_EQ(channels, 4);
      const bool bgra = format == PixelFormat::kBGRA8;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int c = 0; c < 4; ++c) {
            const int from = bgra && c != 1 && c != 3 ? 2 - c : c;
            ASSERT_EQ(back[(size_t(y) * w + x) * 4 + c], color[size_t(y) * stride + size_t(x) * 4 + from])
                << w << "x" << h << (bgra ? " BGRA" : " RGBA") << ", pixel (" << x << ", " << y << "), channel " << c;
          }
      stbi_image_free(back);
    }
}

TEST(WritePng, UnwritablePathIsAnErrorNamingIt) {
  uint8_t pixel[4] = {1, 2, 3, 4};
  FramebufferView fb;
  fb.color = pixel;
  fb.width = fb.height = 1;
  fb.row_stride = 4;
  const std::string path = tempPath("no_such_dir") + "/x.png";
  const tessera::Status s = tessera::writePng(path.c_str(), fb);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error.find(path), std::string::npos) << s.error;
}

TEST(WritePng, InvalidFramebufferIsAnError) {
  FramebufferView fb;  // no colour, no size
  const std::string path = tempPath("invalid.png");
  EXPECT_FALSE(tessera::writePng(path.c_str(), fb).ok());
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
