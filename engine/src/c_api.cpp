// The C ABI (tessera/tessera.h): opaque handles over tessera::Scene and tessera::Renderer,
// struct_size-versioned descriptors, status codes and a per-thread last error. Every entry
// point catches everything; nothing throws across the ABI.
#include "tessera/tessera.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "tessera/gltf.h"
#include "tessera/renderer.h"

struct tessera_scene {
  tessera::Scene scene;
};

struct tessera_renderer {
  std::unique_ptr<tessera::Renderer> renderer;
  tessera_log_callback log = nullptr;
  void* log_user = nullptr;
};

namespace {

using tessera::Status;

// ---- errors

thread_local std::string t_last_error;
thread_local bool t_last_error_lost = false;  // the message itself could not be stored

std::mutex g_log_mutex;
tessera_log_callback g_log = nullptr;
void* g_log_user = nullptr;

void logGlobal(tessera_log_level level, const char* message) {
  tessera_log_callback cb;
  void* user;
  {
    std::lock_guard<std::mutex> lock(g_log_mutex);
    cb = g_log;
    user = g_log_user;
  }
  if (cb) cb(user, level, message);
}

// Records `message` as this thread's last error, reports it, returns `code`.
tessera_status fail(tessera_status code, const char* message, const tessera_renderer* r = nullptr) {
  try {
    t_last_error.assign(message);
    t_last_error_lost = false;
  } catch (...) {
    t_last_error.clear();
    t_last_error_lost = true;
  }
  logGlobal(TESSERA_LOG_ERROR, message);
  if (r && r->log) r->log(r->log_user, TESSERA_LOG_ERROR, message);
  return code;
}

// printf-style message into a fixed buffer (no heap: usable when memory runs out).
tessera_status failf(tessera_status code, const tessera_renderer* r, const char* format, ...)
    __attribute__((format(printf, 3, 4)));
tessera_status failf(tessera_status code, const tessera_renderer* r, const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return fail(code, buf, r);
}

tessera_status fromStatus(const Status& s, tessera_status code, const tessera_renderer* r = nullptr) {
  if (s.ok()) return TESSERA_OK;
  if (s.error.find("out of memory") != std::string::npos) code = TESSERA_ERROR_OUT_OF_MEMORY;
  return fail(code, s.error.c_str(), r);
}

// Runs an entry point's body; turns any exception into a status.
template <class F>
tessera_status guarded(const char* fn, const tessera_renderer* r, F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return failf(TESSERA_ERROR_OUT_OF_MEMORY, r, "%s: out of memory", fn);
  } catch (const std::exception& e) {
    return failf(TESSERA_ERROR_INTERNAL, r, "%s: %s", fn, e.what());
  } catch (...) {
    return failf(TESSERA_ERROR_INTERNAL, r, "%s: unknown error", fn);
  }
}

// ---- struct_size-versioned descriptors

constexpr size_t kMaxStructSize = 1 << 16;  // anything larger is not a struct size

// Copies the caller's descriptor `in` (of in->struct_size bytes) over *out, which holds the
// defaults: a prefix of the struct is accepted when it covers `min_size` bytes (the
// required fields); a larger struct when the bytes this library does not know are zero.
template <class T>
tessera_status readDesc(const char* fn, const char* what, const T* in, size_t min_size, T* out,
                        const tessera_renderer* r = nullptr) {
  if (!in) return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: %s is NULL", fn, what);
  const size_t size = in->struct_size;
  if (size < min_size)
    return failf(TESSERA_ERROR_STRUCT_SIZE, r,
                 "%s: %s.struct_size %zu is smaller than %zu, the size of its required fields "
                 "(initialise it with its tessera_*_init())",
                 fn, what, size, min_size);
  if (size > kMaxStructSize)
    return failf(TESSERA_ERROR_STRUCT_SIZE, r,
                 "%s: %s.struct_size %zu is not a struct size (uninitialised struct?)", fn, what, size);
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(in);
  for (size_t i = sizeof(T); i < size; ++i)
    if (bytes[i] != 0)
      return failf(TESSERA_ERROR_STRUCT_SIZE, r,
                   "%s: %s.struct_size %zu is larger than this library's %zu and the fields it "
                   "does not know are not zero (a newer header than the library?)",
                   fn, what, size, sizeof(T));
  std::memcpy(static_cast<void*>(out), in, std::min(size, sizeof(T)));
  out->struct_size = uint32_t(sizeof(T));
  return TESSERA_OK;
}

