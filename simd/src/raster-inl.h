// The raster kernel: one set-up triangle into one tile, N pixels of a row per vector.
//
//   coverage : per row span, the three edges at its two ends (64-bit, scalar) reject the
//              span, accept it, or — for an edge crossing it — are evaluated lane by lane in
//              32 bits, which the end values prove exact (64-bit scalar lanes otherwise)
//   depth    : z plane per lane, clamp, LESS against the tile
//   fragment : shadeFragment() of fragment.h per lane, in its exact order of operations
//   write    : colour and depth stored under the lane mask
#if defined(TESSERA_SIMD_RASTER_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_RASTER_INL_H_
#undef TESSERA_SIMD_RASTER_INL_H_
#else
#define TESSERA_SIMD_RASTER_INL_H_
#endif

#include <cstddef>

#include <hwy/highway.h>

#include "shade-inl.h"
#include "tessera/simd/fragment.h"
#include "texture-inl.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Every function is a template over the float descriptor D: full vectors for most
// triangles, 4 lanes for narrow ones (the same per-lane operations, so the same bits).
#define TESSERA_TAGS(D)              \
  const hn::RebindToSigned<D> di;    \
  const hn::RebindToUnsigned<D> du;  \
  (void)di;                          \
  (void)du
constexpr size_t kMaxLanes = 64 / sizeof(float);  // the widest target: AVX-512

template <class D, class VF = hn::Vec<D>>
HWY_INLINE VF Clamp01(D d, VF c) {
  c = hn::IfThenElse(hn::Gt(c, hn::Zero(d)), c, hn::Zero(d));
  return hn::IfThenElse(hn::Lt(c, hn::Set(d, 1.0f)), c, hn::Set(d, 1.0f));
}

// Coverage of pixels gx .. gx+count-1 of row py (cy = its 16.8 centre).
template <class D>
HWY_INLINE hn::Mask<D> SpanCoverage(D d, const TriangleSetup& t, int32_t gx, int32_t count, int64_t cy) {
  TESSERA_TAGS(D);
  using MF = hn::Mask<D>;
  using VU = hn::Vec<hn::RebindToUnsigned<D>>;
  MF covered = hn::FirstN(d, size_t(count));
  const int64_t cx0 = int64_t(gx) * 256 + 128, cx1 = int64_t(gx + count - 1) * 256 + 128;
  for (int e = 0; e < 3; ++e) {
    const int64_t e0 = edgeValue(t, e, cx0, cy), e1 = edgeValue(t, e, cx1, cy);
    if (e0 < 0 && e1 < 0) return hn::FirstN(d, 0);
    if (e0 >= 0 && e1 >= 0) continue;
    const int64_t limit = int64_t(1) << 30;
    if (e0 > -limit && e0 < limit && e1 > -limit && e1 < limit) {
      // E(lane i) = e0 - i * step, |i * step| <= |e0 - e1| < 2^31 on the counted lanes;
      // unsigned arithmetic keeps the (masked-off) lanes past `count` defined.
      const int j = e == 2 ? 0 : e + 1;
      const uint32_t step = uint32_t(int64_t(t.y[j] - t.y[e]) * 256);
      const VU ev = hn::Sub(hn::Set(du, uint32_t(e0)), hn::Mul(hn::Iota(du, 0), hn::Set(du, step)));
      covered = hn::And(covered, hn::RebindMask(d, hn::Not(hn::Lt(hn::BitCast(di, ev), hn::Zero(di)))));
    } else {  // an edge too long for 32 bits: lane by lane in 64 bits
      HWY_ALIGN int32_t in[kMaxLanes] = {};
      for (int32_t i = 0; i < count; ++i)
        in[i] = edgeValue(t, e, int64_t(gx + i) * 256 + 128, cy) >= 0 ? -1 : 0;
      covered = hn::And(covered, hn::RebindMask(d, hn::MaskFromVec(hn::Load(di, in))));
    }
  }
  return covered;
}

// ---- where a span's triangle data comes from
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

