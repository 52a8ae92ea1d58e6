// Shading math against closed forms: the deterministic transcendental functions, the colour
// tables, the scalar Phong kernel, and whole renders of a screen-filling quad whose every
// pixel's world position is known, compared with I = ka*Ia*albedo + albedo*D + S evaluated in
// double at that pixel (flat: at the face centroid; Gouraud: at the vertices, interpolated).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/render.h"
#include "tessera/scene.h"
#include "tessera/simd/color.h"
#include "tessera/simd/detmath.h"
#include "tessera/simd/shade.h"

namespace tessera {
namespace {

// ---------------------------------------------------------------------------------------------
// detmath

TEST(DetMath, Log2AgainstLibm) {
  double max_abs = 0;
  // Every octave from 2^-126 to 2^127, 4096 mantissas each (deterministic sweep).
  for (int e = -126; e <= 127; ++e)
    for (int k = 0; k < 4096; ++k) {
      const float x = std::ldexp(1.0f + float(k) / 4096.0f, e);
      max_abs = std::max(max_abs, std::abs(double(simd::detLog2(x)) - std::log2(double(x))));
    }
  EXPECT_LT(max_abs, 2e-5);  // dominated by the float rounding of e + log2(m) at |e| ~ 127
  // Near 1 the error is relative: log2(1 + d) for small d.
  double max_rel = 0;
  for (int k = 1; k <= 20000; ++k) {
    const float x = 1.0f + float(k - 10000) * 1e-5f;
    if (x == 1.0f) continue;
    const double want = std::log2(double(x));
    max_rel = std::max(max_rel, std::abs(simd::detLog2(x) - want) / std::abs(want));
  }
  EXPECT_LT(max_rel, 1e-5);
  // Absolute accuracy in the range the specular pow uses, x in (0, 1]: ~2e-7 as documented.
  double max_unit = 0;
  for (int k = 1; k <= 100000; ++k) {
    const float x = float(k) / 100000.0f;
    max_unit = std::max(max_unit, std::abs(simd::detLog2(x) - std::log2(double(x))));
  }
  EXPECT_LT(max_unit, 5e-7);
}

TEST(DetMath, Log2EdgeCases) {
  EXPECT_EQ(simd::detLog2(1.0f), 0.0f);
  for (int e = -126; e <= 127; ++e) EXPECT_EQ(simd::detLog2(std::ldexp(1.0f, e)), float(e)) << e;
  EXPECT_NEAR(simd::detLog2(std::numeric_limits<float>::min()), -126.0, 1e-6);
  EXPECT_NEAR(simd::detLog2(std::numeric_limits<float>::max()), 128.0, 1e-5);
  EXPECT_NEAR(simd::detLog2(1e-30f), std::log2(1e-30), 1e-5);
}

TEST(DetMath, Exp2AgainstLibm) {
  double max_rel = 0;
  for (int k = -126 * 64; k <= 127 * 64; ++k) {
    for (float frac : {0.0f, 0.1234567f, 0.5f, 0.75f, 0.987654f}) {
      const float y = float(k) / 64.0f + frac / 64.0f;
      if (y > 127.0f) continue;
      const double want = std::exp2(double(y));
      max_rel = std::max(max_rel, std::abs(simd::detExp2(y) - want) / want);
    }
  }
  EXPECT_LT(max_rel, 1e-6);
}

TEST(DetMath, Exp2EdgeCases) {
  EXPECT_EQ(simd::detExp2(0.0f), 1.0f);
  for (int k = -126; k <= 127; ++k) EXPECT_EQ(simd::detExp2(float(k)), std::ldexp(1.0f, k)) << k;
  EXPECT_EQ(simd::detExp2(-127.5f), 0.0f);
  EXPECT_EQ(simd::detExp2(-1000.0f), 0.0f);
  EXPECT_EQ(simd::detExp2(-std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(simd::detExp2(128.0f), std::numeric_limits<float>::infinity());
  EXPECT_EQ(simd::detExp2(1e9f), std::numeric_limits<float>::infinity());
  // NaN: unspecified but deterministic, and no trap.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(simd::floatToBits(simd::detExp2(nan)), simd::floatToBits(simd::detExp2(nan)));
}

TEST(DetMath, PowAgainstLibmForSpecularExponents) {
  // x in (0, 1), n in [1, 256]: relative error ~1e-5 where the result is not negligible.
  // (The float product n*log2(x) carries ~6e-8 relative error by itself, so results below
  // 2^-40 -- invisible in an 8-bit image -- are checked against an absolute bound instead.)
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> ux(0.0f, 1.0f), un(1.0f, 256.0f);
  double max_rel = 0, max_abs_small = 0;
  auto check = [&](float x, float n) {
    if (!(x > 0.0f && x < 1.0f)) return;
    const double want = std::pow(double(x), double(n));
    const double got = simd::detPow(x, n);
    if (want > 0x1p-40) max_rel = std::max(max_rel, std::abs(got - want) / want);
    else max_abs_small = std::max(max_abs_small, std::abs(got - want));
  };
  for (int i = 0; i < 200000; ++i) check(ux(rng), un(rng));
  for (int n : {1, 2, 3, 4, 5, 8, 16, 24, 32, 64, 100, 128, 200, 256})
    for (int k = 1; k < 1000; ++k) check(float(k) / 1000.0f, float(n));
  for (float x : {0.999999f, 0.9999f, 0.99f, 0.5f, 1e-3f}) check(x, 256.0f);
  EXPECT_LT(max_rel, 1e-5);
  EXPECT_LT(max_abs_small, 1e-12);
}

TEST(DetMath, PowEdgeCases) {
  for (float n : {1.0f, 2.4f, 32.0f, 256.0f}) {
    EXPECT_EQ(simd::detPow(0.0f, n), 0.0f);
    EXPECT_EQ(simd::detPow(-0.5f, n), 0.0f);
    EXPECT_EQ(simd::detPow(-0.0f, n), 0.0f);
    EXPECT_EQ(simd::detPow(1.0f, n), 1.0f);
    EXPECT_EQ(simd::detPow(7.0f, n), 1.0f);
    EXPECT_EQ(simd::detPow(std::numeric_limits<float>::quiet_NaN(), n), 0.0f);
  }
  EXPECT_NEAR(simd::detPow(0.5f, 1.0f), 0.5, 1e-7);
  EXPECT_NEAR(simd::detPow(0.25f, 0.5f), 0.5, 1e-7);
  // Tiny bases: x^1 = x within the relative bound, large n underflows to exactly 0.
  EXPECT_NEAR(simd::detPow(1e-30f, 1.0f) / 1e-30, 1.0, 1e-5);
  EXPECT_EQ(simd::detPow(1e-30f, 256.0f), 0.0f);
  EXPECT_EQ(simd::detPow(std::numeric_limits<float>::denorm_min(), 2.0f), 0.0f);
}

TEST(DetMath, PowOfWholeExponentsIsProducts) {
  // Whole n in 1..128 go by repeated squaring: powers of two come out exact, and the cutoff
  // (x^n under ~2^-100 gives 0) leaves no denormal result, the boundary being exact for 1/2.
  for (int n = 1; n <= 99; ++n) EXPECT_EQ(simd::detPow(0.5f, float(n)), std::ldexp(1.0f, -n)) << n;
  EXPECT_EQ(simd::powCutoff(100.0f), 0.5f);
  EXPECT_EQ(simd::detPow(0.5f, 100.0f), 0.0f);
  EXPECT_GT(simd::detPow(std::nextafter(0.5f, 1.0f), 100.0f), 0.0f);
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> ux(0.0f, 1.0f);
  for (int n = 1; n <= 128; ++n) {
    ASSERT_TRUE(simd::powByProducts(float(n)));
    for (int i = 0; i < 2000; ++i) {
      const float x = ux(rng), got = simd::detPow(x, float(n));
      ASSERT_TRUE(got == 0.0f || got >= 0x1p-102f) << x << "^" << n << " = " << got;
      if (got == 0.0f) {
        EXPECT_LT(std::pow(double(x), double(n)), 0x1p-99) << x << "^" << n;
        continue;
      }
      const double want = std::pow(double(x), double(n));
      EXPECT_LE(std::abs(got - want) / want, n * 0x1p-24) << x << "^" << n;
    }
  }
  // Fractional, larger and smaller exponents keep log2/exp2.
  for (float n : {0.5f, 2.4f, 32.5f, 129.0f, 256.0f}) {
    EXPECT_FALSE(simd::powByProducts(n)) << n;
    EXPECT_EQ(simd::detPow(0.3f, n), simd::detExp2(n * simd::detLog2(0.3f))) << n;
  }
  EXPECT_FALSE(simd::powByProducts(std::numeric_limits<float>::quiet_NaN()));
}

// ---------------------------------------------------------------------------------------------
// Colour tables

double srgbDecode(double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); }
double srgbEncode(double c) { return c <= 0.0031308 ? c * 12.92 : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

TEST(Color, SrgbDecodeTableMatchesTheFormula) {
  const uint32_t* t = simd::srgbDecodeTable();
  EXPECT_EQ(t[0], 0);
  EXPECT_EQ(t[255], 65535);
  for (int i = 0; i < 256; ++i) {
    EXPECT_NEAR(t[i], std::round(65535.0 * srgbDecode(i / 255.0)), 1.0) << i;
    if (i > 0) {
      EXPECT_GT(t[i], t[i - 1]) << i;  // strictly increasing
    }
  }
  const uint32_t* l = simd::linearDecodeTable();
  for (int i = 0; i < 256; ++i) EXPECT_EQ(l[i], i * 257);
}

TEST(Color, SrgbEncodeMatchesTheFormula) {
  const uint32_t* t = simd::srgbEncodeTable();
  EXPECT_EQ(simd::encodeSrgb8(0.0f, t), 0);
  EXPECT_EQ(simd::encodeSrgb8(1.0f, t), 255);
  EXPECT_EQ(simd::encodeSrgb8(-3.0f, t), 0);
  EXPECT_EQ(simd::encodeSrgb8(5.0f, t), 255);
  EXPECT_EQ(simd::encodeSrgb8(std::numeric_limits<float>::quiet_NaN(), t), 0);
  EXPECT_EQ(simd::encodeSrgb8(std::numeric_limits<float>::infinity(), t), 255);
  int off_by_one = 0, far_from_step_wrong = 0;
  int last = 0;
  for (int k = 0; k <= 1000000; ++k) {
    const float c = float(k) / 1000000.0f;
    const int got = simd::encodeSrgb8(c, t);
    const double exact = 255.0 * srgbEncode(c);
    const double want = std::round(exact);
    ASSERT_LE(std::abs(got - want), 1.0) << "c " << c;
    ASSERT_GE(got, last) << "monotonic at c " << c;
    last = got;
    if (got != want) {
      ++off_by_one;
      // The header's promise: exact except within ~0.05 of a rounding step.
      if (std::abs(exact - std::floor(exact) - 0.5) > 0.05) ++far_from_step_wrong;
    }
  }
  EXPECT_EQ(far_from_step_wrong, 0);
  EXPECT_LT(off_by_one, 20000);  // a few percent at most
  // Every decoded 8-bit value encodes back to itself (what keeps constant mips constant).
  const uint32_t* d = simd::srgbDecodeTable();
  for (int i = 0; i < 256; ++i) EXPECT_EQ(simd::encodeSrgb8(d[i] / 65535.0f, t), i) << i;
}

TEST(Color, EncodeLinear8RoundsHalfToEven) {
  for (int k = 0; k <= 255; ++k) {
    EXPECT_EQ(simd::encodeLinear8(k / 255.0f), k);
    EXPECT_EQ(simd::encodeLinear8((k + 0.4f) / 255.0f), std::min(k, 255));
    if (k < 255) {
      EXPECT_EQ(simd::encodeLinear8((k + 0.6f) / 255.0f), k + 1);
    }
  }
  EXPECT_EQ(simd::encodeLinear8(0.5f), 128);  // 127.5 exactly: the even neighbour
  EXPECT_EQ(simd::encodeLinear8(-1.0f), 0);
  EXPECT_EQ(simd::encodeLinear8(2.0f), 255);
  EXPECT_EQ(simd::encodeLinear8(std::numeric_limits<float>::quiet_NaN()), 0);
  // Against nearbyint (round-half-even in the default mode) of the same float product.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 100000; ++i) {
    const float c = u(rng);
    ASSERT_EQ(simd::encodeLinear8(c), int(std::nearbyint(c * 255.0f))) << c;
  }
  // Exact .5 products where half-up and half-even differ: c = m / 2^k with 255 c = n + 0.5
  // only exists for c = 0.5 in [0, 1]; check the rounding itself on the magic-constant path.
  EXPECT_EQ(simd::encodeLinear8(126.5f / 255.0f), int(std::nearbyint((126.5f / 255.0f) * 255.0f)));
}

// ---------------------------------------------------------------------------------------------
// The scalar Phong kernel against an independent double-precision evaluation

struct LightD {
  bool directional;
  glm::dvec3 position, direction, color, attenuation;
};

struct TermsD {
  glm::dvec3 d{0.0}, s{0.0};
};

struct ModelOptions {
  bool gate_specular = true;  // no specular where N.L <= 0
  bool clamp_attenuation = true;
};

// D and S of the course's formula, in double, written from DESIGN.md rather than shade.h.
TermsD phongD(const std::vector<LightD>& lights, double kd, double ks, double n, glm::dvec3 p,
              glm::dvec3 normal, glm::dvec3 eye, ModelOptions mo = {}) {
  TermsD t;
  const glm::dvec3 v = glm::normalize(eye - p);
  for (const LightD& light : lights) {
    glm::dvec3 l;
    double f_att = 1.0;
    if (light.directional) {
      l = glm::normalize(light.direction);
    } else {
      const glm::dvec3 to = light.position - p;
      const double dist = glm::length(to);
      l = to / dist;
      const double a = light.attenuation.x + light.attenuation.y * dist + light.attenuation.z * dist * dist;
      f_att = mo.clamp_attenuation ? std::min(1.0, 1.0 / a) : 1.0 / a;
    }
    const double ndotl = glm::dot(normal, l);
    const glm::dvec3 r = 2.0 * ndotl * normal - l;
    const double rdotv = std::max(0.0, glm::dot(r, v));
    const double spec = (ndotl > 0.0 || !mo.gate_specular) ? ks * std::pow(rdotv, n) : 0.0;
    t.d += f_att * light.color * kd * std::max(ndotl, 0.0);
    t.s += f_att * light.color * spec;
  }
  return t;
}

TEST(PhongKernel, MatchesDoublePrecisionOnRandomInputs) {
  std::mt19937 rng(2718);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  auto unit = [&] {
    glm::dvec3 v;
    do v = {u(rng), u(rng), u(rng)};
    while (glm::length(v) < 0.1);
    return glm::normalize(v);
  };
  double max_err = 0;
  int lit = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int count = 1 + int(rng() % 3);
    std::vector<simd::ShadeLight> lights(count);
    std::vector<LightD> model(count);
    for (int i = 0; i < count; ++i) {
      simd::ShadeLight& s = lights[i];
      LightD& m = model[i];
      m.directional = rng() & 1;
      m.position = 5.0 * glm::dvec3(u(rng), u(rng), u(rng));
      m.direction = unit();
      m.color = {pos(rng), pos(rng), pos(rng)};
      m.attenuation = {0.2 + pos(rng), 0.3 * pos(rng), 0.1 * pos(rng)};
      for (int c = 0; c < 3; ++c) {
        // Round the inputs to float first so both sides see the same numbers.
        s.position[c] = float(m.position[c]);
        s.direction[c] = float(m.direction[c]);
        s.color[c] = float(m.color[c]);
        s.attenuation[c] = float(m.attenuation[c]);
        m.position[c] = s.position[c];
        m.direction[c] = s.direction[c];
        m.color[c] = s.color[c];
        m.attenuation[c] = s.attenuation[c];
      }
      s.directional = m.directional;
    }
    simd::LightingParams lp{};
    lp.lights = lights.data();
    lp.light_count = count;
    const glm::dvec3 eye = 6.0 * glm::dvec3(u(rng), u(rng), u(rng));
    const glm::dvec3 p = 2.0 * glm::dvec3(u(rng), u(rng), u(rng));
    const glm::dvec3 n = unit();
    float pf[3], nf[3];
    glm::dvec3 eye_r, p_r, n_r;
    for (int c = 0; c < 3; ++c) {
      lp.eye[c] = float(eye[c]);
      pf[c] = float(p[c]);
      nf[c] = float(n[c]);
      eye_r[c] = lp.eye[c];
      p_r[c] = pf[c];
      n_r[c] = nf[c];
    }
    lp.kd = float(pos(rng));
    lp.ks = float(pos(rng));
    lp.shininess = float(1.0 + 127.0 * pos(rng));
    // Skip inputs where float rounding can flip the N.L > 0 gate of some light.
    bool ambiguous = false;
    for (const LightD& m : model) {
      const glm::dvec3 l = m.directional ? m.direction : glm::normalize(m.position - p_r);
      if (std::abs(glm::dot(n_r, l)) < 1e-4) ambiguous = true;
    }
    if (ambiguous) continue;
    float d[3], s[3];
    simd::phongLight(lp, pf, nf, d, s);
    const TermsD want = phongD(model, lp.kd, lp.ks, lp.shininess, p_r, n_r, eye_r);
    for (int c = 0; c < 3; ++c) {
      const double ed = std::abs(d[c] - want.d[c]), es = std::abs(s[c] - want.s[c]);
      ASSERT_LT(ed, 2e-6 + 2e-6 * want.d[c]) << "trial " << trial << " channel " << c;
      ASSERT_LT(es, 2e-5 + 2e-5 * want.s[c]) << "trial " << trial << " channel " << c;
      max_err = std::max({max_err, ed, es});
    }
    lit += want.s.x > 1e-3;
  }
  EXPECT_GT(lit, 1000);  // the sweep exercised real highlights
}

TEST(PhongKernel, ClosedFormCases) {
  simd::ShadeLight light{};
  light.directional = true;
  light.direction[2] = 1.0f;
  for (float& c : light.color) c = 0.5f;
  simd::LightingParams lp{};
  lp.lights = &light;
  lp.light_count = 1;
  lp.eye[2] = 10.0f;  // straight above: R = V = N
  lp.kd = 0.7f;
  lp.ks = 0.3f;
  lp.shininess = 50.0f;
  const float p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  float d[3], s[3];
  simd::phongLight(lp, p, n, d, s);
  EXPECT_FLOAT_EQ(d[0], 0.35f);
  EXPECT_FLOAT_EQ(s[0], 0.15f);
  // Zero lights: zero terms.
  lp.light_count = 0;
  simd::phongLight(lp, p, n, d, s);
  EXPECT_EQ(d[1], 0.0f);
  EXPECT_EQ(s[1], 0.0f);
  EXPECT_FLOAT_EQ(simd::phongCombine(0.1f, 0.5f, 0.4f, 0.2f), 0.1f * 0.5f + 0.5f * 0.4f + 0.2f);
}

// ---------------------------------------------------------------------------------------------
// Rendered Phong terms on a screen-filling quad

constexpr int kS = 64;

// An orthographic camera at `eye` whose viewport is the world square [0, kS]^2 at z = 0:
// pixel (px, py) sees world (px + 0.5, kS - py - 0.5, 0) (world y up, row 0 at the top).
Camera orthoCamera(glm::vec3 eye) {
  Camera c;
  c.use_matrices = true;
  c.view = glm::translate(glm::mat4(1.0f), -eye);
  c.projection = glm::ortho(-eye.x, kS - eye.x, -eye.y, kS - eye.y, 0.5f * eye.z, 2.0f * eye.z);
  return c;
}

glm::dvec3 pixelWorld(int px, int py) { return {px + 0.5, kS - py - 0.5, 0.0}; }

const glm::dvec3 kCorners[4] = {{0, 0, 0}, {kS, 0, 0}, {kS, kS, 0}, {0, kS, 0}};

struct QuadCase {
  const char* name;
  std::vector<Light> lights;
  glm::vec3 eye;
  glm::vec3 ambient{0.9f, 1.0f, 0.8f};
  float shininess = 24.0f;
  bool back = false;          // wound clockwise as seen from the eye, normals -z
  bool double_sided = false;
  CullMode cull = CullMode::kAuto;
};

const glm::vec3 kAlbedo{0.8f, 0.55f, 0.35f};

Light pointLight(glm::vec3 p, glm::vec3 color, glm::vec3 att) {
  Light l;
  l.type = LightType::kPoint;
  l.position = p;
  l.color = color;
  l.attenuation = att;
  return l;
}
Light dirLight(glm::vec3 d, glm::vec3 color) {
  Light l;
  l.type = LightType::kDirectional;
  l.direction = d;
  l.color = color;
  return l;
}

std::vector<Light> twoLights() {
  return {pointLight({20, 44, 30}, {0.9f, 0.8f, 0.6f}, {1.0f, 0.01f, 0.0002f}),
          dirLight({-0.3f, 0.4f, 0.8f}, {0.2f, 0.25f, 0.35f})};
}

Scene quadScene(const QuadCase& qc) {
  Scene s;
  Primitive p;
  for (const glm::dvec3& c : kCorners) p.positions.push_back(glm::vec3(c));
  p.normals.assign(4, glm::vec3(0, 0, qc.back ? -1.0f : 1.0f));
  p.indices = qc.back ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
  p.material = 0;
  Material m;
  m.base_color = glm::vec4(kAlbedo, 1.0f);
  m.double_sided = qc.double_sided;
  s.materials.push_back(m);
  s.meshes.push_back({"quad", {p}});
  s.instances.push_back({0, glm::mat4(1.0f)});
  s.lights = qc.lights;
  s.ambient = qc.ambient;
  return s;
}

PhongParams phongParams(const QuadCase& qc) {
  PhongParams k;
  k.ka = 0.1f;
  k.kd = 0.6f;
  k.ks = 0.3f;
  k.shininess = qc.shininess;
  return k;
}

std::vector<LightD> modelLights(const std::vector<Light>& lights) {
  std::vector<LightD> out;
  for (const Light& l : lights)
    out.push_back({l.type == LightType::kDirectional, glm::dvec3(l.position), glm::dvec3(l.direction),
                   glm::dvec3(l.color), glm::dvec3(l.attenuation)});
  return out;
}

struct Image {
  std::vector<uint8_t> rgba;
  RenderStats stats;
  const uint8_t* px(int x, int y) const { return &rgba[(size_t(y) * kS + x) * 4]; }
};

Image renderQuad(const QuadCase& qc, Shading shading) {
  Image im;
  im.rgba.assign(size_t(kS) * kS * 4, 0);
  FramebufferView fb;
  fb.color = im.rgba.data();
  fb.width = kS;
  fb.height = kS;
  fb.row_stride = kS * 4;
  RenderOptions o;
  o.shading = shading;
  o.srgb = false;
  o.cull = qc.cull;
  o.phong = phongParams(qc);
  const Status st = render(quadScene(qc), orthoCamera(qc.eye), o, fb, &im.stats);
  EXPECT_TRUE(st.ok()) << st.error;
  return im;
}

// The expected linear colour (unclamped) at pixel (px, py) for a shading mode; *skip for pixels
// whose centre lies on the quad's diagonal (flat: which face owns it is the fill rule's business).
glm::dvec3 expectedColor(const QuadCase& qc, Shading shading, int px, int py, bool* skip,
                         ModelOptions mo = {}) {
  const PhongParams k = phongParams(qc);
  const std::vector<LightD> lights = modelLights(qc.lights);
  const glm::dvec3 eye(qc.eye);
  // The shading normal: the face's own normal, flipped for double-sided back faces.
  const bool flip = qc.back && qc.double_sided;
  const glm::dvec3 n{0, 0, (qc.back != flip) ? -1.0 : 1.0};
  const glm::dvec3 p = pixelWorld(px, py);
  // The diagonal (0,0)-(kS,kS) splits the quad: lower face (c0, c1, c2) has y < x.
  const bool lower = p.y < p.x;
  const glm::dvec3 tri[3] = {kCorners[0], lower ? kCorners[1] : kCorners[2], lower ? kCorners[2] : kCorners[3]};
  *skip = false;
  TermsD t;
  switch (shading) {
    case Shading::kFlat:
      *skip = std::abs(p.x - p.y) < 0.5;
      t = phongD(lights, k.kd, k.ks, k.shininess, (tri[0] + tri[1] + tri[2]) / 3.0, n, eye, mo);
      break;
    case Shading::kGouraud: {
      // Barycentrics of p in tri (ortho: screen-linear = world-linear).
      const glm::dvec2 a(tri[0]), b(tri[1]), c(tri[2]), q(p);
      const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      const double lb = ((q.x - a.x) * (c.y - a.y) - (c.x - a.x) * (q.y - a.y)) / area;
      const double lc = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) / area;
      const double w[3] = {1.0 - lb - lc, lb, lc};
      for (int i = 0; i < 3; ++i) {
        const TermsD v = phongD(lights, k.kd, k.ks, k.shininess, tri[i], n, eye, mo);
        t.d += w[i] * v.d;
        t.s += w[i] * v.s;
      }
      break;
    }
    case Shading::kPhong:
      t = phongD(lights, k.kd, k.ks, k.shininess, p, n, eye, mo);
      break;
  }
  const glm::dvec3 albedo(kAlbedo), ia(qc.ambient);
  return double(k.ka) * ia * albedo + albedo * t.d + t.s;
}

// Largest |byte - 255 * clamp(expected)| over the image: at most 0.5 (rounding) plus float noise.
double maxColorError(const QuadCase& qc, Shading shading, const Image& im) {
  double worst = 0;
  for (int y = 0; y < kS; ++y)
    for (int x = 0; x < kS; ++x) {
      bool skip;
      const glm::dvec3 want = expectedColor(qc, shading, x, y, &skip);
      if (skip) continue;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(im.px(x, y)[c] - 255.0 * std::clamp(want[c], 0.0, 1.0)));
    }
  return worst;
}

