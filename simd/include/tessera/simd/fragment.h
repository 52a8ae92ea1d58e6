// The fragment computation of the reference renderer, one pixel at a time: the scalar twin
// of the raster kernel (raster-inl.h), which reproduces it lane by lane.
//
//   interp    : 1/w plane, one division, every varying/w plane times w
//   texture   : uv at the 2x2 quad's pixels -> derivatives -> LOD -> filtered texel (volumes:
//               (s, t, r) at the pixel -> filtered texel)
//   albedo    : base colour factor * texel * vertex colour; alpha test
//   lighting  : D and S from the face (flat), the vertices (Gouraud) or the pixel (Phong,
//               its normal perturbed by the normal map and its exponent from the
//               shininess map when the draw has them)
//   colour    : Ia*ka*albedo + albedo*D + S, blend, encode to 8 bits
// Does not allocate.
#pragma once

#include <cstdint>

#include "tessera/simd/color.h"
#include "tessera/simd/raster.h"

namespace tessera::simd {

inline float pixelDx(const TriangleSetup& t, int32_t px) { return (float(px) + 0.5f) - t.origin_x; }
inline float pixelDy(const TriangleSetup& t, int32_t py) { return (float(py) + 0.5f) - t.origin_y; }

// Window depth at a pixel centre, clamped to [0, 1] (NaN -> 0).
inline float fragmentDepth(const TriangleSetup& t, int32_t px, int32_t py) {
  float z = evalPlane(t.z, pixelDx(t, px), pixelDy(t, py));
  z = z > 0.0f ? z : 0.0f;
  return z < 1.0f ? z : 1.0f;
}

// The deferred renderer's visibility pass over the pixels x_lo..x_hi, y_lo..y_hi of `tile`
// (inside t's bounding box): pixels inside t whose depth passes LESS take the depth and
// `record`; coverage and passing pixels are counted when the tile asks. The reference's
// rasterize() loop without the shading; returns the pixels that passed.
inline uint64_t visibilityPixels(const TriangleSetup& t, uint32_t record, const TileTarget& tile,
                                 int32_t x_lo, int32_t y_lo, int32_t x_hi, int32_t y_hi) {
  uint64_t shaded = 0;
  for (int32_t py = y_lo; py <= y_hi; ++py) {
    for (int32_t px = x_lo; px <= x_hi; ++px) {
      const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
      if (edgeValue(t, 0, cx, cy) < 0 || edgeValue(t, 1, cx, cy) < 0 || edgeValue(t, 2, cx, cy) < 0)
        continue;
      if (tile.coverage_count) ++tile.coverage_count[size_t(py) * size_t(tile.frame_width) + size_t(px)];
      const size_t i = size_t(py - tile.y0) * size_t(tile.stride) + size_t(px - tile.x0);
      const float z = fragmentDepth(t, px, py);
      if (!(z < tile.depth[i])) continue;
      tile.depth[i] = z;
      tile.ids[i] = record;
      ++shaded;
    }
  }
  return shaded;
}

// uv of varying pair k at a pixel centre; projected: (s/q, t/q) of varyings k, k+1, k+2.
inline void fragmentUv(const TriangleSetup& t, int32_t k, bool projected, int32_t px, int32_t py, float uv[2]) {
  const float dx = pixelDx(t, px), dy = pixelDy(t, py);
  const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
  uv[0] = evalPlane(t.attr[k], dx, dy) * w;
  uv[1] = evalPlane(t.attr[k + 1], dx, dy) * w;
  if (projected) {
    const float q = evalPlane(t.attr[k + 2], dx, dy) * w;
    uv[0] = uv[0] / q;
    uv[1] = uv[1] / q;
  }
}

// The filtered texel of `view` at pixel (px, py), uv from varyings k (fragmentUv): the LOD
// from the uv at the pixel's 2x2 quad.
inline Texel16 fragmentTexel(const TriangleSetup& t, const TextureView& view, int32_t k, bool projected, int32_t px,
                             int32_t py) {
  float uv[2], q00[2], q10[2], q01[2];
  fragmentUv(t, k, projected, px, py, uv);
  const int32_t qx = px & ~1, qy = py & ~1;
  fragmentUv(t, k, projected, qx, qy, q00);
  fragmentUv(t, k, projected, qx + 1, qy, q10);
  fragmentUv(t, k, projected, qx, qy + 1, q01);
  const TexLevel& base = view.levels[0];
  const int32_t lod8 = lodFixed8(q10[0] - q00[0], q10[1] - q00[1], q01[0] - q00[0], q01[1] - q00[1],
                                 base.width, base.height);
  return sampleTexture(view, uv[0], uv[1], lod8);
}

// The texel of volume `view` at pixel (px, py), (s, t, r) from varyings k.
inline Texel16 fragmentVolumeTexel(const TriangleSetup& t, const TextureView& view, int32_t k, int32_t px,
                                   int32_t py) {
  const float dx = pixelDx(t, px), dy = pixelDy(t, py);
  const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
  return sampleVolume(view, evalPlane(t.attr[k], dx, dy) * w, evalPlane(t.attr[k + 1], dx, dy) * w,
                      evalPlane(t.attr[k + 2], dx, dy) * w);
}

// Shades pixel (px, py) of triangle t over the current colour `dst` (RGBA8, R low byte).
// Returns false when the alpha test discards the fragment; else *out is the new colour.
inline bool shadeFragment(const TriangleSetup& t, const DrawParams& p, int32_t px, int32_t py,
                          uint32_t dst, uint32_t* out) {
  const float dx = pixelDx(t, px), dy = pixelDy(t, py);
  const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
  auto varying = [&](int k) { return evalPlane(t.attr[k], dx, dy) * w; };

  float albedo[4] = {p.base_color[0], p.base_color[1], p.base_color[2], p.base_color[3]};
  if (p.texture) {
    const Texel16 texel = p.volume ? fragmentVolumeTexel(t, *p.texture, p.uv_varying, px, py)
                                   : fragmentTexel(t, *p.texture, p.uv_varying, p.uv_projected, px, py);
    for (int c = 0; c < 4; ++c) albedo[c] = albedo[c] * unorm16ToFloat(texel.c[c]);
  }
  if (p.has_color)
    for (int c = 0; c < 4; ++c) albedo[c] = albedo[c] * varying(kColor + c);
  if (p.alpha_mode == AlphaMode::kMask && albedo[3] < p.alpha_cutoff) return false;

  float d[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  switch (p.shading) {
    case ShadingMode::kFlat:
      for (int c = 0; c < 3; ++c) { d[c] = t.flat_d[c]; s[c] = t.flat_s[c]; }
      break;
    case ShadingMode::kGouraud: {
      const int base = (t.back_facing && p.flip_back_normals) ? kGouraudBack : kGouraudFront;
      for (int c = 0; c < 3; ++c) { d[c] = varying(base + c); s[c] = varying(base + 3 + c); }
      break;
    }
    case ShadingMode::kPhong: {
      const float pos[3] = {varying(kWorldPos), varying(kWorldPos + 1), varying(kWorldPos + 2)};
      float n[3] = {varying(kNormal), varying(kNormal + 1), varying(kNormal + 2)};
      normalize3(n);
      if (p.normal_texture) {
        const Texel16 texel = fragmentTexel(t, *p.normal_texture, p.normal_uv_varying, false, px, py);
        const float m[3] = {unorm16ToFloat(texel.c[0]), unorm16ToFloat(texel.c[1]), unorm16ToFloat(texel.c[2])};
        const float tangent[4] = {varying(kTangent), varying(kTangent + 1), varying(kTangent + 2),
                                  varying(kTangent + 3)};
        const float geometric[3] = {n[0], n[1], n[2]};
        perturbNormal(geometric, tangent, m, p.normal_scale, n);
      }
      if (t.back_facing && p.flip_back_normals)
        for (float& c : n) c = -c;
      if (p.shininess_texture) {
        const Texel16 texel = fragmentTexel(t, *p.shininess_texture, p.shininess_uv_varying, false, px, py);
        LightingParams lp = *p.lighting;
        lp.shininess = mappedShininess(lp.shininess, unorm16ToFloat(texel.c[p.shininess_channel]),
                                       p.shininess_bias, p.shininess_scale);
        phongLight(lp, pos, n, d, s);
      } else {
        phongLight(*p.lighting, pos, n, d, s);
      }
      break;
    }
  }
  const uint32_t* encode = srgbEncodeTable();
  const uint32_t* decode = srgbDecodeTable();
  uint32_t rgba = 0xFF000000u;
  for (int c = 0; c < 3; ++c) {
    float color = phongCombine(p.ambient_ka[c], albedo[c], d[c], s[c]);
    if (p.alpha_mode == AlphaMode::kBlend) {
      const uint32_t old = (dst >> (8 * c)) & 255u;
      const float prev = p.srgb ? unorm16ToFloat(decode[old]) : float(old) / 255.0f;
      const float a = clamp01(albedo[3]);
      color = clamp01(color) * a + prev * (1.0f - a);
    }
    const uint32_t byte = p.srgb ? encodeSrgb8(color, encode) : encodeLinear8(color);
    rgba |= byte << (8 * c);
  }
  *out = rgba;
  return true;
}

}  // namespace tessera::simd
