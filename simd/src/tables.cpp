// Builds the colour tables of color.h once, from the deterministic pow.
#include "tessera/simd/color.h"

#include "tessera/simd/detmath.h"

namespace tessera::simd {
namespace {

float srgbToLinear(float s) {
  return s <= 0.04045f ? s / 12.92f : detPow((s + 0.055f) / 1.055f, 2.4f);
}
float linearToSrgb(float c) {
  return c <= 0.0031308f ? c * 12.92f : 1.055f * detPow(c, 1.0f / 2.4f) - 0.055f;
}

struct Tables {
  uint32_t srgb_decode[256];
  uint32_t linear_decode[256];
  uint32_t srgb_encode[kSrgbEncodeTableSize];
  Tables() {
    for (int i = 0; i < 256; ++i) {
      srgb_decode[i] = static_cast<uint32_t>(srgbToLinear(i / 255.0f) * 65535.0f + 0.5f);
      linear_decode[i] = static_cast<uint32_t>(i * 257);
    }
    for (int i = 0; i < kSrgbEncodeTableSize; ++i) {
      const float s = i / 4096.0f;
      const float e = linearToSrgb(s * s) * 255.0f + 0.5f;
      srgb_encode[i] = static_cast<uint32_t>(e < 255.0f ? e : 255.0f);
    }
  }
};

const Tables& tables() {
  static const Tables t;  // thread-safe initialisation
  return t;
}

}  // namespace

const uint32_t* srgbDecodeTable() { return tables().srgb_decode; }
const uint32_t* linearDecodeTable() { return tables().linear_decode; }
const uint32_t* srgbEncodeTable() { return tables().srgb_encode; }

}  // namespace tessera::simd
