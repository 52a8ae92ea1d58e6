// Set-up family: setup_triangles, setupTriangles() of setup.h in two passes over each block
// of kSetupBlock triangles.
//   edges  : setupEdges() and planeOrigin() with the triangles in lanes, in doubles as the
//            cull does them (cull-inl.h: every step of the integer half is exact there), the
//            vertices fetched by gathers where the target has them — a block's records are
//            then all requested at once, where one triangle at a time waited for each
//   planes : per triangle, setupPlanes() with the words of the three vertices' records in
//            lanes. Each plane is a word's lane: z, 1/w and each varying / w take the same few
//            products, so a Phong triangle's ten planes (z, 1/w, position, normal, uv) are
//            one AVX-512 vector of each product instead of ten scalar runs of them, and the
//            results go out as Plane structs by one interleaving store.
#if defined(TESSERA_SIMD_SETUP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_SETUP_INL_H_
#undef TESSERA_SIMD_SETUP_INL_H_
#else
#define TESSERA_SIMD_SETUP_INL_H_
#endif

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <hwy/highway.h>

#include "cull-inl.h"
#include "tessera/simd/setup.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

static_assert(offsetof(TriangleSetup, inv_w) == offsetof(TriangleSetup, z) + sizeof(Plane) &&
                  offsetof(TriangleSetup, attr) == offsetof(TriangleSetup, inv_w) + sizeof(Plane),
              "z, inv_w and attr[] are consecutive planes");

// The `count` words at p (any alignment), zeros in the lanes after them. Where the target
// has masked loads they touch nothing past those words: the next record is often on
// another cache line, which full loads fetched, more misses than the products saved.
template <class D>
HWY_INLINE hn::Vec<D> LoadWords(D d, const float* p, size_t count) {
  const auto mine = hn::FirstN(d, count);
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
  return hn::MaskedLoad(mine, d, p);  // vmaskmovps / AVX-512 masks: no alignment needed
#else
  return hn::IfThenElseZero(mine, hn::LoadU(d, p));  // within kSetupPlanesOverread
#endif
}

template <class D>
HWY_INLINE void SetupPlanesWith(D d, const float* const (&v)[3], uint32_t count, const PlaneDeltas& g,
                                TriangleSetup* t) {
  using V = hn::Vec<D>;
  const size_t n = hn::Lanes(d), words = size_t(count) + 2;  // from word 2 (z) on
  HWY_DASSERT((words + n - 1) / n * n <= kSetupPlanesWritten);
  const V dx1 = hn::Set(d, g.dx1), dy1 = hn::Set(d, g.dy1), dx2 = hn::Set(d, g.dx2), dy2 = hn::Set(d, g.dy2);
  const V inv_area = hn::Set(d, g.inv_area);
  // (From the record's address: the planes from z on as one float array.)
  float* out = reinterpret_cast<float*>(reinterpret_cast<char*>(t) + offsetof(TriangleSetup, z));
  for (size_t w = 0; w < words; w += n) {  // makePlane() per lane, in its order of operations
    const V a0 = LoadWords(d, v[0] + 2 + w, words - w);
    const V da1 = hn::Sub(LoadWords(d, v[1] + 2 + w, words - w), a0);
    const V da2 = hn::Sub(LoadWords(d, v[2] + 2 + w, words - w), a0);
    const V dadx = hn::Mul(hn::Sub(hn::Mul(da1, dy2), hn::Mul(da2, dy1)), inv_area);
    const V dady = hn::Mul(hn::Sub(hn::Mul(da2, dx1), hn::Mul(da1, dx2)), inv_area);
    hn::StoreInterleaved3(a0, dadx, dady, d, out + 3 * w);
  }
}

// Triangles whose integer half is done together (a multiple of any target's int32 lanes).
constexpr size_t kSetupBlock = 16;

