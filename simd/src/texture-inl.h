// Vector twin of texture.h: LOD from quad derivatives, wrap modes, nearest / bilinear /
// trilinear fetch with gathers. Lanes may sample different mip levels: each distinct level
// among the active lanes is gathered in turn (in practice one or two per vector), except
// that on AVX-512 trilinear filtering gathers every lane's two levels at once (LaneLevels).
// On AVX-512, small footprints are read from a window of texel blocks by permutes instead
// (WindowTexelQuad).
#if defined(TESSERA_SIMD_TEXTURE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_TEXTURE_INL_H_
#undef TESSERA_SIMD_TEXTURE_INL_H_
#else
#define TESSERA_SIMD_TEXTURE_INL_H_
#endif

#include <cstddef>
#include <cstdint>

#include <hwy/highway.h>

#include "color-inl.h"
#include "detmath-inl.h"
#include "tessera/simd/color.h"
#include "tessera/simd/texture.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// lodFixed8() per lane, but 0 in every lane where every lane gives <= 0 (magnification): the
// same samples (SampleTexture reads only the sign of a magnified lane's LOD).
template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> LodFixed8(D d, V dudx, V dvdx, V dudy, V dvdy,
                                                    int32_t width, int32_t height) {
  const hn::RebindToSigned<D> di;
  const V w = hn::Set(d, static_cast<float>(width));
  const V h = hn::Set(d, static_cast<float>(height));
  const V ax = hn::Mul(dudx, w), bx = hn::Mul(dvdx, h), ay = hn::Mul(dudy, w), by = hn::Mul(dvdy, h);
  const V lx = hn::Add(hn::Mul(ax, ax), hn::Mul(bx, bx));
  const V ly = hn::Add(hn::Mul(ay, ay), hn::Mul(by, by));
  const V rho2 = ClampHigh(ClampLow(ClampLow(lx, ly), hn::Set(d, 2.9103830e-11f)), hn::Set(d, 3.4359738e10f));
  // Every lane magnified: lodFixed8() <= 0 in each (lodOfRho2), and the sampler reads no more
  // of a magnified lane's LOD, so 0 stands for it without the log2 (and its division).
  if (hn::AllTrue(d, hn::Le(rho2, hn::Set(d, 1.0f)))) return hn::Zero(di);
  const V lambda = hn::Mul(Log2(d, rho2), hn::Set(d, 0.5f));
  return hn::ConvertTo(di, hn::Mul(lambda, hn::Set(d, 256.0f)));
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE V ReduceCoord(D d, V u, Wrap wrap) {
  const V big = hn::Set(d, 16777216.0f);
  u = ClampHigh(ClampLow(u, hn::Neg(big)), big);
  switch (wrap) {
    case Wrap::kRepeat:
      return hn::Sub(u, hn::Floor(u));
    case Wrap::kMirroredRepeat:
      return hn::Sub(u, hn::Mul(hn::Set(d, 2.0f), hn::Floor(hn::Mul(u, hn::Set(d, 0.5f)))));
    case Wrap::kClampToEdge:
      return ClampHigh(ClampLow(u, hn::Set(d, -1.0f)), hn::Set(d, 2.0f));
  }
  return hn::Zero(d);
}

// (n: the level's size in every lane.)
template <class DI, class VI = hn::Vec<DI>>
HWY_INLINE VI WrapIndex(DI di, VI i, VI vn, Wrap wrap) {
  const VI zero = hn::Zero(di);
  switch (wrap) {
    case Wrap::kClampToEdge: {
      const VI last = hn::Sub(vn, hn::Set(di, 1));
      return hn::Min(hn::Max(i, zero), last);  // integers: exact on every target
    }
    case Wrap::kRepeat:
      return hn::IfThenElse(hn::Lt(i, zero), hn::Add(i, vn),
                            hn::IfThenElse(hn::Lt(i, vn), i, hn::Sub(i, vn)));
    case Wrap::kMirroredRepeat: {
      const VI p = hn::Add(vn, vn);
      const VI r = hn::IfThenElse(hn::Lt(i, zero), hn::Add(i, p),
                                  hn::IfThenElse(hn::Lt(i, p), i, hn::Sub(i, p)));
      return hn::IfThenElse(hn::Lt(r, vn), r, hn::Sub(hn::Sub(p, hn::Set(di, 1)), r));
    }
  }
  return zero;
}

// WrapIndex of an index from a ReduceCoord coordinate that can leave [0, n) on one side only:
// below (kBelow: at least -1, as bilinear's first texel) or above (at most n, as its second
// and nearest's texel). For REPEAT, whose coordinates lie in [0, 1], one fix-up then gives
// the same index as WrapIndex's two.
template <bool kBelow, class DI, class VI = hn::Vec<DI>>
HWY_INLINE VI WrapOneSide(DI di, VI i, VI vn, Wrap wrap) {
  if (wrap != Wrap::kRepeat) return WrapIndex(di, i, vn, wrap);
  if constexpr (kBelow) return hn::IfThenElse(hn::Lt(i, hn::Zero(di)), hn::Add(i, vn), i);
  return hn::IfThenElse(hn::Lt(i, vn), i, hn::Sub(i, vn));
}

// (n: float(size) in every lane.)
template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> FixedCoord(D d, V reduced, V n) {
  const hn::RebindToSigned<D> di;
  return hn::ConvertTo(di, hn::Mul(hn::Mul(reduced, n), hn::Set(d, 256.0f)));
}

// texelIndex() per lane (below 2^31: levels are at most 32768 texels a side) is the sum of a
// column's part and a row's part: ((y >> 2) * blocks_per_row + (x >> 2)) * 16 + (y & 3) * 4 +
// (x & 3). Bilinear's four taps share two columns and two rows, so the parts are made once
// each and added (integers: the same index).
template <class VI>
HWY_INLINE VI TexelColumn(VI x) {
  const hn::DFromV<VI> di;
  return hn::Add(hn::ShiftLeft<4>(hn::ShiftRight<2>(x)), hn::And(x, hn::Set(di, 3)));
}
// The texels of a block row (16 per block) of a level `width` texels wide.
HWY_INLINE int32_t BlockRowTexels(int32_t width) { return ((width + 3) >> 2) * 16; }
template <class VI>
HWY_INLINE VI TexelRow(VI pitch, VI y) {  // pitch: BlockRowTexels(width), per lane
  const hn::DFromV<VI> di;
  return hn::Add(hn::Mul(hn::ShiftRight<2>(y), pitch), hn::ShiftLeft<2>(hn::And(y, hn::Set(di, 3))));
}

// A mip level as the fetches read it, in every lane: its size, its TexelRow pitch, and the
// index of its first texel from `base` — one level broadcast (a TexLevel, from its own first
// texel), or on AVX-512 each lane's own (LaneLevels).
template <class D>
struct LevelLanes {
  hn::Vec<D> width_f, height_f;
  hn::Vec<hn::RebindToSigned<D>> width, height, pitch, first;
  const uint32_t* base;
  int32_t blocks_x = 0, blocks_y = 0;  // one level's blocks per row and column (0: per-lane levels)
  LevelLanes(D d, const TexLevel& l)
      : width_f(hn::Set(d, static_cast<float>(l.width))), height_f(hn::Set(d, static_cast<float>(l.height))),
        width(hn::Set(hn::RebindToSigned<D>(), l.width)), height(hn::Set(hn::RebindToSigned<D>(), l.height)),
        pitch(hn::Set(hn::RebindToSigned<D>(), BlockRowTexels(l.width))), first(hn::Zero(hn::RebindToSigned<D>())),
        base(reinterpret_cast<const uint32_t*>(l.rgba)), blocks_x((l.width + 3) >> 2), blocks_y((l.height + 3) >> 2) {}
  LevelLanes() = default;
};

// Raw RGBA8 texels (R in the low byte) at the texel indices `column + row` of the lanes' levels.
template <class DU, class D, class VI>
HWY_INLINE hn::Vec<DU> GatherTexels(DU du, const LevelLanes<D>& l, VI column, VI row) {
  return hn::GatherIndex(du, l.base, hn::Add(hn::Add(column, row), l.first));
}

#undef TESSERA_LANE_LEVELS  // (this file is compiled once per target)
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
#define TESSERA_LANE_LEVELS 1
// Levels lo..hi of a texture as tables of 16 lanes (lo + i in lane i), from which a vector of
// levels, one per lane, takes LevelLanes: a fetch for all the lanes whatever their levels.
// Texel indices count from level lo's first texel; a hardware gather takes any 32-bit
// index, so the levels need only lie within 2^31 texels of it (make() checks).
struct LaneLevels {
  HWY_ALIGN int32_t width[16] = {}, height[16] = {}, pitch[16] = {}, first[16] = {};
  const uint32_t* base = nullptr;
  int32_t lo = 0;
  bool make(const TextureView& t, int32_t lowest, int32_t highest) {
    lo = lowest;
    base = reinterpret_cast<const uint32_t*>(t.levels[lo].rgba);
    const uintptr_t origin = reinterpret_cast<uintptr_t>(base);
    for (int32_t l = lo; l <= highest; ++l) {
      const TexLevel& level = t.levels[l];
      const int64_t bytes = int64_t(reinterpret_cast<uintptr_t>(level.rgba) - origin);
      const int64_t index = bytes / 4, texels = int64_t(paddedTexels(level.width, level.height));
      if (bytes % 4 != 0 || index < INT32_MIN || index + texels > INT32_MAX) return false;
      const int32_t i = l - lo;
      width[i] = level.width, height[i] = level.height, pitch[i] = BlockRowTexels(level.width);
      first[i] = int32_t(index);
    }
    return true;
  }
  template <class D>
  HWY_INLINE LevelLanes<D> lanes(D d, hn::Vec<hn::RebindToSigned<D>> level) const {
    const hn::RebindToSigned<D> di;
    const auto i = hn::Sub(level, hn::Set(di, lo));
    const auto ii = hn::IndicesFromVec(di, i);
    LevelLanes<D> l;
    l.width = hn::TableLookupLanes(hn::Load(di, width), ii);
    l.height = hn::TableLookupLanes(hn::Load(di, height), ii);
    l.width_f = hn::ConvertTo(d, l.width);  // exact: sizes are at most 32768
    l.height_f = hn::ConvertTo(d, l.height);
    l.pitch = hn::TableLookupLanes(hn::Load(di, pitch), ii);
    l.first = hn::TableLookupLanes(hn::Load(di, first), ii);
    l.base = base;
    return l;
  }
};
#else
#define TESSERA_LANE_LEVELS 0
#endif

#if HWY_TARGET == HWY_AVX3_DL
// The sRGB decode table split into its low and high bytes, 256 each: VPERMI2B tables.
struct SrgbBytes {
  HWY_ALIGN uint8_t lo[256];
  HWY_ALIGN uint8_t hi[256];
  SrgbBytes() {
    const uint32_t* table = srgbDecodeTable();
    for (int i = 0; i < 256; ++i) lo[i] = uint8_t(table[i]), hi[i] = uint8_t(table[i] >> 8);
  }
};
HWY_INLINE const SrgbBytes& srgbBytes() {
  static const SrgbBytes bytes;
  return bytes;
}

// The sRGB decode of every byte of 16 texels without gathers: VPERMI2B looks 64 bytes up in
// a 128-entry table held in two registers (bit 6 picks the register), and bit 7 of each byte
// picks one of two such lookups — four lookups and two blends give the low and the high byte
// of every table entry, where three 16-lane gathers (48 table loads) did before.
HWY_INLINE void SrgbDecodeBytes(const SrgbBytes& s, __m512i texel, __m512i* lo, __m512i* hi) {
  const __mmask64 upper = _mm512_movepi8_mask(texel);
  auto lookup = [&](const uint8_t* table) {
    const __m512i t0 = _mm512_load_si512(table), t1 = _mm512_load_si512(table + 64);
    const __m512i t2 = _mm512_load_si512(table + 128), t3 = _mm512_load_si512(table + 192);
    return _mm512_mask_blend_epi8(upper, _mm512_permutex2var_epi8(t0, texel, t1),
                                  _mm512_permutex2var_epi8(t2, texel, t3));
  };
  *lo = lookup(s.lo);
  *hi = lookup(s.hi);
}
#endif

// How a view's texels are decoded, decided once per call of the sampling kernels rather
// than per fetch (the table comparisons and static-initialisation checks add up).
struct TexelDecode {
  enum Kind { kLinear, kSrgbBytes, kGather } kind;
  const uint32_t* lut;  // kGather: the view's rgb_lut
#if HWY_TARGET == HWY_AVX3_DL
  const SrgbBytes* bytes = nullptr;  // kSrgbBytes
#endif
  explicit TexelDecode(const TextureView& t) : kind(kGather), lut(t.rgb_lut) {
    if (t.rgb_lut == colorTables().linear_decode) kind = kLinear;
#if HWY_TARGET == HWY_AVX3_DL
    else if (t.rgb_lut == colorTables().srgb_decode) kind = kSrgbBytes, bytes = &srgbBytes();
#endif
  }
};

// The first kChannels channels (RGBA, or RGB) of raw texels as 16-bit unorm, through the
// view's tables. The linear table is x * 257 by construction, so it is computed instead of
// gathered (alpha always is).
template <size_t kChannels, class DU>
HWY_INLINE void DecodeTexels(DU du, const TexelDecode& dec, hn::Vec<DU> texel, hn::Vec<DU> out[4]) {
  const hn::RebindToSigned<DU> di;
  const auto byte = hn::Set(du, 255u);
  const auto k257 = hn::Set(du, 257u);
  if constexpr (kChannels == 4) out[3] = hn::Mul(hn::ShiftRight<24>(texel), k257);
  const hn::Vec<DU> c[3] = {hn::And(texel, byte), hn::And(hn::ShiftRight<8>(texel), byte),
                            hn::And(hn::ShiftRight<16>(texel), byte)};
  if (dec.kind == TexelDecode::kLinear) {
    for (int i = 0; i < 3; ++i) out[i] = hn::Mul(c[i], k257);
    return;
  }
#if HWY_TARGET == HWY_AVX3_DL
  if constexpr (hn::MaxLanes(DU()) == 16) {
    if (dec.kind == TexelDecode::kSrgbBytes) {
      __m512i lo, hi;
      SrgbDecodeBytes(*dec.bytes, texel.raw, &lo, &hi);
      const hn::Vec<DU> vlo{lo}, vhi{hi};
      const auto high = hn::Set(du, 0xFF00u);
      out[0] = hn::Or(hn::And(vlo, byte), hn::And(hn::ShiftLeft<8>(vhi), high));
      out[1] = hn::Or(hn::And(hn::ShiftRight<8>(vlo), byte), hn::And(vhi, high));
      out[2] = hn::Or(hn::And(hn::ShiftRight<16>(vlo), byte), hn::And(hn::ShiftRight<8>(vhi), high));
      return;
    }
  }
#endif
  for (int i = 0; i < 3; ++i) out[i] = hn::GatherIndex(du, dec.lut, hn::BitCast(di, c[i]));
}

template <size_t kChannels, class DU, class D, class VI>
HWY_INLINE void FetchTexels(DU du, const TexelDecode& dec, const LevelLanes<D>& l, VI x, VI y,
                            hn::Vec<DU> out[4]) {
  DecodeTexels<kChannels>(du, dec, GatherTexels(du, l, TexelColumn(x), TexelRow(l.pitch, y)), out);
}

template <size_t kChannels, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleNearest(D d, const TextureView& t, const TexelDecode& dec, const LevelLanes<D>& l, V us,
                              V vs, hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const auto x = WrapOneSide<false>(di, hn::ShiftRight<8>(FixedCoord(d, us, l.width_f)), l.width, t.sampler.wrap_s);
  const auto y = WrapOneSide<false>(di, hn::ShiftRight<8>(FixedCoord(d, vs, l.height_f)), l.height, t.sampler.wrap_t);
  FetchTexels<kChannels>(du, dec, l, x, y, out);
}

#undef TESSERA_TEXEL_WINDOW  // (this file is compiled once per target)
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
#define TESSERA_TEXEL_WINDOW 1
// Bilinear's 2x2 texels of one level for 16 lanes whose texels all lie in a window of 3x3
// blocks (12x12 texels) around lane 0's block: nine loads, then per tap two permutes and a
// blend per block row (VPERMI2D over its first two blocks, VPERMD over the third) and two
// blends between the rows, where a 16-lane gather issues about every 17 cycles on this
// Zen 5 host whatever its mask. The same texels. False where some lane's texels lie outside
// the window, or the level has fewer than 3x3 blocks.
//
// Where the lanes are a 4x4 block of pixels and the footprint is at most a texel per pixel,
// every lane's texels lie within 4 of lane 0's, so within the window: 93-99.9 % of the
// narrow fetches of the textured scenes fit (wrap, and blocks across uv seams, miss). A
// window placed by the lanes' lowest texel instead (a 2x2-block window from a reduction)
// saved less: the reduction lengthened the chain of dependent operations before the loads.
template <class DU, class D, class VI>
HWY_INLINE bool WindowTexelQuad(DU du, const LevelLanes<D>& l, VI xa, VI xb, VI ya, VI yb, hn::Vec<DU> raw[4]) {
  const hn::RebindToSigned<DU> di;
  if (l.blocks_x < 3 || l.blocks_y < 3) return false;
  const VI x_min = hn::Min(xa, xb), x_max = hn::Max(xa, xb), y_min = hn::Min(ya, yb), y_max = hn::Max(ya, yb);
  // The window: blocks bx..bx + 2 of block rows by..by + 2, moved inside the level at its
  // borders (its loads stay within the level).
  const int32_t x_block = (hn::GetLane(xa) >> 2) - 1, y_block = (hn::GetLane(ya) >> 2) - 1;
  const int32_t bx = x_block < 0 ? 0 : x_block < l.blocks_x - 3 ? x_block : l.blocks_x - 3;
  const int32_t by = y_block < 0 ? 0 : y_block < l.blocks_y - 3 ? y_block : l.blocks_y - 3;
  const VI x0 = hn::Set(di, 4 * bx), y0 = hn::Set(di, 4 * by), twelve = hn::Set(di, 12);
  const auto inside = hn::And(hn::And(hn::Not(hn::Lt(x_min, x0)), hn::Lt(x_max, hn::Add(x0, twelve))),
                              hn::And(hn::Not(hn::Lt(y_min, y0)), hn::Lt(y_max, hn::Add(y0, twelve))));
  if (!hn::AllTrue(di, inside)) return false;
  const uint32_t* first = l.base + (size_t(by) * size_t(l.blocks_x) + size_t(bx)) * 16;
  const size_t pitch = size_t(l.blocks_x) * 16;
  __m512i w[3][3];
  for (size_t r = 0; r < 3; ++r)
    for (size_t c = 0; c < 3; ++c) w[r][c] = _mm512_loadu_si512(first + r * pitch + c * 16);
  // A texel's index among its block row's three blocks: its TexelColumn from block bx on and
  // its row within the block; which block row, from its row.
  const VI from = hn::Set(di, 16 * bx), three = hn::Set(di, 3);
  const VI ca = hn::Sub(TexelColumn(xa), from), cb = hn::Sub(TexelColumn(xb), from);
  const VI ra = hn::ShiftLeft<2>(hn::And(ya, three)), rb = hn::ShiftLeft<2>(hn::And(yb, three));
  const VI y4 = hn::Add(y0, hn::Set(di, 4)), y8 = hn::Add(y0, hn::Set(di, 8)), k31 = hn::Set(di, 31);
  const __mmask16 a1 = hn::Not(hn::Lt(ya, y4)).raw, a2 = hn::Not(hn::Lt(ya, y8)).raw;
  const __mmask16 b1 = hn::Not(hn::Lt(yb, y4)).raw, b2 = hn::Not(hn::Lt(yb, y8)).raw;
  auto tap = [&](VI c, VI r, __mmask16 row1, __mmask16 row2) {
    const VI iv = hn::Add(c, r);
    const __m512i i = iv.raw;
    const __mmask16 third = hn::Gt(iv, k31).raw;
    auto row = [&](size_t k) {
      return _mm512_mask_blend_epi32(third, _mm512_permutex2var_epi32(w[k][0], i, w[k][1]),
                                     _mm512_permutexvar_epi32(i, w[k][2]));
    };
    return hn::Vec<DU>{_mm512_mask_blend_epi32(row2, _mm512_mask_blend_epi32(row1, row(0), row(1)), row(2))};
  };
  raw[0] = tap(ca, ra, a1, a2);
  raw[1] = tap(cb, ra, a1, a2);
  raw[2] = tap(ca, rb, b1, b2);
  raw[3] = tap(cb, rb, b1, b2);
  return true;
}
#else
#define TESSERA_TEXEL_WINDOW 0
#endif

// The 2x2 raw texels of bilinear filtering (t00, t10, t01, t11): by four 32-bit gathers, or
// on AVX-512 from a window of blocks where `narrow` says the footprint is likely small (at
// most about a texel per pixel: magnification, trilinear's coarser level). (At the finer
// level too, 1-2 texels per pixel, fewer vectors fit, and the mispredicted checks cost more
// than the gathers saved: Avocado +2.5 %, DamagedHelmet +1.6 %.)
// (Measured on AVX3_DL: a 64-bit gather of each texel with its right neighbour, where both
// lie in one block row, and masked gathers for the other lanes, took 1-2.5 % longer per
// textured frame: in a block of 4x4 pixels some lane nearly always straddles two blocks.)
template <class DU, class D, class VI>
HWY_INLINE void FetchTexelQuad(DU du, const LevelLanes<D>& l, VI xa, VI xb, VI ya, VI yb, hn::Vec<DU> raw[4], bool narrow) {
#if TESSERA_TEXEL_WINDOW
  if constexpr (hn::MaxLanes(DU()) == 16) {
    if (narrow && WindowTexelQuad(du, l, xa, xb, ya, yb, raw)) return;
  }
#else
  (void)narrow;
#endif
  const VI ca = TexelColumn(xa), cb = TexelColumn(xb), ra = TexelRow(l.pitch, ya), rb = TexelRow(l.pitch, yb);
  raw[0] = GatherTexels(du, l, ca, ra);
  raw[1] = GatherTexels(du, l, cb, ra);
  raw[2] = GatherTexels(du, l, ca, rb);
  raw[3] = GatherTexels(du, l, cb, rb);
}

// Bilinear filtering of level l in two halves: the fetch of the 2x2 texels, and the filter.
// Trilinear fetches both levels before it filters either, so that the second level's
// gathers need not wait for the first level's filter.
template <class D>
struct BilinearTaps {
  hn::Vec<hn::RebindToUnsigned<D>> raw[4];  // t00, t10, t01, t11
  hn::Vec<hn::RebindToUnsigned<D>> fx, fy;  // 8-bit weights
};

template <class D, class V = hn::Vec<D>>
HWY_INLINE void FetchBilinear(D d, const TextureView& t, const LevelLanes<D>& l, V us, V vs, BilinearTaps<D>* taps,
                               bool narrow = false) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const auto half = hn::Set(di, 128);
  const auto sx = hn::Sub(FixedCoord(d, us, l.width_f), half);
  const auto sy = hn::Sub(FixedCoord(d, vs, l.height_f), half);
  const auto x0 = hn::ShiftRight<8>(sx), y0 = hn::ShiftRight<8>(sy);
  const auto byte = hn::Set(di, 255);
  taps->fx = hn::BitCast(du, hn::And(sx, byte));
  taps->fy = hn::BitCast(du, hn::And(sy, byte));
  const auto one = hn::Set(di, 1);
  const auto xa = WrapOneSide<true>(di, x0, l.width, t.sampler.wrap_s);
  const auto xb = WrapOneSide<false>(di, hn::Add(x0, one), l.width, t.sampler.wrap_s);
  const auto ya = WrapOneSide<true>(di, y0, l.height, t.sampler.wrap_t);
  const auto yb = WrapOneSide<false>(di, hn::Add(y0, one), l.height, t.sampler.wrap_t);
  FetchTexelQuad(du, l, xa, xb, ya, yb, taps->raw, narrow);
}

