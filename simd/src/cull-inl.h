// Cull family: cull_triangles, the screen-space half of triangle set-up (setupEdges(), its
// box, and missesEveryCentre() of setup.h) over a batch of triangles, in double lanes. 16.8
// coordinates, the area's products and the edge functions at the few pixel centres of a
// tiny triangle are all integers below 2^51, so every step is exact in doubles and gives
// their 64-bit integer results; floor() of a coordinate / 256 is its arithmetic shift.
// Where gathers fetch the vertices, a vector of triangles that are all small (a dense
// mesh's) runs in 32-bit lanes instead, exact there (kNear). No branch depends on one
// triangle, so the dense meshes' random drop/keep pattern costs no mispredictions.
#if defined(TESSERA_SIMD_CULL_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_CULL_INL_H_
#undef TESSERA_SIMD_CULL_INL_H_
#else
#define TESSERA_SIMD_CULL_INL_H_
#endif

#include <cstdint>

#include <hwy/highway.h>

#include "tessera/simd/setup.h"
#include "tessera/simd/vertex.h"

static_assert(sizeof(tessera::simd::CullBox) == 8, "a box is four 16-bit fields");

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The two steps that differ between double lanes and 32-bit lanes; the rest of LaneEdges and
// CullCodes is the same code for both, written with Lt only (Highway has no integer Le / Ge,
// and a Not would cost an instruction).
template <class D, class V = hn::Vec<D>>
HWY_INLINE V FloorDiv256(D d, V v) {  // floor(v / 256), exact in both
  if constexpr (hwy::IsFloat<hn::TFromD<D>>()) {
    return hn::Floor(hn::Mul(v, hn::Set(d, 1.0 / 256.0)));
  } else {
    (void)d;
    return hn::ShiftRight<8>(v);
  }
}
template <class D, class V = hn::Vec<D>>
HWY_INLINE V Times256(D d, V v) {
  if constexpr (hwy::IsFloat<hn::TFromD<D>>()) {
    return hn::Mul(v, hn::Set(d, 256.0));
  } else {
    (void)d;
    return hn::ShiftLeft<8>(v);
  }
}
// Vectors of 32-bit lanes can take triangles whose vertices lie within kNear of their first
// vertex on both axes: then the area (below 2^27 in magnitude), the box and the edge
// functions at the centres of a tiny box (below 2^30) are exact in 32 bits, the same integers
// as in double lanes, with twice the lanes per vector and no conversions.
constexpr int32_t kNear = 1 << 13;  // 32 pixels in 16.8
template <class DI, class VI = hn::Vec<DI>>
HWY_INLINE hn::Mask<DI> Near(DI di, const VI (&x)[3], const VI (&y)[3]) {
  const VI reach = hn::Set(di, kNear);
  auto within = [&](const VI (&v)[3]) {
    return hn::And(hn::Lt(hn::Abs(hn::Sub(v[1], v[0])), reach), hn::Lt(hn::Abs(hn::Sub(v[2], v[0])), reach));
  };
  return hn::And(within(x), within(y));
}

#if HWY_TARGET != HWY_SCALAR  // (no half vectors of one lane)
// Half h (0: the lower) of a vector of int32 lanes as doubles, d having half its lanes: the
// double lanes' inputs where a vector of int32 lanes is not Near.
template <class D, class VI>
HWY_INLINE hn::Vec<D> PromoteHalf(D d, VI v, int h) {
  const hn::Half<hn::DFromV<VI>> dh;
  return hn::PromoteTo(d, h ? hn::UpperHalf(dh, v) : hn::LowerHalf(dh, v));
}
#endif

