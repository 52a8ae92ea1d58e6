// Texture sampling: the scalar twin (tessera/simd/texture.h) against hand-computed texels on
// tiny textures, the mip chain built by makeTexture, level-of-detail selection, and the
// renderer's use of both: perspective-correct uv on a tilted quad (against the analytic
// ray-plane intersection) and mip level selection from 2x2 quad derivatives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/render.h"
#include "tessera/scene.h"
#include "tessera/simd/color.h"
#include "tessera/simd/texture.h"

namespace tessera {
namespace {

using simd::MipMode;
using simd::SamplerState;
using simd::Texel16;
using SWrap = simd::Wrap;

const SWrap kWraps[] = {SWrap::kRepeat, SWrap::kClampToEdge, SWrap::kMirroredRepeat};
const char* wrapName(SWrap w) {
  return w == SWrap::kRepeat ? "repeat" : w == SWrap::kClampToEdge ? "clamp" : "mirror";
}

// A texture view over levels this object owns (not copyable: the view points into it).
class OwnedTexture {
 public:
  OwnedTexture(std::vector<std::pair<int, int>> sizes, std::vector<std::vector<uint8_t>> pixels,
               SamplerState sampler)
      : pixels_(std::move(pixels)) {
    for (size_t i = 0; i < sizes.size(); ++i) {
      pixels_[i] = blocked(pixels_[i], sizes[i].first, sizes[i].second);
      levels_.push_back({pixels_[i].data(), sizes[i].first, sizes[i].second});
    }
    view_.levels = levels_.data();
    view_.level_count = int32_t(levels_.size());
    view_.rgb_lut = simd::linearDecodeTable();
    view_.alpha_lut = simd::linearDecodeTable();
    view_.sampler = sampler;
  }
  OwnedTexture(const OwnedTexture&) = delete;
  // A row-major w x h image in the samplers' layout (simd::texelIndex), padding zero.
  static std::vector<uint8_t> blocked(const std::vector<uint8_t>& rows, int w, int h) {
    std::vector<uint8_t> b(simd::paddedTexels(w, h) * 4, 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        std::memcpy(&b[4 * simd::texelIndex(w, x, y)], &rows[(size_t(y) * w + x) * 4], 4);
    return b;
  }
  OwnedTexture& operator=(const OwnedTexture&) = delete;
  simd::TextureView& view() { return view_; }
  const simd::TexLevel& level(int i) const { return levels_[i]; }

 private:
  std::vector<std::vector<uint8_t>> pixels_;
  std::vector<simd::TexLevel> levels_;
  simd::TextureView view_{};
};

// Texel (x, y) of a w x h test image: every channel identifies it.
uint8_t idR(int x, int y, int w) { return uint8_t(16 * (y * w + x) + 3); }
std::vector<uint8_t> idImage(int w, int h) {
  std::vector<uint8_t> p(size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* t = &p[(size_t(y) * w + x) * 4];
      t[0] = idR(x, y, w);
      t[1] = uint8_t(40 * x);
      t[2] = uint8_t(40 * y);
      t[3] = uint8_t(255 - (y * w + x));
    }
  return p;
}

SamplerState sampler(SWrap s, SWrap t, bool mag_linear = false, bool min_linear = false,
                     MipMode mip = MipMode::kNone) {
  SamplerState st;
  st.wrap_s = s;
  st.wrap_t = t;
  st.mag_linear = mag_linear;
  st.min_linear = min_linear;
  st.mip = mip;
  return st;
}

// Which texel of an idImage a 16-bit result is (-1 when it is none).
std::pair<int, int> texelOf(const Texel16& r, int w, int h) {
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (r.c[0] == idR(x, y, w) * 257u && r.c[1] == 40u * x * 257u && r.c[2] == 40u * y * 257u &&
          r.c[3] == uint32_t(255 - (y * w + x)) * 257u)
        return {x, y};
  return {-1, -1};
}

// ---------------------------------------------------------------------------------------------
// Addressing

TEST(Addressing, WrapIndexAgainstModuloModel) {
  // Domains: a reduced REPEAT coordinate is in [0, 1], so indices are in [-1, n] (bilinear's
  // x0 - 1 .. x0 + 1); MIRRORED_REPEAT's [0, 2) gives [-1, 2n]; CLAMP_TO_EDGE takes anything.
  for (int n : {1, 2, 3, 4, 7}) {
    for (int i = -3 * n - 3; i <= 3 * n + 3; ++i) {
      const int rep = ((i % n) + n) % n;
      const int clamp = std::clamp(i, 0, n - 1);
      const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
      const int mir = m < n ? m : 2 * n - 1 - m;
      if (i >= -1 && i <= n) {
        EXPECT_EQ(simd::wrapIndex(i, n, SWrap::kRepeat), rep) << "n " << n << " i " << i;
      }
      EXPECT_EQ(simd::wrapIndex(i, n, SWrap::kClampToEdge), clamp) << "n " << n << " i " << i;
      if (i >= -1 && i <= 2 * n) {
        EXPECT_EQ(simd::wrapIndex(i, n, SWrap::kMirroredRepeat), mir) << "n " << n << " i " << i;
      }
    }
  }
  // The extremes of the reduced coordinates really stay in those domains.
  for (int n : {1, 3, 256}) {
    const float just_below_zero = -1e-10f;  // reduces to 1.0f under REPEAT
    EXPECT_EQ(simd::reduceCoord(just_below_zero, SWrap::kRepeat), 1.0f);
    EXPECT_LE(simd::fixedCoord(simd::reduceCoord(just_below_zero, SWrap::kRepeat), n) >> 8, n);
    EXPECT_LE(simd::fixedCoord(simd::reduceCoord(-1e-10f, SWrap::kMirroredRepeat), n) >> 8, 2 * n);
  }
  EXPECT_EQ(simd::wrapIndex(-1, 3, SWrap::kMirroredRepeat), 0);  // mirror across the edge
  EXPECT_EQ(simd::wrapIndex(3, 3, SWrap::kMirroredRepeat), 2);
  EXPECT_EQ(simd::wrapIndex(100, 3, SWrap::kClampToEdge), 2);
}

TEST(Addressing, ReduceCoord) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case { float u; SWrap w; float want; };
  const Case cases[] = {
      {0.25f, SWrap::kRepeat, 0.25f},   {1.25f, SWrap::kRepeat, 0.25f},
      {-0.25f, SWrap::kRepeat, 0.75f},  {-3.0f, SWrap::kRepeat, 0.0f},
      {1.0f, SWrap::kRepeat, 0.0f},     {1e7f, SWrap::kRepeat, 0.0f},
      {-1e7f, SWrap::kRepeat, 0.0f},    {nan, SWrap::kRepeat, 0.0f},
      {inf, SWrap::kRepeat, 0.0f},      {-inf, SWrap::kRepeat, 0.0f},
      {1.25f, SWrap::kMirroredRepeat, 1.25f},  {-0.25f, SWrap::kMirroredRepeat, 1.75f},
      {3.5f, SWrap::kMirroredRepeat, 1.5f},    {2.0f, SWrap::kMirroredRepeat, 0.0f},
      {1e7f + 1, SWrap::kMirroredRepeat, 1.0f}, {nan, SWrap::kMirroredRepeat, 0.0f},
      {0.5f, SWrap::kClampToEdge, 0.5f},  {1.5f, SWrap::kClampToEdge, 1.5f},
      {3.0f, SWrap::kClampToEdge, 2.0f},  {-3.0f, SWrap::kClampToEdge, -1.0f},
      {1e30f, SWrap::kClampToEdge, 2.0f}, {nan, SWrap::kClampToEdge, -1.0f},
  };
  for (const Case& c : cases)
    EXPECT_EQ(simd::reduceCoord(c.u, c.w), c.want) << "u " << c.u << " " << wrapName(c.w);
  // Reduction is exact for REPEAT: u - floor(u) on a sweep of binary fractions.
  for (int k = -4096; k <= 4096; ++k) {
    const float u = float(k) / 64.0f;
    EXPECT_EQ(simd::reduceCoord(u, SWrap::kRepeat), u - std::floor(u));
  }
}

TEST(Addressing, NearestOnTinyTextures) {
  struct Case { int w, h; float u, v; SWrap ws, wt; int x, y; };
  const Case cases[] = {
      // 2x2, repeat
      {2, 2, 0.25f, 0.25f, SWrap::kRepeat, SWrap::kRepeat, 0, 0},
      {2, 2, 0.75f, 0.25f, SWrap::kRepeat, SWrap::kRepeat, 1, 0},
      {2, 2, 0.5f, 0.5f, SWrap::kRepeat, SWrap::kRepeat, 1, 1},   // a boundary belongs up
      {2, 2, 1.25f, -0.25f, SWrap::kRepeat, SWrap::kRepeat, 0, 1},
      {2, 2, -0.75f, 2.75f, SWrap::kRepeat, SWrap::kRepeat, 0, 1},
      {2, 2, 1.0f, 0.0f, SWrap::kRepeat, SWrap::kRepeat, 0, 0},
      {2, 2, 1e7f, -1e7f, SWrap::kRepeat, SWrap::kRepeat, 0, 0},
      // 2x2, clamp
      {2, 2, 1.5f, -0.5f, SWrap::kClampToEdge, SWrap::kClampToEdge, 1, 0},
      {2, 2, 1.0f, 0.99f, SWrap::kClampToEdge, SWrap::kClampToEdge, 1, 1},
      {2, 2, 1e7f, -1e7f, SWrap::kClampToEdge, SWrap::kClampToEdge, 1, 0},
      // 2x2, mirrored: mirror(u) = 1 - |(u mod 2) - 1|
      {2, 2, 1.25f, -0.25f, SWrap::kMirroredRepeat, SWrap::kMirroredRepeat, 1, 0},
      {2, 2, 1.75f, 2.25f, SWrap::kMirroredRepeat, SWrap::kMirroredRepeat, 0, 0},
      {2, 2, 1.0f, 3.0f, SWrap::kMirroredRepeat, SWrap::kMirroredRepeat, 1, 1},  // mirror(odd) = 1
      {2, 2, 1e7f, 1e7f + 1, SWrap::kMirroredRepeat, SWrap::kMirroredRepeat, 0, 1},
      // 3x1
      {3, 1, 0.5f, 0.5f, SWrap::kRepeat, SWrap::kRepeat, 1, 0},
      {3, 1, 0.33f, 0.5f, SWrap::kRepeat, SWrap::kRepeat, 0, 0},
      {3, 1, 0.34f, 0.5f, SWrap::kRepeat, SWrap::kRepeat, 1, 0},
      {3, 1, -0.1f, 0.5f, SWrap::kRepeat, SWrap::kRepeat, 2, 0},
      {3, 1, 1.1f, 0.5f, SWrap::kMirroredRepeat, SWrap::kRepeat, 2, 0},
      {3, 1, -0.5f, 0.5f, SWrap::kMirroredRepeat, SWrap::kRepeat, 1, 0},
      {3, 1, -5.0f, 7.0f, SWrap::kClampToEdge, SWrap::kClampToEdge, 0, 0},
      {3, 1, 5.0f, -7.0f, SWrap::kClampToEdge, SWrap::kMirroredRepeat, 2, 0},
      // 4x4
      {4, 4, 0.125f, 0.875f, SWrap::kRepeat, SWrap::kRepeat, 0, 3},
      {4, 4, 0.625f, 0.375f, SWrap::kRepeat, SWrap::kRepeat, 2, 1},
      {4, 4, -0.125f, 1.125f, SWrap::kRepeat, SWrap::kMirroredRepeat, 3, 3},
      {4, 4, 1.3f, -0.3f, SWrap::kMirroredRepeat, SWrap::kClampToEdge, 2, 0},
  };
  for (const Case& c : cases) {
    OwnedTexture t({{c.w, c.h}}, {idImage(c.w, c.h)}, sampler(c.ws, c.wt));
    const Texel16 r = simd::sampleTexture(t.view(), c.u, c.v, 0);
    EXPECT_EQ(texelOf(r, c.w, c.h), std::make_pair(c.x, c.y))
        << c.w << "x" << c.h << " uv (" << c.u << ", " << c.v << ") " << wrapName(c.ws) << "/" << wrapName(c.wt);
    // sampleNearest on the reduced coordinates is the same fetch.
    const Texel16 n = simd::sampleNearest(t.view(), t.level(0), simd::reduceCoord(c.u, c.ws),
                                          simd::reduceCoord(c.v, c.wt));
    EXPECT_EQ(texelOf(n, c.w, c.h), std::make_pair(c.x, c.y));
  }
}

TEST(Addressing, NonFiniteCoordinatesAreDefined) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float bad[] = {nan, inf, -inf, 3e38f, -3e38f};
  for (SWrap w : kWraps)
    for (bool linear : {false, true})
      for (float u : bad)
        for (float v : {nan, 0.3f, -inf}) {
          OwnedTexture t({{3, 2}}, {idImage(3, 2)}, sampler(w, w, linear, linear));
          const Texel16 a = simd::sampleTexture(t.view(), u, v, 0);
          const Texel16 b = simd::sampleTexture(t.view(), u, v, 0);
          for (int c = 0; c < 4; ++c) {
            EXPECT_EQ(a.c[c], b.c[c]);
            EXPECT_LE(a.c[c], 65535u);
          }
          if (!linear) {
            EXPECT_NE(texelOf(a, 3, 2).first, -1) << "a real texel";
          }
        }
}

// ---------------------------------------------------------------------------------------------
// Filtering

// A continuous model of bilinear filtering: s = u * n - 0.5, texels floor(s) and floor(s) + 1
// (wrapped) with weights 1 - frac(s) and frac(s); quarter weights are exact in 8 bits.
double bilinearModel(const std::vector<uint8_t>& img, int w, int h, double u, double v, SWrap ws,
                     SWrap wt, int channel) {
  auto wrap = [](int i, int n, SWrap mode) {
    if (mode == SWrap::kClampToEdge) return std::clamp(i, 0, n - 1);
    if (mode == SWrap::kRepeat) return ((i % n) + n) % n;
    const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
  };
  const double s = u * w - 0.5, t = v * h - 0.5;
  const int x0 = int(std::floor(s)), y0 = int(std::floor(t));
  const double fx = s - x0, fy = t - y0;
  double sum = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int x = wrap(x0 + i, w, ws), y = wrap(y0 + j, h, wt);
      const double weight = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
      sum += weight * img[(size_t(y) * w + x) * 4 + channel] * 257.0;
    }
  return sum;
}

