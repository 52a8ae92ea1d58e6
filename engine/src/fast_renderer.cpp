// The fast path: triangles are set up in submission order, binned into square tiles, and
// each tile is rasterized and shaded by the SIMD kernels from its own colour and depth
// memory, then resolved to the framebuffer once. Bins keep submission order, so the result
// equals the reference byte for byte.
//
// Opaque triangles are shaded deferred: the visibility kernel records, per pixel, the last
// triangle that passed the depth test, and the resolve kernel shades each such pixel once
// with full vectors. That is the forward result exactly (an opaque fragment's colour does not
// depend on what it covers), without shading hidden fragments or running mostly-empty
// vectors over tiny triangles. Masked and blended triangles are shaded forward, in order,
// after the pending opaque pixels of the tile have been resolved.
//
// Memory: the frame in tile-major order (colour, depth, visible-triangle ids), plus a batch
// of at most kBatch (kParallelBatch with workers) triangle records and their bins; a scene
// with more triangles is rasterized in batches. All of it lives in a per-thread arena reused
// from frame to frame, so a steady stream of frames allocates only two small per-draw arrays.
// A tile is cleared when its first triangle arrives; tiles no triangle touches are resolved
// straight from the clear values.
#include <algorithm>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "pipeline.h"

namespace tessera::pipeline {
namespace {

// Triangle records per batch: ~2 MiB, mostly cache-resident, on one thread; with workers,
// larger batches mean fewer parallel phases (idle TBB workers spin, and on few cores steal
// time from the serial front end between phases).
constexpr size_t kBatch = 1 << 12;
constexpr size_t kParallelBatch = 1 << 16;
constexpr int kRowPadding = 16;     // lets kernels load/store whole vectors at row ends

constexpr uint32_t kClearColor = 0xFF000000u;

struct Tiles {
  int size = 0, columns = 0, rows = 0, stride = 0;
  std::vector<uint32_t> color;
  std::vector<float> depth;
  std::vector<uint32_t> ids;
  std::vector<uint8_t> touched;
  size_t tileElements() const { return size_t(size) * stride; }
};

struct Arena {
  Tiles tiles;
  std::vector<uint32_t> busy;         // the tiles with work in the current batch
  std::vector<uint64_t> tile_shaded;  // per tile: fragments shaded (summed after a batch)
  std::unique_ptr<tbb::task_arena> workers;
  int worker_count = 0;
  std::vector<simd::TriangleSetup> records;
  std::vector<uint32_t> record_draw;
  std::vector<std::vector<uint32_t>> bins;
  std::vector<ClipVertex> verts;
};

simd::TileTarget tileTarget(Tiles& tiles, int index, const FramebufferView& fb,
                            const RenderOptions& options, uint64_t* shaded) {
  simd::TileTarget t;
  const int tx = index % tiles.columns, ty = index / tiles.columns;
  t.color = tiles.color.data() + size_t(index) * tiles.tileElements();
  t.depth = tiles.depth.data() + size_t(index) * tiles.tileElements();
  t.ids = tiles.ids.data() + size_t(index) * tiles.tileElements();
  t.x0 = tx * tiles.size;
  t.y0 = ty * tiles.size;
  t.width = std::min(tiles.size, fb.width - t.x0);
  t.height = std::min(tiles.size, fb.height - t.y0);
  t.stride = tiles.stride;
  t.coverage_count = options.coverage_count;
  t.frame_width = fb.width;
  t.pixels_shaded = shaded;
  return t;
}

}  // namespace

void renderFast(const Scene& scene, const Frame& frame, const std::vector<Draw>& draws,
                const RenderOptions& options, const FramebufferView& fb,
                const simd::Kernels& kernels, RenderStats* stats) {
  // The calling thread's arena. Workers must use this reference: naming the thread_local
  // inside a lambda that runs on a worker would reach the worker's own, empty arena.
  static thread_local Arena thread_arena;
  Arena& arena = thread_arena;
  Tiles& tiles = arena.tiles;
  tiles.size = options.tile_size;
  tiles.columns = (fb.width + tiles.size - 1) / tiles.size;
  tiles.rows = (fb.height + tiles.size - 1) / tiles.size;
  tiles.stride = tiles.size + kRowPadding;
  const size_t tile_count = size_t(tiles.columns) * tiles.rows;
  tiles.color.resize(tile_count * tiles.tileElements());
  tiles.depth.resize(tile_count * tiles.tileElements());
  tiles.ids.resize(tile_count * tiles.tileElements());
  tiles.touched.assign(tile_count, 0);

  std::vector<simd::TextureView> views(draws.size());
  std::vector<simd::DrawParams> params(draws.size());
  for (size_t i = 0; i < draws.size(); ++i) {
    if (draws[i].texture >= 0) views[i] = textureView(frame, scene, draws[i]);
    params[i] = drawParams(frame, draws[i], draws[i].texture >= 0 ? &views[i] : nullptr);
  }

  // Threads: tiles are independent, each owned by one worker while its bin runs, so no
  // lock touches pixel memory and the order inside each bin is the submission order.
  const int threads = options.threads > 0 ? options.threads
                                          : int(std::max(1u, std::thread::hardware_concurrency()));
  stats->threads = threads;

  std::vector<simd::TriangleSetup>& records = arena.records;  // `batch` slots, `count` used
  std::vector<uint32_t>& record_draw = arena.record_draw;
  std::vector<std::vector<uint32_t>>& bins = arena.bins;
  const size_t batch = threads == 1 ? kBatch : kParallelBatch;
  if (records.size() < batch) {
    records.resize(batch);
    record_draw.resize(batch);
  }
  size_t count = 0;
  if (bins.size() < tile_count) bins.resize(tile_count);
  for (auto& bin : bins) bin.clear();
  if (threads > 1 && arena.worker_count != threads) {
    arena.workers = std::make_unique<tbb::task_arena>(threads);
    arena.worker_count = threads;
  }
  // A batch that touches few tiles (small triangles, spatially coherent) is cheaper serial.
  auto forEachTile = [&](size_t n, auto&& body) {
    if (threads == 1 || n < size_t(2 * threads)) {
      for (size_t i = 0; i < n; ++i) body(i);
      return;
    }
    arena.workers->execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) body(i);
      });
    });
  };
  arena.tile_shaded.assign(tile_count, 0);

  auto drawTile = [&](size_t tile) {
    const simd::TileTarget target = tileTarget(tiles, int(tile), fb, options, &arena.tile_shaded[tile]);
    if (!tiles.touched[tile]) {
      std::fill_n(target.color, tiles.tileElements(), kClearColor);
      std::fill_n(target.depth, tiles.tileElements(), 1.0f);
      std::fill_n(target.ids, tiles.tileElements(), simd::kNoRecord);
      tiles.touched[tile] = 1;
    }
    bool pending = false;  // pixels recorded by the visibility kernel, not yet shaded
    for (uint32_t r : bins[tile]) {
      const simd::DrawParams& p = params[record_draw[r]];
      if (p.alpha_mode == simd::AlphaMode::kOpaque) {
        kernels.visibility_triangle(records[r], r, target);
        pending = true;
        continue;
      }
      if (pending) kernels.resolve_tile(records.data(), record_draw.data(), params.data(), target);
      pending = false;
      kernels.raster_triangle(records[r], p, target);
    }
    if (pending) kernels.resolve_tile(records.data(), record_draw.data(), params.data(), target);
    bins[tile].clear();
  };
  auto flush = [&]() {
    arena.busy.clear();
    for (size_t tile = 0; tile < tile_count; ++tile)
      if (!bins[tile].empty()) arena.busy.push_back(uint32_t(tile));
    forEachTile(arena.busy.size(), [&](size_t i) { drawTile(arena.busy[i]); });
    count = 0;
  };

  std::vector<ClipVertex>& verts = arena.verts;
  const int shift = __builtin_ctz(unsigned(tiles.size));
  for (size_t d = 0; d < draws.size(); ++d) {
    forEachSetupTriangle(
        frame, draws[d], &verts, stats, [&]() -> simd::TriangleSetup& { return records[count]; },
        [&](const simd::TriangleSetup& setup) {
          const uint32_t r = uint32_t(count++);
          record_draw[r] = uint32_t(d);
          for (int ty = setup.min_y >> shift; ty <= setup.max_y >> shift; ++ty)
            for (int tx = setup.min_x >> shift; tx <= setup.max_x >> shift; ++tx)
              bins[size_t(ty) * tiles.columns + tx].push_back(r);
          if (count == batch) flush();
        });
  }
  flush();

  for (uint64_t n : arena.tile_shaded) stats->pixels_shaded += n;

  // Resolve: tile memory -> the caller's framebuffer (any alignment: rows are memcpy'd).
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  forEachTile(tile_count, [&](size_t tile) {
    const simd::TileTarget t = tileTarget(tiles, int(tile), fb, options, nullptr);
    const bool touched = tiles.touched[tile];
    uint32_t row[256 + kRowPadding];
    if (!touched) std::fill_n(row, t.width, kClearColor);
    for (int y = 0; y < t.height; ++y) {
      float* depth = fb.depth ? depthRow(fb, t.y0 + y) + t.x0 : nullptr;
      const uint32_t* src = touched ? t.color + size_t(y) * t.stride : row;
      if (touched && bgra) {
        for (int x = 0; x < t.width; ++x)
          row[x] = (src[x] & 0xFF00FF00u) | ((src[x] >> 16) & 0xFFu) | ((src[x] & 0xFFu) << 16);
        src = row;
      }
      std::memcpy(pixelAddress(fb, t.x0, t.y0 + y), src, size_t(t.width) * 4);
      if (!depth) continue;
      if (touched) std::copy(t.depth + size_t(y) * t.stride, t.depth + size_t(y) * t.stride + t.width, depth);
      else std::fill_n(depth, t.width, 1.0f);
    }
  });
}

}  // namespace tessera::pipeline
