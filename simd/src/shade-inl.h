// Vector twin of shade.h: the Phong illumination model, lane by lane.
#if defined(TESSERA_SIMD_SHADE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_SHADE_INL_H_
#undef TESSERA_SIMD_SHADE_INL_H_
#else
#define TESSERA_SIMD_SHADE_INL_H_
#endif

#include <hwy/highway.h>

#include "detmath-inl.h"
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

// D and S (RGB) at positions p with unit normals n: phongLight() of shade.h per lane.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void PhongLight(D d, const LightingParams& lp, const V p[3], const V n[3], V d_out[3],
                           V s_out[3]) {
  V v[3];
  for (int i = 0; i < 3; ++i) v[i] = hn::Sub(hn::Set(d, lp.eye[i]), p[i]);
  Normalize3(d, v);
  for (int c = 0; c < 3; ++c) d_out[c] = s_out[c] = hn::Zero(d);
  const V one = hn::Set(d, 1.0f);
  for (int32_t li = 0; li < lp.light_count; ++li) {
    const ShadeLight& light = lp.lights[li];
    V l[3];
    V f_att = one;
    if (light.directional) {
      for (int i = 0; i < 3; ++i) l[i] = hn::Set(d, light.direction[i]);
    } else {
      for (int i = 0; i < 3; ++i) l[i] = hn::Sub(hn::Set(d, light.position[i]), p[i]);
      const V dist2 = Dot3(l, l);
      const V dist = hn::Sqrt(dist2);
      const V inv = hn::IfThenElse(hn::Gt(dist, hn::Zero(d)), hn::Div(one, dist), hn::Zero(d));
      for (int i = 0; i < 3; ++i) l[i] = hn::Mul(l[i], inv);
      const V att = hn::Add(hn::Add(hn::Set(d, light.attenuation[0]),
                                    hn::Mul(hn::Set(d, light.attenuation[1]), dist)),
                            hn::Mul(hn::Set(d, light.attenuation[2]), dist2));
      const V f = hn::Div(one, att);
      f_att = hn::IfThenElse(hn::Lt(f, one), f, one);
    }
    const V ndotl = Dot3(n, l);
    const auto lit = hn::Gt(ndotl, hn::Zero(d));
    if (hn::AllFalse(d, lit)) continue;
    const V two_ndotl = hn::Mul(hn::Set(d, 2.0f), ndotl);
    V r[3];
    for (int i = 0; i < 3; ++i) r[i] = hn::Sub(hn::Mul(two_ndotl, n[i]), l[i]);
    const V rdotv = Dot3(r, v);
    const V spec = hn::Mul(hn::Set(d, lp.ks),
                           Pow(d, hn::IfThenElse(hn::Gt(rdotv, hn::Zero(d)), rdotv, hn::Zero(d)),
                               lp.shininess));
    const V diff = hn::Mul(hn::Set(d, lp.kd), ndotl);
    for (int c = 0; c < 3; ++c) {
      const V fi = hn::Mul(f_att, hn::Set(d, light.color[c]));
      d_out[c] = hn::IfThenElse(lit, hn::Add(d_out[c], hn::Mul(fi, diff)), d_out[c]);
      s_out[c] = hn::IfThenElse(lit, hn::Add(s_out[c], hn::Mul(fi, spec)), s_out[c]);
    }
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_SHADE_INL_H_
