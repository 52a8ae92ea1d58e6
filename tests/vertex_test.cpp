// The vertex stage: Kernels::transform_vertices (through transformVertices(..., kernels), the
// fast path's call) against the scalar transformVertices (the reference path's), on every
// Highway target this build compiled and this CPU runs. Every ClipVertex word is compared
// (memcmp of the whole 140-byte record: clip position, every varying, sx, sy, z, q, outcode),
// and the records around the range must stay untouched. So are the kernel's compact outputs
// (transformToRecords: set-up records of a random list of varyings, screen triples) against
// setupRecord() of the scalar records.
//
//   Targets/Vertex.RunsItsOwnTarget   the table's transform_vertices was compiled for it
//   Targets/Vertex.MatchesScalar      random draws: cameras (perspective * lookAt as the
//                                     renderer builds it, and an axis-aligned one where
//                                     w = -z exactly), world matrices rotated / mirrored /
//                                     scaled by 1e-20 .. 1e20; vertices on and around the near
//                                     and far planes, behind the eye, at w = +-0, on the guard
//                                     band, on 16.8 rounding ties, beyond the fixed-point
//                                     clamp, NaN and Inf in any input; every subset of normals
//                                     / uv0 / uv1 / colours; flat, Gouraud (one and two sided)
//                                     and Phong; range lengths 0..67 and 1000 from first > 0
//   Targets/Vertex.MatchesScalarUpToNaNBits
//                                     the same with NaN inputs of any bits: equal except
//                                     for the bits of NaN results (see NaNs below)
//   Targets/Vertex.RoundsTiesToEven   snapped positions exactly on every kind of 1/512 tie
//   Targets/Vertex.IndicesBelowMatchesScalar
//                                     indices_below == indicesBelow(): lengths 0..300 and
//                                     large, one index at or above the bound anywhere (the
//                                     vector body, the tail), bounds 0, 1 and 2^32 - 1
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline.h"
#include "per_target.h"
#include "tessera/simd/dispatch.h"