// Largest difference (in 8-bit units) between two models over the image.
double modelDifference(const QuadCase& qc, Shading shading, ModelOptions other) {
  double worst = 0;
  for (int y = 0; y < kS; ++y)
    for (int x = 0; x < kS; ++x) {
      bool skip;
      const glm::dvec3 a = expectedColor(qc, shading, x, y, &skip);
      const glm::dvec3 b = expectedColor(qc, shading, x, y, &skip, other);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, 255.0 * std::abs(a[c] - b[c]));
    }
  return worst;
}

constexpr double kTolerance = 0.5 + 0.02;  // correctly rounded, up to float noise
const Shading kModes[] = {Shading::kFlat, Shading::kGouraud, Shading::kPhong};
const char* modeName(Shading s) { return s == Shading::kFlat ? "flat" : s == Shading::kGouraud ? "gouraud" : "phong"; }

TEST(PhongRender, PointAndDirectionalLightEachMode) {
  QuadCase qc{"two lights", twoLights(), {40, 24, 80}};
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    EXPECT_LE(maxColorError(qc, mode, im), kTolerance) << modeName(mode);
    EXPECT_EQ(im.stats.pixels_shaded, uint64_t(kS) * kS);
  }
  // The three modes really differ on this scene (the comparison is not vacuous).
  const Image flat = renderQuad(qc, Shading::kFlat), phong = renderQuad(qc, Shading::kPhong);
  int differ = 0;
  for (size_t i = 0; i < flat.rgba.size(); ++i) differ += std::abs(flat.rgba[i] - phong.rgba[i]) > 3;
  EXPECT_GT(differ, 1000);
}

