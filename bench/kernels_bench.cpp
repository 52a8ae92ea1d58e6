// Per-family kernel benchmarks — coverage, interpolation, texture fetch, shading — per
// Highway target against their scalar twins (simd/include/tessera/simd/arrays.h), on data
// that stays in L1/L2. Items are pixels (coverage: covered pixels; interpolation: pixels),
// samples (texture) or fragments (shading); compare items_per_second of <TARGET> and twin
// rows of one run. Labels name the target and thread count (the context, from
// tessera_bench.cpp's main, the CPU).
//
//   Kernel/coverage/<set>/<TARGET|twin>   visibility_triangle over one 64x64 tile, depth reset
//                                         each iteration; sets: large (16 overlapping
//                                         triangles about the tile's size), mesh16 / mesh8 /
//                                         mesh4 / mesh2 (a jittered grid of cells of that many
//                                         pixels, two triangles each: every pixel covered once)
//   Kernel/interp/<set>/<TARGET|twin>     interpolate_row over 64 rows of 64 pixels; sets:
//                                         phong (6 varyings: position, normal), textured
//                                         (8: + uv)
//   Kernel/texture/<filter>/<TARGET|twin> sample_array, 4096 samples of a 64x64 pixel block
//                                         (in 4x4 blocks, the resolve's order) mapped onto a
//                                         128x128 sRGB texture with a mip chain,
//                                         REPEAT: nearest (1 texel/pixel, no mips), bilinear
//                                         (magnified, no mips), trilinear (minified 2-3.5x,
//                                         LOD constant along rows, varying down the block)
//   Kernel/shade/<lights>/<TARGET|twin>   shade_array, 1024 fragments of a lit hemisphere,
//                                         sRGB out: 1light (a point light at the eye, as the
//                                         frame benchmarks), 4lights (2 attenuated point + 2
//                                         directional)
//   Kernel/vertex/<set>/<TARGET|twin>     the vertex stage, transformVertices() of 2048 vertices
//                                         (the fast path's block) with the kernels, or scalar
//                                         (twin: the reference path's loop); items: vertices;
//                                         sets: phong (positions, normals, uv0, as the grid and
//                                         sphere scenes), bare (positions only); records: the
//                                         phong set as the fast path runs it with Phong shading,
//                                         transformToRecords() (set-up records of world position,
//                                         normal, uv0 and screen triples, no full records); its
//                                         twin: the scalar loop, then setupRecord() per vertex
//
//   Kernel/cull/<set>/<TARGET|twin>       cull_triangles over 32k triangles of a jittered grid:
//                                         mesh1.5 (1.5-pixel cells: half cover no pixel
//                                         centre), mesh4 (4-pixel cells); twin: cullTriangle()
//   Kernel/setup/<set>/<TARGET|twin>      setup_triangles of the vertex set's grid triangles
//                                         from their set-up records (Phong, uv0: ten planes
//                                         each), in runs of 32; twin: setupTriangles(); items:
//                                         triangles; sets: triangles (cells of about 20x40
//                                         pixels), dense (the grid a third the size)
//
//   Kernel/store/<mode>/<TARGET|twin>     store_row: a 1920x1080 RGBA8 frame written tile by
//                                         tile (64x64, as the resolve does) from one tile's
//                                         rows, into FrameMemory — the one benchmark whose data
//                                         does not stay in cache; modes: stream (as the fast
//                                         path writes such a frame), plain; twin:
//                                         storeRowTwin(); items: pixels
//
//   build/bench/tessera-bench --benchmark_filter='Kernel/(coverage|interp|texture|shade|vertex|cull|setup|store)/'
//                             --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline.h"
#include "tessera/render.h"
#include "tessera/simd/arrays.h"
#include "tessera/simd/color.h"
#include "tessera/simd/dispatch.h"
#include "tessera/simd/setup.h"
#include "tessera/simd/store.h"

