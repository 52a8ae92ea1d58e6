// Vector twin of shade.h: the Phong illumination model, lane by lane.
#if defined(TESSERA_SIMD_SHADE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_SHADE_INL_H_
#undef TESSERA_SIMD_SHADE_INL_H_
#else
#define TESSERA_SIMD_SHADE_INL_H_
#endif

#include <cstddef>
#include <cstring>

#include <hwy/highway.h>

#include "color-inl.h"
#include "detmath-inl.h"
#include "tessera/simd/arrays.h"
#include "tessera/simd/shade.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class V>
HWY_INLINE V Dot3(const V a[3], const V b[3]) {
  return hn::Add(hn::Add(hn::Mul(a[0], b[0]), hn::Mul(a[1], b[1])), hn::Mul(a[2], b[2]));
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE void Normalize3(D d, V v[3]) {
  const V len = hn::Sqrt(Dot3(v, v));
  const V inv = hn::IfThenElse(hn::Gt(len, hn::Zero(d)), hn::Div(hn::Set(d, 1.0f), len), hn::Zero(d));
  for (int i = 0; i < 3; ++i) v[i] = hn::Mul(v[i], inv);
}

// perturbNormal() of shade.h per lane.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void PerturbNormal(D d, const V n[3], const V tangent[4], const V m[3], float scale, V out[3]) {
  V t[3] = {tangent[0], tangent[1], tangent[2]};
  Normalize3(d, t);
  V b[3] = {hn::Sub(hn::Mul(n[1], t[2]), hn::Mul(n[2], t[1])), hn::Sub(hn::Mul(n[2], t[0]), hn::Mul(n[0], t[2])),
            hn::Sub(hn::Mul(n[0], t[1]), hn::Mul(n[1], t[0]))};
  const auto flip = hn::Lt(tangent[3], hn::Zero(d));
  for (V& c : b) c = hn::IfThenElse(flip, hn::Neg(c), c);
  const V two = hn::Set(d, 2.0f), one = hn::Set(d, 1.0f), k = hn::Set(d, scale);
  const V x = hn::Mul(hn::Sub(hn::Mul(m[0], two), one), k), y = hn::Mul(hn::Sub(hn::Mul(m[1], two), one), k);
  const V z = hn::Sub(hn::Mul(m[2], two), one);
  for (int c = 0; c < 3; ++c) out[c] = hn::Add(hn::Add(hn::Mul(t[c], x), hn::Mul(b[c], y)), hn::Mul(n[c], z));
  Normalize3(d, out);
}

// mappedShininess() of shade.h per lane.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V MappedShininess(D d, float shininess, V m, float bias, float scale) {
  const V s = hn::Add(hn::Set(d, bias), hn::Mul(hn::Set(d, scale), m));
  return hn::Mul(hn::Set(d, shininess), ClampLow(s, hn::Zero(d)));
}