template <size_t kChannels, class D>
HWY_INLINE void FilterBilinear(D /*d*/, const TexelDecode& dec, const BilinearTaps<D>& taps,
                               hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  using VU = hn::Vec<decltype(du)>;
  const auto byte = hn::Set(di, 255);
  const VU fx = taps.fx, fy = taps.fy;
  const VU* raw = taps.raw;
  // a * (256 - f) + b * f = a * 256 + f * (b - a): the same integer (32-bit arithmetic is
  // exact modulo 2^32, and every result here is below 2^32), with one multiply, not two.
  const auto round = hn::Set(du, 32768u);
  auto across = [&](VU a, VU b) { return hn::Add(hn::ShiftLeft<8>(a), hn::Mul(hn::Sub(b, a), fx)); };
  auto down = [&](VU top, VU bot) { return hn::Add(hn::ShiftLeft<8>(top), hn::Mul(hn::Sub(bot, top), fy)); };
  auto filter = [&](VU t00, VU t10, VU t01, VU t11) { return down(across(t00, t10), across(t01, t11)); };
  if (dec.kind == TexelDecode::kLinear) {
    // The linear decode is x * 257, and filtering is linear: the bytes are filtered and the
    // sum scaled once, 257 X = (X << 8) + X — the same integer below 2^32 (X < 255 * 2^16).
    // Across, R and B (G and A) go together, one in each 16-bit half: each half's
    // a * 256 + f * (b - a) lies in [0, 65280], so the 32-bit result (exact modulo 2^32) is
    // the two halves' own side by side.
    const VU pairs = hn::Set(du, 0x00FF00FFu), half = hn::Set(du, 0xFFFFu);
    VU top[4], bot[4];
    auto split = [&](VU t, VU b, size_t c) {
      top[c] = hn::And(t, half), top[c + 2] = hn::ShiftRight<16>(t);
      bot[c] = hn::And(b, half), bot[c + 2] = hn::ShiftRight<16>(b);
    };
    auto rb = [&](VU texel) { return hn::And(texel, pairs); };
    split(across(rb(raw[0]), rb(raw[1])), across(rb(raw[2]), rb(raw[3])), 0);
    if constexpr (kChannels == 4) {
      auto ga = [&](VU texel) { return hn::And(hn::ShiftRight<8>(texel), pairs); };
      split(across(ga(raw[0]), ga(raw[1])), across(ga(raw[2]), ga(raw[3])), 1);
    } else {
      auto g = [&](VU texel) { return hn::And(hn::ShiftRight<8>(texel), hn::BitCast(du, byte)); };
      top[1] = across(g(raw[0]), g(raw[1]));
      bot[1] = across(g(raw[2]), g(raw[3]));
    }
    for (size_t c = 0; c < kChannels; ++c) {
      const VU x = down(top[c], bot[c]);
      out[c] = hn::ShiftRight<16>(hn::Add(hn::Add(hn::ShiftLeft<8>(x), x), round));
    }
    return;
  }
  VU t00[4], t10[4], t01[4], t11[4];
  DecodeTexels<kChannels>(du, dec, raw[0], t00);
  DecodeTexels<kChannels>(du, dec, raw[1], t10);
  DecodeTexels<kChannels>(du, dec, raw[2], t01);
  DecodeTexels<kChannels>(du, dec, raw[3], t11);
  for (size_t c = 0; c < kChannels; ++c)
    out[c] = hn::ShiftRight<16>(hn::Add(filter(t00[c], t10[c], t01[c], t11[c]), round));
}

