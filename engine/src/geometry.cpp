// Geometry stage: validates the scene for a frame, orders the draws, transforms vertices and
// evaluates per-vertex (Gouraud) and per-face (flat) lighting.
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline.h"
#include "tessera/simd/color.h"
#include "tessera/simd/vertex.h"

namespace tessera::pipeline {
namespace {

const Material kDefaultMaterial{};

Status checkPrimitive(const Scene& scene, const Primitive& p, int mesh, size_t index, bool indices) {
  // Built only on failure: this runs for every primitive of every frame.
  auto where = [&] { return "mesh " + std::to_string(mesh) + " primitive " + std::to_string(index); };
  const size_t n = p.positions.size();
  auto sized = [&](size_t size, const char* what) -> Status {
    if (size != 0 && size != n)
      return Status::failure(where() + ": " + what + " has " + std::to_string(size) +
                             " entries for " + std::to_string(n) + " positions");
    return {};
  };
  for (Status s : {sized(p.normals.size(), "normals"), sized(p.tangents.size(), "tangents"),
                   sized(p.uv0.size(), "uv0"), sized(p.uv1.size(), "uv1"),
                   sized(p.colors.size(), "colors")})
    if (!s.ok()) return s;
  if (p.indices.size() % 3 != 0)
    return Status::failure(where() + ": index count " + std::to_string(p.indices.size()) +
                           " is not a multiple of 3");
  if (indices && !indicesInRange(p.indices.data(), p.indices.size(), n))
    for (uint32_t i : p.indices)
      if (i >= n)
        return Status::failure(where() + ": index " + std::to_string(i) + " is out of range (" +
                               std::to_string(n) + " vertices)");
  if (p.material < -1 || p.material >= int(scene.materials.size()))
    return Status::failure(where() + ": material " + std::to_string(p.material) + " does not exist");
  return {};
}

simd::SamplerState samplerFor(const Sampler& s, const RenderOptions& o) {
  auto wrap = [](Wrap w) {
    return w == Wrap::kClampToEdge ? simd::Wrap::kClampToEdge
           : w == Wrap::kMirroredRepeat ? simd::Wrap::kMirroredRepeat : simd::Wrap::kRepeat;
  };
  simd::SamplerState r;
  r.wrap_s = o.force_repeat_trilinear ? simd::Wrap::kRepeat : wrap(s.wrap_s);
  r.wrap_t = o.force_repeat_trilinear ? simd::Wrap::kRepeat : wrap(s.wrap_t);
  r.wrap_r = o.force_repeat_trilinear ? simd::Wrap::kRepeat : wrap(s.wrap_r);
  r.mag_linear = s.mag_linear;
  r.min_linear = s.min_linear;
  r.mip = s.mip == MipFilter::kNone ? simd::MipMode::kNone
          : s.mip == MipFilter::kNearest ? simd::MipMode::kNearest : simd::MipMode::kLinear;
  FilterOverride f = o.filter;
  if (f == FilterOverride::kFile && o.force_repeat_trilinear) f = FilterOverride::kTrilinear;
  switch (f) {
    case FilterOverride::kFile: break;
    case FilterOverride::kNearest: r.mag_linear = r.min_linear = false; r.mip = simd::MipMode::kNone; break;
    case FilterOverride::kBilinear: r.mag_linear = r.min_linear = true; r.mip = simd::MipMode::kNone; break;
    case FilterOverride::kTrilinear: r.mag_linear = r.min_linear = true; r.mip = simd::MipMode::kLinear; break;
  }
  return r;
}

void toArray(const glm::vec3& v, float out[3]) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

}  // namespace

Status checkIndices(const Scene& scene) {
  for (const Instance& inst : scene.instances) {
    if (inst.mesh < 0 || inst.mesh >= int(scene.meshes.size())) continue;  // prepareFrame's error
    const Mesh& mesh = scene.meshes[inst.mesh];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      Status s = checkPrimitive(scene, mesh.primitives[p], inst.mesh, p, true);
      if (!s.ok()) return s;
    }
  }
  return {};
}