// D and S (RGB) at positions p with unit normals n: phongLight() of shade.h per lane. pow is
// PowOf(lp.shininess), made by the caller once for many vectors (its cutoff is a division
// and a scalar exp2: made per vector, they were 6 % of a textured frame's resolve), or a
// shininess map's PowLanesOf (then lp.shininess is not read).
template <class D, class Pow, class V = hn::Vec<D>>
HWY_INLINE void PhongLight(D d, const LightingParams& lp, const Pow& pow, const V p[3], const V n[3],
                           V d_out[3], V s_out[3]) {
  const V one = hn::Set(d, 1.0f);
  // The view vector, normalised as Normalize3 does; its squared length and length are kept
  // for a point light at the eye (the default light for files), whose light vector is then
  // the same bits: the same subtractions, dot product, square root and division.
  V v[3];
  for (int i = 0; i < 3; ++i) v[i] = hn::Sub(hn::Set(d, lp.eye[i]), p[i]);
  const V eye_dist2 = Dot3(v, v);
  const V eye_dist = hn::Sqrt(eye_dist2);
  const V eye_inv = hn::IfThenElse(hn::Gt(eye_dist, hn::Zero(d)), hn::Div(one, eye_dist), hn::Zero(d));
  for (int i = 0; i < 3; ++i) v[i] = hn::Mul(v[i], eye_inv);
  for (int c = 0; c < 3; ++c) d_out[c] = s_out[c] = hn::Zero(d);
  for (int32_t li = 0; li < lp.light_count; ++li) {
    const ShadeLight& light = lp.lights[li];
    V l[3];
    V f_att = one;
    if (light.directional) {
      for (int i = 0; i < 3; ++i) l[i] = hn::Set(d, light.direction[i]);
    } else {
      V dist2, dist;
      if (std::memcmp(light.position, lp.eye, sizeof(lp.eye)) == 0) {  // bit for bit
        for (int i = 0; i < 3; ++i) l[i] = v[i];
        dist2 = eye_dist2;
        dist = eye_dist;
      } else {
        for (int i = 0; i < 3; ++i) l[i] = hn::Sub(hn::Set(d, light.position[i]), p[i]);
        dist2 = Dot3(l, l);
        dist = hn::Sqrt(dist2);
        const V inv = hn::IfThenElse(hn::Gt(dist, hn::Zero(d)), hn::Div(one, dist), hn::Zero(d));
        for (int i = 0; i < 3; ++i) l[i] = hn::Mul(l[i], inv);
      }
      // No attenuation (1, 0, 0, the default) gives f_att = 1 in every lane without the
      // division: att is 1 where dist is finite, NaN (0 * Inf) where not, and min(1, 1/att)
      // is 1 for both.
      const float* c = light.attenuation;
      if (!(c[0] == 1.0f && c[1] == 0.0f && c[2] == 0.0f)) {
        const V att = hn::Add(hn::Add(hn::Set(d, c[0]), hn::Mul(hn::Set(d, c[1]), dist)),
                              hn::Mul(hn::Set(d, c[2]), dist2));
        const V f = hn::Div(one, att);
        f_att = ClampHigh(f, one);
      }
    }
    const V ndotl = Dot3(n, l);
    const auto lit = hn::Gt(ndotl, hn::Zero(d));
    if (hn::AllFalse(d, lit)) continue;
    const V two_ndotl = hn::Mul(hn::Set(d, 2.0f), ndotl);
    V r[3];
    for (int i = 0; i < 3; ++i) r[i] = hn::Sub(hn::Mul(two_ndotl, n[i]), l[i]);
    const V rdotv = Dot3(r, v);
    const V x = ClampLow(rdotv, hn::Zero(d));
    const V spec = hn::Mul(hn::Set(d, lp.ks), pow(d, x));
    const V diff = hn::Mul(hn::Set(d, lp.kd), ndotl);
    for (int c = 0; c < 3; ++c) {
      const V fi = hn::Mul(f_att, hn::Set(d, light.color[c]));
      d_out[c] = hn::IfThenElse(lit, hn::Add(d_out[c], hn::Mul(fi, diff)), d_out[c]);
      s_out[c] = hn::IfThenElse(lit, hn::Add(s_out[c], hn::Mul(fi, spec)), s_out[c]);
    }
  }
}

// phongCombine() per lane: (Ia*ka * albedo + albedo * D) + S.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V PhongCombine(D d, float ambient_ka, V albedo, V dl, V sl) {
  return hn::Add(hn::Add(hn::Mul(hn::Set(d, ambient_ka), albedo), hn::Mul(albedo, dl)), sl);
}

// ---- array form (arrays.h: shadeArrayTwin)
template <class D>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> ShadeFragments(D d, const ShadeArrays& in, const PowOf& pow,
                                                          const float* const* planes, size_t i) {
  using V = hn::Vec<D>;
  const V pos[3] = {hn::LoadU(d, planes[0] + i), hn::LoadU(d, planes[1] + i), hn::LoadU(d, planes[2] + i)};
  V n[3] = {hn::LoadU(d, planes[3] + i), hn::LoadU(d, planes[4] + i), hn::LoadU(d, planes[5] + i)};
  Normalize3(d, n);
  V dl[3], sl[3], color[3];
  PhongLight(d, *in.lighting, pow, pos, n, dl, sl);
  for (int c = 0; c < 3; ++c)
    color[c] = PhongCombine(d, in.ambient_ka[c], hn::LoadU(d, planes[6 + c] + i), dl[c], sl[c]);
  return PackRgb8(d, in.srgb, color);
}

HWY_NOINLINE void ShadeArray(const ShadeArrays& in, size_t count, uint32_t* rgba) {
  const hn::ScalableTag<float> d;
  const hn::RebindToUnsigned<decltype(d)> du;
  constexpr size_t kLanes = HWY_MAX_BYTES / sizeof(float);  // lanes of this target, at most
  const size_t n = hn::Lanes(d);
  const float* planes[9] = {in.position[0], in.position[1], in.position[2], in.normal[0], in.normal[1],
                            in.normal[2],   in.albedo[0],   in.albedo[1],   in.albedo[2]};
  const PowOf pow(in.lighting->shininess);
  size_t i = 0;
  for (; i + n <= count; i += n) hn::StoreU(ShadeFragments(d, in, pow, planes, i), du, rgba + i);
  if (i == count) return;
  // The last partial vector from zero-padded copies.
  const size_t rest = count - i;
  HWY_ALIGN float pad[9][kLanes] = {};
  const float* padded[9];
  for (int p = 0; p < 9; ++p) {
    for (size_t k = 0; k < rest; ++k) pad[p][k] = planes[p][i + k];
    padded[p] = pad[p];
  }
  HWY_ALIGN uint32_t lanes[kLanes];
  hn::Store(ShadeFragments(d, in, pow, padded, 0), du, lanes);
  for (size_t k = 0; k < rest; ++k) rgba[i + k] = lanes[k];
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_SHADE_INL_H_