template <size_t kChannels, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleBilinear(D d, const TextureView& t, const TexelDecode& dec, const LevelLanes<D>& l, V us, V vs,
                               hn::Vec<hn::RebindToUnsigned<D>> out[4], bool narrow = false) {
  BilinearTaps<D> taps;
  FetchBilinear(d, t, l, us, vs, &taps, narrow);
  FilterBilinear<kChannels>(d, dec, taps, out);
}

// Level lv for every lane: bilinear where `linear`, nearest elsewhere.
template <size_t kChannels, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleLevel(D d, const TextureView& t, const TexelDecode& dec, const LevelLanes<D>& lv, bool all_linear,
                            bool all_nearest, hn::Mask<D> linear, V us, V vs,
                            hn::Vec<hn::RebindToUnsigned<D>> s[4], bool narrow = false) {
  const hn::RebindToUnsigned<D> du;
  if (all_linear) {
    SampleBilinear<kChannels>(d, t, dec, lv, us, vs, s, narrow);
  } else if (all_nearest) {
    SampleNearest<kChannels>(d, t, dec, lv, us, vs, s);
  } else {
    hn::Vec<decltype(du)> b[4];
    SampleBilinear<kChannels>(d, t, dec, lv, us, vs, s);
    SampleNearest<kChannels>(d, t, dec, lv, us, vs, b);
    for (size_t c = 0; c < kChannels; ++c) s[c] = hn::IfThenElse(hn::RebindMask(du, linear), s[c], b[c]);
  }
}