// uv of varying pair k at pixel columns qx of row qy: fragmentUv() per lane.
template <class D, class Tri>
HWY_INLINE void QuadUv(D d, const Tri& tri, int32_t k, hn::Vec<hn::RebindToSigned<D>> qx,
                       int32_t qy, hn::Vec<D> uv[2]) {
  const hn::Vec<D> dx = LaneDx(d, tri, qx);
  const hn::Vec<D> dy = LaneDy(d, tri, qy);
  const hn::Vec<D> w = hn::Div(hn::Set(d, 1.0f), EvalPlane(d, tri, kOffInvW, dx, dy));
  uv[0] = hn::Mul(EvalPlane(d, tri, kOffAttr + 3 * k, dx, dy), w);
  uv[1] = hn::Mul(EvalPlane(d, tri, kOffAttr + 3 * (k + 1), dx, dy), w);
}

template <class D>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> EncodeChannel(D d, const DrawParams& p, hn::Vec<D> c) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using VI = hn::Vec<hn::RebindToSigned<D>>;
  if (p.srgb) {
    const VF s = hn::Sqrt(Clamp01(d, c));
    const VI index = hn::ConvertTo(di, hn::Add(hn::Mul(s, hn::Set(d, 4096.0f)), hn::Set(d, 0.5f)));
    return hn::GatherIndex(du, srgbEncodeTable(), index);
  }
  const VF x = hn::Mul(Clamp01(d, c), hn::Set(d, 255.0f));
  const VF magic = hn::Set(d, 12582912.0f);
  return hn::BitCast(du, hn::ConvertTo(di, hn::Sub(hn::Add(x, magic), magic)));
}

