// The pipeline stages shared by every render path (internal header).
//
//   geometry : draws in submission order, vertex transform, per-vertex lighting (Gouraud)
//   clip     : near/far planes and the guard band, in homogeneous clip space
//   setup    : perspective divide, viewport, 16.8 snap, edge functions with the top-left
//              rule, pixel bounding box, plane equations of depth, 1/w and attribute/w
//   (raster and shading are per path: reference_renderer.cpp, and the fast path)
//
// Everything here is scalar and deterministic; the fast path reuses it or mirrors it exactly.
#pragma once

#include <cstdint>
#include <vector>

#include "tessera/render.h"
#include "tessera/simd/shade.h"
#include "tessera/simd/texture.h"

namespace tessera::pipeline {

// ---- varyings: a fixed layout of per-vertex floats, interpolated perspective-correctly.
enum Varying : int {
  kWorldPos = 0,   // 3: world-space position
  kNormal = 3,     // 3: world-space normal (inverse transpose), unnormalised
  kUv0 = 6,        // 2
  kUv1 = 8,        // 2
  kColor = 10,     // 4: vertex colour RGBA
  kGouraudFront = 14,  // 6: D (RGB), S (RGB) lit with the normal
  kGouraudBack = 20,   // 6: D, S lit with the flipped normal (double-sided materials)
  kVaryingCount = 26,
};

struct ClipVertex {
  float pos[4];  // clip space x, y, z, w
  float v[kVaryingCount];
};

// One (instance, primitive) draw with everything derived from the scene and the options.
struct Draw {
  const Primitive* prim = nullptr;
  const Material* material = nullptr;  // never null (default material)
  glm::mat4 world{1.0f};
  glm::mat3 normal_matrix{1.0f};  // inverse transpose of the world 3x3
  bool mirrored = false;          // det(world) < 0: front faces are clockwise
  bool cull_back = false;
  bool flip_back_normals = false;  // double-sided: back faces shade with -N
  bool has_color = false;
  int texture = -1;                // base colour texture index or -1
  int texcoord = 0;
  simd::SamplerState sampler;
};

// The frame's uniforms: what every stage needs besides the draw.
struct Frame {
  int width = 0, height = 0;
  glm::mat4 view_proj{1.0f};
  glm::vec3 eye{0.0f};
  Shading shading = Shading::kPhong;
  bool srgb = true;
  float ambient_ka[3] = {0, 0, 0};  // Ia * ka per channel
  std::vector<simd::ShadeLight> lights;
  simd::LightingParams lighting{};
  float guard_x = 0, guard_y = 0;  // guard band half-extents in NDC
  // Texture views, one per scene texture, with mip level tables.
  std::vector<std::vector<simd::TexLevel>> tex_levels;
};

// Validates the inputs and derives the Frame and the draws (opaque and masked first, then
// blended, each in submission order). Error: names the offending index or value.
Status prepareFrame(const Scene& scene, const Camera& camera, const RenderOptions& options,
                    const FramebufferView& fb, Frame* frame, std::vector<Draw>* draws);

// The texture view of a draw's base colour texture.
simd::TextureView textureView(const Frame& frame, const Scene& scene, const Draw& draw);

// Vertex stage for one draw: clip position and varyings of every vertex.
void transformVertices(const Frame& frame, const Draw& draw, std::vector<ClipVertex>* out);

// Flat shading's per-face lighting: D and S at the centroid with the face normal.
void faceLighting(const Frame& frame, const Draw& draw, const ClipVertex* const tri[3],
                  bool back_facing, float d[3], float s[3]);

// ---- clipping
inline constexpr int kMaxClipVertices = 3 + 7;  // a triangle against 7 planes

// Clips triangle (a, b, c) against the near and far planes, the guard band and w > 0.
// Returns the polygon's vertex count (0 = nothing left, 3 = unchanged), vertices in out[].
// Sets *clipped when any plane cut it.
int clipTriangle(const Frame& frame, const ClipVertex& a, const ClipVertex& b,
                 const ClipVertex& c, ClipVertex out[kMaxClipVertices], bool* clipped);

// ---- setup
struct Plane {
  float a0;    // value at the plane origin (vertex 0 of the setup)
  float dadx;  // per pixel in x
  float dady;  // per pixel in y
};

inline float evalPlane(const Plane& p, float dx, float dy) {
  return (p.a0 + p.dadx * dx) + p.dady * dy;
}

struct TriangleSetup {
  int32_t x[3], y[3];       // 16.8 fixed point, reordered so that area2 > 0
  int64_t edge_bias[3];     // 0 for top-left edges, -1 otherwise (edge i: vertex i -> i+1)
  int64_t area2;            // twice the area in 1/65536 pixel^2, > 0
  bool back_facing;
  int min_x, min_y, max_x, max_y;  // inclusive pixel bounding box, inside the framebuffer
  float origin_x, origin_y; // vertex 0 in pixels: planes are evaluated at (px+0.5 - origin)
  Plane z;                  // window depth in [0, 1]
  Plane inv_w;              // 1/w
  Plane attr[kVaryingCount];  // varying/w; only those in `attr_mask` are set up
};

// Bit i set: varying i is needed by the shading of this draw.
uint32_t varyingMask(const Frame& frame, const Draw& draw);

// Sets up triangle (a, b, c) (post-clip, w > 0). Returns false when it covers no pixel
// centre's bounding box, is degenerate, or is culled as back-facing (*culled then true).
bool setupTriangle(const Frame& frame, const Draw& draw, const ClipVertex& a,
                   const ClipVertex& b, const ClipVertex& c, uint32_t attr_mask,
                   TriangleSetup* out, bool* culled);

// Edge function of edge i of the setup at 16.8 point (px, py), with its fill-rule bias:
// the point is inside the triangle iff all three are >= 0.
inline int64_t edgeValue(const TriangleSetup& t, int i, int64_t px, int64_t py) {
  const int j = i == 2 ? 0 : i + 1;
  const int64_t dx = int64_t(t.x[j]) - t.x[i];
  const int64_t dy = int64_t(t.y[j]) - t.y[i];
  return dx * (py - t.y[i]) - dy * (px - t.x[i]) + t.edge_bias[i];
}

}  // namespace tessera::pipeline

namespace tessera::pipeline {

// ---- render paths (each clears and fills the whole framebuffer)
void renderReference(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                     const RenderOptions& options, const FramebufferView& fb, RenderStats* stats);

// ---- shared per-fragment helpers
inline void storePixel(const FramebufferView& fb, int x, int y, const uint8_t rgb[3]) {
  uint8_t* p = fb.color + size_t(y) * fb.row_stride + size_t(x) * 4;
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  p[0] = rgb[bgra ? 2 : 0];
  p[1] = rgb[1];
  p[2] = rgb[bgra ? 0 : 2];
  p[3] = 255;
}

}  // namespace tessera::pipeline