Status prepareFrame(const Scene& scene, const Camera& camera, const RenderOptions& options,
                    const FramebufferView& fb, Frame* frame, std::vector<Draw>* draws, bool check_indices) {
  if (!fb.color) return Status::failure("framebuffer: color pointer is null");
  if (fb.width < 1 || fb.height < 1 || fb.width > 16384 || fb.height > 16384)
    return Status::failure("framebuffer: size " + std::to_string(fb.width) + "x" +
                           std::to_string(fb.height) + " is outside 1..16384");
  if (fb.row_stride < size_t(fb.width) * 4)
    return Status::failure("framebuffer: row_stride " + std::to_string(fb.row_stride) +
                           " is less than 4 * width");
  if (fb.depth && fb.depth_row_stride < size_t(fb.width) * 4)
    return Status::failure("framebuffer: depth_row_stride is less than 4 * width");
  if (camera.use_matrices) {
    const float* m = &camera.view[0][0];
    const float* p = &camera.projection[0][0];
    for (int i = 0; i < 16; ++i)
      if (!std::isfinite(m[i]) || !std::isfinite(p[i]))
        return Status::failure("camera: view or projection matrix is not finite");
  } else {
    const glm::vec3 forward = camera.target - camera.eye;
    if (!(camera.znear > 0.0f) || !(camera.zfar > camera.znear) || !std::isfinite(camera.zfar))
      return Status::failure("camera: need 0 < znear < zfar (finite)");
    if (!(camera.fovy_degrees > 0.0f && camera.fovy_degrees < 180.0f))
      return Status::failure("camera: fovy must be in (0, 180) degrees");
    if (!(glm::length(forward) > 0.0f) || !(glm::length(glm::cross(forward, camera.up)) > 0.0f))
      return Status::failure("camera: eye equals target, or up is parallel to the view direction");
  }
  for (const Light& l : scene.lights)
    if (l.type == LightType::kDirectional && !(glm::length(l.direction) > 0.0f))
      return Status::failure("light: a directional light has a zero direction");
  for (size_t t = 0; t < scene.textures.size(); ++t) {
    const Texture& tex = scene.textures[t];
    if (tex.levels.empty())
      return Status::failure("texture " + std::to_string(t) + " has no image (use makeTexture)");
    if (tex.depth > 1 && (tex.levels.size() != 1 || tex.slice_height < 1 ||
                          size_t(tex.levels[0].height) != size_t(tex.depth) * size_t((tex.slice_height + 3) & ~3)))
      return Status::failure("texture " + std::to_string(t) + " is not a volume's layout (use makeVolumeTexture)");
  }
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    for (const TextureRef* ref : {&mat.base_color_texture, &mat.normal_texture, &mat.shininess_texture}) {
      const char* what = ref == &mat.normal_texture      ? "normal texture "
                         : ref == &mat.shininess_texture ? "shininess texture "
                                                         : "texture ";
      if (ref->texture < -1 || ref->texture >= int(scene.textures.size()))
        return Status::failure("material " + std::to_string(m) + ": " + what + std::to_string(ref->texture) +
                               " does not exist");
      if (ref->texcoord < 0 || ref->texcoord > 1)
        return Status::failure("material " + std::to_string(m) + ": " + what + "texcoord must be 0 or 1");
    }
    if (!std::isfinite(mat.normal_scale))
      return Status::failure("material " + std::to_string(m) + ": normal_scale is not finite");
    if (mat.normal_texture.projected || mat.shininess_texture.projected)
      return Status::failure("material " + std::to_string(m) + ": only the base colour texture can be projected");
    if (mat.shininess_channel < 0 || mat.shininess_channel > 3)
      return Status::failure("material " + std::to_string(m) + ": shininess_channel must be 0..3 (RGBA)");
    if (!std::isfinite(mat.shininess_bias) || !std::isfinite(mat.shininess_scale))
      return Status::failure("material " + std::to_string(m) + ": shininess_bias or shininess_scale is not finite");
    auto volume = [&](const TextureRef& r) { return r.texture >= 0 && scene.textures[size_t(r.texture)].depth > 1; };
    if (volume(mat.normal_texture) || volume(mat.shininess_texture))
      return Status::failure("material " + std::to_string(m) + ": only the base colour texture can be a volume");
    if (volume(mat.base_color_texture) && mat.base_color_texture.projected)
      return Status::failure("material " + std::to_string(m) +
                             ": a volume texture is read at projector * position undivided; projected must be false");
  }

  // Reuse the previous frame's tables (steady rendering allocates nothing).
  Frame& f = *frame;
  std::vector<simd::ShadeLight> lights = std::move(f.lights);
  std::vector<std::vector<simd::TexLevel>> tex_levels = std::move(f.tex_levels);
  f = Frame{};
  f.lights = std::move(lights);
  f.lights.clear();
  f.tex_levels = std::move(tex_levels);
  f.tex_levels.resize(scene.textures.size());
  f.tex_depth.resize(scene.textures.size());
  f.width = fb.width;
  f.height = fb.height;
  if (camera.use_matrices) {
    f.view_proj = camera.projection * camera.view;
    f.eye = glm::vec3(glm::inverse(camera.view)[3]);
  } else {
    const float aspect = float(fb.width) / float(fb.height);
    f.view_proj = glm::perspective(glm::radians(camera.fovy_degrees), aspect, camera.znear,
                                   camera.zfar) *
                  glm::lookAt(camera.eye, camera.target, camera.up);
    f.eye = camera.eye;
  }
  f.shading = options.shading;
  f.srgb = options.srgb;
  for (int c = 0; c < 3; ++c) f.ambient_ka[c] = scene.ambient[c] * options.phong.ka;
  for (const Light& l : scene.lights) {
    simd::ShadeLight s{};
    s.directional = l.type == LightType::kDirectional;
    toArray(l.position, s.position);
    toArray(s.directional ? glm::normalize(l.direction) : l.direction, s.direction);
    toArray(l.color, s.color);
    toArray(l.attenuation, s.attenuation);
    f.lights.push_back(s);
  }
  f.lighting.lights = f.lights.data();
  f.lighting.light_count = int32_t(f.lights.size());
  toArray(f.eye, f.lighting.eye);
  f.lighting.kd = options.phong.kd;
  f.lighting.ks = options.phong.ks;
  f.lighting.shininess = options.phong.shininess;
  // Guard band: screen x within W/2 +- 16384 pixels, so 16.8 coordinates stay below 2^23
  // and edge functions below 2^48.
  f.guard_x = 32768.0f / float(fb.width);
  f.guard_y = 32768.0f / float(fb.height);
  for (size_t t = 0; t < scene.textures.size(); ++t) {
    std::vector<simd::TexLevel>& levels = f.tex_levels[t];
    levels.clear();
    const Texture& tex = scene.textures[t];
    f.tex_depth[t] = tex.depth;
    if (tex.depth > 1)  // a volume: its slices' size (simd::TextureView)
      levels.push_back({tex.levels[0].rgba.data(), tex.levels[0].width, tex.slice_height});
    else
      for (const MipLevel& l : tex.levels) levels.push_back({l.rgba.data(), l.width, l.height});
  }

  draws->clear();
  std::vector<Draw> blended;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    if (inst.mesh < 0 || inst.mesh >= int(scene.meshes.size()))
      return Status::failure("instance " + std::to_string(i) + ": mesh " +
                             std::to_string(inst.mesh) + " does not exist");
    const Mesh& mesh = scene.meshes[inst.mesh];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& prim = mesh.primitives[p];
      Status s = checkPrimitive(scene, prim, inst.mesh, p, check_indices);
      if (!s.ok()) return s;
      if (prim.indices.empty()) continue;
      Draw d;
      d.prim = &prim;
      d.material = prim.material >= 0 ? &scene.materials[prim.material] : &kDefaultMaterial;
      d.world = inst.world;
      d.normal_matrix = glm::transpose(glm::inverse(glm::mat3(inst.world)));
      d.mirrored = glm::determinant(glm::mat3(inst.world)) < 0.0f;
      d.cull_back = options.cull == CullMode::kBack ||
                    (options.cull == CullMode::kAuto && !d.material->double_sided);
      d.flip_back_normals = d.material->double_sided;
      d.has_color = !prim.colors.empty();
      const TextureRef& ref = d.material->base_color_texture;
      d.texcoord = ref.texcoord;
      const bool has_uv = !(ref.texcoord == 0 ? prim.uv0 : prim.uv1).empty();
      const bool volume = ref.texture >= 0 && scene.textures[size_t(ref.texture)].depth > 1;
      if (ref.texture >= 0 && (has_uv || ref.projected || volume)) {
        d.texture = ref.texture;
        d.sampler = samplerFor(ref.sampler, options);
        d.projected = ref.projected || volume;
        d.volume = volume;
        d.projector = ref.projector;
      }
      const TextureRef& normal = d.material->normal_texture;
      if (options.normal_maps && options.shading == Shading::kPhong && normal.texture >= 0 &&
          !prim.tangents.empty() && !(normal.texcoord == 0 ? prim.uv0 : prim.uv1).empty()) {
        d.normal_texture = normal.texture;
        d.normal_texcoord = normal.texcoord;
        d.normal_sampler = samplerFor(normal.sampler, options);
      }
      const TextureRef& shininess = d.material->shininess_texture;
      if (options.shading == Shading::kPhong && shininess.texture >= 0 &&
          !(shininess.texcoord == 0 ? prim.uv0 : prim.uv1).empty()) {
        d.shininess_texture = shininess.texture;
        d.shininess_texcoord = shininess.texcoord;
        d.shininess_sampler = samplerFor(shininess.sampler, options);
      }
      (d.material->alpha_mode == AlphaMode::kBlend ? blended : *draws).push_back(d);
    }
  }
  draws->insert(draws->end(), blended.begin(), blended.end());
  return Status::success();
}