TEST(PhongRender, AttenuationIsClampedAtOne) {
  // c1 = 0.5: 1 / (c1 + c3 d^2) > 1 within ~31.6 of the light (clamped to 1), ~0.24 at the
  // far corner.
  QuadCase qc{"clamp", {pointLight({4, 60, 10}, {0.7f, 0.7f, 0.7f}, {0.5f, 0.0f, 0.0005f})}, {32, 32, 60}};
  ModelOptions unclamped;
  unclamped.clamp_attenuation = false;
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    EXPECT_LE(maxColorError(qc, mode, im), kTolerance) << modeName(mode);
    // Without the clamp the image would be visibly brighter near the light (flat: only at the
    // centroids, farther away).
    EXPECT_GT(modelDifference(qc, mode, unclamped), mode == Shading::kFlat ? 4.0 : 10.0) << modeName(mode);
  }
  // The far corner really is attenuated.
  const glm::dvec3 far_corner = pixelWorld(kS - 1, kS - 1);
  const double d = glm::length(far_corner - glm::dvec3(4, 60, 10));
  EXPECT_LT(1.0 / (0.5 + 0.0005 * d * d), 0.3);
}

TEST(PhongRender, LightsBehindTheSurfaceGiveAmbientOnly) {
  QuadCase qc{"behind", {dirLight({0.2f, 0.3f, -0.9f}, {1, 1, 1}), pointLight({30, 30, -5}, {1, 1, 1}, {1, 0, 0})},
              {32, 32, 60}};
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    EXPECT_LE(maxColorError(qc, mode, im), kTolerance) << modeName(mode);
    for (int c = 0; c < 3; ++c) {
      const int ambient = int(std::nearbyint(255.0 * 0.1 * qc.ambient[c] * kAlbedo[c]));
      for (size_t i = c; i < im.rgba.size(); i += 4) ASSERT_EQ(im.rgba[i], ambient) << modeName(mode);
    }
  }
}

