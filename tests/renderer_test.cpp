// The embedding API (tessera/renderer.h) and, byte for byte against it, the C ABI
// (tessera/tessera.h). Linked against libtessera.so, so it also proves that the shared
// library exports everything an application needs.
//
//   Config.*          create() validates every field and reports through on_error
//   Frames.*          a Renderer's frame equals tessera::render (fast and reference paths)
//   SceneChanges.*    a scene edited between frames (camera, lights, vertex data, shading,
//                     materials, textures, instances, ambient, colour mode): the frame after
//                     each change equals a fresh Renderer's render of the changed scene and
//                     the reference path's, and differs from the frame before the change
//   Memory.*          allocator hooks: every block returned, steady frames allocate nothing,
//                     a failing allocator reports "out of memory", re-entry is refused
//   Threads.*         several Renderers render one scene concurrently
//   Arrays.*          addMesh / addTexture / setPrimitive from raw pointers, strides, errors
//   Gltf.*            a glTF file and the same scene built from arrays render identically
//   CAbi.*            the C ABI renders exactly the bytes of the C++ API
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "tessera/gltf.h"
#include "tessera/renderer.h"
#include "tessera/tessera.h"

namespace tessera {
namespace {

// ---- frames

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> color;
  std::vector<float> depth;
  FramebufferView view() {
    FramebufferView fb;
    fb.color = color.data();
    fb.width = width;
    fb.height = height;
    fb.row_stride = size_t(width) * 4;
    fb.depth = depth.data();
    fb.depth_row_stride = size_t(width) * 4;
    return fb;
  }
  bool operator==(const Image& o) const {
    return width == o.width && height == o.height && color == o.color &&
           std::memcmp(depth.data(), o.depth.data(), depth.size() * 4) == 0;
  }
};

Image blank(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.color.assign(size_t(w) * h * 4, 0xAB);  // garbage: the renderer must write every byte
  im.depth.assign(size_t(w) * h, -7.0f);
  return im;
}

// Where two images first differ, for failure messages.
std::string firstDifference(const Image& a, const Image& b) {
  for (size_t i = 0; i < a.color.size() && i < b.color.size(); ++i)
    if (a.color[i] != b.color[i])
      return "pixel (" + std::to_string(i / 4 % a.width) + ", " + std::to_string(i / 4 / a.width) +
             ") channel " + std::to_string(i % 4) + ": " + std::to_string(a.color[i]) + " vs " +
             std::to_string(b.color[i]);
  for (size_t i = 0; i < a.depth.size() && i < b.depth.size(); ++i)
    if (std::memcmp(&a.depth[i], &b.depth[i], 4) != 0) return "depth " + std::to_string(i);
  return "identical";
}

Image renderWith(Renderer& r, const Scene& scene, const Camera& cam, const FrameSettings& fs,
                 int w = 96, int h = 64) {
  Image im = blank(w, h);
  FramebufferView fb = im.view();
  Status s = r.render(scene, cam, fs, fb);
  EXPECT_TRUE(s.ok()) << s.error;
  return im;
}

Image renderFunction(const Scene& scene, const Camera& cam, const RenderOptions& o, int w = 96,
                     int h = 64) {
  Image im = blank(w, h);
  FramebufferView fb = im.view();
  Status s = render(scene, cam, o, fb);
  EXPECT_TRUE(s.ok()) << s.error;
  return im;
}

std::unique_ptr<Renderer> makeRenderer(RendererConfig c = {}) {
  std::unique_ptr<Renderer> r;
  Status s = Renderer::create(c, &r);
  EXPECT_TRUE(s.ok()) << s.error;
  return r;
}

// ---- a scene built from arrays: a textured ground quad, a faceted tent (generated normals),
// a vertex-coloured triangle; a point and a directional light.

const float kQuad[] = {
    // x, y, z, nx, ny, nz, u, v — interleaved, 32 bytes per vertex
    -2, 0, 2, 0, 1, 0, 0, 0,   2, 0, 2, 0, 1, 0, 4, 0,
    2, 0, -2, 0, 1, 0, 4, 4,   -2, 0, -2, 0, 1, 0, 0, 4,
};
const uint32_t kQuadIndices[] = {0, 1, 2, 0, 2, 3};

const float kTent[] = {-0.6f, 0, 0.5f, 0.6f, 0, 0.5f, 0, 0.8f, 0.5f, 0, 0.8f, -0.5f,
                       -0.6f, 0, -0.5f, 0.6f, 0, -0.5f};
const uint32_t kTentIndices[] = {0, 1, 2, 1, 5, 3, 1, 3, 2, 4, 0, 2, 4, 2, 3, 5, 4, 3};

std::vector<float> trianglePositions(float lift) {
  return {-0.5f, 0.2f + lift, 1.0f, 0.5f, 0.2f + lift, 1.0f, 0.0f, 0.9f + lift, 1.2f};
}
const float kTriangleColors[] = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
// Clockwise as the camera sees it: culled unless CullMode::kNone.
const float kBackFacing[] = {1.1f, 0.3f, 0.8f, 0.6f, 0.3f, 0.8f, 0.85f, 0.8f, 0.8f};

// An 8x8 checker with a padded row stride (40 bytes for 32 bytes of texels).
std::vector<uint8_t> checker(uint8_t a, uint8_t b) {
  std::vector<uint8_t> px(8 * 40, 0xEE);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const uint8_t v = ((x ^ y) & 1) ? a : b;
      uint8_t* p = &px[size_t(y) * 40 + x * 4];
      p[0] = v;
      p[1] = uint8_t(255 - v);
      p[2] = uint8_t(v / 2);
      p[3] = 255;
    }
  return px;
}

MeshArrays triangleArrays(const std::vector<float>& pos) {
  MeshArrays m;
  m.vertex_count = 3;
  m.positions.data = pos.data();
  m.colors.data = kTriangleColors;
  m.name = "triangle";
  return m;
}

