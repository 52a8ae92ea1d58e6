// Kernel tests: every SIMD kernel against its scalar twin, on every Highway target this build
// compiled and this CPU runs (DESIGN.md, testing strategy), and the instruction-set choice of
// render(): a requested set runs exactly, or render() fails naming it — never a silent fallback.
//
//   Targets/Kernels.ReportsItsOwnTarget   kernelsFor(t)->compiled_target() == t: the code that
//                                         ran was compiled for the target asked for
//   Targets/Kernels.Log2|Exp2|PowMatchScalar
//                                         pow_array / log2_array / exp2_array == detPow /
//                                         detLog2 / detExp2 bit for bit (memcmp of the floats),
//                                         on edge cases and ~1e5 random inputs, at array
//                                         lengths that are not multiples of the vector width
//   Targets/Kernels.PowLanesMatchesScalar pow_lanes_array == detPow with an exponent per
//                                         element: whole, not, mixed lanes; 0, NaN, Inf, > 128
//   Targets/Kernels.Unorm16MatchesScalar  unorm16_array == unorm16ToFloat (x / 65535) for all
//                                         65536 inputs, and short lengths
//   Targets/Kernels.Coverage*             visibility_triangle == visibilityTriangleTwin: depth
//                                         bits, ids, coverage counts, shaded counts and the row
//                                         padding, for triangles with vertices and edges on
//                                         pixel centres (top-left rule), tiny (4-lane path),
//                                         tile-sized and guard-band-sized (64-bit edges)
//                                         triangles, depth planes with +-0, NaN, out of [0, 1],
//                                         ties with the stored depth; tiles 8..256, partial
//                                         tiles; shared edges cover each pixel exactly once
//   Targets/Kernels.Interpolation*        interpolate_row == interpolateRowTwin bit for bit:
//                                         random planes, 1/w near 0 and of both signs, +-0,
//                                         NaN/Inf coefficients, every row length, every varying
//   Targets/Kernels.Texture*              sample_array == sampleArrayTwin: every wrap mode on
//                                         each axis, every mip mode and mag/min filter, sRGB
//                                         and linear tables, NPOT and 1-texel levels, uv on
//                                         texel centres and borders, +-0, huge, NaN, Inf, LOD
//                                         on and around every level boundary
//   Targets/Kernels.VolumeMatchesScalar   volume_array == sampleVolumeArrayTwin: every wrap mode
//                                         on each of the three axes, nearest and linear, odd
//                                         sizes, random and on-centre/border coordinates
//   Targets/Kernels.Shading*              shade_array == shadeArrayTwin (packed bytes): 1..8
//                                         point/directional lights (a point light at the eye,
//                                         bit for bit or but in one coordinate), attenuation, zero and NaN
//                                         normals, the eye or a light on the surface, sRGB and
//                                         linear encoding; every entry of the sRGB encode
//                                         table and its rounding boundaries
//   Targets/Kernels.StoreRowMatchesTwin   store_row == storeRowTwin: the row's bytes, none
//                                         outside it, every byte alignment of the destination,
//                                         lengths 0..300 words, R/B swap, streamed or not
//   RenderIsa.*                           render() with each Isa value
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <iterator>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tessera/render.h"
#include "tessera/scene.h"
#include "tessera/simd/arrays.h"
#include "tessera/simd/color.h"
#include "tessera/simd/detmath.h"
#include "per_target.h"
#include "tessera/simd/dispatch.h"
#include "tessera/simd/fragment.h"
#include "tessera/simd/setup.h"

