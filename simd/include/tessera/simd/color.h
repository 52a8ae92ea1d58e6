// Colour conversion shared by the reference and the SIMD kernels: sRGB decode of texels,
// encode of the final colour to 8 bits, in linear or sRGB output mode.
//
// Both directions are tables built once from the deterministic pow (detmath.h), never libm,
// so every machine holds the same bytes. Encoding indexes the table by sqrt(c) (sqrt is
// IEEE-exact), which spreads the 4096 entries where the sRGB curve is steep: the result is
// round(255 * encode(c)) except within ~0.05 of a step. Does not allocate after the first call.
#pragma once

#include <cstdint>

namespace tessera::simd {

inline constexpr int kSrgbEncodeTableSize = 4097;  // index = (int)(sqrt(c) * 4096 + 0.5)

// The tables hold 32-bit entries so that SIMD gathers can read them directly.
// 256 entries: round(65535 * srgbDecode(i / 255)).
const uint32_t* srgbDecodeTable();
// 256 entries: i * 257 (8-bit unorm to 16-bit unorm, exact).
const uint32_t* linearDecodeTable();
// kSrgbEncodeTableSize entries: round(255 * srgbEncode((i / 4096)^2)), each <= 255.
const uint32_t* srgbEncodeTable();

// A 16-bit unorm value (x < 2^16: a decoded texel channel) as a float in [0, 1]: x / 65535,
// correctly rounded. The reference divides; the SIMD kernels compute the same bits without
// a division (Unorm16ToFloat in color-inl.h).
inline float unorm16ToFloat(uint32_t x) { return static_cast<float>(x) / 65535.0f; }

// c -> [0, 1], NaN -> 0 (comparisons chosen so SIMD IfThenElse reproduces them, rule 5).
inline float clamp01(float c) {
  c = c > 0.0f ? c : 0.0f;
  return c < 1.0f ? c : 1.0f;
}

// Round-half-to-even of fl(255 * c), c clamped: what llvmpipe stores for a UNORM8 target.
// The magic constant 1.5 * 2^23 rounds to an integer in the default rounding mode.
inline uint8_t encodeLinear8(float c) {
  const float x = clamp01(c) * 255.0f;
  const float r = (x + 12582912.0f) - 12582912.0f;
  return static_cast<uint8_t>(static_cast<int32_t>(r));
}

inline uint8_t encodeSrgb8(float c, const uint32_t* table) {
  const float s = __builtin_sqrtf(clamp01(c));  // the sqrt instruction, not libm: exact
  return static_cast<uint8_t>(table[static_cast<int32_t>(s * 4096.0f + 0.5f)]);
}

}  // namespace tessera::simd
