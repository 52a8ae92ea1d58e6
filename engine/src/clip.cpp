// Clipping in homogeneous clip space (GL conventions: -w <= z <= w inside).
//
// Near and far are real clip planes. x and y are clipped only against the guard band, far
// outside the viewport, so that almost no triangle is cut there but no vertex can leave the
// 16.8 fixed-point range. A last plane keeps w strictly positive for projections that
// do not guarantee it. Sutherland-Hodgman, one plane at a time, only for the planes that
// some vertex violates.
#include "pipeline.h"

namespace tessera::pipeline {
namespace {

constexpr int kPlaneCount = 7;
constexpr float kMinW = 1e-30f;

// Signed distance of v to plane k (inside >= 0).
float planeDistance(const Frame& f, const ClipVertex& v, int k) {
  const float x = v.pos[0], y = v.pos[1], z = v.pos[2], w = v.pos[3];
  switch (k) {
    case 0: return z + w;            // near
    case 1: return w - z;            // far
    case 2: return f.guard_x * w - x;
    case 3: return f.guard_x * w + x;
    case 4: return f.guard_y * w - y;
    case 5: return f.guard_y * w + y;
    default: return w - kMinW;       // w > 0
  }
}

// The point where edge (in -> out) crosses plane k, always interpolated from the inside
// vertex so that an edge shared by two triangles is cut at the same point in both. In double:
// guard-band edges can span 1e15 and more, where float interpolation cancels to garbage.
// The clipped coordinate is then put exactly on the plane, so no later plane sees it outside.
void intersect(const Frame& f, int k, const ClipVertex& in, float d_in, const ClipVertex& out,
               float d_out, ClipVertex* r) {
  const double t = double(d_in) / (double(d_in) - double(d_out));
  for (int i = 0; i < 4; ++i)
    r->pos[i] = float(double(in.pos[i]) + t * (double(out.pos[i]) - double(in.pos[i])));
  for (int i = 0; i < kVaryingCount; ++i)
    r->v[i] = float(double(in.v[i]) + t * (double(out.v[i]) - double(in.v[i])));
  const float w = r->pos[3];
  switch (k) {
    case 0: r->pos[2] = -w; break;
    case 1: r->pos[2] = w; break;
    case 2: r->pos[0] = f.guard_x * w; break;
    case 3: r->pos[0] = -(f.guard_x * w); break;
    case 4: r->pos[1] = f.guard_y * w; break;
    case 5: r->pos[1] = -(f.guard_y * w); break;
    default: break;
  }
}

bool finite(const ClipVertex& v) {
  for (float c : v.pos)
    if (!(c - c == 0.0f)) return false;  // NaN or Inf
  return true;
}

}  // namespace

uint32_t clipOutcode(const Frame& frame, const ClipVertex& v) {
  if (!finite(v)) return kNonFinite;
  uint32_t mask = 0;
  for (int k = 0; k < kPlaneCount; ++k)
    if (planeDistance(frame, v, k) < 0.0f) mask |= 1u << k;
  return mask;
}

int clipTriangle(const Frame& frame, const ClipVertex& a, const ClipVertex& b,
                 const ClipVertex& c, ClipVertex out[kMaxClipVertices], bool* clipped) {
  *clipped = false;
  if ((a.outcode | b.outcode | c.outcode) & kNonFinite) return 0;
  const unsigned outside_any = a.outcode | b.outcode | c.outcode;
  const unsigned outside_all = a.outcode & b.outcode & c.outcode;
  if (outside_all) return 0;  // entirely outside one plane
  if (!outside_any) return 3;
  *clipped = true;
  out[0] = a;
  out[1] = b;
  out[2] = c;
  ClipVertex buf[kMaxClipVertices];
  ClipVertex* src = out;
  ClipVertex* dst = buf;
  int n = 3;
  for (int k = 0; k < kPlaneCount && n > 0; ++k) {
    if (!(outside_any & (1u << k))) continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& p = src[i];
      const ClipVertex& q = src[(i + 1) % n];  // (outcodes of new vertices are not needed)
      const float dp = planeDistance(frame, p, k), dq = planeDistance(frame, q, k);
      if (dp >= 0.0f) dst[m++] = p;
      if ((dp >= 0.0f) != (dq >= 0.0f)) {
        if (dp >= 0.0f) intersect(frame, k, p, dp, q, dq, &dst[m++]);
        else intersect(frame, k, q, dq, p, dp, &dst[m++]);
      }
    }
    n = m;
    ClipVertex* t = src;
    src = dst;
    dst = t;
  }
  if (src != out)
    for (int i = 0; i < n; ++i) out[i] = src[i];
  for (int i = 0; i < n; ++i) projectVertex(frame, &out[i]);
  return n;
}

}  // namespace tessera::pipeline
