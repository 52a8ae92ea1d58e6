// tessera::Renderer (an embedding application's renderer: a RenderContext with a fixed
// configuration) and the helpers that build scenes from application arrays.
#include "tessera/renderer.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "context.h"

namespace tessera {

uint32_t version() { return TESSERA_VERSION; }

const char* versionString() {
#define TESSERA_STR2(x) #x
#define TESSERA_STR(x) TESSERA_STR2(x)
  return TESSERA_STR(TESSERA_VERSION_MAJOR) "." TESSERA_STR(TESSERA_VERSION_MINOR) "." TESSERA_STR(
      TESSERA_VERSION_PATCH);
#undef TESSERA_STR
#undef TESSERA_STR2
}

namespace {

std::string isaList() {
  std::string have;
  for (Isa a : availableIsas()) have += std::string(have.empty() ? "" : ", ") + isaName(a);
  return have;
}

Status validateConfig(const RendererConfig& c) {
  if (c.path != RenderPath::kFast && c.path != RenderPath::kReference)
    return Status::failure("renderer config: path " + std::to_string(int(c.path)) + " is not a render path");
  if (uint8_t(c.isa) > uint8_t(Isa::kEmu128))
    return Status::failure("renderer config: isa " + std::to_string(int(c.isa)) + " is not an instruction set");
  const int ts = c.tile_size;
  if (ts < 8 || ts > 256 || (ts & (ts - 1)))
    return Status::failure("renderer config: tile size " + std::to_string(ts) +
                           " is not a power of two in 8..256");
  if (c.threads < 0 || c.threads > 1024)
    return Status::failure("renderer config: threads " + std::to_string(c.threads) + " is outside 0..1024");
  if ((c.allocator.allocate == nullptr) != (c.allocator.deallocate == nullptr))
    return Status::failure("renderer config: allocator.allocate and allocator.deallocate must both be set or both be null");
  if (c.path == RenderPath::kFast && c.isa != Isa::kBest) {
    const std::vector<Isa> have = availableIsas();
    if (std::find(have.begin(), have.end(), c.isa) == have.end())
      return Status::failure(std::string("renderer config: instruction set ") + isaName(c.isa) +
                             " is not available on this CPU and build (available: " + isaList() + ")");
  }
  return {};
}

}  // namespace

struct Renderer::Impl {
  explicit Impl(const RendererConfig& c) : config(c), context(c.allocator) {}
  RendererConfig config;
  Isa isa = Isa::kBest;
  pipeline::RenderContext context;
  RenderStats last;
  std::atomic<bool> busy{false};