// setupEdges() of N triangles in lanes, vertex k of lane i at (x[k][i], y[k][i]): the
// orientation, the culls, the vertices in set-up order and the pixel box, as the cull and
// the set-up kernel (setup-inl.h) both need them. `keep`: what setupEdges accepts. D: double
// lanes, or int32 lanes whose triangles are Near.
template <class D, class V = hn::Vec<D>>
struct LaneEdges {
  using T = hn::TFromD<D>;
  V area;            // twice the signed area (set-up swaps vertices 1 and 2 where < 0)
  hn::Mask<D> swap;  // area < 0
  hn::Mask<D> back;  // a back face, where area != 0
  hn::Mask<D> keep;
  V ox[3], oy[3];    // the vertices in set-up order (counter-clockwise, y down)
  V box[4];          // min_x, min_y, max_x, max_y
  HWY_INLINE LaneEdges(D d, const V (&x)[3], const V (&y)[3], const CullParams& p) {
    const V zero = hn::Zero(d);
    area = hn::Sub(hn::Mul(hn::Sub(x[1], x[0]), hn::Sub(y[2], y[0])), hn::Mul(hn::Sub(x[2], x[0]), hn::Sub(y[1], y[0])));
    swap = hn::Lt(area, zero);
    back = p.mirrored ? hn::Lt(area, zero) : hn::Gt(area, zero);
    keep = hn::Ne(area, zero);
    if (p.cull_back) keep = hn::AndNot(back, keep);
    ox[0] = x[0], ox[1] = hn::IfThenElse(swap, x[2], x[1]), ox[2] = hn::IfThenElse(swap, x[1], x[2]);
    oy[0] = y[0], oy[1] = hn::IfThenElse(swap, y[2], y[1]), oy[2] = hn::IfThenElse(swap, y[1], y[2]);
    // floor((lo + 127) / 256) and floor((hi - 128) / 256): the pixels whose centres lie within.
    const V lo_bias = hn::Set(d, T(127)), hi_bias = hn::Set(d, T(128));
    auto first_pixel = [&](V lo) { return hn::Max(zero, FloorDiv256(d, hn::Add(lo, lo_bias))); };
    auto last_pixel = [&](V hi, int32_t size) { return hn::Min(hn::Set(d, T(size - 1)), FloorDiv256(d, hn::Sub(hi, hi_bias))); };
    box[0] = first_pixel(hn::Min(hn::Min(x[0], x[1]), x[2]));
    box[1] = first_pixel(hn::Min(hn::Min(y[0], y[1]), y[2]));
    box[2] = last_pixel(hn::Max(hn::Max(x[0], x[1]), x[2]), p.width);
    box[3] = last_pixel(hn::Max(hn::Max(y[0], y[1]), y[2]), p.height);
    keep = hn::AndNot(hn::Or(hn::Lt(box[2], box[0]), hn::Lt(box[3], box[1])), keep);
  }
  // Edge k (vertex k -> k + 1 of the set-up order): its deltas and its fill-rule bias, 0 for
  // top-left edges and -1 otherwise.
  HWY_INLINE void edge(D d, int k, V* dx, V* dy, V* bias) const {
    const int j = k == 2 ? 0 : k + 1;
    const V zero = hn::Zero(d);
    *dx = hn::Sub(ox[j], ox[k]);
    *dy = hn::Sub(oy[j], oy[k]);
    const auto top_left = hn::Or(hn::Lt(*dy, zero), hn::And(hn::Eq(*dy, zero), hn::Gt(*dx, zero)));
    *bias = hn::IfThenZeroElse(top_left, hn::Set(d, T(-1)));
  }
};