namespace tessera {
namespace {

using simd::bitsToFloat;
using simd::floatToBits;

// ---------------------------------------------------------------------------------------------
// Inputs

// A portable uniform draw in [lo, hi) from 24 random bits (std::uniform_real_distribution is
// not specified bit for bit across standard libraries; this is).
float uniform(std::mt19937& rng, float lo, float hi) {
  const float unit = float(rng() >> 8) * (1.0f / 16777216.0f);
  return lo + (hi - lo) * unit;
}

const float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Edge cases shared by every function; each function adds its own.
std::vector<float> commonEdgeCases() {
  return {0.0f,
          -0.0f,
          1.0f,
          -1.0f,
          bitsToFloat(0x3F7FFFFFu),  // just below 1
          bitsToFloat(0x3F800001u),  // just above 1
          bitsToFloat(0x3F3504F3u),  // sqrt(1/2): the mantissa re-bias boundary of log2
          bitsToFloat(0x3F3504F2u),
          bitsToFloat(0x3F3504F4u),
          1.41421354f,
          0.5f,
          2.0f,
          0.25f,
          1e-30f,
          1e-38f,
          std::numeric_limits<float>::min(),         // smallest normal
          bitsToFloat(0x00000001u),                  // smallest denormal
          bitsToFloat(0x00400000u),                  // a mid denormal
          bitsToFloat(0x007FFFFFu),                  // largest denormal
          std::numeric_limits<float>::max(),
          1e30f,
          kInf,
          -kInf,
          kNaN,
          -kNaN,
          bitsToFloat(0x7FA00000u),  // signalling NaN pattern
          bitsToFloat(0x7FC12345u)}; // NaN with a payload
}

std::vector<float> log2Inputs(std::mt19937& rng) {
  std::vector<float> x = commonEdgeCases();
  for (int e = -149; e <= 127; ++e) x.push_back(std::ldexp(1.0f, e));  // exact powers of two
  for (int e = -126; e <= 127; e += 7) {                                // their neighbours
    x.push_back(std::nextafter(std::ldexp(1.0f, e), 0.0f));
    x.push_back(std::nextafter(std::ldexp(1.0f, e), kInf));
  }
  for (int i = 0; i < 40000; ++i) x.push_back(uniform(rng, 0.0f, 1.0f));   // the LOD/pow domain
  for (int i = 0; i < 20000; ++i) x.push_back(uniform(rng, 0.5f, 2.0f));   // around 1
  for (int i = 0; i < 400000; ++i) x.push_back(bitsToFloat(uint32_t(rng())));  // any bits
  for (int i = 0; i < 2000; ++i) x.push_back(bitsToFloat(uint32_t(rng()) & 0x007FFFFFu));  // denormals
  return x;
}

std::vector<float> exp2Inputs(std::mt19937& rng) {
  std::vector<float> x = commonEdgeCases();
  const float specials[] = {-127.0f, -126.5f, -126.0f, -125.5f, 127.0f, 127.5f, 127.49999f,
                            128.0f, 128.5f, 129.0f, -128.0f, -129.0f, -150.0f, 0.5f, -0.5f,
                            1e-7f, -1e-7f, 1e10f, -1e10f};
  for (float s : specials) x.push_back(s);
  for (float c : {-127.0f, -126.0f, 0.0f, 127.0f, 128.0f}) {  // around the range ends and 0
    float v = c;
    for (int i = 0; i < 8; ++i) v = std::nextafter(v, -kInf), x.push_back(v);
    v = c;
    for (int i = 0; i < 8; ++i) v = std::nextafter(v, kInf), x.push_back(v);
  }
  for (int k = -130; k <= 130; ++k) {  // half-integers: the rounding of k = round(y)
    x.push_back(float(k));
    x.push_back(float(k) + 0.5f);
    x.push_back(std::nextafter(float(k) + 0.5f, -kInf));
    x.push_back(std::nextafter(float(k) + 0.5f, kInf));
  }
  for (int i = 0; i < 40000; ++i) x.push_back(uniform(rng, -130.0f, 130.0f));
  for (int i = 0; i < 20000; ++i) x.push_back(uniform(rng, -1.0f, 1.0f));
  for (int i = 0; i < 400000; ++i) x.push_back(bitsToFloat(uint32_t(rng())));
  return x;
}

std::vector<float> powBases(std::mt19937& rng) {
  std::vector<float> x = commonEdgeCases();
  for (int e = -149; e <= 0; ++e) x.push_back(std::ldexp(1.0f, e));
  float v = 1.0f;
  for (int i = 0; i < 64; ++i) v = std::nextafter(v, 0.0f), x.push_back(v);  // just below 1
  for (int i = 0; i < 6000; ++i) x.push_back(uniform(rng, 0.0f, 1.0f));
  for (int i = 0; i < 1000; ++i) x.push_back(uniform(rng, 0.99f, 1.0f));    // highlights
  for (int i = 0; i < 500; ++i) x.push_back(uniform(rng, -1.0f, 2.0f));
  for (int i = 0; i < 500; ++i) x.push_back(bitsToFloat(uint32_t(rng())));
  return x;
}

std::vector<float> powExponents(std::mt19937& rng) {
  std::vector<float> n = {0.5f, 1.0f, 1.0f / 2.4f, 2.0f, 2.4f, 3.0f, 8.0f, 32.0f, 100.0f,
                          127.0f, 128.0f, 255.5f, 511.99997f, 512.0f};
  for (int i = 0; i < 10; ++i) n.push_back(uniform(rng, 0.5f, 512.0f));
  for (int i = 0; i < 6; ++i) {
    const float scale = std::ldexp(1.0f, int(rng() % 9));
    n.push_back(scale * uniform(rng, 1.0f, 2.0f));
  }
  return n;
}

// Lengths around the vector widths (1, 4, 8, 16 lanes): the tail loop runs for every
// remainder. The long arrays are cut into chunks of these lengths.
const size_t kLengths[] = {1, 2, 3, 5, 7, 9, 13, 15, 17, 19, 23, 31, 33, 47, 63, 65, 127, 1021};

// ---------------------------------------------------------------------------------------------
// Comparison

std::string describe(float f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g (0x%08" PRIx32 ")", double(f), floatToBits(f));
  return buf;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Outputs of the kernel vs the scalar twin. nan_input_ok: for a NaN input, any NaN output on
// both sides counts as equal (the payload is not part of the contract there).
::testing::AssertionResult compareOutputs(const char* what, const std::vector<float>& in,
                                          const std::vector<float>& want,
                                          const std::vector<float>& got, bool nan_input_ok) {
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < in.size(); ++i) {
    if (sameBits(want[i], got[i])) continue;
    if (nan_input_ok && std::isnan(in[i]) && std::isnan(want[i]) && std::isnan(got[i])) continue;
    if (bad++ == 0) first = i;
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": " << bad << " of " << in.size() << " outputs differ; first at index " << first
         << ": input " << describe(in[first]) << ", scalar " << describe(want[first]) << ", kernel "
         << describe(got[first]);
}

// Runs `kernel` over `in` in chunks of every length in kLengths, cycling through them, from
// an unaligned start: the output of each element must not depend on where the chunk cut.
template <class F>
std::vector<float> runChunked(const std::vector<float>& in, F kernel) {
  std::vector<float> padded(in.size() + 1), out(in.size() + 1, -7.0f);
  std::copy(in.begin(), in.end(), padded.begin() + 1);  // index 1: misaligned for every width
  size_t pos = 0, which = 0;
  while (pos < in.size()) {
    const size_t n = std::min(kLengths[which++ % std::size(kLengths)], in.size() - pos);
    kernel(padded.data() + 1 + pos, out.data() + 1 + pos, n);
    pos += n;
  }
  EXPECT_EQ(floatToBits(out[0]), floatToBits(-7.0f)) << "kernel wrote before its output";
  return std::vector<float>(out.begin() + 1, out.end());
}

// ---------------------------------------------------------------------------------------------
// Per-target kernel tests

class Kernels : public PerTarget {};

TEST_P(Kernels, ReportsItsOwnTarget) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr) << "kernelsFor(" << simd::targetName(GetParam())
                              << ") is null although availableTargets() lists it";
  EXPECT_EQ(kernels->target, GetParam());
  EXPECT_STREQ(kernels->name, simd::targetName(GetParam()));
  ASSERT_NE(kernels->compiled_target, nullptr);
  const int64_t ran = kernels->compiled_target();
  EXPECT_EQ(ran, GetParam()) << "asked for " << simd::targetName(GetParam()) << ", code compiled for "
                             << simd::targetName(ran) << " ran";
  EXPECT_NE(kernels->raster_triangle, nullptr);
  EXPECT_NE(kernels->visibility_triangle, nullptr);
  EXPECT_NE(kernels->resolve_tile, nullptr);
  EXPECT_NE(kernels->cull_triangles, nullptr);
  EXPECT_NE(kernels->interpolate_row, nullptr);
  EXPECT_NE(kernels->sample_array, nullptr);
  EXPECT_NE(kernels->shade_array, nullptr);
  EXPECT_NE(kernels->volume_array, nullptr);
  EXPECT_NE(kernels->pow_array, nullptr);
  EXPECT_NE(kernels->pow_lanes_array, nullptr);
  EXPECT_NE(kernels->log2_array, nullptr);
  EXPECT_NE(kernels->exp2_array, nullptr);
  EXPECT_NE(kernels->unorm16_array, nullptr);
}

TEST_P(Kernels, Log2MatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::mt19937 rng(12345);
  const std::vector<float> in = log2Inputs(rng);
  std::vector<float> want(in.size());
  for (size_t i = 0; i < in.size(); ++i) want[i] = simd::detLog2(in[i]);
  const std::vector<float> got =
      runChunked(in, [&](const float* x, float* out, size_t n) { kernels->log2_array(x, out, n); });
  EXPECT_TRUE(compareOutputs("log2", in, want, got, /*nan_input_ok=*/true));
}

TEST_P(Kernels, Exp2MatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::mt19937 rng(23456);
  const std::vector<float> in = exp2Inputs(rng);
  std::vector<float> want(in.size());
  for (size_t i = 0; i < in.size(); ++i) want[i] = simd::detExp2(in[i]);
  const std::vector<float> got =
      runChunked(in, [&](const float* x, float* out, size_t n) { kernels->exp2_array(x, out, n); });
  EXPECT_TRUE(compareOutputs("exp2", in, want, got, /*nan_input_ok=*/true));
  // Documented values, independent of the kernel: the range ends.
  EXPECT_EQ(floatToBits(simd::detExp2(-127.0f)), 0u);
  EXPECT_EQ(simd::detExp2(128.0f), kInf);
  EXPECT_EQ(simd::detExp2(0.0f), 1.0f);
  EXPECT_EQ(simd::detExp2(-0.0f), 1.0f);
}

TEST_P(Kernels, PowMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::mt19937 rng(34567);
  const std::vector<float> in = powBases(rng);
  for (float n : powExponents(rng)) {
    std::vector<float> want(in.size());
    for (size_t i = 0; i < in.size(); ++i) want[i] = simd::detPow(in[i], n);
    const std::vector<float> got =
        runChunked(in, [&](const float* x, float* out, size_t c) { kernels->pow_array(x, n, out, c); });
    // pow is defined for every input (x <= 0 or NaN -> 0, x >= 1 -> 1): exact bits, NaN too.
    EXPECT_TRUE(compareOutputs(("pow, n = " + describe(n)).c_str(), in, want, got,
                               /*nan_input_ok=*/false));
  }
}

TEST_P(Kernels, PowLanesMatchesScalar) {
  // Each element with its own exponent, as a shininess map gives them: vectors of whole
  // exponents only (repeated squaring in every lane), of others only (log2 and exp2), and
  // mixed, each lane taking detPow()'s method for its own n; small whole exponents beside
  // large ones (a lane's squarings stop at its top bit).
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::mt19937 rng(45678);
  const std::vector<float> bases = powBases(rng);
  std::vector<float> pool = powExponents(rng);
  for (float e : {0.0f, -0.0f, -1.0f, 0.99999994f, 1.0000001f, 127.99999f, 128.00002f, 129.0f, 1e30f, kInf,
                  std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::denorm_min()})
    pool.push_back(e);
  std::vector<float> x, n;
  for (int mode = 0; mode < 3; ++mode)
    for (float b : bases) {
      x.push_back(b);
      const float whole = float(1 + int(rng() % 128)), any = pool[rng() % pool.size()];
      n.push_back(mode == 0 ? whole : mode == 1 ? any + 0.5f : (rng() & 1) ? whole : any);
    }
  std::vector<float> got(x.size() + 1, -7.0f);
  for (size_t pos = 0, which = 0; pos < x.size();) {
    const size_t len = std::min(kLengths[which++ % std::size(kLengths)], x.size() - pos);
    kernels->pow_lanes_array(x.data() + pos, n.data() + pos, got.data() + pos, len);
    pos += len;
  }
  EXPECT_EQ(floatToBits(got.back()), floatToBits(-7.0f)) << "kernel wrote past its output";
  size_t bad = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const float want = simd::detPow(x[i], n[i]);
    if (floatToBits(want) != floatToBits(got[i]) && bad++ < 10)
      ADD_FAILURE() << "pow(" << describe(x[i]) << ", " << describe(n[i]) << "): want " << describe(want)
                    << ", got " << describe(got[i]);
  }
  EXPECT_EQ(bad, 0u) << "of " << x.size();
}

TEST_P(Kernels, Unorm16MatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  // Every 16-bit value, so the division-free vector form is checked on its whole domain.
  std::vector<uint32_t> x(65536);
  for (uint32_t i = 0; i < 65536; ++i) x[i] = i;
  const float guard = 12345.0f;
  std::vector<float> out(x.size() + 1, guard);
  kernels->unorm16_array(x.data(), out.data(), x.size());
  size_t wrong = 0;
  for (uint32_t i = 0; i < 65536; ++i)
    if (!sameBits(out[i], simd::unorm16ToFloat(i)) && wrong++ < 5)
      ADD_FAILURE() << "unorm16 " << i << ": " << describe(out[i]) << ", want " << describe(simd::unorm16ToFloat(i));
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(out[65536], guard) << "wrote past the end";
  EXPECT_EQ(simd::unorm16ToFloat(0), 0.0f);
  EXPECT_EQ(simd::unorm16ToFloat(65535), 1.0f);
  // Short lengths from odd offsets: the tail path.
  for (size_t len = 0; len <= 40; ++len) {
    std::vector<float> o(len + 1, guard);
    kernels->unorm16_array(x.data() + 65536 - 41, o.data(), len);
    for (size_t i = 0; i < len; ++i)
      ASSERT_TRUE(sameBits(o[i], simd::unorm16ToFloat(uint32_t(65536 - 41 + i)))) << "len " << len << " index " << i;
    EXPECT_EQ(o[len], guard) << "wrote past the end, len " << len;
  }
}

