// The fast path: triangles are set up in parallel, binned into square tiles in submission
// order, and each tile is rasterized and shaded by the SIMD kernels from its own colour and
// depth memory, then resolved to the framebuffer once. Bins keep submission order, so the
// result equals the reference byte for byte whatever the thread count.
//
// Front end, in rounds: a group of draws has its vertices transformed (in parallel over
// blocks of vertices), then its triangles are cut into chunks that are clipped and set up in
// parallel, each into its own stretch of the round's record slots. Binning then walks the
// chunks in order, so every bin lists triangles in submission order without locks. A chunk
// reserves the slots its triangles can fill, known exactly from the vector cull that runs
// ahead of set-up (one per triangle it keeps, more for one to be clipped). Each round's tiles
// are then rasterized in parallel, each tile by one worker at a time.
//
// Opaque triangles are shaded deferred: the visibility kernel records, per pixel, the last
// triangle that passed the depth test, and the resolve kernel shades each such pixel once
// with full vectors. That is the forward result exactly (an opaque fragment's colour does not
// depend on what it covers), without shading hidden fragments or running mostly-empty
// vectors over tiny triangles. Masked and blended triangles are shaded forward, in order,
// after the pending opaque pixels of the tile have been resolved.
//
// Memory: the frame in tile-major order (colour, depth, visible-triangle ids), a round of
// triangle records and their bins, and the transformed vertices of at most kVertexBudget
// vertices, or of one larger draw; a draw above kWindowVertices is drawn in windows of its
// vertices (only a draw whose chunks each reach across more than that needs more). All of it lives in the FastArena of the render context
// and is reused from frame to frame: steady rendering allocates nothing. A tile is cleared
// when its first triangle arrives; tiles no triangle touches are resolved straight from the
// clear values.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "pipeline.h"

#if defined(__SANITIZE_THREAD__)
#define TESSERA_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define TESSERA_TSAN 1
#endif
#endif
#ifndef TESSERA_TSAN
#define TESSERA_TSAN 0
#endif