TEST(Filtering, BilinearWeightsExactAtQuarterPositions) {
  // 2x2 with R = {0, 200; 40, 255}: every quarter position (and its wrap) in every mode.
  std::vector<uint8_t> img = idImage(2, 2);
  const uint8_t r[4] = {0, 200, 40, 255};
  for (int i = 0; i < 4; ++i) img[i * 4] = r[i];
  const float quarters[] = {-0.125f, 0.0f, 0.125f, 0.25f, 0.375f, 0.5f, 0.625f, 0.75f, 0.875f, 1.0f, 1.125f};
  for (SWrap ws : kWraps)
    for (SWrap wt : kWraps) {
      OwnedTexture t({{2, 2}}, {img}, sampler(ws, wt, true, true));
      for (float u : quarters)
        for (float v : quarters) {
          const Texel16 got = simd::sampleTexture(t.view(), u, v, 0);
          // Reduce like the sampler does (exact), then model the filter on that coordinate.
          const double us = simd::reduceCoord(u, ws), vs = simd::reduceCoord(v, wt);
          for (int c = 0; c < 4; ++c)
            EXPECT_EQ(double(got.c[c]), std::floor(bilinearModel(img, 2, 2, us, vs, ws, wt, c) + 0.5))
                << "uv (" << u << ", " << v << ") " << wrapName(ws) << "/" << wrapName(wt) << " channel " << c;
        }
    }
  // Hand-computed: halfway between texels 0 and 1 of row 0: (0 + 200*257) / 2 = 25700.
  OwnedTexture t({{2, 2}}, {img}, sampler(SWrap::kClampToEdge, SWrap::kClampToEdge, true, true));
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.25f, 0).c[0], 25700u);
  // A quarter of the way: 0.75 * 0 + 0.25 * 51400 = 12850.
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.375f, 0.25f, 0).c[0], 12850u);
  // The centre: (0 + 51400 + 10280 + 65535) / 4 = 31803.75 -> 31804.
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.5f, 0).c[0], 31804u);
  // On a texel centre: that texel exactly.
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.75f, 0.75f, 0).c[0], 65535u);
}