// Every length from 0 to 40 on its own, so the tail loop is exercised from every remainder
// without a preceding vector body too.
TEST_P(Kernels, EveryShortLength) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::mt19937 rng(45678);
  for (size_t len = 0; len <= 40; ++len) {
    std::vector<float> x(len + 1), y(len + 1), in(len);
    for (size_t i = 0; i < len; ++i) x[i] = uniform(rng, 0.0f, 1.2f), y[i] = uniform(rng, -140.0f, 140.0f);
    const float guard = 12345.0f;
    std::vector<float> out(len + 1, guard);
    kernels->pow_array(x.data(), 17.5f, out.data(), len);
    for (size_t i = 0; i < len; ++i)
      ASSERT_TRUE(sameBits(out[i], simd::detPow(x[i], 17.5f))) << "pow len " << len << " index " << i;
    EXPECT_EQ(out[len], guard) << "pow wrote past the end, len " << len;
    kernels->log2_array(x.data(), out.data(), len);
    for (size_t i = 0; i < len; ++i)
      ASSERT_TRUE(sameBits(out[i], simd::detLog2(x[i]))) << "log2 len " << len << " index " << i;
    EXPECT_EQ(out[len], guard) << "log2 wrote past the end, len " << len;
    kernels->exp2_array(y.data(), out.data(), len);
    for (size_t i = 0; i < len; ++i)
      ASSERT_TRUE(sameBits(out[i], simd::detExp2(y[i]))) << "exp2 len " << len << " index " << i;
    EXPECT_EQ(out[len], guard) << "exp2 wrote past the end, len " << len;
  }
}

// ---------------------------------------------------------------------------------------------
// The kernel families: array forms vs their scalar twins (arrays.h)

struct Gen {
  std::mt19937 rng;
  explicit Gen(uint32_t seed) : rng(seed) {}
  uint32_t below(uint32_t n) { return rng() % n; }
  int32_t range(int32_t lo, int32_t hi) { return lo + int32_t(rng() % uint32_t(hi - lo + 1)); }  // [lo, hi]
  bool chance(float p) { return uniform(rng, 0.0f, 1.0f) < p; }
  float in(float lo, float hi) { return uniform(rng, lo, hi); }
  template <class T, size_t N>
  T pick(const T (&a)[N]) { return a[below(N)]; }
};

// Values every family's float inputs are sprinkled with.
float specialFloat(Gen& g) {
  const float s[] = {0.0f,  -0.0f,  1.0f,   -1.0f, 0.5f,   kInf,   -kInf, kNaN, 1e-30f, -1e-30f,
                     1e30f, -1e30f, bitsToFloat(0x00000001u), bitsToFloat(0x80000001u),
                     bitsToFloat(0x3F7FFFFFu), 16777216.0f, -16777216.0f};
  return g.pick(s);
}

// A TriangleSetup from three 16.8 vertices, ordered, biased and bounded by the set-up's own
// simd::setupEdges (no face culling; tiny triangles that cover no centre are kept: the
// kernels must handle them too); planes are left for the caller. False: zero area or no
// pixel of the frame.
bool makeTriangle(const int32_t (&vx)[3], const int32_t (&vy)[3], int frame_w, int frame_h,
                  simd::TriangleSetup* out) {
  simd::TriangleSetup t{};
  bool swapped;
  if (!simd::setupEdges(vx, vy, {frame_w, frame_h, false, false}, &t, &swapped)) return false;
  t.back_facing = 0;
  t.origin_x = float(t.x[0]) / 256.0f;
  t.origin_y = float(t.y[0]) / 256.0f;
  *out = t;
  return true;
}

// A plane of values around `scale` changing by about `slope` per pixel; sometimes special.
simd::Plane randomPlane(Gen& g, float scale, float slope) {
  simd::Plane p{g.in(-scale, scale), g.in(-slope, slope), g.in(-slope, slope)};
  if (g.chance(0.05f)) p.a0 = specialFloat(g);
  if (g.chance(0.05f)) p.dadx = specialFloat(g);
  if (g.chance(0.05f)) p.dady = specialFloat(g);
  if (g.chance(0.05f)) p.dadx = p.dady = 0.0f;
  return p;
}

// ---- cull (setup.h): cull_triangles against cullTriangle(), the scalar rule the
// reference's set-up runs

TEST_P(Kernels, CullMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_NE(kernels->cull_triangles, nullptr);
  Gen g(24680);
  constexpr size_t kStride = 5;  // words per vertex: the fields are strided, as in ClipVertex
  int codes_seen[3] = {}, tiny_kept = 0, tiny_dropped = 0, outside_one_plane = 0;
  for (int config = 0; config < 60; ++config) {
    simd::CullParams p{};
    p.width = g.range(1, 2000);
    p.height = g.range(1, 1200);
    p.cull_back = g.chance(0.5f);
    p.mirrored = g.chance(0.5f);
    const size_t count = g.below(700) + 1;  // any length: blocks of 64, vectors, remainders
    // The arrays hold a window of the vertices from `first` on (indices count from 0).
    const uint32_t first = config % 3 == 0 ? 0 : g.below(1u << 30);
    std::vector<int32_t> words(3 * count * kStride + 1, 0x5A5A5A5A);
    std::vector<uint32_t> indices(3 * count);
    std::vector<bool> tiny(count);
    // Each triangle has its own vertices, in shuffled order (the kernel's loads are random).
    std::vector<uint32_t> order(3 * count);
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), g.rng);
    const int32_t lo = -32768 * 256, hi = 49152 * 256;  // the 16.8 snap's clamp
    // Every other configuration of these only near triangles (each vertex within 2^13 of the
    // first, as in dense meshes): whole vectors of them take the kernel's 32-bit lanes, and
    // kind 5 reaches their limit, with now and then a vertex just past it.
    const bool near_only = config % 4 == 1;
    for (size_t t = 0; t < count; ++t) {
      const int kinds_near[4] = {0, 1, 4, 5};
      const int kind = near_only ? kinds_near[g.below(4)] : int(g.below(5));
      tiny[t] = kind <= 1;
      // Sometimes the three share an outside plane (the clipper drops those whole).
      const int32_t shared = g.chance(0.04f) ? int32_t(1u << g.below(32)) : 0;
      // A corner: mostly in or near the frame, on a pixel centre or within a few 1/256 of one.
      int32_t cx = g.range(-3 * 256, (p.width + 3) * 256), cy = g.range(-3 * 256, (p.height + 3) * 256);
      if (g.chance(0.5f)) cx = (cx & ~255) + 128 + g.range(-2, 2), cy = (cy & ~255) + 128 + g.range(-2, 2);
      for (int k = 0; k < 3; ++k) {
        int32_t x = cx, y = cy;
        switch (kind) {
          case 0: x += g.range(-300, 300), y += g.range(-300, 300); break;   // about a pixel
          case 1: x += g.range(-600, 600), y += g.range(-600, 600); break;   // a 2x2 box or so
          case 2: x += g.range(-20000, 20000), y += g.range(-20000, 20000); break;
          case 3: x = g.range(lo, hi), y = g.range(lo, hi); break;  // anywhere, extremes too
          case 5:  // as far as the near limit (8191), rarely one past it
            if (k > 0) {
              const int32_t reach = g.chance(0.01f) ? 8192 : 8191;
              x += g.chance(0.3f) ? (g.chance(0.5f) ? reach : -reach) : g.range(-reach, reach);
              y += g.chance(0.3f) ? (g.chance(0.5f) ? reach : -reach) : g.range(-reach, reach);
            }
            break;
          default:                                                  // degenerate and axis-aligned
            if (k > 0) x = g.chance(0.5f) ? cx : cx + g.range(-512, 512), y = g.chance(0.5f) ? cy : cy + g.range(-512, 512);
        }
        if (!near_only && g.chance(0.02f)) x = g.chance(0.5f) ? lo : hi;
        if (!near_only && g.chance(0.02f)) y = g.chance(0.5f) ? lo : hi;
        x = std::clamp(x, lo, hi);
        y = std::clamp(y, lo, hi);
        const uint32_t v = order[3 * t + k];
        words[v * kStride + 1] = x;
        words[v * kStride + 3] = y;
        words[v * kStride + 4] = shared | (g.chance(0.04f) ? int32_t(1u << g.below(32)) : 0);  // outcode
        indices[3 * t + k] = first + v;
      }
    }
    const simd::ScreenVertices v{words.data() + 1, words.data() + 3,
                                 reinterpret_cast<const uint32_t*>(words.data() + 4), kStride, first};
    std::vector<uint8_t> got(count + 1, 0xEE);
    // Every other configuration with boxes: codes must not depend on whether they are asked for.
    const bool with_boxes = config % 2 == 0;
    std::vector<simd::CullBox> boxes(count + 1, simd::CullBox{0xEEEE, 0xEEEE, 0xEEEE, 0xEEEE});
    kernels->cull_triangles(indices.data(), count, v, p, got.data(), with_boxes ? boxes.data() : nullptr);
    EXPECT_EQ(got[count], 0xEE) << "wrote past the last code";
    EXPECT_EQ(boxes[count].min_x, 0xEEEE) << "wrote past the last box";
    for (size_t t = 0; t < count; ++t) {
      const uint32_t tri[3] = {indices[3 * t] - first, indices[3 * t + 1] - first, indices[3 * t + 2] - first};
      simd::CullBox want_box{};
      const simd::CullCode want = simd::cullTriangle(v, first + tri[0], first + tri[1], first + tri[2], p, &want_box);
      if (with_boxes && want == simd::kCullSetup) {
        const simd::CullBox& b = boxes[t];
        ASSERT_TRUE(b.min_x == want_box.min_x && b.min_y == want_box.min_y && b.max_x == want_box.max_x &&
                    b.max_y == want_box.max_y)
            << "triangle " << t << ": box " << b.min_x << "," << b.min_y << " .. " << b.max_x << "," << b.max_y
            << ", want " << want_box.min_x << "," << want_box.min_y << " .. " << want_box.max_x << ","
            << want_box.max_y;
      }
      ASSERT_EQ(int(got[t]), int(want))
          << "triangle " << t << " of " << count << ": (" << v.x[tri[0] * kStride] << ", " << v.y[tri[0] * kStride]
          << ") (" << v.x[tri[1] * kStride] << ", " << v.y[tri[1] * kStride] << ") (" << v.x[tri[2] * kStride] << ", "
          << v.y[tri[2] * kStride] << ") in 16.8, frame " << p.width << "x" << p.height << ", cull_back "
          << p.cull_back << ", mirrored " << p.mirrored;
      ++codes_seen[want];
      outside_one_plane += (v.outcode[tri[0] * kStride] & v.outcode[tri[1] * kStride] & v.outcode[tri[2] * kStride]) != 0;
      if (tiny[t] && want == simd::kCullSetup) ++tiny_kept;
      if (tiny[t] && want == simd::kCullDrop) ++tiny_dropped;
    }
  }
  for (int c = 0; c < 3; ++c) EXPECT_GT(codes_seen[c], 100) << "code " << c << " rarely generated";
  EXPECT_GT(outside_one_plane, 100);
  EXPECT_GT(tiny_kept, 100);
  EXPECT_GT(tiny_dropped, 100);
}