namespace {

using tessera::simd::Kernels;
namespace simd = tessera::simd;

float unit(std::mt19937& rng) { return float(rng() >> 8) * (1.0f / 16777216.0f); }

void label(benchmark::State& state, const Kernels* kernels, int64_t items_per_iteration) {
  state.SetItemsProcessed(int64_t(state.iterations()) * items_per_iteration);
  state.SetLabel(std::string("target=") + (kernels ? kernels->name : "twin(baseline scalar)") + " threads=1");
}

// ---------------------------------------------------------------------------------------------
// Coverage

constexpr int kFrameW = 1920, kFrameH = 1080;
constexpr int kTile = 64, kTileStride = kTile + 16;
constexpr int kTileX = 640, kTileY = 448;  // a tile in the middle of the frame

// Triangle set-up by the set-up's own simd::setupEdges (no face culling), and a depth plane
// (coverage reads nothing else).
bool setupTriangle(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2, float z,
                   simd::TriangleSetup* out) {
  simd::TriangleSetup t{};
  const int32_t x[3] = {x0, x1, x2}, y[3] = {y0, y1, y2};
  bool swapped;
  if (!simd::setupEdges(x, y, {kFrameW, kFrameH, false, false}, &t, &swapped)) return false;
  t.back_facing = 0;
  t.origin_x = float(t.x[0]) / 256.0f;
  t.origin_y = float(t.y[0]) / 256.0f;
  t.z = {z, 1e-4f, -2e-4f};
  *out = t;
  return true;
}

struct CoverageSet {
  std::vector<simd::TriangleSetup> triangles;
  int64_t covered = 0;  // covered pixels of the tile, per pass over the set
};

CoverageSet coverageSet(int cell) {  // cell 0: "large"
  std::mt19937 rng(7);
  CoverageSet s;
  auto add = [&](int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2) {
    simd::TriangleSetup t;
    if (setupTriangle(x0, y0, x1, y1, x2, y2, 0.1f + 0.8f * unit(rng), &t)) s.triangles.push_back(t);
  };
  if (cell == 0) {
    while (s.triangles.size() < 16) {
      int32_t v[6];
      for (int i = 0; i < 6; ++i) v[i] = ((i & 1) ? kTileY : kTileX) * 256 + int32_t(unit(rng) * (kTile + 32) * 256) - 16 * 256;
      add(v[0], v[1], v[2], v[3], v[4], v[5]);
    }
  } else {
    // Grid vertices jittered by up to a third of a cell, shared by the neighbouring cells.
    const int n = kTile / cell + 1;
    std::vector<int32_t> gx(size_t(n * n)), gy(size_t(n * n));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const bool border = i == 0 || j == 0 || i == n - 1 || j == n - 1;
        const int32_t jitter = border ? 0 : cell * 256 / 3;
        gx[size_t(j * n + i)] = (kTileX + i * cell) * 256 + int32_t((unit(rng) * 2 - 1) * jitter);
        gy[size_t(j * n + i)] = (kTileY + j * cell) * 256 + int32_t((unit(rng) * 2 - 1) * jitter);
      }
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const size_t a = size_t(j * n + i), b = a + 1, c = a + size_t(n), d = c + 1;
        add(gx[a], gy[a], gx[b], gy[b], gx[c], gy[c]);
        add(gx[b], gy[b], gx[d], gy[d], gx[c], gy[c]);
      }
  }
  for (const simd::TriangleSetup& t : s.triangles)
    for (int py = std::max(t.min_y, kTileY); py <= std::min(t.max_y, kTileY + kTile - 1); ++py)
      for (int px = std::max(t.min_x, kTileX); px <= std::min(t.max_x, kTileX + kTile - 1); ++px) {
        const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
        s.covered += simd::edgeValue(t, 0, cx, cy) >= 0 && simd::edgeValue(t, 1, cx, cy) >= 0 &&
                     simd::edgeValue(t, 2, cx, cy) >= 0;
      }
  return s;
}

