// Texture sampling: level of detail from quad derivatives, nearest / bilinear / trilinear
// fetch with REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT — the scalar twin that the SIMD
// kernel reproduces bit for bit.
//
// Conventions (GL/glTF): texel (0,0) is the first row of the image (uv v = 0), texel centres
// at (i + 0.5) / size. Addressing and filtering are integer arithmetic: coordinates become
// 24.8 fixed point, filter weights are 8-bit, texels are decoded to 16-bit unorm through a
// 256-entry table (sRGB decode or identity) before they are weighted, so filtering happens in
// linear light when the texture is sRGB. Results are 16-bit unorm RGBA.
// Does not allocate. Every input value, NaN included, gives a defined result.
#pragma once

#include <cstdint>

#include "tessera/simd/detmath.h"

namespace tessera::simd {

enum class Wrap : uint8_t { kRepeat, kClampToEdge, kMirroredRepeat };
enum class MipMode : uint8_t { kNone, kNearest, kLinear };

// Texels are stored in 4x4 blocks: the blocks row by row, each block's 16 texels row by row,
// a level's last block column and row padded out to whole blocks (paddedTexels()). A span of
// pixels or a bilinear footprint then touches few cache lines whichever way the texture runs
// across the screen, where each row of a large row-major level is another line and page
// (measured: frames 4-18 % faster on Avocado, DamagedHelmet, BoxTextured, sphere 64, grid 1000).
inline size_t texelIndex(int32_t width, int32_t x, int32_t y) {
  const size_t blocks_per_row = size_t(width + 3) >> 2;
  return ((size_t(y >> 2) * blocks_per_row + size_t(x >> 2)) << 4) + size_t((y & 3) << 2) + size_t(x & 3);
}
inline size_t paddedTexels(int32_t width, int32_t height) {
  return size_t((width + 3) & ~3) * size_t((height + 3) & ~3);
}

struct TexLevel {
  const uint8_t* rgba;  // paddedTexels(width, height) RGBA8 texels in blocks (texelIndex), row 0 = v 0
  int32_t width;
  int32_t height;
};

struct SamplerState {
  Wrap wrap_s = Wrap::kRepeat;
  Wrap wrap_t = Wrap::kRepeat;
  bool mag_linear = true;   // magnification (lambda <= 0): bilinear, else nearest
  bool min_linear = true;   // minification, within a level
  MipMode mip = MipMode::kLinear;
  Wrap wrap_r = Wrap::kRepeat;  // volumes' third axis
};

struct TextureView {
  const TexLevel* levels;    // level 0 first, each half the previous (rounded down, >= 1)
  int32_t level_count;       // >= 1
  const uint32_t* rgb_lut;   // 256 entries: srgbDecodeTable() or linearDecodeTable()
  const uint32_t* alpha_lut; // linearDecodeTable() (the SIMD kernel assumes it)
  SamplerState sampler;
  // A volume (depth > 1): `depth` slices of levels[0]'s size, slice z's texels (in blocks,
  // as a level's) from levels[0].rgba + 4 * z * slice_texels; one level, no mip chain.
  int32_t depth = 1;
  int32_t slice_texels = 0;  // paddedTexels(width, height); depth * slice_texels < 2^31
};

// lambda = log2(rho) = log2(rho^2) / 2 in 8.8 fixed point, truncated toward zero, for rho2 in
// [2^-35, 2^35]. Every rho2 <= 1 (magnification) gives a result <= 0 — checked for all floats
// in [2^-35, 1] (Lod.MagnificationIsNeverPositive) — and a sampler reads no more of a
// magnified lane's LOD than that: the SIMD kernel skips the log2 where every lane magnifies.
inline int32_t lodOfRho2(float rho2) {
  const float lambda = detLog2(rho2) * 0.5f;
  return static_cast<int32_t>(lambda * 256.0f);
}

// Mip level selection in 8.8 fixed point: lambda = log2(rho), rho = the longer of the two
// screen-axis footprints in level-0 texels; du*, dv* are uv differences across the 2x2 quad.
inline int32_t lodFixed8(float dudx, float dvdx, float dudy, float dvdy, int32_t width,
                         int32_t height) {
  const float w = static_cast<float>(width);
  const float h = static_cast<float>(height);
  const float ax = dudx * w, bx = dvdx * h, ay = dudy * w, by = dvdy * h;
  const float lx = ax * ax + bx * bx;
  const float ly = ay * ay + by * by;
  float rho2 = lx > ly ? lx : ly;
  // log2 needs a positive normal input; the clamp range keeps lambda in [-64, 64] (NaN -> low).
  rho2 = rho2 > 2.9103830e-11f ? rho2 : 2.9103830e-11f;  // 2^-35
  rho2 = rho2 < 3.4359738e10f ? rho2 : 3.4359738e10f;    // 2^35
  return lodOfRho2(rho2);
}

// Texel index on one axis into [0, n). The callers' indices come from reduceCoord, so they
// lie in [-1, n] for REPEAT and [-1, 2n + 1] for MIRRORED_REPEAT; CLAMP_TO_EDGE takes any.
inline int32_t wrapIndex(int32_t i, int32_t n, Wrap wrap) {
  switch (wrap) {
    case Wrap::kClampToEdge:
      return i < 0 ? 0 : (i > n - 1 ? n - 1 : i);
    case Wrap::kRepeat:
      return i < 0 ? i + n : (i >= n ? i - n : i);
    case Wrap::kMirroredRepeat: {
      const int32_t p = 2 * n;
      const int32_t r = i < 0 ? i + p : (i >= p ? i - p : i);
      return r >= n ? p - 1 - r : r;
    }
  }
  return 0;
}

// floor(x) for |x| <= 2^24 without libm (floor is exact, so any correct implementation — this
// one, or the SIMD kernel's Floor — gives the same bits).
inline float floorSmall(float x) {
  const float t = static_cast<float>(static_cast<int32_t>(x));  // truncation toward zero
  return t > x ? t - 1.0f : t;
}

// Reduces a coordinate to one period of its wrap mode, exactly: [0,1) for REPEAT, [0,2) for
// MIRRORED_REPEAT (floor is exact and so is the subtraction), [-1, 2] for CLAMP_TO_EDGE.
inline float reduceCoord(float u, Wrap wrap) {
  u = u > -16777216.0f ? u : -16777216.0f;  // also maps NaN to a finite value
  u = u < 16777216.0f ? u : 16777216.0f;
  switch (wrap) {
    case Wrap::kRepeat:
      return u - floorSmall(u);
    case Wrap::kMirroredRepeat:
      return u - 2.0f * floorSmall(u * 0.5f);
    case Wrap::kClampToEdge:
      u = u > -1.0f ? u : -1.0f;
      return u < 2.0f ? u : 2.0f;
  }
  return 0.0f;
}

// Reduced coordinate -> 24.8 fixed point in texels of a level of size n.
inline int32_t fixedCoord(float reduced, int32_t n) {
  return static_cast<int32_t>(reduced * static_cast<float>(n) * 256.0f);
}

struct Texel16 {
  uint32_t c[4];  // RGBA, 16-bit unorm each
};

inline Texel16 fetchTexel(const TextureView& t, const TexLevel& l, int32_t x, int32_t y) {
  const uint8_t* p = l.rgba + 4 * texelIndex(l.width, x, y);
  return {{t.rgb_lut[p[0]], t.rgb_lut[p[1]], t.rgb_lut[p[2]], t.alpha_lut[p[3]]}};
}

inline Texel16 sampleNearest(const TextureView& t, const TexLevel& l, float us, float vs) {
  const int32_t x = wrapIndex(fixedCoord(us, l.width) >> 8, l.width, t.sampler.wrap_s);
  const int32_t y = wrapIndex(fixedCoord(vs, l.height) >> 8, l.height, t.sampler.wrap_t);
  return fetchTexel(t, l, x, y);
}

inline Texel16 sampleBilinear(const TextureView& t, const TexLevel& l, float us, float vs) {
  const int32_t sx = fixedCoord(us, l.width) - 128;  // texel centres at +0.5
  const int32_t sy = fixedCoord(vs, l.height) - 128;
  const int32_t x0 = sx >> 8, y0 = sy >> 8;  // arithmetic shift: floor
  const uint32_t fx = static_cast<uint32_t>(sx & 255), fy = static_cast<uint32_t>(sy & 255);
  const int32_t xa = wrapIndex(x0, l.width, t.sampler.wrap_s);
  const int32_t xb = wrapIndex(x0 + 1, l.width, t.sampler.wrap_s);
  const int32_t ya = wrapIndex(y0, l.height, t.sampler.wrap_t);
  const int32_t yb = wrapIndex(y0 + 1, l.height, t.sampler.wrap_t);
  const Texel16 t00 = fetchTexel(t, l, xa, ya), t10 = fetchTexel(t, l, xb, ya);
  const Texel16 t01 = fetchTexel(t, l, xa, yb), t11 = fetchTexel(t, l, xb, yb);
  Texel16 r;
  for (int c = 0; c < 4; ++c) {
    const uint32_t top = t00.c[c] * (256 - fx) + t10.c[c] * fx;  // < 2^24
    const uint32_t bot = t01.c[c] * (256 - fx) + t11.c[c] * fx;
    r.c[c] = (top * (256 - fy) + bot * fy + 32768u) >> 16;       // < 2^32 before the shift
  }
  return r;
}

inline Texel16 sampleLevel(const TextureView& t, int32_t level, bool linear, float us, float vs) {
  const TexLevel& l = t.levels[level];
  return linear ? sampleBilinear(t, l, us, vs) : sampleNearest(t, l, us, vs);
}

// The GL filtering rules: lambda <= 0 magnifies from level 0; otherwise the min filter within
// a level, and between levels none (level 0), nearest (round lambda) or linear.
inline Texel16 sampleTexture(const TextureView& t, float u, float v, int32_t lod8) {
  const float us = reduceCoord(u, t.sampler.wrap_s);
  const float vs = reduceCoord(v, t.sampler.wrap_t);
  if (lod8 <= 0) return sampleLevel(t, 0, t.sampler.mag_linear, us, vs);
  const int32_t last = t.level_count - 1;
  const bool lin = t.sampler.min_linear;
  switch (t.sampler.mip) {
    case MipMode::kNone:
      return sampleLevel(t, 0, lin, us, vs);
    case MipMode::kNearest: {
      const int32_t level = (lod8 + 127) >> 8;  // nearest level, ties to the finer one
      return sampleLevel(t, level < last ? level : last, lin, us, vs);
    }
    case MipMode::kLinear: {
      const int32_t level = lod8 >> 8;
      if (level >= last) return sampleLevel(t, last, lin, us, vs);
      const uint32_t f = static_cast<uint32_t>(lod8 & 255);
      const Texel16 a = sampleLevel(t, level, lin, us, vs);
      const Texel16 b = sampleLevel(t, level + 1, lin, us, vs);
      Texel16 r;
      for (int c = 0; c < 4; ++c) r.c[c] = (a.c[c] * (256 - f) + b.c[c] * f + 128u) >> 8;
      return r;
    }
  }
  return {};
}

// A volume's texel at (s, t, r) (sampleTexture's conventions on each axis, r along the
// slices): nearest, or with a linear mag filter the 8 texels around it — bilinear in the two
// slices nearest r, then between them by r's 8-bit weight as trilinear mip filtering
// blends its two levels. A volume has no mip chain, so there is no LOD: its filter is the
// sampler's mag filter.
inline Texel16 sampleVolume(const TextureView& t, float s, float tc, float r) {
  const float us = reduceCoord(s, t.sampler.wrap_s);
  const float vs = reduceCoord(tc, t.sampler.wrap_t);
  const float ws = reduceCoord(r, t.sampler.wrap_r);
  const TexLevel& l0 = t.levels[0];
  auto slice = [&](int32_t z) {
    return TexLevel{l0.rgba + 4 * size_t(z) * size_t(t.slice_texels), l0.width, l0.height};
  };
  if (!t.sampler.mag_linear) {
    const int32_t z = wrapIndex(fixedCoord(ws, t.depth) >> 8, t.depth, t.sampler.wrap_r);
    return sampleNearest(t, slice(z), us, vs);
  }
  const int32_t sz = fixedCoord(ws, t.depth) - 128;
  const int32_t z0 = sz >> 8;
  const uint32_t f = static_cast<uint32_t>(sz & 255);
  const Texel16 a = sampleBilinear(t, slice(wrapIndex(z0, t.depth, t.sampler.wrap_r)), us, vs);
  const Texel16 b = sampleBilinear(t, slice(wrapIndex(z0 + 1, t.depth, t.sampler.wrap_r)), us, vs);
  Texel16 out;
  for (int c = 0; c < 4; ++c) out.c[c] = (a.c[c] * (256 - f) + b.c[c] * f + 128u) >> 8;
  return out;
}

}  // namespace tessera::simd