Scene arraysScene() {
  Scene scene;
  std::vector<uint8_t> tex = checker(220, 40);
  TextureImage image;
  image.pixels = tex.data();
  image.width = 8;
  image.height = 8;
  image.row_stride = 40;
  image.name = "checker";
  int t = -1;
  Status s = addTexture(&scene, image, &t);
  EXPECT_TRUE(s.ok()) << s.error;

  Material ground;
  ground.base_color_texture.texture = t;
  ground.base_color_texture.sampler.mip = MipFilter::kLinear;
  scene.materials.push_back(ground);
  Material red;
  red.base_color = {0.9f, 0.2f, 0.15f, 1.0f};
  red.double_sided = true;
  scene.materials.push_back(red);

  MeshArrays quad;
  quad.vertex_count = 4;
  quad.positions = {kQuad, 32};
  quad.normals = {kQuad + 3, 32};
  quad.uv0 = {kQuad + 6, 32};
  quad.indices = kQuadIndices;
  quad.index_count = 6;
  quad.material = 0;
  int mesh = -1;
  s = addMesh(&scene, quad, &mesh);
  EXPECT_TRUE(s.ok()) << s.error;
  s = addInstance(&scene, mesh, glm::mat4(1.0f));
  EXPECT_TRUE(s.ok()) << s.error;

  MeshArrays tent;
  tent.vertex_count = 6;
  tent.positions.data = kTent;
  tent.indices = kTentIndices;
  tent.index_count = 18;
  tent.material = 1;
  tent.crease_degrees = 30.0f;
  s = addMesh(&scene, tent, &mesh);
  EXPECT_TRUE(s.ok()) << s.error;
  s = addInstance(&scene, mesh, glm::translate(glm::mat4(1.0f), glm::vec3(-0.9f, 0.0f, -0.3f)));
  EXPECT_TRUE(s.ok()) << s.error;

  const std::vector<float> tri = trianglePositions(0.0f);
  s = addMesh(&scene, triangleArrays(tri), &mesh);
  EXPECT_TRUE(s.ok()) << s.error;
  s = addInstance(&scene, mesh, glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0)));
  EXPECT_TRUE(s.ok()) << s.error;

  MeshArrays back;
  back.vertex_count = 3;
  back.positions.data = kBackFacing;
  s = addMesh(&scene, back, &mesh);
  EXPECT_TRUE(s.ok()) << s.error;
  s = addInstance(&scene, mesh, glm::mat4(1.0f));
  EXPECT_TRUE(s.ok()) << s.error;

  Light point;
  point.position = {1.5f, 2.5f, 2.0f};
  point.attenuation = {1.0f, 0.05f, 0.01f};
  scene.lights.push_back(point);
  Light sun;
  sun.type = LightType::kDirectional;
  sun.direction = {-0.3f, 1.0f, 0.4f};
  sun.color = {0.4f, 0.4f, 0.5f};
  scene.lights.push_back(sun);
  scene.ambient = {0.3f, 0.3f, 0.35f};
  return scene;
}

Camera arraysCamera() {
  Camera c;
  c.eye = {0.4f, 1.6f, 3.6f};
  c.target = {0.0f, 0.2f, 0.0f};
  c.fovy_degrees = 50.0f;
  c.znear = 0.1f;
  c.zfar = 20.0f;
  return c;
}

// ---- Config

std::vector<std::string> g_errors;
void collectError(void* user, const char* message) {
  EXPECT_EQ(user, &g_errors);
  g_errors.push_back(message);
}

void expectCreateFails(RendererConfig c, const char* needle) {
  SCOPED_TRACE(needle);
  g_errors.clear();
  c.on_error = collectError;
  c.on_error_user = &g_errors;
  std::unique_ptr<Renderer> r = makeRenderer({});  // *out is reset on failure
  Status s = Renderer::create(c, &r);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error.find(needle), std::string::npos) << s.error;
  EXPECT_EQ(r, nullptr);
  ASSERT_EQ(g_errors.size(), 1u);
  EXPECT_EQ(g_errors[0], s.error);
}

TEST(Config, InvalidFieldsAreReportedByName) {
  RendererConfig c;
  c.tile_size = 48;
  expectCreateFails(c, "tile size 48");
  c = {};
  c.tile_size = 512;
  expectCreateFails(c, "tile size 512");
  c = {};
  c.threads = -1;
  expectCreateFails(c, "threads -1");
  c = {};
  c.threads = 5000;
  expectCreateFails(c, "threads 5000");
  c = {};
  c.path = RenderPath(9);
  expectCreateFails(c, "path 9");
  c = {};
  c.isa = Isa(42);
  expectCreateFails(c, "isa 42");
  c = {};
  c.allocator.allocate = [](void*, size_t, size_t) -> void* { return nullptr; };
  expectCreateFails(c, "allocator");
  EXPECT_FALSE(Renderer::create({}, nullptr).ok());
}

TEST(Config, UnavailableInstructionSetIsRefused) {
  const std::vector<Isa> have = availableIsas();
  ASSERT_FALSE(have.empty());
  int missing = 0;
  for (Isa isa : {Isa::kAvx3Dl, Isa::kAvx3, Isa::kAvx2, Isa::kSse4, Isa::kSsse3, Isa::kScalar, Isa::kEmu128}) {
    RendererConfig c;
    c.isa = isa;
    if (std::find(have.begin(), have.end(), isa) != have.end()) {
      std::unique_ptr<Renderer> r = makeRenderer(c);
      ASSERT_NE(r, nullptr);
      EXPECT_EQ(r->isa(), isa);
      continue;
    }
    ++missing;
    expectCreateFails(c, (std::string("instruction set ") + isaName(isa) + " is not available").c_str());
  }
  if (missing == 0) std::printf("note: every instruction set is available; no refusal to check\n");
  std::unique_ptr<Renderer> best = makeRenderer();
  EXPECT_EQ(best->isa(), have.front());
}

TEST(Config, VersionMatchesHeaders) {
  EXPECT_EQ(version(), uint32_t(TESSERA_VERSION));
  EXPECT_EQ(std::string(versionString()), std::to_string(TESSERA_VERSION_MAJOR) + "." +
                                              std::to_string(TESSERA_VERSION_MINOR) + "." +
                                              std::to_string(TESSERA_VERSION_PATCH));
  EXPECT_EQ(tessera_version(), version());
}

// ---- Frames

TEST(Frames, RendererEqualsRenderFunctionOnBothPaths) {
  Camera cam;
  const Scene demo = makeDemoScene(&cam);
  for (int threads : {1, 3}) {
    RendererConfig c;
    c.threads = threads;
    c.tile_size = 32;
    std::unique_ptr<Renderer> r = makeRenderer(c);
    FrameSettings fs;
    RenderStats stats;
    Image a = blank(160, 90);
    FramebufferView fb = a.view();
    ASSERT_TRUE(r->render(demo, cam, fs, fb, &stats).ok());
    RenderOptions ref = r->renderOptions(fs);
    EXPECT_EQ(ref.tile_size, 32);
    EXPECT_EQ(ref.threads, threads);
    const Image fast = renderFunction(demo, cam, ref, 160, 90);
    ref.path = RenderPath::kReference;
    const Image oracle = renderFunction(demo, cam, ref, 160, 90);
    EXPECT_TRUE(a == fast) << firstDifference(a, fast);
    EXPECT_TRUE(a == oracle) << firstDifference(a, oracle);
    const RenderStats last = r->lastStats();
    EXPECT_GT(stats.triangles_in, 0u);
    EXPECT_GT(stats.pixels_shaded, 0u);
    EXPECT_EQ(last.triangles_in, stats.triangles_in);
    EXPECT_EQ(last.pixels_shaded, stats.pixels_shaded);
    EXPECT_EQ(stats.path, RenderPath::kFast);
    EXPECT_EQ(stats.isa, r->isa());
  }
  RendererConfig c;
  c.path = RenderPath::kReference;
  std::unique_ptr<Renderer> ref = makeRenderer(c);
  const Image a = renderWith(*ref, demo, cam, {}, 160, 90);
  RenderOptions o;
  o.path = RenderPath::kReference;
  const Image b = renderFunction(demo, cam, o, 160, 90);
  EXPECT_TRUE(a == b) << firstDifference(a, b);
  EXPECT_EQ(ref->lastStats().path, RenderPath::kReference);
}

