// Vertex family: the vertex stage N vertices per vector — the engine's transformVertices()
// minus Gouraud lighting, lane by lane in its exact order of operations (vertex.h lists
// them: glm's mat4 * vec4 and mat3 * vec3, clipOutcode(), projectVertex()).
//
// Inputs are interleaved (LoadInterleaved*), and so are the outputs: each vertex's record is
// written as 4-word quads, transposed from the lanes through a small stack buffer
// (StoreInterleaved4; StoreRecords).
#if defined(TESSERA_SIMD_VERTEX_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_VERTEX_INL_H_
#undef TESSERA_SIMD_VERTEX_INL_H_
#else
#define TESSERA_SIMD_VERTEX_INL_H_
#endif

#include <cstddef>
#include <cstring>

#include <hwy/highway.h>

#include "tessera/simd/vertex.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Round half to even of v (|v| <= 2^24) to int32, exactly, on every target. For
// a = |v| < 2^23, a + 2^23 lies in [2^23, 2^24], where the floats are the integers: the
// addition itself rounds a to the nearest integer, ties to the even one (2^23 is even), and
// the subtraction is exact; larger a are integers already. The scalar snap's double trick
// (+- 1.5 * 2^52) computes the same function; SnapToFixed == snap() was checked for all 2^32
// floats on every target. (Not NearestInt, whose SCALAR/EMU128 emulation rounds v + 0.5 in
// float and fixes ties up afterwards: no such argument for it.)
template <class D>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> RoundHalfEvenToInt(D d, hn::Vec<D> v) {
  const hn::RebindToSigned<D> di;
  const hn::Vec<D> big = hn::Set(d, 8388608.0f);
  const hn::Vec<D> a = hn::Abs(v);
  const hn::Vec<D> r = hn::IfThenElse(hn::Lt(a, big), hn::Sub(hn::Add(a, big), big), a);
  const hn::Vec<hn::RebindToSigned<D>> ri = hn::ConvertTo(di, r);  // exact: an integer below 2^25
  return hn::IfThenElse(hn::RebindMask(di, hn::Lt(v, hn::Zero(d))), hn::Neg(ri), ri);
}

// setup.cpp's snap(): clamp to the 16.8 range (v > lo ? v : lo, so NaN -> lo; not Max/Min,
// whose NaN rules differ per target), times 256 (exact), round half to even.
template <class D>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> SnapToFixed(D d, hn::Vec<D> v) {
  const hn::Vec<D> lo = hn::Set(d, -32768.0f), hi = hn::Set(d, 49152.0f);
  v = hn::IfThenElse(hn::Gt(v, lo), v, lo);
  v = hn::IfThenElse(hn::Lt(v, hi), v, hi);
  return RoundHalfEvenToInt(d, hn::Mul(v, hn::Set(d, 256.0f)));
}

// Row r of the column-major 4x4 m times (x, y, z, w): glm's (m0 x + m1 y) + (m2 z + m3 w).
template <class D>
HWY_INLINE hn::Vec<D> Row4(D d, const float* m, int r, hn::Vec<D> x, hn::Vec<D> y, hn::Vec<D> z,
                           hn::Vec<D> w) {
  const hn::Vec<D> a = hn::Add(hn::Mul(hn::Set(d, m[r]), x), hn::Mul(hn::Set(d, m[4 + r]), y));
  const hn::Vec<D> b = hn::Add(hn::Mul(hn::Set(d, m[8 + r]), z), hn::Mul(hn::Set(d, m[12 + r]), w));
  return hn::Add(a, b);
}
// The same with w = 1: m3 * 1 is m3 (GCC folds the scalar multiply away too).
template <class D>
HWY_INLINE hn::Vec<D> Row4Point(D d, const float* m, int r, hn::Vec<D> x, hn::Vec<D> y, hn::Vec<D> z) {
  const hn::Vec<D> a = hn::Add(hn::Mul(hn::Set(d, m[r]), x), hn::Mul(hn::Set(d, m[4 + r]), y));
  const hn::Vec<D> b = hn::Add(hn::Mul(hn::Set(d, m[8 + r]), z), hn::Set(d, m[12 + r]));
  return hn::Add(a, b);
}
// Row r of the column-major 3x3 m times (x, y, z): glm's (m0 x + m1 y) + m2 z.
template <class D>
HWY_INLINE hn::Vec<D> Row3(D d, const float* m, int r, hn::Vec<D> x, hn::Vec<D> y, hn::Vec<D> z) {
  const hn::Vec<D> a = hn::Add(hn::Mul(hn::Set(d, m[r]), x), hn::Mul(hn::Set(d, m[3 + r]), y));
  return hn::Add(a, hn::Mul(hn::Set(d, m[6 + r]), z));
}

