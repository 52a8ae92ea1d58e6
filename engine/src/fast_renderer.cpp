// The fast path: triangles are set up in parallel, binned into square tiles in submission
// order, and each tile is rasterized and shaded by the SIMD kernels from its own colour and
// depth memory, then resolved to the framebuffer once. Bins keep submission order, so the
// result equals the reference byte for byte whatever the thread count.
//
// Front end: a group of draws has its vertices transformed (in parallel over blocks of
// vertices); then its triangles, cut into chunks, are culled in parallel by the vector cull
// in batches of chunks, and each chunk sorts the triangles it keeps to the screen regions
// (squares of whole tiles) their boxes overlap. Then the regions run in parallel, each on
// one worker: it sets up its triangles, chunk after chunk in submission order, into that
// worker's record slots, bins them to its own tiles, and draws those tiles from the records
// whenever the slots are full, and at the end of the batch. So a record is written and read
// by one core, bins need no locks, and every tile draws in submission order. A triangle
// across a region border is set up again in each region (the same bytes), and counted in
// the first; one to be clipped is clipped once by the cull's worker for its box.
//
// Opaque triangles are shaded deferred: the visibility kernel records, per pixel, the last
// triangle that passed the depth test, and the resolve kernel shades each such pixel once
// with full vectors. That is the forward result exactly (an opaque fragment's colour does not
// depend on what it covers), without shading hidden fragments or running mostly-empty
// vectors over tiny triangles. Masked and blended triangles are shaded forward, in order,
// after the pending opaque pixels of the tile have been resolved; so are draws of volume
// textures (which the resolve kernel leaves out: simd/src/raster-inl.h, ShadeSpan).
//
// Memory: the frame in tile-major order (colour, depth, visible-triangle ids), the codes
// and region lists of a batch of chunks, kRegionSlots records and one tile per worker, and the
// transformed vertices of at most kVertexBudget vertices, or of one larger draw; a draw
// above kWindowVertices is drawn in windows of its vertices (only a draw whose chunks each
// reach across more than that needs more). All of it lives in the FastArena of the render
// context and is reused from frame to frame: steady rendering allocates nothing. A tile is
// cleared when its first triangle arrives. One drawn only once in the frame (by its region's
// last draw: most tiles, unless a region's triangles outgrow its record slots or the frame
// has several batches) is drawn in the worker's own tile and written to the framebuffer at
// once, in cache; the others stay in the frame's tile memory until the end, and tiles no
// triangle touches are resolved straight from the clear values.
#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstring>
#include <cwchar>
#include <memory>
#include <mutex>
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

constexpr size_t kChunkTriangles = 512;   // culled and sorted to regions by one worker
constexpr size_t kCullBatchChunks = 1024; // culled ahead of set-up (512 KiB of codes)
// Set-up and tiles go by screen region: a worker sets up the triangles that overlap a region
// into its own record slots and draws the region's tiles from them, so records never cross
// cores (the two cores here are ~250 ns apart: a record written by one and read by the other
// cost more than setting it up). A triangle across a region border is set up in each.
// Regions of 128 and 256 pixels tied on the dense scenes; the smaller balance two workers
// better over the few regions an object covers.
constexpr int kRegionPixels = 128;
constexpr size_t kRegionSlots = 1 << 12;  // a worker's record slots (1.8 MiB; 2^11 and 2^13 tied)
static_assert(kMaxSetupsPerTriangle <= kRegionSlots, "slots take any one triangle");
constexpr size_t kVertexBlock = 2048;     // transformed by one worker
constexpr size_t kIndexBlock = 1 << 18;   // indices checked by one worker
constexpr size_t kVertexBudget = 1 << 18; // vertices transformed ahead (~40 MiB)
constexpr size_t kWindowVertices = 1 << 20;  // a larger draw goes in windows of this many
constexpr int kRowPadding = 16;           // lets kernels load/store whole vectors at row ends
constexpr uint32_t kRecordsAhead = 8;     // set-up prefetches (region entries ahead)
constexpr uint32_t kSetupRun = 32;        // region entries set up by one setup_triangles
// Set-up's prefetches of vertex records (see runRegion), runs ahead within a span (a chunk's
// entries for one region) and spans ahead across them. kRunsAhead 3 against 1 (interleaved
// runs): one thread grid 1000 -4.8 %, sphere 512 -2.7 %, Buggy -2.4 %, the bunny -0.6 %; two
// -3.8 / -0.6 / -3.3 / -0.2 % (2 gained about half, 4 tied with 3). kSpansAhead 2 against
// none, one thread: grid 1000 -4.5 %, the other dense scenes within +-1 % (1 tied, 4 slower).
constexpr uint32_t kRunsAhead = 3;
constexpr size_t kSpansAhead = 2;