// Writes `value` into the caller's output struct `out` up to out->struct_size (bytes this
// library does not know are zeroed), keeping the caller's struct_size.
template <class T>
tessera_status writeDesc(const char* fn, const char* what, const T& value, T* out,
                         const tessera_renderer* r = nullptr) {
  if (!out) return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: %s is NULL", fn, what);
  const size_t size = out->struct_size;
  if (size < sizeof(uint32_t) || size > kMaxStructSize)
    return failf(TESSERA_ERROR_STRUCT_SIZE, r,
                 "%s: %s.struct_size %zu is not a struct size (initialise it with its tessera_*_init())",
                 fn, what, size);
  const uint32_t keep = out->struct_size;
  std::memcpy(static_cast<void*>(out), &value, std::min(size, sizeof(T)));
  if (size > sizeof(T)) std::memset(reinterpret_cast<unsigned char*>(out) + sizeof(T), 0, size - sizeof(T));
  out->struct_size = keep;
  return TESSERA_OK;
}

constexpr size_t kMinHeader = sizeof(uint32_t);
#define TESSERA_THROUGH(T, field) (offsetof(T, field) + sizeof(((T*)nullptr)->field))
constexpr size_t kMinFramebuffer = TESSERA_THROUGH(tessera_framebuffer, row_stride);
constexpr size_t kMinMesh = TESSERA_THROUGH(tessera_mesh_desc, positions);
constexpr size_t kMinTexture = TESSERA_THROUGH(tessera_texture_desc, height);

// ---- conversions

bool inRange(int32_t v, int32_t lo, int32_t hi) { return v >= lo && v <= hi; }

tessera_status toSettings(const char* fn, const tessera_frame_settings* in, tessera::FrameSettings* out,
                          const tessera_renderer* r) {
  tessera_frame_settings s;
  tessera_frame_settings_init(&s);
  if (in) {
    tessera_status st = readDesc(fn, "settings", in, kMinHeader, &s, r);
    if (st != TESSERA_OK) return st;
  }
  if (!inRange(s.shading, 0, 2))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: settings.shading %d is not a TESSERA_SHADING_*", fn, s.shading);
  if (!inRange(s.cull, 0, 2))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: settings.cull %d is not a TESSERA_CULL_*", fn, s.cull);
  if (!inRange(s.filter, 0, 3))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: settings.filter %d is not a TESSERA_FILTER_*", fn, s.filter);
  out->shading = s.shading == TESSERA_SHADING_FLAT      ? tessera::Shading::kFlat
                 : s.shading == TESSERA_SHADING_GOURAUD ? tessera::Shading::kGouraud
                                                        : tessera::Shading::kPhong;
  out->cull = s.cull == TESSERA_CULL_BACK   ? tessera::CullMode::kBack
              : s.cull == TESSERA_CULL_NONE ? tessera::CullMode::kNone
                                            : tessera::CullMode::kAuto;
  const tessera::FilterOverride filters[] = {tessera::FilterOverride::kFile, tessera::FilterOverride::kNearest,
                                             tessera::FilterOverride::kBilinear,
                                             tessera::FilterOverride::kTrilinear};
  out->filter = filters[s.filter];
  out->force_repeat_trilinear = s.force_repeat_trilinear != 0;
  out->srgb = s.srgb != 0;
  out->phong.ka = s.ka;
  out->phong.kd = s.kd;
  out->phong.ks = s.ks;
  out->phong.shininess = s.shininess;
  out->normal_maps = s.normal_maps != 0;
  return TESSERA_OK;
}

tessera_status toCamera(const char* fn, const tessera_camera* in, tessera::Camera* out,
                        const tessera_renderer* r) {
  tessera_camera c;
  tessera_camera_init(&c);
  tessera_status st = readDesc(fn, "camera", in, kMinHeader, &c, r);
  if (st != TESSERA_OK) return st;
  out->eye = glm::make_vec3(c.eye);
  out->target = glm::make_vec3(c.target);
  out->up = glm::make_vec3(c.up);
  out->fovy_degrees = c.fovy_degrees;
  out->znear = c.znear;
  out->zfar = c.zfar;
  out->use_matrices = c.use_matrices != 0;
  out->view = glm::make_mat4(c.view);
  out->projection = glm::make_mat4(c.projection);
  return TESSERA_OK;
}

tessera_camera fromCamera(const tessera::Camera& c) {
  tessera_camera out;
  tessera_camera_init(&out);
  for (int i = 0; i < 3; ++i) {
    out.eye[i] = c.eye[i];
    out.target[i] = c.target[i];
    out.up[i] = c.up[i];
  }
  out.fovy_degrees = c.fovy_degrees;
  out.znear = c.znear;
  out.zfar = c.zfar;
  out.use_matrices = c.use_matrices ? 1 : 0;
  std::memcpy(out.view, glm::value_ptr(c.view), sizeof out.view);
  std::memcpy(out.projection, glm::value_ptr(c.projection), sizeof out.projection);
  return out;
}