namespace tessera {
namespace {

using pipeline::ClipVertex;
using pipeline::Draw;
using pipeline::Frame;

const float kInf = std::numeric_limits<float>::infinity();

float fromBits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// The NaN inputs of a test. When two NaNs with different bits meet in one addition, x86
// returns the first operand's — and which operand is first in the scalar code is the
// compiler's choice (it commutes additions freely), so those bits are no contract. With
// inputs that are x86's default NaN (the one 0 * Inf or Inf - Inf makes), every NaN of the
// computation has the same bits and the records must match exactly; with any other NaN
// inputs they must match except for the bits of NaN results.
enum class NaNs { kDefault, kAny };
float nanInput(std::mt19937& rng, NaNs nans) {
  if (nans == NaNs::kDefault) return fromBits(0xffc00000u);
  return fromBits((rng() % 2 ? 0x7fc00000u : 0xffc00000u) | (rng() & 0x3fffffu));
}
// kDefault: NaNs that glm made on the way (a negated one is 0x7fc00000) made default.
template <class T>
void canonicalNaNs(T* v, size_t floats, NaNs nans) {
  float* f = reinterpret_cast<float*>(v);
  for (size_t i = 0; i < floats && nans == NaNs::kDefault; ++i)
    if (std::isnan(f[i])) f[i] = fromBits(0xffc00000u);
}

float uniform(std::mt19937& rng, float lo, float hi) {
  const float unit = float(rng() >> 8) * (1.0f / 16777216.0f);
  return lo + (hi - lo) * unit;
}

// The frame's uniforms as prepareFrame() derives them (camera, guard band, one or two lights).
Frame makeFrame(std::mt19937& rng, int width, int height, Shading shading, bool axis_aligned) {
  Frame f;
  f.width = width;
  f.height = height;
  const float znear = axis_aligned ? 1.0f : uniform(rng, 0.01f, 2.0f);
  const float zfar = znear * uniform(rng, 10.0f, 1000.0f);
  const float fovy = uniform(rng, 10.0f, 120.0f);
  const glm::mat4 proj = glm::perspective(glm::radians(fovy), float(width) / float(height), znear, zfar);
  if (axis_aligned) {
    f.eye = glm::vec3(0.0f);
    f.view_proj = proj;  // view = identity: w = -z exactly
  } else {
    f.eye = glm::vec3(uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10));
    const glm::vec3 target(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    f.view_proj = proj * glm::lookAt(f.eye, target, glm::vec3(0, 1, 0));
  }
  f.shading = shading;
  f.guard_x = 32768.0f / float(width);
  f.guard_y = 32768.0f / float(height);
  simd::ShadeLight point{{1, 5, 3}, {0, 0, 0}, {1, 0.9f, 0.8f}, {1, 0.01f, 0.001f}, false};
  simd::ShadeLight sun{{0, 0, 0}, {0.6f, 0.8f, 0}, {0.5f, 0.5f, 0.5f}, {1, 0, 0}, true};
  f.lights = {point, sun};
  f.lighting.lights = f.lights.data();
  f.lighting.light_count = 2;
  for (int c = 0; c < 3; ++c) f.lighting.eye[c] = f.eye[c];
  f.lighting.kd = 0.8f;
  f.lighting.ks = 0.5f;
  f.lighting.shininess = 32.0f;
  return f;
}

glm::mat4 makeWorld(std::mt19937& rng) {
  const float scales[] = {1.0f, 1e-20f, 1e-3f, 1e3f, 1e20f};
  glm::mat4 w(1.0f);
  switch (rng() % 4) {
    case 0: return w;
    case 1:  // every entry random (shear, projective last row)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) w[c][r] = uniform(rng, -2, 2);
      return w;
    default: {  // rotated, scaled, possibly mirrored, translated
      const glm::vec3 axis = glm::normalize(glm::vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), 0.5f));
      w = glm::translate(w, glm::vec3(uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -5, 5)));
      w = glm::rotate(w, uniform(rng, 0, 6.3f), axis);
      const float s = scales[rng() % 5];
      glm::vec3 sv(s * uniform(rng, 0.5f, 2), s * uniform(rng, 0.5f, 2), s * uniform(rng, 0.5f, 2));
      if (rng() % 2) sv.x = -sv.x;
      return glm::scale(w, sv);
    }
  }
}

// A special value now and then, else a random one of [lo, hi).
float value(std::mt19937& rng, float lo, float hi, NaNs nans) {
  switch (rng() % 24) {
    case 0: return nanInput(rng, nans);
    case 1: return kInf;
    case 2: return -kInf;
    case 3: return 0.0f;
    case 4: return -0.0f;
    case 5: return 1e30f;
    case 6: return -1e-30f;
    default: return uniform(rng, lo, hi);
  }
}

// A position in world space that lands on an interesting spot of the camera, mapped back
// through the (inverse) world matrix, or a plain random one.
glm::vec3 position(std::mt19937& rng, const Frame& f, const glm::mat4& world, NaNs nans) {
  const glm::mat4 inv_vp = glm::inverse(f.view_proj);
  const glm::mat4 inv_world = glm::inverse(world);
  auto fromClip = [&](glm::vec4 c) {
    const glm::vec4 w = inv_vp * c;
    const glm::vec4 m = inv_world * (w / w.w);
    return glm::vec3(m) / m.w;
  };
  const float w = uniform(rng, 0.1f, 100.0f);
  const float e = uniform(rng, -1e-6f, 1e-6f);
  switch (rng() % 12) {
    case 0: return fromClip({uniform(rng, -w, w), uniform(rng, -w, w), -w * (1 + e), w});  // near
    case 1: return fromClip({uniform(rng, -w, w), uniform(rng, -w, w), w * (1 + e), w});   // far
    case 2: return fromClip({f.guard_x * w * (1 + e), uniform(rng, -w, w), 0, w});         // guard band
    case 3: return fromClip({uniform(rng, -w, w), -f.guard_y * w * (1 + e), 0, w});
    case 4: return fromClip({2 * f.guard_x * w, 3 * f.guard_y * w, 0, w});                // beyond the clamp
    case 5: {  // the eye plane (w = 0) and behind the eye, in eye space
      const glm::vec3 p(uniform(rng, -5, 5), uniform(rng, -5, 5), rng() % 2 ? 0.0f : uniform(rng, 0, 5));
      return glm::vec3(inv_world * glm::vec4(f.eye + p, 1.0f));
    }
    case 6: return glm::vec3(value(rng, -10, 10, nans), value(rng, -10, 10, nans), value(rng, -10, 10, nans));
    default:
      return glm::vec3(uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10));
  }
}

