// The Phong illumination model, per RGB channel, summed over lights (DESIGN.md):
//
//   I = Ia*ka*albedo + albedo*D + S
//   D = sum_p f_att,p * Ip * kd * max(N.L, 0)
//   S = sum_p f_att,p * Ip * ks * max(R.V, 0)^n      (only where N.L > 0), R = 2N(N.L) - L
//   f_att = min(1, 1 / (c1 + c2*d + c3*d^2)) for point lights, 1 for directional lights.
//
// phongLight() evaluates D and S at one point; flat shading calls it once per face, Gouraud
// once per vertex, Phong once per pixel. This is the scalar twin of the SIMD shading kernel:
// the operation order here is the contract. Does not allocate.
#pragma once

#include <cstdint>

#include "tessera/simd/detmath.h"

namespace tessera::simd {

struct ShadeLight {
  float position[3];     // point light: world position
  float direction[3];    // directional light: unit vector from the surface towards the light
  float color[3];        // Ip per channel (colour times intensity)
  float attenuation[3];  // c1, c2, c3 (point lights)
  bool directional;
};

struct LightingParams {
  const ShadeLight* lights;
  int32_t light_count;
  float eye[3];
  float kd, ks, shininess;
};

inline float dot3(const float a[3], const float b[3]) {
  return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}

// v / |v|; the zero vector stays zero.
inline void normalize3(float v[3]) {
  const float len = __builtin_sqrtf(dot3(v, v));
  const float inv = len > 0.0f ? 1.0f / len : 0.0f;
  v[0] = v[0] * inv;
  v[1] = v[1] * inv;
  v[2] = v[2] * inv;
}

// Normal mapping (glTF's tangent space, as Khronos' sample viewer): the shading normal from
// unit geometric normal n, the interpolated tangent (xyz, handedness w: the bitangent is
// cross(n, t), negated when w < 0) and the normal map's texel m (RGB in [0, 1], each
// 2m - 1; x and y times scale):
//   t = normalize(tangent.xyz), b = +-cross(n, t),  out = normalize((t x + b y) + n z)
// (the texel's own normalization would change only out's length, which is normalised).
inline void perturbNormal(const float n[3], const float tangent[4], const float m[3], float scale,
                          float out[3]) {
  float t[3] = {tangent[0], tangent[1], tangent[2]};
  normalize3(t);
  float b[3] = {n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]};
  if (tangent[3] < 0.0f)
    for (float& c : b) c = -c;
  const float x = (m[0] * 2.0f - 1.0f) * scale, y = (m[1] * 2.0f - 1.0f) * scale, z = m[2] * 2.0f - 1.0f;
  for (int c = 0; c < 3; ++c) out[c] = (t[c] * x + b[c] * y) + n[c] * z;
  normalize3(out);
}

// A shininess map's Phong exponent at a pixel: shininess * max(bias + scale * m, 0), m the
// map's channel in [0, 1] (a NaN sum gives 0). E.g. bias 0, scale 1: a grey exponent map;
// bias 1, scale -roughness factor: glTF's roughness, smooth surfaces the shiniest.
inline float mappedShininess(float shininess, float m, float bias, float scale) {
  const float s = bias + scale * m;
  return shininess * (s > 0.0f ? s : 0.0f);
}

// D and S (RGB) at world position p with unit normal n.
inline void phongLight(const LightingParams& lp, const float p[3], const float n[3], float d_out[3],
                       float s_out[3]) {
  float v[3] = {lp.eye[0] - p[0], lp.eye[1] - p[1], lp.eye[2] - p[2]};
  normalize3(v);
  float d[3] = {0.0f, 0.0f, 0.0f};
  float s[3] = {0.0f, 0.0f, 0.0f};
  for (int32_t i = 0; i < lp.light_count; ++i) {
    const ShadeLight& light = lp.lights[i];
    float l[3];
    float f_att = 1.0f;
    if (light.directional) {
      l[0] = light.direction[0];
      l[1] = light.direction[1];
      l[2] = light.direction[2];
    } else {
      l[0] = light.position[0] - p[0];
      l[1] = light.position[1] - p[1];
      l[2] = light.position[2] - p[2];
      const float dist2 = dot3(l, l);
      const float dist = __builtin_sqrtf(dist2);
      const float inv = dist > 0.0f ? 1.0f / dist : 0.0f;
      l[0] = l[0] * inv;
      l[1] = l[1] * inv;
      l[2] = l[2] * inv;
      const float att = (light.attenuation[0] + light.attenuation[1] * dist) +
                        light.attenuation[2] * dist2;
      const float f = 1.0f / att;
      f_att = f < 1.0f ? f : 1.0f;  // also 1 for att = 0 (f = +Inf); NaN -> 1
    }
    const float ndotl = dot3(n, l);
    if (!(ndotl > 0.0f)) continue;  // light behind the surface: no diffuse, no specular
    const float two_ndotl = 2.0f * ndotl;
    const float r[3] = {two_ndotl * n[0] - l[0], two_ndotl * n[1] - l[1], two_ndotl * n[2] - l[2]};
    const float rdotv = dot3(r, v);
    const float spec = lp.ks * detPow(rdotv > 0.0f ? rdotv : 0.0f, lp.shininess);
    const float diff = lp.kd * ndotl;
    for (int c = 0; c < 3; ++c) {
      const float fi = f_att * light.color[c];
      d[c] = d[c] + fi * diff;
      s[c] = s[c] + fi * spec;
    }
  }
  for (int c = 0; c < 3; ++c) {
    d_out[c] = d[c];
    s_out[c] = s[c];
  }
}

// The final colour of one channel: Ia*ka*albedo + albedo*D + S (ambient_ka = Ia*ka).
inline float phongCombine(float ambient_ka, float albedo, float d, float s) {
  return (ambient_ka * albedo + albedo * d) + s;
}

}  // namespace tessera::simd