// Samples, for the lanes in `active` (at least one), the level given per lane in `level`,
// with bilinear filtering where `linear` is set and nearest elsewhere. Other lanes: any value.
template <size_t kChannels, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleLevels(D d, const TextureView& t, const TexelDecode& dec, hn::Vec<hn::RebindToSigned<D>> level,
                             hn::Mask<D> linear, V us, V vs, hn::Mask<D> active,
                             hn::Vec<hn::RebindToUnsigned<D>> out[4], bool narrow = false) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const bool all_linear = hn::AllTrue(d, hn::Or(linear, hn::Not(active)));
  const bool all_nearest = hn::AllFalse(d, hn::And(linear, active));
  int32_t l = hn::ExtractLane(level, size_t(hn::FindFirstTrue(d, active)));
  auto here = hn::And(hn::RebindMask(d, hn::Eq(level, hn::Set(di, l))), active);
  // The common case, all active lanes on one level: sampled straight into `out`, without
  // merging lanes (merges of arrays kept in memory cost store-forwarding stalls).
  if (hn::AllTrue(d, hn::Or(here, hn::Not(active)))) {
    SampleLevel<kChannels>(d, t, dec, LevelLanes<D>(d, t.levels[l]), all_linear, all_nearest, linear, us, vs, out,
                           narrow);
    return;
  }
  for (size_t c = 0; c < kChannels; ++c) out[c] = hn::Zero(du);
  for (;;) {
    hn::Vec<decltype(du)> s[4];
    SampleLevel<kChannels>(d, t, dec, LevelLanes<D>(d, t.levels[l]), all_linear, all_nearest, linear, us, vs, s);
    for (size_t c = 0; c < kChannels; ++c) out[c] = hn::IfThenElse(hn::RebindMask(du, here), s[c], out[c]);
    active = hn::AndNot(here, active);
    if (hn::AllFalse(d, active)) return;
    l = hn::ExtractLane(level, size_t(hn::FindFirstTrue(d, active)));
    here = hn::And(hn::RebindMask(d, hn::Eq(level, hn::Set(di, l))), active);
  }
}