TEST(Filtering, BilinearAgainstModelOnRandomCoordinates) {
  // Arbitrary positions: the 8-bit weights are within 1/256 of exact, so within 1/256 of the
  // largest texel difference (plus rounding).
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int size : {3, 4}) {
    const std::vector<uint8_t> img = idImage(size, size);
    for (SWrap w : kWraps) {
      OwnedTexture t({{size, size}}, {img}, sampler(w, w, true, true));
      for (int i = 0; i < 2000; ++i) {
        const float uu = u(rng), vv = u(rng);
        const Texel16 got = simd::sampleTexture(t.view(), uu, vv, 0);
        const double us = simd::reduceCoord(uu, w), vs = simd::reduceCoord(vv, w);
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(got.c[c], bilinearModel(img, size, size, us, vs, w, w, c), 2.0 * 65535.0 / 256.0 + 1.0)
              << size << " " << wrapName(w) << " uv " << uu << "," << vv;
      }
    }
  }
}

// Levels with a constant value each: level k has R = value[k].
OwnedTexture* constantLevels(std::vector<std::pair<int, int>> sizes, std::vector<uint8_t> values, SamplerState s) {
  std::vector<std::vector<uint8_t>> px;
  for (size_t k = 0; k < sizes.size(); ++k)
    px.push_back(std::vector<uint8_t>(size_t(sizes[k].first) * sizes[k].second * 4, values[k]));
  return new OwnedTexture(sizes, px, s);
}

TEST(Filtering, TrilinearBlendWeight) {
  std::unique_ptr<OwnedTexture> t(constantLevels({{2, 2}, {1, 1}}, {200, 100},
                                                 sampler(SWrap::kRepeat, SWrap::kRepeat, true, true, MipMode::kLinear)));
  const double a = 200 * 257.0, b = 100 * 257.0;
  for (int f = 0; f < 256; ++f) {
    const uint32_t got = simd::sampleTexture(t->view(), 0.3f, 0.6f, f).c[0];
    // lod8 <= 0 magnifies from level 0; otherwise blend with weight f / 256, rounded.
    const double want = f == 0 ? a : std::floor(a + (b - a) * f / 256.0 + 0.5);
    EXPECT_EQ(got, want) << "lod8 " << f;
  }
  EXPECT_EQ(simd::sampleTexture(t->view(), 0.3f, 0.6f, 128).c[0], 150u * 257u);  // halfway
  EXPECT_EQ(simd::sampleTexture(t->view(), 0.3f, 0.6f, 64).c[0], 175u * 257u);
  EXPECT_EQ(simd::sampleTexture(t->view(), 0.3f, 0.6f, 256).c[0], 100u * 257u);   // the last level
  EXPECT_EQ(simd::sampleTexture(t->view(), 0.3f, 0.6f, 5000).c[0], 100u * 257u);
  EXPECT_EQ(simd::sampleTexture(t->view(), 0.3f, 0.6f, -700).c[0], 200u * 257u);
}

TEST(Filtering, MipNearestLevelSelection) {
  std::unique_ptr<OwnedTexture> t(constantLevels({{4, 4}, {2, 2}, {1, 1}}, {10, 20, 30},
                                                 sampler(SWrap::kRepeat, SWrap::kRepeat, false, false, MipMode::kNearest)));
  auto level = [&](int lod8) { return simd::sampleTexture(t->view(), 0.4f, 0.7f, lod8).c[0] / 257 / 10 - 1; };
  EXPECT_EQ(level(-1000), 0);
  EXPECT_EQ(level(0), 0);
  EXPECT_EQ(level(1), 0);
  EXPECT_EQ(level(128), 0);  // lambda 0.5: ties go to the finer level
  EXPECT_EQ(level(129), 1);
  EXPECT_EQ(level(256), 1);
  EXPECT_EQ(level(384), 1);
  EXPECT_EQ(level(385), 2);
  EXPECT_EQ(level(100000), 2);  // clamped to the last level
  // MipMode::kNone: level 0 whatever the lod.
  t->view().sampler.mip = MipMode::kNone;
  EXPECT_EQ(level(1000), 0);
}

