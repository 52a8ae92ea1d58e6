// Rendering a Scene into a framebuffer that the caller owns.
//
// Conventions (D3D11/Vulkan rasterization rules, GL clip space):
// - Row 0 of the framebuffer is the top of the image. Pixel centres are at (x + 0.5, y + 0.5).
// - Vertices snap to 1/256 pixel; the top-left fill rule makes shared edges watertight.
// - Depth is 32-bit float in [0, 1] (GL's -1..1 clip z mapped to 0..1), test LESS, cleared to 1.
// - Triangles are drawn in submission order: instances in order, primitives in order,
//   triangles in index order; opaque and masked materials first, then blended ones.
// - The colour buffer is cleared to (0, 0, 0, 255).
// Every path, instruction set and thread count produces the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tessera/scene.h"

namespace tessera {

enum class Shading : uint8_t {
  kFlat,     // lighting once per face: face normal at the centroid
  kGouraud,  // lighting at the vertices, D and S interpolated
  kPhong,    // normal interpolated, lighting per pixel
};

enum class CullMode : uint8_t {
  kAuto,  // per material: back faces culled unless doubleSided
  kBack,  // cull back faces of every material
  kNone,  // draw both sides of every material
};

enum class FilterOverride : uint8_t {
  kFile,       // each texture's own sampler filters
  kNearest,    // nearest texel of level 0
  kBilinear,   // bilinear on level 0
  kTrilinear,  // bilinear on the two nearest mip levels, blended
};

enum class RenderPath : uint8_t {
  kReference,  // naive scalar, pixel by pixel: the oracle
  kFast,       // binned tiles and SIMD kernels; the same bytes as kReference
};

// Instruction set for the fast path. kBest picks the best the CPU supports; any other
// value is used exactly, or render() fails saying that the CPU or the build lacks it.
enum class Isa : uint8_t { kBest, kAvx3Dl, kAvx3, kAvx2, kSse4, kSsse3, kScalar, kEmu128 };

// The command-line names: "best", "avx3_dl", "avx3", "avx2", "sse4", "ssse3", "scalar",
// "emu128". parseIsa returns false for anything else.
TESSERA_API const char* isaName(Isa isa);
TESSERA_API bool parseIsa(const char* name, Isa* out);
// The instruction sets this build has and this CPU runs, best first (never kBest).
TESSERA_API std::vector<Isa> availableIsas();

struct PhongParams {
  float ka = 0.1f;
  float kd = 0.8f;
  float ks = 0.5f;
  float shininess = 32.0f;
};

// Where a renderer's scratch memory (tiles, triangle records, bins, transformed vertices)
// comes from. Null functions mean operator new / delete. `allocate` returns null when it
// cannot (the frame then fails with "out of memory"); each block is returned to
// `deallocate` with the size and alignment it was allocated with. Both may be called from
// any thread that renders with the allocator, never concurrently for one renderer.
struct Allocator {
  void* (*allocate)(void* user, size_t bytes, size_t alignment) = nullptr;
  void (*deallocate)(void* user, void* ptr, size_t bytes, size_t alignment) = nullptr;
  void* user = nullptr;
};

struct RenderOptions {
  Shading shading = Shading::kPhong;
  CullMode cull = CullMode::kAuto;
  FilterOverride filter = FilterOverride::kFile;
  // Force REPEAT on both axes and trilinear filtering (unless `filter` says otherwise) on
  // every texture: the llvmpipe peer's default.
  bool force_repeat_trilinear = false;
  // sRGB-correct colour: sRGB textures decoded to linear, lighting in linear, output encoded
  // to sRGB. false: no conversion anywhere (texel bytes / 255 used as they are).
  bool srgb = true;
  // Phong shading perturbs the normal by the material's normal map (Material::normal_texture)
  // where the primitive has tangents and the map's texcoord set. Flat and Gouraud shading
  // have no per-pixel normal to perturb, and false ignores the maps (the llvmpipe peer's
  // rule).
  bool normal_maps = true;
  PhongParams phong;
  RenderPath path = RenderPath::kFast;
  Isa isa = Isa::kBest;
  int tile_size = 64;  // fast path: tile edge in pixels, a power of two from 8 to 256
  // Fast path: threads that run the frame — vertex stage, set-up and tiles (0 = all
  // hardware threads, 1 = the calling thread only). They run in a oneTBB task_arena of
  // tessera's own, so an application's own TBB work is not disturbed. Any count gives the
  // same bytes.
  int threads = 0;
  // Debugging and tests: when non-null, a width*height array (row-major, top row first)
  // incremented once for every pixel a triangle covers, before the depth test.
  uint32_t* coverage_count = nullptr;
};

enum class PixelFormat : uint8_t { kRGBA8, kBGRA8 };

// A framebuffer in the caller's memory. The renderer writes every pixel of it.
struct FramebufferView {
  uint8_t* color = nullptr;      // height rows of row_stride bytes; may not be null
  int width = 0;                 // 1..16384
  int height = 0;                // 1..16384
  size_t row_stride = 0;         // bytes, >= 4 * width
  PixelFormat format = PixelFormat::kRGBA8;
  float* depth = nullptr;        // optional (4-byte aligned): width*height floats, written when non-null
  size_t depth_row_stride = 0;   // bytes, >= 4 * width (when depth is non-null)
};

// Optional memory for framebuffers (any memory the caller owns will do): zero-filled, 64-byte
// aligned and, on Linux, advised onto transparent huge pages when it spans one (2 MiB). The
// renderer writes a tile row by row, and at 1920x1080 every row of a tile lies on its own
// 4 KiB page: a TLB miss per row on small pages. Throws std::bad_alloc when out of memory.
class TESSERA_API FrameMemory {
 public:
  explicit FrameMemory(size_t bytes);
  ~FrameMemory();
  FrameMemory(FrameMemory&& other) noexcept;
  FrameMemory& operator=(FrameMemory&& other) noexcept;
  FrameMemory(const FrameMemory&) = delete;
  FrameMemory& operator=(const FrameMemory&) = delete;
  uint8_t* data() const { return data_; }  // null when bytes was 0 or after a move from it
  size_t size() const { return size_; }    // 0 then
  // Gives the memory up (then empty); free it with FrameMemory::free (the C ABI's use).
  uint8_t* release() {
    size_ = 0;
    uint8_t* p = data_;
    data_ = nullptr;
    return p;
  }
  static void free(uint8_t* released);  // null is fine

