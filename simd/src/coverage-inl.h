// Coverage family: which pixels of a tile a triangle covers (edge functions, top-left rule)
// and which of them pass the depth test — the loop of the reference renderer's rasterize()
// (edgeValue(), fragmentDepth() of raster.h / fragment.h), vectorised two ways:
//
//   rows   : per row, the covered pixels are computed as one interval, exactly, from the
//            three edge functions (RowIntervals: a division per edge per triangle, a few
//            additions per edge per row); spans of N covered pixels then need no edge test
//            at all. Any triangle, guard-band sized ones included.
//   blocks : triangles at most N/2 or N/4 pixels wide run R = 2 or 4 rows per vector, wider
//            ones up to 2N pixels R = 1 row per vector, one or two vectors across the box;
//            edge functions per lane in 32 bits (proven exact by the vertices' extent, or
//            else at the box's corners).
//
// Then the z plane per lane, clamped, LESS against the tile.
#if defined(TESSERA_SIMD_COVERAGE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_COVERAGE_INL_H_
#undef TESSERA_SIMD_COVERAGE_INL_H_
#else
#define TESSERA_SIMD_COVERAGE_INL_H_
#endif

#include <hwy/highway.h>

#include "color-inl.h"
#include "interp-inl.h"
#include "tessera/simd/raster.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// floor(a / b) and its remainder in [0, b), b > 0.
HWY_INLINE void FloorDiv(int64_t a, int64_t b, int64_t* q, int64_t* r) {
  *q = a / b;
  *r = a % b;
  if (*r < 0) *r += b, *q -= 1;
}

// The covered pixels of a row, exactly, without testing pixels: along a row an edge function
// is E(x_lo + k) = F - k * s (s = step_x), so the pixels inside the edge are k <= floor(F / s)
// for s > 0, k >= -floor(F / -s) for s < 0, all or none for s = 0 — a half-line — and the
// covered pixels are the intersection of three half-lines, an interval. From row to row F
// grows by step_y, so floor(F / |s|) = q is stepped with its remainder r (a Bresenham
// walk): one division per edge per triangle, a few additions per edge per row, all exact.
// Every pixel of the interval is covered and no other: the same set the edge tests give.
struct RowIntervals {
  int64_t a[3], q[3], r[3], dq[3], dr[3];  // |s| (1 for s = 0); F = q * a + r; step_y = dq * a + dr
  int sign[3];                             // of s
  HWY_INLINE RowIntervals(const TriangleSetup& t, int32_t x_lo, int32_t y_lo) {
    const int64_t cx = int64_t(x_lo) * 256 + 128, cy = int64_t(y_lo) * 256 + 128;
    for (int e = 0; e < 3; ++e) {
      const int j = e == 2 ? 0 : e + 1;
      const int64_t s = (int64_t(t.y[j]) - t.y[e]) * 256, step_y = (int64_t(t.x[j]) - t.x[e]) * 256;
      sign[e] = s > 0 ? 1 : s < 0 ? -1 : 0;
      a[e] = s > 0 ? s : s < 0 ? -s : 1;
      FloorDiv(edgeValue(t, e, cx, cy), a[e], &q[e], &r[e]);
      FloorDiv(step_y, a[e], &dq[e], &dr[e]);
    }
  }
  // The covered k of the current row, clamped to [0, last]; then steps to the next row.
  // Empty: *k_lo > *k_hi.
  HWY_INLINE void row(int64_t last, int64_t* k_lo, int64_t* k_hi) {
    int64_t lo = 0, hi = last;
    for (int e = 0; e < 3; ++e) {
      if (sign[e] > 0) hi = q[e] < hi ? q[e] : hi;
      else if (sign[e] < 0) lo = -q[e] > lo ? -q[e] : lo;
      else if (q[e] < 0) lo = last + 1;  // outside an edge parallel to the row
      q[e] += dq[e];
      r[e] += dr[e];
      if (r[e] >= a[e]) r[e] -= a[e], q[e] += 1;
    }
    *k_lo = lo;
    *k_hi = hi;
  }
};