TEST(Filtering, MagnificationAndMinificationFilters) {
  // Halfway between texels 0 and 1: bilinear gives the mean, nearest texel 1.
  std::vector<uint8_t> img = idImage(2, 1);
  OwnedTexture t({{2, 1}}, {img}, sampler(SWrap::kClampToEdge, SWrap::kClampToEdge, true, false));
  const uint32_t r0 = idR(0, 0, 2) * 257u, r1 = idR(1, 0, 2) * 257u;
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.5f, 0).c[0], (r0 + r1 + 1) / 2);  // mag: linear
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.5f, 10).c[0], r1);                // min: nearest
  t.view().sampler = sampler(SWrap::kClampToEdge, SWrap::kClampToEdge, false, true);
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.5f, 0).c[0], r1);
  EXPECT_EQ(simd::sampleTexture(t.view(), 0.5f, 0.5f, 10).c[0], (r0 + r1 + 1) / 2);
}

TEST(Filtering, SrgbLutDecodesBeforeWeighting) {
  // Bilinear halfway between sRGB 0 and 255 averages in linear light: 65535 / 2.
  std::vector<uint8_t> img = {0, 0, 0, 0, 255, 255, 255, 255};
  OwnedTexture t({{2, 1}}, {img}, sampler(SWrap::kClampToEdge, SWrap::kClampToEdge, true, true));
  t.view().rgb_lut = simd::srgbDecodeTable();
  const Texel16 r = simd::sampleTexture(t.view(), 0.5f, 0.5f, 0);
  EXPECT_EQ(r.c[0], 32768u);  // (65535 * 128 * 256 + 32768) >> 16
  EXPECT_EQ(r.c[3], 32768u);  // alpha through the linear table, same weights
  // A mid-grey texel decodes to its linear value.
  std::vector<uint8_t> grey = {128, 128, 128, 255};
  OwnedTexture g({{1, 1}}, {grey}, sampler(SWrap::kRepeat, SWrap::kRepeat));
  g.view().rgb_lut = simd::srgbDecodeTable();
  EXPECT_EQ(simd::sampleTexture(g.view(), 0.5f, 0.5f, 0).c[0], simd::srgbDecodeTable()[128]);
}

// ---------------------------------------------------------------------------------------------
// Level of detail

TEST(Lod, KnownDerivatives) {
  const float t = 1.0f / 256.0f;  // one texel of a 256-wide level
  EXPECT_EQ(simd::lodFixed8(t, 0, 0, t, 256, 256), 0);
  EXPECT_EQ(simd::lodFixed8(2 * t, 0, 0, 2 * t, 256, 256), 256);
  EXPECT_EQ(simd::lodFixed8(4 * t, 0, 0, 4 * t, 256, 256), 512);
  EXPECT_EQ(simd::lodFixed8(-4 * t, 0, 0, -4 * t, 256, 256), 512);  // sign does not matter
  EXPECT_EQ(simd::lodFixed8(t / 2, 0, 0, t / 2, 256, 256), -256);   // magnification
  // Anisotropic: the longer axis decides, whichever it is.
  EXPECT_EQ(simd::lodFixed8(4 * t, 0, 0, t, 256, 256), 512);
  EXPECT_EQ(simd::lodFixed8(t, 0, 0, 8 * t, 256, 256), 768);
  EXPECT_EQ(simd::lodFixed8(0, 8 * t, t, 0, 256, 256), 768);  // v changing along x
  // Both components of one axis: |(3, 4)| = 5 texels -> trunc(256 * log2 5) = 594.
  EXPECT_EQ(simd::lodFixed8(3 * t, 4 * t, 0, 0, 256, 256), int(256 * std::log2(5.0)));
  // Non-square levels count texels per axis: 1/512 of u on a 512-wide texture is one texel.
  EXPECT_EQ(simd::lodFixed8(1.0f / 512, 0, 0, 1.0f / 128, 512, 128), 0);
  EXPECT_EQ(simd::lodFixed8(1.0f / 512, 0, 0, 4.0f / 128, 512, 128), 512);
  // Degenerate inputs are clamped to lambda in [-17.5, 17.5], deterministically.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(simd::lodFixed8(0, 0, 0, 0, 256, 256), -4480);
  EXPECT_EQ(simd::lodFixed8(nan, nan, nan, nan, 256, 256), -4480);
  EXPECT_EQ(simd::lodFixed8(inf, 0, 0, 0, 256, 256), 4480);
  EXPECT_EQ(simd::lodFixed8(1e30f, 1e30f, 0, 0, 256, 256), 4480);
  const int32_t mixed = simd::lodFixed8(nan, 0, t, 0, 256, 256);
  EXPECT_GE(mixed, -4480);
  EXPECT_LE(mixed, 4480);
  EXPECT_EQ(mixed, simd::lodFixed8(nan, 0, t, 0, 256, 256));
}

// The SIMD kernel's LOD relies on it: wherever every lane magnifies (rho^2 <= 1) it takes 0 for
// the LOD, which only holds if no such rho^2 gives a positive one. Every float from the
// clamp's low end 2^-35 to 1.
TEST(Lod, MagnificationIsNeverPositive) {
  const uint32_t first = simd::floatToBits(2.9103830e-11f), last = simd::floatToBits(1.0f);
  ASSERT_EQ(simd::bitsToFloat(first), std::exp2(-35.0f));
  uint32_t positive = 0, example = 0;
  for (uint32_t b = first; b <= last; ++b)
    if (simd::lodOfRho2(simd::bitsToFloat(b)) > 0) positive++, example = b;
  EXPECT_EQ(positive, 0u) << "e.g. rho2 = " << simd::bitsToFloat(example);
  EXPECT_EQ(simd::lodOfRho2(1.0f), 0);
  EXPECT_GT(simd::lodOfRho2(std::nextafter(1.0f, 2.0f) * 1.01f), 0);  // just above: minification
}

