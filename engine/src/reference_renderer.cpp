// The naive reference renderer: triangle by triangle, pixel by pixel over each bounding box.
// No tiles, no threads, no SIMD. It is the oracle every fast path must equal byte for byte,
// and the baseline of the benchmarks, so it is written to be read next to DESIGN.md:
//
//   coverage  : three edge functions (64-bit, top-left bias) >= 0
//   depth     : z plane at the pixel centre, clamped to [0, 1], test LESS
//   fragment  : simd::shadeFragment (fragment.h), the scalar twin of the raster kernel
//   write     : colour always, depth unless the material blends
#include "pipeline.h"
#include "tessera/simd/fragment.h"

namespace tessera::pipeline {
namespace {

void rasterize(const TriangleSetup& t, const simd::DrawParams& params, const FramebufferView& fb,
               Scratch<float>& depth, uint32_t* coverage_count, RenderStats* stats) {
  for (int py = t.min_y; py <= t.max_y; ++py) {
    for (int px = t.min_x; px <= t.max_x; ++px) {
      const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
      if (simd::edgeValue(t, 0, cx, cy) < 0 || simd::edgeValue(t, 1, cx, cy) < 0 ||
          simd::edgeValue(t, 2, cx, cy) < 0)
        continue;
      const size_t pixel = size_t(py) * fb.width + px;
      if (coverage_count) ++coverage_count[pixel];
      const float z = simd::fragmentDepth(t, px, py);
      if (!(z < depth[pixel])) continue;
      uint32_t rgba;
      if (!simd::shadeFragment(t, params, px, py, loadPixel(fb, px, py), &rgba)) continue;
      storePixel(fb, px, py, rgba);
      if (params.alpha_mode != simd::AlphaMode::kBlend) depth[pixel] = z;
      ++stats->pixels_shaded;
    }
  }
}

}  // namespace

void renderReference(ReferenceScratch& scratch, const Scene& scene, const Frame& frame,
                     const std::vector<Draw>& draws, const RenderOptions& options,
                     const FramebufferView& fb, RenderStats* stats) {
  Scratch<float>& depth = scratch.depth;
  depth.assign(size_t(fb.width) * fb.height, 1.0f);
  for (int y = 0; y < fb.height; ++y)
    for (int x = 0; x < fb.width; ++x) storePixel(fb, x, y, 0xFF000000u);

  SetupCounts counts;
  Stopwatch clock;
  for (const Draw& draw : draws) {
    const DrawViews views(frame, scene, draw);
    const simd::DrawParams params = drawParams(frame, draw, views);
    const size_t vertex_count = draw.prim->positions.size();
    scratch.verts.resize(vertex_count);
    clock.lap();
    transformVertices(frame, draw, 0, vertex_count, scratch.verts.data());
    stats->stages.geometry_ms += clock.lap();
    const size_t triangle_count = draw.prim->indices.size() / 3;
    for (size_t t = 0; t < triangle_count; ++t) {  // one triangle at a time, in order
      TriangleSetup setups[kMaxSetupsPerTriangle];
      size_t n = 0;
      SetupVertices verts;
      verts.full = scratch.verts.data();
      setupTriangles(frame, draw, verts, t, t + 1, setups, kMaxSetupsPerTriangle, &n, &counts);
      for (size_t k = 0; k < n; ++k) rasterize(setups[k], params, fb, depth, options.coverage_count, stats);
    }
    stats->stages.raster_ms += clock.lap();  // setup and raster interleave per triangle
  }
  counts.addTo(stats);
  clock.lap();
  if (fb.depth)
    for (int y = 0; y < fb.height; ++y)
      for (int x = 0; x < fb.width; ++x) depthRow(fb, y)[x] = depth[size_t(y) * fb.width + x];
  stats->stages.resolve_ms += clock.lap();
}

}  // namespace tessera::pipeline