// Bit `bit` where distance < 0 (clipOutcode's planeDistance(...) < 0.0f).
template <class D>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> OutsideBit(D d, hn::Vec<D> distance, uint32_t bit) {
  const hn::RebindToUnsigned<D> du;
  return hn::IfThenElseZero(hn::RebindMask(du, hn::Lt(distance, hn::Zero(d))), hn::Set(du, bit));
}

// Lanes j < n of `words` (count of them, 4 <= count <= kSetupHead + kMaxSetupSlots) as n
// records of `count` words at out, out + stride, ...: transposed through a stack buffer four
// words at a time (the last quad overlapping the one before when count is not a multiple of 4).
template <class D>
HWY_INLINE void StoreRecords(D d, const hn::Vec<D>* words, size_t count, size_t n, float* out,
                             size_t stride) {
  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(float);
  constexpr size_t kMaxQuads = (kSetupHead + kMaxSetupSlots + 3) / 4;
  HWY_ALIGN float quads[kMaxQuads][4 * kMax];
  size_t starts[kMaxQuads];
  const size_t quad_count = (count + 3) / 4;
  for (size_t k = 0; k < quad_count; ++k) {
    const size_t s = starts[k] = HWY_MIN(4 * k, count - 4);
    hn::StoreInterleaved4(words[s], words[s + 1], words[s + 2], words[s + 3], d, quads[k]);
  }
  for (size_t j = 0; j < n; ++j)
    for (size_t k = 0; k < quad_count; ++k) std::memcpy(out + j * stride + starts[k], quads[k] + 4 * j, 16);
}