tessera_status toFramebuffer(const char* fn, const tessera_framebuffer* in, tessera::FramebufferView* out,
                             const tessera_renderer* r) {
  tessera_framebuffer f;
  tessera_framebuffer_init(&f);
  tessera_status st = readDesc(fn, "framebuffer", in, kMinFramebuffer, &f, r);
  if (st != TESSERA_OK) return st;
  if (!f.color) return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: framebuffer.color is NULL", fn);
  if (!inRange(f.format, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, r, "%s: framebuffer.format %d is not a TESSERA_FORMAT_*", fn, f.format);
  out->color = f.color;
  out->width = f.width;
  out->height = f.height;
  out->row_stride = f.row_stride;
  out->format = f.format == TESSERA_FORMAT_BGRA8 ? tessera::PixelFormat::kBGRA8 : tessera::PixelFormat::kRGBA8;
  out->depth = f.depth;
  out->depth_row_stride = f.depth_row_stride;
  return TESSERA_OK;
}

tessera_status toMeshArrays(const char* fn, const tessera_mesh_desc* in, tessera_mesh_desc* copy,
                            tessera::MeshArrays* out) {
  tessera_mesh_desc_init(copy);
  tessera_status st = readDesc(fn, "mesh desc", in, kMinMesh, copy);
  if (st != TESSERA_OK) return st;
  const tessera_mesh_desc& m = *copy;
  out->vertex_count = m.vertex_count;
  out->positions = {m.positions, m.positions_stride};
  out->normals = {m.normals, m.normals_stride};
  out->tangents = {m.tangents, m.tangents_stride};
  out->uv0 = {m.uv0, m.uv0_stride};
  out->uv1 = {m.uv1, m.uv1_stride};
  out->colors = {m.colors, m.colors_stride};
  out->indices = m.indices;
  out->index_count = m.index_count;
  out->material = m.material;
  out->crease_degrees = m.crease_degrees;
  out->name = m.name;
  if (!inRange(m.uv0_mapping, 0, 3))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: uv0_mapping %d is not a TESSERA_UV_*", fn, m.uv0_mapping);
  if (m.uv0_mapping != TESSERA_UV_GIVEN && m.uv0)
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: uv0 is given and uv0_mapping generates it", fn);
  out->uv0_generated = m.uv0_mapping != TESSERA_UV_GIVEN;
  const tessera::UvMapping mappings[] = {tessera::UvMapping::kPlanar, tessera::UvMapping::kPlanar,
                                         tessera::UvMapping::kCylindrical, tessera::UvMapping::kSpherical};
  out->uv0_mapping = mappings[m.uv0_mapping];
  return TESSERA_OK;
}

tessera_status toMaterial(const char* fn, const tessera::Scene& scene, const tessera_material_desc* in,
                          tessera::Material* out) {
  tessera_material_desc m;
  tessera_material_desc_init(&m);
  tessera_status st = readDesc(fn, "material desc", in, kMinHeader, &m);
  if (st != TESSERA_OK) return st;
  if (m.base_color_texture < -1 || m.base_color_texture >= int32_t(scene.textures.size()))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: base_color_texture %d does not exist (%zu textures)",
                 fn, m.base_color_texture, scene.textures.size());
  if (!inRange(m.texcoord, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: texcoord %d must be 0 or 1", fn, m.texcoord);
  if (m.normal_texture < -1 || m.normal_texture >= int32_t(scene.textures.size()))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: normal_texture %d does not exist (%zu textures)",
                 fn, m.normal_texture, scene.textures.size());
  if (!inRange(m.normal_texcoord, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: normal_texcoord %d must be 0 or 1", fn,
                 m.normal_texcoord);
  if (!std::isfinite(m.normal_scale))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: normal_scale is not finite", fn);
  if (m.shininess_texture < -1 || m.shininess_texture >= int32_t(scene.textures.size()))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: shininess_texture %d does not exist (%zu textures)",
                 fn, m.shininess_texture, scene.textures.size());
  if (!inRange(m.shininess_texcoord, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: shininess_texcoord %d must be 0 or 1", fn,
                 m.shininess_texcoord);
  if (!inRange(m.shininess_channel, 0, 3))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: shininess_channel %d must be 0..3 (RGBA)", fn,
                 m.shininess_channel);
  if (!std::isfinite(m.shininess_bias) || !std::isfinite(m.shininess_scale))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: shininess_bias or shininess_scale is not finite", fn);
  if (!inRange(m.projected, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: projected %d must be 0 or 1", fn, m.projected);
  if (!inRange(m.wrap_s, 0, 2) || !inRange(m.wrap_t, 0, 2) || !inRange(m.wrap_r, 0, 2))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: wrap_s %d / wrap_t %d / wrap_r %d is not a TESSERA_WRAP_*",
                 fn, m.wrap_s, m.wrap_t, m.wrap_r);
  if (!inRange(m.mip_filter, 0, 2))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: mip_filter %d is not a TESSERA_MIP_*", fn, m.mip_filter);
  if (!inRange(m.alpha_mode, 0, 2))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: alpha_mode %d is not a TESSERA_ALPHA_*", fn, m.alpha_mode);
  tessera::Material mat;
  mat.name = m.name ? m.name : "";
  mat.base_color = glm::make_vec4(m.base_color);
  mat.base_color_texture.texture = m.base_color_texture;
  mat.base_color_texture.texcoord = m.texcoord;
  const tessera::Wrap wraps[] = {tessera::Wrap::kRepeat, tessera::Wrap::kClampToEdge,
                                 tessera::Wrap::kMirroredRepeat};
  const tessera::MipFilter mips[] = {tessera::MipFilter::kNone, tessera::MipFilter::kNearest,
                                     tessera::MipFilter::kLinear};
  tessera::Sampler& smp = mat.base_color_texture.sampler;
  smp.wrap_s = wraps[m.wrap_s];
  smp.wrap_t = wraps[m.wrap_t];
  smp.wrap_r = wraps[m.wrap_r];
  smp.mag_linear = m.mag_linear != 0;
  smp.min_linear = m.min_linear != 0;
  smp.mip = mips[m.mip_filter];
  mat.base_color_texture.projected = m.projected != 0;
  mat.base_color_texture.projector = glm::make_mat4(m.projector);
  mat.normal_texture = {m.normal_texture, m.normal_texcoord, smp};
  mat.normal_scale = m.normal_scale;
  mat.shininess_texture = {m.shininess_texture, m.shininess_texcoord, smp};
  mat.shininess_channel = m.shininess_channel;
  mat.shininess_bias = m.shininess_bias;
  mat.shininess_scale = m.shininess_scale;
  mat.double_sided = m.double_sided != 0;
  const tessera::AlphaMode modes[] = {tessera::AlphaMode::kOpaque, tessera::AlphaMode::kMask,
                                      tessera::AlphaMode::kBlend};
  mat.alpha_mode = modes[m.alpha_mode];
  mat.alpha_cutoff = m.alpha_cutoff;
  *out = std::move(mat);
  return TESSERA_OK;
}

tessera_status toTextureImage(const char* fn, const tessera_texture_desc* in, tessera_texture_desc* copy,
                              tessera::TextureImage* out) {
  tessera_texture_desc_init(copy);
  tessera_status st = readDesc(fn, "texture desc", in, kMinTexture, copy);
  if (st != TESSERA_OK) return st;
  out->pixels = copy->pixels;
  out->width = copy->width;
  out->height = copy->height;
  out->row_stride = copy->row_stride;
  out->srgb = copy->srgb != 0;
  out->mips_in_linear_light = copy->mips_in_linear_light != 0;
  out->name = copy->name;
  out->depth = copy->depth;
  return TESSERA_OK;
}

tessera_status toLight(const char* fn, const tessera_light* in, tessera::Light* out) {
  tessera_light l;
  tessera_light_init(&l);
  tessera_status st = readDesc(fn, "light", in, kMinHeader, &l);
  if (st != TESSERA_OK) return st;
  if (!inRange(l.type, 0, 1))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: light type %d is not a TESSERA_LIGHT_*", fn, l.type);
  if (l.type == TESSERA_LIGHT_DIRECTIONAL && !(l.direction[0] != 0.0f || l.direction[1] != 0.0f || l.direction[2] != 0.0f))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: a directional light has a zero direction", fn);
  out->type = l.type == TESSERA_LIGHT_DIRECTIONAL ? tessera::LightType::kDirectional : tessera::LightType::kPoint;
  out->position = glm::make_vec3(l.position);
  out->direction = glm::make_vec3(l.direction);
  out->color = glm::make_vec3(l.color);
  out->attenuation = glm::make_vec3(l.attenuation);
  return TESSERA_OK;
}

glm::mat4 toMatrix(const float* m) { return m ? glm::make_mat4(m) : glm::mat4(1.0f); }

tessera_status checkIndex(const char* fn, const char* what, int32_t index, size_t count) {
  if (index < 0 || size_t(index) >= count)
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: %s %d does not exist (%zu %ss)", fn, what,
                 index, count, what);
  return TESSERA_OK;
}

#define TESSERA_REQUIRE(ptr, fn, name)                                               \
  do {                                                                               \
    if (!(ptr)) return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: %s is NULL", fn, name); \
  } while (0)

}  // namespace

// The shape of the scene-editing entry points: a guarded body on a non-null scene; on
// success the index the body produced goes to *index_out (when asked for).
template <class F>
tessera_status editScene(const char* fn, tessera_scene* scene, int32_t* index_out, F&& body) {
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(scene, fn, "scene");
    int index = -1;
    const tessera_status st = body(&index);
    if (st == TESSERA_OK && index_out) *index_out = int32_t(index);
    return st;
  });
}