TEST(Frames, ErrorsReachTheCallbackAndKeepLastStats) {
  g_errors.clear();
  RendererConfig c;
  c.on_error = collectError;
  c.on_error_user = &g_errors;
  std::unique_ptr<Renderer> r = makeRenderer(c);
  Scene scene = arraysScene();
  const Image good = renderWith(*r, scene, arraysCamera(), {});
  const RenderStats before = r->lastStats();
  EXPECT_GT(before.triangles_in, 0u);
  scene.instances.push_back({17, glm::mat4(1.0f)});
  Image im = blank(96, 64);
  FramebufferView fb = im.view();
  Status s = r->render(scene, arraysCamera(), {}, fb);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error.find("mesh 17"), std::string::npos) << s.error;
  ASSERT_EQ(g_errors.size(), 1u);
  EXPECT_EQ(g_errors[0], s.error);
  EXPECT_EQ(r->lastStats().triangles_in, before.triangles_in);
  fb.color = nullptr;
  EXPECT_FALSE(r->render(scene, arraysCamera(), {}, fb).ok());
  EXPECT_EQ(g_errors.size(), 2u);
}

// A vertex index out of range, put into a primitive directly (addMesh refuses one): both paths
// and every thread count report the same first error, and leave the framebuffer as it was.
TEST(Frames, IndexOutOfRangeIsReportedByEveryPath) {
  Scene scene = arraysScene();
  ASSERT_GE(scene.meshes.size(), 3u);
  Primitive& tent = scene.meshes[1].primitives[0];
  const size_t vertices = tent.positions.size();
  tent.indices[tent.indices.size() - 2] = uint32_t(vertices + 3);
  const std::string want = "mesh 1 primitive 0: index " + std::to_string(vertices + 3) +
                           " is out of range (" + std::to_string(vertices) + " vertices)";
  auto check = [&](const char* what) {
    for (RenderPath path : {RenderPath::kReference, RenderPath::kFast})
      for (int threads : {1, 2, 3}) {
        SCOPED_TRACE(std::string(what) + (path == RenderPath::kFast ? ", fast, threads " : ", reference, threads ") +
                     std::to_string(threads));
        RenderOptions o;
        o.path = path;
        o.threads = threads;
        Image im = blank(96, 64);
        const Image untouched = im;
        Status s = render(scene, arraysCamera(), o, im.view());
        EXPECT_FALSE(s.ok());
        EXPECT_EQ(s.error, want);
        EXPECT_EQ(firstDifference(im, untouched), "identical");
      }
  };
  check("a bad index");
  // A later primitive's own error does not hide the earlier bad index.
  scene.meshes[2].primitives[0].material = 99;
  check("a bad index, then a bad material");
}

// ---- SceneChanges

struct Change {
  const char* what;
  void (*apply)(Scene*, Camera*, FrameSettings*);
};