  Status fail(Status s) const {
    if (config.on_error) config.on_error(config.on_error_user, s.error.c_str());
    return s;
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Status Renderer::create(const RendererConfig& config, std::unique_ptr<Renderer>* out) {
  auto report = [&](Status s) {
    if (config.on_error) config.on_error(config.on_error_user, s.error.c_str());
    return s;
  };
  if (!out) return report(Status::failure("Renderer::create: out is null"));
  out->reset();
  try {
    Status s = validateConfig(config);
    if (!s.ok()) return report(s);
    auto impl = std::make_unique<Impl>(config);
    impl->isa = config.isa;
    if (impl->isa == Isa::kBest) {
      const std::vector<Isa> have = availableIsas();
      if (!have.empty()) impl->isa = have.front();
    }
    out->reset(new Renderer(std::move(impl)));
    return Status::success();
  } catch (const std::bad_alloc&) {
    return report(Status::failure("Renderer::create: out of memory"));
  } catch (const std::exception& e) {
    return report(Status::failure(std::string("Renderer::create: ") + e.what()));
  } catch (...) {
    return report(Status::failure("Renderer::create: unknown error"));
  }
}

RenderOptions Renderer::renderOptions(const FrameSettings& s) const {
  RenderOptions o;
  o.shading = s.shading;
  o.cull = s.cull;
  o.filter = s.filter;
  o.force_repeat_trilinear = s.force_repeat_trilinear;
  o.srgb = s.srgb;
  o.phong = s.phong;
  o.normal_maps = s.normal_maps;
  o.path = impl_->config.path;
  o.isa = impl_->config.isa;
  o.tile_size = impl_->config.tile_size;
  o.threads = impl_->config.threads;
  return o;
}

Status Renderer::render(const Scene& scene, const Camera& camera, const FrameSettings& settings,
                        const FramebufferView& fb, RenderStats* stats) {
  if (impl_->busy.exchange(true, std::memory_order_acquire))
    return impl_->fail(Status::failure(
        "Renderer::render: this renderer is already rendering a frame (one frame at a time per renderer)"));
  Status s;
  try {
    RenderStats local;
    s = impl_->context.render(scene, camera, renderOptions(settings), fb, &local);
    if (s.ok()) {
      impl_->last = local;
      if (stats) *stats = local;
    }
  } catch (const std::bad_alloc&) {
    s = Status::failure("render: out of memory");
  } catch (const std::exception& e) {
    s = Status::failure(std::string("render: ") + e.what());
  } catch (...) {
    s = Status::failure("render: unknown error");
  }
  impl_->busy.store(false, std::memory_order_release);
  return s.ok() ? s : impl_->fail(std::move(s));
}

RenderStats Renderer::lastStats() const { return impl_->last; }
const RendererConfig& Renderer::config() const { return impl_->config; }
Isa Renderer::isa() const { return impl_->isa; }
size_t Renderer::memoryBytes() const { return impl_->context.memoryBytes(); }
void Renderer::releaseMemory() { impl_->context.release(); }

// ---- scene helpers

namespace {

// Reads attribute `a` (n floats per vertex) into out[count].
template <class Vec>
Status readAttribute(const VertexArray& a, size_t count, const char* what, std::vector<Vec>* out) {
  constexpr size_t kFloats = sizeof(Vec) / sizeof(float);
  out->clear();
  if (!a.data) return {};
  const size_t stride = a.stride ? a.stride : kFloats * sizeof(float);
  if (stride < kFloats * sizeof(float))
    return Status::failure(std::string("mesh arrays: ") + what + " stride " + std::to_string(a.stride) +
                           " is smaller than " + std::to_string(kFloats) + " floats");
  out->resize(count);
  const unsigned char* p = reinterpret_cast<const unsigned char*>(a.data);
  for (size_t i = 0; i < count; ++i) std::memcpy(&(*out)[i], p + i * stride, sizeof(Vec));
  return {};
}

Status checkMaterial(const Scene& scene, int material) {
  if (material < -1 || material >= int(scene.materials.size()))
    return Status::failure("mesh arrays: material " + std::to_string(material) + " does not exist (" +
                           std::to_string(scene.materials.size()) + " materials)");
  return {};
}

// buildPrimitive() for a primitive of `scene`, whose material must exist; when that material
// has a normal map and the arrays no tangents, they are generated.
Status buildScenePrimitive(const Scene& scene, const MeshArrays& arrays, Primitive* out) {
  Status s = checkMaterial(scene, arrays.material);
  if (s.ok()) s = buildPrimitive(arrays, out);
  if (s.ok() && arrays.material >= 0 && out->tangents.empty()) {
    const TextureRef& normal = scene.materials[size_t(arrays.material)].normal_texture;
    if (normal.texture >= 0) generateTangents(*out, normal.texcoord);
  }
  return s;
}

template <class F>
Status guarded(const char* what, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    return Status::failure(std::string(what) + ": out of memory");
  } catch (const std::exception& e) {
    return Status::failure(std::string(what) + ": " + e.what());
  }
}

Status makeFromImage(const TextureImage& image, Texture* out) {
  if (!image.pixels) return Status::failure("texture image: pixels is null");
  if (image.width < 1 || image.height < 1 || image.width > 32768 || image.height > 32768)
    return Status::failure("texture image: size " + std::to_string(image.width) + "x" +
                           std::to_string(image.height) + " is outside 1..32768");
  const size_t row = size_t(image.width) * 4;
  const size_t stride = image.row_stride ? image.row_stride : row;
  if (stride < row)
    return Status::failure("texture image: row_stride " + std::to_string(image.row_stride) +
                           " is less than 4 * width (" + std::to_string(row) + ")");
  if (image.depth < 0 || image.depth > 2048)
    return Status::failure("texture image: depth " + std::to_string(image.depth) + " is outside 0..2048");
  const int rows = image.height * (image.depth > 1 ? image.depth : 1);
  std::vector<uint8_t> packed;
  const uint8_t* src = image.pixels;
  if (stride != row) {
    packed.resize(row * size_t(rows));
    for (int y = 0; y < rows; ++y) std::memcpy(&packed[row * size_t(y)], image.pixels + stride * size_t(y), row);
    src = packed.data();
  }
  const char* name = image.name ? image.name : "";
  if (image.depth > 1) return makeVolumeTexture(src, image.width, image.height, image.depth, image.srgb, name, out);
  return makeTexture(src, image.width, image.height, image.srgb, image.mips_in_linear_light, name, out);
}

}  // namespace

Status buildPrimitive(const MeshArrays& m, Primitive* out) {
  return guarded("mesh arrays", [&]() -> Status {
    if (!out) return Status::failure("mesh arrays: output primitive is null");
    if (!m.positions.data) return Status::failure("mesh arrays: positions is null");
    if (m.vertex_count == 0 || m.vertex_count > 0xFFFFFFFFull)
      return Status::failure("mesh arrays: vertex count " + std::to_string(m.vertex_count) +
                             " is outside 1..4294967295");
    Primitive p;
    Status s = readAttribute(m.positions, m.vertex_count, "positions", &p.positions);
    if (s.ok()) s = readAttribute(m.normals, m.vertex_count, "normals", &p.normals);
    if (s.ok()) s = readAttribute(m.tangents, m.vertex_count, "tangents", &p.tangents);
    if (s.ok()) s = readAttribute(m.uv0, m.vertex_count, "uv0", &p.uv0);
    if (s.ok()) s = readAttribute(m.uv1, m.vertex_count, "uv1", &p.uv1);
    if (s.ok()) s = readAttribute(m.colors, m.vertex_count, "colors", &p.colors);
    if (!s.ok()) return s;
    if (m.indices) {
      if (m.index_count % 3 != 0)
        return Status::failure("mesh arrays: index count " + std::to_string(m.index_count) +
                               " is not a multiple of 3");
      p.indices.assign(m.indices, m.indices + m.index_count);
      for (size_t i = 0; i < m.index_count; ++i)
        if (m.indices[i] >= m.vertex_count)
          return Status::failure("mesh arrays: index " + std::to_string(m.indices[i]) + " at position " +
                                 std::to_string(i) + " is out of range (" +
                                 std::to_string(m.vertex_count) + " vertices)");
    } else {
      if (m.vertex_count % 3 != 0)
        return Status::failure("mesh arrays: no indices and vertex count " +
                               std::to_string(m.vertex_count) + " is not a multiple of 3");
      p.indices.resize(m.vertex_count);
      for (size_t i = 0; i < m.vertex_count; ++i) p.indices[i] = uint32_t(i);
    }
    p.material = m.material;
    if (p.normals.empty()) generateNormals(p, m.crease_degrees);
    if (m.uv0_generated) {
      if (m.uv0.data) return Status::failure("mesh arrays: uv0 is given and uv0_generated is set");
      generateUvs(p, m.uv0_mapping, uvMapFitting(p, m.uv0_mapping), 0);
    }
    *out = std::move(p);
    return Status::success();
  });
}

Status addMesh(Scene* scene, const MeshArrays& arrays, int* mesh_index) {
  return guarded("addMesh", [&]() -> Status {
    if (!scene) return Status::failure("addMesh: scene is null");
    Mesh mesh;
    mesh.name = arrays.name ? arrays.name : "";
    mesh.primitives.emplace_back();
    Status s = buildScenePrimitive(*scene, arrays, &mesh.primitives.back());
    if (!s.ok()) return s;
    scene->meshes.push_back(std::move(mesh));
    if (mesh_index) *mesh_index = int(scene->meshes.size()) - 1;
    return Status::success();
  });
}

Status addPrimitive(Scene* scene, int mesh, const MeshArrays& arrays, int* primitive_index) {
  return guarded("addPrimitive", [&]() -> Status {
    if (!scene) return Status::failure("addPrimitive: scene is null");
    if (mesh < 0 || mesh >= int(scene->meshes.size()))
      return Status::failure("addPrimitive: mesh " + std::to_string(mesh) + " does not exist (" +
                             std::to_string(scene->meshes.size()) + " meshes)");
    Primitive p;
    Status s = buildScenePrimitive(*scene, arrays, &p);
    if (!s.ok()) return s;
    std::vector<Primitive>& prims = scene->meshes[mesh].primitives;
    prims.push_back(std::move(p));
    if (primitive_index) *primitive_index = int(prims.size()) - 1;
    return Status::success();
  });
}

Status setPrimitive(Scene* scene, int mesh, int primitive, const MeshArrays& arrays) {
  return guarded("setPrimitive", [&]() -> Status {
    if (!scene) return Status::failure("setPrimitive: scene is null");
    if (mesh < 0 || mesh >= int(scene->meshes.size()))
      return Status::failure("setPrimitive: mesh " + std::to_string(mesh) + " does not exist (" +
                             std::to_string(scene->meshes.size()) + " meshes)");
    std::vector<Primitive>& prims = scene->meshes[mesh].primitives;
    if (primitive < 0 || primitive >= int(prims.size()))
      return Status::failure("setPrimitive: mesh " + std::to_string(mesh) + " has no primitive " +
                             std::to_string(primitive) + " (" + std::to_string(prims.size()) + " primitives)");
    Primitive p;
    Status s = buildScenePrimitive(*scene, arrays, &p);
    if (!s.ok()) return s;
    prims[primitive] = std::move(p);
    return Status::success();
  });
}

Status addInstance(Scene* scene, int mesh, const glm::mat4& world, int* instance_index) {
  return guarded("addInstance", [&]() -> Status {
    if (!scene) return Status::failure("addInstance: scene is null");
    if (mesh < 0 || mesh >= int(scene->meshes.size()))
      return Status::failure("addInstance: mesh " + std::to_string(mesh) + " does not exist (" +
                             std::to_string(scene->meshes.size()) + " meshes)");
    scene->instances.push_back({mesh, world});
    if (instance_index) *instance_index = int(scene->instances.size()) - 1;
    return Status::success();
  });
}

Status addTexture(Scene* scene, const TextureImage& image, int* texture_index) {
  return guarded("addTexture", [&]() -> Status {
    if (!scene) return Status::failure("addTexture: scene is null");
    Texture t;
    Status s = makeFromImage(image, &t);
    if (!s.ok()) return s;
    scene->textures.push_back(std::move(t));
    if (texture_index) *texture_index = int(scene->textures.size()) - 1;
    return Status::success();
  });
}

Status setTexture(Scene* scene, int texture, const TextureImage& image) {
  return guarded("setTexture", [&]() -> Status {
    if (!scene) return Status::failure("setTexture: scene is null");
    if (texture < 0 || texture >= int(scene->textures.size()))
      return Status::failure("setTexture: texture " + std::to_string(texture) + " does not exist (" +
                             std::to_string(scene->textures.size()) + " textures)");
    Texture t;
    Status s = makeFromImage(image, &t);
    if (!s.ok()) return s;
    scene->textures[texture] = std::move(t);
    return Status::success();
  });
}

}  // namespace tessera