// ---- set-up (setup.h): setup_triangles against setupTriangles()

TEST_P(Kernels, SetupTrianglesMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_NE(kernels->setup_triangles, nullptr);
  Gen g(97531);
  int in_one_copy = 0, slot_by_slot = 0, kept = 0, rejected = 0, swapped = 0, back = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    // The varyings: any ascending slots, often the leading ones (the kernel's one-copy case).
    const uint32_t count = g.below(simd::kMaxSetupSlots + 1);
    uint8_t slots[simd::kMaxSetupSlots];
    if (g.chance(0.5f)) {
      for (uint32_t i = 0; i < count; ++i) slots[i] = uint8_t(i);
    } else {
      std::vector<uint8_t> all(simd::kVaryingCount);
      for (size_t i = 0; i < all.size(); ++i) all[i] = uint8_t(i);
      std::shuffle(all.begin(), all.end(), g.rng);
      std::sort(all.begin(), all.begin() + count);
      std::copy(all.begin(), all.begin() + count, slots);
    }
    const bool one_copy = count == 0 || slots[count - 1] == count - 1;
    ++(one_copy ? in_one_copy : slot_by_slot);
    simd::CullParams p{};
    p.width = g.range(1, 2000);
    p.height = g.range(1, 1200);
    p.cull_back = g.chance(0.5f);
    p.mirrored = g.chance(0.5f);
    // A window of records from vertex `first` on, followed by no more than the padding the
    // kernel may read; words 0 and 1 are 16.8 positions, mostly in or near the frame, and
    // the rest any floats.
    const size_t stride = simd::kSetupHead + count, vertices = 3 + g.below(60);
    const uint32_t first = trial % 3 == 0 ? 0 : g.below(1u << 30);
    std::vector<float> words(vertices * stride + simd::kSetupPlanesOverread);
    const float scale = g.pick({1e-3f, 1.0f, 1e3f, 1e6f});
    for (float& w : words) w = g.chance(0.03f) ? specialFloat(g) : g.in(-scale, scale);
    const int32_t lo = -32768 * 256, hi = 49152 * 256;  // the 16.8 snap's clamp
    const int32_t cx = g.range(-3 * 256, (p.width + 3) * 256), cy = g.range(-3 * 256, (p.height + 3) * 256);
    const int32_t spread = g.pick({300, 2000, 4096, 100000, hi});  // 4096: about the 32-bit lanes' limit
    for (size_t v = 0; v < vertices; ++v) {
      int32_t xy[2] = {std::clamp(cx + g.range(-spread, spread), lo, hi), std::clamp(cy + g.range(-spread, spread), lo, hi)};
      if (g.chance(0.1f)) xy[g.below(2)] = g.chance(0.5f) ? cx : cy;  // shared lines: axis-aligned edges
      if (g.chance(0.02f)) xy[g.below(2)] = g.chance(0.5f) ? lo : hi;
      std::memcpy(&words[v * stride], xy, 8);
    }
    // Any length: blocks, vectors of gathers, remainders; repeated vertices too (degenerate).
    const size_t n = g.below(80);
    std::vector<simd::TriangleVertices> tris(n);
    for (size_t t = 0; t < n; ++t) {
      tris[t].tag = uint32_t(g.rng());
      for (uint32_t& v : tris[t].vertex) v = first + g.below(uint32_t(vertices));
      if (t + 1 == n && g.chance(0.5f)) tris[t].vertex[2] = first + uint32_t(vertices - 1);  // the last record
    }
    const simd::SetupRecords r{words.data(), stride, first, slots, count};
    std::vector<simd::TriangleSetup> want(n + 1), got(n + 1);
    std::memset(want.data(), 0xA5, want.size() * sizeof want[0]);
    std::memset(got.data(), 0xA5, got.size() * sizeof got[0]);
    std::vector<uint8_t> want_kept(n + 1, 0xEE), got_kept(n + 1, 0xEE);
    const size_t want_made = simd::setupTriangles(r, tris.data(), n, p, want.data(), want_kept.data());
    const size_t got_made = kernels->setup_triangles(r, tris.data(), n, p, got.data(), got_kept.data());
    ASSERT_EQ(got_made, want_made) << "trial " << trial;
    ASSERT_EQ(got_kept, want_kept) << "trial " << trial;
    kept += int(want_made);
    rejected += int(n - want_made);
    // Planes the draw does not set up, among the first kSetupPlanesWritten, may hold anything.
    std::vector<bool> free_plane(2 + simd::kVaryingCount, false);
    for (size_t q = 2; q < simd::kSetupPlanesWritten; ++q) free_plane[q] = true;
    for (uint32_t i = 0; i < count; ++i) free_plane[2 + slots[i]] = false;
    const size_t first_plane_word = offsetof(simd::TriangleSetup, z) / 4;
    std::vector<size_t> source;  // the triangle each set-up came from
    for (size_t u = 0; u < n; ++u)
      if (want_kept[u]) source.push_back(u);
    for (size_t t = 0; t < want_made; ++t) {
      // Set-up order: the triangle's vertices 1 and 2 swapped when it was clockwise.
      auto x_of = [&](uint32_t v) {
        int32_t x;
        std::memcpy(&x, &words[(v - first) * stride], 4);
        return x;
      };
      const uint32_t* tv = tris[source[t]].vertex;
      swapped += x_of(tv[1]) != x_of(tv[2]) && want[t].x[1] == x_of(tv[2]);
      back += want[t].back_facing;
      // Word by word: the same bits, but for NaNs of either payload where both made a NaN (a
      // NaN input's payload may pass through either operand of a product).
      uint32_t a[sizeof(simd::TriangleSetup) / 4], b[sizeof a / 4];
      std::memcpy(a, &want[t], sizeof a);
      std::memcpy(b, &got[t], sizeof b);
      for (size_t i = 0; i < sizeof a / 4; ++i) {
        const size_t plane = (i - first_plane_word) / 3;
        if (i >= first_plane_word && plane < free_plane.size() && free_plane[plane]) continue;
        float fa, fb;
        std::memcpy(&fa, &a[i], 4);
        std::memcpy(&fb, &b[i], 4);
        ASSERT_TRUE(a[i] == b[i] || (i >= first_plane_word && std::isnan(fa) && std::isnan(fb)))
            << "trial " << trial << ", set-up " << t << " of " << want_made << ": word " << i << " is 0x" << std::hex
            << b[i] << ", want 0x" << a[i] << std::dec << " (" << count << " varyings, "
            << (one_copy ? "leading slots" : "scattered slots") << ")";
      }
    }
  }
  EXPECT_GT(in_one_copy, 500);
  EXPECT_GT(slot_by_slot, 500);
  EXPECT_GT(kept, 5000);
  EXPECT_GT(rejected, 5000);
  EXPECT_GT(swapped, 1000);
  EXPECT_GT(back, 1000);
}

// ---- framebuffer rows

TEST_P(Kernels, StoreRowMatchesTwin) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_NE(kernels->store_row, nullptr);
  Gen g(24680);
  constexpr size_t kGuard = 80;  // bytes either side of the row that must stay untouched
  int streamed_lines = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const size_t count = trial < 300 ? size_t(trial) : g.below(301);
    const size_t offset = g.below(2 * simd::kStreamLineBytes);  // destination alignment
    const size_t src_offset = g.below(8);
    const bool swap = g.chance(0.5f), stream = g.chance(0.7f);
    std::vector<uint8_t> src(src_offset + 4 * count);
    for (uint8_t& b : src) b = uint8_t(g.below(256));
    alignas(64) static uint8_t want[2 * kGuard + 4 * 300 + 2 * simd::kStreamLineBytes];
    alignas(64) static uint8_t got[sizeof want];
    std::memset(want, 0x5A, sizeof want);
    std::memset(got, 0x5A, sizeof got);
    simd::storeRowTwin(want + kGuard + offset, src.data() + src_offset, count, swap);
    kernels->store_row(got + kGuard + offset, src.data() + src_offset, count, swap, stream);
    if (stream) simd::streamFence();
    const size_t at = kGuard + offset, first_line = (at + 63) / 64 * 64;
    if (stream && at % 4 == 0 && first_line + 64 <= at + 4 * count) ++streamed_lines;
    for (size_t i = 0; i < sizeof want; ++i)
      ASSERT_EQ(got[i], want[i]) << "trial " << trial << ": byte " << i << " (row at " << kGuard + offset << ", "
                                 << count << " words, swap " << swap << ", stream " << stream << ")";
  }
  EXPECT_GT(streamed_lines, 400);  // rows that reach whole destination lines
}

