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

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

#include "tessera/render.h"
#include "tessera/simd/dispatch.h"
#include "tessera/simd/raster.h"
#include "tessera/simd/setup.h"

namespace tessera::pipeline {

using simd::kColor;
using simd::kGouraudBack;
using simd::kGouraudFront;
using simd::kNormal;
using simd::kProjectedPerVertex;
using simd::kProjectedPhong;
using simd::kTangent;
using simd::kUv0;
using simd::kUv1;
using simd::kVaryingCount;
using simd::kWorldPos;
using simd::Plane;
using simd::TriangleSetup;

// ---- scratch memory
// std::allocator over the application's Allocator hooks (render.h); 64-byte aligned blocks
// so that tile rows and records start on cache lines. Throws std::bad_alloc when the hooks
// give nothing (render() turns that into "out of memory").
template <class T>
struct ScratchAllocator {
  using value_type = T;
  static constexpr size_t kAlignment = alignof(T) > 64 ? alignof(T) : 64;
  const Allocator* hooks = nullptr;  // null or without functions: operator new

  ScratchAllocator() = default;
  ScratchAllocator(const Allocator* h) : hooks(h) {}  // implicit: Scratch<T> v(hooks)
  template <class U>
  ScratchAllocator(const ScratchAllocator<U>& o) : hooks(o.hooks) {}
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    void* p = hooks && hooks->allocate ? hooks->allocate(hooks->user, bytes, kAlignment)
                                       : ::operator new(bytes, std::align_val_t(kAlignment), std::nothrow);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (hooks && hooks->deallocate) hooks->deallocate(hooks->user, p, n * sizeof(T), kAlignment);
    else ::operator delete(p, std::align_val_t(kAlignment));
  }
  template <class U>
  bool operator==(const ScratchAllocator<U>& o) const { return hooks == o.hooks; }
  template <class U>
  bool operator!=(const ScratchAllocator<U>& o) const { return hooks != o.hooks; }
};
template <class T>
using Scratch = std::vector<T, ScratchAllocator<T>>;

template <class T>
size_t scratchBytes(const Scratch<T>& v) { return v.capacity() * sizeof(T); }

// At least n elements in v, which never shrinks: for buffers written before they are read, so
// that sizes changing from one use to the next (draw groups, batches) do not value-initialize
// the difference each time — Buggy's two draw groups had ~6 MB of set-up records zero-filled
// per frame on the calling thread (~0.2 ms, at any thread count).
template <class T>
void growTo(Scratch<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}
// The same, new elements copies of `fill` (for elements that own memory of their own).
template <class T>
void growTo(Scratch<T>& v, size_t n, const T& fill) {
  if (v.size() < n) v.resize(n, fill);
}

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

// The varyings whose planes a draw's set-up makes, in slot order (varyingMask's bits).
struct VaryingList {
  uint8_t slots[kVaryingCount];
  uint32_t count = 0;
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
  // The base colour texture's coordinates from `projector` (TextureRef): (s/q, t/q) when
  // projected, (s, t, r) for a volume (then `projected` is set too: the same varying slots).
  bool projected = false;
  bool volume = false;
  glm::mat4 projector{1.0f};
  // Phong shading's normal map: texture index or -1 (none, or the primitive lacks tangents
  // or the texcoord set), its texcoord set and sampler.
  int normal_texture = -1;
  int normal_texcoord = 0;
  simd::SamplerState normal_sampler;
  // Phong shading's shininess map: texture index or -1 (none, or the primitive lacks the
  // texcoord set), its texcoord set and sampler.
  int shininess_texture = -1;
  int shininess_texcoord = 0;
  simd::SamplerState shininess_sampler;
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
  std::vector<int32_t> tex_depth;  // per scene texture: 1, or a volume's slices
};

// Where a frame's projected texture coordinates (s, t, q) live (simd/raster.h).
inline int projectedSlot(const Frame& frame) {
  return frame.shading == Shading::kPhong ? kProjectedPhong : kProjectedPerVertex;
}

// Validates the inputs and derives the Frame and the draws (opaque and masked first, then
// blended, each in submission order). Error: names the offending index or value. Without
// check_indices the vertex indices are left to the caller (the fast path scans them in
// parallel, and names a bad one with checkIndices()).
Status prepareFrame(const Scene& scene, const Camera& camera, const RenderOptions& options,
                    const FramebufferView& fb, Frame* frame, std::vector<Draw>* draws,
                    bool check_indices = true);