constexpr uint32_t kClearColor = 0xFF000000u;
// A larger framebuffer is written by streaming stores (store.h): it does not fit in a core's
// cache (2 MiB of L2 here) for the caller to read back anyway. One thread, Duck: 640x480
// (1.2 MiB) was as fast either way, 1280x720 2 % and 1920x1080 13 % faster streamed.
constexpr size_t kStreamFrameBytes = size_t(2) << 20;

// What became of a tile in this frame.
enum TileState : uint8_t {
  kUntouched = 0,  // no triangle: resolved from the clear values
  kInFrame,        // drawn in its place in Tiles' memory, resolved after the last batch
  kWritten,        // drawn once, in a worker's cache, and written to the framebuffer then
};

struct Tiles {
  explicit Tiles(const Allocator* h) : color(h), depth(h), ids(h), state(h) {}
  int size = 0, columns = 0, rows = 0, stride = 0;
  Scratch<uint32_t> color;
  Scratch<float> depth;
  Scratch<uint32_t> ids;    // kNoRecord outside drawTile (see there)
  Scratch<uint8_t> state;  // TileState
  size_t tileElements() const { return size_t(size) * stride; }
};

// A tile's bin: its triangles' record indices, in submission order. The count is kept apart
// from the storage, which only grows, so that an append is an inline compare and store:
// std::vector's push_back stayed a call in the region loop (GCC's inlining limits in this
// large function), ~2 % of the dense scenes' samples. Interleaved runs, min of 5: one thread
// grid 1000, sphere 512, Buggy, the bunny -0.9 to -2.1 %; two threads -0.6 to -1.6 %.
class Bin {
 public:
  explicit Bin(const Allocator* h) : slots_(h) {}
  void push(uint32_t record) {
    if (count_ == slots_.size()) grow();
    slots_[count_++] = record;
  }
  const uint32_t* begin() const { return slots_.data(); }
  const uint32_t* end() const { return slots_.data() + count_; }
  bool empty() const { return count_ == 0; }
  void clear() { count_ = 0; }
  size_t bytes() const { return scratchBytes(slots_); }

 private:
  __attribute__((noinline)) void grow() { slots_.resize(slots_.empty() ? 64 : 2 * slots_.size()); }
  Scratch<uint32_t> slots_;
  size_t count_ = 0;
};

struct VertexJob {  // vertices [first, last) of draws[draw]
  uint32_t draw;
  size_t first, last;
};
struct Chunk {  // triangles [first, last) of draws[draw] (or its indices, for the check)
  uint32_t draw;
  size_t first, last;
};
// A triangle of a chunk in a region's list: its index in the chunk (the tag, | kOwner in its
// first region) and its vertices, copied while the cull's indices are in cache: set-up then
// reads the entries in order, not the scattered indices.
using RegionEntry = simd::TriangleVertices;
struct ChunkRegions {  // a culled chunk's triangles, sorted to the regions they overlap
  explicit ChunkRegions(const Allocator* h) : start(h), entries(h) {}
  Scratch<uint32_t> start;    // region k of the rectangle below (row by row) has entries
                              // [start[k], start[k + 1])
  Scratch<RegionEntry> entries;
  SetupCounts counts;         // the triangles the cull dropped
  uint16_t x0 = 1, y0 = 1, x1 = 0, y1 = 0;  // the regions with entries lie in this rectangle (x0 > x1: none)
  // The index in start[] of region (rx, ry), which lies in the rectangle.
  size_t local(int rx, int ry) const { return size_t(ry - y0) * size_t(x1 - x0 + 1) + size_t(rx - x0); }
};
// n words of `value` from p: std::fill_n by glibc's vectorized wmemset where wchar_t is 32
// bits. The engine is built for baseline x86-64, where fill_n stores 16 bytes at a time:
// a tile's clear was 40 % of the time spent drawing sphere 512's tiles outside the kernels.
void fillWords(void* p, uint32_t value, size_t n) {
  if constexpr (sizeof(wchar_t) == sizeof(uint32_t)) {
    wchar_t w;
    std::memcpy(&w, &value, sizeof(w));
    std::wmemset(static_cast<wchar_t*>(p), w, n);
  } else {
    std::fill_n(static_cast<uint32_t*>(p), n, value);
  }
}
int64_t nanosecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count();
}
// Marks the entry of a triangle in the first region it overlaps, which counts it in the stats.
constexpr uint32_t kOwner = 1u << 31;
constexpr uint16_t kNoRegion = 0xFFFF;  // a triangle to be clipped that gives nothing
struct RegionRecords {  // a worker's record slots, and the draw of each
  explicit RegionRecords(const Allocator* h) : records(h), draw(h), color(h), depth(h), ids(h) {}
  Scratch<simd::TriangleSetup> records;
  Scratch<uint32_t> draw;
  // One tile's memory, for a tile drawn only once in the frame: cleared, drawn and written to
  // the framebuffer while it is in this worker's cache, instead of through the frame-sized
  // tile memory (which a 1080p frame's 24 MiB takes out of every cache).
  Scratch<uint32_t> color;
  Scratch<float> depth;
  Scratch<uint32_t> ids;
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

// A tile's colour (and depth) -> the caller's framebuffer, of any alignment and format. A
// tile no triangle touched (drawn = false) gives the clear values. With `stream` the rows go
// out by streaming stores (store.h): the caller fences before the frame is published.
void writeTile(const simd::Kernels& kernels, const simd::TileTarget& t, bool drawn, const FramebufferView& fb,
               bool stream) {
  const bool swap_rb = drawn && fb.format == PixelFormat::kBGRA8;
  uint32_t clear_color[256];
  float clear_depth[256];
  if (!drawn) {
    std::fill_n(clear_color, t.width, kClearColor);
    std::fill_n(clear_depth, t.width, 1.0f);
  }
  for (int y = 0; y < t.height; ++y) {
    const uint32_t* color = drawn ? t.color + size_t(y) * t.stride : clear_color;
    kernels.store_row(pixelAddress(fb, t.x0, t.y0 + y), reinterpret_cast<const uint8_t*>(color), size_t(t.width),
                      swap_rb, stream);
    if (!fb.depth) continue;
    const float* depth = drawn ? t.depth + size_t(y) * t.stride : clear_depth;
    kernels.store_row(reinterpret_cast<uint8_t*>(depthRow(fb, t.y0 + y) + t.x0),
                      reinterpret_cast<const uint8_t*>(depth), size_t(t.width), false, stream);
  }
}

}  // namespace

