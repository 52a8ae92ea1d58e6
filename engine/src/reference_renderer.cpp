// The naive reference renderer: triangle by triangle, pixel by pixel over each bounding box.
// No tiles, no threads, no SIMD. It is the oracle every fast path must equal byte for byte,
// and the baseline of the benchmarks, so it is written to be read next to DESIGN.md: each
// pixel runs the steps below in exactly this order of floating-point operations.
//
//   coverage  : three edge functions (64-bit, top-left bias) >= 0
//   depth     : z plane at the pixel centre, clamped to [0, 1], test LESS
//   interp    : 1/w plane, one division, every varying/w plane times w
//   texture   : uv at the 2x2 quad's pixels -> derivatives -> LOD -> filtered texel
//   albedo    : base colour factor * texel * vertex colour
//   lighting  : D and S from the face (flat), the vertices (Gouraud) or the pixel (Phong)
//   colour    : Ia*ka*albedo + albedo*D + S, alpha test / blend, encode to 8 bits
#include <vector>

#include "pipeline.h"
#include "tessera/simd/color.h"

namespace tessera::pipeline {
namespace {

struct Target {
  const FramebufferView& fb;
  std::vector<float> depth;
  const uint8_t* srgb_encode;
  const uint16_t* srgb_decode;
  bool srgb;
};

// uv of varying pair `k` at the pixel centre (px, py): the same expression as the pixel's own.
void uvAt(const TriangleSetup& t, int k, int px, int py, float uv[2]) {
  const float dx = (float(px) + 0.5f) - t.origin_x;
  const float dy = (float(py) + 0.5f) - t.origin_y;
  const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
  uv[0] = evalPlane(t.attr[k], dx, dy) * w;
  uv[1] = evalPlane(t.attr[k + 1], dx, dy) * w;
}

void shadePixel(const Scene& scene, const Frame& frame, const Draw& draw,
                const simd::TextureView* tex, const TriangleSetup& t, const float flat_ds[6],
                int px, int py, float z, Target& target, RenderStats* stats) {
  const float dx = (float(px) + 0.5f) - t.origin_x;
  const float dy = (float(py) + 0.5f) - t.origin_y;
  const float w = 1.0f / evalPlane(t.inv_w, dx, dy);
  auto varying = [&](int k) { return evalPlane(t.attr[k], dx, dy) * w; };

  const Material& m = *draw.material;
  float albedo[4] = {m.base_color[0], m.base_color[1], m.base_color[2], m.base_color[3]};
  if (tex) {
    const int k = draw.texcoord == 0 ? kUv0 : kUv1;
    const float u = varying(k), v = varying(k + 1);
    float q00[2], q10[2], q01[2];
    const int qx = px & ~1, qy = py & ~1;
    uvAt(t, k, qx, qy, q00);
    uvAt(t, k, qx + 1, qy, q10);
    uvAt(t, k, qx, qy + 1, q01);
    const int32_t lod8 = simd::lodFixed8(q10[0] - q00[0], q10[1] - q00[1], q01[0] - q00[0],
                                         q01[1] - q00[1], tex->levels[0].width,
                                         tex->levels[0].height);
    const simd::Texel16 texel = simd::sampleTexture(*tex, u, v, lod8);
    for (int c = 0; c < 4; ++c) albedo[c] = albedo[c] * (float(texel.c[c]) / 65535.0f);
  }
  if (draw.has_color)
    for (int c = 0; c < 4; ++c) albedo[c] = albedo[c] * varying(kColor + c);
  if (m.alpha_mode == AlphaMode::kMask && albedo[3] < m.alpha_cutoff) return;

  float d[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  switch (frame.shading) {
    case Shading::kFlat:
      for (int c = 0; c < 3; ++c) { d[c] = flat_ds[c]; s[c] = flat_ds[3 + c]; }
      break;
    case Shading::kGouraud: {
      const int base = (t.back_facing && draw.flip_back_normals) ? kGouraudBack : kGouraudFront;
      for (int c = 0; c < 3; ++c) { d[c] = varying(base + c); s[c] = varying(base + 3 + c); }
      break;
    }
    case Shading::kPhong: {
      const float p[3] = {varying(kWorldPos), varying(kWorldPos + 1), varying(kWorldPos + 2)};
      float n[3] = {varying(kNormal), varying(kNormal + 1), varying(kNormal + 2)};
      simd::normalize3(n);
      if (t.back_facing && draw.flip_back_normals)
        for (float& c : n) c = -c;
      simd::phongLight(frame.lighting, p, n, d, s);
      break;
    }
  }
  const size_t pixel = size_t(py) * frame.width + px;
  uint8_t* dst = target.fb.color + size_t(py) * target.fb.row_stride + size_t(px) * 4;
  const bool bgra = target.fb.format == PixelFormat::kBGRA8;
  uint8_t rgb[3];
  for (int c = 0; c < 3; ++c) {
    float color = simd::phongCombine(frame.ambient_ka[c], albedo[c], d[c], s[c]);
    if (m.alpha_mode == AlphaMode::kBlend) {
      const uint8_t old = dst[bgra ? 2 - c : c];
      const float prev = target.srgb ? float(target.srgb_decode[old]) / 65535.0f : float(old) / 255.0f;
      const float a = simd::clamp01(albedo[3]);
      color = simd::clamp01(color) * a + prev * (1.0f - a);
    }
    rgb[c] = target.srgb ? simd::encodeSrgb8(color, target.srgb_encode) : simd::encodeLinear8(color);
  }
  storePixel(target.fb, px, py, rgb);
  if (m.alpha_mode != AlphaMode::kBlend) target.depth[pixel] = z;
  ++stats->pixels_shaded;
  (void)scene;
}

void rasterize(const Scene& scene, const Frame& frame, const Draw& draw,
               const simd::TextureView* tex, const TriangleSetup& t, const float flat_ds[6],
               uint32_t* coverage_count, Target& target, RenderStats* stats) {
  for (int py = t.min_y; py <= t.max_y; ++py) {
    for (int px = t.min_x; px <= t.max_x; ++px) {
      const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
      if (edgeValue(t, 0, cx, cy) < 0 || edgeValue(t, 1, cx, cy) < 0 || edgeValue(t, 2, cx, cy) < 0)
        continue;
      if (coverage_count) ++coverage_count[size_t(py) * frame.width + px];
      const float dx = (float(px) + 0.5f) - t.origin_x;
      const float dy = (float(py) + 0.5f) - t.origin_y;
      float z = evalPlane(t.z, dx, dy);
      z = z > 0.0f ? z : 0.0f;
      z = z < 1.0f ? z : 1.0f;
      if (!(z < target.depth[size_t(py) * frame.width + px])) continue;
      shadePixel(scene, frame, draw, tex, t, flat_ds, px, py, z, target, stats);
    }
  }
}

}  // namespace

void renderReference(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                     const RenderOptions& options, const FramebufferView& fb, RenderStats* stats) {
  Target target{fb, std::vector<float>(size_t(fb.width) * fb.height, 1.0f),
                simd::srgbEncodeTable(), simd::srgbDecodeTable(), frame.srgb};
  const uint8_t black[3] = {0, 0, 0};
  for (int y = 0; y < fb.height; ++y)
    for (int x = 0; x < fb.width; ++x) storePixel(fb, x, y, black);

  std::vector<ClipVertex> verts;
  TriangleSetup setup;
  for (const Draw& draw : draws) {
    transformVertices(frame, draw, &verts);
    const uint32_t mask = varyingMask(frame, draw);
    simd::TextureView view{};
    const simd::TextureView* tex = nullptr;
    if (draw.texture >= 0) {
      view = textureView(frame, scene, draw);
      tex = &view;
    }
    const std::vector<uint32_t>& idx = draw.prim->indices;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
      ++stats->triangles_in;
      const ClipVertex* tri[3] = {&verts[idx[i]], &verts[idx[i + 1]], &verts[idx[i + 2]]};
      ClipVertex poly[kMaxClipVertices];
      bool clipped = false;
      const int n = clipTriangle(frame, *tri[0], *tri[1], *tri[2], poly, &clipped);
      if (clipped) ++stats->triangles_clipped;
      if (n < 3) { ++stats->triangles_culled; continue; }
      float flat_ds[2][6] = {};  // flat lighting, front and back, computed once per face
      bool flat_done[2] = {false, false};
      bool drew = false;
      for (int k = 1; k + 1 < n; ++k) {
        bool culled = false;
        if (!setupTriangle(frame, draw, poly[0], poly[k], poly[k + 1], mask, &setup, &culled))
          continue;
        const int side = setup.back_facing ? 1 : 0;
        if (frame.shading == Shading::kFlat && !flat_done[side]) {
          faceLighting(frame, draw, tri, setup.back_facing, flat_ds[side], flat_ds[side] + 3);
          flat_done[side] = true;
        }
        ++stats->triangles_drawn;
        drew = true;
        rasterize(scene, frame, draw, tex, setup, flat_ds[side], options.coverage_count, target, stats);
      }
      if (!drew) ++stats->triangles_culled;
    }
  }
  if (fb.depth)
    for (int y = 0; y < fb.height; ++y) {
      float* row = reinterpret_cast<float*>(reinterpret_cast<uint8_t*>(fb.depth) + size_t(y) * fb.depth_row_stride);
      for (int x = 0; x < fb.width; ++x) row[x] = target.depth[size_t(y) * fb.width + x];
    }
}

}  // namespace tessera::pipeline