extern "C" {

uint32_t tessera_version(void) { return tessera::version(); }
const char* tessera_version_string(void) { return tessera::versionString(); }

const char* tessera_status_name(tessera_status status) {
  switch (status) {
    case TESSERA_OK: return "TESSERA_OK";
    case TESSERA_ERROR_INVALID_ARGUMENT: return "TESSERA_ERROR_INVALID_ARGUMENT";
    case TESSERA_ERROR_STRUCT_SIZE: return "TESSERA_ERROR_STRUCT_SIZE";
    case TESSERA_ERROR_OUT_OF_MEMORY: return "TESSERA_ERROR_OUT_OF_MEMORY";
    case TESSERA_ERROR_UNSUPPORTED: return "TESSERA_ERROR_UNSUPPORTED";
    case TESSERA_ERROR_FILE: return "TESSERA_ERROR_FILE";
    case TESSERA_ERROR_BUSY: return "TESSERA_ERROR_BUSY";
    case TESSERA_ERROR_INTERNAL: return "TESSERA_ERROR_INTERNAL";
  }
  return "unknown status";
}

const char* tessera_last_error(void) {
  return t_last_error_lost ? "out of memory (the error message could not be stored)" : t_last_error.c_str();
}

void tessera_set_log_callback(tessera_log_callback callback, void* user) {
  std::lock_guard<std::mutex> lock(g_log_mutex);
  g_log = callback;
  g_log_user = user;
}

const char* tessera_available_isas(void) {
  try {
    static const std::string names = [] {
      std::string s;
      for (tessera::Isa isa : tessera::availableIsas()) s += std::string(s.empty() ? "" : ",") + tessera::isaName(isa);
      return s;
    }();
    return names.c_str();
  } catch (...) {
    return "";
  }
}

// ---- renderer

tessera_status tessera_renderer_create(const tessera_renderer_desc* desc, tessera_renderer** out) {
  const char* fn = "tessera_renderer_create";
  if (out) *out = nullptr;
  // Errors before the descriptor is read cannot reach its callback.
  tessera_renderer_desc d;
  tessera_renderer_desc_init(&d);
  if (desc) {
    tessera_status st = readDesc(fn, "desc", desc, kMinHeader, &d);
    if (st != TESSERA_OK) return st;
  }
  tessera_renderer reporter;  // carries the callback for the messages of this call
  reporter.log = d.log_callback;
  reporter.log_user = d.log_user;
  return guarded(fn, &reporter, [&]() -> tessera_status {
    if (!out) return failf(TESSERA_ERROR_INVALID_ARGUMENT, &reporter, "%s: out is NULL", fn);
    tessera::RendererConfig config;
    if (!inRange(d.path, 0, 1))
      return failf(TESSERA_ERROR_INVALID_ARGUMENT, &reporter, "%s: path %d is not a TESSERA_PATH_*", fn, d.path);
    config.path = d.path == TESSERA_PATH_REFERENCE ? tessera::RenderPath::kReference : tessera::RenderPath::kFast;
    if (d.isa && !tessera::parseIsa(d.isa, &config.isa))
      return failf(TESSERA_ERROR_INVALID_ARGUMENT, &reporter,
                   "%s: isa '%s' is not an instruction set name (best, avx3_dl, avx3, avx2, sse4, ssse3, "
                   "scalar, emu128)",
                   fn, d.isa);
    config.tile_size = d.tile_size;
    config.threads = d.threads;
    config.allocator.allocate = d.allocate;
    config.allocator.deallocate = d.deallocate;
    config.allocator.user = d.allocator_user;
    std::unique_ptr<tessera_renderer> r(new tessera_renderer);
    r->log = d.log_callback;
    r->log_user = d.log_user;
    Status s = tessera::Renderer::create(config, &r->renderer);
    if (!s.ok()) {
      bool unsupported = false;
      if (config.path == tessera::RenderPath::kFast && config.isa != tessera::Isa::kBest) {
        const std::vector<tessera::Isa> have = tessera::availableIsas();
        unsupported = std::find(have.begin(), have.end(), config.isa) == have.end();
      }
      return fromStatus(s, unsupported ? TESSERA_ERROR_UNSUPPORTED : TESSERA_ERROR_INVALID_ARGUMENT, &reporter);
    }
    *out = r.release();
    return TESSERA_OK;
  });
}

void tessera_renderer_destroy(tessera_renderer* renderer) { delete renderer; }

tessera_status tessera_render(tessera_renderer* renderer, const tessera_scene* scene,
                              const tessera_camera* camera, const tessera_frame_settings* settings,
                              const tessera_framebuffer* fb) {
  const char* fn = "tessera_render";
  TESSERA_REQUIRE(renderer, fn, "renderer");
  return guarded(fn, renderer, [&]() -> tessera_status {
    if (!scene) return failf(TESSERA_ERROR_INVALID_ARGUMENT, renderer, "%s: scene is NULL", fn);
    if (!camera) return failf(TESSERA_ERROR_INVALID_ARGUMENT, renderer, "%s: camera is NULL", fn);
    if (!fb) return failf(TESSERA_ERROR_INVALID_ARGUMENT, renderer, "%s: framebuffer is NULL", fn);
    tessera::Camera cam;
    tessera::FrameSettings fs;
    tessera::FramebufferView view;
    tessera_status st = toCamera(fn, camera, &cam, renderer);
    if (st == TESSERA_OK) st = toSettings(fn, settings, &fs, renderer);
    if (st == TESSERA_OK) st = toFramebuffer(fn, fb, &view, renderer);
    if (st != TESSERA_OK) return st;
    Status s = renderer->renderer->render(scene->scene, cam, fs, view);
    if (s.ok()) return TESSERA_OK;
    const bool busy = s.error.find("already rendering") != std::string::npos;
    return fromStatus(s, busy ? TESSERA_ERROR_BUSY : TESSERA_ERROR_INVALID_ARGUMENT, renderer);
  });
}

tessera_status tessera_renderer_last_stats(const tessera_renderer* renderer, tessera_stats* out) {
  const char* fn = "tessera_renderer_last_stats";
  TESSERA_REQUIRE(renderer, fn, "renderer");
  return guarded(fn, renderer, [&]() -> tessera_status {
    const tessera::RenderStats s = renderer->renderer->lastStats();
    tessera_stats o;
    tessera_stats_init(&o);
    o.triangles_in = s.triangles_in;
    o.triangles_culled = s.triangles_culled;
    o.triangles_clipped = s.triangles_clipped;
    o.triangles_drawn = s.triangles_drawn;
    o.pixels_shaded = s.pixels_shaded;
    o.tiles_touched = s.tiles_touched;
    o.milliseconds = s.milliseconds;
    o.prepare_ms = s.stages.prepare_ms;
    o.geometry_ms = s.stages.geometry_ms;
    o.setup_ms = s.stages.setup_ms;
    o.raster_ms = s.stages.raster_ms;
    o.resolve_ms = s.stages.resolve_ms;
    o.memory_bytes = s.memory_bytes;
    o.path = s.path == tessera::RenderPath::kReference ? TESSERA_PATH_REFERENCE : TESSERA_PATH_FAST;
    o.threads = s.threads;
    o.isa = tessera::isaName(s.isa);
    return writeDesc(fn, "stats", o, out, renderer);
  });
}

tessera_status tessera_renderer_memory_bytes(const tessera_renderer* renderer, uint64_t* out) {
  const char* fn = "tessera_renderer_memory_bytes";
  TESSERA_REQUIRE(renderer, fn, "renderer");
  TESSERA_REQUIRE(out, fn, "out");
  *out = renderer->renderer->memoryBytes();
  return TESSERA_OK;
}

tessera_status tessera_renderer_release_memory(tessera_renderer* renderer) {
  const char* fn = "tessera_renderer_release_memory";
  TESSERA_REQUIRE(renderer, fn, "renderer");
  return guarded(fn, renderer, [&]() -> tessera_status {
    renderer->renderer->releaseMemory();
    return TESSERA_OK;
  });
}

tessera_status tessera_frame_memory_alloc(size_t bytes, uint8_t** out) {
  const char* fn = "tessera_frame_memory_alloc";
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(out, fn, "out");
    *out = tessera::FrameMemory(bytes).release();
    return TESSERA_OK;
  });
}