namespace tessera::pipeline {
namespace {

// Record slots per round. Every round resolves each tile it touches once, so fewer rounds
// are cheaper, but their records should still be in cache when rasterized: on one thread
// 2^14 beat 2^12 by 16 % on the bunny and tied on grid 1000 and sphere 512; with workers,
// each parallel phase waits for its slowest worker (2^15 beat 2^14 by 5-6 % on 2 threads
// for sphere 512 and grid 1000; 2^16 tied).
constexpr size_t kRoundSlots = 1 << 14;
constexpr size_t kParallelRoundSlots = 1 << 15;
constexpr size_t kChunkTriangles = 512;   // set up by one worker
static_assert(kChunkTriangles * kMaxSetupsPerTriangle <= kRoundSlots, "a round takes any one chunk");
constexpr size_t kCullBatchChunks = 1024; // culled ahead of set-up (512 KiB of codes)
constexpr size_t kVertexBlock = 2048;     // transformed by one worker
constexpr size_t kVertexBudget = 1 << 18; // vertices transformed ahead (~40 MiB)
constexpr size_t kWindowVertices = 1 << 20;  // a larger draw goes in windows of this many
constexpr int kRowPadding = 16;           // lets kernels load/store whole vectors at row ends

constexpr uint32_t kClearColor = 0xFF000000u;

struct Tiles {
  explicit Tiles(const Allocator* h) : color(h), depth(h), ids(h), touched(h) {}
  int size = 0, columns = 0, rows = 0, stride = 0;
  Scratch<uint32_t> color;
  Scratch<float> depth;
  Scratch<uint32_t> ids;
  Scratch<uint8_t> touched;
  size_t tileElements() const { return size_t(size) * stride; }
};

struct VertexJob {  // vertices [first, last) of draws[draw]
  uint32_t draw;
  size_t first, last;
};
struct Chunk {  // triangles [first, last) of draws[draw]
  uint32_t draw;
  size_t first, last;
};
struct ChunkResult {  // a chunk's stretch of record slots in this round, and what it did
  size_t base, capacity, count;
  SetupCounts counts;
};
struct TileRect {  // the tiles a record's bounding box overlaps, inclusive
  uint16_t x0, y0, x1, y1;
};

// What the cull kernel reads of a vertex, kept apart from what set-up reads (written by the
// vertex kernel, or copied out of the 140-byte ClipVertex while it is still in cache): a
// dense mesh's vertices outgrow the caches, and the cull reads every vertex of every
// triangle, the set-up only the survivors'.
struct ScreenVertex {  // the vertex kernel's screen triple (simd/vertex.h)
  int32_t x, y;
  uint32_t outcode;
};
static_assert(sizeof(ScreenVertex) == 12, "three words");
simd::ScreenVertices screenVertices(const ScreenVertex* v, size_t first_vertex) {
  return {&v->x, &v->y, &v->outcode, 3, uint32_t(first_vertex)};
}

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

struct FastArena {
  explicit FastArena(const Allocator* h)
      : tiles(h), busy(h), tile_shaded(h), records(h), record_draw(h), rects(h), bins(h),
        verts(h), vertex_records(h), screen(h), vertex_base(h), record_base(h), varying_lists(h), vertex_first(h), vertex_jobs(h), chunks(h), codes(h), slots(h), results(h), views(h), params(h),
        hooks(h) {}
  Tiles tiles;
  Scratch<uint32_t> busy;         // the tiles with work in the current round
  Scratch<uint64_t> tile_shaded;  // per tile: fragments shaded (summed after the frame)
  Scratch<simd::TriangleSetup> records;  // the round's slots
  Scratch<uint32_t> record_draw;
  Scratch<TileRect> rects;
  Scratch<Scratch<uint32_t>> bins;
  Scratch<ClipVertex> verts;       // the current draw group's vertices: full ones, or
  Scratch<float> vertex_records;   // their set-up records (setupFromRecords)
  Scratch<ScreenVertex> screen;    // and their window positions and outcodes
  Scratch<size_t> vertex_base;     // per draw of the group: where its vertices start in verts
  Scratch<size_t> record_base;     // and its set-up records in vertex_records
  Scratch<VaryingList> varying_lists;  // and the varyings those hold
  Scratch<size_t> vertex_first;    // and the index of the first of them (0 but in a window)
  Scratch<VertexJob> vertex_jobs;
  Scratch<Chunk> chunks;
  Scratch<uint8_t> codes;          // cull codes of a batch of chunks, kChunkTriangles per chunk
  Scratch<size_t> slots;           // and the record slots each chunk can fill
  Scratch<ChunkResult> results;
  Scratch<simd::TextureView> views;
  Scratch<simd::DrawParams> params;
  std::unique_ptr<tbb::task_arena> workers;
  int worker_count = 0;
  const Allocator* hooks;

  size_t bytes() const {
    size_t n = scratchBytes(tiles.color) + scratchBytes(tiles.depth) + scratchBytes(tiles.ids) +
               scratchBytes(tiles.touched) + scratchBytes(busy) + scratchBytes(tile_shaded) +
               scratchBytes(records) + scratchBytes(record_draw) + scratchBytes(rects) +
               scratchBytes(bins) + scratchBytes(verts) + scratchBytes(vertex_records) + scratchBytes(screen) +
               scratchBytes(vertex_base) + scratchBytes(record_base) + scratchBytes(varying_lists) +
               scratchBytes(vertex_first) +
               scratchBytes(vertex_jobs) + scratchBytes(chunks) + scratchBytes(codes) + scratchBytes(slots) +
               scratchBytes(results) +
               scratchBytes(views) + scratchBytes(params);
    for (const auto& bin : bins) n += scratchBytes(bin);
    return n;
  }
};

void FastArenaDeleter::operator()(FastArena* arena) const { delete arena; }
FastArenaPtr makeFastArena(const Allocator* hooks) { return FastArenaPtr(new FastArena(hooks)); }
size_t fastArenaBytes(const FastArena& arena) { return arena.bytes(); }

void renderFast(FastArena& arena, const Scene& scene, const Frame& frame,
                const std::vector<Draw>& draws, const RenderOptions& options,
                const FramebufferView& fb, const simd::Kernels& kernels, RenderStats* stats) {
  Stopwatch clock;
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
  arena.tile_shaded.assign(tile_count, 0);

  Scratch<simd::TextureView>& views = arena.views;
  Scratch<simd::DrawParams>& params = arena.params;
  views.resize(draws.size());
  params.resize(draws.size());
  for (size_t i = 0; i < draws.size(); ++i) {
    if (draws[i].texture >= 0) views[i] = textureView(frame, scene, draws[i]);
    params[i] = drawParams(frame, draws[i], draws[i].texture >= 0 ? &views[i] : nullptr);
  }

  // Threads: tiles are independent, each owned by one worker while its bin runs, so no
  // lock touches pixel memory and the order inside each bin is the submission order.
  const int threads = options.threads > 0 ? options.threads
                                          : int(std::max(1u, std::thread::hardware_concurrency()));
  stats->threads = threads;
  if (threads > 1 && arena.worker_count != threads) {
    arena.workers = std::make_unique<tbb::task_arena>(threads);
    arena.worker_count = threads;
  }
  // body(i) for i in [0, n), on the workers when there are at least min_parallel items.
  auto forEach = [&](size_t n, size_t min_parallel, auto&& body) {
    if (threads == 1 || n < min_parallel) {
      for (size_t i = 0; i < n; ++i) body(i);
      return;
    }
#if TESSERA_TSAN
    // ThreadSanitizer cannot see the synchronisation inside Debian's uninstrumented libtbb,
    // so under TSan the same fork-join runs on plain threads that it can see: every race
    // it reports is then in tessera's own code.
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) body(i);
    };
    std::vector<std::thread> helpers;
    for (int t = 1; t < threads; ++t) helpers.emplace_back(work);
    work();
    for (std::thread& h : helpers) h.join();
#else
    arena.workers->execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) body(i);
      });
    });