 private:
  uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

struct RenderStats {
  uint64_t triangles_in = 0;       // triangles submitted
  uint64_t triangles_culled = 0;   // back-facing, degenerate, non-finite, off-screen, or
                                   // too small to cover a pixel centre
  uint64_t triangles_clipped = 0;  // crossing the near/far plane or the guard band
  uint64_t triangles_drawn = 0;    // after clipping (one input may become several)
  uint64_t pixels_shaded = 0;      // fragments that passed the depth test (and alpha test)
  uint64_t tiles_touched = 0;      // fast path: tiles at least one triangle reached
  double milliseconds = 0.0;       // the whole call, wall clock
  // Wall-clock time per stage (they add up to about `milliseconds`; the reference path
  // interleaves setup and raster per triangle and reports them together as raster_ms; the
  // fast path sets up and draws a screen region on one worker, and splits that wall time
  // between setup_ms and raster_ms as its workers spent it).
  struct Stages {
    double prepare_ms = 0.0;   // validation, draw list, texture views
    double geometry_ms = 0.0;  // vertex transform and per-vertex lighting
    double setup_ms = 0.0;     // culling, clipping, triangle setup, binning
    double raster_ms = 0.0;    // tiles: rasterization, depth test, shading
    double resolve_ms = 0.0;   // tiles -> the caller's framebuffer
  } stages;
  size_t memory_bytes = 0;         // scratch memory held for this path after the frame
  RenderPath path = RenderPath::kReference;
  Isa isa = Isa::kBest;            // the instruction set that ran (fast path)
  int threads = 1;                 // threads that ran the frame
};

// Clears and draws the scene seen by `camera` into `fb`. Aspect ratio = width / height.
// Returns an error (and writes nothing) for an invalid framebuffer, camera, option or scene
// reference (e.g. an index out of range, an instruction set this CPU or build lacks); never
// throws. `stats` may be null.
// Memory: scratch buffers (vertices, tiles, triangle batches) live in an arena per calling
// thread and are reused by the next call, so steady rendering does not allocate them again.
// Thread safety: render() may run concurrently from several threads on the same const Scene
// (each thread has its own arena); the framebuffers must differ.
TESSERA_API Status render(const Scene& scene, const Camera& camera, const RenderOptions& options,
              const FramebufferView& fb, RenderStats* stats = nullptr);

// Writes an RGBA8 framebuffer view as an 8-bit RGBA PNG. Returns an error naming the path.
TESSERA_API Status writePng(const char* path, const FramebufferView& fb);

}  // namespace tessera