void tessera_frame_memory_free(uint8_t* memory) { tessera::FrameMemory::free(memory); }

tessera_status tessera_write_png(const char* path, const tessera_framebuffer* fb) {
  const char* fn = "tessera_write_png";
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(path, fn, "path");
    tessera::FramebufferView view;
    tessera_status st = toFramebuffer(fn, fb, &view, nullptr);
    if (st != TESSERA_OK) return st;
    if (view.width < 1 || view.height < 1 || view.row_stride < size_t(view.width) * 4)
      return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: framebuffer size %dx%d / row_stride %zu is invalid",
                   fn, view.width, view.height, view.row_stride);
    return fromStatus(tessera::writePng(path, view), TESSERA_ERROR_FILE);
  });
}

// ---- scenes

tessera_status tessera_scene_create(tessera_scene** out) {
  const char* fn = "tessera_scene_create";
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(out, fn, "out");
    *out = nullptr;
    *out = new tessera_scene;
    return TESSERA_OK;
  });
}

void tessera_scene_destroy(tessera_scene* scene) { delete scene; }

tessera_status tessera_scene_load_gltf(tessera_scene* scene, const char* path, const tessera_gltf_options* options) {
  const char* fn = "tessera_scene_load_gltf";
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(scene, fn, "scene");
    TESSERA_REQUIRE(path, fn, "path");
    tessera_gltf_options o;
    tessera_gltf_options_init(&o);
    if (options) {
      tessera_status st = readDesc(fn, "options", options, kMinHeader, &o);
      if (st != TESSERA_OK) return st;
    }
    tessera::GltfLoadOptions lo;
    lo.crease_degrees = o.crease_degrees;
    lo.srgb = o.srgb != 0;
    if (!(o.shininess_from_roughness == 0 || o.shininess_from_roughness == 1))
      return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: shininess_from_roughness %d must be 0 or 1", fn,
                   o.shininess_from_roughness);
    lo.shininess_from_roughness = o.shininess_from_roughness != 0;
    tessera::Scene loaded;
    std::vector<std::string> warnings;
    Status s = tessera::loadGltf(path, lo, &loaded, &warnings);
    for (const std::string& w : warnings) logGlobal(TESSERA_LOG_WARNING, w.c_str());
    if (!s.ok()) return fromStatus(s, TESSERA_ERROR_FILE);
    scene->scene = std::move(loaded);
    return TESSERA_OK;
  });
}