// Trilinear's two fetches: level `level` for the lanes in `active` into out, level + 1 for
// the lanes in `blend` (a subset of them) into b. In a vector across a level boundary, the
// coarser level of some lanes is the finer of others: each level either set needs is
// sampled once for both (levels {l, l + 1}: three passes, not four).
template <size_t kChannels, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleTwoLevels(D d, const TextureView& t, const TexelDecode& dec,
                                hn::Vec<hn::RebindToSigned<D>> level, hn::Mask<D> linear, V us, V vs,
                                hn::Mask<D> active, hn::Mask<D> blend, hn::Vec<hn::RebindToUnsigned<D>> out[4],
                                hn::Vec<hn::RebindToUnsigned<D>> b[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const auto next = hn::Add(level, hn::Set(di, 1));
  const int32_t first = hn::ExtractLane(level, size_t(hn::FindFirstTrue(d, active)));
  if (hn::AllTrue(d, hn::Or(hn::RebindMask(d, hn::Eq(level, hn::Set(di, first))), hn::Not(active)))) {
    // One level for every lane, the next for the blended ones (next exists: a lane blends
    // only below the last level). Both bilinear: both fetched before either is filtered
    // (one thread: Avocado -6 %, Duck, DamagedHelmet and sphere 64 -1 to -2 %).
    if (hn::AllTrue(d, hn::Or(linear, hn::Not(active)))) {
      BilinearTaps<D> fine, coarse;
      FetchBilinear(d, t, LevelLanes<D>(d, t.levels[first]), us, vs, &fine);
      FetchBilinear(d, t, LevelLanes<D>(d, t.levels[first + 1]), us, vs, &coarse, true);
      FilterBilinear<kChannels>(d, dec, fine, out);
      FilterBilinear<kChannels>(d, dec, coarse, b);
      return;
    }
    SampleLevels<kChannels>(d, t, dec, level, linear, us, vs, active, out);  // one level each: two passes
    SampleLevels<kChannels>(d, t, dec, next, linear, us, vs, blend, b);
    return;
  }
  const auto todo = hn::Or(active, blend);
  const bool all_linear = hn::AllTrue(d, hn::Or(linear, hn::Not(todo)));
  const bool all_nearest = hn::AllFalse(d, hn::And(linear, todo));
#if TESSERA_LANE_LEVELS
  if constexpr (hn::MaxLanes(d) == 16) {
    // Each lane's two levels in one fetch each (bilinear), not a pass per level: blocks
    // across triangles with different texel densities often span three or four levels.
    // (Every lane's level is valid, and a lane blends only below the last level.)
    const auto coarse_level = hn::IfThenElse(hn::RebindMask(di, blend), next, level);
    const int32_t lo = hn::GetLane(hn::MinOfLanes(di, level));
    const int32_t hi = hn::GetLane(hn::MaxOfLanes(di, coarse_level));
    LaneLevels levels;
    if (all_linear && levels.make(t, lo, hi)) {
      BilinearTaps<D> fine, coarse;
      FetchBilinear(d, t, levels.lanes(d, level), us, vs, &fine);
      FetchBilinear(d, t, levels.lanes(d, coarse_level), us, vs, &coarse);
      FilterBilinear<kChannels>(d, dec, fine, out);
      FilterBilinear<kChannels>(d, dec, coarse, b);
      return;
    }
  }
#endif
  for (size_t c = 0; c < kChannels; ++c) out[c] = b[c] = hn::Zero(du);
  auto fine = active, coarse = blend;  // the lanes still waiting for each fetch
  for (;;) {
    const int32_t l = !hn::AllFalse(d, fine) ? hn::ExtractLane(level, size_t(hn::FindFirstTrue(d, fine)))
                                             : hn::ExtractLane(next, size_t(hn::FindFirstTrue(d, coarse)));
    const auto as_fine = hn::And(hn::RebindMask(d, hn::Eq(level, hn::Set(di, l))), fine);
    const auto as_coarse = hn::And(hn::RebindMask(d, hn::Eq(next, hn::Set(di, l))), coarse);
    hn::Vec<decltype(du)> s[4];
    SampleLevel<kChannels>(d, t, dec, LevelLanes<D>(d, t.levels[l]), all_linear, all_nearest, linear, us, vs, s);
    for (size_t c = 0; c < kChannels; ++c) {
      out[c] = hn::IfThenElse(hn::RebindMask(du, as_fine), s[c], out[c]);
      b[c] = hn::IfThenElse(hn::RebindMask(du, as_coarse), s[c], b[c]);
    }
    fine = hn::AndNot(as_fine, fine);
    coarse = hn::AndNot(as_coarse, coarse);
    if (hn::AllFalse(d, hn::Or(fine, coarse))) return;
  }
}

// sampleTexture() of texture.h per lane, for the lanes in `active` (others: any value). With
// kChannels = 3, only RGB: out[3] is left as it was (opaque surfaces ignore texture alpha).
template <size_t kChannels = 4, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleTexture(D d, const TextureView& t, const TexelDecode& dec, V u, V v,
                              hn::Vec<hn::RebindToSigned<D>> lod8, hn::Mask<D> active,
                              hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const V us = ReduceCoord(d, u, t.sampler.wrap_s);
  const V vs = ReduceCoord(d, v, t.sampler.wrap_t);
  const auto zero = hn::Zero(di);
  const auto mag = hn::Not(hn::Gt(lod8, zero));
  const auto last = hn::Set(di, t.level_count - 1);
  auto level = zero;
  auto f = zero;
  switch (t.sampler.mip) {
    case MipMode::kNone:
      break;
    case MipMode::kNearest: {
      const auto l = hn::ShiftRight<8>(hn::Add(lod8, hn::Set(di, 127)));
      level = hn::IfThenElse(mag, zero, hn::Min(l, last));
      break;
    }
    case MipMode::kLinear: {
      const auto l = hn::ShiftRight<8>(lod8);
      const auto top = hn::Not(hn::Lt(l, last));
      level = hn::IfThenElse(mag, zero, hn::IfThenElse(top, last, l));
      f = hn::IfThenElse(hn::Or(mag, top), zero, hn::And(lod8, hn::Set(di, 255)));
      break;
    }
  }
  const bool mag_linear = t.sampler.mag_linear, min_linear = t.sampler.min_linear;
  const hn::Mask<D> linear =
      mag_linear == min_linear ? (mag_linear ? hn::FirstN(d, hn::Lanes(d)) : hn::FirstN(d, 0))
                               : hn::RebindMask(d, mag_linear ? mag : hn::Not(mag));
  if (hn::AllFalse(d, active)) return;
  const auto blend = hn::And(hn::RebindMask(d, hn::Gt(f, zero)), active);
  if (hn::AllFalse(d, blend)) {
    const bool magnified = hn::AllTrue(d, hn::Or(hn::RebindMask(d, mag), hn::Not(active)));
    SampleLevels<kChannels>(d, t, dec, level, linear, us, vs, active, out, magnified);
    return;
  }
  hn::Vec<decltype(du)> b[4];
  SampleTwoLevels<kChannels>(d, t, dec, level, linear, us, vs, active, blend, out, b);
  const auto fu = hn::BitCast(du, f);
  for (size_t c = 0; c < kChannels; ++c) {  // a * (256 - f) + b * f as in FilterBilinear
    const auto mixed = hn::ShiftRight<8>(
        hn::Add(hn::Add(hn::ShiftLeft<8>(out[c]), hn::Mul(hn::Sub(b[c], out[c]), fu)), hn::Set(du, 128u)));
    out[c] = hn::IfThenElse(hn::RebindMask(du, blend), mixed, out[c]);
  }
}

// sampleVolume() of texture.h per lane: each lane's slices are its own (LevelLanes' first
// texel per lane; no texel window, which reads one level's blocks around lane 0).
template <size_t kChannels = 4, class D, class V = hn::Vec<D>>
HWY_INLINE void SampleVolume(D d, const TextureView& t, const TexelDecode& dec, V s, V tc, V r,
                             hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const V us = ReduceCoord(d, s, t.sampler.wrap_s);
  const V vs = ReduceCoord(d, tc, t.sampler.wrap_t);
  const V ws = ReduceCoord(d, r, t.sampler.wrap_r);
  LevelLanes<D> l(d, t.levels[0]);
  l.blocks_x = l.blocks_y = 0;
  const auto depth = hn::Set(di, t.depth), slice = hn::Set(di, t.slice_texels);
  const auto z_fixed = FixedCoord(d, ws, hn::Set(d, static_cast<float>(t.depth)));
  if (!t.sampler.mag_linear) {
    l.first = hn::Mul(WrapOneSide<false>(di, hn::ShiftRight<8>(z_fixed), depth, t.sampler.wrap_r), slice);
    SampleNearest<kChannels>(d, t, dec, l, us, vs, out);
    return;
  }
  const auto sz = hn::Sub(z_fixed, hn::Set(di, 128));
  const auto z0 = hn::ShiftRight<8>(sz);
  LevelLanes<D> la = l, lb = l;
  la.first = hn::Mul(WrapOneSide<true>(di, z0, depth, t.sampler.wrap_r), slice);
  lb.first = hn::Mul(WrapOneSide<false>(di, hn::Add(z0, hn::Set(di, 1)), depth, t.sampler.wrap_r), slice);
  BilinearTaps<D> ta, tb;
  FetchBilinear(d, t, la, us, vs, &ta);
  FetchBilinear(d, t, lb, us, vs, &tb);
  hn::Vec<decltype(du)> b[4];
  FilterBilinear<kChannels>(d, dec, ta, out);
  FilterBilinear<kChannels>(d, dec, tb, b);
  const auto f = hn::BitCast(du, hn::And(sz, hn::Set(di, 255)));
  for (size_t c = 0; c < kChannels; ++c)  // a * (256 - f) + b * f as in SampleTexture
    out[c] = hn::ShiftRight<8>(hn::Add(hn::Add(hn::ShiftLeft<8>(out[c]), hn::Mul(hn::Sub(b[c], out[c]), f)),
                                       hn::Set(du, 128u)));
}

// ---- array form (arrays.h: sampleArrayTwin)
HWY_NOINLINE void SampleArray(const TextureView& t, const float* u, const float* v,
                              const int32_t* lod8, size_t count, uint32_t* texels,
                              size_t plane_stride) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  constexpr size_t kLanes = HWY_MAX_BYTES / sizeof(float);  // lanes of this target, at most
  const size_t n = hn::Lanes(d);
  const auto all = hn::FirstN(d, n);
  hn::Vec<decltype(du)> out[4];
  const TexelDecode dec(t);
  size_t i = 0;
  for (; i + n <= count; i += n) {
    SampleTexture(d, t, dec, hn::LoadU(d, u + i), hn::LoadU(d, v + i), hn::LoadU(di, lod8 + i), all, out);
    for (int c = 0; c < 4; ++c) hn::StoreU(out[c], du, texels + size_t(c) * plane_stride + i);
  }
  if (i == count) return;
  // The last partial vector from zero-padded copies; only `count - i` lanes are active.
  const size_t rest = count - i;
  HWY_ALIGN float us[kLanes] = {}, vs[kLanes] = {};
  HWY_ALIGN int32_t ls[kLanes] = {};
  HWY_ALIGN uint32_t lanes[kLanes];
  for (size_t k = 0; k < rest; ++k) us[k] = u[i + k], vs[k] = v[i + k], ls[k] = lod8[i + k];
  SampleTexture(d, t, dec, hn::Load(d, us), hn::Load(d, vs), hn::Load(di, ls), hn::FirstN(d, rest), out);
  for (int c = 0; c < 4; ++c) {
    hn::Store(out[c], du, lanes);
    for (size_t k = 0; k < rest; ++k) texels[size_t(c) * plane_stride + i + k] = lanes[k];
  }
}

