// PNG output through stb_image_write (Debian's libstb).
#include <new>
#include <vector>

#include <stb_image_write.h>

#include "tessera/render.h"

namespace tessera {

Status writePng(const char* path, const FramebufferView& fb) {
  if (!path || !fb.color || fb.width < 1 || fb.height < 1)
    return Status::failure("writePng: invalid framebuffer or path");
  std::vector<uint8_t> rgba;
  try {
    rgba.resize(size_t(fb.width) * fb.height * 4);
  } catch (const std::bad_alloc&) {
    return Status::failure(std::string("writePng '") + path + "': out of memory");
  }
  for (int y = 0; y < fb.height; ++y) {
    const uint8_t* src = fb.color + size_t(y) * fb.row_stride;
    uint8_t* dst = &rgba[size_t(y) * fb.width * 4];
    for (int x = 0; x < fb.width; ++x) {
      const bool bgra = fb.format == PixelFormat::kBGRA8;
      dst[4 * x + 0] = src[4 * x + (bgra ? 2 : 0)];
      dst[4 * x + 1] = src[4 * x + 1];
      dst[4 * x + 2] = src[4 * x + (bgra ? 0 : 2)];
      dst[4 * x + 3] = src[4 * x + 3];
    }
  }
  if (!stbi_write_png(path, fb.width, fb.height, 4, rgba.data(), fb.width * 4))
    return Status::failure(std::string("cannot write PNG '") + path + "'");
  return Status::success();
}

}  // namespace tessera