// ---- coverage

struct Tile {
  int32_t x0, y0, width, height, stride;
  std::vector<float> depth;
  std::vector<uint32_t> ids;
  std::vector<uint32_t> counts;  // frame-sized
  uint64_t shaded = 0;
  simd::TileTarget target(int32_t frame_w) {
    simd::TileTarget t{};
    t.color = nullptr;
    t.depth = depth.data();
    t.ids = ids.data();
    t.x0 = x0, t.y0 = y0, t.width = width, t.height = height, t.stride = stride;
    t.coverage_count = counts.data();
    t.frame_width = frame_w;
    t.pixels_shaded = &shaded;
    return t;
  }
};

// A triangle of one of the shapes the coverage test needs, overlapping (mostly) the tile.
simd::TriangleSetup coverageTriangle(Gen& g, const Tile& tile, int frame_w, int frame_h, int* kind_out) {
  for (;;) {
    const int kind = int(g.below(7));
    int32_t x[3], y[3];
    const int32_t cx = tile.x0 * 256 + g.range(-tile.width * 64, tile.width * 320);
    const int32_t cy = tile.y0 * 256 + g.range(-tile.height * 64, tile.height * 320);
    auto centre = [&](int32_t v) { return (v & ~255) + 128; };  // the pixel centre at or below
    switch (kind) {
      case 0:  // sub-pixel vertices across and around the tile
        for (int i = 0; i < 3; ++i)
          x[i] = cx + g.range(-tile.width * 256, tile.width * 256), y[i] = cy + g.range(-tile.height * 256, tile.height * 256);
        break;
      case 1:  // vertices on pixel centres: edges through centres, the top-left rule decides
        for (int i = 0; i < 3; ++i)
          x[i] = centre(cx + g.range(-tile.width * 256, tile.width * 256)),
          y[i] = centre(cy + g.range(-tile.height * 256, tile.height * 256));
        break;
      case 2: {  // axis-aligned right triangles on centres: horizontal and vertical edges
        const int32_t w = g.range(1, tile.width + 8) * 256 * (g.chance(0.5f) ? 1 : -1);
        const int32_t h = g.range(1, tile.height + 8) * 256 * (g.chance(0.5f) ? 1 : -1);
        x[0] = centre(cx), y[0] = centre(cy), x[1] = x[0] + w, y[1] = y[0], x[2] = x[0], y[2] = y[0] + h;
        break;
      }
      case 3:  // tiny: within 4 pixels (the 4-lane path), sub-pixel or on centres
        for (int i = 0; i < 3; ++i) {
          x[i] = cx + g.range(-512, 512), y[i] = cy + g.range(-512, 512);
          if (g.chance(0.5f)) x[i] = centre(x[i]), y[i] = centre(y[i]);
        }
        break;
      case 4:  // guard-band sized: edges too long for 32-bit lanes
        x[0] = cx, y[0] = cy;
        for (int i = 1; i < 3; ++i) x[i] = g.range(-8388608, 12582912), y[i] = g.range(-8388608, 12582912);
        break;
      case 5: {  // narrow and long, either way: up to 32 pixels across (the block walk) and
                 // 64 to 4096 along, so that 32-bit edges are exact near the box only
        const int32_t across = g.range(1, 32 * 256), along = g.range(64 * 256, 4096 * 256);
        const int32_t a[3] = {0, across, g.range(0, across)}, b[3] = {0, g.range(-512, 512), along};
        const bool tall = g.chance(0.5f);
        for (int i = 0; i < 3; ++i) {
          const int32_t side = g.chance(0.5f) ? b[i] : -b[i] / 2;
          x[i] = cx + (tall ? a[i] : side), y[i] = cy + (tall ? side : a[i]);
        }
        break;
      }
      default:  // long thin slivers crossing the tile
        x[0] = cx + g.range(-tile.width * 4096, -tile.width * 256), y[0] = cy + g.range(-2048, 2048);
        x[1] = cx + g.range(tile.width * 256, tile.width * 4096), y[1] = y[0] + g.range(-1024, 1024);
        x[2] = x[1] + g.range(-512, 512), y[2] = y[1] + g.range(-1024, 1024);
        break;
    }
    simd::TriangleSetup t;
    if (!makeTriangle(x, y, frame_w, frame_h, &t)) continue;
    t.back_facing = int32_t(g.below(2));
    t.z = randomPlane(g, 1.0f, g.chance(0.5f) ? 0.01f : 1e-4f);
    if (g.chance(0.5f)) t.z.a0 = g.in(-0.2f, 1.2f);
    if (g.chance(0.1f)) t.z = {g.chance(0.5f) ? 0.0f : -0.0f, 0.0f, 0.0f};
    *kind_out = kind;
    return t;
  }
}

::testing::AssertionResult sameTile(const Tile& want, const Tile& got, size_t tile_counts_from, size_t tile_counts_to) {
  for (size_t i = 0; i < want.depth.size(); ++i)
    if (floatToBits(want.depth[i]) != floatToBits(got.depth[i]))
      return ::testing::AssertionFailure() << "depth at element " << i << " (row " << i / size_t(want.stride)
                                           << ", col " << i % size_t(want.stride) << "): scalar " << describe(want.depth[i])
                                           << ", kernel " << describe(got.depth[i]);
  for (size_t i = 0; i < want.ids.size(); ++i)
    if (want.ids[i] != got.ids[i])
      return ::testing::AssertionFailure() << "id at element " << i << ": scalar " << want.ids[i] << ", kernel " << got.ids[i];
  for (size_t i = tile_counts_from; i < tile_counts_to; ++i)
    if (want.counts[i] != got.counts[i])
      return ::testing::AssertionFailure() << "coverage count at frame element " << i << ": scalar " << want.counts[i]
                                           << ", kernel " << got.counts[i];
  if (want.shaded != got.shaded)
    return ::testing::AssertionFailure() << "pixels shaded: scalar " << want.shaded << ", kernel " << got.shaded;
  return ::testing::AssertionSuccess();
}

TEST_P(Kernels, CoverageMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(56789);
  const int frame_w = 700, frame_h = 530;  // not multiples of the tile sizes: partial tiles
  int kinds[7] = {};
  for (int config = 0; config < 150; ++config) {
    const int32_t size = int32_t(8) << g.below(6);  // 8 .. 256
    Tile want;
    want.x0 = int32_t(g.below(uint32_t((frame_w + size - 1) / size))) * size;
    want.y0 = int32_t(g.below(uint32_t((frame_h + size - 1) / size))) * size;
    want.width = std::min(size, frame_w - want.x0);
    want.height = std::min(size, frame_h - want.y0);
    want.stride = want.width + 16 + int32_t(g.below(3));
    want.depth.resize(size_t(want.stride) * size_t(want.height));
    for (float& z : want.depth) {
      z = g.chance(0.3f) ? 1.0f : g.in(0.0f, 1.0f);
      if (g.chance(0.02f)) z = specialFloat(g);
    }
    want.ids.assign(want.depth.size(), simd::kNoRecord);
    want.counts.assign(size_t(frame_w) * frame_h, 0u);
    Tile got = want;
    const size_t counts_from = size_t(want.y0) * frame_w, counts_to = size_t(want.y0 + want.height) * frame_w;
    for (uint32_t record = 0; record < 40; ++record) {
      int kind = 0;
      const simd::TriangleSetup t = coverageTriangle(g, want, frame_w, frame_h, &kind);
      ++kinds[kind];
      // Ties: some stored depths equal the fragment's own depth (LESS must fail there).
      for (int i = 0; i < 8; ++i) {
        const int32_t px = want.x0 + int32_t(g.below(uint32_t(want.width)));
        const int32_t py = want.y0 + int32_t(g.below(uint32_t(want.height)));
        const size_t e = size_t(py - want.y0) * size_t(want.stride) + size_t(px - want.x0);
        want.depth[e] = got.depth[e] = simd::fragmentDepth(t, px, py);
      }
      simd::visibilityTriangleTwin(t, record, want.target(frame_w));
      kernels->visibility_triangle(t, record, got.target(frame_w));
      ASSERT_TRUE(sameTile(want, got, counts_from, counts_to))
          << "tile " << want.width << "x" << want.height << " at (" << want.x0 << ", " << want.y0 << "), triangle "
          << record << " of kind " << kind << ": (" << t.x[0] << ", " << t.y[0] << ") (" << t.x[1] << ", " << t.y[1]
          << ") (" << t.x[2] << ", " << t.y[2] << ") in 16.8, z plane " << describe(t.z.a0) << " "
          << describe(t.z.dadx) << " " << describe(t.z.dady);
    }
    ASSERT_TRUE(want.counts == got.counts) << "coverage counts written outside the tile";
  }
  for (int kind = 0; kind < 7; ++kind) EXPECT_GT(kinds[kind], 0) << "triangle kind " << kind << " never generated";
}

