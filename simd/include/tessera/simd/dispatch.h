// Choosing the SIMD kernels: once per renderer, never per triangle or pixel.
//
// Every kernel is compiled for each Highway target this build attains (AVX3_DL, AVX3, AVX2,
// SSE4, SSSE3, and SCALAR with GCC or EMU128 with Clang); the engine asks for one target's
// table of function pointers and calls through it. All targets produce identical bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tessera/simd/arrays.h"
#include "tessera/simd/raster.h"
#include "tessera/simd/setup.h"
#include "tessera/simd/store.h"
#include "tessera/simd/vertex.h"

namespace tessera::simd {

struct Kernels {
  int64_t target;    // the HWY_* bit these were compiled for
  const char* name;  // Highway's name of it, e.g. "AVX3_DL"
  // Draws triangle t into the part of `tile` its bounding box covers (forward shading).
  void (*raster_triangle)(const TriangleSetup& t, const DrawParams& p, const TileTarget& tile);
  // Deferred shading of opaque triangles, which gives the same bytes: visibility_triangle
  // does coverage and depth only and records `record` as the pixel's visible triangle;
  // resolve_tile then shades each recorded pixel once (records[id] drawn with
  // params[record_draw[id]]) and clears the ids back to kNoRecord.
  void (*visibility_triangle)(const TriangleSetup& t, uint32_t record, const TileTarget& tile);
  void (*resolve_tile)(const TriangleSetup* records, const uint32_t* record_draw,
                       const DrawParams* params, const TileTarget& tile);
  // indicesBelow() of vertex.h: whether every index of a draw names one of its vertices.
  bool (*indices_below)(const uint32_t* indices, size_t count, uint32_t bound);
  // The vertex stage (vertex.h): records of vertices 0 .. count - 1 of `in`, as the engine's
  // scalar transformVertices() writes them without Gouraud lighting.
  void (*transform_vertices)(const VertexUniforms& u, const VertexStreams& in, size_t count,
                             const VertexRecords& out);
  // The screen-space cull ahead of set-up (setup.h): codes[i] = cullTriangle() of triangle
  // i, whose vertex indices are indices[3 i .. 3 i + 2]; with `boxes`, boxes[i] = its box
  // when kept (kCullSetup), anything else otherwise.
  void (*cull_triangles)(const uint32_t* indices, size_t count, const ScreenVertices& v,
                         const CullParams& p, uint8_t* codes, CullBox* boxes);
  // Set-up of a run of triangles: setupTriangles() of setup.h, the same bits (the integer
  // half in lanes of triangles, then each one's planes with the words of its records in
  // lanes). May read kSetupPlanesOverread words past each record, and write unused planes
  // among the first kSetupPlanesWritten.
  size_t (*setup_triangles)(const SetupRecords& s, const TriangleVertices* tris, size_t n, const CullParams& p,
                            TriangleSetup* out, uint8_t* kept);
  // A framebuffer row: storeRowTwin() of store.h, the same bytes. With `stream`, dst's whole
  // 64-byte lines get streaming stores (when dst is 4-byte aligned): call streamFence()
  // before publishing them.
  void (*store_row)(uint8_t* dst, const uint8_t* src, size_t count, bool swap_rb, bool stream);
  // Array forms of the kernel families, for tests and benchmarks against their scalar twins
  // (contracts and twins in arrays.h). Each runs the code the tile kernels above run; the
  // coverage family's array form is visibility_triangle itself.
  void (*interpolate_row)(const TriangleSetup& t, int32_t x, int32_t y, int32_t count, int32_t first,
                          int32_t varying_count, float* out, size_t plane_stride);
  void (*sample_array)(const TextureView& t, const float* u, const float* v, const int32_t* lod8,
                       size_t count, uint32_t* texels, size_t plane_stride);
  void (*volume_array)(const TextureView& t, const float* s, const float* tc, const float* r, size_t count,
                       uint32_t* texels, size_t plane_stride);
  void (*shade_array)(const ShadeArrays& in, size_t count, uint32_t* rgba);
  // Array forms of the vector math, for tests and benchmarks against the scalar twins.
  void (*pow_array)(const float* x, float n, float* out, size_t count);
  // detPow(x[i], n[i]): each element with its own exponent (shininess maps).
  void (*pow_lanes_array)(const float* x, const float* n, float* out, size_t count);
  void (*log2_array)(const float* x, float* out, size_t count);
  void (*exp2_array)(const float* x, float* out, size_t count);
  // unorm16ToFloat() of color.h for each x[i] < 2^16 (the texel scale of the tile kernels).
  void (*unorm16_array)(const uint32_t* x, float* out, size_t count);
  // The HWY_TARGET the above were compiled for, reported from inside the code.
  int64_t (*compiled_target)();
};

// The kernels of `target`, or null when this build lacks it or the CPU cannot run it.
const Kernels* kernelsFor(int64_t target);
// The best target the CPU supports.
const Kernels& bestKernels();
// Targets compiled into this build and supported by this CPU, best first.
std::vector<int64_t> availableTargets();
// Targets compiled into this build, best first.
std::vector<int64_t> compiledTargets();
// Highway's name of a target bit ("AVX2", ...).
const char* targetName(int64_t target);

}  // namespace tessera::simd
