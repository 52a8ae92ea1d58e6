// The scalar twins of the array kernels (arrays.h): the reference renderer's per-pixel code,
// in loops, compiled with the same flags as the reference (whatever the compiler makes of
// them is the baseline the benchmarks compare the vector kernels against).
#include "tessera/simd/arrays.h"

#include "tessera/simd/color.h"
#include "tessera/simd/fragment.h"

namespace tessera::simd {

void visibilityTriangleTwin(const TriangleSetup& t, uint32_t record, const TileTarget& tile) {
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t y_lo = t.min_y > tile.y0 ? t.min_y : tile.y0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  const int32_t y_hi = t.max_y < tile.y0 + tile.height - 1 ? t.max_y : tile.y0 + tile.height - 1;
  const uint64_t shaded = visibilityPixels(t, record, tile, x_lo, y_lo, x_hi, y_hi);
  if (tile.pixels_shaded) *tile.pixels_shaded += shaded;
}

void interpolateRowTwin(const TriangleSetup& t, int32_t x, int32_t y, int32_t count,
                        int32_t first, int32_t varying_count, float* out, size_t plane_stride) {
  const float dy = pixelDy(t, y);
  for (int32_t i = 0; i < count; ++i) {
    const float dx = pixelDx(t, x + i);
    const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
    for (int32_t a = 0; a < varying_count; ++a)
      out[size_t(a) * plane_stride + size_t(i)] = evalPlane(t.attr[first + a], dx, dy) * w;
  }
}

void sampleArrayTwin(const TextureView& t, const float* u, const float* v, const int32_t* lod8,
                     size_t count, uint32_t* texels, size_t plane_stride) {
  for (size_t i = 0; i < count; ++i) {
    const Texel16 s = sampleTexture(t, u[i], v[i], lod8[i]);
    for (int c = 0; c < 4; ++c) texels[size_t(c) * plane_stride + i] = s.c[c];
  }
}

void sampleVolumeArrayTwin(const TextureView& t, const float* s, const float* tc, const float* r, size_t count,
                           uint32_t* texels, size_t plane_stride) {
  for (size_t i = 0; i < count; ++i) {
    const Texel16 x = sampleVolume(t, s[i], tc[i], r[i]);
    for (int c = 0; c < 4; ++c) texels[size_t(c) * plane_stride + i] = x.c[c];
  }
}

void shadeArrayTwin(const ShadeArrays& in, size_t count, uint32_t* rgba) {
  const uint32_t* encode = srgbEncodeTable();
  for (size_t i = 0; i < count; ++i) {
    const float pos[3] = {in.position[0][i], in.position[1][i], in.position[2][i]};
    float n[3] = {in.normal[0][i], in.normal[1][i], in.normal[2][i]};
    normalize3(n);
    float d[3], s[3];
    phongLight(*in.lighting, pos, n, d, s);
    uint32_t out = 0xFF000000u;
    for (int c = 0; c < 3; ++c) {
      const float color = phongCombine(in.ambient_ka[c], in.albedo[c][i], d[c], s[c]);
      const uint32_t byte = in.srgb ? encodeSrgb8(color, encode) : encodeLinear8(color);
      out |= byte << (8 * c);
    }
    rgba[i] = out;
  }
}

}  // namespace tessera::simd