// shadeFragment() for the lanes in `pass` at columns px of row py. Returns the lanes kept
// by the alpha test and their colours in *rgba (dst: the current colours).
template <class D, class Tri>
HWY_INLINE hn::Mask<D> ShadeSpan(D d, const Tri& tri, const DrawParams& p,
                                 hn::Vec<hn::RebindToSigned<D>> px, int32_t py, hn::Mask<D> pass,
                                 hn::Vec<hn::RebindToUnsigned<D>> dst,
                                 hn::Vec<hn::RebindToUnsigned<D>>* rgba) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using VI = hn::Vec<hn::RebindToSigned<D>>;
  using VU = hn::Vec<hn::RebindToUnsigned<D>>;
  using MF = hn::Mask<D>;
  const VF dx = LaneDx(d, tri, px);
  const VF dy = LaneDy(d, tri, py);
  const VF w = hn::Div(hn::Set(d, 1.0f), EvalPlane(d, tri, kOffInvW, dx, dy));
  auto varying = [&](int k) { return hn::Mul(EvalPlane(d, tri, kOffAttr + 3 * size_t(k), dx, dy), w); };

  VF albedo[4];
  for (int c = 0; c < 4; ++c) albedo[c] = hn::Set(d, p.base_color[c]);
  if (p.texture) {
    const int32_t k = p.uv_varying;
    const VF u = varying(k), v = varying(k + 1);
    const VI qx = hn::And(px, hn::Set(di, ~1));
    const int32_t qy = py & ~1;
    VF q00[2], q10[2], q01[2];
    QuadUv(d, tri, k, qx, qy, q00);
    QuadUv(d, tri, k, hn::Add(qx, hn::Set(di, 1)), qy, q10);
    QuadUv(d, tri, k, qx, qy + 1, q01);
    const TexLevel& base = p.texture->levels[0];
    const VI lod8 = LodFixed8(d, hn::Sub(q10[0], q00[0]), hn::Sub(q10[1], q00[1]),
                              hn::Sub(q01[0], q00[0]), hn::Sub(q01[1], q00[1]), base.width, base.height);
    VU texel[4];
    SampleTexture(d, *p.texture, u, v, lod8, pass, texel);
    const VF scale = hn::Set(d, 65535.0f);
    for (int c = 0; c < 4; ++c)
      albedo[c] = hn::Mul(albedo[c], hn::Div(hn::ConvertTo(d, hn::BitCast(di, texel[c])), scale));
  }
  if (p.has_color)
    for (int c = 0; c < 4; ++c) albedo[c] = hn::Mul(albedo[c], varying(kColor + c));
  MF keep = pass;
  if (p.alpha_mode == AlphaMode::kMask)
    keep = hn::AndNot(hn::Lt(albedo[3], hn::Set(d, p.alpha_cutoff)), keep);
  if (hn::AllFalse(d, keep)) return keep;

  VF dl[3], sl[3];
  switch (p.shading) {
    case ShadingMode::kFlat:
      for (int c = 0; c < 3; ++c) {
        dl[c] = tri.at(d, kOffFlatD + c);
        sl[c] = tri.at(d, kOffFlatS + c);
      }
      break;
    case ShadingMode::kGouraud: {
      // Lanes on back faces of double-sided materials take the flipped-normal lighting.
      const MF back = p.flip_back_normals ? tri.backFacing(d) : hn::FirstN(d, 0);
      const bool any_back = !hn::AllFalse(d, back), all_back = hn::AllTrue(d, back);
      for (int c = 0; c < 3; ++c) {
        if (!any_back) {
          dl[c] = varying(kGouraudFront + c);
          sl[c] = varying(kGouraudFront + 3 + c);
        } else if (all_back) {
          dl[c] = varying(kGouraudBack + c);
          sl[c] = varying(kGouraudBack + 3 + c);
        } else {
          dl[c] = hn::IfThenElse(back, varying(kGouraudBack + c), varying(kGouraudFront + c));
          sl[c] = hn::IfThenElse(back, varying(kGouraudBack + 3 + c), varying(kGouraudFront + 3 + c));
        }
      }
      break;
    }
    case ShadingMode::kPhong: {
      const VF pos[3] = {varying(kWorldPos), varying(kWorldPos + 1), varying(kWorldPos + 2)};
      VF n[3] = {varying(kNormal), varying(kNormal + 1), varying(kNormal + 2)};
      Normalize3(d, n);
      if (p.flip_back_normals) {
        const MF back = tri.backFacing(d);
        for (VF& c : n) c = hn::IfThenElse(back, hn::Neg(c), c);
      }
      PhongLight(d, *p.lighting, pos, n, dl, sl);
      break;
    }
  }
  VU out = hn::Set(du, 0xFF000000u);
  for (int c = 0; c < 3; ++c) {
    VF color = hn::Add(hn::Add(hn::Mul(hn::Set(d, p.ambient_ka[c]), albedo[c]), hn::Mul(albedo[c], dl[c])), sl[c]);
    if (p.alpha_mode == AlphaMode::kBlend) {
      const VU old = hn::And(hn::ShiftRightSame(dst, 8 * c), hn::Set(du, 255u));
      const VF prev = p.srgb ? hn::Div(hn::ConvertTo(d, hn::BitCast(di, hn::GatherIndex(du, srgbDecodeTable(), hn::BitCast(di, old)))),
                                       hn::Set(d, 65535.0f))
                             : hn::Div(hn::ConvertTo(d, hn::BitCast(di, old)), hn::Set(d, 255.0f));
      const VF a = Clamp01(d, albedo[3]);
      color = hn::Add(hn::Mul(Clamp01(d, color), a), hn::Mul(prev, hn::Sub(hn::Set(d, 1.0f), a)));
    }
    out = hn::Or(out, hn::ShiftLeftSame(EncodeChannel(d, p, color), 8 * c));
  }
  *rgba = out;
  return keep;
}

