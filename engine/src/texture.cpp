// Textures: RGBA8 images and their mip chains, built once when the texture is made.
#include <algorithm>
#include <cstring>

#include "tessera/scene.h"
#include "tessera/simd/color.h"
#include "tessera/simd/texture.h"

namespace tessera {
namespace {

// The source texels that destination texel d of a level of size n averages: 2d and 2d+1,
// and 2d+2 too for the last texel of an odd size, so no source row or column is dropped.
struct Span {
  int first;
  int count;
};
Span sourceSpan(int d, int n_src, int n_dst) {
  if (n_src == 1) return {0, 1};
  const int count = (d == n_dst - 1 && (n_src & 1)) ? 3 : 2;
  return {2 * d, count};
}

// A level of width x height texels, its padding not yet filled (padEdges()).
MipLevel emptyLevel(int width, int height) {
  MipLevel l;
  l.width = width;
  l.height = height;
  l.rgba.resize(simd::paddedTexels(width, height) * 4);
  return l;
}

// The padding texels of the last block column and row: copies of the nearest edge texel.
void padEdges(MipLevel* l) {
  const int pw = (l->width + 3) & ~3, ph = (l->height + 3) & ~3;
  for (int y = 0; y < ph; ++y)
    for (int x = y < l->height ? l->width : 0; x < pw; ++x)
      std::memcpy(l->texel(x, y), l->texel(std::min(x, l->width - 1), std::min(y, l->height - 1)), 4);
}

MipLevel downsample(const MipLevel& src, bool linear_light) {
  MipLevel dst = emptyLevel(std::max(1, src.width / 2), std::max(1, src.height / 2));
  const uint32_t* decode = simd::srgbDecodeTable();
  const uint32_t* encode = simd::srgbEncodeTable();
  for (int y = 0; y < dst.height; ++y) {
    const Span sy = sourceSpan(y, src.height, dst.height);
    for (int x = 0; x < dst.width; ++x) {
      const Span sx = sourceSpan(x, src.width, dst.width);
      uint8_t* out = dst.texel(x, y);
      auto texel = [&](int i, int j) { return src.texel(sx.first + i, sy.first + j); };
      const int n = sx.count * sy.count;
      for (int c = 0; c < 4; ++c) {
        const bool decode_channel = linear_light && c < 3;
        if (n == 4 && !decode_channel) {
          // GL's glGenerateMipmap on llvmpipe rounds each pair, then the pair of pairs.
          const int h0 = (texel(0, 0)[c] + texel(1, 0)[c] + 1) >> 1;
          const int h1 = (texel(0, 1)[c] + texel(1, 1)[c] + 1) >> 1;
          out[c] = uint8_t((h0 + h1 + 1) >> 1);
          continue;
        }
        uint32_t sum = 0;
        for (int j = 0; j < sy.count; ++j)
          for (int i = 0; i < sx.count; ++i)
            sum += decode_channel ? decode[texel(i, j)[c]] : texel(i, j)[c];
        const uint32_t avg = (sum + uint32_t(n) / 2) / uint32_t(n);
        out[c] = decode_channel ? simd::encodeSrgb8(float(avg) / 65535.0f, encode) : uint8_t(avg);
      }
    }
  }
  padEdges(&dst);
  return dst;
}

}  // namespace

// texel() addresses padding too (padEdges): only the public contract asks for x < width.
const uint8_t* MipLevel::texel(int x, int y) const { return rgba.data() + 4 * simd::texelIndex(width, x, y); }
uint8_t* MipLevel::texel(int x, int y) { return rgba.data() + 4 * simd::texelIndex(width, x, y); }

Status makeTexture(const uint8_t* rgba, int width, int height, bool srgb,
                   bool average_in_linear_light, std::string name, Texture* out) {
  if (!rgba) return Status::failure("texture '" + name + "': no pixels");
  if (width < 1 || height < 1 || width > 32768 || height > 32768)
    return Status::failure("texture '" + name + "': size " + std::to_string(width) + "x" +
                           std::to_string(height) + " is outside 1..32768");
  Texture t;
  t.name = std::move(name);
  t.srgb = srgb;
  t.mips_in_linear_light = srgb && average_in_linear_light;
  MipLevel base = emptyLevel(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) std::memcpy(base.texel(x, y), rgba + (size_t(y) * width + x) * 4, 4);
  padEdges(&base);
  t.levels.push_back(std::move(base));
  while (t.levels.back().width > 1 || t.levels.back().height > 1)
    t.levels.push_back(downsample(t.levels.back(), t.mips_in_linear_light));
  *out = std::move(t);
  return Status::success();
}

Status makeVolumeTexture(const uint8_t* rgba, int width, int height, int depth, bool srgb, std::string name,
                         Texture* out) {
  if (!rgba) return Status::failure("volume texture '" + name + "': no texels");
  auto side = [](int n) { return n >= 1 && n <= 2048; };
  if (!side(width) || !side(height) || !side(depth) || depth < 2)
    return Status::failure("volume texture '" + name + "': size " + std::to_string(width) + "x" +
                           std::to_string(height) + "x" + std::to_string(depth) +
                           " needs sides in 1..2048 and a depth of at least 2 (makeTexture for one slice)");
  const int slice_rows = (height + 3) & ~3;
  if (simd::paddedTexels(width, height) * size_t(depth) > (size_t(1) << 28))
    return Status::failure("volume texture '" + name + "': more than 2^28 texels");
  Texture t;
  t.name = std::move(name);
  t.srgb = srgb;
  t.mips_in_linear_light = false;
  t.depth = depth;
  t.slice_height = height;
  MipLevel stack = emptyLevel(width, slice_rows * depth);
  for (int z = 0; z < depth; ++z)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        std::memcpy(stack.texel(x, z * slice_rows + y), rgba + ((size_t(z) * height + y) * width + x) * 4, 4);
  t.levels.push_back(std::move(stack));
  *out = std::move(t);
  return Status::success();
}

const uint8_t* Texture::voxel(int x, int y, int z) const {
  return levels[0].texel(x, z * ((slice_height + 3) & ~3) + y);
}

}  // namespace tessera
