// What the raster kernels consume: one set-up triangle, the draw's shading parameters and a
// tile to draw into. Plain structs only — no vector types cross this boundary — so engine/
// fills them and simd/ never sees the scene.
//
// The per-pixel computation is defined by the reference renderer (engine/src/
// reference_renderer.cpp); every kernel here reproduces it operation for operation.
#pragma once

#include <cstdint>

#include "tessera/simd/shade.h"
#include "tessera/simd/texture.h"

namespace tessera::simd {

// A fixed layout of per-vertex floats, interpolated perspective-correctly.
enum Varying : int {
  kWorldPos = 0,       // 3: world-space position
  kNormal = 3,         // 3: world-space normal (inverse transpose), unnormalised
  kUv0 = 6,            // 2
  kUv1 = 8,            // 2
  kColor = 10,         // 4: vertex colour RGBA
  kGouraudFront = 14,  // 6: D (RGB), S (RGB) lit with the normal
  kGouraudBack = 20,   // 6: D, S lit with the flipped normal (double-sided materials)
  // 4: world tangent xyz and handedness (normal-mapped draws, Phong shading only: it shares
  // the Gouraud slots, which only Gouraud shading reads)
  kTangent = kGouraudFront,
  // 3: a projected texture's (s, t, q) (DrawParams::uv_projected), where the shading mode
  // keeps nothing else: the Gouraud back slots in Phong shading, the normal's in flat and
  // Gouraud shading (lit per face or vertex before it is written)
  kProjectedPhong = kGouraudBack,
  kProjectedPerVertex = kNormal,
  kVaryingCount = 26,
};

struct Plane {
  float a0;    // value at the plane origin (vertex 0 of the setup)
  float dadx;  // per pixel in x
  float dady;  // per pixel in y
};

// The one order of operations in which every path evaluates a plane at a pixel centre,
// dx = (px + 0.5) - origin_x, dy = (py + 0.5) - origin_y.
inline float evalPlane(const Plane& p, float dx, float dy) {
  return (p.a0 + p.dadx * dx) + p.dady * dy;
}

struct TriangleSetup {
  int32_t x[3], y[3];       // 16.8 fixed point, ordered so that area2 > 0
  int64_t edge_bias[3];     // 0 for top-left edges, -1 otherwise (edge i: vertex i -> i+1)
  int64_t area2;            // twice the area in 1/65536 pixel^2, > 0
  int32_t back_facing;       // 0 or 1 (32 bits so that kernels can gather it)
  int32_t min_x, min_y, max_x, max_y;  // inclusive pixel bounding box, inside the framebuffer
  float origin_x, origin_y; // vertex 0 in pixels
  Plane z;                  // window depth in [0, 1]
  Plane inv_w;              // 1/w
  Plane attr[kVaryingCount];  // varying/w; only those the draw needs are set up
  float flat_d[3], flat_s[3];  // flat shading: D and S of the face (front or back as drawn)
};

// Edge function of edge i at 16.8 point (px, py), with its fill-rule bias: the point is
// inside the triangle iff all three are >= 0. 64-bit: |value| < 2^50 within the guard band.
inline int64_t edgeValue(const TriangleSetup& t, int i, int64_t px, int64_t py) {
  const int j = i == 2 ? 0 : i + 1;
  const int64_t dx = int64_t(t.x[j]) - t.x[i];
  const int64_t dy = int64_t(t.y[j]) - t.y[i];
  return dx * (py - t.y[i]) - dy * (px - t.x[i]) + t.edge_bias[i];
}

enum class ShadingMode : uint8_t { kFlat, kGouraud, kPhong };
enum class AlphaMode : uint8_t { kOpaque, kMask, kBlend };

// Everything about a draw that the pixel computation needs besides the triangle.
struct DrawParams {
  ShadingMode shading = ShadingMode::kPhong;
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  bool has_color = false;           // multiply albedo by the kColor varyings
  bool flip_back_normals = false;   // double-sided: back faces shade with -N
  bool srgb = true;                 // output encoding (and blend decoding)
  float alpha_cutoff = 0.5f;
  float base_color[4] = {1, 1, 1, 1};
  float ambient_ka[3] = {0, 0, 0};  // Ia * ka
  const LightingParams* lighting = nullptr;
  const TextureView* texture = nullptr;  // null: untextured
  int32_t uv_varying = kUv0;
  // Projective texturing: the texture's uv are (s/q, t/q) of varyings uv_varying .. + 2,
  // divided per pixel.
  bool uv_projected = false;
  // A volume texture (TextureView::depth > 1): sampled at (s, t, r) of varyings
  // uv_varying .. + 2, without division and without LOD (sampleVolume).
  bool volume = false;
  // Phong shading's normal map (perturbNormal, shade.h), null: none; its uv and its x/y scale.
  const TextureView* normal_texture = nullptr;
  int32_t normal_uv_varying = kUv0;
  float normal_scale = 1.0f;
  // Phong shading's shininess map, null: none; its uv, the channel read (0..3: RGBA) and
  // the exponent mappedShininess(lighting->shininess, channel, bias, scale) (shade.h).
  const TextureView* shininess_texture = nullptr;
  int32_t shininess_uv_varying = kUv0;
  int32_t shininess_channel = 0;
  float shininess_bias = 0.0f, shininess_scale = 1.0f;
};

inline constexpr uint32_t kNoRecord = 0xFFFFFFFFu;

// A tile of the frame: colour as packed RGBA8 (R in the low byte), depth as float.
// Pixel (x, y) of the frame, for x0 <= x < x0 + width and y0 <= y < y0 + height, is at
// index (y - y0) * stride + (x - x0). Rows have at least 16 elements of padding past width,
// so kernels may load and store whole vectors at the end of a row (masked lanes keep
// their values).
struct TileTarget {
  uint32_t* color;
  float* depth;
  uint32_t* ids;                   // deferred shading: record index per pixel, or kNoRecord
  int32_t x0, y0, width, height, stride;
  uint32_t* coverage_count;        // optional, frame-sized (frame_width per row)
  int32_t frame_width;
  uint64_t* pixels_shaded;         // incremented per fragment that passes the depth test
  int32_t only_draw = -1;          // deferred shading: the draw of every record when they are
                                   // all of one (no per-pixel draw lookup), else -1
};

}  // namespace tessera::simd
