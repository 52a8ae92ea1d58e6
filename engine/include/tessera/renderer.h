// tessera/renderer.h — embedding tessera in an application: a Renderer object that owns its
// scratch memory and worker threads, and helpers that build a Scene from the application's
// own arrays. (The C ABI over the same calls is tessera/tessera.h.)
//
// A complete frame, from arrays to a PNG:
//
//   #include "tessera/renderer.h"
//
//   std::unique_ptr<tessera::Renderer> renderer;
//   tessera::RendererConfig config;             // all threads, best ISA, 64x64 tiles
//   tessera::Status s = tessera::Renderer::create(config, &renderer);
//
//   const float positions[] = {-1, -1, 0,  1, -1, 0,  0, 1, 0};
//   tessera::MeshArrays tri;
//   tri.vertex_count = 3;
//   tri.positions.data = positions;             // normals: generated when absent
//   tessera::Scene scene;
//   int mesh = -1;
//   if (s.ok()) s = tessera::addMesh(&scene, tri, &mesh);
//   scene.instances.push_back({mesh, glm::mat4(1.0f)});
//   scene.lights.push_back(tessera::Light{});   // white point light at the origin...
//   scene.lights[0].position = {0, 0, 3};       // ...moved next to the camera
//
//   std::vector<uint8_t> pixels(640 * 480 * 4); // the caller's memory
//   tessera::FramebufferView fb;
//   fb.color = pixels.data(); fb.width = 640; fb.height = 480; fb.row_stride = 640 * 4;
//   if (s.ok()) s = renderer->render(scene, tessera::frameScene(scene), {}, fb);
//   if (s.ok()) s = tessera::writePng("frame.png", fb);
//   if (!s.ok()) std::fprintf(stderr, "%s\n", s.error.c_str());
//
// Errors: every call here returns a Status (a message naming the cause, e.g. "mesh arrays:
// index 7 at position 2 is out of range (3 vertices)", "out of memory"); none throws.
//
// Scenes: a Scene (scene.h) is plain data the application owns. Build it with loadGltf()
// (gltf.h), with the helpers below, or by filling its vectors directly; change it freely
// between frames (move the camera, edit lights, replace vertex data, swap materials) — a
// Renderer keeps nothing of the scene from one frame to the next, so the next frame is
// exactly a fresh render of the changed scene. Per-frame settings (shading mode, culling,
// filtering, colour mode, Phong coefficients) are arguments of render().
//
// Thread safety:
// - Different Renderers may render at the same time from different threads, each into its
//   own framebuffer — including the same const Scene: rendering only reads the scene.
// - A Renderer renders one frame at a time. A second render() on the same Renderer while one
//   runs (from another thread, or from an allocator callback) fails with an error instead of
//   racing; the other member functions must not run concurrently with render().
// - Nobody may modify a Scene while a frame of it renders.
// - The scene helpers below modify only the Scene they are given.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "tessera/export.h"
#include "tessera/render.h"