const Change kChanges[] = {
    {"move the camera", [](Scene*, Camera* c, FrameSettings*) { c->eye = {-1.2f, 2.2f, 3.0f}; }},
    {"turn the camera with matrices",
     [](Scene*, Camera* c, FrameSettings*) {
       c->use_matrices = true;
       c->view = glm::lookAt(glm::vec3(1.0f, 1.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
       c->projection = glm::perspective(glm::radians(60.0f), 96.0f / 64.0f, 0.1f, 20.0f);
     }},
    {"recolour a light", [](Scene* s, Camera*, FrameSettings*) { s->lights[0].color = {1.0f, 0.6f, 0.2f}; }},
    {"move a light", [](Scene* s, Camera*, FrameSettings*) { s->lights[0].position = {-2.0f, 1.0f, 1.0f}; }},
    {"turn the directional light", [](Scene* s, Camera*, FrameSettings*) { s->lights[1].direction = {1, 0.5f, 0}; }},
    {"add a light",
     [](Scene* s, Camera*, FrameSettings*) {
       Light l;
       l.position = {0.0f, 0.5f, 2.0f};
       l.color = {0.2f, 0.9f, 0.3f};
       s->lights.push_back(l);
     }},
    {"remove the lights", [](Scene* s, Camera*, FrameSettings*) { s->lights.clear(); }},
    {"replace vertex data",
     [](Scene* s, Camera*, FrameSettings*) {
       const std::vector<float> moved = trianglePositions(0.35f);
       Status st = setPrimitive(s, 2, 0, triangleArrays(moved));
       EXPECT_TRUE(st.ok()) << st.error;
     }},
    {"edit vertex data in place", [](Scene* s, Camera*, FrameSettings*) { s->meshes[1].primitives[0].positions[2].y += 0.4f; }},
    {"flat shading", [](Scene*, Camera*, FrameSettings* f) { f->shading = Shading::kFlat; }},
    {"gouraud shading", [](Scene*, Camera*, FrameSettings* f) { f->shading = Shading::kGouraud; }},
    {"phong coefficients", [](Scene*, Camera*, FrameSettings* f) { f->phong = {0.2f, 0.5f, 0.9f, 8.0f}; }},
    {"linear colour", [](Scene*, Camera*, FrameSettings* f) { f->srgb = false; }},
    {"nearest filtering", [](Scene*, Camera*, FrameSettings* f) { f->filter = FilterOverride::kNearest; }},
    {"cull nothing", [](Scene*, Camera*, FrameSettings* f) { f->cull = CullMode::kNone; }},
    {"recolour a material", [](Scene* s, Camera*, FrameSettings*) { s->materials[1].base_color = {0.1f, 0.3f, 0.9f, 1.0f}; }},
    {"blend a material",
     [](Scene* s, Camera*, FrameSettings*) {
       s->materials[1].alpha_mode = AlphaMode::kBlend;
       s->materials[1].base_color.a = 0.5f;
     }},
    {"replace a texture",
     [](Scene* s, Camera*, FrameSettings*) {
       std::vector<uint8_t> px = checker(30, 200);
       TextureImage im;
       im.pixels = px.data();
       im.width = im.height = 8;
       im.row_stride = 40;
       Status st = setTexture(s, 0, im);
       EXPECT_TRUE(st.ok()) << st.error;
     }},
    {"move an instance",
     [](Scene* s, Camera*, FrameSettings*) { s->instances[1].world = glm::translate(glm::mat4(1.0f), glm::vec3(0.8f, 0, 0)); }},
    {"add an instance", [](Scene* s, Camera*, FrameSettings*) {
       Status st = addInstance(s, 1, glm::translate(glm::mat4(1.0f), glm::vec3(0.9f, 0.0f, 0.6f)));
       EXPECT_TRUE(st.ok()) << st.error;
     }},
    {"change the ambient", [](Scene* s, Camera*, FrameSettings*) { s->ambient = {0.9f, 0.1f, 0.1f}; }},
};

TEST(SceneChanges, NextFrameEqualsAFreshRenderOfTheChangedScene) {
  RendererConfig config;
  config.threads = 2;
  config.tile_size = 16;
  std::unique_ptr<Renderer> persistent = makeRenderer(config);
  for (const Change& change : kChanges) {
    SCOPED_TRACE(change.what);
    Scene scene = arraysScene();
    Camera cam = arraysCamera();
    FrameSettings fs;
    const Image before = renderWith(*persistent, scene, cam, fs);
    change.apply(&scene, &cam, &fs);
    const Image after = renderWith(*persistent, scene, cam, fs);
    std::unique_ptr<Renderer> fresh = makeRenderer(config);
    const Image expected = renderWith(*fresh, scene, cam, fs);
    RenderOptions o = persistent->renderOptions(fs);
    o.path = RenderPath::kReference;
    const Image oracle = renderFunction(scene, cam, o);
    EXPECT_TRUE(after == expected) << firstDifference(after, expected);
    EXPECT_TRUE(after == oracle) << firstDifference(after, oracle);
    EXPECT_FALSE(after == before) << "the change did not show in the frame";
  }
}

// ---- Memory

struct CountingAllocator {
  std::mutex mutex;
  std::map<void*, size_t> live;
  size_t allocations = 0;
  size_t live_bytes = 0;
  bool fail = false;
  // Re-entry test: render this from inside the first allocation.
  Renderer* reenter = nullptr;
  const Scene* scene = nullptr;
  Status reentry_status = Status::success();
  bool reentered = false;

  static void* allocate(void* user, size_t bytes, size_t alignment) {
    auto* a = static_cast<CountingAllocator*>(user);
    if (a->reenter && !a->reentered) {
      a->reentered = true;
      std::vector<uint8_t> px(16 * 16 * 4);
      FramebufferView fb;
      fb.color = px.data();
      fb.width = fb.height = 16;
      fb.row_stride = 64;
      a->reentry_status = a->reenter->render(*a->scene, arraysCamera(), {}, fb);
    }
    if (a->fail) return nullptr;
    void* p = ::operator new(bytes, std::align_val_t(alignment));
    std::lock_guard<std::mutex> lock(a->mutex);
    a->live[p] = bytes;
    ++a->allocations;
    a->live_bytes += bytes;
    return p;
  }
  static void deallocate(void* user, void* p, size_t bytes, size_t alignment) {
    auto* a = static_cast<CountingAllocator*>(user);
    {
      std::lock_guard<std::mutex> lock(a->mutex);
      auto it = a->live.find(p);
      EXPECT_NE(it, a->live.end()) << "a block the allocator did not hand out";
      if (it != a->live.end()) {
        EXPECT_EQ(it->second, bytes) << "returned with another size";
        a->live_bytes -= it->second;
        a->live.erase(it);
      }
    }
    ::operator delete(p, std::align_val_t(alignment));
  }
  Allocator hooks() {
    Allocator h;
    h.allocate = allocate;
    h.deallocate = deallocate;
    h.user = this;
    return h;
  }
};

TEST(Memory, AllocatorServesScratchAndGetsEveryBlockBack) {
  for (RenderPath path : {RenderPath::kFast, RenderPath::kReference}) {
    SCOPED_TRACE(path == RenderPath::kFast ? "fast" : "reference");
    CountingAllocator a;
    const Scene scene = arraysScene();
    {
      RendererConfig c;
      c.path = path;
      c.threads = 2;
      c.allocator = a.hooks();
      std::unique_ptr<Renderer> r = makeRenderer(c);
      EXPECT_EQ(r->memoryBytes(), 0u);
      const Image first = renderWith(*r, scene, arraysCamera(), {});
      EXPECT_GT(a.allocations, 0u);
      EXPECT_GT(r->memoryBytes(), 0u);
      EXPECT_EQ(r->lastStats().memory_bytes, r->memoryBytes());
      const size_t after_first = a.allocations;
      const Image second = renderWith(*r, scene, arraysCamera(), {});
      EXPECT_EQ(a.allocations, after_first) << "a steady frame allocated scratch memory again";
      EXPECT_TRUE(first == second);
      r->releaseMemory();
      EXPECT_EQ(r->memoryBytes(), 0u);
      EXPECT_EQ(a.live_bytes, 0u) << "releaseMemory kept blocks";
      const Image third = renderWith(*r, scene, arraysCamera(), {});
      EXPECT_TRUE(first == third);
      EXPECT_GT(a.live_bytes, 0u);
    }
    EXPECT_EQ(a.live_bytes, 0u) << "the destructor kept blocks";
    EXPECT_TRUE(a.live.empty());
  }
}

TEST(Memory, FailingAllocatorReportsOutOfMemory) {
  for (RenderPath path : {RenderPath::kFast, RenderPath::kReference}) {
    CountingAllocator a;
    a.fail = true;
    RendererConfig c;
    c.path = path;
    c.allocator = a.hooks();
    std::unique_ptr<Renderer> r = makeRenderer(c);
    const Scene scene = arraysScene();
    Image im = blank(96, 64);
    FramebufferView fb = im.view();
    Status s = r->render(scene, arraysCamera(), {}, fb);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.error.find("out of memory"), std::string::npos) << s.error;
    // The renderer recovers once memory is there again.
    a.fail = false;
    const Image ok = renderWith(*r, scene, arraysCamera(), {});
    RenderOptions o = r->renderOptions({});
    EXPECT_TRUE(ok == renderFunction(scene, arraysCamera(), o));
  }
}

TEST(Memory, ReentrantRenderIsRefused) {
  CountingAllocator a;
  const Scene scene = arraysScene();
  RendererConfig c;
  c.allocator = a.hooks();
  std::unique_ptr<Renderer> r = makeRenderer(c);
  a.reenter = r.get();
  a.scene = &scene;
  const Image frame = renderWith(*r, scene, arraysCamera(), {});
  ASSERT_TRUE(a.reentered) << "the first frame allocated nothing";
  EXPECT_FALSE(a.reentry_status.ok());
  EXPECT_NE(a.reentry_status.error.find("already rendering"), std::string::npos) << a.reentry_status.error;
  EXPECT_TRUE(frame == renderFunction(scene, arraysCamera(), r->renderOptions({})));
}

TEST(Memory, FrameMemoryIsZeroedAlignedAndMovable) {
  EXPECT_EQ(FrameMemory(0).data(), nullptr);
  for (size_t bytes : {size_t(1), size_t(100), size_t(3) << 20}) {
    FrameMemory m(bytes);
    ASSERT_NE(m.data(), nullptr);
    EXPECT_EQ(m.size(), bytes);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(m.data()) % (bytes >= (size_t(2) << 20) ? size_t(2) << 20 : 64), 0u);
    EXPECT_TRUE(std::all_of(m.data(), m.data() + bytes, [](uint8_t b) { return b == 0; }));
    m.data()[bytes - 1] = 7;
    uint8_t* const p = m.data();
    FrameMemory moved(std::move(m));
    EXPECT_EQ(moved.data(), p);
    EXPECT_EQ(moved.size(), bytes);
    EXPECT_EQ(m.data(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from state is specified
    EXPECT_EQ(m.size(), 0u);
    EXPECT_EQ(moved.data()[bytes - 1], 7);
    FrameMemory assigned(64);
    assigned = std::move(moved);
    EXPECT_EQ(assigned.data(), p);
    EXPECT_EQ(moved.data(), nullptr);  // NOLINT(bugprone-use-after-move)
    uint8_t* const released = assigned.release();
    EXPECT_EQ(released, p);
    EXPECT_EQ(assigned.data(), nullptr);
    EXPECT_EQ(assigned.size(), 0u);
    FrameMemory::free(released);
  }
}

// ---- Threads

TEST(Threads, SeveralRenderersShareOneScene) {
  Camera cam;
  const Scene demo = makeDemoScene(&cam);
  RenderOptions o;
  o.path = RenderPath::kReference;
  const Image oracle = renderFunction(demo, cam, o, 128, 96);
  constexpr int kThreads = 4;
  std::vector<Image> images(kThreads);
  std::vector<std::thread> pool;
  std::atomic<int> failures{0};
  for (int t = 0; t < kThreads; ++t)
    pool.emplace_back([&, t] {
      RendererConfig c;
      c.threads = 1 + t % 2;
      c.tile_size = t % 2 ? 64 : 32;
      std::unique_ptr<Renderer> r;
      if (!Renderer::create(c, &r).ok()) {
        ++failures;
        return;
      }
      for (int frame = 0; frame < 3; ++frame) {
        images[t] = blank(128, 96);
        FramebufferView fb = images[t].view();
        if (!r->render(demo, cam, {}, fb).ok()) ++failures;
      }
    });
  for (std::thread& t : pool) t.join();
  EXPECT_EQ(failures.load(), 0);
  for (int t = 0; t < kThreads; ++t) EXPECT_TRUE(images[t] == oracle) << "thread " << t << ": " << firstDifference(images[t], oracle);
}

// The issue-4 stress case: several application threads, each with its own Renderer, render
// many frames, and each Renderer is reused across scenes, shading modes and frame sizes
// (its scratch memory grows, shrinks in use, and is reused): every frame equals the
// reference's. Run under ThreadSanitizer in CI.
TEST(Threads, StressSeparateRenderersAcrossScenesAndSizes) {
  struct Case {
    Scene scene;
    Camera camera;
  };
  std::vector<Case> cases(3);
  cases[0].scene = makeDemoScene(&cases[0].camera);
  cases[1].scene = makePeerSphere(48, true);
  cases[2].scene = makePeerGrid(60, false);
  for (int i = 1; i < 3; ++i) {
    cases[i].camera = frameScene(cases[i].scene);
    Light eye;
    eye.position = cases[i].camera.eye;
    cases[i].scene.lights.push_back(eye);
  }
  const int sizes[][2] = {{96, 64}, {33, 17}, {160, 90}};
  const Shading shadings[] = {Shading::kPhong, Shading::kGouraud, Shading::kFlat};
  // Oracle images: case c, size s, shading h.
  auto key = [](int c, int s, int h) { return (c * 3 + s) * 3 + h; };
  std::vector<Image> oracle(27);
  for (int c = 0; c < 3; ++c)
    for (int s = 0; s < 3; ++s)
      for (int h = 0; h < 3; ++h) {
        RenderOptions o;
        o.path = RenderPath::kReference;
        o.shading = shadings[h];
        oracle[key(c, s, h)] = renderFunction(cases[c].scene, cases[c].camera, o, sizes[s][0], sizes[s][1]);
      }
  constexpr int kCallers = 3, kFrames = 18;
  std::vector<int> mismatches(kCallers, 0), failures(kCallers, 0);
  std::vector<std::thread> callers;
  for (int t = 0; t < kCallers; ++t)
    callers.emplace_back([&, t] {
      RendererConfig config;
      config.threads = 1 + t;  // 1, 2, 3 workers
      config.tile_size = 16 << t;
      std::unique_ptr<Renderer> r;
      if (!Renderer::create(config, &r).ok()) {
        ++failures[t];
        return;
      }
      for (int f = 0; f < kFrames; ++f) {
        const int c = (f + t) % 3, s = (f / 3 + t) % 3, h = (f / 9 + t) % 3;
        FrameSettings fs;
        fs.shading = shadings[h];
        Image im = blank(sizes[s][0], sizes[s][1]);
        FramebufferView fb = im.view();
        if (!r->render(cases[c].scene, cases[c].camera, fs, fb).ok()) ++failures[t];
        else if (!(im == oracle[key(c, s, h)])) ++mismatches[t];
      }
    });
  for (std::thread& t : callers) t.join();
  for (int t = 0; t < kCallers; ++t) {
    EXPECT_EQ(failures[t], 0) << "caller " << t;
    EXPECT_EQ(mismatches[t], 0) << "caller " << t;
  }
}

// ---- Arrays

TEST(Arrays, InterleavedAndPackedArraysGiveTheSamePrimitive) {
  std::vector<float> pos, nrm, uv;
  for (int v = 0; v < 4; ++v) {
    pos.insert(pos.end(), kQuad + 8 * v, kQuad + 8 * v + 3);
    nrm.insert(nrm.end(), kQuad + 8 * v + 3, kQuad + 8 * v + 6);
    uv.insert(uv.end(), kQuad + 8 * v + 6, kQuad + 8 * v + 8);
  }
  MeshArrays packed;
  packed.vertex_count = 4;
  packed.positions.data = pos.data();
  packed.normals.data = nrm.data();
  packed.uv0.data = uv.data();
  packed.indices = kQuadIndices;
  packed.index_count = 6;
  MeshArrays inter = packed;
  inter.positions = {kQuad, 32};
  inter.normals = {kQuad + 3, 32};
  inter.uv0 = {kQuad + 6, 32};
  Primitive a, b;
  ASSERT_TRUE(buildPrimitive(packed, &a).ok());
  ASSERT_TRUE(buildPrimitive(inter, &b).ok());
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.uv0, b.uv0);
  EXPECT_EQ(a.indices, b.indices);
  ASSERT_EQ(b.positions.size(), 4u);
  EXPECT_EQ(b.positions[2], glm::vec3(2, 0, -2));
  EXPECT_EQ(b.uv0[1], glm::vec2(4, 0));
  EXPECT_TRUE(b.colors.empty());
  // No indices: the vertices in order.
  MeshArrays flat;
  flat.vertex_count = 6;
  flat.positions.data = kTent;
  Primitive c;
  ASSERT_TRUE(buildPrimitive(flat, &c).ok());
  EXPECT_EQ(c.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(c.normals.size(), c.positions.size());  // generated
}

TEST(Arrays, InvalidArraysAreReportedAndLeaveTheSceneUnchanged) {
  Scene scene = arraysScene();
  const size_t meshes = scene.meshes.size();
  const uint32_t bad[] = {0, 1, 5};
  struct Case {
    const char* needle;
    MeshArrays m;
  };
  MeshArrays base;
  base.vertex_count = 3;
  base.positions.data = kTent;
  std::vector<Case> cases;
  MeshArrays m = base;
  m.indices = bad;
  m.index_count = 3;
  cases.push_back({"index 5 at position 2 is out of range (3 vertices)", m});
  m = base;
  m.indices = bad;
  m.index_count = 2;
  cases.push_back({"index count 2 is not a multiple of 3", m});
  m = base;
  m.positions.data = nullptr;
  cases.push_back({"positions is null", m});
  m = base;
  m.vertex_count = 0;
  cases.push_back({"vertex count 0", m});
  m = base;
  m.vertex_count = 4;
  cases.push_back({"vertex count 4 is not a multiple of 3", m});
  m = base;
  m.positions.stride = 8;
  cases.push_back({"positions stride 8 is smaller than 3 floats", m});
  m = base;
  m.uv0 = {kTent, 4};
  cases.push_back({"uv0 stride 4", m});
  m = base;
  m.material = 7;
  cases.push_back({"material 7 does not exist", m});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.needle);
    int index = -42;
    Status s = addMesh(&scene, c.m, &index);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.error.find(c.needle), std::string::npos) << s.error;
    EXPECT_EQ(index, -42);
    EXPECT_EQ(scene.meshes.size(), meshes);
    s = setPrimitive(&scene, 2, 0, c.m);
    EXPECT_NE(s.error.find(c.needle), std::string::npos) << s.error;
  }
  EXPECT_NE(setPrimitive(&scene, 2, 1, base).error.find("mesh 2 has no primitive 1"), std::string::npos);
  EXPECT_NE(setPrimitive(&scene, 9, 0, base).error.find("mesh 9 does not exist"), std::string::npos);
  EXPECT_NE(addPrimitive(&scene, -1, base).error.find("mesh -1 does not exist"), std::string::npos);
  EXPECT_NE(addInstance(&scene, 4, glm::mat4(1.0f)).error.find("mesh 4 does not exist"), std::string::npos);
  EXPECT_FALSE(addMesh(nullptr, base).ok());
  int prim = -1;
  ASSERT_TRUE(addPrimitive(&scene, 1, base, &prim).ok());
  EXPECT_EQ(prim, 1);
  TextureImage im;
  EXPECT_NE(addTexture(&scene, im).error.find("pixels is null"), std::string::npos);
  const uint8_t px[16] = {};
  im.pixels = px;
  im.width = 2;
  im.height = 2;
  im.row_stride = 7;
  EXPECT_NE(addTexture(&scene, im).error.find("row_stride 7 is less than 4 * width"), std::string::npos);
  im.row_stride = 0;
  im.width = 40000;
  EXPECT_NE(addTexture(&scene, im).error.find("outside 1..32768"), std::string::npos);
  EXPECT_NE(setTexture(&scene, 3, im).error.find("texture 3 does not exist"), std::string::npos);
  EXPECT_EQ(scene.textures.size(), 1u);
}