// prepareFrame's error for the first primitive, in instance order, with an index out of range.
Status checkIndices(const Scene& scene);
// True when indices[0 .. count) are all below `vertices`: with `kernels` their
// indices_below, else the scalar twin.
inline bool indicesInRange(const uint32_t* indices, size_t count, size_t vertices,
                           const simd::Kernels* kernels = nullptr) {
  if (vertices > UINT32_MAX) return true;
  return kernels ? kernels->indices_below(indices, count, uint32_t(vertices))
                 : simd::indicesBelow(indices, count, uint32_t(vertices));
}

// A draw's texture views, those it has: its base colour texture's, its normal map's and its
// shininess map's (linear data).
struct DrawViews {
  simd::TextureView base, normal, shininess;
  DrawViews() = default;
  DrawViews(const Frame& frame, const Scene& scene, const Draw& draw);
};

// The pixel computation's parameters for a draw; `views` must outlive them.
simd::DrawParams drawParams(const Frame& frame, const Draw& draw, const DrawViews& views);

// Perspective divide, viewport and 16.8 snap of v (fills sx, sy, z, q).
void projectVertex(const Frame& frame, ClipVertex* v);

// Vertex stage: clip position, window position and varyings of a draw's vertices
// [first, last), written to out[0 .. last - first). With `kernels`, the same bytes from
// their transform_vertices (the fast path); null: scalar, vertex by vertex (the reference).
void transformVertices(const Frame& frame, const Draw& draw, size_t first, size_t last,
                       ClipVertex* out, const simd::Kernels* kernels = nullptr);

// The fast path's vertex stage when set-up reads set-up records (setupFromRecords): of
// vertices [first, last), the set-up records (setupRecord's bytes, list.count <=
// simd::kMaxSetupSlots varyings below kGouraudFront) to records[0 ..] and the cull's
// x, y, outcode triples to screen[0 ..], without full vertices.
void transformToRecords(const Frame& frame, const Draw& draw, size_t first, size_t last,
                        const VaryingList& list, float* records, uint32_t* screen,
                        const simd::Kernels& kernels);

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

// The frame and face-culling rules of a draw, as setupEdges and cull_triangles take them.
simd::CullParams cullParams(const Frame& frame, const Draw& draw);

// The varyings of a varyingMask(), in increasing slot order.
VaryingList varyingList(uint32_t mask);

// What set-up reads of a vertex, in the layout of the vertex kernel's set-up records
// (simd/vertex.h): sx, sy (int32 bits), z, q, then v[list.slots[k]] * q — the products
// set-up begins with. Writes kSetupHead + list.count words.
void setupRecord(const ClipVertex& v, const VaryingList& list, float* out);

// Whether a draw's set-up can read set-up records instead of full vertices: Phong shading,
// without a normal map or a projected texture (flat lighting reads the unclipped vertices'
// world positions, and Gouraud's varyings, the tangents and projected uv are made after the
// vertex kernel), and at most simd::kMaxSetupSlots varyings (not both uv sets and colour: a
// shininess map on the uv set the base colour texture does not read).
inline bool setupFromRecords(const Frame& frame, const Draw& draw) {
  return frame.shading == Shading::kPhong && draw.normal_texture < 0 && !draw.projected &&
         size_t(__builtin_popcount(varyingMask(frame, draw))) <= simd::kMaxSetupSlots;
}

// Sets up the triangle with set-up records (a, b, c) (post-clip, w > 0). Returns false when
// it covers no pixel centre (tested exactly when its box has at most 2x2 centres), is
// degenerate, or is culled as back-facing.
// flat_ds is not filled (see faceLighting). covers_a_centre: the caller knows it covers one
// (cull_triangles said so), which skips the test.
bool setupTriangle(const Frame& frame, const Draw& draw, const float* a, const float* b, const float* c,
                   const VaryingList& list, TriangleSetup* out, bool covers_a_centre = false);
// The same from full vertices.
bool setupTriangle(const Frame& frame, const Draw& draw, const ClipVertex& a,
                   const ClipVertex& b, const ClipVertex& c, const VaryingList& list,
                   TriangleSetup* out, bool covers_a_centre = false);

// The most setups one input triangle can give (its clipped polygon as a fan).
inline constexpr size_t kMaxSetupsPerTriangle = kMaxClipVertices - 2;

// Triangle counts of a stretch of the front end; summed into RenderStats in order.
struct SetupCounts {
  uint64_t in = 0, culled = 0, clipped = 0, drawn = 0;
  void addTo(RenderStats* s) const {
    s->triangles_in += in;
    s->triangles_culled += culled;
    s->triangles_clipped += clipped;
    s->triangles_drawn += drawn;
  }
};