TEST(Lod, AgainstDoubleOnRandomDerivatives) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> e(-8.0, 8.0), s(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double scale = std::exp2(e(rng)) / 256.0;
    const float d[4] = {float(scale * s(rng)), float(scale * s(rng)), float(scale * s(rng)), float(scale * s(rng))};
    const double lx = std::hypot(d[0] * 256.0, d[1] * 256.0), ly = std::hypot(d[2] * 256.0, d[3] * 256.0);
    const double rho2 = std::clamp(std::max(lx * lx, ly * ly), std::exp2(-35.0), std::exp2(35.0));
    const double lambda = 0.5 * std::log2(rho2);
    const int32_t got = simd::lodFixed8(d[0], d[1], d[2], d[3], 256, 256);
    ASSERT_LE(std::abs(got - std::trunc(lambda * 256.0)), 1.0) << "lambda " << lambda;
  }
}

// ---------------------------------------------------------------------------------------------
// The mip chain

std::vector<std::pair<int, int>> chainSizes(const Texture& t) {
  std::vector<std::pair<int, int>> s;
  for (const MipLevel& l : t.levels) s.push_back({l.width, l.height});
  return s;
}

Texture make(const std::vector<uint8_t>& px, int w, int h, bool srgb, bool linear_light) {
  Texture t;
  const Status s = makeTexture(px.data(), w, h, srgb, linear_light, "test", &t);
  EXPECT_TRUE(s.ok()) << s.error;
  return t;
}

TEST(MipChain, SizesDownToOneByOne) {
  using Sizes = std::vector<std::pair<int, int>>;
  auto sizes = [](int w, int h) { return chainSizes(make(std::vector<uint8_t>(size_t(w) * h * 4, 9), w, h, false, false)); };
  EXPECT_EQ(sizes(211, 211), (Sizes{{211, 211}, {105, 105}, {52, 52}, {26, 26}, {13, 13}, {6, 6}, {3, 3}, {1, 1}}));
  EXPECT_EQ(sizes(1024, 256), (Sizes{{1024, 256}, {512, 128}, {256, 64}, {128, 32}, {64, 16}, {32, 8}, {16, 4},
                                     {8, 2}, {4, 1}, {2, 1}, {1, 1}}));
  EXPECT_EQ(sizes(1, 1), (Sizes{{1, 1}}));
  EXPECT_EQ(sizes(5, 1), (Sizes{{5, 1}, {2, 1}, {1, 1}}));
  EXPECT_EQ(sizes(1, 7), (Sizes{{1, 7}, {1, 3}, {1, 1}}));
  const Texture t = make(std::vector<uint8_t>(37 * 19 * 4, 1), 37, 19, true, true);
  // Stored in whole 4x4 blocks: sizes padded up to multiples of 4.
  for (const MipLevel& l : t.levels)
    EXPECT_EQ(l.rgba.size(), size_t((l.width + 3) / 4 * 4) * size_t((l.height + 3) / 4 * 4) * 4);
  EXPECT_TRUE(t.mips_in_linear_light);
  EXPECT_FALSE(make(std::vector<uint8_t>(4, 1), 1, 1, false, true).mips_in_linear_light);
  EXPECT_FALSE(make(std::vector<uint8_t>(4, 1), 1, 1, true, false).mips_in_linear_light);
}

TEST(MipChain, TexelsAreStoredInPaddedBlocks) {
  // 6x5, texel (x, y) = (x, y, x + 10 y, 255): 4x4 blocks, row by row inside a block.
  std::vector<uint8_t> px(6 * 5 * 4);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) {
      uint8_t* p = &px[size_t(y * 6 + x) * 4];
      p[0] = uint8_t(x), p[1] = uint8_t(y), p[2] = uint8_t(x + 10 * y), p[3] = 255;
    }
  const Texture t = make(px, 6, 5, false, false);
  const MipLevel& l = t.levels[0];
  ASSERT_EQ(l.rgba.size(), size_t(8 * 8 * 4));
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) ASSERT_EQ(std::memcmp(l.texel(x, y), &px[size_t(y * 6 + x) * 4], 4), 0) << x << "," << y;
  EXPECT_EQ(l.texel(1, 0), l.rgba.data() + 4);        // next in the block's row
  EXPECT_EQ(l.texel(0, 1), l.rgba.data() + 16);       // the block's next row
  EXPECT_EQ(l.texel(4, 0), l.rgba.data() + 64);       // the next block
  EXPECT_EQ(l.texel(0, 4), l.rgba.data() + 2 * 64);   // the next row of blocks
  // Padding: copies of the nearest edge texel.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      if (x >= 6 || y >= 5) {
        ASSERT_EQ(std::memcmp(l.texel(x, y), l.texel(std::min(x, 5), std::min(y, 4)), 4), 0) << x << "," << y;
      }
}

TEST(MipChain, ConstantImagesStayConstant) {
  const uint8_t c[4] = {37, 180, 220, 128};
  std::vector<uint8_t> px(211 * 211 * 4);
  for (size_t i = 0; i < px.size(); ++i) px[i] = c[i % 4];
  for (bool linear_light : {false, true}) {
    const Texture t = make(px, 211, 211, true, linear_light);
    for (size_t k = 0; k < t.levels.size(); ++k)
      for (size_t i = 0; i < t.levels[k].rgba.size(); ++i)
        ASSERT_EQ(t.levels[k].rgba[i], c[i % 4]) << "level " << k << " linear light " << linear_light;
  }
  // Every grey value survives averaging in linear light (decode, average, encode).
  for (int g = 0; g < 256; ++g) {
    const std::vector<uint8_t> grey(3 * 3 * 4, uint8_t(g));
    const Texture t = make(grey, 3, 3, true, true);
    EXPECT_EQ(t.levels[1].rgba[0], g);
  }
}

