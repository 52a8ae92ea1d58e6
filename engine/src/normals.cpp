// Vertex normals with a crease angle, and the world-space bounds of a scene.
//
// generateNormals, for crease < 180 degrees: for each corner (face f, vertex v), the normal is
// the normalised sum of the unnormalised face normals (|n| = 2 * area, so the sum is
// area-weighted) of the faces incident to v whose unit normal is within the crease angle of
// f's. Corners of v that end up with bit-identical normals share one vertex; every other
// distinct normal gets a copy of v. Faces incident to v are grouped by identical unit normal
// first, so a big planar fan costs O(degree log degree), not O(degree^2).
// At 180 degrees or more: the plain smooth normals, no split.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tessera/scene.h"
#include "vertex_copies.h"

namespace tessera {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kPi = 3.14159265358979323846;

bool usable(const glm::vec3& v, float* len2) {
  const float l2 = v.x * v.x + v.y * v.y + v.z * v.z;
  *len2 = l2;
  return l2 > 0.0f && std::isfinite(l2);
}

glm::vec3 normalizedOrZ(const glm::vec3& v) {
  float l2;
  if (!usable(v, &l2)) return glm::vec3(0.0f, 0.0f, 1.0f);
  return v / std::sqrt(l2);
}

bool lessVec(const glm::vec3& a, const glm::vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

}  // namespace

void generateNormals(Primitive& prim, float crease_degrees) {
  const size_t vertex_count = prim.positions.size();
  const size_t face_count = prim.indices.size() / 3;
  const std::vector<glm::vec3>& pos = prim.positions;
  std::vector<uint32_t>& idx = prim.indices;

  // Face normals; faces with zero area, non-finite normals or out-of-range indices are
  // degenerate and contribute nothing.
  std::vector<glm::vec3> face_n(face_count);
  std::vector<glm::vec3> face_u(face_count);
  std::vector<uint8_t> valid(face_count, 0);
  for (size_t f = 0; f < face_count; ++f) {
    const uint32_t a = idx[3 * f], b = idx[3 * f + 1], c = idx[3 * f + 2];
    if (a >= vertex_count || b >= vertex_count || c >= vertex_count) continue;
    const glm::vec3 n = glm::cross(pos[b] - pos[a], pos[c] - pos[a]);
    float l2;
    if (!usable(n, &l2)) continue;
    face_n[f] = n;
    face_u[f] = n / std::sqrt(l2);
    valid[f] = 1;
  }

  if (!(crease_degrees < 180.0f)) {  // 180+ (and NaN): fully smooth
    std::vector<glm::vec3> sum(vertex_count, glm::vec3(0.0f));
    for (size_t f = 0; f < face_count; ++f) {
      if (!valid[f]) continue;
      for (int k = 0; k < 3; ++k) sum[idx[3 * f + k]] += face_n[f];
    }
    prim.normals.resize(vertex_count);
    for (size_t v = 0; v < vertex_count; ++v) prim.normals[v] = normalizedOrZ(sum[v]);
    return;
  }
  const float cos_crease =
      crease_degrees <= 0.0f ? 1.0f
                             : static_cast<float>(std::cos(double(crease_degrees) * kPi / 180.0));

  // CSR vertex -> incident valid faces, in face order. A valid face has 3 distinct indices
  // (a repeated index would make it zero-area).
  std::vector<uint32_t> offsets(vertex_count + 1, 0);
  for (size_t f = 0; f < face_count; ++f) {
    if (!valid[f]) continue;
    for (int k = 0; k < 3; ++k) ++offsets[idx[3 * f + k] + 1];
  }
  for (size_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  std::vector<uint32_t> slot_face(offsets[vertex_count]);
  std::vector<uint32_t> corner_slot(3 * face_count, kNone);
  {
    std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (size_t f = 0; f < face_count; ++f) {
      if (!valid[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t s = cursor[idx[3 * f + k]]++;
        slot_face[s] = static_cast<uint32_t>(f);
        corner_slot[3 * f + k] = s;
      }
    }
  }

  prim.normals.assign(vertex_count, glm::vec3(0.0f, 0.0f, 1.0f));
  std::vector<uint32_t> slot_vertex(slot_face.size());
  std::vector<uint32_t> copy_of;        // source vertex of each appended vertex
  std::vector<glm::vec3> copy_normal;   // its normal

  // Per-vertex scratch, reused.
  std::vector<uint32_t> order;          // slots sorted by unit normal
  std::vector<uint32_t> group_of;       // slot - begin -> group
  std::vector<glm::vec3> group_unit, group_sum, group_result;
  std::vector<uint32_t> group_vertex;
  std::vector<uint32_t> assigned;       // groups that own an output vertex, in order

  for (size_t v = 0; v < vertex_count; ++v) {
    const uint32_t begin = offsets[v], end = offsets[v + 1];
    const uint32_t degree = end - begin;
    if (degree == 0) continue;  // unused or only in degenerate faces: (0, 0, 1)
    if (degree == 1) {
      prim.normals[v] = normalizedOrZ(face_n[slot_face[begin]]);
      slot_vertex[begin] = static_cast<uint32_t>(v);
      continue;
    }
    // Group the incident faces by identical unit normal.
    order.resize(degree);
    for (uint32_t i = 0; i < degree; ++i) order[i] = begin + i;
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      const glm::vec3& ua = face_u[slot_face[a]];
      const glm::vec3& ub = face_u[slot_face[b]];
      if (ua != ub) return lessVec(ua, ub);
      return a < b;
    });
    group_of.resize(degree);
    group_unit.clear();
    group_sum.clear();
    for (uint32_t i = 0; i < degree; ++i) {
      const uint32_t f = slot_face[order[i]];
      if (group_unit.empty() || group_unit.back() != face_u[f]) {
        group_unit.push_back(face_u[f]);
        group_sum.push_back(glm::vec3(0.0f));
      }
      group_sum.back() += face_n[f];
      group_of[order[i] - begin] = static_cast<uint32_t>(group_unit.size() - 1);
    }
    const size_t groups = group_unit.size();
    group_result.resize(groups);
    for (size_t g = 0; g < groups; ++g) {
      glm::vec3 sum(0.0f);
      for (size_t h = 0; h < groups; ++h) {
        if (h == g || glm::dot(group_unit[g], group_unit[h]) >= cos_crease) sum += group_sum[h];
      }
      group_result[g] = normalizedOrZ(sum);
    }
    // Output vertices in order of first use; identical results share one.
    group_vertex.assign(groups, kNone);
    assigned.clear();
    for (uint32_t s = begin; s < end; ++s) {
      const uint32_t g = group_of[s - begin];
      if (group_vertex[g] == kNone) {
        for (uint32_t other : assigned) {
          if (group_result[other] == group_result[g]) {
            group_vertex[g] = group_vertex[other];
            break;
          }
        }
      }
      if (group_vertex[g] == kNone) {
        if (assigned.empty()) {
          group_vertex[g] = static_cast<uint32_t>(v);
          prim.normals[v] = group_result[g];
        } else {
          group_vertex[g] = static_cast<uint32_t>(vertex_count + copy_of.size());
          copy_of.push_back(static_cast<uint32_t>(v));
          copy_normal.push_back(group_result[g]);
        }
        assigned.push_back(g);
      }
      slot_vertex[s] = group_vertex[g];
    }
  }

  if (copy_of.empty()) return;
  // Degenerate faces keep their original indices (the vertex's first normal).
  for (size_t c = 0; c < corner_slot.size(); ++c) {
    if (corner_slot[c] != kNone) idx[c] = slot_vertex[corner_slot[c]];
  }
  appendCopies(prim.positions, vertex_count, copy_of);
  appendCopies(prim.tangents, vertex_count, copy_of);
  appendCopies(prim.uv0, vertex_count, copy_of);
  appendCopies(prim.uv1, vertex_count, copy_of);
  appendCopies(prim.colors, vertex_count, copy_of);
  prim.normals.insert(prim.normals.end(), copy_normal.begin(), copy_normal.end());
}

bool sceneBounds(const Scene& scene, glm::vec3* lo, glm::vec3* hi) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  glm::vec3 mn(kInf), mx(-kInf);
  bool any = false;
  for (const Instance& inst : scene.instances) {
    if (inst.mesh < 0 || static_cast<size_t>(inst.mesh) >= scene.meshes.size()) continue;
    const glm::mat4& m = inst.world;
    for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
      if (prim.indices.size() < 3) continue;  // draws nothing
      for (const glm::vec3& p : prim.positions) {
        // Instance matrices are affine (glTF node transforms).
        const glm::vec3 w = glm::vec3(m[0]) * p.x + glm::vec3(m[1]) * p.y +
                            glm::vec3(m[2]) * p.z + glm::vec3(m[3]);
        if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) continue;
        mn = glm::min(mn, w);
        mx = glm::max(mx, w);
        any = true;
      }
    }
  }
  if (!any) mn = mx = glm::vec3(0.0f);
  if (lo != nullptr) *lo = mn;
  if (hi != nullptr) *hi = mx;
  return any;
}

}  // namespace tessera
