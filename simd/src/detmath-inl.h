// Vector twins of detmath.h (log2, exp2, pow), operation for operation. Per-target code:
// included once per Highway target by the foreach_target translation unit.
#if defined(TESSERA_SIMD_DETMATH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_DETMATH_INL_H_
#undef TESSERA_SIMD_DETMATH_INL_H_
#else
#define TESSERA_SIMD_DETMATH_INL_H_
#endif

#include <hwy/highway.h>

#include "tessera/simd/detmath.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// c > lo ? c : lo and c < hi ? c : hi per lane (NaN -> the bound): the clamps of the scalar
// twins (DESIGN.md rule 5). On x86 these are exactly MAXPS(c, lo) / MINPS(c, hi), which
// return their second operand for a NaN and for two zeros of either sign: one instruction
// instead of a compare and a blend. SCALAR's and EMU128's Min/Max treat NaN and -0
// differently, so they keep the compare.
#if HWY_ARCH_X86 && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128
template <class V>
HWY_INLINE V ClampLow(V c, V lo) {
  return hn::Max(c, lo);
}
template <class V>
HWY_INLINE V ClampHigh(V c, V hi) {
  return hn::Min(c, hi);
}
#else
template <class V>
HWY_INLINE V ClampLow(V c, V lo) {
  return hn::IfThenElse(hn::Gt(c, lo), c, lo);
}
template <class V>
HWY_INLINE V ClampHigh(V c, V hi) {
  return hn::IfThenElse(hn::Lt(c, hi), c, hi);
}
#endif

template <class D, class V = hn::Vec<D>>
HWY_INLINE V Log2(D d, V x) {
  const hn::RebindToUnsigned<D> du;
  const hn::RebindToSigned<D> di;
  const auto shifted = hn::Sub(hn::BitCast(du, x), hn::Set(du, 0x3F3504F3u));
  const auto e = hn::ShiftRight<23>(hn::BitCast(di, shifted));  // arithmetic shift
  const auto mbits = hn::Add(hn::And(shifted, hn::Set(du, 0x007FFFFFu)), hn::Set(du, 0x3F3504F3u));
  const V m = hn::BitCast(d, mbits);
  const V one = hn::Set(d, 1.0f);
  const V s = hn::Div(hn::Sub(m, one), hn::Add(m, one));
  const V s2 = hn::Mul(s, s);
  V p = hn::Set(d, 0.11111111f);
  p = hn::Add(hn::Mul(p, s2), hn::Set(d, 0.14285715f));
  p = hn::Add(hn::Mul(p, s2), hn::Set(d, 0.2f));
  p = hn::Add(hn::Mul(p, s2), hn::Set(d, 0.33333334f));
  p = hn::Add(hn::Mul(p, s2), one);
  const V log2m = hn::Mul(hn::Mul(s, p), hn::Set(d, 2.8853900817779268f));
  return hn::Add(hn::ConvertTo(d, e), log2m);
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE V Exp2(D d, V y) {
  const hn::RebindToSigned<D> di;
  y = ClampHigh(ClampLow(y, hn::Set(d, -127.0f)), hn::Set(d, 128.0f));
  const auto kb = hn::ConvertTo(di, hn::Add(y, hn::Set(d, 127.5f)));
  const V f = hn::Sub(y, hn::ConvertTo(d, hn::Sub(kb, hn::Set(di, 127))));
  const V t = hn::Mul(f, hn::Set(d, 0.69314718f));
  V p = hn::Set(d, 1.9841270e-4f);
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 1.3888889e-3f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 8.3333333e-3f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 4.1666667e-2f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 1.6666667e-1f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 0.5f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 1.0f));
  p = hn::Add(hn::Mul(p, t), hn::Set(d, 1.0f));
  V r = hn::Mul(p, hn::BitCast(d, hn::ShiftLeft<23>(kb)));
  r = hn::IfThenElse(hn::RebindMask(d, hn::Gt(kb, hn::Zero(di))), r, hn::Zero(d));
  const V inf = hn::BitCast(d, hn::Set(di, 0x7F800000));
  return hn::IfThenElse(hn::RebindMask(d, hn::Gt(kb, hn::Set(di, 254))), inf, r);
}

