// Vector twin of color.h: clamping and the 8-bit encodings of a final colour channel.
#if defined(TESSERA_SIMD_COLOR_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_COLOR_INL_H_
#undef TESSERA_SIMD_COLOR_INL_H_
#else
#define TESSERA_SIMD_COLOR_INL_H_
#endif

#include <hwy/highway.h>

#include "detmath-inl.h"
#include "tessera/simd/color.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The colour tables' addresses, fetched once. A call to an accessor inside a kernel costs a
// VZEROUPPER and the spilling of every vector register around it, on every span.
struct ColorTables {
  const uint32_t* srgb_decode;
  const uint32_t* linear_decode;
  const uint32_t* srgb_encode;
};
HWY_INLINE const ColorTables& colorTables() {
  static const ColorTables tables{srgbDecodeTable(), linearDecodeTable(), srgbEncodeTable()};
  return tables;
}

// clamp01() per lane (NaN -> 0).
template <class D, class VF = hn::Vec<D>>
HWY_INLINE VF Clamp01(D d, VF c) {
  return ClampHigh(ClampLow(c, hn::Zero(d)), hn::Set(d, 1.0f));
}

// encodeSrgb8()'s table index per lane: (int)(sqrt(clamp01(c)) * 4096 + 0.5), in [0, 4096].
template <class D>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> SrgbEncodeIndex(D d, hn::Vec<D> c) {
  const hn::RebindToSigned<D> di;
  const hn::Vec<D> s = hn::Sqrt(Clamp01(d, c));
  return hn::ConvertTo(di, hn::Add(hn::Mul(s, hn::Set(d, 4096.0f)), hn::Set(d, 0.5f)));
}

// unorm16ToFloat() per lane, without a division (four fewer per textured vector, on the way
// from the texels to the shading): x / 65535 = x 2^-16 (1 + 2^-16 + 2^-32 + ...), and the
// first three terms summed in this order (each product exact: a power-of-two scaling) round
// to the correctly rounded quotient for every x < 2^16 — all 65536 checked by
// Unorm16MatchesScalar. Lanes at or above 2^16 are outside the contract.
template <class D>
HWY_INLINE hn::Vec<D> Unorm16ToFloat(D d, hn::Vec<hn::RebindToUnsigned<D>> x) {
  const hn::RebindToSigned<D> di;
  const hn::Vec<D> f = hn::ConvertTo(d, hn::BitCast(di, x));
  const hn::Vec<D> tail = hn::Add(hn::Mul(f, hn::Set(d, 0x1p-32f)), hn::Mul(f, hn::Set(d, 0x1p-48f)));
  return hn::Add(hn::Mul(f, hn::Set(d, 0x1p-16f)), tail);
}

// encodeSrgb8() or encodeLinear8() per lane: the byte in the low 8 bits of each lane.
template <class D>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> EncodeChannel(D d, bool srgb, hn::Vec<D> c) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  using VF = hn::Vec<D>;
  if (srgb) return hn::GatherIndex(du, colorTables().srgb_encode, SrgbEncodeIndex(d, c));
  const VF x = hn::Mul(Clamp01(d, c), hn::Set(d, 255.0f));
  const VF magic = hn::Set(d, 12582912.0f);
  return hn::BitCast(du, hn::ConvertTo(di, hn::Sub(hn::Add(x, magic), magic)));
}

#if HWY_TARGET == HWY_AVX3_DL
// The sRGB encode table as byte lookups instead of gathers. The table is non-decreasing (it
// encodes a monotonic curve; checked when this is built), and within each block of 64
// entries it rises by at most a few steps, so
//   table[64 b + o] = base[b] + #{k : step[k][b] <= o}
// with base[b] = table[64 b] and step[k][b] the first offset in block b whose entry exceeds
// base[b] + k (64: none). b <= 64 fits one VPERMI2B lookup (128 entries in two registers).
struct SrgbEncodeBytes {
  static constexpr int kMaxSteps = 8;
  HWY_ALIGN uint8_t base[128] = {};
  HWY_ALIGN uint8_t step[kMaxSteps][128] = {};
  int steps = 0;  // -1: the table does not have this form (then the encode gathers)
  SrgbEncodeBytes() {
    const uint32_t* table = srgbEncodeTable();
    for (int i = 1; i < kSrgbEncodeTableSize; ++i)
      if (table[i] < table[i - 1] || table[i] > 255) steps = -1;
    for (int b = 0; b * 64 < kSrgbEncodeTableSize && steps >= 0; ++b) {
      base[b] = uint8_t(table[b * 64]);
      for (int k = 0; k < kMaxSteps; ++k) step[k][b] = 64;
      for (int o = 63; o >= 0; --o) {
        if (b * 64 + o >= kSrgbEncodeTableSize) continue;
        const int rise = int(table[b * 64 + o]) - base[b];
        if (rise > kMaxSteps) steps = -1;
        for (int k = 0; k < rise && k < kMaxSteps; ++k) step[k][b] = uint8_t(o);
        if (rise > steps && steps >= 0) steps = rise;
      }
    }
  }
};
HWY_INLINE const SrgbEncodeBytes& srgbEncodeBytes() {
  static const SrgbEncodeBytes bytes;
  return bytes;
}
#endif

// Three final channels encoded to 8 bits and packed as RGBA8 (R low, alpha 255).
template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> PackRgb8(D d, bool srgb, const V color[3]) {
  const hn::RebindToUnsigned<D> du;
#if HWY_TARGET == HWY_AVX3_DL
  // The three channels' table lookups as bytes 0..2 of each lane, all at once: the block
  // indices and offsets of the channels packed into one vector, then one byte lookup for the
  // base and one per step — the result bytes are already in RGBA8 order.
  if constexpr (hn::MaxLanes(D()) == 16) {
    const SrgbEncodeBytes& e = srgbEncodeBytes();
    if (srgb && e.steps >= 0) {
      hn::Vec<decltype(du)> block = hn::Zero(du), offset = hn::Zero(du);
      for (int c = 0; c < 3; ++c) {
        const auto index = hn::BitCast(du, SrgbEncodeIndex(d, color[c]));
        block = hn::Or(block, hn::ShiftLeftSame(hn::ShiftRight<6>(index), 8 * c));
        offset = hn::Or(offset, hn::ShiftLeftSame(hn::And(index, hn::Set(du, 63u)), 8 * c));
      }
      auto lookup = [&](const uint8_t* table) {
        return _mm512_permutex2var_epi8(_mm512_load_si512(table), block.raw, _mm512_load_si512(table + 64));
      };
      __m512i bytes = lookup(e.base);
      for (int k = 0; k < e.steps; ++k) {
        const __mmask64 up = _mm512_cmple_epu8_mask(lookup(e.step[k]), offset.raw);
        bytes = _mm512_mask_add_epi8(bytes, up, bytes, _mm512_set1_epi8(1));
      }
      return hn::Or(hn::And(hn::Vec<decltype(du)>{bytes}, hn::Set(du, 0x00FFFFFFu)), hn::Set(du, 0xFF000000u));
    }
  }
#endif
  auto out = hn::Set(du, 0xFF000000u);
  for (int c = 0; c < 3; ++c) out = hn::Or(out, hn::ShiftLeftSame(EncodeChannel(d, srgb, color[c]), 8 * c));
  return out;
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_COLOR_INL_H_