TEST(MipChain, BoxFilterOfKnownPatterns) {
  // 4x4 raw: each 2x2 block has an integer mean; then the 1x1 level is their mean.
  const uint8_t r[16] = {10, 20, 0, 255,   //
                         30, 40, 255, 0,   //
                         7, 7, 100, 200,   //
                         7, 7, 60, 40};
  std::vector<uint8_t> px(16 * 4);
  for (int i = 0; i < 16; ++i) {
    px[i * 4] = r[i];
    px[i * 4 + 1] = uint8_t(255 - r[i]);
    px[i * 4 + 2] = 77;
    px[i * 4 + 3] = r[i];
  }
  for (bool srgb : {false, true}) {
    const Texture t = make(px, 4, 4, srgb, false);  // raw averaging either way
    ASSERT_EQ(t.levels.size(), 3u);
    // Block means: 25, 127.5 (pairs 128, 128 -> 128, the GL/llvmpipe pairwise rounding), 7, 100.
    const uint8_t want[4] = {25, 128, 7, 100};
    for (int i = 0; i < 4; ++i) {
      const uint8_t* l1 = t.levels[1].texel(i % 2, i / 2);
      EXPECT_EQ(l1[0], want[i]) << i;
      EXPECT_EQ(l1[1], 255 - want[i] + (i == 1 ? 1 : 0)) << i;  // 127.5 rounds up too
      EXPECT_EQ(l1[2], 77);
      EXPECT_EQ(l1[3], want[i]);
    }
    // Mean 65, but pairwise: (25 + 128 + 1) >> 1 = 77, (7 + 100 + 1) >> 1 = 54, (77 + 54 + 1) >> 1.
    EXPECT_EQ(t.levels[2].rgba[0], 66);
  }
  // Odd sizes fold the last row/column in: 5x1 -> (10+20)/2, (30+60+90)/3 -> (15+60)/2.
  const uint8_t five[5] = {10, 20, 30, 60, 90};
  std::vector<uint8_t> row(5 * 4);
  for (int i = 0; i < 5; ++i) row[i * 4] = row[i * 4 + 1] = row[i * 4 + 2] = row[i * 4 + 3] = five[i];
  const Texture f = make(row, 5, 1, false, false);
  EXPECT_EQ(f.levels[1].texel(0, 0)[0], 15);
  EXPECT_EQ(f.levels[1].texel(1, 0)[0], 60);
  EXPECT_EQ(f.levels[2].rgba[0], 38);  // 37.5 rounds up
  // 3x3 -> 1x1 averages all nine.
  std::vector<uint8_t> nine(9 * 4);
  for (int i = 0; i < 9; ++i) nine[i * 4] = nine[i * 4 + 3] = uint8_t(10 * i);
  EXPECT_EQ(make(nine, 3, 3, false, false).levels[1].rgba[0], 40);
  // Random 2x2 blocks: the pairwise rounding stays within one unit of the exact box mean.
  std::mt19937 rng(1);
  for (int i = 0; i < 2000; ++i) {
    std::vector<uint8_t> b(16);
    for (uint8_t& v : b) v = uint8_t(rng());
    const Texture t = make(b, 2, 2, false, false);
    for (int c = 0; c < 4; ++c) {
      const double mean = (b[c] + b[4 + c] + b[8 + c] + b[12 + c]) / 4.0;
      ASSERT_LE(std::abs(t.levels[1].rgba[c] - mean), 1.0);
    }
  }
}

TEST(MipChain, LinearLightAveragingOfAStripe) {
  // Columns alternating 0 / 255: the mean in linear light is 0.5, sRGB-encoded ~188; averaging
  // the bytes gives 128. Alpha is always averaged as bytes.
  std::vector<uint8_t> px(8 * 8 * 4);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 4; ++c) px[(y * 8 + x) * 4 + c] = (x & 1) ? 255 : 0;
  const Texture lin = make(px, 8, 8, true, true);
  const Texture raw = make(px, 8, 8, true, false);
  const Texture unorm = make(px, 8, 8, false, true);  // not sRGB: linear-light flag ignored
  const double encoded_half = 255.0 * (1.055 * std::pow(0.5, 1 / 2.4) - 0.055);  // 187.5
  for (size_t k = 1; k < lin.levels.size(); ++k)
    for (size_t i = 0; i < lin.levels[k].rgba.size(); ++i) {
      if (i % 4 == 3) {
        EXPECT_EQ(lin.levels[k].rgba[i], 128);
      } else {
        EXPECT_NEAR(lin.levels[k].rgba[i], encoded_half, 1.0) << "level " << k;
      }
      EXPECT_EQ(raw.levels[k].rgba[i], 128);
      EXPECT_EQ(unorm.levels[k].rgba[i], 128);
    }
}

TEST(MipChain, InvalidInputsAreErrors) {
  Texture t;
  std::vector<uint8_t> px(16, 0);
  EXPECT_FALSE(makeTexture(nullptr, 2, 2, true, true, "null", &t).ok());
  EXPECT_FALSE(makeTexture(px.data(), 0, 2, true, true, "zero", &t).ok());
  EXPECT_FALSE(makeTexture(px.data(), 2, -1, true, true, "negative", &t).ok());
  EXPECT_FALSE(makeTexture(px.data(), 32769, 1, true, true, "wide", &t).ok());
  EXPECT_FALSE(makeTexture(px.data(), 1, 32769, true, true, "tall", &t).ok());
  EXPECT_TRUE(makeTexture(px.data(), 2, 2, true, true, "ok", &t).ok());
  EXPECT_EQ(t.name, "ok");
}

// ---------------------------------------------------------------------------------------------
// Volume textures: storage, nearest and linear sampling against closed forms.

// A w x h x d volume whose texel (x, y, z) is (40 x + 1, 30 y + 2, 50 z + 3, 255), linear.
struct TestVolume {
  Texture texture;
  simd::TexLevel level{};
  simd::TextureView view{};
  TestVolume(int w, int h, int d) {
    std::vector<uint8_t> px;
    for (int z = 0; z < d; ++z)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) px.insert(px.end(), {uint8_t(40 * x + 1), uint8_t(30 * y + 2), uint8_t(50 * z + 3), 255});
    EXPECT_TRUE(makeVolumeTexture(px.data(), w, h, d, /*srgb=*/false, "volume", &texture).ok());
    level = {texture.levels[0].rgba.data(), w, h};
    view.levels = &level;
    view.level_count = 1;
    view.rgb_lut = view.alpha_lut = simd::linearDecodeTable();
    view.depth = d;
    view.slice_texels = int32_t(simd::paddedTexels(w, h));
  }
};

TEST(Texture1D, IsIndependentOfV) {
  // A 13x1 texture: every level one row high, and every sample the same bits whatever v,
  // under every wrap mode on t and every filter.
  std::mt19937 rng(7);
  std::vector<uint8_t> px(13 * 4);
  for (uint8_t& b : px) b = uint8_t(rng());
  Texture t;
  ASSERT_TRUE(makeTexture(px.data(), 13, 1, false, false, "ramp", &t).ok());
  ASSERT_EQ(t.levels.size(), 4u);  // 13, 6, 3, 1
  std::vector<simd::TexLevel> levels;
  for (const MipLevel& l : t.levels) {
    EXPECT_EQ(l.height, 1);
    levels.push_back({l.rgba.data(), l.width, l.height});
  }
  simd::TextureView view{};
  view.levels = levels.data();
  view.level_count = int32_t(levels.size());
  view.rgb_lut = view.alpha_lut = simd::linearDecodeTable();
  std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
  for (SWrap wrap : {SWrap::kRepeat, SWrap::kClampToEdge, SWrap::kMirroredRepeat})
    for (int filter = 0; filter < 4; ++filter) {
      view.sampler.wrap_t = wrap;
      view.sampler.mag_linear = filter & 1;
      view.sampler.min_linear = filter & 2;
      for (int i = 0; i < 200; ++i) {
        const float u = coord(rng);
        const int32_t lod8 = int32_t(rng() % 1200) - 300;
        const Texel16 a = simd::sampleTexture(view, u, 0.5f, lod8), b = simd::sampleTexture(view, u, coord(rng), lod8);
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "u " << u << " lod8 " << lod8;
      }
    }
}