// ---- array form (arrays.h: sampleVolumeArrayTwin)
HWY_NOINLINE void SampleVolumeArray(const TextureView& t, const float* s, const float* tc, const float* r,
                                    size_t count, uint32_t* texels, size_t plane_stride) {
  const hn::ScalableTag<float> d;
  const hn::RebindToUnsigned<decltype(d)> du;
  constexpr size_t kLanes = HWY_MAX_BYTES / sizeof(float);
  const size_t n = hn::Lanes(d);
  hn::Vec<decltype(du)> out[4];
  const TexelDecode dec(t);
  HWY_ALIGN uint32_t lanes[kLanes];
  for (size_t i = 0; i < count; i += n) {
    const size_t m = count - i < n ? count - i : n;
    // Partial vectors from zero-padded copies (zero coordinates sample any valid texel).
    HWY_ALIGN float cs[kLanes] = {}, ct[kLanes] = {}, cr[kLanes] = {};
    for (size_t k = 0; k < m; ++k) cs[k] = s[i + k], ct[k] = tc[i + k], cr[k] = r[i + k];
    SampleVolume(d, t, dec, hn::Load(d, cs), hn::Load(d, ct), hn::Load(d, cr), out);
    for (int c = 0; c < 4; ++c) {
      hn::Store(out[c], du, lanes);
      for (size_t k = 0; k < m; ++k) texels[size_t(c) * plane_stride + i + k] = lanes[k];
    }
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_TEXTURE_INL_H_