namespace {

// The view of scene texture `texture`, its RGB decoded by rgb_lut (alpha is always linear).
simd::TextureView viewOf(const Frame& frame, int texture, const uint32_t* rgb_lut, const simd::SamplerState& sampler) {
  const std::vector<simd::TexLevel>& levels = frame.tex_levels[size_t(texture)];
  simd::TextureView v;
  v.levels = levels.data();
  v.level_count = int32_t(levels.size());
  v.rgb_lut = rgb_lut;
  v.alpha_lut = simd::linearDecodeTable();
  v.sampler = sampler;
  return v;
}

}  // namespace

DrawViews::DrawViews(const Frame& frame, const Scene& scene, const Draw& draw) {
  const uint32_t* linear = simd::linearDecodeTable();
  if (draw.texture >= 0) {
    const bool srgb = scene.textures[draw.texture].srgb && frame.srgb;
    base = viewOf(frame, draw.texture, srgb ? simd::srgbDecodeTable() : linear, draw.sampler);
    base.depth = frame.tex_depth[size_t(draw.texture)];
    base.slice_texels = int32_t(simd::paddedTexels(base.levels[0].width, base.levels[0].height));
  }
  if (draw.normal_texture >= 0) normal = viewOf(frame, draw.normal_texture, linear, draw.normal_sampler);
  if (draw.shininess_texture >= 0) shininess = viewOf(frame, draw.shininess_texture, linear, draw.shininess_sampler);
}