// Walks the pixels of triangle t inside the tile in spans of Lanes(d): coverage (counted
// when asked), depth at the pixel centres, LESS against the tile. For each span with a lane
// that passes, calls
//   on_span(px, py, pass, z, old_z, depth, index)   (index: the span's first tile element)
// and adds what it returns (fragments kept) to the tile's shaded count.
template <class D, class OnSpan>
HWY_INLINE void ForEachPassingSpan(D d, const TriangleSetup& t, const TileTarget& tile,
                                   OnSpan&& on_span) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using MF = hn::Mask<D>;
  const int32_t n = int32_t(hn::Lanes(d));
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t y_lo = t.min_y > tile.y0 ? t.min_y : tile.y0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  const int32_t y_hi = t.max_y < tile.y0 + tile.height - 1 ? t.max_y : tile.y0 + tile.height - 1;
  const UniformTri<D> tri(t);
  uint64_t shaded = 0;
  for (int32_t py = y_lo; py <= y_hi; ++py) {
    const int64_t cy = int64_t(py) * 256 + 128;
    const VF dy = LaneDy(d, tri, py);
    const size_t row = size_t(py - tile.y0) * size_t(tile.stride);
    for (int32_t gx = x_lo; gx <= x_hi; gx += n) {
      const int32_t count = x_hi - gx + 1 < n ? x_hi - gx + 1 : n;
      const MF covered = SpanCoverage(d, t, gx, count, cy);
      if (hn::AllFalse(d, covered)) continue;
      if (tile.coverage_count) {
        HWY_ALIGN int32_t lanes[kMaxLanes];
        hn::Store(hn::VecFromMask(di, hn::RebindMask(di, covered)), di, lanes);
        uint32_t* counts = tile.coverage_count + size_t(py) * size_t(tile.frame_width) + size_t(gx);
        for (int32_t i = 0; i < count; ++i) counts[i] += lanes[i] ? 1u : 0u;
      }
      const auto px = hn::Iota(di, gx);
      const size_t index = row + size_t(gx - tile.x0);
      float* depth = tile.depth + index;
      const VF z = Clamp01(d, EvalPlane(d, tri, kOffZ, LaneDx(d, tri, px), dy));
      const VF old_z = hn::LoadU(d, depth);
      const MF pass = hn::And(covered, hn::Lt(z, old_z));
      if (hn::AllFalse(d, pass)) continue;
      shaded += on_span(px, py, pass, z, old_z, depth, index);
    }
  }
  if (tile.pixels_shaded) *tile.pixels_shaded += shaded;
}

// Forward shading: colour written per fragment, in order (masked and blended draws).
template <class D>
HWY_NOINLINE void RasterTriangleWith(D d, const TriangleSetup& t, const DrawParams& p, const TileTarget& tile) {
  const hn::RebindToUnsigned<D> du;
  const bool blend = p.alpha_mode == AlphaMode::kBlend;
  const UniformTri<D> tri(t);
  ForEachPassingSpan(d, t, tile, [&](auto px, int32_t py, auto pass, auto z, auto old_z, float* depth, size_t index) -> size_t {
    uint32_t* color = tile.color + index;
    const auto dst = hn::LoadU(du, color);
    hn::Vec<decltype(du)> rgba;
    const auto keep = ShadeSpan(d, tri, p, px, py, pass, dst, &rgba);
    if (hn::AllFalse(d, keep)) return 0;
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, keep), rgba, dst), du, color);
    if (!blend) hn::StoreU(hn::IfThenElse(keep, z, old_z), d, depth);
    return hn::CountTrue(d, keep);
  });
}

// Deferred shading, first half: depth, and the visible triangle's record index per pixel.
template <class D>
HWY_NOINLINE void VisibilityTriangleWith(D d, const TriangleSetup& t, uint32_t record,
                                         const TileTarget& tile) {
  const hn::RebindToUnsigned<D> du;
  const auto id = hn::Set(du, record);
  ForEachPassingSpan(d, t, tile, [&](auto, int32_t, auto pass, auto z, auto old_z, float* depth, size_t index) -> size_t {
    uint32_t* ids = tile.ids + index;
    hn::StoreU(hn::IfThenElse(pass, z, old_z), d, depth);
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, pass), id, hn::LoadU(du, ids)), du, ids);
    return hn::CountTrue(d, pass);
  });
}

// Triangles at most 4 pixels wide in the tile use 4-lane vectors: most lanes of a full
// AVX-512 vector would be masked off.
HWY_INLINE bool Narrow(const TriangleSetup& t, const TileTarget& tile) {
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  return x_hi - x_lo < 4;
}