namespace tessera {

// The loaded library's version, TESSERA_VERSION_ENCODE(major, minor, patch) (export.h), and
// the same as "major.minor.patch". Compare with TESSERA_VERSION to detect a header/library
// mismatch.
TESSERA_API uint32_t version();
TESSERA_API const char* versionString();

// Receives the message of every error a Renderer reports (including a failed create()), on
// the thread that made the call, before the call returns. `message` is valid only during the
// callback. It must not call back into the Renderer that reports.
using ErrorCallback = void (*)(void* user, const char* message);

// How a Renderer is created: the settings that stay fixed for its lifetime.
struct RendererConfig {
  RenderPath path = RenderPath::kFast;  // kReference: the naive scalar oracle (same bytes)
  // Fast path instruction set, by the CLI's names (parseIsa / isaName in render.h): kBest =
  // the best this CPU runs; any other value is used exactly, and create() fails when the CPU
  // or the build lacks it (the message lists availableIsas()).
  Isa isa = Isa::kBest;
  int tile_size = 64;  // fast path tile edge in pixels: a power of two in 8..256
  // Threads that run a frame (vertex stage, set-up, tiles): 0 = all hardware threads, 1 =
  // the calling thread only, up to 1024. Workers belong to this Renderer (a oneTBB arena
  // of its own), are created by the first frame and live until releaseMemory() or
  // destruction. Any count, same bytes.
  int threads = 0;
  // Where the Renderer's scratch memory comes from (render.h); both null = operator new.
  // Only scratch memory goes through it: Scene data lives in std::vector as usual.
  Allocator allocator;
  ErrorCallback on_error = nullptr;  // optional
  void* on_error_user = nullptr;     // passed to on_error, may be anything
};

// The settings of one frame (the RenderOptions fields that may change from frame to frame).
struct FrameSettings {
  Shading shading = Shading::kPhong;
  CullMode cull = CullMode::kAuto;
  FilterOverride filter = FilterOverride::kFile;
  bool force_repeat_trilinear = false;  // REPEAT + trilinear on every texture (the peer's default)
  bool srgb = true;                     // sRGB-correct colour; false: no conversion at all
  PhongParams phong;                    // ka, kd, ks, shininess
  bool normal_maps = true;              // Phong shading applies normal maps (RenderOptions)
};

// Renders Scenes into framebuffers the caller owns, reusing its scratch memory (tiles,
// triangle batches, transformed vertices) and worker threads from frame to frame: once the
// frame size and scene size are steady, rendering allocates nothing. Not copyable or
// movable; hold it in the unique_ptr that create() fills.
class TESSERA_API Renderer {
 public:
  // Validates `config` and creates a Renderer in *out. On error *out is reset to null, the
  // message names the offending field (and reaches config.on_error). `out` may not be null.
  // Allocates only the Renderer itself (scratch memory comes with the first frame).
  static Status create(const RendererConfig& config, std::unique_ptr<Renderer>* out);

  // Frees the scratch memory (through the config's allocator) and joins the workers.
  // Must not run while render() runs.
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Clears `fb` and draws `scene` as seen by `camera` (scene.h) with `settings`: exactly
  // tessera::render(scene, camera, renderOptions(settings), fb) — the same bytes — but with
  // this Renderer's memory and threads. Only reads the scene, which must stay unmodified
  // until the call returns. Returns an error (and writes no pixel) for an invalid
  // framebuffer, camera, setting or scene reference (the message names the index), when the
  // allocator runs out ("out of memory"), or when this Renderer is already rendering.
  // `stats` may be null; lastStats() receives the same.
  Status render(const Scene& scene, const Camera& camera, const FrameSettings& settings,
                const FramebufferView& fb, RenderStats* stats = nullptr);

  // The statistics of the last frame that rendered successfully (zeros before the first).
  RenderStats lastStats() const;

  // The full option set a frame with `settings` renders with: the settings plus this
  // Renderer's path, instruction set, tile size and thread count.
  RenderOptions renderOptions(const FrameSettings& settings) const;

  const RendererConfig& config() const;
  // The instruction set the fast path runs: config().isa, or for kBest the best available.
  Isa isa() const;

