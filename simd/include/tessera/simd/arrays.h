// Array forms of the four kernel families — coverage, interpolation, texture fetch, shading —
// for tests and benchmarks: the contracts of the array entries of dispatch.h, and their
// scalar twins. Each array entry runs the vector code the renderer's tile kernels run
// (simd/src/coverage-inl.h, interp-inl.h, texture-inl.h, shade-inl.h); each twin runs the
// scalar code the reference renderer runs (fragment.h, texture.h, shade.h), pixel by pixel.
// Both produce identical bits for every input.
//
//   coverage      : Kernels::visibility_triangle  vs  visibilityTriangleTwin
//   interpolation : Kernels::interpolate_row      vs  interpolateRowTwin
//   texture fetch : Kernels::sample_array         vs  sampleArrayTwin
//                   Kernels::volume_array         vs  sampleVolumeArrayTwin
//   shading       : Kernels::shade_array          vs  shadeArrayTwin
//
// Plain pointers and structs only (no vector types). None of these allocates; the array
// kernels use at most a few KiB of stack. Outputs never alias inputs.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tessera/simd/raster.h"
#include "tessera/simd/shade.h"
#include "tessera/simd/texture.h"

namespace tessera::simd {

// ---- coverage: the deferred renderer's visibility pass over one tile.
// For each pixel of `tile` inside t's bounding box whose centre is inside t (top-left rule):
// counts it in tile.coverage_count (when set); if its clamped depth is LESS than the tile's,
// writes the depth and `record` into tile.depth / tile.ids and counts it in
// *tile.pixels_shaded (when set). Other pixels are left as they were. The tile's rows need
// 16 elements of padding past its width (TileTarget) for the vector kernels.
void visibilityTriangleTwin(const TriangleSetup& t, uint32_t record, const TileTarget& tile);

// ---- interpolation: perspective-correct varyings at the centres of pixels (x + i, y),
// i < count: one division w = 1 / (1/w plane) per pixel, then varying/w plane times w, as
// shadeFragment() computes them. Varying first + a of pixel i goes to
// out[a * plane_stride + i], for a < varying_count (first + varying_count <= kVaryingCount).
void interpolateRowTwin(const TriangleSetup& t, int32_t x, int32_t y, int32_t count,
                        int32_t first, int32_t varying_count, float* out, size_t plane_stride);

// ---- texture fetch: sampleTexture(t, u[i], v[i], lod8[i]) for i < count (the view's
// sampler decides nearest / bilinear / trilinear and the wrap modes). Channel c (RGBA,
// 16-bit unorm) of sample i goes to texels[c * plane_stride + i].
void sampleArrayTwin(const TextureView& t, const float* u, const float* v, const int32_t* lod8,
                     size_t count, uint32_t* texels, size_t plane_stride);

// sampleVolume(t, s[i], tc[i], r[i]) for i < count (t a volume), the texels as above.
void sampleVolumeArrayTwin(const TextureView& t, const float* s, const float* tc, const float* r, size_t count,
                           uint32_t* texels, size_t plane_stride);

// ---- shading: Phong shading of opaque fragments, structure of arrays, `count` each.
struct ShadeArrays {
  const float* position[3];  // world-space position
  const float* normal[3];    // interpolated normal, any length (normalised as the renderer does)
  const float* albedo[3];    // linear RGB
  const LightingParams* lighting;
  float ambient_ka[3];       // Ia * ka
  bool srgb;                 // sRGB or linear 8-bit encoding
};
// Per fragment: normalize3(normal), phongLight(), phongCombine() per channel, 8-bit encode,
// packed RGBA8 (R in the low byte, alpha 255) to rgba[i] — shadeFragment()'s Phong path
// for an opaque, untextured front face.
void shadeArrayTwin(const ShadeArrays& in, size_t count, uint32_t* rgba);

}  // namespace tessera::simd