// The edges pass's results for a block, lane i of each array for its triangle i.
struct EdgeBlock {
  static constexpr int32_t kKept = 1, kSwapped = 2, kBack = 4;
  HWY_ALIGN int32_t x[3][kSetupBlock], y[3][kSetupBlock];  // in set-up order
  HWY_ALIGN int32_t bias[3][kSetupBlock];
  HWY_ALIGN int32_t box[4][kSetupBlock];  // min_x, min_y, max_x, max_y
  HWY_ALIGN int32_t flags[kSetupBlock];
  HWY_ALIGN double area[kSetupBlock];     // > 0 in kept lanes
  HWY_ALIGN float origin[2][kSetupBlock];
  HWY_ALIGN float delta[5][kSetupBlock];  // PlaneDeltas' fields in order
};

// setupEdges() (LaneEdges of cull-inl.h) and planeOrigin() of the triangles with 16.8
// vertices (x[k], y[k]) in lanes, into lanes [i, i + Lanes(d)) of *b. D: double lanes, or
// int32 lanes whose triangles are Near (the same integers). (Lanes setupEdges rejects hold
// values of no use.)
template <class D, class V = hn::Vec<D>>
HWY_INLINE void EdgeLanes(D d, const V (&x)[3], const V (&y)[3], const CullParams& p, EdgeBlock* b, size_t i) {
  using T = hn::TFromD<D>;
  constexpr bool kDoubles = hwy::IsFloat<T>();
  const hn::Rebind<int32_t, D> di;
  const hn::Rebind<float, D> df;
  const LaneEdges<D> edges(d, x, y, p);
  auto int32s = [&](V v, int32_t* out) {
    if constexpr (kDoubles) {
      hn::Store(hn::DemoteTo(di, v), di, out + i);
    } else {
      hn::Store(v, di, out + i);
    }
  };
  // planeOrigin(): each int32 (or int64 area) to float is the exact value's one rounding.
  auto to_float = [&](V v) {
    if constexpr (kDoubles) {
      return hn::DemoteTo(df, v);
    } else {
      return hn::ConvertTo(df, v);
    }
  };
  for (int k = 0; k < 3; ++k) {
    V dx, dy, bias;
    edges.edge(d, k, &dx, &dy, &bias);
    int32s(edges.ox[k], b->x[k]);
    int32s(edges.oy[k], b->y[k]);
    int32s(bias, b->bias[k]);
  }
  for (int k = 0; k < 4; ++k) int32s(edges.box[k], b->box[k]);
  const V flags = hn::Add(hn::IfThenElseZero(edges.keep, hn::Set(d, T(EdgeBlock::kKept))),
                          hn::Add(hn::IfThenElseZero(edges.swap, hn::Set(d, T(EdgeBlock::kSwapped))),
                                  hn::IfThenElseZero(edges.back, hn::Set(d, T(EdgeBlock::kBack)))));
  int32s(flags, b->flags);
  const V abs_area = hn::Abs(edges.area);
  if constexpr (kDoubles) {
    hn::Store(abs_area, d, b->area + i);
  } else {  // (below 2^27)
#if HWY_TARGET != HWY_SCALAR  // (which has no half vectors, and no int32 lanes here)
    const hn::Rebind<double, hn::Half<D>> dd;
    for (int h = 0; h < 2; ++h) hn::Store(PromoteHalf(dd, abs_area, h), dd, b->area + i + size_t(h) * hn::Lanes(dd));
#endif
  }
  const auto fscale = hn::Set(df, 1.0f / 256.0f);
  auto scaled = [&](V v) { return hn::Mul(to_float(v), fscale); };
  hn::Store(scaled(edges.ox[0]), df, b->origin[0] + i);
  hn::Store(scaled(edges.oy[0]), df, b->origin[1] + i);
  hn::Store(scaled(hn::Sub(edges.ox[1], edges.ox[0])), df, b->delta[0] + i);
  hn::Store(scaled(hn::Sub(edges.oy[1], edges.oy[0])), df, b->delta[1] + i);
  hn::Store(scaled(hn::Sub(edges.ox[2], edges.ox[0])), df, b->delta[2] + i);
  hn::Store(scaled(hn::Sub(edges.oy[2], edges.oy[0])), df, b->delta[3] + i);
  hn::Store(hn::Div(hn::Set(df, 65536.0f), to_float(abs_area)), df, b->delta[4] + i);
}

