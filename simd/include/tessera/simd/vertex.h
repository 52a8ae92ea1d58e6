// The vertex stage kernel (Kernels::transform_vertices): clip position, clip outcode,
// window position and the geometric varyings of a run of vertices, N per vector.
//
// The scalar definition is the engine's transformVertices() (engine/src/geometry.cpp, with
// clipOutcode() of clip.cpp and projectVertex() of setup.cpp); the kernel reproduces it
// operation for operation, so both write the same bytes. Per vertex, in float:
//
//   world  = W * (p, 1)   per row r: (W[0][r] px + W[1][r] py) + (W[2][r] pz + W[3][r])
//   clip   = VP * world   per row r: (VP[0][r] wx + VP[1][r] wy) + (VP[2][r] wz + VP[3][r] ww)
//                         (glm 0.9.9's mat4 * vec4 without its SIMD path; M[c][r] is
//                         column c, row r, m[4 c + r] in memory)
//   normal = N * n        per row r: (N[0][r] nx + N[1][r] ny) + N[2][r] nz
//   outcode: kOutcodeNonFinite if some clip coordinate is NaN or Inf, else bit k set when
//            plane k's distance is < 0: z + w, w - z, gx w - x, gx w + x, gy w - y, gy w + y,
//            w - 1e-30
//   q = 1 / w, sx = snap((x q) hw + hw), sy = snap(hh - (y q) hh), z = (z q) 0.5 + 0.5,
//   hw = width * 0.5, hh = height * 0.5, snap(v) = round-half-even(clamp(v) * 256) with
//   clamp(v) = min(max(v, -32768), 49152), NaN -> -32768 (the 16.8 fixed point of setup)
//   varyings: world xyz, normal, uv0, uv1, colour RGBA at their kVarying slots (raster.h),
//             every other varying (Gouraud colours) 0
//
// Plain pointers only. Does not allocate; uses about 3 KiB of stack (AVX-512).
#pragma once

#include <cstddef>
#include <cstdint>

#include "tessera/simd/raster.h"

namespace tessera::simd {

// Outcode bits (the engine's clipOutcode()).
inline constexpr uint32_t kOutcodePlaneCount = 7;          // bits 0..6, in the order above
inline constexpr uint32_t kOutcodeNonFinite = 1u << 31;    // alone: a NaN or Inf coordinate

// What is the same for every vertex of a draw.
struct VertexUniforms {
  float world[16];          // 4x4, column-major (glm's layout)
  float view_proj[16];      // 4x4, column-major
  float normal_matrix[9];   // 3x3, column-major: inverse transpose of world's 3x3
  float guard_x, guard_y;   // guard band half-extents in NDC
  int32_t width, height;    // viewport, pixels
};

// The inputs of vertices 0 .. count - 1, interleaved (arrays of glm::vec3 / vec2 / vec4).
struct VertexStreams {
  const float* positions;   // 3 floats per vertex; never null
  const float* normals;     // 3 per vertex, or null: normal (0, 0, 0)
  const float* uv0;         // 2 per vertex, or null: (0, 0)
  const float* uv1;         // 2 per vertex, or null: (0, 0)
  const float* colors;      // 4 per vertex, or null: (0, 0, 0, 0)
};

// Where vertex i's record goes: base + i * stride floats, a fixed layout of 4-byte words
// (the engine's ClipVertex, which static_asserts it). The kernel writes every word of each
// record and nothing between records.
enum VertexRecordWord : uint32_t {
  kRecordPos = 0,                               // clip x, y, z, w
  kRecordVaryings = 4,                          // kVaryingCount floats
  kRecordSx = kRecordVaryings + kVaryingCount,  // int32 16.8 window x
  kRecordSy,                                    // int32 16.8 window y
  kRecordZ,                                     // float window depth
  kRecordQ,                                     // float 1 / w
  kRecordOutcode,                               // uint32
  kRecordWords,
};
//
// Two more outputs serve the fast path, whose set-up reads only a few words of a vertex: a
// compact set-up record (written when `setup` is not null), vertex i's at
// setup + i * (kSetupHead + slot_count) floats,
//
//   sx, sy (int32 16.8), z, q, then varying[slots[k]] * q for k < slot_count
//
// (the products set-up forms first: engine setup.cpp), and the cull's screen triple
// (written when `screen` is not null) x = sx, y = sy, outcode at screen + 3 i. `base` may
// be null when only these are wanted.
inline constexpr size_t kSetupHead = 4;       // sx, sy, z, q
inline constexpr size_t kMaxSetupSlots = 12;  // world position, normal, one uv set, colour
struct VertexRecords {
  float* base = nullptr;
  size_t stride = kRecordWords;  // in floats, >= kRecordWords
  float* setup = nullptr;
  uint8_t slots[kMaxSetupSlots] = {};  // varyings below kGouraudFront (the kernel's own)
  uint32_t slot_count = 0;
  uint32_t* screen = nullptr;
};

// The check of a draw's vertex indices before anything reads vertices through them
// (Kernels::indices_below): true when indices[0 .. count) are all below `bound`.
inline bool indicesBelow(const uint32_t* indices, size_t count, uint32_t bound) {
  bool out_of_range = false;
  for (size_t i = 0; i < count; ++i) out_of_range |= indices[i] >= bound;
  return !out_of_range;
}

}  // namespace tessera::simd