TEST(PhongRender, SpecularOnlyWhereNdotLPositive) {
  // Eye far to the -x side, lights from behind (N.L < 0) and exactly grazing (N.L = 0): the
  // reflection R = 2N(N.L) - L points towards the eye, so an ungated specular would show.
  QuadCase qc{"gate", {dirLight({0.8f, 0.0f, -0.6f}, {0.6f, 0.6f, 0.6f}), dirLight({1, 0, 0}, {0.5f, 0.5f, 0.5f})},
              {-1000, 32, 1}};
  qc.shininess = 4.0f;
  ModelOptions ungated;
  ungated.gate_specular = false;
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    EXPECT_LE(maxColorError(qc, mode, im), kTolerance) << modeName(mode);
    EXPECT_GT(modelDifference(qc, mode, ungated), 20.0) << modeName(mode);
  }
}

TEST(PhongRender, DoubleSidedBackFacesShadeWithTheFlippedNormal) {
  QuadCase qc{"back, double-sided", twoLights(), {40, 24, 80}};
  qc.back = true;
  qc.double_sided = true;
  QuadCase front{"front", twoLights(), {40, 24, 80}};
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    EXPECT_LE(maxColorError(qc, mode, im), kTolerance) << modeName(mode);
    EXPECT_EQ(im.stats.pixels_shaded, uint64_t(kS) * kS) << modeName(mode);
    // Lit like the front face seen from the same side, up to rounding of the other diagonal
    // order (flat: same faces, so identical centroids).
    const Image f = renderQuad(front, mode);
    int differ = 0;
    for (size_t i = 0; i < im.rgba.size(); ++i) differ += std::abs(im.rgba[i] - f.rgba[i]) > 1;
    EXPECT_EQ(differ, 0) << modeName(mode);
  }
}