// A record filled with a pattern, to see which words a call writes.
ClipVertex poisoned() {
  ClipVertex v;
  std::memset(static_cast<void*>(&v), 0xA5, sizeof(v));
  return v;
}

std::string describe(const ClipVertex& v) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "pos (%g %g %g %g) s (%d %d) z %g q %g outcode %#x", v.pos[0],
                v.pos[1], v.pos[2], v.pos[3], v.sx, v.sy, v.z, v.q, v.outcode);
  return buf;
}

// Scalar and kernel over [first, last) of `draw`; every word equal, nothing written outside.
// Word w of a and b are the same float, or (kAny) both NaN.
bool sameWord(const ClipVertex& a, const ClipVertex& b, size_t w, NaNs nans) {
  const uint32_t* wa = reinterpret_cast<const uint32_t*>(&a);
  const uint32_t* wb = reinterpret_cast<const uint32_t*>(&b);
  if (wa[w] == wb[w]) return true;
  const bool is_float = w < simd::kRecordSx || w == simd::kRecordZ || w == simd::kRecordQ;
  return nans == NaNs::kAny && is_float && std::isnan(fromBits(wa[w])) && std::isnan(fromBits(wb[w]));
}

// The kernel's set-up records and screen triples (transformToRecords, the fast path's call
// with Phong shading) against setupRecord() of the scalar records `want` of the same
// vertices (want[1 .. n]): every word equal, nothing written outside.
void expectSameRecords(const simd::Kernels& k, const Frame& f, const Draw& d, size_t first, size_t last,
                       const std::vector<ClipVertex>& want, const pipeline::VaryingList& list,
                       const std::string& what, NaNs nans) {
  const size_t n = last - first, words = simd::kSetupHead + list.count;
  const uint32_t poison = 0xA5A5A5A5u;
  std::vector<uint32_t> want_rec((n + 2) * words, poison), got_rec = want_rec;
  std::vector<uint32_t> want_scr(3 * (n + 2), poison), got_scr = want_scr;
  for (size_t i = 1; i <= n; ++i) {
    pipeline::setupRecord(want[i], list, reinterpret_cast<float*>(want_rec.data() + i * words));
    want_scr[3 * i] = uint32_t(want[i].sx);
    want_scr[3 * i + 1] = uint32_t(want[i].sy);
    want_scr[3 * i + 2] = want[i].outcode;
  }
  pipeline::transformToRecords(f, d, first, last, list, reinterpret_cast<float*>(got_rec.data() + words),
                               got_scr.data() + 3, k);
  for (size_t i = 0; i < (n + 2) * words; ++i) {
    const size_t w = i % words;  // words 0 and 1 are sx, sy; every other one a float
    const bool nan_ok = nans == NaNs::kAny && w >= 2 && std::isnan(fromBits(want_rec[i])) &&
                        std::isnan(fromBits(got_rec[i]));
    ASSERT_TRUE(want_rec[i] == got_rec[i] || nan_ok)
        << what << ", set-up record " << i / words << " word " << w << " of [" << first << ", " << last
        << ") + 1 before and after, " << list.count << " varyings: " << std::hex << want_rec[i] << " vs "
        << got_rec[i];
  }
  EXPECT_EQ(want_scr, got_scr) << what << ", screen triples of [" << first << ", " << last << ")";
}

// A list of up to kMaxSetupSlots of the kernel's varyings (below kGouraudFront), in order.
pipeline::VaryingList randomList(std::mt19937& rng) {
  uint32_t mask = 0;
  for (int bits = int(rng() % (simd::kMaxSetupSlots + 1)); bits > 0;) {
    const uint32_t bit = 1u << (rng() % simd::kGouraudFront);
    if (!(mask & bit)) mask |= bit, --bits;
  }
  return pipeline::varyingList(mask);
}