#endif
  };

  Scratch<simd::TriangleSetup>& records = arena.records;
  Scratch<uint32_t>& record_draw = arena.record_draw;
  Scratch<TileRect>& rects = arena.rects;
  Scratch<Scratch<uint32_t>>& bins = arena.bins;
  const size_t round_slots = threads == 1 ? kRoundSlots : kParallelRoundSlots;
  if (records.size() < round_slots) {
    records.resize(round_slots);
    record_draw.resize(round_slots);
    rects.resize(round_slots);
  }
  if (bins.size() < tile_count) bins.resize(tile_count, Scratch<uint32_t>(ScratchAllocator<uint32_t>(arena.hooks)));
  for (auto& bin : bins) bin.clear();
  stats->stages.prepare_ms += clock.lap();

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
  // A round that touches few tiles (small triangles, spatially coherent) is cheaper serial.
  auto rasterRound = [&]() {
    arena.busy.clear();
    for (size_t tile = 0; tile < tile_count; ++tile)
      if (!bins[tile].empty()) arena.busy.push_back(uint32_t(tile));
    forEach(arena.busy.size(), size_t(2 * threads), [&](size_t i) { drawTile(arena.busy[i]); });
  };

  const int shift = __builtin_ctz(unsigned(tiles.size));
  const bool from_records = setupFromRecords(frame);
  // The lowest and highest vertex index of triangles [first, last) of a draw.
  auto indexWindow = [](const Draw& d, size_t first, size_t last, uint32_t* lo, uint32_t* hi) {
    const uint32_t* idx = d.prim->indices.data();
    uint32_t a = UINT32_MAX, b = 0;
    for (size_t i = 3 * first; i < 3 * last; ++i) {  // branch-free: the compiler vectorizes it
      a = std::min(a, idx[i]);
      b = std::max(b, idx[i]);
    }
    *lo = a;
    *hi = b;
  };
  size_t resume = 0;  // the first triangle of draws[group] not yet drawn
  for (size_t group = 0; group < draws.size();) {
    // The vertex stage for a group: whole draws of at most kVertexBudget vertices together,
    // one larger draw alone, or of a draw above kWindowVertices the window of its vertices
    // that a run of its chunks uses, at most kWindowVertices wide (a mesh's triangles mostly
    // use nearby vertices; when a single chunk already reaches across more, the rest of the
    // draw goes in one window of all its vertices), so that memory stays bounded for huge
    // meshes. (Windows of 2^15..2^18 vertices were tried for every large
    // draw, to keep vertices in cache until set-up: on grid 1000 they were 5-15 % slower on
    // two threads, more fork-join phases for no cache gain.)
    size_t group_end = group, total = 0;
    arena.vertex_base.clear();
    arena.vertex_first.clear();
    arena.vertex_jobs.clear();
    arena.chunks.clear();
    const Draw& head = draws[group];
    if (head.prim->positions.size() > kWindowVertices) {
      const size_t triangles = head.prim->indices.size() / 3;
      uint32_t lo = UINT32_MAX, hi = 0;
      size_t t = resume;
      for (; t < triangles; t += kChunkTriangles) {
        const size_t end = std::min(triangles, t + kChunkTriangles);
        uint32_t chunk_lo, chunk_hi;
        indexWindow(head, t, end, &chunk_lo, &chunk_hi);
        const uint32_t new_lo = std::min(lo, chunk_lo), new_hi = std::max(hi, chunk_hi);
        if (size_t(new_hi) - new_lo + 1 > kWindowVertices) {
          if (t > resume) break;
          // A chunk that alone reaches across more (scattered indices): the rest of the draw
          // in one window of all its vertices.
          lo = 0;
          hi = uint32_t(head.prim->positions.size() - 1);
          for (; t < triangles; t += kChunkTriangles)
            arena.chunks.push_back({uint32_t(group), t, std::min(triangles, t + kChunkTriangles)});
          break;
        }
        lo = new_lo;
        hi = new_hi;
        arena.chunks.push_back({uint32_t(group), t, end});
      }
      arena.vertex_base.push_back(0);
      arena.vertex_first.push_back(lo);
      if (!arena.chunks.empty()) {
        total = size_t(hi) - lo + 1;
        for (size_t v = lo; v <= hi; v += kVertexBlock)
          arena.vertex_jobs.push_back({uint32_t(group), v, std::min(size_t(hi) + 1, v + kVertexBlock)});
      }
      resume = t < triangles ? t : 0;
      group_end = t < triangles ? group : group + 1;  // the same draw again, from `resume`
    } else {
      do {
        const size_t n = draws[group_end].prim->positions.size();
        const size_t triangles = draws[group_end].prim->indices.size() / 3;
        arena.vertex_base.push_back(total);
        arena.vertex_first.push_back(0);
        for (size_t v = 0; v < n; v += kVertexBlock)
          arena.vertex_jobs.push_back({uint32_t(group_end), v, std::min(n, v + kVertexBlock)});
        for (size_t t = 0; t < triangles; t += kChunkTriangles)
          arena.chunks.push_back({uint32_t(group_end), t, std::min(triangles, t + kChunkTriangles)});
        total += n;
        ++group_end;
      } while (group_end < draws.size() && total + draws[group_end].prim->positions.size() <= kVertexBudget);
    }
    // With Phong shading, set-up reads only compact set-up records (a quarter to a third of
    // a full vertex's 140 bytes: dense meshes are bound by that traffic), and the rare
    // triangle to be clipped has its vertices transformed again.
    arena.screen.resize(total);
    arena.record_base.clear();
    arena.varying_lists.clear();
    if (from_records) {
      size_t words = 0;
      for (size_t k = 0; k < arena.vertex_base.size(); ++k) {
        const VaryingList list = varyingList(varyingMask(frame, draws[group + k]));
        const size_t next = k + 1 < arena.vertex_base.size() ? arena.vertex_base[k + 1] : total;
        arena.record_base.push_back(words);
        arena.varying_lists.push_back(list);
        words += (next - arena.vertex_base[k]) * (simd::kSetupHead + list.count);
      }
      arena.vertex_records.resize(words);
    } else {
      arena.verts.resize(total);
    }
    forEach(arena.vertex_jobs.size(), 2, [&](size_t i) {
      const VertexJob& job = arena.vertex_jobs[i];
      const size_t k = job.draw - group, skip = job.first - arena.vertex_first[k];
      const size_t at = arena.vertex_base[k] + skip;
      if (from_records) {
        const VaryingList& list = arena.varying_lists[k];
        float* records = arena.vertex_records.data() + arena.record_base[k] + skip * (simd::kSetupHead + list.count);
        transformToRecords(frame, draws[job.draw], job.first, job.last, list, records,
                           reinterpret_cast<uint32_t*>(&arena.screen[at]), kernels);
        return;
      }
      transformVertices(frame, draws[job.draw], job.first, job.last, arena.verts.data() + at, &kernels);
      for (size_t v = at; v < at + (job.last - job.first); ++v)
        arena.screen[v] = {arena.verts[v].sx, arena.verts[v].sy, arena.verts[v].outcode};
    });
    stats->stages.geometry_ms += clock.lap();

    // The cull runs ahead of set-up, over batches of chunks: with each triangle's code known,
    // a round reserves exactly the slots its chunks can fill (setupSlots), so on a dense mesh,
    // where most triangles are dropped, a round holds several times more triangles than a
    // guess of slots per triangle would allow, and no chunk ever runs out of room.
    size_t coded_first = 0, coded_end = 0;  // chunks [coded_first, coded_end) have codes
    for (size_t c = 0; c < arena.chunks.size();) {
      if (c == coded_end) {
        coded_first = c;
        coded_end = std::min(arena.chunks.size(), c + kCullBatchChunks);
        arena.codes.resize((coded_end - coded_first) * kChunkTriangles);
        arena.slots.resize(coded_end - coded_first);
        forEach(coded_end - coded_first, 2, [&](size_t j) {
          const Chunk& chunk = arena.chunks[coded_first + j];
          const Draw& draw = draws[chunk.draw];
          const size_t base = arena.vertex_base[chunk.draw - group];
          const simd::ScreenVertices screen =
              screenVertices(arena.screen.data() + base, arena.vertex_first[chunk.draw - group]);
          uint8_t* codes = arena.codes.data() + j * kChunkTriangles;
          const size_t n = chunk.last - chunk.first;
          kernels.cull_triangles(draw.prim->indices.data() + 3 * chunk.first, n, screen, cullParams(frame, draw),
                                 codes);
          size_t slots = 0;
          for (size_t i = 0; i < n; ++i) slots += setupSlots(codes[i]);
          arena.slots[j] = slots;
        });
      }
      // This round's chunks, as many as their slots allow (at least one: see kRoundSlots).
      arena.results.clear();
      size_t slots = 0;
      for (size_t k = c; k < coded_end; ++k) {
        const size_t capacity = arena.slots[k - coded_first];
        if (slots + capacity > round_slots) break;
        arena.results.push_back({slots, capacity, 0, {}});
        slots += capacity;
      }
      forEach(arena.results.size(), 2, [&](size_t j) {
        const Chunk& chunk = arena.chunks[c + j];
        ChunkResult& r = arena.results[j];
        const Draw& draw = draws[chunk.draw];
        const uint8_t* codes = arena.codes.data() + (c + j - coded_first) * kChunkTriangles;
        const size_t k = chunk.draw - group;
        SetupVertices verts;
        verts.first_vertex = arena.vertex_first[k];
        if (from_records) {
          verts.records = arena.vertex_records.data() + arena.record_base[k];
          verts.stride = simd::kSetupHead + arena.varying_lists[k].count;
          verts.kernels = &kernels;
        } else {
          verts.full = arena.verts.data() + arena.vertex_base[k];
        }
        // All of the chunk's triangles: its capacity is what they can fill.
        setupTriangles(frame, draw, verts, chunk.first, chunk.last, records.data() + r.base, r.capacity,
                       &r.count, &r.counts, codes);
        for (size_t i = r.base; i < r.base + r.count; ++i) {
          const simd::TriangleSetup& t = records[i];
          record_draw[i] = chunk.draw;
          rects[i] = {uint16_t(t.min_x >> shift), uint16_t(t.min_y >> shift),
                      uint16_t(t.max_x >> shift), uint16_t(t.max_y >> shift)};
        }
      });
      // Binning in chunk order = submission order.
      for (const ChunkResult& r : arena.results) {
        r.counts.addTo(stats);
        for (size_t i = r.base; i < r.base + r.count; ++i)
          for (int ty = rects[i].y0; ty <= rects[i].y1; ++ty)
            for (int tx = rects[i].x0; tx <= rects[i].x1; ++tx)
              bins[size_t(ty) * tiles.columns + tx].push_back(uint32_t(i));
      }
      const size_t next = c + arena.results.size();
      stats->stages.setup_ms += clock.lap();
      rasterRound();
      stats->stages.raster_ms += clock.lap();
      c = next;
    }
    group = group_end;
  }

  for (size_t tile = 0; tile < tile_count; ++tile) {
    stats->pixels_shaded += arena.tile_shaded[tile];
    stats->tiles_touched += tiles.touched[tile];
  }

  // Resolve: tile memory -> the caller's framebuffer (any alignment: rows are memcpy'd).
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  forEach(tile_count, 2, [&](size_t tile) {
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
  stats->stages.resolve_ms += clock.lap();
}

}  // namespace tessera::pipeline