TEST(PhongRender, SingleSidedBackFacesAreCulledInAuto) {
  QuadCase qc{"back, single-sided", twoLights(), {40, 24, 80}};
  qc.back = true;
  for (Shading mode : kModes) {
    const Image im = renderQuad(qc, mode);
    for (size_t i = 0; i < im.rgba.size(); i += 4) {
      ASSERT_EQ(im.rgba[i], 0);
      ASSERT_EQ(im.rgba[i + 1], 0);
      ASSERT_EQ(im.rgba[i + 2], 0);
      ASSERT_EQ(im.rgba[i + 3], 255);
    }
    EXPECT_EQ(im.stats.pixels_shaded, 0u);
    EXPECT_EQ(im.stats.triangles_culled, 2u);
    // Drawn anyway (CullMode::kNone), the back face keeps its own normal (pointing away from
    // the lights): ambient only.
    QuadCase none = qc;
    none.cull = CullMode::kNone;
    const Image drawn = renderQuad(none, mode);
    EXPECT_EQ(drawn.stats.pixels_shaded, uint64_t(kS) * kS);
    EXPECT_LE(maxColorError(none, mode, drawn), kTolerance) << modeName(mode);
  }
}


// ---------------------------------------------------------------------------------------------
// Normal maps on the quad: uv u = x / kS and v = 1 - y / kS (glTF's v grows down the image,
// so the image's up is world +y), a constant map texel, tangents from generateTangents().

struct NormalMapCase {
  uint8_t texel[3];        // the map's RGB, everywhere
  float scale = 1.0f;
  bool mirror_v = false;   // v = y / kS: the image upside down on the quad
  bool maps = true;        // RenderOptions::normal_maps
};

Scene normalMappedQuad(const QuadCase& qc, const NormalMapCase& nc) {
  Scene s = quadScene(qc);
  Primitive& p = s.meshes[0].primitives[0];
  for (const glm::vec3& c : p.positions)
    p.uv0.push_back({c.x / kS, nc.mirror_v ? c.y / kS : 1.0f - c.y / kS});
  EXPECT_TRUE(generateTangents(p, 0));
  std::vector<uint8_t> rgba;
  for (int i = 0; i < 16; ++i) rgba.insert(rgba.end(), {nc.texel[0], nc.texel[1], nc.texel[2], 255});
  Texture t;
  EXPECT_TRUE(makeTexture(rgba.data(), 4, 4, /*srgb=*/false, false, "normals", &t).ok());
  s.textures.push_back(std::move(t));
  s.materials[0].normal_texture.texture = 0;
  s.materials[0].normal_scale = nc.scale;
  return s;
}

// The shading normal that the map's texel means on the quad (tangent +x, bitangent +y, or -y
// with the image mirrored), in double.
glm::dvec3 mappedNormal(const NormalMapCase& nc) {
  const glm::dvec3 m((nc.texel[0] / 255.0 * 2.0 - 1.0) * nc.scale, (nc.texel[1] / 255.0 * 2.0 - 1.0) * nc.scale,
                     nc.texel[2] / 255.0 * 2.0 - 1.0);
  return glm::normalize(glm::dvec3(m.x, nc.mirror_v ? -m.y : m.y, m.z));
}

// A kS x kS render of scene s from the quad's camera at `eye`.
Image renderQuadImage(const Scene& s, glm::vec3 eye, const RenderOptions& o) {
  Image im;
  im.rgba.assign(size_t(kS) * kS * 4, 0);
  FramebufferView fb;
  fb.color = im.rgba.data();
  fb.width = fb.height = kS;
  fb.row_stride = kS * 4;
  const Status st = render(s, orthoCamera(eye), o, fb, &im.stats);
  EXPECT_TRUE(st.ok()) << st.error;
  return im;
}

// A linear-colour render of scene s with the quad's camera and Phong terms.
Image renderLinearQuad(const Scene& s, const QuadCase& qc, RenderOptions o) {
  o.srgb = false;
  o.phong = phongParams(qc);
  return renderQuadImage(s, qc.eye, o);
}

