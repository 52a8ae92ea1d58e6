// Triangle setup: perspective divide, viewport, snap to 16.8 fixed point; orientation,
// culling, edge functions with the top-left rule and the bounding box (simd::setupEdges,
// shared with the fast path's batch cull); plane equations.
// A triangle that covers no pixel centre never reaches the rasterizer.
#include <algorithm>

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

// Plane through (0,0,a0), (dx1,dy1,a0+da1), (dx2,dy2,a0+da2) in pixels relative to vertex 0.
Plane makePlane(float a0, float da1, float da2, float dx1, float dy1, float dx2, float dy2,
                float inv_area) {
  return {a0, (da1 * dy2 - da2 * dy1) * inv_area, (da2 * dx1 - da1 * dx2) * inv_area};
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
  if (draw.texture >= 0) m |= bits(draw.texcoord == 0 ? kUv0 : kUv1, 2);
  if (draw.has_color) m |= bits(kColor, 4);
  return m;
}

bool setupTriangle(const Frame& frame, const Draw& draw, const ClipVertex& a,
                   const ClipVertex& b, const ClipVertex& c, uint32_t attr_mask,
                   TriangleSetup* out, bool covers_a_centre) {
  const int32_t x[3] = {a.sx, b.sx, c.sx}, y[3] = {a.sy, b.sy, c.sy};
  bool swapped;
  if (!simd::setupEdges(x, y, cullParams(frame, draw), out, &swapped)) return false;
  if (!covers_a_centre && simd::missesEveryCentre(*out)) return false;
  TriangleSetup& t = *out;
  const ClipVertex* v[3] = {&a, swapped ? &c : &b, swapped ? &b : &c};
  const float q[3] = {v[0]->q, v[1]->q, v[2]->q};
  const float scale = 1.0f / 256.0f;
  t.origin_x = float(t.x[0]) * scale;
  t.origin_y = float(t.y[0]) * scale;
  const float dx1 = float(t.x[1] - t.x[0]) * scale, dy1 = float(t.y[1] - t.y[0]) * scale;
  const float dx2 = float(t.x[2] - t.x[0]) * scale, dy2 = float(t.y[2] - t.y[0]) * scale;
  const float inv_area = 65536.0f / float(t.area2);
  t.z = makePlane(v[0]->z, v[1]->z - v[0]->z, v[2]->z - v[0]->z, dx1, dy1, dx2, dy2, inv_area);
  t.inv_w = makePlane(q[0], q[1] - q[0], q[2] - q[0], dx1, dy1, dx2, dy2, inv_area);
  for (int k = 0; k < kVaryingCount; ++k) {
    if (!(attr_mask & (1u << k))) continue;
    const float a0 = v[0]->v[k] * q[0], a1 = v[1]->v[k] * q[1], a2 = v[2]->v[k] * q[2];
    t.attr[k] = makePlane(a0, a1 - a0, a2 - a0, dx1, dy1, dx2, dy2, inv_area);
  }
  return true;
}

size_t setupTriangles(const Frame& frame, const Draw& draw, const ClipVertex* verts,
                      size_t first_vertex, size_t first, size_t last, TriangleSetup* out, size_t capacity,
                      size_t* count, SetupCounts* counts, const uint8_t* codes) {
  const uint32_t mask = varyingMask(frame, draw);
  const uint32_t* idx = draw.prim->indices.data();
  size_t n = 0;
  size_t t = first;
  for (; t < last; ++t) {
    // Without codes, every triangle is one the clipper decides.
    const uint8_t code = codes ? codes[t - first] : uint8_t(simd::kCullClip);
    if (n + setupSlots(code) > capacity) break;
    ++counts->in;
    if (code == simd::kCullDrop) {
      ++counts->culled;
      continue;
    }
    const ClipVertex* tri[3] = {&verts[idx[3 * t] - first_vertex], &verts[idx[3 * t + 1] - first_vertex],
                                &verts[idx[3 * t + 2] - first_vertex]};
    ClipVertex poly[kMaxClipVertices];
    bool clipped = false;
    // The cull has seen every outcode of a kCullSetup triangle clear: clipTriangle's answer.
    const bool inside = code == simd::kCullSetup;
    const int corners = inside ? 3 : clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
    if (clipped) ++counts->clipped;
    const size_t before = n;
    float flat[2][6];  // flat lighting (D, S) of this face, front and back side
    bool flat_done[2] = {false, false};
    for (int k = 1; k + 1 < corners; ++k) {  // the clipped polygon as a fan
      const ClipVertex& a = clipped ? poly[0] : *tri[0];
      const ClipVertex& b = clipped ? poly[k] : *tri[1];
      const ClipVertex& c = clipped ? poly[k + 1] : *tri[2];
      TriangleSetup& setup = out[n];
      // The cull kernel has already tested an unclipped triangle's centres.
      if (!setupTriangle(frame, draw, a, b, c, mask, &setup, inside)) continue;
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
    counts->drawn += n - before;
    if (n == before) ++counts->culled;
  }
  *count = n;
  return t;
}

}  // namespace tessera::pipeline