// Walks the pixels of triangle t inside the tile in spans of Lanes(d) covered pixels of a row
// (coverage counted when asked), depth at the pixel centres, LESS against the tile. For each
// span with a lane that passes, calls
//   on_span(px, py, pass, z, old_z, depth, index)   (index: the span's first tile element)
// and adds what it returns (fragments kept) to the tile's shaded count.
template <class D, class OnSpan>
HWY_INLINE void ForEachPassingSpan(D d, const TriangleSetup& t, const TileTarget& tile,
                                   OnSpan&& on_span) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using MF = hn::Mask<D>;
  const int32_t n = int32_t(hn::Lanes(d));
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t y_lo = t.min_y > tile.y0 ? t.min_y : tile.y0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  const int32_t y_hi = t.max_y < tile.y0 + tile.height - 1 ? t.max_y : tile.y0 + tile.height - 1;
  if (x_lo > x_hi || y_lo > y_hi) return;
  const UniformTri<D> tri(t);
  RowIntervals rows(t, x_lo, y_lo);
  // i + 0.5 per lane; float(px) + 0.5 of a span's lanes is float(gx) plus this, exactly
  // (integers and halves below 2^23): the same values as pixelDx()'s float(px) + 0.5f.
  const VF lane_centres = hn::Add(hn::ConvertTo(d, LaneIota(di, 0)), hn::Set(d, 0.5f));
  const VF origin_x = tri.at(d, kOffOriginX);
  uint64_t shaded = 0;
  for (int32_t py = y_lo; py <= y_hi; ++py) {
    int64_t k_lo, k_hi;
    rows.row(x_hi - x_lo, &k_lo, &k_hi);
    if (k_lo > k_hi) continue;
    const VF dy = LaneDy(d, tri, py);
    const size_t row = size_t(py - tile.y0) * size_t(tile.stride);
    const int32_t end = x_lo + int32_t(k_hi);  // last covered pixel
    for (int32_t gx = x_lo + int32_t(k_lo); gx <= end; gx += n) {
      const int32_t count = end - gx + 1 < n ? end - gx + 1 : n;
      const MF covered = hn::FirstN(d, size_t(count));
      if (tile.coverage_count) {
        uint32_t* counts = tile.coverage_count + size_t(py) * size_t(tile.frame_width) + size_t(gx);
        for (int32_t i = 0; i < count; ++i) ++counts[i];
      }
      const size_t index = row + size_t(gx - tile.x0);
      float* depth = tile.depth + index;
      const VF dx = hn::Sub(hn::Add(hn::Set(d, float(gx)), lane_centres), origin_x);
      const VF z = Clamp01(d, EvalPlane(d, tri, kOffZ, dx, dy));
      const VF old_z = hn::LoadU(d, depth);
      const MF pass = hn::And(covered, hn::Lt(z, old_z));
      if (hn::AllFalse(d, pass)) continue;
      shaded += on_span(LaneIota(di, gx), py, pass, z, old_z, depth, index);
    }
  }
  if (tile.pixels_shaded) *tile.pixels_shaded += shaded;
}

// Tile memory of a block: R rows of Lanes(d) / R elements, `stride` apart; rows at and past
// `rows` are never written (they may lie past the tile), and are read from row 0 instead.
template <size_t R, class D, typename T>
HWY_INLINE hn::Vec<D> LoadBlock(D d, const T* p, size_t stride, int32_t rows) {
  if constexpr (R == 1) {
    return hn::LoadU(d, p);
  }
#if HWY_TARGET != HWY_SCALAR  // one lane: no halves
  else if constexpr (R == 2) {
    const hn::Half<D> dh;
    return hn::Combine(d, hn::LoadU(dh, rows > 1 ? p + stride : p), hn::LoadU(dh, p));
  } else {
    static_assert(R == 4, "blocks of 1, 2 or 4 rows");
    const hn::Half<D> dh;
    const hn::Half<decltype(dh)> dq;
    const T* p1 = rows > 1 ? p + stride : p;
    const T* p2 = rows > 2 ? p + 2 * stride : p;
    const T* p3 = rows > 3 ? p + 3 * stride : p;
    return hn::Combine(d, hn::Combine(dh, hn::LoadU(dq, p3), hn::LoadU(dq, p2)),
                       hn::Combine(dh, hn::LoadU(dq, p1), hn::LoadU(dq, p)));
  }
#endif
}

template <size_t R, class D, typename T>
HWY_INLINE void StoreBlock(D d, hn::Vec<D> v, T* p, size_t stride, int32_t rows) {
  if constexpr (R == 1) {
    hn::StoreU(v, d, p);
  }
#if HWY_TARGET != HWY_SCALAR
  else if constexpr (R == 2) {
    const hn::Half<D> dh;
    hn::StoreU(hn::LowerHalf(dh, v), dh, p);
    if (rows > 1) hn::StoreU(hn::UpperHalf(dh, v), dh, p + stride);
  } else {
    const hn::Half<D> dh;
    const hn::Half<decltype(dh)> dq;
    const auto lo = hn::LowerHalf(dh, v), hi = hn::UpperHalf(dh, v);
    hn::StoreU(hn::LowerHalf(dq, lo), dq, p);
    if (rows > 1) hn::StoreU(hn::UpperHalf(dq, lo), dq, p + stride);
    if (rows > 2) hn::StoreU(hn::LowerHalf(dq, hi), dq, p + 2 * stride);
    if (rows > 3) hn::StoreU(hn::UpperHalf(dq, hi), dq, p + 3 * stride);
  }
#endif
}

