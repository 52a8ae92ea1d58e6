// Vertex tangents for normal mapping, from the texture coordinates (Lengyel's method).
//
// Per triangle, the directions in which u and v grow on its plane:
//   e1 = p1 - p0, e2 = p2 - p0, (du1, dv1) = uv1 - uv0, (du2, dv2) = uv2 - uv0,
//   r = du1 dv2 - du2 dv1, dP/du = (e1 dv2 - e2 dv1) / r, dP/dv = (e2 du1 - e1 du2) / r,
// summed per vertex index over the triangles that use it (so split vertices stay split). A
// vertex's tangent is dP/du made orthogonal to its normal and normalised; its handedness w is
// +1 when cross(n, t) points along -dP/dv — glTF's uv has v growing down the image, and a
// normal map's +y is up it — and -1 where the mapping is mirrored. Triangles without uv area
// add nothing; a vertex they leave without a direction gets any unit tangent orthogonal to n.
// MikkTSpace, which glTF recommends, gives the same frame on meshes whose uv charts are
// unmirrored and smooth; it differs in how it weights and splits at seams.
#include <cmath>
#include <vector>

#include "tessera/scene.h"

namespace tessera {
namespace {

glm::vec3 normalizedOr(const glm::vec3& v, const glm::vec3& fallback) {
  const float l2 = glm::dot(v, v);
  return l2 > 0.0f && std::isfinite(l2) ? v / std::sqrt(l2) : fallback;
}

// A unit vector orthogonal to unit n: n crossed with the axis it is least aligned with.
glm::vec3 anyOrthogonal(const glm::vec3& n) {
  const glm::vec3 a = std::fabs(n.x) < 0.57735f ? glm::vec3(1, 0, 0)
                      : std::fabs(n.y) < 0.57735f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  return normalizedOr(glm::cross(n, a), glm::vec3(1, 0, 0));
}

}  // namespace

bool generateTangents(Primitive& prim, int texcoord) {
  const std::vector<glm::vec2>& uv = texcoord == 1 ? prim.uv1 : prim.uv0;
  const size_t n = prim.positions.size();
  if (n == 0 || uv.size() != n || prim.normals.size() != n) return false;
  std::vector<glm::vec3> du(n, glm::vec3(0.0f)), dv(n, glm::vec3(0.0f));
  const std::vector<uint32_t>& idx = prim.indices;
  for (size_t f = 0; f + 2 < idx.size(); f += 3) {
    const uint32_t i0 = idx[f], i1 = idx[f + 1], i2 = idx[f + 2];
    if (i0 >= n || i1 >= n || i2 >= n) continue;
    const glm::vec3 e1 = prim.positions[i1] - prim.positions[i0], e2 = prim.positions[i2] - prim.positions[i0];
    const glm::vec2 w1 = uv[i1] - uv[i0], w2 = uv[i2] - uv[i0];
    const float r = w1.x * w2.y - w2.x * w1.y;
    if (!(std::fabs(r) > 0.0f) || !std::isfinite(r)) continue;
    const glm::vec3 s = (e1 * w2.y - e2 * w1.y) / r, t = (e2 * w1.x - e1 * w2.x) / r;
    if (!std::isfinite(glm::dot(s, s)) || !std::isfinite(glm::dot(t, t))) continue;
    for (uint32_t i : {i0, i1, i2}) {
      du[i] += s;
      dv[i] += t;
    }
  }
  prim.tangents.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3 normal = normalizedOr(prim.normals[i], glm::vec3(0, 0, 1));
    const glm::vec3 t = normalizedOr(du[i] - normal * glm::dot(normal, du[i]), anyOrthogonal(normal));
    const float w = glm::dot(glm::cross(normal, t), dv[i]) > 0.0f ? -1.0f : 1.0f;
    prim.tangents[i] = glm::vec4(t, w);
  }
  return true;
}

}  // namespace tessera