// The most setups a triangle with cull code `code` can give: none when dropped, one when
// inside the clip volume (clipTriangle returns it whole), else what clipping may make.
inline size_t setupSlots(uint8_t code) {
  return code == simd::kCullDrop ? 0 : code == simd::kCullSetup ? 1 : kMaxSetupsPerTriangle;
}

// A draw's transformed vertices as set-up reads them: vertex first_vertex + i (a window
// holding every vertex the triangles use) is full[i], or, without full vertices, the set-up
// record at records + i * stride (kSetupHead + varyingList().count words; see
// setupFromRecords; the records are followed by simd::kSetupPlanesOverread readable words).
// A triangle to be clipped then has its three vertices transformed again with `kernels`,
// which gives the bytes the full vertices would have held; the others are set up by
// kernels->setup_triangles (setupRecordTriangles).
struct SetupVertices {
  const ClipVertex* full = nullptr;
  const float* records = nullptr;
  size_t stride = 0;
  size_t first_vertex = 0;
  const simd::Kernels* kernels = nullptr;
};

// The front end after the vertex stage, for triangles [first, last) of a draw: clips, sets
// up and culls each triangle in index order and fills flat lighting. The setups that reach
// the rasterizer go to out[], in order (a clipped triangle may give several). Stops before a
// triangle when fewer slots of `capacity` remain than it may use: kMaxSetupsPerTriangle, or
// with codes setupSlots(). Returns the first triangle not done (last when all are); *count
// receives the setups written.
// `codes`, when given, are cull_triangles' codes of triangles [first, last): those marked
// kCullDrop are counted as culled without being looked at again.
size_t setupTriangles(const Frame& frame, const Draw& draw, const SetupVertices& verts, size_t first,
                      size_t last, TriangleSetup* out, size_t capacity, size_t* count,
                      SetupCounts* counts, const uint8_t* codes = nullptr);
// setupTriangles() of the one triangle of vertices tri_vertices[0..2] (the draw's indices)
// with cull code `code` (kCullClip when unknown) and the draw's varyingList(): returns the
// setups written to out[] (at most setupSlots(code)).
size_t setupTriangle(const Frame& frame, const Draw& draw, const SetupVertices& verts, const VaryingList& list,
                     const uint32_t* tri_vertices, uint8_t code, TriangleSetup* out, SetupCounts* counts);
// Triangles tris[0 .. n) of a draw, each inside the clip volume and covering a pixel centre
// if its box does (cull code kCullSetup), from set-up records (verts.records): setupTriangle()
// of each, with verts.kernels' setup_triangles when given (the same bytes). kept[k]: whether
// tris[k] was set up; returns the setups written to out[] (room for n), in order.
size_t setupRecordTriangles(const Frame& frame, const Draw& draw, const SetupVertices& verts, const VaryingList& list,
                            const simd::TriangleVertices* tris, size_t n, TriangleSetup* out, uint8_t* kept);

// Stage timings: lap() returns the wall-clock milliseconds since the previous lap.
class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// ---- render paths (each clears and fills the whole framebuffer)
// Their scratch memory, kept by a RenderContext from frame to frame.
struct ReferenceScratch {
  explicit ReferenceScratch(const Allocator* hooks) : verts(hooks), depth(hooks) {}
  Scratch<ClipVertex> verts;
  Scratch<float> depth;
  size_t bytes() const { return scratchBytes(verts) + scratchBytes(depth); }
};
struct FastArena;  // fast_renderer.cpp
struct FastArenaDeleter {
  void operator()(FastArena* arena) const;
};
using FastArenaPtr = std::unique_ptr<FastArena, FastArenaDeleter>;
FastArenaPtr makeFastArena(const Allocator* hooks);
size_t fastArenaBytes(const FastArena& arena);

void renderReference(ReferenceScratch& scratch, const Scene& scene, const Frame& frame,
                     const std::vector<Draw>& draws, const RenderOptions& options,
                     const FramebufferView& fb, RenderStats* stats);
// Fails, with the framebuffer untouched, when a draw's vertex index is out of range.
Status renderFast(FastArena& arena, const Scene& scene, const Frame& frame,
                  const std::vector<Draw>& draws, const RenderOptions& options,
                  const FramebufferView& fb, const simd::Kernels& kernels, RenderStats* stats);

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