tessera_status tessera_scene_load_demo(tessera_scene* scene, tessera_camera* camera) {
  const char* fn = "tessera_scene_load_demo";
  return guarded(fn, nullptr, [&]() -> tessera_status {
    TESSERA_REQUIRE(scene, fn, "scene");
    tessera::Camera cam;
    tessera::Scene demo = tessera::makeDemoScene(&cam);
    if (camera) {
      tessera_status st = writeDesc(fn, "camera", fromCamera(cam), camera);
      if (st != TESSERA_OK) return st;
    }
    scene->scene = std::move(demo);
    return TESSERA_OK;
  });
}

tessera_status tessera_scene_add_mesh(tessera_scene* scene, const tessera_mesh_desc* desc, int32_t* mesh_index) {
  const char* fn = "tessera_scene_add_mesh";
  return editScene(fn, scene, mesh_index, [&](int* index) {
    tessera_mesh_desc copy;
    tessera::MeshArrays arrays;
    const tessera_status st = toMeshArrays(fn, desc, &copy, &arrays);
    if (st != TESSERA_OK) return st;
    return fromStatus(tessera::addMesh(&scene->scene, arrays, index), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_add_primitive(tessera_scene* scene, int32_t mesh, const tessera_mesh_desc* desc,
                                           int32_t* primitive_index) {
  const char* fn = "tessera_scene_add_primitive";
  return editScene(fn, scene, primitive_index, [&](int* index) {
    tessera_mesh_desc copy;
    tessera::MeshArrays arrays;
    const tessera_status st = toMeshArrays(fn, desc, &copy, &arrays);
    if (st != TESSERA_OK) return st;
    return fromStatus(tessera::addPrimitive(&scene->scene, mesh, arrays, index), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_set_primitive(tessera_scene* scene, int32_t mesh, int32_t primitive,
                                           const tessera_mesh_desc* desc) {
  const char* fn = "tessera_scene_set_primitive";
  return editScene(fn, scene, nullptr, [&](int*) {
    tessera_mesh_desc copy;
    tessera::MeshArrays arrays;
    const tessera_status st = toMeshArrays(fn, desc, &copy, &arrays);
    if (st != TESSERA_OK) return st;
    return fromStatus(tessera::setPrimitive(&scene->scene, mesh, primitive, arrays), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_primitive_count(const tessera_scene* scene, int32_t mesh, int32_t* count) {
  const char* fn = "tessera_scene_primitive_count";
  TESSERA_REQUIRE(scene, fn, "scene");
  TESSERA_REQUIRE(count, fn, "count");
  tessera_status st = checkIndex(fn, "mesh", mesh, scene->scene.meshes.size());
  if (st != TESSERA_OK) return st;
  *count = int32_t(scene->scene.meshes[mesh].primitives.size());
  return TESSERA_OK;
}

tessera_status tessera_scene_add_instance(tessera_scene* scene, int32_t mesh, const float* world,
                                          int32_t* instance_index) {
  const char* fn = "tessera_scene_add_instance";
  return editScene(fn, scene, instance_index, [&](int* index) {
    return fromStatus(tessera::addInstance(&scene->scene, mesh, toMatrix(world), index), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_set_instance(tessera_scene* scene, int32_t instance, int32_t mesh, const float* world) {
  const char* fn = "tessera_scene_set_instance";
  TESSERA_REQUIRE(scene, fn, "scene");
  tessera_status st = checkIndex(fn, "instance", instance, scene->scene.instances.size());
  if (st == TESSERA_OK) st = checkIndex(fn, "mesh", mesh, scene->scene.meshes.size());
  if (st != TESSERA_OK) return st;
  scene->scene.instances[instance] = {mesh, toMatrix(world)};
  return TESSERA_OK;
}

tessera_status tessera_scene_add_material(tessera_scene* scene, const tessera_material_desc* desc,
                                          int32_t* material_index) {
  const char* fn = "tessera_scene_add_material";
  return editScene(fn, scene, material_index, [&](int* index) {
    tessera::Material m;
    const tessera_status st = toMaterial(fn, scene->scene, desc, &m);
    if (st != TESSERA_OK) return st;
    scene->scene.materials.push_back(std::move(m));
    *index = int(scene->scene.materials.size()) - 1;
    return TESSERA_OK;
  });
}

tessera_status tessera_scene_set_material(tessera_scene* scene, int32_t material, const tessera_material_desc* desc) {
  const char* fn = "tessera_scene_set_material";
  return editScene(fn, scene, nullptr, [&](int*) {
    tessera_status st = checkIndex(fn, "material", material, scene->scene.materials.size());
    if (st != TESSERA_OK) return st;
    tessera::Material m;
    st = toMaterial(fn, scene->scene, desc, &m);
    if (st != TESSERA_OK) return st;
    scene->scene.materials[material] = std::move(m);
    return TESSERA_OK;
  });
}

tessera_status tessera_scene_add_texture(tessera_scene* scene, const tessera_texture_desc* desc,
                                         int32_t* texture_index) {
  const char* fn = "tessera_scene_add_texture";
  return editScene(fn, scene, texture_index, [&](int* index) {
    tessera_texture_desc copy;
    tessera::TextureImage image;
    const tessera_status st = toTextureImage(fn, desc, &copy, &image);
    if (st != TESSERA_OK) return st;
    return fromStatus(tessera::addTexture(&scene->scene, image, index), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_set_texture(tessera_scene* scene, int32_t texture, const tessera_texture_desc* desc) {
  const char* fn = "tessera_scene_set_texture";
  return editScene(fn, scene, nullptr, [&](int*) {
    tessera_texture_desc copy;
    tessera::TextureImage image;
    const tessera_status st = toTextureImage(fn, desc, &copy, &image);
    if (st != TESSERA_OK) return st;
    return fromStatus(tessera::setTexture(&scene->scene, texture, image), TESSERA_ERROR_INVALID_ARGUMENT);
  });
}

tessera_status tessera_scene_add_light(tessera_scene* scene, const tessera_light* light, int32_t* light_index) {
  const char* fn = "tessera_scene_add_light";
  return editScene(fn, scene, light_index, [&](int* index) {
    tessera::Light l;
    const tessera_status st = toLight(fn, light, &l);
    if (st != TESSERA_OK) return st;
    scene->scene.lights.push_back(l);
    *index = int(scene->scene.lights.size()) - 1;
    return TESSERA_OK;
  });
}

tessera_status tessera_scene_set_light(tessera_scene* scene, int32_t light_index, const tessera_light* light) {
  const char* fn = "tessera_scene_set_light";
  TESSERA_REQUIRE(scene, fn, "scene");
  tessera_status st = checkIndex(fn, "light", light_index, scene->scene.lights.size());
  if (st != TESSERA_OK) return st;
  tessera::Light l;
  st = toLight(fn, light, &l);
  if (st != TESSERA_OK) return st;
  scene->scene.lights[light_index] = l;
  return TESSERA_OK;
}

tessera_status tessera_scene_clear_lights(tessera_scene* scene) {
  TESSERA_REQUIRE(scene, "tessera_scene_clear_lights", "scene");
  scene->scene.lights.clear();
  return TESSERA_OK;
}

tessera_status tessera_scene_set_ambient(tessera_scene* scene, float r, float g, float b) {
  TESSERA_REQUIRE(scene, "tessera_scene_set_ambient", "scene");
  scene->scene.ambient = glm::vec3(r, g, b);
  return TESSERA_OK;
}

tessera_status tessera_scene_get_info(const tessera_scene* scene, tessera_scene_info* out) {
  const char* fn = "tessera_scene_get_info";
  TESSERA_REQUIRE(scene, fn, "scene");
  const tessera::Scene& s = scene->scene;
  tessera_scene_info info;
  tessera_scene_info_init(&info);
  info.mesh_count = int32_t(s.meshes.size());
  info.material_count = int32_t(s.materials.size());
  info.texture_count = int32_t(s.textures.size());
  info.instance_count = int32_t(s.instances.size());
  info.light_count = int32_t(s.lights.size());
  for (const tessera::Instance& inst : s.instances)
    if (inst.mesh >= 0 && size_t(inst.mesh) < s.meshes.size())
      for (const tessera::Primitive& p : s.meshes[inst.mesh].primitives) info.triangle_count += p.indices.size() / 3;
  glm::vec3 lo, hi;
  info.has_bounds = tessera::sceneBounds(s, &lo, &hi) ? 1 : 0;
  for (int i = 0; i < 3; ++i) {
    info.bounds_min[i] = lo[i];
    info.bounds_max[i] = hi[i];
  }
  return writeDesc(fn, "info", info, out);
}

tessera_status tessera_scene_frame_camera(const tessera_scene* scene, float fovy_degrees, tessera_camera* out) {
  const char* fn = "tessera_scene_frame_camera";
  TESSERA_REQUIRE(scene, fn, "scene");
  if (!(fovy_degrees > 0.0f && fovy_degrees < 180.0f))
    return failf(TESSERA_ERROR_INVALID_ARGUMENT, nullptr, "%s: fovy %g must be in (0, 180) degrees", fn,
                 double(fovy_degrees));
  return writeDesc(fn, "camera", fromCamera(tessera::frameScene(scene->scene, fovy_degrees)), out);
}

}  // extern "C"
