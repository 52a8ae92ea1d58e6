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
#include "tessera/simd/dispatch.h"
#include "tessera/simd/raster.h"

namespace tessera::pipeline {

using simd::kColor;
using simd::kGouraudBack;
using simd::kGouraudFront;
using simd::kNormal;
using simd::kUv0;
using simd::kUv1;
using simd::kVaryingCount;
using simd::kWorldPos;
using simd::Plane;
using simd::TriangleSetup;

struct ClipVertex {
  float pos[4];  // clip space x, y, z, w
  float v[kVaryingCount];
  // The window position, set by projectVertex() (valid once the vertex is inside the clip
  // volume): 16.8 fixed-point x and y, window depth, 1/w.
  int32_t sx, sy;
  float z, q;
  uint32_t outcode;  // clip planes the vertex is outside of (clipOutcode)
  ClipVertex() {}  // left uninitialised: vertex arrays are resized every draw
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

// The pixel computation's parameters for a draw; `texture` (the draw's view, or null when
// untextured) must outlive them.
simd::DrawParams drawParams(const Frame& frame, const Draw& draw, const simd::TextureView* texture);

// Perspective divide, viewport and 16.8 snap of v (fills sx, sy, z, q).
void projectVertex(const Frame& frame, ClipVertex* v);

// Vertex stage for one draw: clip position and varyings of every vertex.
void transformVertices(const Frame& frame, const Draw& draw, std::vector<ClipVertex>* out);

// Flat shading's per-face lighting: D and S at the centroid with the face normal.
void faceLighting(const Frame& frame, const Draw& draw, const ClipVertex* const tri[3],
                  bool back_facing, float d[3], float s[3]);

// ---- clipping
inline constexpr int kMaxClipVertices = 3 + 7;  // a triangle against 7 planes
inline constexpr uint32_t kNonFinite = 1u << 31;  // outcode bit: a NaN or Inf coordinate

// Bit k set: v is outside clip plane k (near, far, the guard band, w > 0); kNonFinite for
// NaN/Inf positions. Computed once per vertex by transformVertices.
uint32_t clipOutcode(const Frame& frame, const ClipVertex& v);

// Clips triangle (a, b, c) (outcodes set) against the near and far planes, the guard band
// and w > 0.
// Returns the polygon's vertex count (0 = nothing left), vertices in out[] (projected) —
// except when no plane cuts it: then *clipped is false, it returns 3 and out[] is not
// written (use a, b, c).
int clipTriangle(const Frame& frame, const ClipVertex& a, const ClipVertex& b,
                 const ClipVertex& c, ClipVertex out[kMaxClipVertices], bool* clipped);

// ---- setup
// Bit i set: varying i is needed by the shading of this draw.
uint32_t varyingMask(const Frame& frame, const Draw& draw);

// Sets up triangle (a, b, c) (post-clip, w > 0). Returns false when it covers no pixel
// centre's bounding box, is degenerate, or is culled as back-facing (*culled then true).
// flat_ds is not filled (see faceLighting).
bool setupTriangle(const Frame& frame, const Draw& draw, const ClipVertex& a,
                   const ClipVertex& b, const ClipVertex& c, uint32_t attr_mask,
                   TriangleSetup* out, bool* culled);

}  // namespace tessera::pipeline

namespace tessera::pipeline {

// ---- the geometry front end shared by every path
// Transforms a draw's vertices (into *verts), clips, sets up and culls each triangle in
// index order, fills flat lighting, counts stats, and calls emit(setup) for each triangle
// that reaches the rasterizer (a clipped triangle may give several). Each setup is written
// into slot() — the caller's storage — which is asked again after every emit.
template <class Slot, class Emit>
void forEachSetupTriangle(const Frame& frame, const Draw& draw, std::vector<ClipVertex>* verts,
                          RenderStats* stats, Slot&& slot, Emit&& emit) {
  transformVertices(frame, draw, verts);
  const uint32_t mask = varyingMask(frame, draw);
  const std::vector<uint32_t>& idx = draw.prim->indices;
  TriangleSetup* setup = &slot();
  for (size_t i = 0; i + 2 < idx.size(); i += 3) {
    ++stats->triangles_in;
    const ClipVertex* tri[3] = {&(*verts)[idx[i]], &(*verts)[idx[i + 1]], &(*verts)[idx[i + 2]]};
    ClipVertex poly[kMaxClipVertices];
    bool clipped = false;
    const int n = clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
    if (clipped) ++stats->triangles_clipped;
    bool drew = false;
    float flat[2][6];            // flat lighting (D, S) of this face, front and back side
    bool flat_done[2] = {false, false};
    for (int k = 1; k + 1 < n; ++k) {  // the clipped polygon as a fan
      bool culled = false;
      const ClipVertex& a = clipped ? poly[0] : *tri[0];
      const ClipVertex& b = clipped ? poly[k] : *tri[1];
      const ClipVertex& c = clipped ? poly[k + 1] : *tri[2];
      if (!setupTriangle(frame, draw, a, b, c, mask, setup, &culled)) continue;
      if (frame.shading == Shading::kFlat) {  // once per face, from the unclipped triangle
        const int side = setup->back_facing ? 1 : 0;
        if (!flat_done[side]) faceLighting(frame, draw, tri, side, flat[side], flat[side] + 3);
        flat_done[side] = true;
        for (int i = 0; i < 3; ++i) {
          setup->flat_d[i] = flat[side][i];
          setup->flat_s[i] = flat[side][3 + i];
        }
      }
      ++stats->triangles_drawn;
      drew = true;
      emit(*setup);
      setup = &slot();
    }
    if (!drew) ++stats->triangles_culled;
  }
}

// ---- render paths (each clears and fills the whole framebuffer)
void renderReference(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                     const RenderOptions& options, const FramebufferView& fb, RenderStats* stats);
void renderFast(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                const RenderOptions& options, const FramebufferView& fb,
                const simd::Kernels& kernels, RenderStats* stats);

// ---- framebuffer access (RGBA8 packed with R in the low byte, as the kernels produce it)
inline uint8_t* pixelAddress(const FramebufferView& fb, int x, int y) {
  return fb.color + size_t(y) * fb.row_stride + size_t(x) * 4;
}
inline void storePixel(const FramebufferView& fb, int x, int y, uint32_t rgba) {
  uint8_t* p = pixelAddress(fb, x, y);
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  p[0] = uint8_t(rgba >> (bgra ? 16 : 0));
  p[1] = uint8_t(rgba >> 8);
  p[2] = uint8_t(rgba >> (bgra ? 0 : 16));
  p[3] = uint8_t(rgba >> 24);
}
inline uint32_t loadPixel(const FramebufferView& fb, int x, int y) {
  const uint8_t* p = pixelAddress(fb, x, y);
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  return uint32_t(p[bgra ? 2 : 0]) | uint32_t(p[1]) << 8 | uint32_t(p[bgra ? 0 : 2]) << 16 |
         uint32_t(p[3]) << 24;
}
inline float* depthRow(const FramebufferView& fb, int y) {
  return reinterpret_cast<float*>(reinterpret_cast<uint8_t*>(fb.depth) + size_t(y) * fb.depth_row_stride);
}

}  // namespace tessera::pipeline
