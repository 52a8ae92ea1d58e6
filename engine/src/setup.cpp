// Triangle setup: perspective divide, viewport, snap to 16.8 fixed point; orientation,
// culling, edge functions with the top-left rule and the bounding box (simd::setupEdges,
// shared with the fast path's batch cull); plane equations.
// A triangle that covers no pixel centre never reaches the rasterizer.
#include <algorithm>
#include <cstring>

#include "pipeline.h"

namespace tessera::pipeline {
namespace {

// Round-half-to-even of v * 256. Clipping keeps v within the guard band (W/2 +- 16384);
// the clamp is the last line of defence for the fixed-point range (NaN -> low bound).
int32_t snap(float v) {
  v = v > -32768.0f ? v : -32768.0f;
  v = v < 49152.0f ? v : 49152.0f;
  const double d = double(v * 256.0f);
  return int32_t((d + 6755399441055744.0) - 6755399441055744.0);  // 1.5 * 2^52
}

}  // namespace

void projectVertex(const Frame& f, ClipVertex* v) {
  const float q = 1.0f / v->pos[3];
  const float half_w = float(f.width) * 0.5f, half_h = float(f.height) * 0.5f;
  const float sx = (v->pos[0] * q) * half_w + half_w;
  const float sy = half_h - (v->pos[1] * q) * half_h;  // row 0 at the top
  v->sx = snap(sx);
  v->sy = snap(sy);
  v->z = (v->pos[2] * q) * 0.5f + 0.5f;
  v->q = q;
}

simd::CullParams cullParams(const Frame& frame, const Draw& draw) {
  return {frame.width, frame.height, draw.cull_back, draw.mirrored};
}

uint32_t varyingMask(const Frame& frame, const Draw& draw) {
  auto bits = [](int first, int count) { return ((1u << count) - 1u) << first; };
  uint32_t m = 0;
  if (frame.shading == Shading::kPhong) m |= bits(kWorldPos, 3) | bits(kNormal, 3);
  if (frame.shading == Shading::kGouraud)
    m |= bits(kGouraudFront, 6) | (draw.flip_back_normals ? bits(kGouraudBack, 6) : 0u);
  if (draw.texture >= 0)
    m |= draw.projected ? bits(projectedSlot(frame), 3) : bits(draw.texcoord == 0 ? kUv0 : kUv1, 2);
  if (draw.normal_texture >= 0) m |= bits(kTangent, 4) | bits(draw.normal_texcoord == 0 ? kUv0 : kUv1, 2);
  if (draw.shininess_texture >= 0) m |= bits(draw.shininess_texcoord == 0 ? kUv0 : kUv1, 2);
  if (draw.has_color) m |= bits(kColor, 4);
  return m;
}

VaryingList varyingList(uint32_t mask) {
  VaryingList list;
  for (int k = 0; k < kVaryingCount; ++k)
    if (mask & (1u << k)) list.slots[list.count++] = uint8_t(k);
  return list;
}

void setupRecord(const ClipVertex& v, const VaryingList& list, float* out) {
  std::memcpy(out, &v.sx, 4);
  std::memcpy(out + 1, &v.sy, 4);
  out[2] = v.z;
  out[3] = v.q;
  for (uint32_t k = 0; k < list.count; ++k) out[simd::kSetupHead + k] = v.v[list.slots[k]] * v.q;
}

bool setupTriangle(const Frame& frame, const Draw& draw, const float* a, const float* b, const float* c,
                   const VaryingList& list, TriangleSetup* out, bool covers_a_centre) {
  const float* const r[3] = {a, b, c};
  return simd::setupRecordTriangle(r, list.slots, list.count, cullParams(frame, draw), !covers_a_centre, out);
}

bool setupTriangle(const Frame& frame, const Draw& draw, const ClipVertex& a,
                   const ClipVertex& b, const ClipVertex& c, const VaryingList& list,
                   TriangleSetup* out, bool covers_a_centre) {
  float r[3][simd::kSetupHead + kVaryingCount];
  setupRecord(a, list, r[0]);
  setupRecord(b, list, r[1]);
  setupRecord(c, list, r[2]);
  return setupTriangle(frame, draw, r[0], r[1], r[2], list, out, covers_a_centre);
}

size_t setupRecordTriangles(const Frame& frame, const Draw& draw, const SetupVertices& verts, const VaryingList& list,
                            const simd::TriangleVertices* tris, size_t n, TriangleSetup* out, uint8_t* kept) {
  const simd::SetupRecords s = {verts.records, verts.stride, uint32_t(verts.first_vertex), list.slots, list.count};
  if (verts.kernels) return verts.kernels->setup_triangles(s, tris, n, cullParams(frame, draw), out, kept);
  return simd::setupTriangles(s, tris, n, cullParams(frame, draw), out, kept);
}

size_t setupTriangle(const Frame& frame, const Draw& draw, const SetupVertices& verts, const VaryingList& list,
                     const uint32_t* tri_vertices, uint8_t code, TriangleSetup* out, SetupCounts* counts) {
  ++counts->in;
  if (code == simd::kCullDrop) {
    ++counts->culled;
    return 0;
  }
  const size_t vi[3] = {tri_vertices[0] - verts.first_vertex, tri_vertices[1] - verts.first_vertex,
                        tri_vertices[2] - verts.first_vertex};
  // The cull has seen every outcode of a kCullSetup triangle clear: clipTriangle's answer.
  const bool inside = code == simd::kCullSetup;
  if (!verts.full && inside) {  // set-up records: flat shading is never drawn from them
    const simd::TriangleVertices tri = {0, {tri_vertices[0], tri_vertices[1], tri_vertices[2]}};
    uint8_t drawn;
    setupRecordTriangles(frame, draw, verts, list, &tri, 1, out, &drawn);
    ++(drawn ? counts->drawn : counts->culled);
    return drawn;
  }
  ClipVertex again[3];  // without full vertices, the clipper's are transformed again
  const ClipVertex* tri[3];
  for (int k = 0; k < 3; ++k) {
    if (verts.full) {
      tri[k] = &verts.full[vi[k]];
      continue;
    }
    const size_t v = vi[k] + verts.first_vertex;
    transformVertices(frame, draw, v, v + 1, &again[k], verts.kernels);
    tri[k] = &again[k];
  }
  ClipVertex poly[kMaxClipVertices];
  bool clipped = false;
  const int corners = inside ? 3 : clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
  if (clipped) ++counts->clipped;
  size_t n = 0;
  float flat[2][6];  // flat lighting (D, S) of this face, front and back side
  bool flat_done[2] = {false, false};
  for (int k = 1; k + 1 < corners; ++k) {  // the clipped polygon as a fan
    const ClipVertex& a = clipped ? poly[0] : *tri[0];
    const ClipVertex& b = clipped ? poly[k] : *tri[1];
    const ClipVertex& c = clipped ? poly[k + 1] : *tri[2];
    TriangleSetup& setup = out[n];
    // The cull kernel has already tested an unclipped triangle's centres.
    if (!setupTriangle(frame, draw, a, b, c, list, &setup, inside)) continue;
    if (frame.shading == Shading::kFlat) {  // once per face, from the unclipped triangle
      const int side = setup.back_facing ? 1 : 0;
      if (!flat_done[side]) faceLighting(frame, draw, tri, side, flat[side], flat[side] + 3);
      flat_done[side] = true;
      for (int i = 0; i < 3; ++i) {
        setup.flat_d[i] = flat[side][i];
        setup.flat_s[i] = flat[side][3 + i];
      }
    }
    ++n;
  }
  counts->drawn += n;
  if (n == 0) ++counts->culled;
  return n;
}

size_t setupTriangles(const Frame& frame, const Draw& draw, const SetupVertices& verts, size_t first,
                      size_t last, TriangleSetup* out, size_t capacity, size_t* count,
                      SetupCounts* counts, const uint8_t* codes) {
  const VaryingList list = varyingList(varyingMask(frame, draw));
  size_t n = 0;
  size_t t = first;
  for (; t < last; ++t) {
    // Without codes, every triangle is one the clipper decides.
    const uint8_t code = codes ? codes[t - first] : uint8_t(simd::kCullClip);
    if (n + setupSlots(code) > capacity) break;
    n += setupTriangle(frame, draw, verts, list, draw.prim->indices.data() + 3 * t, code, out + n, counts);
  }
  *count = n;
  return t;
}

}  // namespace tessera::pipeline