// detPowProducts() per lane: n and cutoff are the same for every lane.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V PowProducts(D d, V x, int32_t n, float cutoff) {
  // Lanes at or below the cutoff (or NaN) give 0 and take 1 as their base meanwhile: their
  // powers would be denormal, and each product with a denormal result takes a microcode
  // assist on x86 (the scalar twin returns before multiplying). Above it, the powers are
  // at least 2^-100: the same products.
  const auto above = hn::Gt(x, hn::Set(d, cutoff));
  const V one = hn::Set(d, 1.0f);
  V base = hn::IfThenElse(above, x, one), r = base;
  bool started = false;
  for (int32_t k = n;;) {
    if (k & 1) {
      r = started ? hn::Mul(r, base) : base;
      started = true;
    }
    k >>= 1;
    if (k == 0) break;
    base = hn::Mul(base, base);
  }
  r = hn::IfThenElse(hn::Lt(x, one), r, one);
  return hn::IfThenElseZero(above, r);
}

// detPow() per lane for one exponent n: x^n, x in [0, 1]: x <= 0 (or NaN) gives 0, x >= 1
// gives 1. detPow()'s choice of method, and the cutoff, made once for every vector it takes.
class PowOf {
 public:
  explicit PowOf(float n) : n_(n), by_products_(powByProducts(n)), cutoff_(by_products_ ? powCutoff(n) : 0.0f) {}
  template <class D, class V = hn::Vec<D>>
  HWY_INLINE V operator()(D d, V x) const {
    if (by_products_) return PowProducts(d, x, static_cast<int32_t>(n_), cutoff_);
    V r = Exp2(d, hn::Mul(hn::Set(d, n_), Log2(d, x)));
    r = hn::IfThenElse(hn::Lt(x, hn::Set(d, 1.0f)), r, hn::Set(d, 1.0f));
    return hn::IfThenElse(hn::Gt(x, hn::Zero(d)), r, hn::Zero(d));
  }

 private:
  float n_;
  bool by_products_;
  float cutoff_;
};

// detPow() per lane, each lane with its own exponent n (a shininess map's): detPow()'s
// choice of method made per lane, repeated squaring for whole n in 1..128 (detPowProducts,
// its cutoff powCutoff(n) per lane) and log2 and exp2 for the others.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V PowLanes(D d, V x, V n) {
  const hn::RebindToSigned<D> di;
  using MI = hn::Mask<decltype(di)>;
  const V one = hn::Set(d, 1.0f);
  // powByProducts(n) per lane; n is clamped to [0, 128] first so that the conversion is in
  // range (the lanes it changes are not whole).
  const auto ni = hn::ConvertTo(di, ClampLow(ClampHigh(n, hn::Set(d, 128.0f)), hn::Zero(d)));
  const auto whole = hn::And(hn::And(hn::Ge(n, one), hn::Le(n, hn::Set(d, 128.0f))), hn::Eq(hn::ConvertTo(d, ni), n));
  V r = hn::Zero(d);
  if (!hn::AllFalse(d, whole)) {
    const auto above = hn::And(whole, hn::Gt(x, Exp2(d, hn::Div(hn::Set(d, -100.0f), n))));
    // Each lane's squarings stop where detPowProducts' do (after its top bit), its base then
    // 1: a lane with a small n would otherwise square into denormals.
    // p starts at 1, and 1 * base is base exactly: detPowProducts' first set bit.
    V base = hn::IfThenElse(above, x, one), p = one;
    auto k = hn::IfThenElseZero(hn::RebindMask(di, above), ni);
    for (;;) {
      const MI set = hn::Ne(hn::And(k, hn::Set(di, 1)), hn::Zero(di));
      p = hn::IfThenElse(hn::RebindMask(d, set), hn::Mul(p, base), p);
      k = hn::ShiftRight<1>(k);
      const MI done = hn::Eq(k, hn::Zero(di));
      if (hn::AllTrue(di, done)) break;
      base = hn::IfThenElse(hn::RebindMask(d, done), one, hn::Mul(base, base));
    }
    r = hn::IfThenElseZero(above, hn::IfThenElse(hn::Lt(x, one), p, one));
  }
  if (!hn::AllTrue(d, whole)) {
    V e = Exp2(d, hn::Mul(n, Log2(d, x)));
    e = hn::IfThenElse(hn::Lt(x, one), e, one);
    e = hn::IfThenElse(hn::Gt(x, hn::Zero(d)), e, hn::Zero(d));
    r = hn::IfThenElse(whole, r, e);
  }
  return r;
}

// PowLanes() with the lanes' exponents bound, called as PowOf is.
template <class V>
struct PowLanesOf {
  V n;
  template <class D>
  HWY_INLINE V operator()(D d, V x) const {
    return PowLanes(d, x, n);
  }
};

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_DETMATH_INL_H_