// Many triangles sharing edges (a fan of slivers and a grid of cells split both ways): every
// pixel of the tile is covered exactly once by the kernel, as by the twin.
TEST_P(Kernels, CoverageOfSharedEdgesIsWatertight) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(67890);
  const int frame = 128;
  for (int cell : {2, 3, 5, 8, 13}) {
    for (int offset = 0; offset < 4; ++offset) {
      Tile want;
      want.x0 = want.y0 = 0;
      want.width = want.height = 64;
      want.stride = 80;
      want.depth.assign(size_t(want.stride) * 64, 1.0f);
      want.ids.assign(want.depth.size(), simd::kNoRecord);
      want.counts.assign(size_t(frame) * frame, 0u);
      Tile got = want;
      uint32_t record = 0;
      const int32_t shift = offset == 0 ? 0 : offset == 1 ? 128 : int32_t(g.below(256));  // 0, on centres, random
      for (int cy = -1; cy * cell < 66; ++cy) {
        for (int cx = -1; cx * cell < 66; ++cx) {
          const int32_t x0 = cx * cell * 256 + shift, y0 = cy * cell * 256 + shift;
          const int32_t x1 = x0 + cell * 256, y1 = y0 + cell * 256;
          const bool flip = ((cx + cy) & 1) != 0;
          const int32_t tris[2][6] = {
              {x0, y0, x1, y0, flip ? x1 : x0, y1},
              {flip ? x0 : x1, flip ? y0 : y0, x1, y1, x0, y1}};
          for (const auto& v : tris) {
            const int32_t vx[3] = {v[0], v[2], v[4]}, vy[3] = {v[1], v[3], v[5]};
            simd::TriangleSetup t;
            if (!makeTriangle(vx, vy, frame, frame, &t)) continue;
            t.z = {0.5f, 0.0f, 0.0f};
            simd::visibilityTriangleTwin(t, record, want.target(frame));
            kernels->visibility_triangle(t, record, got.target(frame));
            ++record;
          }
        }
      }
      ASSERT_TRUE(sameTile(want, got, 0, got.counts.size())) << "cell " << cell << " offset " << offset;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
          ASSERT_EQ(got.counts[size_t(y) * frame + x], 1u) << "pixel (" << x << ", " << y << ") cell " << cell;
    }
  }
}

// ---- interpolation

TEST_P(Kernels, InterpolationMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(78901);
  const float guard = -12345.0f;
  for (int trial = 0; trial < 1500; ++trial) {
    simd::TriangleSetup t{};
    t.origin_x = float(g.range(-2048, 4096 * 256)) / 256.0f;
    t.origin_y = float(g.range(-2048, 4096 * 256)) / 256.0f;
    t.inv_w = {g.in(0.01f, 2.0f), g.in(-1e-3f, 1e-3f), g.in(-1e-3f, 1e-3f)};
    if (g.chance(0.2f)) t.inv_w.a0 = g.in(-1e-3f, 1e-3f);  // 1/w through 0 near the row: |w| huge, signs
    if (g.chance(0.1f)) t.inv_w = randomPlane(g, 1.0f, 0.01f);
    for (simd::Plane& p : t.attr) p = randomPlane(g, g.chance(0.5f) ? 1.0f : 1000.0f, g.chance(0.5f) ? 0.01f : 10.0f);
    for (size_t len : kLengths) {
      if (len > 200 && trial % 8) continue;
      const int32_t count = int32_t(len);
      const int32_t x = g.range(0, 4096), y = g.range(0, 4096);
      const int32_t first = g.range(0, simd::kVaryingCount - 1);
      const int32_t n = g.range(1, simd::kVaryingCount - first);
      const size_t stride = len + 3;
      std::vector<float> want(stride * size_t(n) + 1, guard), got(want);
      simd::interpolateRowTwin(t, x, y, count, first, n, want.data(), stride);
      kernels->interpolate_row(t, x, y, count, first, n, got.data(), stride);
      for (size_t i = 0; i < want.size(); ++i)
        ASSERT_TRUE(sameBits(want[i], got[i]))
            << "trial " << trial << ", row of " << count << " at (" << x << ", " << y << "), varying "
            << first + int32_t(i / stride) << ", pixel " << i % stride << ": scalar " << describe(want[i])
            << ", kernel " << describe(got[i]);
    }
  }
}

// ---- texture fetch

struct TestTexture {
  std::vector<std::vector<uint8_t>> texels;
  std::vector<simd::TexLevel> levels;
  simd::TextureView view{};
};

// A mip chain of random texels (the kernels do not care whether levels are averages).
std::unique_ptr<TestTexture> makeTexture(Gen& g, int32_t w, int32_t h) {
  auto t = std::make_unique<TestTexture>();
  for (;;) {
    std::vector<uint8_t> data(simd::paddedTexels(w, h) * 4);
    for (uint8_t& b : data) b = uint8_t(g.rng());
    t->texels.push_back(std::move(data));
    t->levels.push_back({t->texels.back().data(), w, h});
    if (w == 1 && h == 1) break;
    w = std::max(1, w / 2);
    h = std::max(1, h / 2);
  }
  for (size_t i = 0; i < t->levels.size(); ++i) t->levels[i].rgba = t->texels[i].data();
  t->view.levels = t->levels.data();
  t->view.level_count = int32_t(t->levels.size());
  t->view.rgb_lut = simd::srgbDecodeTable();
  t->view.alpha_lut = simd::linearDecodeTable();
  return t;
}

// A texture coordinate for a level of n texels: random, on texel centres and borders and
// their neighbours, or special.
float texCoord(Gen& g, int32_t n) {
  const uint32_t r = g.below(10);
  if (r < 3) return g.in(-3.0f, 3.0f);
  if (r < 5) return g.in(0.0f, 1.0f);
  const float f = g.pick({0.0f, 0.5f, 1.0f});
  const float on = (float(g.range(-n, 2 * n)) + f) / float(n);
  if (r < 7) return on;
  if (r < 9) return std::nextafter(on, g.chance(0.5f) ? kInf : -kInf);
  return specialFloat(g);
}

int32_t texLod(Gen& g, int32_t levels, int32_t previous) {
  const uint32_t r = g.below(10);
  if (r < 3) return g.range(-600, 256 * levels + 600);
  if (r < 6) return g.range(-1, levels + 1) * 256 + g.pick({-129, -128, -127, -1, 0, 1, 127, 128, 129, 255});
  if (r < 7) return g.pick({0, -1, 1, -16384, 16384});
  return previous;  // runs of lanes on one LOD, as inside a triangle
}

// What a sampler and a texture are, for failure messages.
std::string describeSampler(const simd::TextureView& view) {
  std::ostringstream s;
  s << view.levels[0].width << "x" << view.levels[0].height << " texture, wrap " << int(view.sampler.wrap_s) << "/"
    << int(view.sampler.wrap_t) << ", mip " << int(view.sampler.mip) << ", mag/min linear " << view.sampler.mag_linear
    << view.sampler.min_linear << (view.rgb_lut == simd::srgbDecodeTable() ? ", sRGB" : ", linear");
  return s.str();
}

// sample_array against sampleArrayTwin over [first, first + n) of the samples, with the
// output planes `n + 2` apart and guard words around them.
void expectSameSamples(const simd::Kernels* kernels, const simd::TextureView& view, const std::vector<float>& u,
                       const std::vector<float>& v, const std::vector<int32_t>& lod, size_t first, size_t n) {
  const size_t stride = n + 2;
  std::vector<uint32_t> want(4 * stride + 1, 0xDEADBEEFu), got(want);
  simd::sampleArrayTwin(view, &u[first], &v[first], &lod[first], n, want.data(), stride);
  kernels->sample_array(view, &u[first], &v[first], &lod[first], n, got.data(), stride);
  for (size_t i = 0; i < want.size(); ++i) {
    const size_t s = std::min(first + i % stride, u.size() - 1);
    ASSERT_EQ(want[i], got[i]) << describeSampler(view) << ": channel " << i / stride << " of sample " << s << " (u "
                               << describe(u[s]) << ", v " << describe(v[s]) << ", lod8 " << lod[s] << ")";
  }
}

// Every wrap mode, mip mode, filter pair and decode in turn: `combo` in [0, kSamplerCombos).
constexpr int kSamplerCombos = 3 * 3 * 3 * 4 * 2;
void setSampler(simd::TextureView* view, int combo) {
  const simd::Wrap wraps[] = {simd::Wrap::kRepeat, simd::Wrap::kClampToEdge, simd::Wrap::kMirroredRepeat};
  const simd::MipMode mips[] = {simd::MipMode::kNone, simd::MipMode::kNearest, simd::MipMode::kLinear};
  view->sampler.wrap_s = wraps[combo % 3];
  view->sampler.wrap_t = wraps[combo / 3 % 3];
  view->sampler.mip = mips[combo / 9 % 3];
  view->sampler.mag_linear = (combo / 27 & 1) != 0;
  view->sampler.min_linear = (combo / 27 & 2) != 0;
  view->rgb_lut = combo / 108 ? simd::srgbDecodeTable() : simd::linearDecodeTable();
}

TEST_P(Kernels, TextureMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(89012);
  const int32_t sizes[][2] = {{1, 1}, {1, 7}, {5, 3}, {8, 8}, {17, 9}, {64, 32}, {3, 128}};
  const size_t kSamples = 600;
  for (const auto& size : sizes) {
    const std::unique_ptr<TestTexture> tex = makeTexture(g, size[0], size[1]);
    simd::TextureView view = tex->view;
    for (int combo = 0; combo < kSamplerCombos; ++combo) {
      setSampler(&view, combo);
      std::vector<float> u(kSamples), v(kSamples);
      std::vector<int32_t> lod(kSamples);
      int32_t previous = 0;
      for (size_t i = 0; i < kSamples; ++i) {
        const simd::TexLevel& l = tex->levels[g.below(uint32_t(tex->levels.size()))];
        u[i] = texCoord(g, l.width);
        v[i] = texCoord(g, l.height);
        lod[i] = previous = texLod(g, view.level_count, previous);
        if (i > 0 && g.chance(0.3f)) {  // neighbours of the previous sample
          u[i] = u[i - 1] + g.in(-0.01f, 0.01f);
          v[i] = v[i - 1] + g.in(-0.01f, 0.01f);
        }
      }
      size_t pos = 0, which = 0;
      while (pos < kSamples) {
        const size_t n = std::min(kLengths[which++ % std::size(kLengths)], kSamples - pos);
        expectSameSamples(kernels, view, u, v, lod, pos, n);
        if (HasFatalFailure()) return;
        pos += n;
      }
    }
  }
}

