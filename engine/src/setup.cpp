// Triangle setup: perspective divide, viewport, snap to 16.8 fixed point, orientation and
// culling, edge functions with the top-left rule, bounding box, plane equations.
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
                   TriangleSetup* out) {
  const ClipVertex* v[3] = {&a, &b, &c};
  struct Projected {
    int32_t x, y;
    float z, q;
  };
  Projected p[3] = {{a.sx, a.sy, a.z, a.q}, {b.sx, b.sy, b.z, b.q}, {c.sx, c.sy, c.z, c.q}};
  int64_t area2 = (int64_t(p[1].x) - p[0].x) * (int64_t(p[2].y) - p[0].y) -
                  (int64_t(p[2].x) - p[0].x) * (int64_t(p[1].y) - p[0].y);
  if (area2 == 0) return false;
  // y points down: counter-clockwise in GL window space (front, unless mirrored) is area2 < 0.
  const bool back = (area2 > 0) != draw.mirrored;
  if (back && draw.cull_back) return false;
  if (area2 < 0) {
    std::swap(p[1], p[2]);
    std::swap(v[1], v[2]);
    area2 = -area2;
  }
  TriangleSetup& t = *out;
  t.back_facing = back;
  t.area2 = area2;
  int32_t lo_x = p[0].x, hi_x = p[0].x, lo_y = p[0].y, hi_y = p[0].y;
  for (int i = 0; i < 3; ++i) {
    t.x[i] = p[i].x;
    t.y[i] = p[i].y;
    lo_x = std::min(lo_x, p[i].x); hi_x = std::max(hi_x, p[i].x);
    lo_y = std::min(lo_y, p[i].y); hi_y = std::max(hi_y, p[i].y);
  }
  for (int i = 0; i < 3; ++i) {
    const int j = i == 2 ? 0 : i + 1;
    const int32_t dx = t.x[j] - t.x[i], dy = t.y[j] - t.y[i];
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);  // left edges go up (y down)
    t.edge_bias[i] = top_left ? 0 : -1;
  }
  // Pixels whose centre (x * 256 + 128) lies within the vertices' extent, in the framebuffer.
  auto first_pixel = [](int32_t lo) { return int((int64_t(lo) - 128 + 255) >> 8); };
  auto last_pixel = [](int32_t hi) { return int((int64_t(hi) - 128) >> 8); };
  t.min_x = std::max(0, first_pixel(lo_x));
  t.min_y = std::max(0, first_pixel(lo_y));
  t.max_x = std::min(frame.width - 1, last_pixel(hi_x));
  t.max_y = std::min(frame.height - 1, last_pixel(hi_y));
  if (t.min_x > t.max_x || t.min_y > t.max_y) return false;
  // Tiny triangles (the bulk of dense meshes) often cover none of the few pixel centres in
  // their box: test them here, before the planes, the record and the bins are paid for.
  if (t.max_x - t.min_x <= 1 && t.max_y - t.min_y <= 1) {
    bool covers = false;
    for (int py = t.min_y; py <= t.max_y; ++py)
      for (int px = t.min_x; px <= t.max_x; ++px) {
        const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
        covers |= simd::edgeValue(t, 0, cx, cy) >= 0 && simd::edgeValue(t, 1, cx, cy) >= 0 &&
                  simd::edgeValue(t, 2, cx, cy) >= 0;
      }
    if (!covers) return false;
  }

  const float scale = 1.0f / 256.0f;
  t.origin_x = float(t.x[0]) * scale;
  t.origin_y = float(t.y[0]) * scale;
  const float dx1 = float(t.x[1] - t.x[0]) * scale, dy1 = float(t.y[1] - t.y[0]) * scale;
  const float dx2 = float(t.x[2] - t.x[0]) * scale, dy2 = float(t.y[2] - t.y[0]) * scale;
  const float inv_area = 65536.0f / float(area2);
  t.z = makePlane(p[0].z, p[1].z - p[0].z, p[2].z - p[0].z, dx1, dy1, dx2, dy2, inv_area);
  t.inv_w = makePlane(p[0].q, p[1].q - p[0].q, p[2].q - p[0].q, dx1, dy1, dx2, dy2, inv_area);
  for (int k = 0; k < kVaryingCount; ++k) {
    if (!(attr_mask & (1u << k))) continue;
    const float a0 = v[0]->v[k] * p[0].q, a1 = v[1]->v[k] * p[1].q, a2 = v[2]->v[k] * p[2].q;
    t.attr[k] = makePlane(a0, a1 - a0, a2 - a0, dx1, dy1, dx2, dy2, inv_area);
  }
  return true;
}

size_t setupTriangles(const Frame& frame, const Draw& draw, const ClipVertex* verts,
                      size_t first, size_t last, TriangleSetup* out, size_t capacity,
                      size_t* count, SetupCounts* counts) {
  const uint32_t mask = varyingMask(frame, draw);
  const uint32_t* idx = draw.prim->indices.data();
  size_t n = 0;
  size_t t = first;
  for (; t < last && n + kMaxSetupsPerTriangle <= capacity; ++t) {
    ++counts->in;
    const ClipVertex* tri[3] = {&verts[idx[3 * t]], &verts[idx[3 * t + 1]], &verts[idx[3 * t + 2]]};
    ClipVertex poly[kMaxClipVertices];
    bool clipped = false;
    const int corners = clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
    if (clipped) ++counts->clipped;
    const size_t before = n;
    float flat[2][6];  // flat lighting (D, S) of this face, front and back side
    bool flat_done[2] = {false, false};
    for (int k = 1; k + 1 < corners; ++k) {  // the clipped polygon as a fan
      const ClipVertex& a = clipped ? poly[0] : *tri[0];
      const ClipVertex& b = clipped ? poly[k] : *tri[1];
      const ClipVertex& c = clipped ? poly[k + 1] : *tri[2];
      TriangleSetup& setup = out[n];
      if (!setupTriangle(frame, draw, a, b, c, mask, &setup)) continue;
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