TEST(Volume, StoresEverySliceAndSamplesItsTexels) {
  const int w = 3, h = 5, d = 4;
  TestVolume v(w, h, d);
  EXPECT_EQ(v.texture.depth, d);
  EXPECT_EQ(v.texture.levels.size(), 1u);  // no mip chain
  for (bool linear : {false, true}) {
    v.view.sampler.mag_linear = linear;
    for (int z = 0; z < d; ++z)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const uint8_t* t = v.texture.voxel(x, y, z);
          ASSERT_EQ(t[0], 40 * x + 1);
          ASSERT_EQ(t[1], 30 * y + 2);
          ASSERT_EQ(t[2], 50 * z + 3);
          // At its centre, nearest and linear (weights 0) both give the texel.
          const Texel16 s = simd::sampleVolume(v.view, (x + 0.5f) / w, (y + 0.5f) / h, (z + 0.5f) / d);
          for (int c = 0; c < 3; ++c) ASSERT_EQ(s.c[c], t[c] * 257u) << x << y << z << linear;
        }
  }
}

TEST(Volume, LinearBlendsTheTwoNearestSlices) {
  const int w = 2, h = 2, d = 4;
  TestVolume v(w, h, d);
  v.view.sampler.mag_linear = true;
  // r a quarter of a slice past slice 1's centre: 3/4 of slice 1, 1/4 of slice 2 (blue only:
  // s and t on texel centres). B of slice z is 50 z + 3.
  const float r = (1.5f + 0.25f) / d;
  const Texel16 s = simd::sampleVolume(v.view, 0.25f, 0.75f, r);
  const uint32_t b1 = 53 * 257, b2 = 103 * 257;
  EXPECT_EQ(s.c[2], (b1 * 192 + b2 * 64 + 128) >> 8);
  EXPECT_EQ(s.c[0], 1u * 257);
  EXPECT_EQ(s.c[1], 32u * 257);
  // r = 0: halfway between the last slice and the first (REPEAT), or the first (CLAMP).
  v.view.sampler.wrap_r = SWrap::kRepeat;
  EXPECT_EQ(simd::sampleVolume(v.view, 0.25f, 0.25f, 0.0f).c[2], (3u * 257 * 128 + 153u * 257 * 128 + 128) >> 8);
  v.view.sampler.wrap_r = SWrap::kClampToEdge;
  EXPECT_EQ(simd::sampleVolume(v.view, 0.25f, 0.25f, 0.0f).c[2], 3u * 257);
  // Nearest: the slice whose cell holds r; MIRRORED_REPEAT reflects past 1.
  v.view.sampler.mag_linear = false;
  v.view.sampler.wrap_r = SWrap::kMirroredRepeat;
  EXPECT_EQ(simd::sampleVolume(v.view, 0.25f, 0.25f, 0.3f).c[2], 53u * 257);
  EXPECT_EQ(simd::sampleVolume(v.view, 0.25f, 0.25f, 1.1f).c[2], 153u * 257);
}

TEST(Volume, InvalidInputsAreErrors) {
  Texture t;
  std::vector<uint8_t> px(2 * 2 * 2 * 4, 0);
  EXPECT_FALSE(makeVolumeTexture(nullptr, 2, 2, 2, true, "null", &t).ok());
  const Status one = makeVolumeTexture(px.data(), 2, 2, 1, true, "flat", &t);
  EXPECT_NE(one.error.find("depth of at least 2"), std::string::npos) << one.error;
  EXPECT_FALSE(makeVolumeTexture(px.data(), 2049, 2, 2, true, "wide", &t).ok());
  EXPECT_FALSE(makeVolumeTexture(px.data(), 2048, 2048, 2048, true, "huge", &t).ok());
  EXPECT_TRUE(makeVolumeTexture(px.data(), 2, 2, 2, true, "ok", &t).ok());
}

// ---------------------------------------------------------------------------------------------
// The renderer: perspective-correct uv, and mip selection from quad derivatives

struct RenderedFrame {
  int width, height;
  std::vector<uint8_t> rgba;
  const uint8_t* px(int x, int y) const { return &rgba[(size_t(y) * width + x) * 4]; }
};

// Unlit: ka = 1, ambient 1, no lights, linear colour, so a pixel is its texel's bytes.
RenderedFrame renderUnlit(const Scene& s, const Camera& cam, int w, int h, FilterOverride filter) {
  RenderedFrame f{w, h, std::vector<uint8_t>(size_t(w) * h * 4)};
  FramebufferView fb;
  fb.color = f.rgba.data();
  fb.width = w;
  fb.height = h;
  fb.row_stride = size_t(w) * 4;
  RenderOptions o;
  o.srgb = false;
  o.cull = CullMode::kNone;
  o.filter = filter;
  o.phong.ka = 1.0f;
  o.phong.kd = 0.0f;
  o.phong.ks = 0.0f;
  const Status st = render(s, cam, o, fb);
  EXPECT_TRUE(st.ok()) << st.error;
  return f;
}

Scene texturedQuad(Texture tex, const glm::vec3 corners[4], const glm::vec2 uv[4], Sampler smp) {
  Scene s;
  s.textures.push_back(std::move(tex));
  Material m;
  m.base_color_texture.texture = 0;
  m.base_color_texture.sampler = smp;
  s.materials.push_back(m);
  Primitive p;
  for (int i = 0; i < 4; ++i) {
    p.positions.push_back(corners[i]);
    p.uv0.push_back(uv[i]);
  }
  p.indices = {0, 1, 2, 0, 2, 3};
  p.material = 0;
  s.meshes.push_back({"quad", {p}});
  s.instances.push_back({0, glm::mat4(1.0f)});
  s.ambient = glm::vec3(1.0f);
  return s;
}

