// Generated texture coordinates: planar, cylindrical and spherical mappings of the positions.
//
// A position p is first taken into the map's frame, q = to_map * (p, 1); then (glTF's uv, v
// growing down the image):
//   planar       u = (q.x + 1) / 2                 v = (1 - q.y) / 2
//   cylindrical  u = atan2(q.x, q.z) / 2pi + 1/2   v = (1 - q.y) / 2       (axis: y)
//   spherical    u = atan2(q.x, q.z) / 2pi + 1/2   v = atan2(|q.xz|, q.y) / pi
// The angles come from detAtan2 below (adds, multiplies, divisions and square roots in
// double, in one order), so the coordinates, and the images, are the same on every machine.
// Per triangle corner, then welded: a triangle across the seam (u jumping by more than 1/2)
// has its small u raised by 1 (REPEAT wrapping then shows no seam), and a corner on the axis
// (where u is undefined) takes the mean u of the triangle's other corners. A vertex whose
// corners end with different uv is copied, one copy per distinct uv, with its other
// attributes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "tessera/scene.h"
#include "vertex_copies.h"

namespace tessera {
namespace {

constexpr double kPi = 3.14159265358979323846;

// atan(t) for |t| <= 1: two half-angle steps, atan(t) = 2 atan(t / (1 + sqrt(1 + t^2))),
// bring |t| below 0.2, where the odd series to t^23 is exact to double rounding.
double detAtan(double t) {
  for (int i = 0; i < 2; ++i) t = t / (1.0 + std::sqrt(1.0 + t * t));
  const double t2 = t * t;
  double sum = 0.0;
  for (int k = 11; k >= 0; --k) sum = sum * t2 + ((k & 1) ? -1.0 : 1.0) / double(2 * k + 1);
  return 4.0 * (t * sum);
}

// atan2(y, x) in (-pi, pi]; 0 for (0, 0).
double detAtan2(double y, double x) {
  if (x == 0.0 && y == 0.0) return 0.0;
  const double ax = std::fabs(x), ay = std::fabs(y);
  double a = ay <= ax ? detAtan(ay / ax) : kPi / 2 - detAtan(ax / ay);
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

bool onAxis(const glm::dvec3& q) { return q.x == 0.0 && q.z == 0.0; }

bool sameBits(const glm::vec2& a, const glm::vec2& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

glm::mat4 uvMapFitting(const Primitive& prim, UvMapping mapping) {
  if (prim.positions.empty()) return glm::mat4(1.0f);
  glm::vec3 lo = prim.positions[0], hi = lo;
  for (const glm::vec3& p : prim.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 centre = (lo + hi) * 0.5f, half = (hi - lo) * 0.5f;
  auto inv = [](float h) { return h > 0.0f && std::isfinite(h) ? 1.0f / h : 1.0f; };
  glm::vec3 scale(inv(half.x), inv(half.y), inv(half.z));
  if (mapping == UvMapping::kCylindrical) scale.x = scale.z = inv(std::max(half.x, half.z));
  if (mapping == UvMapping::kSpherical) scale = glm::vec3(inv(std::max(half.x, std::max(half.y, half.z))));
  glm::mat4 m(1.0f);
  for (int i = 0; i < 3; ++i) {
    m[i][i] = scale[i];
    m[3][i] = -centre[i] * scale[i];
  }
  return m;
}

void generateUvs(Primitive& prim, UvMapping mapping, const glm::mat4& to_map, int texcoord) {
  const size_t n = prim.positions.size();
  std::vector<glm::vec2>& uv = texcoord == 1 ? prim.uv1 : prim.uv0;
  std::vector<glm::dvec3> q(n);
  const glm::dmat4 m(to_map);
  for (size_t i = 0; i < n; ++i) q[i] = glm::dvec3(m * glm::dvec4(glm::dvec3(prim.positions[i]), 1.0));
  auto vertexUv = [&](const glm::dvec3& p) -> glm::dvec2 {
    const double v_linear = (1.0 - p.y) * 0.5;
    if (mapping == UvMapping::kPlanar) return {(p.x + 1.0) * 0.5, v_linear};
    const double u = detAtan2(p.x, p.z) / (2.0 * kPi) + 0.5;
    if (mapping == UvMapping::kCylindrical) return {u, v_linear};
    return {u, detAtan2(std::sqrt(p.x * p.x + p.z * p.z), p.y) / kPi};
  };
  std::vector<glm::vec2> first(n);       // the uv of each vertex's first corner
  std::vector<uint8_t> seen(n, 0);
  std::vector<uint32_t> copy_of;         // the source vertex of each copy
  std::vector<glm::vec2> copy_uv;
  std::vector<std::vector<uint32_t>> copies(n);  // each vertex's copies so far
  std::vector<uint32_t>& idx = prim.indices;
  auto place = [&](uint32_t v, const glm::vec2& c) -> uint32_t {
    if (!seen[v]) {
      seen[v] = 1;
      first[v] = c;
      return v;
    }
    if (sameBits(first[v], c)) return v;
    for (uint32_t k : copies[v])
      if (sameBits(copy_uv[k - n], c)) return k;
    const uint32_t k = uint32_t(n + copy_of.size());
    copy_of.push_back(v);
    copy_uv.push_back(c);
    copies[v].push_back(k);
    return k;
  };
  for (size_t f = 0; f + 2 < idx.size(); f += 3) {
    if (idx[f] >= n || idx[f + 1] >= n || idx[f + 2] >= n) continue;
    glm::dvec2 c[3];
    for (int k = 0; k < 3; ++k) c[k] = vertexUv(q[idx[f + k]]);
    if (mapping != UvMapping::kPlanar) {
      double lo = 2.0, hi = -1.0;
      for (int k = 0; k < 3; ++k)
        if (!onAxis(q[idx[f + k]])) lo = std::fmin(lo, c[k].x), hi = std::fmax(hi, c[k].x);
      if (hi - lo > 0.5)
        for (int k = 0; k < 3; ++k)
          if (!onAxis(q[idx[f + k]]) && c[k].x < 0.5) c[k].x += 1.0;
      for (int k = 0; k < 3; ++k) {
        if (!onAxis(q[idx[f + k]])) continue;
        double sum = 0.0;
        int count = 0;
        for (int j = 0; j < 3; ++j)
          if (!onAxis(q[idx[f + j]])) sum += c[j].x, ++count;
        if (count) c[k].x = sum / count;
      }
    }
    for (int k = 0; k < 3; ++k) idx[f + k] = place(idx[f + k], glm::vec2(c[k]));
  }
  for (size_t i = 0; i < n; ++i)
    if (!seen[i]) first[i] = glm::vec2(vertexUv(q[i]));  // in no triangle: its own uv
  std::vector<glm::vec2>& other = texcoord == 1 ? prim.uv0 : prim.uv1;
  appendCopies(prim.positions, n, copy_of);
  appendCopies(prim.normals, n, copy_of);
  appendCopies(prim.tangents, n, copy_of);
  appendCopies(other, n, copy_of);
  appendCopies(prim.colors, n, copy_of);
  uv = std::move(first);
  uv.insert(uv.end(), copy_uv.begin(), copy_uv.end());
}

}  // namespace tessera