void expectSame(const simd::Kernels& k, const Frame& f, const Draw& d, size_t first, size_t last,
                const std::string& what, NaNs nans = NaNs::kDefault, uint32_t* seen = nullptr,
                const pipeline::VaryingList* list = nullptr) {
  const size_t n = last - first;
  std::vector<ClipVertex> want(n + 2, poisoned()), got(n + 2, poisoned());
  pipeline::transformVertices(f, d, first, last, want.data() + 1);
  pipeline::transformVertices(f, d, first, last, got.data() + 1, &k);
  for (size_t i = 1; i <= n && seen; ++i) {  // what the inputs reached: outcode bits, w = 0
    *seen |= want[i].outcode;
    if (want[i].pos[3] == 0.0f) *seen |= 1u << 30;
  }
  for (size_t i = 0; i < n + 2; ++i) {
    bool same = true;
    for (size_t w = 0; w < simd::kRecordWords; ++w) same = same && sameWord(want[i], got[i], w, nans);
    ASSERT_TRUE(same)
        << what << ", record " << i << " of [" << first << ", " << last << ") + 1 before and after\n"
        << "  want " << describe(want[i]) << "\n  got  " << describe(got[i]) << "\n  word by word: "
        << [&] {
             std::string s;
             const uint32_t* a = reinterpret_cast<const uint32_t*>(&want[i]);
             const uint32_t* b = reinterpret_cast<const uint32_t*>(&got[i]);
             for (size_t w = 0; w < sizeof(ClipVertex) / 4; ++w)
               if (!sameWord(want[i], got[i], w, nans)) {
                 char hex[64];
                 std::snprintf(hex, sizeof(hex), "%zu (%08x vs %08x) ", w, a[w], b[w]);
                 s += hex;
               }
             return s;
           }();
  }
  if (list) expectSameRecords(k, f, d, first, last, want, *list, what, nans);
}

class Vertex : public PerTarget {};

TEST_P(Vertex, RunsItsOwnTarget) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_NE(kernels->transform_vertices, nullptr);
  EXPECT_EQ(kernels->compiled_target(), GetParam()) << simd::targetName(kernels->compiled_target());
}

// Random draws through both, every range length 0..67 and a long one, first > 0.
void randomDraws(const simd::Kernels& kernels, NaNs nans, uint32_t seed, int trials) {
  std::mt19937 rng(seed);
  const Shading shadings[] = {Shading::kFlat, Shading::kGouraud, Shading::kPhong};
  uint32_t seen = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const int width = 1 + int(rng() % 4000), height = 1 + int(rng() % 3000);
    const Shading shading = shadings[trial % 3];
    const Frame f = makeFrame(rng, width, height, shading, trial % 5 == 0);
    Draw d;
    d.world = makeWorld(rng);
    d.normal_matrix = glm::transpose(glm::inverse(glm::mat3(d.world)));  // NaN at 1e20 scales
    canonicalNaNs(&d.normal_matrix, 9, nans);
    d.flip_back_normals = rng() % 2;
    const size_t count = trial % 7 == 0 ? 1100 : 80;
    Primitive p;
    const unsigned streams = rng() % 16;  // normals, uv0, uv1, colours
    for (size_t i = 0; i < count; ++i) {
      p.positions.push_back(position(rng, f, d.world, nans));
      if (streams & 1) p.normals.push_back({value(rng, -1, 1, nans), value(rng, -1, 1, nans), value(rng, -1, 1, nans)});
      if (streams & 2) p.uv0.push_back({value(rng, -2, 2, nans), value(rng, -2, 2, nans)});
      if (streams & 4) p.uv1.push_back({value(rng, -2, 2, nans), value(rng, -2, 2, nans)});
      if (streams & 8)
        p.colors.push_back({value(rng, 0, 1, nans), value(rng, 0, 1, nans), value(rng, 0, 1, nans),
                            value(rng, 0, 1, nans)});
    }
    canonicalNaNs(p.positions.data(), 3 * count, nans);
    d.prim = &p;
    d.has_color = !p.colors.empty();
    const std::string what = "trial " + std::to_string(trial) + " (" + std::to_string(width) + "x" +
                             std::to_string(height) + ", streams " + std::to_string(streams) + ")";
    const pipeline::VaryingList list = randomList(rng);
    if (count > 1000) {
      expectSame(kernels, f, d, 0, count, what, nans, &seen, &list);
      expectSame(kernels, f, d, 3, count - 97, what, nans, nullptr, &list);
    } else {
      for (size_t len = 0; len < 68; ++len) {
        const size_t first = rng() % (count - len + 1);
        expectSame(kernels, f, d, first, first + len, what, nans, &seen, &list);
      }
    }
    if (::testing::Test::HasFatalFailure()) return;
  }
  // The inputs reached every clip plane's outside, NaN/Inf, and w = 0 exactly.
  EXPECT_EQ(seen, 0x7fu | simd::kOutcodeNonFinite | 1u << 30) << std::hex << seen;
}

