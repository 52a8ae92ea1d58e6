// Deterministic transcendental functions for the pixel path.
//
// glibc picks different code for pow/exp/log per CPU, so the pixel path never calls libm
// (DESIGN.md, numeric contract rule 4). These are written with add, sub, mul, div, floor-like
// integer conversion and bit operations only, in one fixed order of operations, so the scalar
// reference and every Highway target (which mirror these lines operation for operation) give
// identical bits. Accuracy: log2 within ~2e-7 absolute, exp2 and pow within ~1e-6 relative
// (pow of whole exponents up to 128: within n * 2^-24).
// Does not allocate; no state.
#pragma once

#include <cstdint>
#include <cstring>

namespace tessera::simd {

inline float bitsToFloat(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
inline uint32_t floatToBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// log2(x) for finite x > 0 (normal range). Results for x <= 0, denormals, Inf or NaN are
// unspecified but deterministic; callers clamp first.
// x = m * 2^e with m in [sqrt(1/2), sqrt(2)); log2(m) = 2/ln2 * atanh(s), s = (m-1)/(m+1),
// |s| < 0.1716, so the odd series to s^9 is accurate to ~4e-10 before rounding.
inline float detLog2(float x) {
  const uint32_t bits = floatToBits(x);
  // Re-bias so that the mantissa lands in [sqrt(1/2), sqrt(2)): add the offset of sqrt(1/2).
  const uint32_t shifted = bits - 0x3F3504F3u;  // bits of 0.70710677f
  const int32_t e = static_cast<int32_t>(shifted) >> 23;
  const uint32_t mbits = (shifted & 0x007FFFFFu) + 0x3F3504F3u;
  const float m = bitsToFloat(mbits);
  const float s = (m - 1.0f) / (m + 1.0f);
  const float s2 = s * s;
  // p = 1 + s2/3 + s2^2/5 + s2^3/7 + s2^4/9  (Horner, fixed order)
  float p = 0.11111111f;
  p = p * s2 + 0.14285715f;
  p = p * s2 + 0.2f;
  p = p * s2 + 0.33333334f;
  p = p * s2 + 1.0f;
  const float log2m = (s * p) * 2.8853900817779268f;  // 2/ln(2)
  return static_cast<float>(e) + log2m;
}

// 2^y. y < -126 gives 0, y >= 128 gives +Inf. NaN is unspecified but deterministic.
inline float detExp2(float y) {
  // Clamp with comparisons written so that NaN maps to the low bound (rule 5).
  y = y > -127.0f ? y : -127.0f;
  y = y < 128.0f ? y : 128.0f;
  // k = round(y) by adding 0.5 then truncating after shifting positive: y + 127.5 in (0.5, 255.5]
  const int32_t kb = static_cast<int32_t>(y + 127.5f);  // k + 127, in [0, 255]
  const float f = y - static_cast<float>(kb - 127);     // in [-0.5, 0.5]
  // 2^f = e^(f ln2): Taylor to degree 7, |f ln2| <= 0.347, error < 6e-9 relative.
  const float t = f * 0.69314718f;
  float p = 1.9841270e-4f;     // 1/7!
  p = p * t + 1.3888889e-3f;   // 1/6!
  p = p * t + 8.3333333e-3f;   // 1/5!
  p = p * t + 4.1666667e-2f;   // 1/4!
  p = p * t + 1.6666667e-1f;   // 1/3!
  p = p * t + 0.5f;
  p = p * t + 1.0f;
  p = p * t + 1.0f;
  if (kb <= 0) return 0.0f;          // 2^-127 and below: flush to zero
  if (kb >= 255) return bitsToFloat(0x7F800000u);  // overflow: +Inf
  return p * bitsToFloat(static_cast<uint32_t>(kb) << 23);
}

// Whole exponents 1..128 (a Phong shininess usually is one) are raised by repeated squaring:
// exact IEEE products, six for n = 32 instead of log2 and exp2, and closer to the true power
// (relative error below n * 2^-24). Bases under powCutoff(n), whose powers lie under about
// 2^-100 (nothing in an 8-bit image), give 0, so that no product is ever denormal.
inline bool powByProducts(float n) { return n >= 1.0f && n <= 128.0f && static_cast<float>(static_cast<int32_t>(n)) == n; }
inline float powCutoff(float n) { return detExp2(-100.0f / n); }

// x^n by products for n = powByProducts, cutoff = powCutoff(n): x <= cutoff (or NaN) gives
// 0, x >= 1 gives 1. Squarings from the lowest bit of n up, the first set bit taking the base
// itself: the order the vector twin follows.
inline float detPowProducts(float x, int32_t n, float cutoff) {
  if (!(x > cutoff)) return 0.0f;
  if (!(x < 1.0f)) return 1.0f;
  float base = x, r = x;
  bool started = false;
  for (int32_t k = n;;) {
    if (k & 1) {
      r = started ? r * base : base;
      started = true;
    }
    k >>= 1;
    if (k == 0) return r;
    base = base * base;
  }
}

// x^n for x in [0, 1] and n > 0 (the specular term). x <= 0 gives 0, x >= 1 gives 1.
inline float detPow(float x, float n) {
  if (powByProducts(n)) return detPowProducts(x, static_cast<int32_t>(n), powCutoff(n));
  if (!(x > 0.0f)) return 0.0f;
  if (!(x < 1.0f)) return 1.0f;
  return detExp2(n * detLog2(x));
}

}  // namespace tessera::simd