// Codes of N triangles, vertex k of lane i at (x[k][i], y[k][i]); `clip` lanes are nonzero
// where some vertex is outside a clip plane (2 where clipping gives nothing). box[] receives
// the pixel boxes (min_x, min_y, max_x, max_y), meaningful in kept lanes. In int32 lanes,
// each lane Near or going to the clipper (whose codes need no arithmetic).
template <class D, class V = hn::Vec<D>>
HWY_INLINE V CullCodes(D d, const V (&x)[3], const V (&y)[3], V clip, const CullParams& p, V (&box)[4]) {
  using T = hn::TFromD<D>;
  const V zero = hn::Zero(d), two = hn::Set(d, T(2));
  const LaneEdges<D> edges(d, x, y, p);
  auto keep = edges.keep;
  const V min_x = edges.box[0], min_y = edges.box[1], max_x = edges.box[2], max_y = edges.box[3];
  for (int k = 0; k < 4; ++k) box[k] = edges.box[k];
  const V (&ox)[3] = edges.ox;
  const V (&oy)[3] = edges.oy;

  const auto small = hn::And(hn::Lt(hn::Sub(max_x, min_x), two), hn::Lt(hn::Sub(max_y, min_y), two));
  if (!hn::AllFalse(d, hn::And(keep, small))) {
    // Edge i (vertex i -> i + 1): dx * (cy - y_i) - dy * (cx - x_i) + bias >= 0 inside.
    V dx[3], dy[3], bias[3];
    for (int i = 0; i < 3; ++i) edges.edge(d, i, &dx[i], &dy[i], &bias[i]);
    const V half = hn::Set(d, T(128));
    auto outside = [&](int row, int col) {  // pixel (min_x + col, min_y + row) is not covered
      const V py = hn::Add(min_y, hn::Set(d, T(row))), px = hn::Add(min_x, hn::Set(d, T(col)));
      const V cy = hn::Add(Times256(d, py), half), cx = hn::Add(Times256(d, px), half);
      auto out = hn::Or(hn::Lt(max_x, px), hn::Lt(max_y, py));
      for (int i = 0; i < 3; ++i) {
        const V e = hn::Add(hn::Sub(hn::Mul(dx[i], hn::Sub(cy, oy[i])), hn::Mul(dy[i], hn::Sub(cx, ox[i]))), bias[i]);
        out = hn::Or(out, hn::Lt(e, zero));
      }
      return out;
    };
    const auto uncovered = hn::And(hn::And(outside(0, 0), outside(0, 1)), hn::And(outside(1, 0), outside(1, 1)));
    keep = hn::AndNot(hn::And(small, uncovered), keep);
  }
  const V code = hn::IfThenElseZero(keep, hn::Set(d, T(kCullSetup)));
  return hn::IfThenElse(hn::Eq(clip, two), zero, hn::IfThenElse(hn::Ne(clip, zero), hn::Set(d, T(kCullClip)), code));
}

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
#define TESSERA_CULL_GATHERS 1
// Triangles [0, count - count % N) in groups of N = 2 * Lanes(d), each group's vertex fields
// fetched by 32-bit gathers (nine per group, where the scalar transposition below loads and
// converts them one by one) and culled in two halves of double lanes. Returns how many (it
// stops early where a vertex's word offset would not fit a gather's 32-bit index).
template <class D>
HWY_INLINE size_t CullGathered(D d, const uint32_t* indices, size_t count, const ScreenVertices& v,
                               const CullParams& p, uint8_t* codes, CullBox* boxes) {
  using V = hn::Vec<D>;
  const hn::Repartition<int32_t, D> di;  // twice the lanes of d
  const hn::Half<decltype(di)> dh;       // as many as d
  const hn::Rebind<uint8_t, decltype(di)> d8;
  const hn::Rebind<uint64_t, decltype(dh)> d64;
  using VI = hn::Vec<decltype(di)>;
  const size_t n = hn::Lanes(di);
  const int32_t* x = v.x;
  const int32_t* y = v.y;
  const int32_t* outcode = reinterpret_cast<const int32_t*>(v.outcode);
  if (v.stride == 0 || v.stride > size_t(INT32_MAX)) return 0;
  const hn::RebindToUnsigned<decltype(di)> du;
  const auto farthest = hn::Set(du, uint32_t(INT32_MAX / v.stride));  // vertices from `first`
  const VI first = hn::Set(di, int32_t(v.first)), stride = hn::Set(di, int32_t(v.stride)), zero = hn::Zero(di);
  size_t done = 0;
  for (; done + n <= count; done += n) {
    VI idx[3], vx[3], vy[3];
    hn::LoadInterleaved3(di, reinterpret_cast<const int32_t*>(indices) + 3 * done, idx[0], idx[1], idx[2]);
    for (VI& i : idx) i = hn::Sub(i, first);
    const auto far = hn::Or(hn::Or(hn::Gt(hn::BitCast(du, idx[0]), farthest), hn::Gt(hn::BitCast(du, idx[1]), farthest)),
                            hn::Gt(hn::BitCast(du, idx[2]), farthest));
    if (!hn::AllFalse(du, far)) break;
    VI any = zero, all = hn::Set(di, -1);
    for (int k = 0; k < 3; ++k) {
      const VI at = hn::Mul(idx[k], stride);
      vx[k] = hn::GatherIndex(di, x, at);
      vy[k] = hn::GatherIndex(di, y, at);
      const VI oc = hn::GatherIndex(di, outcode, at);
      any = hn::Or(any, oc);
      all = hn::And(all, oc);
    }
    // As below: 2 where the clipper would give nothing, 1 where it clips.
    const VI gone = hn::Or(all, hn::And(any, hn::Set(di, int32_t(kOutcodeNonFinite))));
    const VI clip = hn::IfThenElse(hn::Ne(gone, zero), hn::Set(di, 2),
                                   hn::IfThenElseZero(hn::Ne(any, zero), hn::Set(di, 1)));
    // A dense mesh's groups are all near: one vector of 32-bit lanes instead of two of doubles.
    if (hn::AllTrue(di, hn::Or(hn::Ne(clip, zero), Near(di, vx, vy)))) {
      VI b[4];
      const VI code = CullCodes(di, vx, vy, clip, p, b);
      hn::StoreU(hn::DemoteTo(d8, code), d8, codes + done);
      if (boxes) {
        const VI low16 = hn::Set(di, 0xFFFF);
        auto pair = [&](VI lo, VI hi) { return hn::BitCast(du, hn::Or(hn::And(lo, low16), hn::ShiftLeft<16>(hi))); };
        hn::StoreInterleaved2(pair(b[0], b[1]), pair(b[2], b[3]), du, reinterpret_cast<uint32_t*>(boxes + done));
      }
      continue;
    }
    hn::Vec<decltype(dh)> code32[2];
    for (int h = 0; h < 2; ++h) {
      const V hx[3] = {PromoteHalf(d, vx[0], h), PromoteHalf(d, vx[1], h), PromoteHalf(d, vx[2], h)};
      const V hy[3] = {PromoteHalf(d, vy[0], h), PromoteHalf(d, vy[1], h), PromoteHalf(d, vy[2], h)};
      V b[4];
      code32[h] = hn::DemoteTo(dh, CullCodes(d, hx, hy, PromoteHalf(d, clip, h), p, b));
      if (!boxes) continue;
      // (min_x, min_y, max_x, max_y) as 16-bit fields of one 64-bit lane: kept lanes hold
      // pixel indices in the frame, the others integers below 2^24 in magnitude.
      const hn::RebindToUnsigned<decltype(dh)> dhu;
      const auto low16 = hn::Set(dhu, 0xFFFFu);
      auto pair = [&](V lo, V hi) {
        const auto l = hn::BitCast(dhu, hn::DemoteTo(dh, lo)), u = hn::BitCast(dhu, hn::DemoteTo(dh, hi));
        return hn::Or(hn::And(l, low16), hn::ShiftLeft<16>(u));
      };
      const auto packed = hn::Or(hn::PromoteTo(d64, pair(b[0], b[1])), hn::ShiftLeft<32>(hn::PromoteTo(d64, pair(b[2], b[3]))));
      hn::StoreU(packed, d64, reinterpret_cast<uint64_t*>(boxes + done + h * hn::Lanes(d)));
    }
    hn::StoreU(hn::DemoteTo(d8, hn::Combine(di, code32[1], code32[0])), d8, codes + done);
  }
  return done;
}
#else
#define TESSERA_CULL_GATHERS 0
#endif