// Largest |byte - 255 * clamp(expected)| of a Phong render of the quad against the formula
// with shading normal n and exponent n_left on the image's left half, n_right on its right.
double phongFormulaError(const QuadCase& qc, const Image& im, glm::dvec3 n, double n_left, double n_right) {
  const PhongParams k = phongParams(qc);
  const glm::dvec3 albedo(kAlbedo), ia(qc.ambient);
  double worst = 0;
  for (int y = 0; y < kS; ++y)
    for (int x = 0; x < kS; ++x) {
      const TermsD t = phongD(modelLights(qc.lights), k.kd, k.ks, x < kS / 2 ? n_left : n_right, pixelWorld(x, y),
                              n, glm::dvec3(qc.eye));
      const glm::dvec3 want = double(k.ka) * ia * albedo + albedo * t.d + t.s;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(im.px(x, y)[c] - 255.0 * std::clamp(want[c], 0.0, 1.0)));
    }
  return worst;
}

// phongFormulaError of a normal-mapped render against shading normal n.
double normalMapError(const QuadCase& qc, const NormalMapCase& nc, glm::dvec3 n) {
  RenderOptions o;
  o.normal_maps = nc.maps;
  const Image im = renderLinearQuad(normalMappedQuad(qc, nc), qc, o);
  return phongFormulaError(qc, im, n, qc.shininess, qc.shininess);
}

TEST(Tangents, FollowUAndKeepTheMappingsHandedness) {
  for (bool mirror : {false, true}) {
    QuadCase qc{"quad", twoLights(), {40, 24, 80}};
    NormalMapCase nc{{128, 128, 255}};
    nc.mirror_v = mirror;
    const Scene s = normalMappedQuad(qc, nc);
    for (const glm::vec4& t : s.meshes[0].primitives[0].tangents) {
      EXPECT_EQ(t, glm::vec4(1, 0, 0, mirror ? -1 : 1)) << (mirror ? "mirrored" : "plain");
    }
  }
  Primitive none;  // no uv: nothing to derive them from
  none.positions.assign(3, glm::vec3(0));
  none.normals.assign(3, glm::vec3(0, 0, 1));
  none.indices = {0, 1, 2};
  EXPECT_FALSE(generateTangents(none, 0));
  EXPECT_TRUE(none.tangents.empty());
}

TEST(PhongRender, NormalMapTiltsTheNormalInTangentSpace) {
  // Light from the upper right and in front, eye above the middle: a normal tilted to +x or
  // +y (the image's right, its up) turns towards the light.
  const std::vector<Light> lights = {dirLight({0.6f, 0.5f, 0.62f}, {0.9f, 0.9f, 0.9f})};
  QuadCase qc{"mapped", lights, {32, 32, 60}};
  NormalMapCase flat{{128, 128, 255}}, right{{230, 128, 200}}, up{{128, 230, 200}}, up_mirrored = up,
      up_half = up;
  up_mirrored.mirror_v = true;
  up_half.scale = 0.5f;
  for (const NormalMapCase* nc : {&flat, &right, &up, &up_mirrored, &up_half}) {
    const glm::dvec3 n = mappedNormal(*nc);
    EXPECT_LE(normalMapError(qc, *nc, n), kTolerance) << n.x << " " << n.y << " " << n.z;
  }
  // The tilts are real: the formula with the unperturbed normal is far off.
  EXPECT_GT(normalMapError(qc, right, {0, 0, 1}), 20.0);
  EXPECT_GT(normalMapError(qc, up, {0, 0, 1}), 20.0);
  EXPECT_GT(normalMapError(qc, up_mirrored, {0, 0, 1}), 20.0);
  EXPECT_GT(normalMapError(qc, up_half, mappedNormal(up)), 5.0);
  // normal_maps = false: the geometric normal.
  NormalMapCase off = right;
  off.maps = false;
  EXPECT_LE(normalMapError(qc, off, {0, 0, 1}), kTolerance);
}


// ---------------------------------------------------------------------------------------------
// Shininess maps on the quad: a 2x1 map (nearest, clamped) across u = x / kS, so that the left
// half of the image takes texel 0's exponent and the right half texel 1's.

struct ShininessMapCase {
  uint8_t left[4], right[4];  // the two texels, RGBA
  int channel;
  float bias, scale;
};

Scene shininessMappedQuad(const QuadCase& qc, const ShininessMapCase& sc) {
  Scene s = quadScene(qc);
  Primitive& p = s.meshes[0].primitives[0];
  for (const glm::vec3& c : p.positions) p.uv0.push_back({c.x / kS, 1.0f - c.y / kS});
  std::vector<uint8_t> rgba(sc.left, sc.left + 4);
  rgba.insert(rgba.end(), sc.right, sc.right + 4);
  Texture t;
  EXPECT_TRUE(makeTexture(rgba.data(), 2, 1, /*srgb=*/false, false, "shininess", &t).ok());
  s.textures.push_back(std::move(t));
  Material& m = s.materials[0];
  m.shininess_texture.texture = 0;
  m.shininess_texture.sampler = {Wrap::kClampToEdge, Wrap::kClampToEdge, false, false, MipFilter::kNone};
  m.shininess_channel = sc.channel;
  m.shininess_bias = sc.bias;
  m.shininess_scale = sc.scale;
  return s;
}

Image renderShininessQuad(const Scene& s, const QuadCase& qc, Shading mode, RenderPath path) {
  RenderOptions o;
  o.shading = mode;
  o.path = path;
  return renderLinearQuad(s, qc, o);
}

// phongFormulaError with the quad's own normal.
double shininessError(const QuadCase& qc, const Image& im, double n_left, double n_right) {
  return phongFormulaError(qc, im, {0, 0, 1}, n_left, n_right);
}