// The vertices of tris[0 .. m) (m <= kSetupBlock), x[k][i] and y[k][i] for vertex k of
// triangle i, lanes from m on zero (degenerate: rejected).
HWY_INLINE void FetchVertices(const SetupRecords& s, const TriangleVertices* tris, size_t m,
                              int32_t (&x)[3][kSetupBlock], int32_t (&y)[3][kSetupBlock]) {
  size_t i = 0;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
  // Whole vectors of triangles by gathers, where the word offsets fit their 32-bit indices.
  const hn::ScalableTag<int32_t> di;
  const size_t n = hn::Lanes(di);
  using VI = hn::Vec<decltype(di)>;
  static_assert(sizeof(TriangleVertices) == 16, "four words per triangle");
  if (s.stride <= size_t(INT32_MAX)) {
    const hn::RebindToUnsigned<decltype(di)> du;
    const auto farthest = hn::Set(du, uint32_t(INT32_MAX / s.stride));
    const VI first = hn::Set(di, int32_t(s.first)), stride = hn::Set(di, int32_t(s.stride));
    const int32_t* words = reinterpret_cast<const int32_t*>(s.records);
    for (; i + n <= m; i += n) {
      VI tag, v[3];
      hn::LoadInterleaved4(di, reinterpret_cast<const int32_t*>(tris + i), tag, v[0], v[1], v[2]);
      auto far = hn::Lt(hn::Zero(du), hn::Zero(du));
      for (VI& k : v) {
        k = hn::Sub(k, first);
        far = hn::Or(far, hn::Gt(hn::BitCast(du, k), farthest));
      }
      if (!hn::AllFalse(du, far)) break;
      for (int k = 0; k < 3; ++k) {
        const VI at = hn::Mul(v[k], stride);
        hn::Store(hn::GatherIndex(di, words, at), di, x[k] + i);
        hn::Store(hn::GatherIndex(di, words + 1, at), di, y[k] + i);
      }
    }
  }
#endif
  for (; i < m; ++i)
    for (int k = 0; k < 3; ++k) {
      const float* r = s.records + size_t(tris[i].vertex[k] - s.first) * s.stride;
      std::memcpy(&x[k][i], r, 4);
      std::memcpy(&y[k][i], r + 1, 4);
    }
  for (; i < kSetupBlock; ++i)
    for (int k = 0; k < 3; ++k) x[k][i] = y[k][i] = 0;
}

// The planes pass: each kept triangle of a block written to out[], in order, with planes of
// DP vectors (the narrowest that hold its words).
template <class DP>
HWY_INLINE size_t WriteBlock(DP dp, const EdgeBlock& b, const SetupRecords& s, const TriangleVertices* tris,
                             size_t m, TriangleSetup* out, uint8_t* kept) {
  size_t made = 0;
  for (size_t i = 0; i < m; ++i) {
    const int32_t flags = b.flags[i];
    kept[i] = uint8_t(flags & EdgeBlock::kKept);
    if (!(flags & EdgeBlock::kKept)) continue;
    TriangleSetup& t = out[made++];
    for (int k = 0; k < 3; ++k) {
      t.x[k] = b.x[k][i];
      t.y[k] = b.y[k][i];
      t.edge_bias[k] = b.bias[k][i];
    }
    t.area2 = int64_t(b.area[i]);
    t.back_facing = (flags & EdgeBlock::kBack) ? 1 : 0;
    t.min_x = b.box[0][i], t.min_y = b.box[1][i], t.max_x = b.box[2][i], t.max_y = b.box[3][i];
    t.origin_x = b.origin[0][i];
    t.origin_y = b.origin[1][i];
    const PlaneDeltas g{b.delta[0][i], b.delta[1][i], b.delta[2][i], b.delta[3][i], b.delta[4][i]};
    const float* r[3];
    for (int k = 0; k < 3; ++k) r[k] = s.records + size_t(tris[i].vertex[k] - s.first) * s.stride;
    const bool swapped = (flags & EdgeBlock::kSwapped) != 0;
    const float* const v[3] = {r[0], swapped ? r[2] : r[1], swapped ? r[1] : r[2]};
    SetupPlanesWith(dp, v, s.count, g, &t);
    // The varyings' planes are now attr[0 .. count - 1]. Slots ascend (slots[k] >= k), so
    // moving them to their slots from the last down never overwrites one still to move; with
    // the leading slots (position, normal, uv0: the usual Phong set) nothing moves.
    for (uint32_t k = s.count; k-- > 0 && s.slots[k] != k;) t.attr[s.slots[k]] = t.attr[k];
  }
  return made;
}