TEST(Arrays, TextureRowStrideEqualsPackedPixels) {
  const std::vector<uint8_t> strided = checker(200, 10);
  std::vector<uint8_t> packed;
  for (int y = 0; y < 8; ++y) packed.insert(packed.end(), &strided[y * 40], &strided[y * 40] + 32);
  Texture expected;
  ASSERT_TRUE(makeTexture(packed.data(), 8, 8, true, true, "x", &expected).ok());
  Scene scene;
  TextureImage im;
  im.pixels = strided.data();
  im.width = im.height = 8;
  im.row_stride = 40;
  int t = -1;
  ASSERT_TRUE(addTexture(&scene, im, &t).ok());
  ASSERT_EQ(t, 0);
  ASSERT_EQ(scene.textures[0].levels.size(), expected.levels.size());
  for (size_t l = 0; l < expected.levels.size(); ++l) EXPECT_EQ(scene.textures[0].levels[l].rgba, expected.levels[l].rgba);
  EXPECT_TRUE(scene.textures[0].srgb);
}

// ---- Gltf

std::string base64(const std::vector<uint8_t>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(in[i]) << 16;
    if (i + 1 < in.size()) v |= uint32_t(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= in[i + 2];
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

TEST(Gltf, FileAndArraysRenderTheSameFrame) {
  // The tent as a glTF file: positions, normals (computed here by the array path) and indices.
  Primitive tent;
  MeshArrays arrays;
  arrays.vertex_count = 6;
  arrays.positions.data = kTent;
  arrays.indices = kTentIndices;
  arrays.index_count = 18;
  arrays.crease_degrees = 30.0f;
  ASSERT_TRUE(buildPrimitive(arrays, &tent).ok());
  const size_t n = tent.positions.size();
  std::vector<uint8_t> buffer(n * 24 + tent.indices.size() * 4);
  std::memcpy(buffer.data(), tent.positions.data(), n * 12);
  std::memcpy(buffer.data() + n * 12, tent.normals.data(), n * 12);
  std::memcpy(buffer.data() + n * 24, tent.indices.data(), tent.indices.size() * 4);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : tent.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  char json[4096];
  std::snprintf(json, sizeof json, R"({
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "translation": [-0.9, 0.0, -0.3]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.2, 0.15, 1.0]}, "doubleSided": true}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
  "buffers": [{"byteLength": %zu, "uri": "data:application/octet-stream;base64,%s"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": %zu},
                  {"buffer": 0, "byteOffset": %zu, "byteLength": %zu},
                  {"buffer": 0, "byteOffset": %zu, "byteLength": %zu}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": %zu, "type": "VEC3",
                 "min": [%.9g, %.9g, %.9g], "max": [%.9g, %.9g, %.9g]},
                {"bufferView": 1, "componentType": 5126, "count": %zu, "type": "VEC3"},
                {"bufferView": 2, "componentType": 5125, "count": %zu, "type": "SCALAR"}]
})",
                buffer.size(), base64(buffer).c_str(), n * 12, n * 12, n * 12, n * 24, tent.indices.size() * 4, n,
                lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, n, tent.indices.size());
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("tessera_renderer_test_" + std::to_string(::getpid()) + ".gltf");
  {
    std::ofstream f(path);
    f << json;
  }
  Scene loaded;
  std::vector<std::string> warnings;
  Status s = loadGltf(path.string(), {}, &loaded, &warnings);
  std::filesystem::remove(path);
  ASSERT_TRUE(s.ok()) << s.error;

  Scene built;
  Material red;
  red.base_color = {0.9f, 0.2f, 0.15f, 1.0f};
  red.double_sided = true;
  built.materials.push_back(red);
  arrays.normals.data = &tent.normals[0].x;  // the same vertices as the file
  arrays.positions.data = &tent.positions[0].x;
  arrays.vertex_count = n;
  arrays.indices = tent.indices.data();
  arrays.index_count = tent.indices.size();
  arrays.material = 0;
  int mesh = -1;
  ASSERT_TRUE(addMesh(&built, arrays, &mesh).ok());
  ASSERT_TRUE(addInstance(&built, mesh, glm::translate(glm::mat4(1.0f), glm::vec3(-0.9f, 0.0f, -0.3f))).ok());
  for (Scene* sc : {&loaded, &built}) {
    Light l;
    l.position = {1.0f, 2.0f, 2.0f};
    sc->lights.push_back(l);
  }
  std::unique_ptr<Renderer> r = makeRenderer();
  for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong}) {
    FrameSettings fs;
    fs.shading = shading;
    const Image a = renderWith(*r, loaded, arraysCamera(), fs);
    const RenderStats sa = r->lastStats();
    const Image b = renderWith(*r, built, arraysCamera(), fs);
    EXPECT_TRUE(a == b) << firstDifference(a, b);
    EXPECT_EQ(sa.triangles_in, 6u);
    EXPECT_GT(sa.pixels_shaded, 100u);
  }
}