struct FastArena {
  explicit FastArena(const Allocator* h)
      : tiles(h), tile_shaded(h), bins(h), regions(h), region_counts(h), busy(h), region_used(h),
        slots(h), free_slots(h), verts(h), vertex_records(h), screen(h), vertex_base(h),
        record_base(h), varying_lists(h), vertex_first(h), vertex_jobs(h), chunks(h), codes(h),
        views(h), params(h),
        hooks(h) {}
  Tiles tiles;
  Scratch<uint64_t> tile_shaded;  // per tile: fragments shaded (summed after the frame)
  Scratch<Bin> bins;
  Scratch<ChunkRegions> regions;   // per chunk of the cull batch
  Scratch<SetupCounts> region_counts;
  Scratch<uint32_t> busy;          // the regions with triangles in the cull batch
  Scratch<uint8_t> region_used;
  Scratch<RegionRecords> slots;    // a region task's record slots, lent out under slots_lock
  Scratch<uint32_t> free_slots;
  std::mutex slots_lock;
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
  Scratch<DrawViews> views;
  Scratch<simd::DrawParams> params;
  std::unique_ptr<tbb::task_arena> workers;
  int worker_count = 0;
  const Allocator* hooks;

  size_t bytes() const {
    size_t n = scratchBytes(tiles.color) + scratchBytes(tiles.depth) + scratchBytes(tiles.ids) +
               scratchBytes(tiles.state) + scratchBytes(tile_shaded) + scratchBytes(bins) +
               scratchBytes(regions) + scratchBytes(region_counts) + scratchBytes(busy) +
               scratchBytes(region_used) + scratchBytes(slots) + scratchBytes(free_slots) +
               scratchBytes(verts) + scratchBytes(vertex_records) + scratchBytes(screen) +
               scratchBytes(vertex_base) + scratchBytes(record_base) + scratchBytes(varying_lists) +
               scratchBytes(vertex_first) + scratchBytes(vertex_jobs) + scratchBytes(chunks) +
               scratchBytes(codes) + scratchBytes(views) + scratchBytes(params);
    for (const Bin& bin : bins) n += bin.bytes();
    for (const ChunkRegions& r : regions) n += scratchBytes(r.start) + scratchBytes(r.entries);
    for (const RegionRecords& r : slots)
      n += scratchBytes(r.records) + scratchBytes(r.draw) + scratchBytes(r.color) + scratchBytes(r.depth) +
           scratchBytes(r.ids);
    return n;
  }
};

void FastArenaDeleter::operator()(FastArena* arena) const { delete arena; }
FastArenaPtr makeFastArena(const Allocator* hooks) { return FastArenaPtr(new FastArena(hooks)); }
size_t fastArenaBytes(const FastArena& arena) { return arena.bytes(); }