// Up to Lanes(d) vertices: inputs at the given pointers (full vectors readable; normals etc.
// may be null), `records` of them written to out's outputs from vertex `at` on.
template <class D>
HWY_INLINE void TransformBlock(D d, const VertexUniforms& u, const float* pos, const float* nrm,
                               const float* uv0, const float* uv1, const float* col, size_t records,
                               const VertexRecords& out, size_t at) {
  using V = hn::Vec<D>;
  const hn::RebindToUnsigned<D> du;
  const V zero = hn::Zero(d);

  V px, py, pz;
  hn::LoadInterleaved3(d, pos, px, py, pz);
  const float* w = u.world;
  const V wx = Row4Point(d, w, 0, px, py, pz), wy = Row4Point(d, w, 1, px, py, pz);
  const V wz = Row4Point(d, w, 2, px, py, pz), ww = Row4Point(d, w, 3, px, py, pz);
  const float* m = u.view_proj;
  const V cx = Row4(d, m, 0, wx, wy, wz, ww), cy = Row4(d, m, 1, wx, wy, wz, ww);
  const V cz = Row4(d, m, 2, wx, wy, wz, ww), cw = Row4(d, m, 3, wx, wy, wz, ww);

  // clipOutcode(): NaN/Inf first (c - c == 0 fails), then the seven planes.
  const auto finite = hn::And(hn::And(hn::Eq(hn::Sub(cx, cx), zero), hn::Eq(hn::Sub(cy, cy), zero)),
                              hn::And(hn::Eq(hn::Sub(cz, cz), zero), hn::Eq(hn::Sub(cw, cw), zero)));
  const V gxw = hn::Mul(hn::Set(d, u.guard_x), cw), gyw = hn::Mul(hn::Set(d, u.guard_y), cw);
  auto planes = hn::Or(OutsideBit(d, hn::Add(cz, cw), 1u << 0), OutsideBit(d, hn::Sub(cw, cz), 1u << 1));
  planes = hn::Or(planes, hn::Or(OutsideBit(d, hn::Sub(gxw, cx), 1u << 2), OutsideBit(d, hn::Add(gxw, cx), 1u << 3)));
  planes = hn::Or(planes, hn::Or(OutsideBit(d, hn::Sub(gyw, cy), 1u << 4), OutsideBit(d, hn::Add(gyw, cy), 1u << 5)));
  planes = hn::Or(planes, OutsideBit(d, hn::Sub(cw, hn::Set(d, 1e-30f)), 1u << 6));
  const auto outcode = hn::IfThenElse(hn::RebindMask(du, finite), planes, hn::Set(du, kOutcodeNonFinite));

  // projectVertex(); meaningless outside the clip volume, but the same bits.
  const V q = hn::Div(hn::Set(d, 1.0f), cw);
  const V hw = hn::Set(d, float(u.width) * 0.5f), hh = hn::Set(d, float(u.height) * 0.5f);
  const V half = hn::Set(d, 0.5f);
  const auto sx = SnapToFixed(d, hn::Add(hn::Mul(hn::Mul(cx, q), hw), hw));
  const auto sy = SnapToFixed(d, hn::Sub(hh, hn::Mul(hn::Mul(cy, q), hh)));
  const V z = hn::Add(hn::Mul(hn::Mul(cz, q), half), half);

  V nx = zero, ny = zero, nz = zero;
  if (nrm) {
    V ix, iy, iz;
    hn::LoadInterleaved3(d, nrm, ix, iy, iz);
    const float* n = u.normal_matrix;
    nx = Row3(d, n, 0, ix, iy, iz);
    ny = Row3(d, n, 1, ix, iy, iz);
    nz = Row3(d, n, 2, ix, iy, iz);
  }
  V u0x = zero, u0y = zero, u1x = zero, u1y = zero;
  if (uv0) hn::LoadInterleaved2(d, uv0, u0x, u0y);
  if (uv1) hn::LoadInterleaved2(d, uv1, u1x, u1y);
  V c0 = zero, c1 = zero, c2 = zero, c3 = zero;
  if (col) hn::LoadInterleaved4(d, col, c0, c1, c2, c3);

  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(float);
  const V isx = hn::BitCast(d, sx), isy = hn::BitCast(d, sy);
  if (out.base) {
    // The full record's quads of words, lane j's at quads[k][4 j]: 0-3, 4-7, ..., 28-31 and
    // 31-34 (words 20-27 are zero, written from `none`).
    constexpr size_t kQuads = 7;
    HWY_ALIGN float quads[kQuads][4 * kMax];
    hn::StoreInterleaved4(cx, cy, cz, cw, d, quads[0]);
    hn::StoreInterleaved4(wx, wy, wz, nx, d, quads[1]);
    hn::StoreInterleaved4(ny, nz, u0x, u0y, d, quads[2]);
    hn::StoreInterleaved4(u1x, u1y, c0, c1, d, quads[3]);
    hn::StoreInterleaved4(c2, c3, zero, zero, d, quads[4]);
    hn::StoreInterleaved4(zero, zero, isx, isy, d, quads[5]);
    hn::StoreInterleaved4(isy, z, q, hn::BitCast(d, outcode), d, quads[6]);
    static constexpr float none[8] = {};
    for (size_t j = 0; j < records; ++j) {
      float* r = out.base + (at + j) * out.stride;
      for (size_t k = 0; k < 5; ++k) std::memcpy(r + 4 * k, quads[k] + 4 * j, 16);
      std::memcpy(r + 20, none, 32);
      std::memcpy(r + 28, quads[5] + 4 * j, 16);
      std::memcpy(r + 31, quads[6] + 4 * j, 16);
    }
    static_assert(kRecordSy == 31 && kRecordWords == 35, "the quads above tile the record");
  }
  if (out.setup) {
    const V varyings[kGouraudFront] = {wx, wy, wz, nx, ny, nz, u0x, u0y, u1x, u1y, c0, c1, c2, c3};
    V words[kSetupHead + kMaxSetupSlots] = {isx, isy, z, q};
    for (size_t k = 0; k < out.slot_count; ++k) words[kSetupHead + k] = hn::Mul(varyings[out.slots[k]], q);
    const size_t count = kSetupHead + out.slot_count;
    StoreRecords(d, words, count, records, out.setup + at * count, count);
  }
  if (out.screen) {
    HWY_ALIGN uint32_t triples[3 * kMax];
    hn::StoreInterleaved3(hn::BitCast(du, sx), hn::BitCast(du, sy), outcode, du, triples);
    std::memcpy(out.screen + 3 * at, triples, records * 12);
  }
}