  // Bytes of scratch memory held now (kept for the next frame); 0 before the first frame.
  size_t memoryBytes() const;
  // Frees the scratch memory and the worker threads now; the next frame allocates them again.
  void releaseMemory();

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ---- Building scenes from the application's arrays --------------------------------------
// These copy the data into the Scene (std::vector, operator new); the application's arrays
// are not referenced afterwards. Each validates its input and leaves the Scene unchanged on
// error.

// One per-vertex attribute in application memory: `data` points at vertex 0's first float;
// vertex i starts `stride` bytes after vertex i-1 (0 = tightly packed, i.e. the attribute's
// own size), so interleaved vertex buffers work as they are.
struct VertexArray {
  const float* data = nullptr;
  size_t stride = 0;
};

// A triangle list in the application's memory.
struct MeshArrays {
  size_t vertex_count = 0;  // 1..2^32-1
  VertexArray positions;    // 3 floats per vertex (object space); required
  VertexArray normals;      // 3 floats; null: generated (generateNormals, crease_degrees) —
                            // which may split vertices on hard edges
  VertexArray tangents;     // 4 floats (xyz, handedness w); null: generated (generateTangents)
                            // when the material has a normal map
  VertexArray uv0, uv1;     // 2 floats; optional
  VertexArray colors;       // 4 floats, linear RGBA; optional
  // 3 per triangle, each < vertex_count. Null: the vertices in order (vertex_count must then
  // be a multiple of 3) and index_count is ignored.
  const uint32_t* indices = nullptr;
  size_t index_count = 0;
  int material = -1;              // index into Scene::materials (-1 = the default material)
  float crease_degrees = 60.0f;   // for generated normals; 180 = fully smooth
  const char* name = nullptr;     // the mesh's name (addMesh); may be null
  // uv0 generated by generateUvs(uv0_mapping) fitted to the mesh's bounding box (uvMapFitting);
  // uv0 must then be null. May copy vertices, after normals are generated.
  bool uv0_generated = false;
  UvMapping uv0_mapping = UvMapping::kPlanar;
};

// Fills *out from `arrays` (replacing its contents). Errors: null positions or out, a zero or
// oversized vertex count, a stride smaller than its attribute, an index count that is not a
// multiple of 3, an index >= vertex_count (the message names its position and value), uv0
// given with uv0_generated. Does not check `material` (the Scene does, see addMesh).
TESSERA_API Status buildPrimitive(const MeshArrays& arrays, Primitive* out);

// Appends a mesh with one primitive built from `arrays`; *mesh_index (may be null) receives
// its index. The material must exist in the scene (or be -1). Draw it by adding an Instance
// (addInstance, or scene->instances.push_back).
TESSERA_API Status addMesh(Scene* scene, const MeshArrays& arrays, int* mesh_index = nullptr);

// Appends a primitive built from `arrays` to mesh `mesh`; *primitive_index may be null.
TESSERA_API Status addPrimitive(Scene* scene, int mesh, const MeshArrays& arrays,
                                int* primitive_index = nullptr);

// Replaces primitive `primitive` of mesh `mesh` (vertex data, indices and material) with one
// built from `arrays`: the way to animate or edit geometry between frames.
TESSERA_API Status setPrimitive(Scene* scene, int mesh, int primitive, const MeshArrays& arrays);

// Appends an Instance of mesh `mesh` (which must exist) placed by `world` (affine).
TESSERA_API Status addInstance(Scene* scene, int mesh, const glm::mat4& world,
                               int* instance_index = nullptr);

// An RGBA8 image in the application's memory.
struct TextureImage {
  const uint8_t* pixels = nullptr;  // row 0 = texture v 0; 4 bytes per texel (R, G, B, A)
  int width = 0;                    // 1..32768
  int height = 0;                   // 1..32768
  size_t row_stride = 0;            // bytes from one row to the next; 0 = 4 * width
  bool srgb = true;                 // RGB is sRGB-encoded colour (glTF base colour)
  // Average the mip chain in linear light (for sRGB textures): match FrameSettings::srgb.
  bool mips_in_linear_light = true;
  const char* name = nullptr;       // may be null
  // 0 or 1: a 2D texture. > 1: a volume (makeVolumeTexture) of `depth` slices, each `height`
  // rows, slice after slice (row_stride apart throughout); sides 1..2048.
  int depth = 0;
};

// Appends a Texture made from `image` (copied, with its whole mip chain: makeTexture) and
// returns its index in *texture_index (may be null). Reference it from a Material's
// base_color_texture.
TESSERA_API Status addTexture(Scene* scene, const TextureImage& image, int* texture_index = nullptr);
// Replaces texture `texture` with one made from `image`.
TESSERA_API Status setTexture(Scene* scene, int texture, const TextureImage& image);

}  // namespace tessera