TEST(RenderTexture, PerspectiveCorrectUvOnATiltedQuad) {
  // Texel (x, y) of a 256x256 texture has R = x, G = y, B = 255 (B marks covered pixels).
  std::vector<uint8_t> px(256 * 256 * 4);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      uint8_t* t = &px[(y * 256 + x) * 4];
      t[0] = uint8_t(x);
      t[1] = uint8_t(y);
      t[2] = 255;
      t[3] = 255;
    }
  Texture tex;
  ASSERT_TRUE(makeTexture(px.data(), 256, 256, false, false, "coords", &tex).ok());
  // A floor quad from z = -1 to z = -8, seen from (0, 1, 1) looking down at (0, 0, -3).
  const glm::vec3 corners[4] = {{-1, 0, -1}, {1, 0, -1}, {1, 0, -8}, {-1, 0, -8}};
  const glm::vec2 uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  Sampler smp;
  smp.mag_linear = smp.min_linear = false;
  smp.mip = MipFilter::kNone;
  const Scene s = texturedQuad(tex, corners, uv, smp);
  constexpr int kW = 128, kH = 96;
  Camera cam;
  cam.eye = {0, 1, 1};
  cam.target = {0, 0, -3};
  cam.fovy_degrees = 60.0f;
  cam.znear = 0.1f;
  cam.zfar = 50.0f;
  const RenderedFrame f = renderUnlit(s, cam, kW, kH, FilterOverride::kNearest);

  // The same camera in double, to unproject pixel centres and project the corners.
  const glm::dmat4 vp = glm::perspective(glm::radians(60.0), double(kW) / kH, 0.1, 50.0) *
                        glm::lookAt(glm::dvec3(0, 1, 1), glm::dvec3(0, 0, -3), glm::dvec3(0, 1, 0));
  const glm::dmat4 inv = glm::inverse(vp);
  glm::dvec2 screen[4];
  for (int i = 0; i < 4; ++i) {
    const glm::dvec4 c = vp * glm::dvec4(glm::dvec3(corners[i]), 1.0);
    screen[i] = {(c.x / c.w * 0.5 + 0.5) * kW, (0.5 - c.y / c.w * 0.5) * kH};
  }
  // Screen-space (affine) interpolation of uv over the triangle that holds the pixel centre.
  auto affineUv = [&](glm::dvec2 q, glm::dvec2* out) {
    const int tris[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto& t : tris) {
      const glm::dvec2 a = screen[t[0]], b = screen[t[1]], c = screen[t[2]];
      const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      const double lb = ((q.x - a.x) * (c.y - a.y) - (c.x - a.x) * (q.y - a.y)) / area;
      const double lc = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) / area;
      const double la = 1 - lb - lc;
      if (la < -1e-9 || lb < -1e-9 || lc < -1e-9) continue;
      *out = la * glm::dvec2(uv[t[0]]) + lb * glm::dvec2(uv[t[1]]) + lc * glm::dvec2(uv[t[2]]);
      return true;
    }
    return false;
  };
  int checked = 0, bad = 0;
  double max_affine_error = 0;  // texels
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const uint8_t* p = f.px(x, y);
      const double ndc_x = (x + 0.5) / kW * 2 - 1, ndc_y = 1 - (y + 0.5) / kH * 2;
      const glm::dvec4 n4 = inv * glm::dvec4(ndc_x, ndc_y, -1, 1), f4 = inv * glm::dvec4(ndc_x, ndc_y, 1, 1);
      const glm::dvec3 o = glm::dvec3(n4) / n4.w, d = glm::dvec3(f4) / f4.w - o;
      if (!(d.y < 0)) continue;
      const glm::dvec3 hit = o + d * (-o.y / d.y);  // the floor y = 0
      const glm::dvec2 want{(hit.x + 1) / 2, (-1 - hit.z) / 7};
      if (want.x < 0.003 || want.x > 0.997 || want.y < 0.003 || want.y > 0.997) continue;
      if (p[2] != 255) {  // inside the quad, so it must be drawn
        if (++bad <= 5) ADD_FAILURE() << "pixel (" << x << "," << y << ") not drawn";
        continue;
      }
      ++checked;
      const double tu = want.x * 256, tv = want.y * 256;
      // Exact texel, except within 0.1 texel of a texel boundary (snapping, float noise).
      auto ok = [](int got, double t) {
        const double frac = t - std::floor(t);
        if (frac > 0.1 && frac < 0.9) return got == int(std::floor(t));
        return std::abs(got - std::floor(t)) <= 1.0;
      };
      if ((!ok(p[0], tu) || !ok(p[1], tv)) && ++bad <= 5)
        ADD_FAILURE() << "pixel (" << x << "," << y << ") texel (" << int(p[0]) << "," << int(p[1])
                      << ") want (" << tu << "," << tv << ")";
      glm::dvec2 aff;
      if (affineUv({x + 0.5, y + 0.5}, &aff))
        max_affine_error = std::max(max_affine_error, 256.0 * glm::length(aff - want));
    }
  EXPECT_EQ(bad, 0);
  EXPECT_GT(checked, 1000);
  // Affine interpolation would have been off by many texels: the test can tell the two apart.
  EXPECT_GT(max_affine_error, 10.0);
}

TEST(RenderTexture, MipLevelFromQuadDerivatives) {
  // A 256x256 texture whose level k is the constant R = 20k + 5, G = 200 - 15k; an
  // orthographic quad over a 64x64 viewport with uv spanning (su, sv): 256 su / 64 texels per
  // pixel along x, 256 sv / 64 along y. MipFilter::kNearest selects round(log2(longer axis)).
  Texture tex;
  std::vector<uint8_t> px(256 * 256 * 4, 0);
  ASSERT_TRUE(makeTexture(px.data(), 256, 256, false, false, "levels", &tex).ok());
  ASSERT_EQ(tex.levels.size(), 9u);
  for (size_t k = 0; k < tex.levels.size(); ++k)
    for (size_t i = 0; i < tex.levels[k].rgba.size(); i += 4) {
      tex.levels[k].rgba[i] = uint8_t(20 * k + 5);
      tex.levels[k].rgba[i + 1] = uint8_t(200 - 15 * k);
      tex.levels[k].rgba[i + 2] = 0;
      tex.levels[k].rgba[i + 3] = 255;
    }
  Camera cam;
  cam.use_matrices = true;
  cam.projection = glm::ortho(0.0f, 64.0f, 64.0f, 0.0f, -1.0f, 1.0f);
  const glm::vec3 corners[4] = {{0, 0, 0}, {64, 0, 0}, {64, 64, 0}, {0, 64, 0}};
  Sampler smp;
  smp.mag_linear = smp.min_linear = false;
  smp.mip = MipFilter::kNearest;
  struct Case { float su, sv; int level; };
  const Case cases[] = {{0.25f, 0.25f, 0}, {0.125f, 0.125f, 0}, {0.5f, 0.5f, 1}, {1, 1, 2},
                        {2, 2, 3},         {4, 4, 4},           {2, 0.5f, 3},   {0.25f, 4, 4},
                        {64, 64, 8},       {0.5f, 0.25f, 1}};
  for (const Case& c : cases) {
    const glm::vec2 uv[4] = {{0, 0}, {c.su, 0}, {c.su, c.sv}, {0, c.sv}};
    const RenderedFrame f = renderUnlit(texturedQuad(tex, corners, uv, smp), cam, 64, 64, FilterOverride::kFile);
    int wrong = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        wrong += f.px(x, y)[0] != 20 * c.level + 5 || f.px(x, y)[1] != 200 - 15 * c.level;
    EXPECT_EQ(wrong, 0) << "uv span " << c.su << " x " << c.sv << " want level " << c.level
                        << ", pixel (5,5) R " << int(f.px(5, 5)[0]);
  }
}

}  // namespace
}  // namespace tessera
