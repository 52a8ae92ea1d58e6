// The naive reference renderer: triangle by triangle, pixel by pixel over each bounding box.
// No tiles, no threads, no SIMD. It is the oracle every fast path must equal byte for byte,
// and the baseline of the benchmarks, so it is written to be read next to DESIGN.md:
//
//   coverage  : three edge functions (64-bit, top-left bias) >= 0
//   depth     : z plane at the pixel centre, clamped to [0, 1], test LESS
//   fragment  : simd::shadeFragment (fragment.h), the scalar twin of the raster kernel
//   write     : colour always, depth unless the material blends
#include <vector>

#include "pipeline.h"
#include "tessera/simd/fragment.h"

namespace tessera::pipeline {
namespace {

void rasterize(const TriangleSetup& t, const simd::DrawParams& params, const FramebufferView& fb,
               std::vector<float>& depth, uint32_t* coverage_count, RenderStats* stats) {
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

void renderReference(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                     const RenderOptions& options, const FramebufferView& fb, RenderStats* stats) {
  std::vector<float> depth(size_t(fb.width) * fb.height, 1.0f);
  for (int y = 0; y < fb.height; ++y)
    for (int x = 0; x < fb.width; ++x) storePixel(fb, x, y, 0xFF000000u);

  std::vector<ClipVertex> verts;
  TriangleSetup setup;
  for (const Draw& draw : draws) {
    transformVertices(frame, draw, &verts);
    const uint32_t mask = varyingMask(frame, draw);
    simd::TextureView view{};
    if (draw.texture >= 0) view = textureView(frame, scene, draw);
    const simd::DrawParams params = drawParams(frame, draw, draw.texture >= 0 ? &view : nullptr);
    const std::vector<uint32_t>& idx = draw.prim->indices;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
      ++stats->triangles_in;
      const ClipVertex* tri[3] = {&verts[idx[i]], &verts[idx[i + 1]], &verts[idx[i + 2]]};
      ClipVertex poly[kMaxClipVertices];
      bool clipped = false;
      const int n = clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
      if (clipped) ++stats->triangles_clipped;
      bool drew = false;
      for (int k = 1; k + 1 < n; ++k) {  // the clipped polygon as a fan
        bool culled = false;
        if (!setupTriangle(frame, draw, poly[0], poly[k], poly[k + 1], mask, &setup, &culled))
          continue;
        if (frame.shading == Shading::kFlat)  // once per face, from the unclipped triangle
          faceLighting(frame, draw, tri, setup.back_facing, setup.flat_d, setup.flat_s);
        ++stats->triangles_drawn;
        drew = true;
        rasterize(setup, params, fb, depth, options.coverage_count, stats);
      }
      if (!drew) ++stats->triangles_culled;
    }
  }
  if (fb.depth)
    for (int y = 0; y < fb.height; ++y)
      for (int x = 0; x < fb.width; ++x) depthRow(fb, y)[x] = depth[size_t(y) * fb.width + x];
}

}  // namespace tessera::pipeline