simd::DrawParams drawParams(const Frame& frame, const Draw& draw, const DrawViews& views) {
  simd::DrawParams p;
  p.shading = frame.shading == Shading::kFlat ? simd::ShadingMode::kFlat
              : frame.shading == Shading::kGouraud ? simd::ShadingMode::kGouraud
                                                   : simd::ShadingMode::kPhong;
  const Material& m = *draw.material;
  p.alpha_mode = m.alpha_mode == AlphaMode::kMask ? simd::AlphaMode::kMask
                 : m.alpha_mode == AlphaMode::kBlend ? simd::AlphaMode::kBlend
                                                     : simd::AlphaMode::kOpaque;
  p.alpha_cutoff = m.alpha_cutoff;
  p.has_color = draw.has_color;
  p.flip_back_normals = draw.flip_back_normals;
  p.srgb = frame.srgb;
  for (int c = 0; c < 4; ++c) p.base_color[c] = m.base_color[c];
  for (int c = 0; c < 3; ++c) p.ambient_ka[c] = frame.ambient_ka[c];
  p.lighting = &frame.lighting;
  p.texture = draw.texture >= 0 ? &views.base : nullptr;
  p.uv_varying = draw.projected ? projectedSlot(frame) : draw.texcoord == 0 ? kUv0 : kUv1;
  p.uv_projected = draw.projected && !draw.volume;
  p.volume = draw.volume;
  p.normal_texture = draw.normal_texture >= 0 ? &views.normal : nullptr;
  p.normal_uv_varying = draw.normal_texcoord == 0 ? kUv0 : kUv1;
  p.normal_scale = m.normal_scale;
  p.shininess_texture = draw.shininess_texture >= 0 ? &views.shininess : nullptr;
  p.shininess_uv_varying = draw.shininess_texcoord == 0 ? kUv0 : kUv1;
  p.shininess_channel = m.shininess_channel;
  p.shininess_bias = m.shininess_bias;
  p.shininess_scale = m.shininess_scale;
  return p;
}

