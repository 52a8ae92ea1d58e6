// Interpolation family: plane equations evaluated at N pixel centres per vector, and the
// perspective-correct varyings (one division per pixel) — evalPlane(), pixelDx/Dy() and
// shadeFragment()'s varying() of fragment.h, lane by lane in their order of operations.
//
// A span's triangle data comes either from one triangle for every lane (UniformTri:
// broadcasts) or from each lane's own triangle (deferred shading): SelectedTri when the
// span has a few triangles (broadcasts and blends), GatheredTri otherwise (gathers), or on
// AVX-512 TransposedTri (loads and shuffles).
#if defined(TESSERA_SIMD_INTERP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_INTERP_INL_H_
#undef TESSERA_SIMD_INTERP_INL_H_
#else
#define TESSERA_SIMD_INTERP_INL_H_
#endif

#include <cstddef>
#include <cstring>

#include <hwy/highway.h>

#include "tessera/simd/raster.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Kernels are templates over the float descriptor D: full vectors for most triangles,
// 4 lanes for narrow ones (the same per-lane operations, so the same bits).
#define TESSERA_TAGS(D)              \
  const hn::RebindToSigned<D> di;    \
  const hn::RebindToUnsigned<D> du;  \
  (void)di;                          \
  (void)du
constexpr size_t kMaxLanes = 64 / sizeof(float);  // the widest target: AVX-512

// first, first + 1, ... per lane. Highway 1.0.3's Iota(d, first) writes the lanes to the
// stack one by one and reloads them as a vector — a store-forwarding stall on every call,
// which was a fifth of the coverage kernel's time; this is one broadcast and one add.
HWY_ALIGN constexpr int32_t kLaneIndex[kMaxLanes] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
template <class DI>
HWY_INLINE hn::Vec<DI> LaneIota(DI di, hn::TFromD<DI> first) {
  const hn::RebindToSigned<DI> ds;
  return hn::Add(hn::Set(di, first), hn::BitCast(di, hn::Load(ds, kLaneIndex)));
}

// Offsets, in floats, of the fields the fragment computation reads from a TriangleSetup.
constexpr size_t kOffOriginX = offsetof(TriangleSetup, origin_x) / 4;
constexpr size_t kOffOriginY = offsetof(TriangleSetup, origin_y) / 4;
constexpr size_t kOffZ = offsetof(TriangleSetup, z) / 4;
constexpr size_t kOffInvW = offsetof(TriangleSetup, inv_w) / 4;
constexpr size_t kOffAttr = offsetof(TriangleSetup, attr) / 4;
constexpr size_t kOffFlatD = offsetof(TriangleSetup, flat_d) / 4;
constexpr size_t kOffFlatS = offsetof(TriangleSetup, flat_s) / 4;
constexpr size_t kOffBack = offsetof(TriangleSetup, back_facing) / 4;
constexpr size_t kRecordFloats = sizeof(TriangleSetup) / 4;
static_assert(sizeof(TriangleSetup) % 4 == 0, "records are gathered as 32-bit words");
static_assert(sizeof(Plane) == 12, "a plane is three floats");

// One triangle for every lane (forward shading).
template <class D>
struct UniformTri {
  const float* record;
  explicit UniformTri(const TriangleSetup& t) : record(reinterpret_cast<const float*>(&t)) {}
  HWY_INLINE hn::Vec<D> at(D d, size_t offset) const { return hn::Set(d, record[offset]); }
  HWY_INLINE hn::Mask<D> backFacing(D d) const {
    return hn::FirstN(d, reinterpret_cast<const TriangleSetup*>(record)->back_facing ? hn::Lanes(d) : 0);
  }
};

// Each lane its own triangle, gathered from the batch's records (deferred shading).
template <class D>
struct GatheredTri {
  const float* records;
  hn::Vec<hn::RebindToSigned<D>> base;  // record index * kRecordFloats per lane
  HWY_INLINE hn::Vec<D> at(D d, size_t offset) const {
    const hn::RebindToSigned<D> di;
    return hn::GatherIndex(d, records, hn::Add(base, hn::Set(di, int32_t(offset))));
  }
  HWY_INLINE hn::Mask<D> backFacing(D d) const {
    const hn::RebindToSigned<D> di;
    const auto v = hn::BitCast(di, at(d, kOffBack));
    return hn::RebindMask(d, hn::Not(hn::Eq(v, hn::Zero(di))));
  }
};

