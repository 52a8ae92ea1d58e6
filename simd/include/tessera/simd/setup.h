// The integer half of triangle set-up — orientation, culling, fill-rule biases, pixel
// bounding box (setupEdges), and the exact no-pixel test for tiny triangles
// (missesEveryCentre) — and the batch form the
// fast path runs first (Kernels::cull_triangles): most triangles of a dense mesh are
// dropped there, in vectors, before set-up sees them.
// Then the float half, the planes (setupPlanes). The fast path runs both halves of a run of
// triangles as the kernel Kernels::setup_triangles (twin: setupTriangles).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "tessera/simd/raster.h"
#include "tessera/simd/vertex.h"

namespace tessera::simd {

// How a triangle leaves the screen-space cull.
enum CullCode : uint8_t {
  kCullDrop = 0,   // covers no pixel centre of the frame, degenerate, culled back face, or
                   // what the clipper drops whole: all vertices outside one plane, or one
                   // vertex not finite
  kCullSetup = 1,  // inside the clip volume and visible: set it up
  kCullClip = 2,   // some vertex is outside a clip plane: the scalar clipper decides
};

// What the cull reads of each transformed vertex: 16.8 window position and clip outcode,
// vertex i's at x[(i - first) * stride], y[...], outcode[...] (stride in 4-byte words, so
// that the three can point into an array of the engine's vertex structs; `first`: the
// arrays hold a window of a draw's vertices, from vertex `first` on).
struct ScreenVertices {
  const int32_t* x;
  const int32_t* y;
  const uint32_t* outcode;
  size_t stride;
  uint32_t first = 0;
};

// The pixel bounding box of a kept triangle, clipped to the frame (setupEdges' min_x ..).
struct CullBox {
  uint16_t min_x, min_y, max_x, max_y;
};

struct CullParams {
  int32_t width, height;  // the frame, in pixels
  bool cull_back;         // drop back faces
  bool mirrored;          // front faces are clockwise (mirroring world matrix)
};

// The integer set-up of the triangle with 16.8 vertices (x[i], y[i]) in t: vertices ordered
// counter-clockwise in y-down window space (area2 > 0; *swapped when 1 and 2 changed
// places), back_facing, edge biases (top-left rule), the pixel bounding box clipped to the
// frame. Returns false — t then partly written — when the triangle is degenerate, a culled
// back face or outside the frame.
// No branches on the edge signs and the box's extremes: they follow the mesh's shape, and
// as branches (GCC made some of the short-circuit || and of std::min({...})) they cost a
// misprediction each, several per triangle of an irregular mesh (one thread: Buggy 39.2 ->
// 36.4 ms, the bunny 11.4 -> 10.7). The plain ternaries below compile to conditional moves;
// bitwise selects cost more instructions, which regular meshes (predicted) paid for.
inline bool setupEdges(const int32_t (&x)[3], const int32_t (&y)[3], const CullParams& p,
                       TriangleSetup* out, bool* swapped) {
  TriangleSetup& t = *out;
  int64_t area2 = (int64_t(x[1]) - x[0]) * (int64_t(y[2]) - y[0]) -
                  (int64_t(x[2]) - x[0]) * (int64_t(y[1]) - y[0]);
  if (area2 == 0) return false;
  // y points down: counter-clockwise in GL window space (front, unless mirrored) is area2 < 0.
  const bool back = (area2 > 0) != p.mirrored;
  if (int(back) & int(p.cull_back)) return false;
  *swapped = area2 < 0;
  const int o1 = *swapped ? 2 : 1, o2 = *swapped ? 1 : 2;
  t.x[0] = x[0], t.y[0] = y[0];
  t.x[1] = x[o1], t.y[1] = y[o1];
  t.x[2] = x[o2], t.y[2] = y[o2];
  t.back_facing = back;
  t.area2 = *swapped ? -area2 : area2;
  for (int i = 0; i < 3; ++i) {
    const int j = i == 2 ? 0 : i + 1;
    const int32_t dx = t.x[j] - t.x[i], dy = t.y[j] - t.y[i];
    const int top_left = int(dy < 0) | (int(dy == 0) & int(dx > 0));  // left edges go up (y down)
    t.edge_bias[i] = int64_t(top_left) - 1;  // 0 for top-left edges, else -1
  }
  // Pixels whose centre (x * 256 + 128) lies within the vertices' extent, in the frame.
  auto min = [](int32_t a, int32_t b) { return a < b ? a : b; };
  auto max = [](int32_t a, int32_t b) { return a > b ? a : b; };
  auto first_pixel = [](int32_t lo) { return int32_t((int64_t(lo) - 128 + 255) >> 8); };
  auto last_pixel = [](int32_t hi) { return int32_t((int64_t(hi) - 128) >> 8); };
  t.min_x = max(0, first_pixel(min(min(x[0], x[1]), x[2])));
  t.min_y = max(0, first_pixel(min(min(y[0], y[1]), y[2])));
  t.max_x = min(p.width - 1, last_pixel(max(max(x[0], x[1]), x[2])));
  t.max_y = min(p.height - 1, last_pixel(max(max(y[0], y[1]), y[2])));
  return (int(t.min_x <= t.max_x) & int(t.min_y <= t.max_y)) != 0;
}

// True when t (set up by setupEdges) has a box of at most 2x2 pixel centres and covers none
// of them: the bulk of a dense mesh, dropped before its planes are paid for.
inline bool missesEveryCentre(const TriangleSetup& t) {
  if (t.max_x - t.min_x > 1 || t.max_y - t.min_y > 1) return false;
  bool covers = false;
  for (int py = t.min_y; py <= t.max_y; ++py)
    for (int px = t.min_x; px <= t.max_x; ++px) {
      const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
      covers |= edgeValue(t, 0, cx, cy) >= 0 && edgeValue(t, 1, cx, cy) >= 0 &&
                edgeValue(t, 2, cx, cy) >= 0;
    }
  return !covers;
}

// ---- planes: the float half of set-up, after setupEdges

// Vertices 1 and 2 of a set-up triangle relative to vertex 0, in pixels, and 65536 / area2:
// what every plane of the triangle is made from.
struct PlaneDeltas {
  float dx1, dy1, dx2, dy2, inv_area;
};

// The plane through (0, 0, a0), (dx1, dy1, a0 + da1), (dx2, dy2, a0 + da2).
inline Plane makePlane(float a0, float da1, float da2, const PlaneDeltas& g) {
  return {a0, (da1 * g.dy2 - da2 * g.dy1) * g.inv_area, (da2 * g.dx1 - da1 * g.dx2) * g.inv_area};
}

// Words a set-up record may be read past its last word by setup_triangles (its vector loads):
// arrays of records end with this many readable floats.
inline constexpr size_t kSetupPlanesOverread = 64;

// Planes from t.z on that setup_triangles may write: z, inv_w and attr[0 .. 13] (the vector
// stores; any target of up to 16 lanes writes at most 16 for kMaxSetupSlots varyings).
inline constexpr size_t kSetupPlanesWritten = 16;

// The planes of triangle t from the set-up records (vertex.h) of its vertices, v[0..2] in t's
// vertex order: t.z and t.inv_w from words 2 and 3 (z, q), t.attr[slots[k]] from word
// kSetupHead + k for k < count (count <= kMaxSetupSlots, slots ascending); nothing else of
// t is written. (setup_triangles' planes may also overwrite the other planes among the
// first kSetupPlanesWritten: no kernel reads a varying its draw does not set up.)
inline void setupPlanes(const float* const (&v)[3], const uint8_t* slots, uint32_t count,
                        const PlaneDeltas& g, TriangleSetup* t) {
  auto plane = [&](size_t w) { return makePlane(v[0][w], v[1][w] - v[0][w], v[2][w] - v[0][w], g); };
  t->z = plane(2);
  t->inv_w = plane(3);
  for (uint32_t k = 0; k < count; ++k) t->attr[slots[k]] = plane(kSetupHead + k);
}

// Sets t.origin_x/y of t (set up by setupEdges) and returns the deltas of its planes.
inline PlaneDeltas planeOrigin(TriangleSetup* t) {
  const float scale = 1.0f / 256.0f;
  t->origin_x = float(t->x[0]) * scale;
  t->origin_y = float(t->y[0]) * scale;
  return {float(t->x[1] - t->x[0]) * scale, float(t->y[1] - t->y[0]) * scale, float(t->x[2] - t->x[0]) * scale,
          float(t->y[2] - t->y[0]) * scale, 65536.0f / float(t->area2)};
}

// ---- set-up of a run of triangles (Kernels::setup_triangles)

// A triangle to set up: its vertex indices, after a word that set-up leaves to the caller
// (the fast path's region entries keep which triangle of its chunk it is there).
struct TriangleVertices {
  uint32_t tag;
  uint32_t vertex[3];
};

// Where set-up finds the vertices: vertex v's set-up record (vertex.h) at
// records + (v - first) * stride floats (stride = kSetupHead + count), followed in memory by
// kSetupPlanesOverread readable floats; the varyings they hold are slots[0 .. count),
// ascending.
struct SetupRecords {
  const float* records;
  size_t stride;
  uint32_t first;
  const uint8_t* slots;
  uint32_t count;
};

// The set-up of one triangle from its vertices' set-up records r[0..2] (vertex.h; the
// varyings they hold: slots[0 .. count), ascending): setupEdges, with test_centres
// missesEveryCentre, and when both accept it, the origin and planes. False when rejected
// (t then partly written).
inline bool setupRecordTriangle(const float* const (&r)[3], const uint8_t* slots, uint32_t count, const CullParams& p,
                                bool test_centres, TriangleSetup* t) {
  int32_t x[3], y[3];
  for (int c = 0; c < 3; ++c) {
    std::memcpy(&x[c], r[c], 4);
    std::memcpy(&y[c], r[c] + 1, 4);
  }
  bool swapped;
  if (!setupEdges(x, y, p, t, &swapped)) return false;
  if (test_centres && missesEveryCentre(*t)) return false;
  const float* const v[3] = {r[0], swapped ? r[2] : r[1], swapped ? r[1] : r[2]};
  setupPlanes(v, slots, count, planeOrigin(t), t);  // z, 1/w, varying / w
  return true;
}

// The set-up of triangles tris[0 .. n), each inside the clip volume (w > 0) and known to
// cover a pixel centre if its box does (the cull said so): setupRecordTriangle of each, into
// out[] in order (out has room for n: the one after the last set up may be partly written).
// kept[k] says whether tris[k] was set up; returns how many were. The scalar twin of
// setup_triangles, which may also write unused planes among the first kSetupPlanesWritten.
inline size_t setupTriangles(const SetupRecords& s, const TriangleVertices* tris, size_t n, const CullParams& p,
                             TriangleSetup* out, uint8_t* kept) {
  size_t made = 0;
  for (size_t k = 0; k < n; ++k) {
    const float* r[3];
    for (int c = 0; c < 3; ++c) r[c] = s.records + size_t(tris[k].vertex[c] - s.first) * s.stride;
    kept[k] = setupRecordTriangle(r, s.slots, s.count, p, false, &out[made]);
    made += kept[k];
  }
  return made;
}

// The cull of one triangle (vertex indices a, b, c): the scalar twin of cull_triangles;
// *box, when given, receives a kCullSetup triangle's pixel box.
inline CullCode cullTriangle(const ScreenVertices& v, uint32_t a, uint32_t b, uint32_t c,
                             const CullParams& p, CullBox* box = nullptr) {
  const size_t s = v.stride, ia = size_t(a - v.first) * s, ib = size_t(b - v.first) * s,
               ic = size_t(c - v.first) * s;
  const uint32_t any = v.outcode[ia] | v.outcode[ib] | v.outcode[ic];
  if ((v.outcode[ia] & v.outcode[ib] & v.outcode[ic]) != 0 || (any & kOutcodeNonFinite)) return kCullDrop;
  if (any != 0) return kCullClip;
  const int32_t x[3] = {v.x[ia], v.x[ib], v.x[ic]};
  const int32_t y[3] = {v.y[ia], v.y[ib], v.y[ic]};
  TriangleSetup t;
  bool swapped;
  if (!setupEdges(x, y, p, &t, &swapped) || missesEveryCentre(t)) return kCullDrop;
  if (box) *box = {uint16_t(t.min_x), uint16_t(t.min_y), uint16_t(t.max_x), uint16_t(t.max_y)};
  return kCullSetup;
}

}  // namespace tessera::simd