namespace {

// The vertex kernel writes ClipVertex records word by word (simd/vertex.h).
static_assert(sizeof(ClipVertex) == simd::kRecordWords * 4 && alignof(ClipVertex) == 4);
static_assert(offsetof(ClipVertex, pos) == simd::kRecordPos * 4);
static_assert(offsetof(ClipVertex, v) == simd::kRecordVaryings * 4);
static_assert(offsetof(ClipVertex, sx) == simd::kRecordSx * 4);
static_assert(offsetof(ClipVertex, sy) == simd::kRecordSy * 4);
static_assert(offsetof(ClipVertex, z) == simd::kRecordZ * 4);
static_assert(offsetof(ClipVertex, q) == simd::kRecordQ * 4);
static_assert(offsetof(ClipVertex, outcode) == simd::kRecordOutcode * 4);
static_assert(kNonFinite == simd::kOutcodeNonFinite);
static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::vec2) == 8 && sizeof(glm::vec4) == 16);

// Gouraud: both sides' D and S from the normal and world position already in cv.
void gouraudLight(const Frame& frame, const Draw& draw, ClipVertex* cv) {
  float n_unit[3] = {cv->v[kNormal], cv->v[kNormal + 1], cv->v[kNormal + 2]};
  simd::normalize3(n_unit);
  simd::phongLight(frame.lighting, &cv->v[kWorldPos], n_unit, &cv->v[kGouraudFront],
                   &cv->v[kGouraudFront + 3]);
  if (draw.flip_back_normals) {
    const float flipped[3] = {-n_unit[0], -n_unit[1], -n_unit[2]};
    simd::phongLight(frame.lighting, &cv->v[kWorldPos], flipped, &cv->v[kGouraudBack],
                     &cv->v[kGouraudBack + 3]);
  }
}

// Normal-mapped draws: vertex i's world tangent (the world 3x3 times the tangent, as
// positions turn) and its handedness, negated when the world matrix mirrors (the bitangent
// cross(n, t) turns the other way there).
void tangentVaryings(const Draw& draw, size_t i, ClipVertex* cv) {
  const glm::vec4& t = draw.prim->tangents[i];
  toArray(glm::mat3(draw.world) * glm::vec3(t), &cv->v[kTangent]);
  cv->v[kTangent + 3] = draw.mirrored ? -t.w : t.w;
}

// Projected draws: (s, t, q) = projector * (world position, 1) at projectedSlot() (a volume's
// (s, t, r)), once the slot's own varyings (the normal, in flat and Gouraud shading) are used.
void projectedVaryings(const Frame& frame, const Draw& draw, ClipVertex* cv) {
  const glm::vec4 p = draw.projector * glm::vec4(cv->v[kWorldPos], cv->v[kWorldPos + 1], cv->v[kWorldPos + 2], 1.0f);
  float* out = &cv->v[projectedSlot(frame)];
  out[0] = p.x;
  out[1] = p.y;
  out[2] = draw.volume ? p.z : p.w;
}

// The vertex kernel's uniforms and input streams of a draw, from vertex `first` on.
void kernelInputs(const Frame& frame, const Draw& draw, size_t first, simd::VertexUniforms* u,
                  simd::VertexStreams* in) {
  const Primitive& p = *draw.prim;
  std::memcpy(u->world, &draw.world[0][0], sizeof(u->world));
  std::memcpy(u->view_proj, &frame.view_proj[0][0], sizeof(u->view_proj));
  std::memcpy(u->normal_matrix, &draw.normal_matrix[0][0], sizeof(u->normal_matrix));
  u->guard_x = frame.guard_x;
  u->guard_y = frame.guard_y;
  u->width = frame.width;
  u->height = frame.height;
  auto stream = [first](const auto& v) -> const float* { return v.empty() ? nullptr : &v[first][0]; };
  in->positions = stream(p.positions);
  in->normals = stream(p.normals);
  in->uv0 = stream(p.uv0);
  in->uv1 = stream(p.uv1);
  in->colors = draw.has_color ? stream(p.colors) : nullptr;
}

void transformVerticesFast(const Frame& frame, const Draw& draw, size_t first, size_t last,
                           ClipVertex* out, const simd::Kernels& kernels) {
  simd::VertexUniforms u;
  simd::VertexStreams in;
  kernelInputs(frame, draw, first, &u, &in);
  kernels.transform_vertices(u, in, last - first, {reinterpret_cast<float*>(out), simd::kRecordWords});
  if (frame.shading == Shading::kGouraud)
    for (size_t i = 0; i < last - first; ++i) gouraudLight(frame, draw, &out[i]);
  if (draw.normal_texture >= 0)
    for (size_t i = first; i < last; ++i) tangentVaryings(draw, i, &out[i - first]);
  if (draw.projected)
    for (size_t i = 0; i < last - first; ++i) projectedVaryings(frame, draw, &out[i]);
}

}  // namespace