TEST_P(Vertex, MatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_EQ(kernels->compiled_target(), GetParam());
  randomDraws(*kernels, NaNs::kDefault, 1234, 400);
}

TEST_P(Vertex, MatchesScalarUpToNaNBits) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  randomDraws(*kernels, NaNs::kAny, 4321, 200);
}

TEST_P(Vertex, RoundsTiesToEven) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  // Axis-aligned camera, w = 1: sx = x * hw + hw with hw = width / 2 = 2^k, exact, so the
  // snapped value is any multiple of 2^-9 we ask for — the ties of round-half-to-even.
  std::mt19937 rng(77);
  Frame f = makeFrame(rng, 1024, 1024, Shading::kPhong, true);
  f.view_proj = glm::mat4(1.0f);
  f.view_proj[3][3] = 1.0f;
  Draw d;
  Primitive p;
  for (int i = -20000; i < 20000; ++i) {
    const float sx = float(i) / 512.0f + (i % 7 == 0 ? 30000.0f : 0.0f);
    const float x = (sx - 512.0f) / 512.0f;
    p.positions.push_back({x, -x, 0.0f});
    p.positions.push_back({std::nextafter(x, 0.0f), std::nextafter(x, 10.0f), 0.5f});
  }
  d.prim = &p;
  const pipeline::VaryingList list = pipeline::varyingList(0x3fffu & ~0x300u);  // all but uv1
  expectSame(*kernels, f, d, 0, p.positions.size(), "ties", NaNs::kDefault, nullptr, &list);
}

TEST_P(Vertex, IndicesBelowMatchesScalar) {
  const simd::Kernels* kernels = k();
  ASSERT_NE(kernels, nullptr);
  ASSERT_NE(kernels->indices_below, nullptr);
  std::mt19937 rng(4321);
  int rejected = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const size_t count = trial < 301 ? size_t(trial) : trial % 10 == 0 ? 5000 + rng() % 3000 : rng() % 301;
    const uint32_t bound = trial % 50 == 0 ? uint32_t(trial % 3 == 0 ? 0 : trial % 3 == 1 ? 1 : UINT32_MAX)
                                           : 1 + rng() % 100000;
    std::vector<uint32_t> idx(count + 1);
    const size_t at = rng() % (count + 1);
    for (uint32_t& i : idx) i = bound ? rng() % bound : 0;
    if (rng() % 2 && at < count) idx[at] = bound + uint32_t(rng() % 3 == 0 ? rng() : rng() % 2);  // may wrap: still tested
    idx[count] = UINT32_MAX;  // past the end: never read
    const bool want = simd::indicesBelow(idx.data(), count, bound);
    ASSERT_EQ(kernels->indices_below(idx.data(), count, bound), want)
        << "trial " << trial << ": " << count << " indices, bound " << bound << ", index " << at << " = " << idx[at];
    rejected += !want;
  }
  EXPECT_GT(rejected, 1000);
}

INSTANTIATE_TEST_SUITE_P(Targets, Vertex, ::testing::ValuesIn(simd::availableTargets()), targetTestName);

}  // namespace
}  // namespace tessera
