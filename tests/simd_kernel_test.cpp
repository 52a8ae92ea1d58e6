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
//   RenderIsa.*                           render() with each Isa value
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "tessera/render.h"
#include "tessera/scene.h"
#include "tessera/simd/detmath.h"
#include "tessera/simd/dispatch.h"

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

class Kernels : public ::testing::TestWithParam<int64_t> {
 protected:
  const simd::Kernels* k() const { return simd::kernelsFor(GetParam()); }
};

std::string targetTestName(const ::testing::TestParamInfo<int64_t>& info) {
  std::string s = simd::targetName(info.param);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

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
  EXPECT_NE(kernels->pow_array, nullptr);
  EXPECT_NE(kernels->log2_array, nullptr);
  EXPECT_NE(kernels->exp2_array, nullptr);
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