TEST(PhongRender, ShininessMapSetsTheExponentPerPixel) {
  // A light above the quad's middle, the eye beside it: a highlight wide enough that the
  // exponent shows on both halves.
  QuadCase qc{"shininess", {pointLight({24, 36, 40}, {0.9f, 0.9f, 0.9f}, {1, 0, 0})}, {40, 30, 50}};
  qc.shininess = 32.0f;
  const double n = qc.shininess;
  // A grey exponent map (R): 255 -> n, 64 -> n * 64/255 (not whole: log2 and exp2).
  const ShininessMapCase grey{{255, 0, 0, 255}, {64, 0, 0, 255}, 0, 0.0f, 1.0f};
  // glTF's roughness (G, bias 1, scale -0.8): 0 -> n, 191 -> n * (1 - 0.8 * 191/255).
  const ShininessMapCase rough{{0, 0, 0, 255}, {0, 191, 0, 255}, 1, 1.0f, -0.8f};
  // Alpha (scale 4): 8 -> n * 4 * 8/255 (about 4, not whole), 255 -> 4n = 128 (whole, the
  // largest by repeated squaring).
  const ShininessMapCase alpha{{0, 0, 0, 8}, {0, 0, 0, 255}, 3, 0.0f, 4.0f};
  const double rough_right = n * (1.0 - 0.8 * 191.0 / 255.0), alpha_left = n * 4.0 * 8.0 / 255.0;
  const Scene plain = quadScene(qc);
  for (RenderPath path : {RenderPath::kReference, RenderPath::kFast}) {
    const char* name = path == RenderPath::kFast ? "fast" : "reference";
    const Image unmapped = renderShininessQuad(plain, qc, Shading::kPhong, path);
    EXPECT_LE(shininessError(qc, unmapped, n, n), kTolerance) << name;
    const Image g = renderShininessQuad(shininessMappedQuad(qc, grey), qc, Shading::kPhong, path);
    EXPECT_LE(shininessError(qc, g, n, n * 64.0 / 255.0), kTolerance) << name;
    const Image r = renderShininessQuad(shininessMappedQuad(qc, rough), qc, Shading::kPhong, path);
    EXPECT_LE(shininessError(qc, r, n, rough_right), kTolerance) << name;
    const Image a = renderShininessQuad(shininessMappedQuad(qc, alpha), qc, Shading::kPhong, path);
    EXPECT_LE(shininessError(qc, a, alpha_left, n * 4.0), kTolerance) << name;
    // The exponents are real: the frame's own is far off on the mapped halves.
    EXPECT_GT(shininessError(qc, g, n, n), 20.0) << name;
    EXPECT_GT(shininessError(qc, r, n, n), 20.0) << name;
    // A texel that maps to the frame's exponent gives its very bytes (left halves).
    for (const Image* im : {&g, &r})
      for (int y = 0; y < kS; ++y)
        for (int x = 0; x < kS / 2; ++x)
          ASSERT_EQ(std::memcmp(im->px(x, y), unmapped.px(x, y), 4), 0) << name << " " << x << "," << y;
    // Flat and Gouraud shading light per face or vertex: the map is not read.
    for (Shading mode : {Shading::kFlat, Shading::kGouraud})
      EXPECT_EQ(renderShininessQuad(shininessMappedQuad(qc, grey), qc, mode, path).rgba,
                renderShininessQuad(plain, qc, mode, path).rgba)
          << name << " " << modeName(mode);
  }
}

// ---------------------------------------------------------------------------------------------
// A solid texture on the quad: a 4x4x4 volume read at (s, t, r) = (x, y, 0.3 x + 0.7 y) / kS
// of the world position. Unlit (ka = 1, kd = ks = 0), every pixel shows its sample: nearest,
// the texel of the cell its position falls in; linear, the trilinear blend of the 8 around it
// (8-bit weights: within 1.5 of the blend in double).

TEST(SolidTexture, EveryPixelShowsTheVolumeAtItsPosition) {
  const int kN = 4;
  std::vector<uint8_t> texels;
  for (int z = 0; z < kN; ++z)
    for (int y = 0; y < kN; ++y)
      for (int x = 0; x < kN; ++x) texels.insert(texels.end(), {uint8_t(60 * x + 10), uint8_t(60 * y + 10), uint8_t(60 * z + 10), 255});
  auto texel = [&](int x, int y, int z, int c) {
    auto clamp = [&](int i) { return std::clamp(i, 0, kN - 1); };
    return double(texels[((size_t(clamp(z)) * kN + clamp(y)) * kN + clamp(x)) * 4 + c]);
  };
  glm::mat4 m(0.0f);  // column-major: s = x / kS, t = y / kS, r = (0.3 x + 0.7 y) / kS
  m[0][0] = 1.0f / kS;
  m[1][1] = 1.0f / kS;
  m[0][2] = 0.3f / kS;
  m[1][2] = 0.7f / kS;
  m[3][3] = 1.0f;
  QuadCase qc{"solid", {}, {32, 32, 60}};
  qc.ambient = glm::vec3(1.0f);
  int checked = 0, nearest_differs = 0;
  for (bool linear : {false, true})
    for (RenderPath path : {RenderPath::kReference, RenderPath::kFast})
      for (Shading mode : kModes) {
        Scene sc = quadScene(qc);
        Texture t;
        ASSERT_TRUE(makeVolumeTexture(texels.data(), kN, kN, kN, /*srgb=*/false, "cells", &t).ok());
        sc.textures.push_back(std::move(t));
        Material& mat = sc.materials[0];
        mat.base_color = glm::vec4(1.0f);
        mat.base_color_texture.texture = 0;
        mat.base_color_texture.sampler = {Wrap::kClampToEdge, Wrap::kClampToEdge, linear, linear, MipFilter::kNone,
                                          Wrap::kClampToEdge};
        mat.base_color_texture.projector = m;
        RenderOptions o;
        o.shading = mode;
        o.path = path;
        o.phong.ka = 1.0f;
        o.phong.kd = o.phong.ks = 0.0f;
        o.srgb = false;
        const Image im = renderQuadImage(sc, qc.eye, o);
        int bad = 0;
        for (int y = 0; y < kS; ++y)
          for (int x = 0; x < kS; ++x) {
            const glm::dvec3 w = pixelWorld(x, y);
            const double str[3] = {w.x / kS * kN, w.y / kS * kN, (0.3 * w.x + 0.7 * w.y) / kS * kN};
            bool edge = false;
            int cell[3];
            double f[3];
            for (int i = 0; i < 3; ++i) {
              edge = edge || std::abs(str[i] - std::round(str[i])) < 1e-3;
              cell[i] = int(std::floor(str[i]));
              f[i] = str[i] - 0.5 - std::floor(str[i] - 0.5);
            }
            if (!linear && edge) continue;
            const uint8_t* got = im.px(x, y);
            for (int c = 0; c < 3; ++c) {
              const double near = texel(cell[0], cell[1], cell[2], c);
              double want = near;
              if (linear) {
                const int x0 = int(std::floor(str[0] - 0.5)), y0 = int(std::floor(str[1] - 0.5)),
                          z0 = int(std::floor(str[2] - 0.5));
                want = 0;
                for (int k = 0; k < 8; ++k) {
                  const int dx = k & 1, dy = (k >> 1) & 1, dz = k >> 2;
                  want += (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]) *
                          texel(x0 + dx, y0 + dy, z0 + dz, c);
                }
                nearest_differs += !edge && std::abs(near - want) > 10.0;
              }
              ++checked;
              if (std::abs(got[c] - want) > (linear ? 1.5 : 0.0) && bad++ < 3)
                ADD_FAILURE() << (linear ? "linear " : "nearest ") << modeName(mode) << " pixel (" << x << "," << y
                              << ") channel " << c << " = " << int(got[c]) << ", want " << want;
            }
          }
        EXPECT_EQ(bad, 0) << modeName(mode);
      }
  EXPECT_GT(checked, 60000);
  EXPECT_GT(nearest_differs, 5000);  // the linear filter is really blending
}