// ---- CAbi: the same scene through tessera.h renders the same bytes.

TEST(CAbi, SameBytesAsTheCppApi) {
  const Scene cpp = arraysScene();
  tessera_scene* cs = nullptr;
  ASSERT_EQ(tessera_scene_create(&cs), TESSERA_OK);
  std::vector<uint8_t> tex = checker(220, 40);
  tessera_texture_desc td;
  tessera_texture_desc_init(&td);
  td.pixels = tex.data();
  td.width = td.height = 8;
  td.row_stride = 40;
  int32_t t = -1;
  ASSERT_EQ(tessera_scene_add_texture(cs, &td, &t), TESSERA_OK) << tessera_last_error();
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  md.base_color_texture = t;
  ASSERT_EQ(tessera_scene_add_material(cs, &md, nullptr), TESSERA_OK) << tessera_last_error();
  tessera_material_desc_init(&md);
  const float red[4] = {0.9f, 0.2f, 0.15f, 1.0f};
  std::memcpy(md.base_color, red, sizeof red);
  md.double_sided = 1;
  ASSERT_EQ(tessera_scene_add_material(cs, &md, nullptr), TESSERA_OK) << tessera_last_error();

  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m);
  m.vertex_count = 4;
  m.positions = kQuad;
  m.positions_stride = 32;
  m.normals = kQuad + 3;
  m.normals_stride = 32;
  m.uv0 = kQuad + 6;
  m.uv0_stride = 32;
  m.indices = kQuadIndices;
  m.index_count = 6;
  m.material = 0;
  int32_t mesh = -1;
  ASSERT_EQ(tessera_scene_add_mesh(cs, &m, &mesh), TESSERA_OK) << tessera_last_error();
  ASSERT_EQ(tessera_scene_add_instance(cs, mesh, nullptr, nullptr), TESSERA_OK);
  tessera_mesh_desc_init(&m);
  m.vertex_count = 6;
  m.positions = kTent;
  m.indices = kTentIndices;
  m.index_count = 18;
  m.material = 1;
  m.crease_degrees = 30.0f;
  ASSERT_EQ(tessera_scene_add_mesh(cs, &m, &mesh), TESSERA_OK) << tessera_last_error();
  const glm::mat4 tent_world = glm::translate(glm::mat4(1.0f), glm::vec3(-0.9f, 0.0f, -0.3f));
  ASSERT_EQ(tessera_scene_add_instance(cs, mesh, glm::value_ptr(tent_world), nullptr), TESSERA_OK);
  const std::vector<float> tri = trianglePositions(0.0f);
  tessera_mesh_desc_init(&m);
  m.vertex_count = 3;
  m.positions = tri.data();
  m.colors = kTriangleColors;
  ASSERT_EQ(tessera_scene_add_mesh(cs, &m, &mesh), TESSERA_OK) << tessera_last_error();
  const glm::mat4 tri_world = glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0));
  ASSERT_EQ(tessera_scene_add_instance(cs, mesh, glm::value_ptr(tri_world), nullptr), TESSERA_OK);
  tessera_mesh_desc_init(&m);
  m.vertex_count = 3;
  m.positions = kBackFacing;
  ASSERT_EQ(tessera_scene_add_mesh(cs, &m, &mesh), TESSERA_OK) << tessera_last_error();
  ASSERT_EQ(tessera_scene_add_instance(cs, mesh, nullptr, nullptr), TESSERA_OK);

  tessera_light l;
  tessera_light_init(&l);
  l.position[0] = 1.5f;
  l.position[1] = 2.5f;
  l.position[2] = 2.0f;
  l.attenuation[1] = 0.05f;
  l.attenuation[2] = 0.01f;
  ASSERT_EQ(tessera_scene_add_light(cs, &l, nullptr), TESSERA_OK);
  tessera_light_init(&l);
  l.type = TESSERA_LIGHT_DIRECTIONAL;
  l.direction[0] = -0.3f;
  l.direction[1] = 1.0f;
  l.direction[2] = 0.4f;
  l.color[0] = l.color[1] = 0.4f;
  l.color[2] = 0.5f;
  ASSERT_EQ(tessera_scene_add_light(cs, &l, nullptr), TESSERA_OK);
  ASSERT_EQ(tessera_scene_set_ambient(cs, 0.3f, 0.3f, 0.35f), TESSERA_OK);

  tessera_scene_info info;
  tessera_scene_info_init(&info);
  ASSERT_EQ(tessera_scene_get_info(cs, &info), TESSERA_OK);
  EXPECT_EQ(info.mesh_count, 4);
  EXPECT_EQ(info.instance_count, 4);
  EXPECT_EQ(info.material_count, 2);
  EXPECT_EQ(info.texture_count, 1);
  EXPECT_EQ(info.light_count, 2);
  EXPECT_EQ(info.triangle_count, 2u + 6u + 1u + 1u);
  EXPECT_EQ(info.has_bounds, 1);

  tessera_renderer_desc rd;
  tessera_renderer_desc_init(&rd);
  rd.threads = 2;
  rd.tile_size = 16;
  tessera_renderer* cr = nullptr;
  ASSERT_EQ(tessera_renderer_create(&rd, &cr), TESSERA_OK) << tessera_last_error();
  RendererConfig config;
  config.threads = 2;
  config.tile_size = 16;
  std::unique_ptr<Renderer> r = makeRenderer(config);

  const Camera cam = arraysCamera();
  tessera_camera cc;
  tessera_camera_init(&cc);
  std::memcpy(cc.eye, &cam.eye.x, 12);
  std::memcpy(cc.target, &cam.target.x, 12);
  cc.fovy_degrees = cam.fovy_degrees;
  cc.znear = cam.znear;
  cc.zfar = cam.zfar;

  for (int variant = 0; variant < 4; ++variant) {
    SCOPED_TRACE(variant);
    FrameSettings fs;
    tessera_frame_settings cfs;
    tessera_frame_settings_init(&cfs);
    if (variant == 1) {
      fs.shading = Shading::kGouraud;
      cfs.shading = TESSERA_SHADING_GOURAUD;
      fs.phong = {0.2f, 0.6f, 0.7f, 12.0f};
      cfs.ka = 0.2f;
      cfs.kd = 0.6f;
      cfs.ks = 0.7f;
      cfs.shininess = 12.0f;
    } else if (variant == 2) {
      fs.shading = Shading::kFlat;
      cfs.shading = TESSERA_SHADING_FLAT;
      fs.srgb = false;
      cfs.srgb = 0;
      fs.filter = FilterOverride::kNearest;
      cfs.filter = TESSERA_FILTER_NEAREST;
    } else if (variant == 3) {
      fs.cull = CullMode::kNone;
      cfs.cull = TESSERA_CULL_NONE;
      fs.force_repeat_trilinear = true;
      cfs.force_repeat_trilinear = 1;
    }
    const Image expected = renderWith(*r, cpp, cam, fs);
    Image got = blank(96, 64);
    tessera_framebuffer fb;
    tessera_framebuffer_init(&fb);
    fb.color = got.color.data();
    fb.width = 96;
    fb.height = 64;
    fb.row_stride = 96 * 4;
    fb.depth = got.depth.data();
    fb.depth_row_stride = 96 * 4;
    ASSERT_EQ(tessera_render(cr, cs, &cc, &cfs, &fb), TESSERA_OK) << tessera_last_error();
    EXPECT_TRUE(got == expected) << firstDifference(got, expected);
    tessera_stats st;
    tessera_stats_init(&st);
    ASSERT_EQ(tessera_renderer_last_stats(cr, &st), TESSERA_OK);
    const RenderStats cst = r->lastStats();
    EXPECT_EQ(st.triangles_in, cst.triangles_in);
    EXPECT_EQ(st.triangles_drawn, cst.triangles_drawn);
    EXPECT_EQ(st.pixels_shaded, cst.pixels_shaded);
    EXPECT_EQ(std::string(st.isa), isaName(cst.isa));
    EXPECT_EQ(st.path, TESSERA_PATH_FAST);
  }
  // BGRA8: the same pixels with red and blue swapped.
  const Image rgba = renderWith(*r, cpp, cam, {});
  Image bgra = blank(96, 64);
  tessera_framebuffer fb;
  tessera_framebuffer_init(&fb);
  fb.color = bgra.color.data();
  fb.width = 96;
  fb.height = 64;
  fb.row_stride = 96 * 4;
  fb.format = TESSERA_FORMAT_BGRA8;
  ASSERT_EQ(tessera_render(cr, cs, &cc, nullptr, &fb), TESSERA_OK) << tessera_last_error();
  for (size_t i = 0; i < rgba.color.size(); i += 4) {
    ASSERT_EQ(bgra.color[i], rgba.color[i + 2]);
    ASSERT_EQ(bgra.color[i + 2], rgba.color[i]);
  }

  // Vertex data replaced through the C ABI equals setPrimitive in C++.
  Scene cpp2 = cpp;
  const std::vector<float> moved = trianglePositions(0.35f);
  ASSERT_TRUE(setPrimitive(&cpp2, 2, 0, triangleArrays(moved)).ok());
  tessera_mesh_desc_init(&m);
  m.vertex_count = 3;
  m.positions = moved.data();
  m.colors = kTriangleColors;
  ASSERT_EQ(tessera_scene_set_primitive(cs, 2, 0, &m), TESSERA_OK) << tessera_last_error();
  const Image expected2 = renderWith(*r, cpp2, cam, {});
  Image got2 = blank(96, 64);
  fb.color = got2.color.data();
  fb.format = TESSERA_FORMAT_RGBA8;
  fb.depth = got2.depth.data();
  fb.depth_row_stride = 96 * 4;
  ASSERT_EQ(tessera_render(cr, cs, &cc, nullptr, &fb), TESSERA_OK) << tessera_last_error();
  EXPECT_TRUE(got2 == expected2) << firstDifference(got2, expected2);
  EXPECT_FALSE(got2 == rgba);

  tessera_renderer_destroy(cr);
  tessera_scene_destroy(cs);
}