template <class DP>
HWY_INLINE size_t SetupTrianglesWith(DP dp, const SetupRecords& s, const TriangleVertices* tris, size_t n,
                                     const CullParams& p, TriangleSetup* out, uint8_t* kept) {
  const hn::ScalableTag<double> d;
  const hn::ScalableTag<int32_t> di;
  static_assert(kSetupBlock % HWY_LANES(int32_t) == 0, "whole vectors per block");
  static_assert(HWY_TARGET == HWY_SCALAR || HWY_LANES(int32_t) == 2 * HWY_LANES(double), "halves of doubles");
  HWY_ALIGN int32_t x[3][kSetupBlock], y[3][kSetupBlock];
  EdgeBlock b;
  size_t made = 0;
  for (size_t base = 0; base < n; base += kSetupBlock) {
    const size_t m = n - base < kSetupBlock ? n - base : kSetupBlock;
    FetchVertices(s, tris + base, m, x, y);
    for (size_t i = 0; i < m; i += hn::Lanes(di)) {
      using VI = hn::Vec<decltype(di)>;
      const VI ix[3] = {hn::Load(di, x[0] + i), hn::Load(di, x[1] + i), hn::Load(di, x[2] + i)};
      const VI iy[3] = {hn::Load(di, y[0] + i), hn::Load(di, y[1] + i), hn::Load(di, y[2] + i)};
#if HWY_TARGET == HWY_SCALAR
      EdgeLanes(d, {hn::PromoteTo(d, ix[0]), hn::PromoteTo(d, ix[1]), hn::PromoteTo(d, ix[2])},
                {hn::PromoteTo(d, iy[0]), hn::PromoteTo(d, iy[1]), hn::PromoteTo(d, iy[2])}, p, &b, i);
#else
      // A dense mesh's triangles are near: twice the lanes per vector in 32 bits. Otherwise
      // two vectors of doubles, from the registers (a half-vector reload of the block would
      // wait for its store).
      if (hn::AllTrue(di, Near(di, ix, iy))) {
        EdgeLanes(di, ix, iy, p, &b, i);
        continue;
      }
      for (int h = 0; h < 2; ++h) {
        const hn::Vec<decltype(d)> vx[3] = {PromoteHalf(d, ix[0], h), PromoteHalf(d, ix[1], h), PromoteHalf(d, ix[2], h)};
        const hn::Vec<decltype(d)> vy[3] = {PromoteHalf(d, iy[0], h), PromoteHalf(d, iy[1], h), PromoteHalf(d, iy[2], h)};
        EdgeLanes(d, vx, vy, p, &b, i + h * hn::Lanes(d));
      }
#endif
    }
    made += WriteBlock(dp, b, s, tris + base, m, out + made, kept + base);
  }
  return made;
}

HWY_NOINLINE size_t SetupTriangles(const SetupRecords& s, const TriangleVertices* tris, size_t n,
                                   const CullParams& p, TriangleSetup* out, uint8_t* kept) {
  // Whole vectors of planes go straight into t from t.z on (a temporary array and a copy cost
  // more: the copy's loads straddle the vector stores, which defeats store forwarding), the
  // narrowest vectors that hold them (Phong without uv: 8 words), up to kSetupPlanesWritten.
  const size_t words = size_t(s.count) + 2;
  if (words <= 4) return SetupTrianglesWith(hn::CappedTag<float, 4>(), s, tris, n, p, out, kept);
  if (words <= 8) return SetupTrianglesWith(hn::CappedTag<float, 8>(), s, tris, n, p, out, kept);
  return SetupTrianglesWith(hn::CappedTag<float, 16>(), s, tris, n, p, out, kept);
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_SETUP_INL_H_