void CullTriangles(const uint32_t* indices, size_t count, const ScreenVertices& v,
                   const CullParams& p, uint8_t* codes, CullBox* boxes) {
  const hn::ScalableTag<double> d;
  using V = hn::Vec<decltype(d)>;
  const size_t lanes = hn::Lanes(d);
#if TESSERA_CULL_GATHERS
  const size_t gathered = CullGathered(d, indices, count, v, p, codes, boxes);
  indices += 3 * gathered, count -= gathered, codes += gathered;
  if (boxes) boxes += gathered;
#endif
  // The rest (all of it without gathers): blocks of triangles transposed to structure of
  // arrays with plain loads.
  constexpr size_t kBlock = 64;
  static_assert(kBlock % HWY_LANES(double) == 0, "whole vectors per block");
  HWY_ALIGN double x[3][kBlock], y[3][kBlock], clip[kBlock], out[kBlock], box[4][kBlock];
  for (size_t base = 0; base < count; base += kBlock) {
    const size_t n = count - base < kBlock ? count - base : kBlock;
    const uint32_t* tri = indices + 3 * base;
    for (size_t i = 0; i < n; ++i) {
      uint32_t any = 0, all = ~0u;
      for (int k = 0; k < 3; ++k) {
        const size_t at = size_t(tri[3 * i + k] - v.first) * v.stride;
        x[k][i] = double(v.x[at]);
        y[k][i] = double(v.y[at]);
        any |= v.outcode[at];
        all &= v.outcode[at];
      }
      // 2: the clipper would give nothing (a non-finite vertex, or all three outside one plane).
      clip[i] = (all | (any & kOutcodeNonFinite)) ? 2.0 : any ? 1.0 : 0.0;
    }
    const size_t padded = (n + lanes - 1) / lanes * lanes;
    for (size_t i = n; i < padded; ++i) {  // degenerate: dropped, and not stored anyway
      for (int k = 0; k < 3; ++k) x[k][i] = y[k][i] = 0.0;
      clip[i] = 0.0;
    }
    for (size_t i = 0; i < padded; i += lanes) {
      const V vx[3] = {hn::Load(d, x[0] + i), hn::Load(d, x[1] + i), hn::Load(d, x[2] + i)};
      const V vy[3] = {hn::Load(d, y[0] + i), hn::Load(d, y[1] + i), hn::Load(d, y[2] + i)};
      V b[4];
      hn::Store(CullCodes(d, vx, vy, hn::Load(d, clip + i), p, b), d, out + i);
      for (int k = 0; k < 4; ++k) hn::Store(b[k], d, box[k] + i);
    }
    for (size_t i = 0; i < n; ++i) codes[base + i] = uint8_t(out[i]);
    if (!boxes) continue;
    // Every lane, without a branch: kept lanes hold pixel indices in the frame, the others
    // integers below 2^24 in magnitude, whose low 16 bits go unused.
    auto u16 = [](double b) { return uint16_t(int32_t(b)); };
    for (size_t i = 0; i < n; ++i)
      boxes[base + i] = {u16(box[0][i]), u16(box[1][i]), u16(box[2][i]), u16(box[3][i])};
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#undef TESSERA_CULL_GATHERS
#endif  // TESSERA_SIMD_CULL_INL_H_