// Each lane its own triangle among a few (deferred shading, where a span crosses triangle
// edges): a field is the first triangle's value broadcast, overwritten in each further
// triangle's lanes by its own broadcast. The lanes get the values a gather would give them;
// a few broadcasts and blends cost less than one gather.
template <class D>
struct SelectedTri {
  static constexpr int kMax = 8;  // at most (ResolveTile's kMostSelected: 4 on AVX-512)
  const float* record[kMax];
  hn::Mask<D> lanes[kMax];  // lanes[j] of triangle j; lanes[0] unused (it fills every lane)
  int count = 0;
  HWY_INLINE hn::Vec<D> at(D d, size_t offset) const {
    hn::Vec<D> v = hn::Set(d, record[0][offset]);
    for (int j = 1; j < count; ++j) v = hn::IfThenElse(lanes[j], hn::Set(d, record[j][offset]), v);
    return v;
  }
  HWY_INLINE hn::Mask<D> backFacing(D d) const {
    const hn::RebindToSigned<D> di;
    const auto v = hn::BitCast(di, at(d, kOffBack));
    return hn::RebindMask(d, hn::Not(hn::Eq(v, hn::Zero(di))));
  }
};

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
// Each lane its own triangle among many (deferred shading, blocks crossing several triangle
// edges), AVX-512: the words kOffOriginX .. + 31 of the lanes' records — origin, z, 1/w and
// the planes of varyings 0..7, all that Phong shading with one uv set reads — loaded as two
// vectors per lane and transposed into one vector per word (64 shuffles per 16 words), where
// a gather per word loads 16 elements. Other words are gathered. The same values either way.
template <class D>
struct TransposedTri {
  static_assert(hn::MaxLanes(D()) == 16, "16 lanes of 32 bits");
  static constexpr size_t kFirst = kOffOriginX, kWords = 32;
  GatheredTri<D> gathered;
  HWY_ALIGN float word[kWords][16];
  // records: the batch's records; ids: each lane's record (a valid index in every lane).
  HWY_INLINE TransposedTri(const float* records, hn::Vec<hn::RebindToSigned<D>> ids) {
    const hn::RebindToSigned<D> di;
    gathered = {records, hn::Mul(ids, hn::Set(di, int32_t(kRecordFloats)))};
    HWY_ALIGN int32_t lane_id[16];
    hn::Store(ids, di, lane_id);
    for (size_t half = 0; half < 2; ++half) {
      __m512 r[16], t[16];
      for (int i = 0; i < 16; ++i)
        r[i] = _mm512_loadu_ps(records + size_t(lane_id[i]) * kRecordFloats + kFirst + 16 * half);
      // Pairs of rows, then of pairs (within 128-bit blocks), then blocks across rows.
      for (int i = 0; i < 16; i += 2) {
        t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
        t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
      }
      for (int i = 0; i < 16; i += 4) {  // columns {0,4,8,12}+c of rows i..i+3 in r[i + c]
        auto pd = [](__m512 v) { return _mm512_castps_pd(v); };
        r[i] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[i]), pd(t[i + 2])));
        r[i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[i]), pd(t[i + 2])));
        r[i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[i + 1]), pd(t[i + 3])));
        r[i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[i + 1]), pd(t[i + 3])));
      }
      for (int g = 0; g < 16; g += 8)  // rows g..g+7: columns c and c + 8 in t[g + c], t[g + 4 + c]
        for (int c = 0; c < 4; ++c) {
          t[g + c] = _mm512_shuffle_f32x4(r[g + c], r[g + 4 + c], 0x88);
          t[g + 4 + c] = _mm512_shuffle_f32x4(r[g + c], r[g + 4 + c], 0xDD);
        }
      for (int c = 0; c < 8; ++c) {  // column c and c + 8, all 16 rows
        _mm512_store_ps(word[16 * half + size_t(c)], _mm512_shuffle_f32x4(t[c], t[8 + c], 0x88));
        _mm512_store_ps(word[16 * half + size_t(c) + 8], _mm512_shuffle_f32x4(t[c], t[8 + c], 0xDD));
      }
    }
  }
  HWY_INLINE hn::Vec<D> at(D d, size_t offset) const {
    return offset - kFirst < kWords ? hn::Load(d, word[offset - kFirst]) : gathered.at(d, offset);
  }
  HWY_INLINE hn::Mask<D> backFacing(D d) const { return gathered.backFacing(d); }
};
#endif