TEST(CAbi, DemoSceneAndFrameCameraMatchCpp) {
  Camera cam;
  const Scene demo = makeDemoScene(&cam);
  tessera_scene* cs = nullptr;
  ASSERT_EQ(tessera_scene_create(&cs), TESSERA_OK);
  tessera_camera cc;
  tessera_camera_init(&cc);
  ASSERT_EQ(tessera_scene_load_demo(cs, &cc), TESSERA_OK) << tessera_last_error();
  EXPECT_EQ(std::memcmp(cc.eye, &cam.eye.x, 12), 0);
  tessera_renderer* cr = nullptr;
  ASSERT_EQ(tessera_renderer_create(nullptr, &cr), TESSERA_OK);
  std::unique_ptr<Renderer> r = makeRenderer();
  for (int framed = 0; framed < 2; ++framed) {
    Camera use = cam;
    if (framed) {
      use = frameScene(demo, 40.0f);
      ASSERT_EQ(tessera_scene_frame_camera(cs, 40.0f, &cc), TESSERA_OK);
    }
    const Image expected = renderWith(*r, demo, use, {});
    Image got = blank(96, 64);
    tessera_framebuffer fb;
    tessera_framebuffer_init(&fb);
    fb.color = got.color.data();
    fb.width = 96;
    fb.height = 64;
    fb.row_stride = 96 * 4;
    fb.depth = got.depth.data();
    fb.depth_row_stride = 96 * 4;
    ASSERT_EQ(tessera_render(cr, cs, &cc, nullptr, &fb), TESSERA_OK) << tessera_last_error();
    EXPECT_TRUE(got == expected) << firstDifference(got, expected);
  }
  tessera_renderer_destroy(cr);
  tessera_scene_destroy(cs);
}

}  // namespace
}  // namespace tessera