void coverageBenchmark(benchmark::State& state, int cell, const Kernels* kernels) {
  const CoverageSet set = coverageSet(cell);
  std::vector<float> depth(size_t(kTileStride) * kTile, 1.0f);
  std::vector<uint32_t> ids(depth.size(), simd::kNoRecord);
  uint64_t shaded = 0;
  simd::TileTarget tile{};
  tile.depth = depth.data();
  tile.ids = ids.data();
  tile.x0 = kTileX, tile.y0 = kTileY, tile.width = kTile, tile.height = kTile, tile.stride = kTileStride;
  tile.frame_width = kFrameW;
  tile.pixels_shaded = &shaded;
  for (auto _ : state) {
    std::fill(depth.begin(), depth.end(), 1.0f);  // the same depth tests every iteration
    for (size_t r = 0; r < set.triangles.size(); ++r) {
      if (kernels) kernels->visibility_triangle(set.triangles[r], uint32_t(r), tile);
      else simd::visibilityTriangleTwin(set.triangles[r], uint32_t(r), tile);
    }
    benchmark::DoNotOptimize(depth.data());
    benchmark::DoNotOptimize(ids.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, set.covered);
}

// ---------------------------------------------------------------------------------------------
// Interpolation

void interpBenchmark(benchmark::State& state, int32_t varyings, const Kernels* kernels) {
  std::mt19937 rng(11);
  simd::TriangleSetup t{};
  t.origin_x = kTileX - 3.25f;
  t.origin_y = kTileY - 7.5f;
  t.inv_w = {0.5f, 1e-4f, -3e-4f};
  for (simd::Plane& p : t.attr) p = {unit(rng) * 2 - 1, (unit(rng) * 2 - 1) * 0.01f, (unit(rng) * 2 - 1) * 0.01f};
  std::vector<float> out(size_t(varyings) * kTile);
  for (auto _ : state) {
    for (int32_t y = kTileY; y < kTileY + kTile; ++y) {
      if (kernels) kernels->interpolate_row(t, kTileX, y, kTile, simd::kWorldPos, varyings, out.data(), kTile);
      else simd::interpolateRowTwin(t, kTileX, y, kTile, simd::kWorldPos, varyings, out.data(), kTile);
      benchmark::DoNotOptimize(out.data());
      benchmark::ClobberMemory();
    }
  }
  label(state, kernels, int64_t(kTile) * kTile);
}

// ---------------------------------------------------------------------------------------------
// Texture fetch

enum class Filter { kNearest, kBilinear, kTrilinear };

struct TextureSet {
  std::vector<std::vector<uint8_t>> texels;
  std::vector<simd::TexLevel> levels;
  simd::TextureView view{};
  std::vector<float> u, v;
  std::vector<int32_t> lod8;
};

std::unique_ptr<TextureSet> textureSet(Filter f) {
  std::mt19937 rng(13);
  auto s = std::make_unique<TextureSet>();
  for (int32_t size = 128; size >= 1; size /= 2) {
    std::vector<uint8_t> data(simd::paddedTexels(size, size) * 4);
    for (uint8_t& b : data) b = uint8_t(rng());
    s->texels.push_back(std::move(data));
  }
  for (size_t i = 0; i < s->texels.size(); ++i) s->levels.push_back({s->texels[i].data(), 128 >> i, 128 >> i});
  s->view.levels = s->levels.data();
  s->view.level_count = f == Filter::kTrilinear ? int32_t(s->levels.size()) : 1;
  s->view.rgb_lut = simd::srgbDecodeTable();
  s->view.alpha_lut = simd::linearDecodeTable();
  s->view.sampler.mag_linear = s->view.sampler.min_linear = f != Filter::kNearest;
  s->view.sampler.mip = f == Filter::kTrilinear ? simd::MipMode::kLinear : simd::MipMode::kNone;
  // Pixel (x, y) of the block -> texel coordinates: rotated by 0.35 rad, `scale` texels per
  // pixel (for trilinear growing down the block, as on a receding floor); the samples in
  // 4x4-pixel blocks, rows of 4 within a block, as the resolve shades them.
  const float c = std::cos(0.35f), sn = std::sin(0.35f);
  for (int by = 0; by < kTile; by += 4)
    for (int bx = 0; bx < kTile; bx += 4)
      for (int y = by; y < by + 4; ++y) {
        const float scale =
            f == Filter::kNearest ? 1.0f : f == Filter::kBilinear ? 0.7f : 2.0f + 1.5f * float(y) / kTile;
        const int32_t lod = int32_t(std::log2(scale) * 256.0f);  // lodFixed8 of this footprint
        for (int x = bx; x < bx + 4; ++x) {
          s->u.push_back((float(x) * c - float(y) * sn) * scale / 128.0f + 0.3f);
          s->v.push_back((float(x) * sn + float(y) * c) * scale / 128.0f + 0.1f);
          s->lod8.push_back(lod);
        }
      }
  return s;
}

void textureBenchmark(benchmark::State& state, Filter f, const Kernels* kernels) {
  const std::unique_ptr<TextureSet> s = textureSet(f);
  const size_t n = s->u.size();
  std::vector<uint32_t> out(4 * n);
  for (auto _ : state) {
    if (kernels) kernels->sample_array(s->view, s->u.data(), s->v.data(), s->lod8.data(), n, out.data(), n);
    else simd::sampleArrayTwin(s->view, s->u.data(), s->v.data(), s->lod8.data(), n, out.data(), n);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(n));
}

// ---------------------------------------------------------------------------------------------
// Shading

struct ShadeSet {
  std::vector<float> planes[9];
  std::vector<simd::ShadeLight> lights;
  simd::LightingParams lighting{};
  simd::ShadeArrays in{};
};

std::unique_ptr<ShadeSet> shadeSet(int light_count) {
  std::mt19937 rng(17);
  auto s = std::make_unique<ShadeSet>();
  constexpr size_t kFragments = 1024;
  for (auto& p : s->planes) p.resize(kFragments);
  for (size_t i = 0; i < kFragments; ++i) {
    // A point of the unit hemisphere facing +z, its normal a little longer than unit (as
    // interpolated normals are), albedo anywhere.
    const float a = unit(rng) * 6.2831853f, r = std::sqrt(unit(rng)) * 0.95f;
    const float p[3] = {r * std::cos(a), r * std::sin(a), std::sqrt(1.0f - r * r)};
    for (int c = 0; c < 3; ++c) {
      s->planes[c][i] = p[c];
      s->planes[3 + c][i] = p[c] * 1.05f;
      s->planes[6 + c][i] = unit(rng);
    }
  }
  simd::ShadeLight eye_light{{0, 0, 5}, {0, 0, 1}, {1, 1, 1}, {1, 0, 0}, false};
  s->lights.push_back(eye_light);
  if (light_count > 1) {
    s->lights.push_back({{3, 2, 4}, {0, 0, 1}, {0.8f, 0.7f, 0.6f}, {1, 0.09f, 0.032f}, false});
    s->lights.push_back({{0, 0, 0}, {0.267f, 0.535f, 0.802f}, {0.3f, 0.3f, 0.4f}, {1, 0, 0}, true});
    s->lights.push_back({{0, 0, 0}, {-0.577f, 0.577f, 0.577f}, {0.2f, 0.25f, 0.2f}, {1, 0, 0}, true});
  }
  s->lighting.lights = s->lights.data();
  s->lighting.light_count = int32_t(s->lights.size());
  s->lighting.eye[0] = 0, s->lighting.eye[1] = 0, s->lighting.eye[2] = 5;
  s->lighting.kd = 0.8f, s->lighting.ks = 0.5f, s->lighting.shininess = 32.0f;  // the CLI defaults
  for (int c = 0; c < 3; ++c) {
    s->in.position[c] = s->planes[c].data();
    s->in.normal[c] = s->planes[3 + c].data();
    s->in.albedo[c] = s->planes[6 + c].data();
    s->in.ambient_ka[c] = 0.1f;
  }
  s->in.lighting = &s->lighting;
  s->in.srgb = true;
  return s;
}

void shadeBenchmark(benchmark::State& state, int light_count, const Kernels* kernels) {
  const std::unique_ptr<ShadeSet> s = shadeSet(light_count);
  const size_t n = s->planes[0].size();
  std::vector<uint32_t> out(n);
  for (auto _ : state) {
    if (kernels) kernels->shade_array(s->in, n, out.data());
    else simd::shadeArrayTwin(s->in, n, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(n));
}

// ---------------------------------------------------------------------------------------------
// Cull: a dense mesh's triangles (a jittered grid of `cell`/256-pixel cells, two triangles
// each, over the frame, vertex fields strided as in the engine's 12-byte screen vertices);
// at cell 384 (1.5 pixels) about half cover no pixel centre. Items: triangles.

struct CullSet {
  std::vector<int32_t> words;  // x, y, outcode per vertex
  std::vector<uint32_t> indices;
  simd::ScreenVertices v{};
  simd::CullParams p{kFrameW, kFrameH, true, false};
  explicit CullSet(int32_t cell) {
    std::mt19937 rng(4321);
    const int32_t cols = 160, rows = 100;  // 32k triangles: the vertices stay in L2
    for (int32_t r = 0; r <= rows; ++r)
      for (int32_t c = 0; c <= cols; ++c) {
        words.push_back(600 * 256 + c * cell + int32_t(rng() % 64) - 32);
        words.push_back(400 * 256 + r * cell + int32_t(rng() % 64) - 32);
        words.push_back(0);
      }
    for (uint32_t r = 0; r < uint32_t(rows); ++r)
      for (uint32_t c = 0; c < uint32_t(cols); ++c) {
        const uint32_t a = r * (cols + 1) + c, b = a + 1, d = a + uint32_t(cols) + 1, e = d + 1;
        for (uint32_t i : {a, d, b, b, d, e}) indices.push_back(i);  // counter-clockwise on screen
      }
    v = {words.data(), words.data() + 1, reinterpret_cast<const uint32_t*>(words.data() + 2), 3};
  }
  size_t triangles() const { return indices.size() / 3; }
};

void cullBenchmark(benchmark::State& state, int32_t cell, const Kernels* kernels) {
  const CullSet set(cell);
  std::vector<uint8_t> codes(set.triangles());
  for (auto _ : state) {
    if (kernels) {
      kernels->cull_triangles(set.indices.data(), set.triangles(), set.v, set.p, codes.data(), nullptr);
    } else {
      for (size_t t = 0; t < set.triangles(); ++t) {
        const uint32_t* tri = &set.indices[3 * t];
        codes[t] = simd::cullTriangle(set.v, tri[0], tri[1], tri[2], set.p);
      }
    }
    benchmark::DoNotOptimize(codes.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(set.triangles()));
}

// ---------------------------------------------------------------------------------------------
// Vertex stage

struct VertexSet {
  tessera::Primitive prim;
  tessera::pipeline::Frame frame;
  tessera::pipeline::Draw draw;
};

// A 2048-vertex patch of a wavy grid in front of a 1920x1080 camera, rotated and scaled.
std::unique_ptr<VertexSet> vertexSet(bool attributes) {
  auto s = std::make_unique<VertexSet>();
  std::mt19937 rng(11);
  for (int i = 0; i < 2048; ++i) {
    const float x = float(i % 64) / 32.0f - 1.0f, y = float(i / 64) / 16.0f - 1.0f;
    s->prim.positions.push_back({x, y, 0.1f * unit(rng)});
    if (attributes) {
      s->prim.normals.push_back(glm::normalize(glm::vec3(unit(rng) - 0.5f, unit(rng) - 0.5f, 1.0f)));
      s->prim.uv0.push_back({x, y});
    }
  }
  tessera::pipeline::Frame& f = s->frame;
  f.width = kFrameW;
  f.height = kFrameH;
  f.view_proj = glm::perspective(glm::radians(45.0f), float(kFrameW) / kFrameH, 0.03f, 30.0f) *
                glm::lookAt(glm::vec3(0.3f, 0.4f, 3.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
  f.guard_x = 32768.0f / kFrameW;
  f.guard_y = 32768.0f / kFrameH;
  f.shading = tessera::Shading::kPhong;
  s->draw.prim = &s->prim;
  s->draw.world = glm::scale(glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0)), glm::vec3(1.5f));
  s->draw.normal_matrix = glm::transpose(glm::inverse(glm::mat3(s->draw.world)));
  return s;
}

void vertexBenchmark(benchmark::State& state, bool attributes, const Kernels* kernels) {
  const std::unique_ptr<VertexSet> s = vertexSet(attributes);
  const size_t n = s->prim.positions.size();
  std::vector<tessera::pipeline::ClipVertex> out(n);
  for (auto _ : state) {
    tessera::pipeline::transformVertices(s->frame, s->draw, 0, n, out.data(), kernels);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(n));
}

void vertexRecordsBenchmark(benchmark::State& state, const Kernels* kernels) {
  namespace pl = tessera::pipeline;
  const std::unique_ptr<VertexSet> s = vertexSet(true);
  s->draw.texture = 0;  // world position, normal, uv0: 8 varyings
  const pl::VaryingList list = pl::varyingList(pl::varyingMask(s->frame, s->draw));
  const size_t n = s->prim.positions.size(), words = simd::kSetupHead + list.count;
  std::vector<float> records(n * words);
  std::vector<uint32_t> screen(3 * n);
  std::vector<pl::ClipVertex> full(kernels ? 0 : n);
  for (auto _ : state) {
    if (kernels) {
      pl::transformToRecords(s->frame, s->draw, 0, n, list, records.data(), screen.data(), *kernels);
    } else {
      pl::transformVertices(s->frame, s->draw, 0, n, full.data());
      for (size_t i = 0; i < n; ++i) {
        pl::setupRecord(full[i], list, records.data() + i * words);
        screen[3 * i] = uint32_t(full[i].sx);
        screen[3 * i + 1] = uint32_t(full[i].sy);
        screen[3 * i + 2] = full[i].outcode;
      }
    }
    benchmark::DoNotOptimize(records.data());
    benchmark::DoNotOptimize(screen.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(n));
}

// Set-up: the triangles of the vertex set's grid (rows of 64 vertices, two triangles per
// cell) from the set-up records the fast path reads with Phong shading and uv0 (8 varyings:
// ten planes per triangle), in runs of 32 as the fast path's regions hand them over, the
// grid shrunk by `shrink` (1: cells of about 20 x 40 pixels; 1/3: a dense mesh's, which the
// set-up takes in 32-bit lanes). Items: triangles.
void setupTrianglesBenchmark(benchmark::State& state, float shrink, const Kernels* kernels) {
  namespace pl = tessera::pipeline;
  const std::unique_ptr<VertexSet> s = vertexSet(true);
  s->draw.texture = 0;
  s->draw.world = glm::scale(s->draw.world, glm::vec3(shrink));
  s->draw.normal_matrix = glm::transpose(glm::inverse(glm::mat3(s->draw.world)));
  const pl::VaryingList list = pl::varyingList(pl::varyingMask(s->frame, s->draw));
  const size_t n = s->prim.positions.size(), words = simd::kSetupHead + list.count;
  std::vector<float> records(n * words + simd::kSetupPlanesOverread);
  std::vector<uint32_t> screen(3 * n);
  pl::transformToRecords(s->frame, s->draw, 0, n, list, records.data(), screen.data(), simd::bestKernels());
  std::vector<simd::TriangleVertices> tris;
  constexpr uint32_t kRow = 64;
  for (uint32_t a = 0; a + kRow + 1 < n; ++a) {
    if (a % kRow == kRow - 1) continue;
    tris.push_back({0, {a, a + kRow, a + 1}});
    tris.push_back({0, {a + 1, a + kRow, a + kRow + 1}});
  }
  const simd::SetupRecords r{records.data(), words, 0, list.slots, list.count};
  const simd::CullParams p{kFrameW, kFrameH, false, false};
  constexpr size_t kRun = 32;
  std::vector<simd::TriangleSetup> out(kRun);
  uint8_t kept[kRun];
  size_t made = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < tris.size(); i += kRun) {
      const size_t m = std::min(kRun, tris.size() - i);
      made += kernels ? kernels->setup_triangles(r, tris.data() + i, m, p, out.data(), kept)
                      : simd::setupTriangles(r, tris.data() + i, m, p, out.data(), kept);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  if (made == 0) state.SkipWithError("no triangle set up");
  label(state, kernels, int64_t(tris.size()));
}

// Framebuffer rows: a 1080p frame written tile by tile from one tile's rows (in cache, as a
// resolved tile is). Items: pixels.
void storeBenchmark(benchmark::State& state, bool stream, const Kernels* kernels) {
  constexpr int kWidth = 1920, kHeight = 1080, kTile = 64;
  const size_t stride = size_t(kWidth) * 4;
  tessera::FrameMemory frame(stride * kHeight);
  std::vector<uint32_t> tile(kTile * kTile);
  for (size_t i = 0; i < tile.size(); ++i) tile[i] = uint32_t(i * 2654435761u);
  for (auto _ : state) {
    for (int ty = 0; ty < kHeight; ty += kTile)
      for (int tx = 0; tx < kWidth; tx += kTile)
        for (int y = 0; y < std::min(kTile, kHeight - ty); ++y) {
          uint8_t* dst = frame.data() + size_t(ty + y) * stride + size_t(tx) * 4;
          const uint8_t* src = reinterpret_cast<const uint8_t*>(tile.data() + size_t(y) * kTile);
          if (kernels) kernels->store_row(dst, src, kTile, false, stream);
          else simd::storeRowTwin(dst, src, kTile, false);
        }
    simd::streamFence();
    benchmark::DoNotOptimize(frame.data());
    benchmark::ClobberMemory();
  }
  label(state, kernels, int64_t(kWidth) * kHeight);
}

// ---------------------------------------------------------------------------------------------
// Registration: every variant on every target this CPU runs, then its twin.

using Body = std::function<void(benchmark::State&, const Kernels*)>;

void registerFamily(const std::string& family, const std::string& variant, const Body& body) {
  const std::string base = "Kernel/" + family + "/" + variant + "/";
  for (int64_t t : simd::availableTargets()) {
    const Kernels* kernels = simd::kernelsFor(t);
    benchmark::RegisterBenchmark((base + simd::targetName(t)).c_str(),
                                 [body, kernels](benchmark::State& s) { body(s, kernels); });
  }
  benchmark::RegisterBenchmark((base + "twin").c_str(), [body](benchmark::State& s) { body(s, nullptr); });
}

[[maybe_unused]] const bool registered = [] {
  const std::pair<const char*, int> coverage[] = {{"large", 0}, {"mesh16", 16}, {"mesh8", 8}, {"mesh4", 4}, {"mesh2", 2}};
  for (const auto& c : coverage) {
    const int cell = c.second;
    registerFamily("coverage", c.first, [cell](benchmark::State& s, const Kernels* k) { coverageBenchmark(s, cell, k); });
  }
  const std::pair<const char*, int32_t> interp[] = {{"phong", 6}, {"textured", 8}};
  for (const auto& c : interp) {
    const int32_t n = c.second;
    registerFamily("interp", c.first, [n](benchmark::State& s, const Kernels* k) { interpBenchmark(s, n, k); });
  }
  const std::pair<const char*, Filter> texture[] = {
      {"nearest", Filter::kNearest}, {"bilinear", Filter::kBilinear}, {"trilinear", Filter::kTrilinear}};
  for (const auto& c : texture) {
    const Filter f = c.second;
    registerFamily("texture", c.first, [f](benchmark::State& s, const Kernels* k) { textureBenchmark(s, f, k); });
  }
  const std::pair<const char*, int> shade[] = {{"1light", 1}, {"4lights", 4}};
  for (const auto& c : shade) {
    const int lights = c.second;
    registerFamily("shade", c.first, [lights](benchmark::State& s, const Kernels* k) { shadeBenchmark(s, lights, k); });
  }
  const std::pair<const char*, int32_t> cull[] = {{"mesh1.5", 384}, {"mesh4", 1024}};
  for (const auto& c : cull) {
    const int32_t cell = c.second;
    registerFamily("cull", c.first, [cell](benchmark::State& s, const Kernels* k) { cullBenchmark(s, cell, k); });
  }
  for (const bool attributes : {true, false})
    registerFamily("vertex", attributes ? "phong" : "bare",
                   [attributes](benchmark::State& s, const Kernels* k) { vertexBenchmark(s, attributes, k); });
  registerFamily("vertex", "records", vertexRecordsBenchmark);
  const std::pair<const char*, float> setup[] = {{"triangles", 1.0f}, {"dense", 1.0f / 3.0f}};
  for (const auto& c : setup) {
    const float shrink = c.second;
    registerFamily("setup", c.first, [shrink](benchmark::State& s, const Kernels* k) { setupTrianglesBenchmark(s, shrink, k); });
  }
  for (const bool stream : {true, false})
    registerFamily("store", stream ? "stream" : "plain",
                   [stream](benchmark::State& s, const Kernels* k) { storeBenchmark(s, stream, k); });
  return true;
}();

}  // namespace