TEST(SolidTexture, OnlyBaseColourVolumesUndividedAreAccepted) {
  QuadCase qc{"solid", {}, {32, 32, 60}};
  std::vector<uint8_t> texels(2 * 2 * 2 * 4, 128);
  auto renderWith = [&](auto edit) {
    Scene sc = quadScene(qc);
    for (const glm::vec3& c : sc.meshes[0].primitives[0].positions)
      sc.meshes[0].primitives[0].uv0.push_back({c.x / kS, c.y / kS});
    Texture t;
    EXPECT_TRUE(makeVolumeTexture(texels.data(), 2, 2, 2, false, "v", &t).ok());
    sc.textures.push_back(std::move(t));
    edit(sc.materials[0]);
    std::vector<uint8_t> rgba(size_t(kS) * kS * 4);
    FramebufferView fb;
    fb.color = rgba.data();
    fb.width = fb.height = kS;
    fb.row_stride = kS * 4;
    return render(sc, orthoCamera(qc.eye), RenderOptions{}, fb, nullptr);
  };
  EXPECT_TRUE(renderWith([](Material& m) { m.base_color_texture.texture = 0; }).ok());
  const Status projected = renderWith([](Material& m) {
    m.base_color_texture.texture = 0;
    m.base_color_texture.projected = true;
  });
  EXPECT_NE(projected.error.find("material 0: a volume texture is read at projector * position undivided"),
            std::string::npos)
      << projected.error;
  for (auto map : {&Material::normal_texture, &Material::shininess_texture}) {
    const Status st = renderWith([&](Material& m) { (m.*map).texture = 0; });
    EXPECT_NE(st.error.find("material 0: only the base colour texture can be a volume"), std::string::npos) << st.error;
  }
  // A 2D texture whose depth says volume is refused, not read out of bounds.
  Scene sc = quadScene(qc);
  Texture t;
  ASSERT_TRUE(makeTexture(texels.data(), 2, 2, false, false, "flat", &t).ok());
  t.depth = 3;
  sc.textures.push_back(std::move(t));
  std::vector<uint8_t> rgba(size_t(kS) * kS * 4);
  FramebufferView fb{rgba.data(), kS, kS, size_t(kS) * 4};
  const Status st = render(sc, orthoCamera(qc.eye), RenderOptions{}, fb, nullptr);
  EXPECT_NE(st.error.find("texture 0 is not a volume's layout (use makeVolumeTexture)"), std::string::npos) << st.error;
}

// ---------------------------------------------------------------------------------------------
// Projective texturing on the quad: a projector above it, looking down at an angle, throws an
// 8x8 checkerboard (nearest, clamped) on it. Unlit (ka = 1, kd = ks = 0), every pixel shows the
// texel at (s/q, t/q) of its world position, evaluated here in double.

TEST(ProjectiveTexture, EveryPixelShowsTheTexelItsRayHits) {
  const int kN = 8;
  std::vector<uint8_t> rgba;
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) {
      const uint8_t c = (x + y) % 2 ? 200 : 40;
      rgba.insert(rgba.end(), {c, uint8_t(255 - c), uint8_t(x * 30), 255});
    }
  // bias * perspective * lookAt: x, y in [-1, 1] to u in [0, 1] and v in [1, 0].
  const glm::mat4 bias = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.5f, 0.0f)),
                                    glm::vec3(0.5f, -0.5f, 1.0f));
  const glm::mat4 projector = bias * glm::perspective(glm::radians(70.0f), 1.0f, 1.0f, 200.0f) *
                              glm::lookAt(glm::vec3(20, 10, 45), glm::vec3(34, 36, 0), glm::vec3(0, 1, 0));
  QuadCase qc{"projected", {}, {32, 32, 60}};
  qc.ambient = glm::vec3(1.0f);
  int checked = 0, affine_differs = 0;
  for (Shading mode : kModes) {
    Scene s = quadScene(qc);
    Texture t;
    ASSERT_TRUE(makeTexture(rgba.data(), kN, kN, /*srgb=*/false, false, "checker", &t).ok());
    s.textures.push_back(std::move(t));
    Material& m = s.materials[0];
    m.base_color = glm::vec4(1.0f);
    m.base_color_texture.texture = 0;
    m.base_color_texture.sampler = {Wrap::kClampToEdge, Wrap::kClampToEdge, false, false, MipFilter::kNone};
    m.base_color_texture.projected = true;
    m.base_color_texture.projector = projector;
    std::vector<uint8_t> image(size_t(kS) * kS * 4);
    FramebufferView fb;
    fb.color = image.data();
    fb.width = fb.height = kS;
    fb.row_stride = kS * 4;
    RenderOptions o;
    o.shading = mode;
    o.srgb = false;
    o.phong.ka = 1.0f;
    o.phong.kd = o.phong.ks = 0.0f;
    const Status st = render(s, orthoCamera(qc.eye), o, fb, nullptr);
    ASSERT_TRUE(st.ok()) << st.error;
    // The texel at the pixel's own (s/q, t/q); and, for contrast, at uv interpolated affinely
    // from the corners' s/q, t/q (what dividing per vertex would give).
    const glm::dmat4 pm(projector);
    auto uvAt = [&](glm::dvec3 w) {
      const glm::dvec4 h = pm * glm::dvec4(w, 1.0);
      return glm::dvec2(h.x / h.w, h.y / h.w);
    };
    auto texelOf = [&](glm::dvec2 uv, bool* edge) {
      int c[2];
      for (int i = 0; i < 2; ++i) {
        const double x = uv[i] * kN;
        *edge = *edge || std::abs(x - std::round(x)) < 1e-3;
        c[i] = std::clamp(int(std::floor(x)), 0, kN - 1);
      }
      return &rgba[(size_t(c[1]) * kN + c[0]) * 4];
    };
    int bad = 0;
    for (int y = 0; y < kS; ++y)
      for (int x = 0; x < kS; ++x) {
        const glm::dvec3 w = pixelWorld(x, y);
        bool edge = false;
        const uint8_t* want = texelOf(uvAt(w), &edge);
        // Affine: the lower triangle (c0, c1, c2) has y < x; barycentrics are world-linear here.
        const bool lower = w.y < w.x;
        const glm::dvec3 a = kCorners[0], b = lower ? kCorners[1] : kCorners[2], c = lower ? kCorners[2] : kCorners[3];
        const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        const double lb = ((w.x - a.x) * (c.y - a.y) - (c.x - a.x) * (w.y - a.y)) / area;
        const double lc = ((b.x - a.x) * (w.y - a.y) - (w.x - a.x) * (b.y - a.y)) / area;
        const glm::dvec2 affine = (1 - lb - lc) * uvAt(a) + lb * uvAt(b) + lc * uvAt(c);
        const uint8_t* flat = texelOf(affine, &edge);
        if (edge) continue;
        ++checked;
        affine_differs += std::memcmp(want, flat, 3) != 0;
        const uint8_t* got = &image[(size_t(y) * kS + x) * 4];
        if (std::memcmp(got, want, 3) != 0 && bad++ < 3)
          ADD_FAILURE() << modeName(mode) << " pixel (" << x << "," << y << ") = " << int(got[0]) << " " << int(got[1])
                        << " " << int(got[2]) << ", want " << int(want[0]) << " " << int(want[1]) << " " << int(want[2]);
      }
    EXPECT_EQ(bad, 0) << modeName(mode);
  }
  EXPECT_GT(checked, 3 * kS * kS * 9 / 10);
  EXPECT_GT(affine_differs, 3 * kS * kS / 2);  // the per-pixel division is what the test sees
}

}  // namespace
}  // namespace tessera