Status renderFast(FastArena& arena, const Scene& scene, const Frame& frame,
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
  tiles.ids.resize(tile_count * tiles.tileElements(), simd::kNoRecord);
  tiles.state.assign(tile_count, kUntouched);
  arena.tile_shaded.assign(tile_count, 0);
  const bool stream = fb.row_stride * size_t(fb.height) > kStreamFrameBytes;

  Scratch<DrawViews>& views = arena.views;
  Scratch<simd::DrawParams>& params = arena.params;
  views.resize(draws.size());
  params.resize(draws.size());
  for (size_t i = 0; i < draws.size(); ++i) {
    views[i] = DrawViews(frame, scene, draws[i]);
    params[i] = drawParams(frame, draws[i], views[i]);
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
  // Whoever ran a body fences its streaming stores (writeTile) before the join.
  // item_by_item: the range is split down to single items (simple_partitioner), for items of
  // unequal work, so that the last piece a worker takes is one item; the workers still take
  // whole halves first, neighbouring items together.
  auto forEach = [&](size_t n, size_t min_parallel, auto&& body, bool item_by_item = false) {
    if (threads == 1 || n < min_parallel) {
      for (size_t i = 0; i < n; ++i) body(i);
      simd::streamFence();
      return;
    }
#if TESSERA_TSAN
    // ThreadSanitizer cannot see the synchronisation inside Debian's uninstrumented libtbb,
    // so under TSan the same fork-join runs on plain threads that it can see: every race
    // it reports is then in tessera's own code. Items go one at a time here anyway.
    (void)item_by_item;
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) body(i);
      simd::streamFence();
    };
    std::vector<std::thread> helpers;
    for (int t = 1; t < threads; ++t) helpers.emplace_back(work);
    work();
    for (std::thread& h : helpers) h.join();
#else
    auto run = [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
      simd::streamFence();
    };
    const tbb::blocked_range<size_t> items(0, n, 1);
    arena.workers->execute([&] {
      if (item_by_item)
        tbb::parallel_for(items, run, tbb::simple_partitioner());
      else
        tbb::parallel_for(items, run);
    });
#endif
  };

  // Vertex indices in range (prepareFrame left them to this parallel scan), before anything
  // reads vertices through them.
  arena.chunks.clear();
  for (size_t d = 0; d < draws.size(); ++d)
    for (size_t i = 0; i < draws[d].prim->indices.size(); i += kIndexBlock)
      arena.chunks.push_back({uint32_t(d), i, std::min(draws[d].prim->indices.size(), i + kIndexBlock)});
  std::atomic<bool> bad_index{false};
  forEach(arena.chunks.size(), 2, [&](size_t j) {
    const Chunk& c = arena.chunks[j];
    const Primitive& p = *draws[c.draw].prim;
    if (!indicesInRange(p.indices.data() + c.first, c.last - c.first, p.positions.size(), &kernels))
      bad_index.store(true, std::memory_order_relaxed);
  });
  if (bad_index) return checkIndices(scene);

  Scratch<Bin>& bins = arena.bins;
  growTo(bins, tile_count, Bin(arena.hooks));
  for (auto& bin : bins) bin.clear();
  // Regions: squares of whole tiles, kRegionPixels a side (one tile when tiles are larger).
  const int region_tiles = std::max(1, kRegionPixels / tiles.size);
  const int region_columns = (tiles.columns + region_tiles - 1) / region_tiles;
  const int region_rows = (tiles.rows + region_tiles - 1) / region_tiles;
  const size_t region_count = size_t(region_columns) * region_rows;
  const int region_shift = __builtin_ctz(unsigned(region_tiles * tiles.size));  // pixel -> region
  arena.region_counts.resize(region_count);
  // Record slots, one set per region task running at once, made when first needed: a frame
  // asking for many threads on few cores makes only as many as run. At most `threads` run,
  // and the reserve keeps the sets in place while another is made.
  arena.slots.reserve(std::max(arena.slots.size(), size_t(threads)));
  arena.free_slots.reserve(arena.slots.capacity());
  arena.free_slots.clear();
  for (size_t i = 0; i < arena.slots.size(); ++i) arena.free_slots.push_back(uint32_t(i));
  stats->stages.prepare_ms += clock.lap();

  // Draws the tile's bin, whose entries index records[] and draw_of[]. A tile drawn for the
  // first time by its last draw of the frame (once_in: the drawing worker's slots) is drawn in
  // that worker's own tile memory and written to the framebuffer at once; any other in its
  // place in the frame's tile memory, which keeps it between draws.
  auto drawTile = [&](size_t tile, const simd::TriangleSetup* records, const uint32_t* draw_of,
                      RegionRecords* once_in) {
    assert(tiles.state[tile] != kWritten && "a tile written out is never drawn again");
    simd::TileTarget target = tileTarget(tiles, int(tile), fb, options, &arena.tile_shaded[tile]);
    if (draws.size() == 1) target.only_draw = 0;
    const bool once = once_in && tiles.state[tile] == kUntouched;
    if (once) {
      target.color = once_in->color.data();
      target.depth = once_in->depth.data();
      target.ids = once_in->ids.data();
    }
    // The ids need no clear: every array of them holds kNoRecord but while a tile is drawn
    // (made so, and the resolve stores it back into each block it shades).
    assert(std::all_of(target.ids, target.ids + tiles.tileElements(),
                       [](uint32_t id) { return id == simd::kNoRecord; }));
    if (tiles.state[tile] == kUntouched) {
      fillWords(target.color, kClearColor, tiles.tileElements());
      fillWords(target.depth, 0x3F800000u, tiles.tileElements());  // 1.0f
    }
    bool pending = false;  // pixels recorded by the visibility kernel, not yet shaded
    for (uint32_t r : bins[tile]) {
      const simd::DrawParams& p = params[draw_of[r]];
      if (p.alpha_mode == simd::AlphaMode::kOpaque && !p.volume) {  // (volumes: forward, ShadeSpan)
        kernels.visibility_triangle(records[r], r, target);
        pending = true;
        continue;
      }
      if (pending) kernels.resolve_tile(records, draw_of, params.data(), target);
      pending = false;
      kernels.raster_triangle(records[r], p, target);
    }
    if (pending) kernels.resolve_tile(records, draw_of, params.data(), target);
    bins[tile].clear();
    if (once) writeTile(kernels, target, true, fb, stream);
    tiles.state[tile] = once ? kWritten : kInFrame;
  };

  const int shift = __builtin_ctz(unsigned(tiles.size));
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
    // triangle to be clipped has its vertices transformed again — unless a draw of the group
    // needs full vertices (setupFromRecords).
    bool from_records = true;
    for (size_t k = 0; k < arena.vertex_base.size(); ++k) from_records &= setupFromRecords(frame, draws[group + k]);
    growTo(arena.screen, total);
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
      growTo(arena.vertex_records, words + simd::kSetupPlanesOverread);  // see setup_triangles
    } else {
      growTo(arena.verts, total);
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

    // Batches of chunks: culled and sorted to regions, then run region by region (see the
    // top of the file).
    // Where set-up finds the vertices of a chunk's draw, and the varyings they hold.
    auto chunkVertices = [&](const Chunk& chunk, SetupVertices* verts, VaryingList* list) {
      const size_t g = chunk.draw - group;
      verts->first_vertex = arena.vertex_first[g];
      if (from_records) {
        verts->records = arena.vertex_records.data() + arena.record_base[g];
        verts->stride = simd::kSetupHead + arena.varying_lists[g].count;
        verts->kernels = &kernels;
        *list = arena.varying_lists[g];
      } else {
        verts->full = arena.verts.data() + arena.vertex_base[g];
        *list = varyingList(varyingMask(frame, draws[chunk.draw]));
      }
    };
    for (size_t coded_first = 0; coded_first < arena.chunks.size(); coded_first += kCullBatchChunks) {
      const size_t batch = std::min(arena.chunks.size() - coded_first, kCullBatchChunks);
      growTo(arena.codes, batch * kChunkTriangles);
      growTo(arena.regions, batch, ChunkRegions(arena.hooks));
      // Culls chunk j of the batch and sorts the triangles it keeps to their regions.
      auto sortToRegions = [&](size_t j) {
        const Chunk& chunk = arena.chunks[coded_first + j];
        const Draw& draw = draws[chunk.draw];
        const size_t base = arena.vertex_base[chunk.draw - group];
        const ScreenVertex* screen = arena.screen.data() + base;
        const size_t first_vertex = arena.vertex_first[chunk.draw - group];
        uint8_t* codes = arena.codes.data() + j * kChunkTriangles;
        const size_t n = chunk.last - chunk.first;
        const uint32_t* idx = draw.prim->indices.data() + 3 * chunk.first;
        simd::CullBox boxes[kChunkTriangles];  // read only by the sort below: kept in L1
        kernels.cull_triangles(idx, n, screenVertices(screen, first_vertex), cullParams(frame, draw), codes, boxes);
        // Each kept triangle's rectangle of regions, from its pixel box (a counting sort: the
        // regions' counts, then their entries).
        ChunkRegions& cr = arena.regions[j];
        cr.counts = {};  // of the triangles dropped here; the rest count where they are set up
        // The kept triangles first, without a branch: a dense mesh keeps a random quarter.
        uint16_t kept[kChunkTriangles], rect[kChunkTriangles][4];
        size_t m = 0;
        for (size_t i = 0; i < n; ++i) {
          kept[m] = uint16_t(i);
          m += codes[i] != simd::kCullDrop;
        }
        cr.counts.in = cr.counts.culled = n - m;
        SetupVertices verts;  // for the triangles to be clipped
        VaryingList list;
        chunkVertices(chunk, &verts, &list);
        // The counts and entries are kept for the chunk's own rectangle of regions only: a
        // run of a mesh covers few of them, however many the frame has. (In locals: as fields
        // of cr, which the rectangles' 16-bit stores may alias, each triangle loaded and
        // stored all four.)
        uint16_t chunk_x0 = kNoRegion, chunk_y0 = kNoRegion, chunk_x1 = 0, chunk_y1 = 0;
        for (size_t k = 0; k < m; ++k) {
          const size_t i = kept[k];
          int x0, y0, x1, y1;  // the triangle's pixel box
          if (codes[i] == simd::kCullClip) {
            // Clipped here once for the box of what it gives (the regions set it up again
            // themselves); when it gives nothing, it is counted here and goes no further.
            simd::TriangleSetup made[kMaxSetupsPerTriangle];
            SetupCounts once;
            const size_t setups = setupTriangle(frame, draw, verts, list, idx + 3 * i, codes[i], made, &once);
            if (setups == 0) {
              cr.counts.in += once.in;
              cr.counts.culled += once.culled;
              cr.counts.clipped += once.clipped;
              rect[k][0] = kNoRegion;
              continue;
            }
            x0 = made[0].min_x, y0 = made[0].min_y, x1 = made[0].max_x, y1 = made[0].max_y;
            for (size_t u = 1; u < setups; ++u) {
              x0 = std::min(x0, int(made[u].min_x)), y0 = std::min(y0, int(made[u].min_y));
              x1 = std::max(x1, int(made[u].max_x)), y1 = std::max(y1, int(made[u].max_y));
            }
          } else {
            const simd::CullBox& box = boxes[i];
            x0 = box.min_x, y0 = box.min_y, x1 = box.max_x, y1 = box.max_y;
          }
          const uint16_t q[4] = {uint16_t(x0 >> region_shift), uint16_t(y0 >> region_shift),
                                 uint16_t(x1 >> region_shift), uint16_t(y1 >> region_shift)};
          std::memcpy(rect[k], q, sizeof q);
          chunk_x0 = std::min(chunk_x0, q[0]), chunk_y0 = std::min(chunk_y0, q[1]);
          chunk_x1 = std::max(chunk_x1, q[2]), chunk_y1 = std::max(chunk_y1, q[3]);
        }
        cr.x0 = chunk_x0, cr.y0 = chunk_y0, cr.x1 = chunk_x1, cr.y1 = chunk_y1;
        const size_t local = cr.x0 <= cr.x1 ? size_t(cr.x1 - cr.x0 + 1) * size_t(cr.y1 - cr.y0 + 1) : 0;
        cr.start.assign(local + 1, 0);
        uint32_t* count = cr.start.data();
        for (size_t k = 0; k < m; ++k) {
          const uint16_t* q = rect[k];
          if (q[0] == kNoRegion) continue;
          if ((q[0] ^ q[2]) + (q[1] ^ q[3]) == 0) {  // one region: most triangles of a dense mesh
            ++count[cr.local(q[0], q[1])];
            continue;
          }
          for (int ry = q[1]; ry <= q[3]; ++ry)
            for (int rx = q[0]; rx <= q[2]; ++rx) ++count[cr.local(rx, ry)];
        }
        for (size_t r = 1; r < local; ++r) count[r] += count[r - 1];
        if (local) count[local] = count[local - 1];
        growTo(cr.entries, count[local]);
        RegionEntry* entries = cr.entries.data();
        for (size_t k = m; k-- > 0;) {  // backwards, so that start[k] ends at region k's first
          const uint32_t i = kept[k];
          const uint16_t* q = rect[k];
          if (q[0] == kNoRegion) continue;
          const uint32_t* v = idx + 3 * i;
          entries[--count[cr.local(q[0], q[1])]] = {uint32_t(i) | kOwner, {v[0], v[1], v[2]}};
          if ((q[0] ^ q[2]) + (q[1] ^ q[3]) == 0) continue;
          for (int ry = q[1]; ry <= q[3]; ++ry)
            for (int rx = q[0]; rx <= q[2]; ++rx)
              if (rx != q[0] || ry != q[1]) entries[--count[cr.local(rx, ry)]] = {uint32_t(i), {v[0], v[1], v[2]}};
        }
      };
      forEach(batch, 2, sortToRegions);
      arena.busy.clear();
      arena.region_used.assign(region_count, 0);
      for (size_t j = 0; j < batch; ++j) {
        const ChunkRegions& cr = arena.regions[j];
        size_t k = 0;
        for (int ry = cr.y0; ry <= cr.y1; ++ry)
          for (int rx = cr.x0; rx <= cr.x1; ++rx, ++k)
            arena.region_used[size_t(ry) * region_columns + rx] |= cr.start[k] != cr.start[k + 1];
      }
      for (size_t r = 0; r < region_count; ++r)
        if (arena.region_used[r]) arena.busy.push_back(uint32_t(r));
      for (size_t j = 0; j < batch; ++j) arena.regions[j].counts.addTo(stats);
      stats->stages.setup_ms += clock.lap();

      // Sets up busy region k's triangles and draws its tiles, on one worker.
      const bool last_batch = group_end == draws.size() && coded_first + batch == arena.chunks.size();
      std::atomic<int64_t> region_ns{0}, tile_ns{0};
      auto runRegion = [&](size_t k) {
        const auto begin = std::chrono::steady_clock::now();
        int64_t drawing_ns = 0;
        const size_t r = arena.busy[k];
        RegionRecords* slots;
        {
          std::lock_guard<std::mutex> lock(arena.slots_lock);
          if (arena.free_slots.empty()) {
            arena.slots.emplace_back(arena.hooks);
            arena.slots.back().records.resize(kRegionSlots);
            arena.slots.back().draw.resize(kRegionSlots);
            arena.free_slots.push_back(uint32_t(arena.slots.size() - 1));
          }
          slots = &arena.slots[arena.free_slots.back()];
          arena.free_slots.pop_back();
        }
        if (slots->color.size() != tiles.tileElements()) {  // a new tile size
          slots->color.resize(tiles.tileElements());
          slots->depth.resize(tiles.tileElements());
          slots->ids.resize(tiles.tileElements(), simd::kNoRecord);
        }
        const int rx = int(r % region_columns), ry = int(r / region_columns);
        const int tx0 = rx * region_tiles, ty0 = ry * region_tiles;
        const int tx1 = std::min(tx0 + region_tiles, tiles.columns) - 1;
        const int ty1 = std::min(ty0 + region_tiles, tiles.rows) - 1;
        size_t used = 0;
        // last: the region's last draw of the frame.
        auto flush = [&](bool last) {
          const auto start = std::chrono::steady_clock::now();
          for (int ty = ty0; ty <= ty1; ++ty)
            for (int tx = tx0; tx <= tx1; ++tx) {
              const size_t tile = size_t(ty) * tiles.columns + tx;
              if (!bins[tile].empty()) drawTile(tile, slots->records.data(), slots->draw.data(), last ? slots : nullptr);
            }
          used = 0;
          drawing_ns += nanosecondsSince(start);
        };
        SetupCounts& counts = arena.region_counts[r];
        counts = {};
        SetupCounts elsewhere;  // a triangle's counts go to its first region only
        struct Span {
          uint32_t chunk, first, end;  // the region's entries [first, end) of the batch's chunk
        };
        Span spans[kCullBatchChunks];
        size_t span_count = 0;
        for (size_t j = 0; j < batch; ++j) {
          const ChunkRegions& cr = arena.regions[j];
          if (rx < cr.x0 || rx > cr.x1 || ry < cr.y0 || ry > cr.y1) continue;
          const size_t at = cr.local(rx, ry);
          if (cr.start[at] != cr.start[at + 1]) spans[span_count++] = {uint32_t(j), cr.start[at], cr.start[at + 1]};
        }
        // The batch's vertex records have left the cache since the cull read them (a region
        // takes a scattered few of each chunk, which the hardware does not predict): those of
        // entries [from, to) are fetched ahead of their set-up.
        auto prefetchRecords = [](const SetupVertices& v, const RegionEntry* entries, uint32_t from, uint32_t to) {
          if (!v.records) return;
          for (uint32_t a = from; a < to; ++a)
            for (int c = 0; c < 3; ++c) __builtin_prefetch(v.records + (entries[a].vertex[c] - v.first_vertex) * v.stride);
        };
        // Within a span, the records of the run kRunsAhead runs on while a run is set up
        // (below); across spans, the first kRunsAhead runs' entries kSpansAhead + 1 spans ahead
        // and their records kSpansAhead ahead, as a dense mesh's spans are mostly a single run.
        auto prefetchSpanEntries = [&](const Span& sp) {
          const RegionEntry* e = arena.regions[sp.chunk].entries.data() + sp.first;
          const uint32_t n = std::min(sp.end - sp.first, kRunsAhead * kSetupRun);
          for (uint32_t a = 0; a < n; a += 64 / sizeof(RegionEntry)) __builtin_prefetch(e + a);
          __builtin_prefetch(e + n - 1);
        };
        auto prefetchSpanRecords = [&](const Span& sp) {
          SetupVertices v;
          VaryingList list;
          chunkVertices(arena.chunks[coded_first + sp.chunk], &v, &list);
          prefetchRecords(v, arena.regions[sp.chunk].entries.data(), sp.first,
                          std::min(sp.end, sp.first + kRunsAhead * kSetupRun));
        };
        for (size_t u = 0; u < std::min(span_count, kSpansAhead + 1); ++u) prefetchSpanEntries(spans[u]);
        for (size_t u = 0; u < std::min(span_count, kSpansAhead); ++u) prefetchSpanRecords(spans[u]);
        for (size_t u = 0; u < span_count; ++u) {
          if (u + kSpansAhead + 1 < span_count) prefetchSpanEntries(spans[u + kSpansAhead + 1]);
          if (u + kSpansAhead < span_count) prefetchSpanRecords(spans[u + kSpansAhead]);
          const size_t j = spans[u].chunk;
          const ChunkRegions& cr = arena.regions[j];
          const uint32_t first = spans[u].first, end = spans[u].end;
          const Chunk& chunk = arena.chunks[coded_first + j];
          const Draw& draw = draws[chunk.draw];
          SetupVertices verts;
          VaryingList list;
          chunkVertices(chunk, &verts, &list);
          const uint8_t* codes = arena.codes.data() + j * kChunkTriangles;
          const RegionEntry* entries = cr.entries.data();
          // Record m, of the chunk's draw, into the bins of the region's tiles it overlaps.
          auto bin = [&](size_t m) {
            const simd::TriangleSetup& t = slots->records[m];
            slots->draw[m] = chunk.draw;
            const int x0 = std::max(tx0, t.min_x >> shift), y0 = std::max(ty0, t.min_y >> shift);
            const int x1 = std::min(tx1, t.max_x >> shift), y1 = std::min(ty1, t.max_y >> shift);
            for (int ty = y0; ty <= y1; ++ty)
              for (int tx = x0; tx <= x1; ++tx) bins[size_t(ty) * tiles.columns + tx].push(uint32_t(m));
          };
          auto prefetch = [&](uint32_t from, uint32_t to) { prefetchRecords(verts, entries, from, std::min(to, end)); };
          for (uint32_t q = first; q < end;) {
            const uint32_t i = entries[q].tag & ~kOwner;
            if (verts.records && codes[i] == simd::kCullSetup) {
              // A run of triangles inside the clip volume, set up together (the kernel's
              // gathers request all their records at once): the next run's records are fetched
              // meanwhile.
              uint32_t run = 1;
              while (run < kSetupRun && q + run < end && codes[entries[q + run].tag & ~kOwner] == simd::kCullSetup)
                ++run;
              if (used + run > kRegionSlots) flush(false);
              prefetch(q + kRunsAhead * run, q + (kRunsAhead + 1) * run);
              uint8_t kept[kSetupRun];
              const size_t made = setupRecordTriangles(frame, draw, verts, list, entries + q, run, &slots->records[used], kept);
              for (uint32_t k = 0; k < run; ++k) {
                SetupCounts& c = entries[q + k].tag & kOwner ? counts : elsewhere;
                ++c.in;
                ++(kept[k] ? c.drawn : c.culled);
              }
              for (size_t m = used; m < used + made; ++m) bin(m);
              used += made;
              q += run;
              continue;
            }
            prefetch(q + kRecordsAhead, q + kRecordsAhead + 1);
            if (used + setupSlots(codes[i]) > kRegionSlots) flush(false);
            const size_t made = setupTriangle(frame, draw, verts, list, entries[q].vertex, codes[i], &slots->records[used],
                                              entries[q].tag & kOwner ? &counts : &elsewhere);
            for (size_t m = used; m < used + made; ++m) bin(m);
            used += made;
            ++q;
          }
        }
        flush(last_batch);
        {
          std::lock_guard<std::mutex> lock(arena.slots_lock);
          arena.free_slots.push_back(uint32_t(slots - arena.slots.data()));
        }
        region_ns.fetch_add(nanosecondsSince(begin) - drawing_ns, std::memory_order_relaxed);
        tile_ns.fetch_add(drawing_ns, std::memory_order_relaxed);
      };
      // Region by region: the default partitioning stopped at pieces of several regions, so
      // one worker could still run a piece when the other had finished (two threads: the
      // bunny's frames -3 to -4 % this way, the other scenes within +-1.5 %).
      forEach(arena.busy.size(), 2, runRegion, true);
      for (size_t r : arena.busy) arena.region_counts[r].addTo(stats);
      // The region phase's wall time, split between set-up and tiles as its workers spent it.
      const double ms = clock.lap(), su = double(region_ns), ti = double(tile_ns);
      stats->stages.setup_ms += su + ti > 0 ? ms * su / (su + ti) : 0.0;
      stats->stages.raster_ms += su + ti > 0 ? ms * ti / (su + ti) : 0.0;
    }
    group = group_end;
  }

  for (size_t tile = 0; tile < tile_count; ++tile) {
    stats->pixels_shaded += arena.tile_shaded[tile];
    stats->tiles_touched += tiles.state[tile] != kUntouched;
  }

  // Resolve: the tiles not written yet -> the caller's framebuffer.
  forEach(tile_count, 2, [&](size_t tile) {
    if (tiles.state[tile] == kWritten) return;
    writeTile(kernels, tileTarget(tiles, int(tile), fb, options, nullptr), tiles.state[tile] == kInFrame, fb,
              stream);
  });
  stats->stages.resolve_ms += clock.lap();
  return {};
}

}  // namespace tessera::pipeline