#if HWY_MAX_BYTES >= 32  // blocks need at least 8 lanes
// ---- blocks of R rows per vector, W = Lanes(d) / R pixels wide
// Small triangles fill few lanes of a row span (a 5-pixel-wide triangle leaves 11 of 16
// AVX-512 lanes idle, on every row), so their coverage and depth run on blocks of R rows of
// W pixels: lane i is pixel (x + i % W, y + i / W). Each pixel's values are computed exactly
// as in the row walk, only several rows at once. With R = 1 (rows, W at a time across the
// box) the edge functions per lane spare the row walk its six 64-bit divisions and its
// per-row branches.

// Walks triangle t's pixels inside the tile (x_lo..x_hi, y_lo..y_hi) in blocks of R rows:
// coverage (counted when asked), depth, LESS. For each block of the box, calls
//   on_block(pass, z, old_z, index, rows)   (index: the block's first tile element; rows: of
//                                            the block inside the bounding box)
// — also where no lane passes, when it must leave the tile as it is —
// and adds what it returns to the tile's shaded count. Returns false, doing nothing, when the
// edge functions at the box's corners do not prove 32-bit lanes exact (then the caller walks
// rows, which handles any edge).
template <size_t R, class D, class OnBlock>
HWY_INLINE bool ForEachPassingBlock(D d, const TriangleSetup& t, const TileTarget& tile, int32_t x_lo,
                                    int32_t y_lo, int32_t x_hi, int32_t y_hi, OnBlock&& on_block) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using VU = hn::Vec<decltype(du)>;
  using MF = hn::Mask<D>;
  const int32_t w = int32_t(hn::Lanes(d) / R);
  // The edge functions at the box's first pixel centre and their steps (linear and integer:
  // E(x + 1 pixel) = E(x) - step_x and E(y + 1 pixel) = E(y) + step_y exactly), in 32 bits
  // where that is proven exact at every pixel centre of the box (unsigned: wraps, no overflow).
  uint32_t corner[3], dx[3], dy[3], step_x[3], step_y[3];  // dx, dy: edge e's (vertex e -> e + 1)
  const uint32_t cx = uint32_t(x_lo) * 256 + 128, cy = uint32_t(y_lo) * 256 + 128;
  for (int e = 0; e < 3; ++e) {
    const int j = e == 2 ? 0 : e + 1;
    dx[e] = uint32_t(t.x[j]) - uint32_t(t.x[e]), dy[e] = uint32_t(t.y[j]) - uint32_t(t.y[e]);
    step_x[e] = dy[e] * 256, step_y[e] = dx[e] * 256;
  }
  auto extent = [](const int32_t (&v)[3]) {
    const int32_t lo = v[0] < v[1] ? (v[0] < v[2] ? v[0] : v[2]) : (v[1] < v[2] ? v[1] : v[2]);
    const int32_t hi = v[0] > v[1] ? (v[0] > v[2] ? v[0] : v[2]) : (v[1] > v[2] ? v[1] : v[2]);
    return uint32_t(hi) - uint32_t(lo);  // the true difference: it lies in [0, 2^32)
  };
  if ((extent(t.x) | extent(t.y)) < (1u << 14)) {
    // Vertices within 64 pixels of each other each way (nearly every triangle that comes
    // here): the box's pixel centres lie within their extent, so every factor of an edge
    // function there is below 2^14 in magnitude and every value below 2^29 + 1.
    for (int e = 0; e < 3; ++e)
      corner[e] = dx[e] * (cy - uint32_t(t.y[e])) - dy[e] * (cx - uint32_t(t.x[e])) + uint32_t(t.edge_bias[e]);
  } else {
    // Linear functions take their extremes over the box at its corners: all four corners of
    // every edge inside +-2^30, every pixel centre of the box is, and 32 bits are exact.
    const int64_t limit = int64_t(1) << 30;
    uint64_t range = 0;
    for (int e = 0; e < 3; ++e) {
      const int j = e == 2 ? 0 : e + 1;
      const int64_t c = edgeValue(t, e, int64_t(cx), int64_t(cy));
      const int64_t right = c - (int64_t(t.y[j]) - t.y[e]) * 256 * (x_hi - x_lo);
      const int64_t down = (int64_t(t.x[j]) - t.x[e]) * 256 * (y_hi - y_lo);
      range |= uint64_t(c + limit) | uint64_t(right + limit) | uint64_t(c + down + limit) |
               uint64_t(right + down + limit);
      corner[e] = uint32_t(c);
    }
    if (range >= uint64_t(2 * limit)) return false;
  }

  const UniformTri<D> tri(t);
  const auto lane = LaneIota(di, 0);
  int log2_w = 0;
  while ((1 << log2_w) < w) ++log2_w;  // w is a power of two
  const auto col = hn::And(lane, hn::Set(di, w - 1));
  const auto lane_row = hn::ShiftRightSame(lane, log2_w);
  // Each edge function per lane at the first block of the current row of blocks, and its
  // steps to the next block right and down, in vectors: kept in scalars, the nine of them
  // and the loop's own made GCC spill them in the prologue of every call.
  VU row_edge[3], right[3], down[3];
  for (int e = 0; e < 3; ++e) {
    const VU lane_edge = hn::Sub(hn::Mul(hn::BitCast(du, col), hn::Set(du, step_x[e])),
                                 hn::Mul(hn::BitCast(du, lane_row), hn::Set(du, step_y[e])));
    row_edge[e] = hn::Sub(hn::Set(du, corner[e]), lane_edge);
    right[e] = hn::Set(du, step_x[e] * uint32_t(w));
    down[e] = hn::Set(du, step_y[e] * uint32_t(R));
  }
  // float(px) + 0.5, float(py) + 0.5 per lane: exact, as in the row walk.
  const VF col_centres = hn::Add(hn::ConvertTo(d, col), hn::Set(d, 0.5f));
  const VF row_centres = hn::Add(hn::ConvertTo(d, lane_row), hn::Set(d, 0.5f));
  const VF origin_x = tri.at(d, kOffOriginX), origin_y = tri.at(d, kOffOriginY);
  uint64_t shaded = 0;
  for (int32_t by = y_lo; by <= y_hi; by += int32_t(R)) {
    const int32_t rows = y_hi - by + 1 < int32_t(R) ? y_hi - by + 1 : int32_t(R);
    const auto rows_in = hn::Lt(lane_row, hn::Set(di, rows));
    const VF dy = hn::Sub(hn::Add(hn::Set(d, float(by)), row_centres), origin_y);
    VU edge[3] = {row_edge[0], row_edge[1], row_edge[2]};
    for (int e = 0; e < 3; ++e) row_edge[e] = hn::Add(row_edge[e], down[e]);
    for (int32_t bx = x_lo; bx <= x_hi; bx += w) {
      // Inside all three edges: no sign bit in any of them, so none in their OR.
      const VU any_sign = hn::Or(hn::Or(edge[0], edge[1]), edge[2]);
      const MF covered = hn::RebindMask(
          d, hn::AndNot(hn::Lt(hn::BitCast(di, any_sign), hn::Zero(di)),
                        hn::And(rows_in, hn::Lt(col, hn::Set(di, x_hi - bx + 1)))));
      for (int e = 0; e < 3; ++e) edge[e] = hn::Sub(edge[e], right[e]);
      if (tile.coverage_count) {
        HWY_ALIGN int32_t lanes[kMaxLanes];
        hn::Store(hn::VecFromMask(di, hn::RebindMask(di, covered)), di, lanes);
        for (size_t i = 0; i < hn::Lanes(d); ++i)
          if (lanes[i])
            ++tile.coverage_count[size_t(by + int32_t(i) / w) * size_t(tile.frame_width) + size_t(bx + int32_t(i) % w)];
      }
      const size_t index = size_t(by - tile.y0) * size_t(tile.stride) + size_t(bx - tile.x0);
      const VF dx = hn::Sub(hn::Add(hn::Set(d, float(bx)), col_centres), origin_x);
      const VF z = Clamp01(d, EvalPlane(d, tri, kOffZ, dx, dy));
      const VF old_z = LoadBlock<R>(d, tile.depth + index, size_t(tile.stride), rows);
      // No branch on an empty `covered` or `pass`: which blocks of a small triangle's box
      // have pixels follows its shape, a misprediction each, where a block with none
      // stores back what it loaded (one thread: DamagedHelmet 8.12 -> 7.90 ms, the bunny
      // 10.96 -> 10.77, Duck 5.07 -> 5.00).
      const MF pass = hn::And(covered, hn::Lt(z, old_z));
      shaded += on_block(pass, z, old_z, index, rows);
    }
  }
  if (tile.pixels_shaded) *tile.pixels_shaded += shaded;
  return true;
}
#endif  // HWY_MAX_BYTES >= 32

// Triangles at most 4 pixels wide in the tile use 4-lane vectors: most lanes of a full
// AVX-512 vector would be masked off.
HWY_INLINE bool Narrow(const TriangleSetup& t, const TileTarget& tile) {
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  return x_hi - x_lo < 4;
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_COVERAGE_INL_H_