void transformVertices(const Frame& frame, const Draw& draw, size_t first, size_t last,
                       ClipVertex* out, const simd::Kernels* kernels) {
  if (kernels) {
    if (first < last) transformVerticesFast(frame, draw, first, last, out, *kernels);
    return;
  }
  const Primitive& p = *draw.prim;
  const bool gouraud = frame.shading == Shading::kGouraud;
  for (size_t i = first; i < last; ++i) {
    ClipVertex& cv = out[i - first];
    const glm::vec4 world = draw.world * glm::vec4(p.positions[i], 1.0f);
    const glm::vec4 clip = frame.view_proj * world;
    for (int k = 0; k < 4; ++k) cv.pos[k] = clip[k];
    cv.outcode = clipOutcode(frame, cv);
    projectVertex(frame, &cv);  // meaningless outside the clip volume, where clipping redoes it
    for (int k = 0; k < kVaryingCount; ++k) cv.v[k] = 0.0f;
    toArray(glm::vec3(world), &cv.v[kWorldPos]);
    const glm::vec3 normal = p.normals.empty() ? glm::vec3(0.0f) : draw.normal_matrix * p.normals[i];
    toArray(normal, &cv.v[kNormal]);
    if (!p.uv0.empty()) { cv.v[kUv0] = p.uv0[i].x; cv.v[kUv0 + 1] = p.uv0[i].y; }
    if (!p.uv1.empty()) { cv.v[kUv1] = p.uv1[i].x; cv.v[kUv1 + 1] = p.uv1[i].y; }
    if (draw.has_color)
      for (int k = 0; k < 4; ++k) cv.v[kColor + k] = p.colors[i][k];
    if (draw.normal_texture >= 0) tangentVaryings(draw, i, &cv);
    if (gouraud) {
      float n_unit[3] = {normal.x, normal.y, normal.z};
      simd::normalize3(n_unit);
      simd::phongLight(frame.lighting, &cv.v[kWorldPos], n_unit, &cv.v[kGouraudFront],
                       &cv.v[kGouraudFront + 3]);
      if (draw.flip_back_normals) {
        const float flipped[3] = {-n_unit[0], -n_unit[1], -n_unit[2]};
        simd::phongLight(frame.lighting, &cv.v[kWorldPos], flipped, &cv.v[kGouraudBack],
                         &cv.v[kGouraudBack + 3]);
      }
    }
    if (draw.projected) projectedVaryings(frame, draw, &cv);
  }
}

void transformToRecords(const Frame& frame, const Draw& draw, size_t first, size_t last,
                        const VaryingList& list, float* records, uint32_t* screen,
                        const simd::Kernels& kernels) {
  if (first == last) return;
  simd::VertexUniforms u;
  simd::VertexStreams in;
  kernelInputs(frame, draw, first, &u, &in);
  simd::VertexRecords out;
  out.setup = records;
  out.screen = screen;
  assert(list.count <= simd::kMaxSetupSlots && "setupFromRecords() allows these");
  out.slot_count = list.count;
  for (uint32_t k = 0; k < list.count; ++k) out.slots[k] = list.slots[k];
  kernels.transform_vertices(u, in, last - first, out);
}

void faceLighting(const Frame& frame, const Draw& draw, const ClipVertex* const tri[3],
                  bool back_facing, float d[3], float s[3]) {
  const float* p0 = &tri[0]->v[kWorldPos];
  const float* p1 = &tri[1]->v[kWorldPos];
  const float* p2 = &tri[2]->v[kWorldPos];
  const float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  // The normal on the glTF front side (counter-clockwise in the mesh's own space).
  const float sign = (draw.mirrored ? -1.0f : 1.0f) * (back_facing && draw.flip_back_normals ? -1.0f : 1.0f);
  float n[3] = {(e1[1] * e2[2] - e1[2] * e2[1]) * sign, (e1[2] * e2[0] - e1[0] * e2[2]) * sign,
                (e1[0] * e2[1] - e1[1] * e2[0]) * sign};
  simd::normalize3(n);
  const float third = 1.0f / 3.0f;
  const float centroid[3] = {((p0[0] + p1[0]) + p2[0]) * third, ((p0[1] + p1[1]) + p2[1]) * third,
                             ((p0[2] + p1[2]) + p2[2]) * third};
  simd::phongLight(frame.lighting, centroid, n, d, s);
}

}  // namespace tessera::pipeline