TEST_P(Kernels, VolumeMatchesScalar) {
  // Volumes of odd and even sizes (slices of 1, 3 and 5 texels a side included) under every
  // wrap mode on each of the three axes, nearest and linear, sRGB and linear decode.
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(90123);
  const int32_t sizes[][3] = {{1, 1, 2}, {4, 4, 4}, {5, 3, 7}, {16, 8, 3}, {3, 17, 16}};
  const simd::Wrap wraps[] = {simd::Wrap::kRepeat, simd::Wrap::kClampToEdge, simd::Wrap::kMirroredRepeat};
  const size_t kSamples = 400;
  for (const auto& size : sizes) {
    const int32_t w = size[0], h = size[1], depth = size[2];
    std::vector<uint8_t> data(simd::paddedTexels(w, h) * size_t(depth) * 4);
    for (uint8_t& b : data) b = uint8_t(g.rng());
    const simd::TexLevel level{data.data(), w, h};
    simd::TextureView view{};
    view.levels = &level;
    view.level_count = 1;
    view.alpha_lut = simd::linearDecodeTable();
    view.depth = depth;
    view.slice_texels = int32_t(simd::paddedTexels(w, h));
    for (int combo = 0; combo < 27 * 4; ++combo) {
      view.sampler.wrap_s = wraps[combo % 3];
      view.sampler.wrap_t = wraps[combo / 3 % 3];
      view.sampler.wrap_r = wraps[combo / 9 % 3];
      view.sampler.mag_linear = (combo / 27 & 1) != 0;
      view.rgb_lut = combo / 54 ? simd::srgbDecodeTable() : simd::linearDecodeTable();
      std::vector<float> s(kSamples), t(kSamples), r(kSamples);
      for (size_t i = 0; i < kSamples; ++i) {
        s[i] = texCoord(g, w);
        t[i] = texCoord(g, h);
        r[i] = texCoord(g, depth);
        if (i > 0 && g.chance(0.3f)) r[i] = r[i - 1] + g.in(-0.05f, 0.05f);  // neighbouring slices
      }
      for (size_t pos = 0, which = 0; pos < kSamples;) {
        const size_t n = std::min(kLengths[which++ % std::size(kLengths)], kSamples - pos);
        const size_t stride = n + 2;
        std::vector<uint32_t> want(4 * stride + 1, 0xDEADBEEFu), got(want);
        simd::sampleVolumeArrayTwin(view, &s[pos], &t[pos], &r[pos], n, want.data(), stride);
        kernels->volume_array(view, &s[pos], &t[pos], &r[pos], n, got.data(), stride);
        for (size_t i = 0; i < want.size(); ++i) {
          const size_t at = std::min(pos + i % stride, kSamples - 1);
          ASSERT_EQ(want[i], got[i]) << w << "x" << h << "x" << depth << " volume, combo " << combo << ": channel "
                                     << i / stride << " of sample " << at << " (" << describe(s[at]) << ", "
                                     << describe(t[at]) << ", " << describe(r[at]) << ")";
        }
        pos += n;
      }
    }
  }
}

// Vectors whose lanes sample a few neighbouring texels of one level, as a block of pixels
// does — what any fetch that exploits neighbouring lanes (texel pairs, whole blocks) must get
// right, and what random samples rarely make: groups of 64 samples spread over 0 to 6 texels
// around a centre anywhere on the level, on its borders and across its wrap.
TEST_P(Kernels, TextureOfNearbyLanesMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(4471);
  const int32_t sizes[][2] = {{1, 1}, {2, 9}, {5, 3}, {8, 8}, {17, 9}, {64, 32}, {3, 128}, {33, 65}};
  constexpr size_t kGroup = 64, kGroups = 24;
  for (const auto& size : sizes) {
    const std::unique_ptr<TestTexture> tex = makeTexture(g, size[0], size[1]);
    simd::TextureView view = tex->view;
    for (int combo = 0; combo < kSamplerCombos; ++combo) {
      setSampler(&view, combo);
      std::vector<float> u(kGroup * kGroups), v(u.size());
      std::vector<int32_t> lod(u.size());
      for (size_t group = 0; group < kGroups; ++group) {
        const int32_t level = int32_t(g.below(uint32_t(tex->levels.size())));
        const simd::TexLevel& l = tex->levels[size_t(level)];
        const float cu = texCoord(g, l.width), cv = texCoord(g, l.height);
        const float spread = g.pick({0.0f, 0.5f, 1.0f, 2.0f, 3.0f, 6.0f});
        const int32_t at = level * 256 + int32_t(g.pick({-300, -1, 0, 1, 100, 255}));
        for (size_t i = group * kGroup; i < (group + 1) * kGroup; ++i) {
          u[i] = cu + g.in(-spread, spread) / float(l.width);
          v[i] = cv + g.in(-spread, spread) / float(l.height);
          lod[i] = at;
        }
      }
      expectSameSamples(kernels, view, u, v, lod, 0, u.size());
      if (HasFatalFailure()) return;
    }
  }
}

// ---- shading

TEST_P(Kernels, ShadingMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  Gen g(90123);
  const size_t kFragments = 700;
  for (int config = 0; config < 150; ++config) {
    std::vector<simd::ShadeLight> lights(size_t(g.pick({1, 1, 2, 3, 4, 8})));
    for (simd::ShadeLight& l : lights) {
      l.directional = g.chance(0.3f);
      float dir[3] = {g.in(-1, 1), g.in(-1, 1), g.in(-1, 1)};
      simd::normalize3(dir);
      for (int i = 0; i < 3; ++i) {
        l.position[i] = g.in(-6.0f, 6.0f);
        l.direction[i] = dir[i];
        l.color[i] = g.chance(0.5f) ? 1.0f : g.in(0.0f, 2.0f);
      }
      const float att[][3] = {{1, 0, 0}, {0, 0, 0}, {0.5f, 0.1f, 0.01f}, {1, 0.7f, 1.8f}, {0, 0, 1}, {1, -0.0f, -0.0f}};
      const auto& a = att[g.below(6)];
      for (int i = 0; i < 3; ++i) l.attenuation[i] = a[i];
    }
    simd::LightingParams lp{};
    lp.lights = lights.data();
    lp.light_count = int32_t(lights.size());
    for (float& e : lp.eye) e = g.in(-8.0f, 8.0f);
    if (g.chance(0.3f)) {  // a point light at the eye, bit for bit (the default for files)
      simd::ShadeLight& l = lights[g.below(uint32_t(lights.size()))];
      l.directional = false;
      for (int i = 0; i < 3; ++i) l.position[i] = lp.eye[i];
    } else if (g.chance(0.2f)) {  // at the eye but in one coordinate: a zero's sign, or a step
      simd::ShadeLight& l = lights[0];
      l.directional = false;
      const uint32_t k = g.below(3);
      if (g.chance(0.5f)) lp.eye[k] = 0.0f;
      for (int i = 0; i < 3; ++i) l.position[i] = lp.eye[i];
      l.position[k] = lp.eye[k] == 0.0f ? -0.0f : lp.eye[k] + 1.0f;
    }
    lp.kd = g.in(0.0f, 1.0f);
    lp.ks = g.in(0.0f, 1.0f);
    lp.shininess = g.pick({1.0f, 2.0f, 7.3f, 32.0f, 128.0f, 300.0f});
    std::vector<float> planes[9];
    for (auto& p : planes) p.resize(kFragments);
    for (size_t i = 0; i < kFragments; ++i) {
      for (int c = 0; c < 3; ++c) {
        planes[c][i] = g.in(-5.0f, 5.0f);
        planes[3 + c][i] = g.in(-1.5f, 1.5f);
        planes[6 + c][i] = g.chance(0.1f) ? g.pick({0.0f, 1.0f, -0.0f}) : g.in(0.0f, 1.3f);
      }
      const uint32_t r = g.below(40);
      if (r == 0) for (int c = 0; c < 3; ++c) planes[3 + c][i] = 0.0f;             // zero normal
      if (r == 1) planes[3 + g.below(3)][i] = g.chance(0.5f) ? kNaN : -0.0f;      // NaN / -0 component
      if (r == 2) for (int c = 0; c < 3; ++c) planes[c][i] = lp.eye[c];          // the eye on the surface
      if (r == 3) for (int c = 0; c < 3; ++c) planes[c][i] = lights[0].position[c];  // a light on it
      if (r == 4) for (int c = 0; c < 3; ++c) planes[3 + c][i] = lp.eye[c] - planes[c][i];  // facing the eye
      if (r == 5) planes[g.below(3)][i] = g.pick({1e20f, -3e19f, kInf});  // infinitely far: dist = Inf
      if (r == 6) planes[g.below(3)][i] = kNaN;                             // NaN distance
    }
    simd::ShadeArrays in{};
    for (int c = 0; c < 3; ++c) in.ambient_ka[c] = g.in(0.0f, 0.3f);
    in.lighting = &lp;
    in.srgb = (config & 1) != 0;
    size_t pos = 0, which = 0;
    while (pos < kFragments) {
      const size_t n = std::min(kLengths[which++ % std::size(kLengths)], kFragments - pos);
      for (int c = 0; c < 3; ++c) {
        in.position[c] = &planes[c][pos];
        in.normal[c] = &planes[3 + c][pos];
        in.albedo[c] = &planes[6 + c][pos];
      }
      std::vector<uint32_t> want(n + 1, 0xDEADBEEFu), got(want);
      simd::shadeArrayTwin(in, n, want.data());
      kernels->shade_array(in, n, got.data());
      for (size_t i = 0; i <= n; ++i)
        ASSERT_EQ(want[i], got[i]) << "config " << config << " (" << lights.size() << " lights, "
                                   << (in.srgb ? "sRGB" : "linear") << "), fragment " << pos + i;
      pos += n;
    }
  }
}

