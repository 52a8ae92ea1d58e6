// Vector twin of texture.h: LOD from quad derivatives, wrap modes, nearest / bilinear /
// trilinear fetch with gathers. Lanes may sample different mip levels: each distinct level
// among the active lanes is gathered in turn (in practice one or two per vector).
#if defined(TESSERA_SIMD_TEXTURE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_TEXTURE_INL_H_
#undef TESSERA_SIMD_TEXTURE_INL_H_
#else
#define TESSERA_SIMD_TEXTURE_INL_H_
#endif

#include <hwy/highway.h>

#include "detmath-inl.h"
#include "tessera/simd/color.h"
#include "tessera/simd/texture.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> LodFixed8(D d, V dudx, V dvdx, V dudy, V dvdy,
                                                    int32_t width, int32_t height) {
  const hn::RebindToSigned<D> di;
  const V w = hn::Set(d, static_cast<float>(width));
  const V h = hn::Set(d, static_cast<float>(height));
  const V ax = hn::Mul(dudx, w), bx = hn::Mul(dvdx, h), ay = hn::Mul(dudy, w), by = hn::Mul(dvdy, h);
  const V lx = hn::Add(hn::Mul(ax, ax), hn::Mul(bx, bx));
  const V ly = hn::Add(hn::Mul(ay, ay), hn::Mul(by, by));
  V rho2 = hn::IfThenElse(hn::Gt(lx, ly), lx, ly);
  const V lo = hn::Set(d, 2.9103830e-11f), hi = hn::Set(d, 3.4359738e10f);
  rho2 = hn::IfThenElse(hn::Gt(rho2, lo), rho2, lo);
  rho2 = hn::IfThenElse(hn::Lt(rho2, hi), rho2, hi);
  const V lambda = hn::Mul(Log2(d, rho2), hn::Set(d, 0.5f));
  return hn::ConvertTo(di, hn::Mul(lambda, hn::Set(d, 256.0f)));
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE V ReduceCoord(D d, V u, Wrap wrap) {
  const V big = hn::Set(d, 16777216.0f);
  u = hn::IfThenElse(hn::Gt(u, hn::Neg(big)), u, hn::Neg(big));
  u = hn::IfThenElse(hn::Lt(u, big), u, big);
  switch (wrap) {
    case Wrap::kRepeat:
      return hn::Sub(u, hn::Floor(u));
    case Wrap::kMirroredRepeat:
      return hn::Sub(u, hn::Mul(hn::Set(d, 2.0f), hn::Floor(hn::Mul(u, hn::Set(d, 0.5f)))));
    case Wrap::kClampToEdge:
      u = hn::IfThenElse(hn::Gt(u, hn::Set(d, -1.0f)), u, hn::Set(d, -1.0f));
      return hn::IfThenElse(hn::Lt(u, hn::Set(d, 2.0f)), u, hn::Set(d, 2.0f));
  }
  return hn::Zero(d);
}

template <class DI, class VI = hn::Vec<DI>>
HWY_INLINE VI WrapIndex(DI di, VI i, int32_t n, Wrap wrap) {
  const VI zero = hn::Zero(di), vn = hn::Set(di, n);
  switch (wrap) {
    case Wrap::kClampToEdge: {
      const VI last = hn::Set(di, n - 1);
      return hn::IfThenElse(hn::Lt(i, zero), zero, hn::IfThenElse(hn::Gt(i, last), last, i));
    }
    case Wrap::kRepeat:
      return hn::IfThenElse(hn::Lt(i, zero), hn::Add(i, vn),
                            hn::IfThenElse(hn::Lt(i, vn), i, hn::Sub(i, vn)));
    case Wrap::kMirroredRepeat: {
      const VI p = hn::Set(di, 2 * n);
      const VI r = hn::IfThenElse(hn::Lt(i, zero), hn::Add(i, p),
                                  hn::IfThenElse(hn::Lt(i, p), i, hn::Sub(i, p)));
      return hn::IfThenElse(hn::Lt(r, vn), r, hn::Sub(hn::Sub(p, hn::Set(di, 1)), r));
    }
  }
  return zero;
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> FixedCoord(D d, V reduced, int32_t n) {
  const hn::RebindToSigned<D> di;
  return hn::ConvertTo(di, hn::Mul(hn::Mul(reduced, hn::Set(d, static_cast<float>(n))),
                                   hn::Set(d, 256.0f)));
}

// Four channels of 16-bit unorm texels, decoded through the view's tables. The linear table
// is x * 257 by construction, so it is computed instead of gathered (alpha always is).
template <class DU, class VI>
HWY_INLINE void FetchTexels(DU du, const TextureView& t, const TexLevel& l, VI x, VI y,
                            hn::Vec<DU> out[4]) {
  const hn::RebindToSigned<DU> di;
  const VI index = hn::Add(hn::Mul(y, hn::Set(di, l.width)), x);
  const auto texel = hn::GatherIndex(du, reinterpret_cast<const uint32_t*>(l.rgba), index);
  const auto byte = hn::Set(du, 255u);
  const auto k257 = hn::Set(du, 257u);
  const hn::Vec<DU> c[3] = {hn::And(texel, byte), hn::And(hn::ShiftRight<8>(texel), byte),
                            hn::And(hn::ShiftRight<16>(texel), byte)};
  const bool linear = t.rgb_lut == linearDecodeTable();
  for (int i = 0; i < 3; ++i)
    out[i] = linear ? hn::Mul(c[i], k257) : hn::GatherIndex(du, t.rgb_lut, hn::BitCast(di, c[i]));
  out[3] = hn::Mul(hn::ShiftRight<24>(texel), k257);
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE void SampleNearest(D d, const TextureView& t, const TexLevel& l, V us, V vs,
                              hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const auto x = WrapIndex(di, hn::ShiftRight<8>(FixedCoord(d, us, l.width)), l.width, t.sampler.wrap_s);
  const auto y = WrapIndex(di, hn::ShiftRight<8>(FixedCoord(d, vs, l.height)), l.height, t.sampler.wrap_t);
  FetchTexels(du, t, l, x, y, out);
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE void SampleBilinear(D d, const TextureView& t, const TexLevel& l, V us, V vs,
                               hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const auto half = hn::Set(di, 128);
  const auto sx = hn::Sub(FixedCoord(d, us, l.width), half);
  const auto sy = hn::Sub(FixedCoord(d, vs, l.height), half);
  const auto x0 = hn::ShiftRight<8>(sx), y0 = hn::ShiftRight<8>(sy);
  const auto byte = hn::Set(di, 255);
  const auto fx = hn::BitCast(du, hn::And(sx, byte)), fy = hn::BitCast(du, hn::And(sy, byte));
  const auto one = hn::Set(di, 1);
  const auto xa = WrapIndex(di, x0, l.width, t.sampler.wrap_s);
  const auto xb = WrapIndex(di, hn::Add(x0, one), l.width, t.sampler.wrap_s);
  const auto ya = WrapIndex(di, y0, l.height, t.sampler.wrap_t);
  const auto yb = WrapIndex(di, hn::Add(y0, one), l.height, t.sampler.wrap_t);
  hn::Vec<decltype(du)> t00[4], t10[4], t01[4], t11[4];
  FetchTexels(du, t, l, xa, ya, t00);
  FetchTexels(du, t, l, xb, ya, t10);
  FetchTexels(du, t, l, xa, yb, t01);
  FetchTexels(du, t, l, xb, yb, t11);
  const auto w256 = hn::Set(du, 256u);
  const auto ifx = hn::Sub(w256, fx), ify = hn::Sub(w256, fy);
  for (int c = 0; c < 4; ++c) {
    const auto top = hn::Add(hn::Mul(t00[c], ifx), hn::Mul(t10[c], fx));
    const auto bot = hn::Add(hn::Mul(t01[c], ifx), hn::Mul(t11[c], fx));
    out[c] = hn::ShiftRight<16>(hn::Add(hn::Add(hn::Mul(top, ify), hn::Mul(bot, fy)), hn::Set(du, 32768u)));
  }
}

// Samples, for the lanes in `active`, the level given per lane in `level`, with bilinear
// filtering where `linear` is set and nearest elsewhere. Other lanes are left unchanged.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void SampleLevels(D d, const TextureView& t, hn::Vec<hn::RebindToSigned<D>> level,
                             hn::Mask<D> linear, V us, V vs, hn::Mask<D> active,
                             hn::Vec<hn::RebindToUnsigned<D>> out[4]) {
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  const bool all_linear = hn::AllTrue(d, hn::Or(linear, hn::Not(active)));
  const bool all_nearest = hn::AllFalse(d, hn::And(linear, active));
  while (!hn::AllFalse(d, active)) {
    const int32_t l = hn::ExtractLane(level, size_t(hn::FindFirstTrue(d, active)));
    const auto here = hn::And(hn::RebindMask(d, hn::Eq(level, hn::Set(di, l))), active);
    const TexLevel& lv = t.levels[l];
    hn::Vec<decltype(du)> s[4];
    if (all_linear) {
      SampleBilinear(d, t, lv, us, vs, s);
    } else if (all_nearest) {
      SampleNearest(d, t, lv, us, vs, s);
    } else {
      hn::Vec<decltype(du)> b[4];
      SampleBilinear(d, t, lv, us, vs, s);
      SampleNearest(d, t, lv, us, vs, b);
      for (int c = 0; c < 4; ++c) s[c] = hn::IfThenElse(hn::RebindMask(du, linear), s[c], b[c]);
    }
    for (int c = 0; c < 4; ++c) out[c] = hn::IfThenElse(hn::RebindMask(du, here), s[c], out[c]);
    active = hn::AndNot(here, active);
  }
}

// sampleTexture() of texture.h per lane, for the lanes in `active` (others: zero).
template <class D, class V = hn::Vec<D>>
HWY_INLINE void SampleTexture(D d, const TextureView& t, V u, V v,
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
      level = hn::IfThenElse(mag, zero, hn::IfThenElse(hn::Lt(l, last), l, last));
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
  for (int c = 0; c < 4; ++c) out[c] = hn::Zero(du);
  SampleLevels(d, t, level, linear, us, vs, active, out);
  const auto blend = hn::And(hn::RebindMask(d, hn::Gt(f, zero)), active);
  if (hn::AllFalse(d, blend)) return;
  hn::Vec<decltype(du)> b[4];
  for (int c = 0; c < 4; ++c) b[c] = hn::Zero(du);
  SampleLevels(d, t, hn::Add(level, hn::Set(di, 1)), linear, us, vs, blend, b);
  const auto fu = hn::BitCast(du, f);
  const auto ifu = hn::Sub(hn::Set(du, 256u), fu);
  for (int c = 0; c < 4; ++c) {
    const auto mixed = hn::ShiftRight<8>(hn::Add(hn::Add(hn::Mul(out[c], ifu), hn::Mul(b[c], fu)), hn::Set(du, 128u)));
    out[c] = hn::IfThenElse(hn::RebindMask(du, blend), mixed, out[c]);
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_TEXTURE_INL_H_