// evalPlane() per lane: (a0 + dadx * dx) + dady * dy.
template <class D, class Tri>
HWY_INLINE hn::Vec<D> EvalPlane(D d, const Tri& tri, size_t offset, hn::Vec<D> dx, hn::Vec<D> dy) {
  return hn::Add(hn::Add(tri.at(d, offset), hn::Mul(tri.at(d, offset + 1), dx)),
                 hn::Mul(tri.at(d, offset + 2), dy));
}

// pixelDx / pixelDy per lane: (float(p) + 0.5) - origin.
template <class D, class Tri>
HWY_INLINE hn::Vec<D> LaneDx(D d, const Tri& tri, hn::Vec<hn::RebindToSigned<D>> px) {
  return hn::Sub(hn::Add(hn::ConvertTo(d, px), hn::Set(d, 0.5f)), tri.at(d, kOffOriginX));
}
template <class D, class Tri>
HWY_INLINE hn::Vec<D> LaneDy(D d, const Tri& tri, int32_t py) {
  return hn::Sub(hn::Set(d, float(py) + 0.5f), tri.at(d, kOffOriginY));
}
// Rows per lane (blocks of pixels): the same values, float(py) + 0.5 being exact.
template <class D, class Tri>
HWY_INLINE hn::Vec<D> LaneDy(D d, const Tri& tri, hn::Vec<hn::RebindToSigned<D>> py) {
  return hn::Sub(hn::Add(hn::ConvertTo(d, py), hn::Set(d, 0.5f)), tri.at(d, kOffOriginY));
}

// The perspective-correct varyings of the pixels px of one row (dy = LaneDy of the row):
// w = 1 / (1/w plane), one division per pixel; varying(k) = (varying k / w plane) * w.
template <class D, class Tri>
struct Perspective {
  hn::Vec<D> dx, dy, w;
  HWY_INLINE Perspective(D d, const Tri& tri, hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<D> row_dy)
      : dx(LaneDx(d, tri, px)), dy(row_dy),
        w(hn::Div(hn::Set(d, 1.0f), EvalPlane(d, tri, kOffInvW, dx, row_dy))) {}
  HWY_INLINE hn::Vec<D> varying(D d, const Tri& tri, size_t k) const {
    return hn::Mul(EvalPlane(d, tri, kOffAttr + 3 * k, dx, dy), w);
  }
};

// uv of varyings k at pixel columns qx of rows qy: fragmentUv() per lane.
template <bool kProjected, class D, class Tri>
HWY_INLINE void QuadUv(D d, const Tri& tri, int32_t k, hn::Vec<hn::RebindToSigned<D>> qx,
                       hn::Vec<hn::RebindToSigned<D>> qy, hn::Vec<D> uv[2]) {
  const Perspective<D, Tri> at(d, tri, qx, LaneDy(d, tri, qy));
  uv[0] = at.varying(d, tri, size_t(k));
  uv[1] = at.varying(d, tri, size_t(k) + 1);
  if constexpr (kProjected) {
    const hn::Vec<D> q = at.varying(d, tri, size_t(k) + 2);
    uv[0] = hn::Div(uv[0], q);
    uv[1] = hn::Div(uv[1], q);
  }
}

// ---- array form (arrays.h: interpolateRowTwin)
HWY_NOINLINE void InterpolateRow(const TriangleSetup& t, int32_t x, int32_t y, int32_t count,
                                 int32_t first, int32_t varying_count, float* out,
                                 size_t plane_stride) {
  const hn::ScalableTag<float> d;
  using D = decltype(d);
  TESSERA_TAGS(D);
  const int32_t n = int32_t(hn::Lanes(d));
  const UniformTri<D> tri(t);
  const hn::Vec<D> dy = LaneDy(d, tri, y);
  int32_t i = 0;
  for (; i + n <= count; i += n) {
    const Perspective<D, UniformTri<D>> at(d, tri, LaneIota(di, x + i), dy);
    for (int32_t a = 0; a < varying_count; ++a)
      hn::StoreU(at.varying(d, tri, size_t(first + a)), d, out + size_t(a) * plane_stride + size_t(i));
  }
  if (i == count) return;
  // The last partial vector: whole-vector arithmetic, only `count - i` lanes copied out.
  const Perspective<D, UniformTri<D>> at(d, tri, LaneIota(di, x + i), dy);
  HWY_ALIGN float lanes[kMaxLanes];
  for (int32_t a = 0; a < varying_count; ++a) {
    hn::Store(at.varying(d, tri, size_t(first + a)), d, lanes);
    std::memcpy(out + size_t(a) * plane_stride + size_t(i), lanes, size_t(count - i) * sizeof(float));
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_INTERP_INL_H_