// Kernels::transform_vertices: vertices 0 .. count - 1 of `in` to out's records.
HWY_NOINLINE void TransformVertices(const VertexUniforms& u, const VertexStreams& in, size_t count,
                                    const VertexRecords& out) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  auto at = [](const float* p, size_t n) { return p ? p + n : nullptr; };
  for (; i + lanes <= count; i += lanes)
    TransformBlock(d, u, in.positions + 3 * i, at(in.normals, 3 * i), at(in.uv0, 2 * i),
                   at(in.uv1, 2 * i), at(in.colors, 4 * i), lanes, out, i);
  if (i == count) return;
  // The last partial vector: its inputs copied into zero-padded buffers.
  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(float);
  const size_t n = count - i;
  HWY_ALIGN float pos[3 * kMax] = {}, nrm[3 * kMax] = {}, uv0[2 * kMax] = {}, uv1[2 * kMax] = {},
                  col[4 * kMax] = {};
  auto copy = [n](float* dst, const float* src, size_t width) {
    if (!src) return static_cast<const float*>(nullptr);
    std::memcpy(dst, src, n * width * sizeof(float));
    return static_cast<const float*>(dst);
  };
  TransformBlock(d, u, copy(pos, in.positions + 3 * i, 3), copy(nrm, at(in.normals, 3 * i), 3),
                 copy(uv0, at(in.uv0, 2 * i), 2), copy(uv1, at(in.uv1, 2 * i), 2),
                 copy(col, at(in.colors, 4 * i), 4), n, out, i);
}

// Kernels::indices_below: the largest index, four vectors at a time (GCC does not
// vectorize the twin's loop at -O2, and the check reads every index of every frame).
HWY_NOINLINE bool IndicesBelow(const uint32_t* indices, size_t count, uint32_t bound) {
  const hn::ScalableTag<uint32_t> d;
  const size_t n = hn::Lanes(d);
  auto m0 = hn::Zero(d), m1 = m0, m2 = m0, m3 = m0;
  size_t i = 0;
  for (; i + 4 * n <= count; i += 4 * n) {
    m0 = hn::Max(m0, hn::LoadU(d, indices + i));
    m1 = hn::Max(m1, hn::LoadU(d, indices + i + n));
    m2 = hn::Max(m2, hn::LoadU(d, indices + i + 2 * n));
    m3 = hn::Max(m3, hn::LoadU(d, indices + i + 3 * n));
  }
  for (; i + n <= count; i += n) m0 = hn::Max(m0, hn::LoadU(d, indices + i));
  uint32_t most = hn::GetLane(hn::MaxOfLanes(d, hn::Max(hn::Max(m0, m1), hn::Max(m2, m3))));
  for (; i < count; ++i) most = indices[i] > most ? indices[i] : most;
  return count == 0 || most < bound;
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_VERTEX_INL_H_