// Every entry of the sRGB encode table, through shade_array with the lighting switched off
// (kd = ks = 0, Ia*ka = 1: the colour is the albedo): each table index's lower rounding
// boundary and its neighbours, in every channel, and the values outside [0, 1].
TEST_P(Kernels, ShadingEncodesEveryTableEntry) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  std::vector<float> c;
  for (int i = 0; i < simd::kSrgbEncodeTableSize; ++i) {
    const float at = float(i) / 4096.0f, edge = (float(i) + 0.5f) / 4096.0f;
    c.push_back(at * at);
    float e = edge * edge;
    c.push_back(e);
    for (int k = 0; k < 2; ++k) e = std::nextafter(e, 0.0f), c.push_back(e);
    e = edge * edge;
    for (int k = 0; k < 2; ++k) e = std::nextafter(e, 2.0f), c.push_back(e);
  }
  for (float v : {-1.0f, -0.0f, 0.0f, 1.0f, 1.5f, kInf, -kInf, kNaN, bitsToFloat(1)}) c.push_back(v);
  const size_t n = c.size();
  std::vector<float> zeros(n, 0.0f), normal_z(n, 1.0f), g(n), b(n);
  for (size_t i = 0; i < n; ++i) g[i] = c[(i + n / 3) % n], b[i] = c[(i + 2 * n / 3) % n];
  simd::ShadeLight light{{0, 0, 2}, {0, 0, 1}, {1, 1, 1}, {1, 0, 0}, false};
  simd::LightingParams lp{};
  lp.lights = &light;
  lp.light_count = 1;
  lp.eye[2] = 3.0f;
  lp.kd = lp.ks = 0.0f;
  lp.shininess = 8.0f;
  simd::ShadeArrays in{};
  in.position[0] = in.position[1] = in.position[2] = zeros.data();
  in.normal[0] = in.normal[1] = zeros.data();
  in.normal[2] = normal_z.data();
  in.albedo[0] = c.data();
  in.albedo[1] = g.data();
  in.albedo[2] = b.data();
  in.lighting = &lp;
  in.ambient_ka[0] = in.ambient_ka[1] = in.ambient_ka[2] = 1.0f;
  for (bool srgb : {true, false}) {
    in.srgb = srgb;
    std::vector<uint32_t> want(n), got(n);
    simd::shadeArrayTwin(in, n, want.data());
    kernels->shade_array(in, n, got.data());
    for (size_t i = 0; i < n; ++i)
      ASSERT_EQ(want[i], got[i]) << (srgb ? "sRGB" : "linear") << " encode of (" << describe(c[i]) << ", "
                                 << describe(g[i]) << ", " << describe(b[i]) << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, Kernels, ::testing::ValuesIn(simd::availableTargets()), targetTestName);

TEST(Dispatch, TargetListsAreConsistent) {
  const std::vector<int64_t> compiled = simd::compiledTargets();
  const std::vector<int64_t> available = simd::availableTargets();
  ASSERT_FALSE(available.empty());
  for (int64_t t : available)
    EXPECT_NE(std::find(compiled.begin(), compiled.end(), t), compiled.end()) << simd::targetName(t);
  for (int64_t t : compiled) {
    const bool avail = std::find(available.begin(), available.end(), t) != available.end();
    EXPECT_EQ(simd::kernelsFor(t) != nullptr, avail) << simd::targetName(t);
  }
  EXPECT_EQ(simd::bestKernels().target, available.front());
  EXPECT_EQ(simd::kernelsFor(0), nullptr);
  EXPECT_EQ(simd::kernelsFor(3), nullptr);  // not a single target bit
}

// ---------------------------------------------------------------------------------------------
// render() and the Isa option

const Isa kAllIsas[] = {Isa::kAvx3Dl, Isa::kAvx3, Isa::kAvx2, Isa::kSse4,
                        Isa::kSsse3,  Isa::kScalar, Isa::kEmu128};

bool isAvailable(Isa isa) {
  const std::vector<Isa> a = availableIsas();
  return std::find(a.begin(), a.end(), isa) != a.end();
}

struct SmallFrame {
  std::vector<uint8_t> color;
  FramebufferView fb;
  explicit SmallFrame(int w = 32, int h = 24) : color(size_t(w) * h * 4, 0xA5) {
    fb.color = color.data();
    fb.width = w;
    fb.height = h;
    fb.row_stride = size_t(w) * 4;
  }
};

TEST(RenderIsa, NamesRoundTrip) {
  for (Isa isa : kAllIsas) {
    Isa parsed = Isa::kBest;
    ASSERT_TRUE(parseIsa(isaName(isa), &parsed)) << isaName(isa);
    EXPECT_EQ(parsed, isa) << isaName(isa);
  }
  Isa parsed = Isa::kAvx2;
  EXPECT_TRUE(parseIsa("best", &parsed));
  EXPECT_EQ(parsed, Isa::kBest);
  EXPECT_FALSE(parseIsa("avx512", &parsed));
  EXPECT_FALSE(parseIsa("", &parsed));
  EXPECT_FALSE(parseIsa("AVX2", &parsed));
}

TEST(RenderIsa, AvailableIsasMatchTargets) {
  const std::vector<Isa> isas = availableIsas();
  const std::vector<int64_t> targets = simd::availableTargets();
  ASSERT_EQ(isas.size(), targets.size());
  for (size_t i = 0; i < isas.size(); ++i) {
    EXPECT_NE(isas[i], Isa::kBest) << "availableIsas() lists kBest";
    std::string want = simd::targetName(targets[i]);
    for (char& c : want) c = char(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_EQ(std::string(isaName(isas[i])), want) << "availableIsas()[" << i << "]";
  }
}

// Every Isa this build or CPU lacks is refused, naming it and listing what is available;
// the framebuffer is left as it was (no other instruction set ran instead).
TEST(RenderIsa, UnavailableIsaIsAnError) {
  const Scene scene = makePeerSphere(8);
  const Camera cam = frameScene(scene);
  std::string available;
  for (Isa a : availableIsas()) available += std::string(available.empty() ? "" : ", ") + isaName(a);
  int refused = 0;
  for (Isa isa : kAllIsas) {
    if (isAvailable(isa)) continue;
    ++refused;
    SmallFrame f;
    RenderOptions o;
    o.path = RenderPath::kFast;
    o.isa = isa;
    RenderStats stats;
    stats.milliseconds = -1.0;
    const Status s = render(scene, cam, o, f.fb, &stats);
    ASSERT_FALSE(s.ok()) << isaName(isa) << " is not available, yet render() succeeded and ran "
                         << isaName(stats.isa);
    EXPECT_NE(s.error.find(isaName(isa)), std::string::npos) << "error does not name the ISA: " << s.error;
    for (Isa a : availableIsas())
      EXPECT_NE(s.error.find(isaName(a)), std::string::npos)
          << "error does not list available ISA " << isaName(a) << ": " << s.error;
    EXPECT_NE(s.error.find(available), std::string::npos)
        << "expected the list \"" << available << "\" in: " << s.error;
    EXPECT_EQ(stats.milliseconds, -1.0) << "stats written on failure";
    for (uint8_t b : f.color) ASSERT_EQ(b, 0xA5) << isaName(isa) << ": framebuffer written on failure";
  }
  if (refused == 0) GTEST_SKIP() << "every Isa value is available in this build on this CPU";
}

TEST(RenderIsa, RequestedIsaIsTheOneThatRan) {
  const Scene scene = makePeerSphere(8);
  const Camera cam = frameScene(scene);
  for (Isa isa : availableIsas()) {
    SmallFrame f;
    RenderOptions o;
    o.path = RenderPath::kFast;
    o.isa = isa;
    RenderStats stats;
    const Status s = render(scene, cam, o, f.fb, &stats);
    ASSERT_TRUE(s.ok()) << isaName(isa) << ": " << s.error;
    EXPECT_EQ(stats.path, RenderPath::kFast);
    EXPECT_EQ(stats.isa, isa) << "asked for " << isaName(isa) << ", ran " << isaName(stats.isa);
    EXPECT_GT(stats.triangles_drawn, 0u);
  }
  SmallFrame f;
  RenderOptions o;
  o.isa = Isa::kBest;
  RenderStats stats;
  ASSERT_TRUE(render(scene, cam, o, f.fb, &stats).ok());
  EXPECT_EQ(stats.path, RenderPath::kFast);
  EXPECT_EQ(stats.isa, availableIsas().front()) << "kBest ran " << isaName(stats.isa);
  o.path = RenderPath::kReference;
  ASSERT_TRUE(render(scene, cam, o, f.fb, &stats).ok());
  EXPECT_EQ(stats.path, RenderPath::kReference);
}

}  // namespace
}  // namespace tessera