HWY_NOINLINE void RasterTriangle(const TriangleSetup& t, const DrawParams& p, const TileTarget& tile) {
  if (Narrow(t, tile)) RasterTriangleWith(hn::CappedTag<float, 4>(), t, p, tile);
  else RasterTriangleWith(hn::ScalableTag<float>(), t, p, tile);
}

HWY_NOINLINE void VisibilityTriangle(const TriangleSetup& t, uint32_t record, const TileTarget& tile) {
  if (Narrow(t, tile)) VisibilityTriangleWith(hn::CappedTag<float, 4>(), t, record, tile);
  else VisibilityTriangleWith(hn::ScalableTag<float>(), t, record, tile);
}

// Shades every pixel with a recorded triangle, full vectors across triangle boundaries:
// lanes gather their own triangle's planes, and lanes of different draws are shaded one
// draw at a time.
HWY_NOINLINE void ResolveTile(const TriangleSetup* records, const uint32_t* record_draw,
                              const DrawParams* params, const TileTarget& tile) {
  const hn::ScalableTag<float> d;
  TESSERA_TAGS(decltype(d));
  using VI = hn::Vec<decltype(di)>;
  using VU = hn::Vec<decltype(du)>;
  using MF = hn::Mask<decltype(d)>;
  const int32_t n = int32_t(hn::Lanes(d));
  const float* base = reinterpret_cast<const float*>(records);
  const VU none = hn::Set(du, kNoRecord);
  for (int32_t y = 0; y < tile.height; ++y) {
    const int32_t py = tile.y0 + y;
    const size_t row = size_t(y) * size_t(tile.stride);
    for (int32_t x = 0; x < tile.width; x += n) {
      uint32_t* ids_at = tile.ids + row + size_t(x);
      const VU ids = hn::LoadU(du, ids_at);
      MF todo = hn::And(hn::FirstN(d, size_t(tile.width - x)), hn::RebindMask(d, hn::Not(hn::Eq(ids, none))));
      if (hn::AllFalse(d, todo)) continue;
      // Inactive lanes gather from the first active lane's record (any valid index will do).
      const uint32_t first = hn::ExtractLane(ids, size_t(hn::FindFirstTrue(d, todo)));
      const VI safe = hn::BitCast(di, hn::IfThenElse(hn::RebindMask(du, todo), ids, hn::Set(du, first)));
      const VI px = hn::Iota(di, tile.x0 + x);
      uint32_t* color_at = tile.color + row + size_t(x);
      VU color = hn::LoadU(du, color_at);
      if (hn::AllTrue(d, hn::Or(hn::RebindMask(d, hn::Eq(ids, hn::Set(du, first))), hn::Not(todo)))) {
        // One triangle for the whole span (the common case inside big triangles): broadcast
        // its planes instead of gathering them — the same values, far fewer loads.
        VU rgba;
        const UniformTri<decltype(d)> tri(records[first]);
        const MF keep = ShadeSpan(d, tri, params[record_draw[first]], px, py, todo, color, &rgba);
        color = hn::IfThenElse(hn::RebindMask(du, keep), rgba, color);
      } else {
        const VI draw = hn::BitCast(di, hn::GatherIndex(du, record_draw, safe));
        const GatheredTri<decltype(d)> tri{base, hn::Mul(safe, hn::Set(di, int32_t(kRecordFloats)))};
        while (!hn::AllFalse(d, todo)) {
          const int32_t k = hn::ExtractLane(draw, size_t(hn::FindFirstTrue(d, todo)));
          const MF here = hn::And(hn::RebindMask(d, hn::Eq(draw, hn::Set(di, k))), todo);
          VU rgba;
          const MF keep = ShadeSpan(d, tri, params[k], px, py, here, color, &rgba);
          color = hn::IfThenElse(hn::RebindMask(du, keep), rgba, color);
          todo = hn::AndNot(here, todo);
        }
      }
      hn::StoreU(color, du, color_at);
      hn::StoreU(none, du, ids_at);
    }
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_RASTER_INL_H_
