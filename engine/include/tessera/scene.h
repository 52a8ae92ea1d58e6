// tessera scene model: what a frame is made of, independent of any file format.
//
// Conventions: right-handed world space, y up, glTF units; counter-clockwise triangles (as
// seen from outside) are front faces; matrices are glm column-major; colours are linear RGB
// unless said otherwise. A Scene is plain data: fill it from glTF (gltf.h) or directly from
// your own arrays, then render it (render.h). Rendering only reads it, so one Scene may be
// rendered from several threads at once as long as nobody modifies it meanwhile.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/export.h"

namespace tessera {

// Outcome of a call that can fail on bad input: ok, or a message naming the cause.
struct Status {
  std::string error;  // empty when ok
  bool ok() const { return error.empty(); }
  static Status success() { return {}; }
  static Status failure(std::string message) { return {std::move(message)}; }
};

enum class Wrap : uint8_t { kRepeat, kClampToEdge, kMirroredRepeat };
enum class MipFilter : uint8_t { kNone, kNearest, kLinear };

// How a texture is read (glTF sampler semantics, which are GL's).
struct Sampler {
  Wrap wrap_s = Wrap::kRepeat;
  Wrap wrap_t = Wrap::kRepeat;
  bool mag_linear = true;           // magnification: bilinear (true) or nearest
  bool min_linear = true;           // minification within a mip level
  MipFilter mip = MipFilter::kLinear;  // between mip levels (kLinear + min_linear = trilinear)
  Wrap wrap_r = Wrap::kRepeat;      // volume textures' third axis
};

// An RGBA8 image with its mip chain. Level 0 is the image (row 0 = uv v 0, glTF's
// convention); level k+1 is the 2x2 box filter of level k (odd sizes: the last row/column is
// averaged in; sizes round down, down to 1x1). Build textures with makeTexture().
//
// A level's texels are stored in 4x4 blocks, not row by row (texture fetches then touch far
// fewer cache lines): reach texel (x, y) through texel(). The last block column and row are
// padded out with copies of the edge texels, so rgba holds ((width + 3) / 4 * 4) *
// ((height + 3) / 4 * 4) texels.
struct MipLevel {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // the blocked texels, 4 bytes each (R, G, B, A)
  // The 4 bytes of texel (x, y), 0 <= x < width, 0 <= y < height.
  TESSERA_API const uint8_t* texel(int x, int y) const;
  TESSERA_API uint8_t* texel(int x, int y);
};

struct Texture {
  std::string name;
  // True when the RGB bytes are sRGB-encoded colour (glTF base colour). Sampling decodes them
  // to linear light in sRGB colour mode; in linear mode (RenderOptions::srgb == false) bytes
  // are used as they are. Alpha is always linear.
  bool srgb = true;
  // True when the mip chain was averaged in linear light (sRGB textures in sRGB colour mode);
  // false when the bytes were averaged as they are (the GL rule for RGBA8 textures).
  bool mips_in_linear_light = true;
  std::vector<MipLevel> levels;
  // A volume (depth > 1, makeVolumeTexture): `depth` slices of levels[0].width x
  // slice_height texels, stacked in levels[0] (each slice's rows padded to a multiple of 4);
  // one level, no mip chain. Reach texel (x, y, z) through voxel().
  int depth = 1;
  int slice_height = 0;
  TESSERA_API const uint8_t* voxel(int x, int y, int z) const;
};

// Builds a Texture from width*height RGBA8 pixels (copied), with its whole mip chain.
// average_in_linear_light: average sRGB texels in linear light (ignored when !srgb).
// Returns an error for empty or oversized (> 32768) images or a short pixel array.
TESSERA_API Status makeTexture(const uint8_t* rgba, int width, int height, bool srgb,
                   bool average_in_linear_light, std::string name, Texture* out);

// Builds a volume texture from width*height*depth RGBA8 texels (copied: slice after slice,
// each row by row; slice z is r = (z + 0.5) / depth). A volume is sampled at (s, t, r) =
// the xyz of TextureRef::projector * (world position, 1) — a solid texture — nearest, or
// trilinear between its 8 nearest texels when the sampler's mag filter is linear; it has no
// mip chain. Errors: a side outside 1..2048, depth < 2 (use makeTexture), more than 2^28
// texels, a short pixel array.
TESSERA_API Status makeVolumeTexture(const uint8_t* rgba, int width, int height, int depth, bool srgb,
                                     std::string name, Texture* out);

struct TextureRef {
  int texture = -1;  // index into Scene::textures, -1 = none
  int texcoord = 0;  // 0 = uv0, 1 = uv1
  Sampler sampler;
  // Projective texturing (base colour textures): sampled at (s/q, t/q) instead of a uv set,
  // (s, t, r, q) = projector * (world position, 1), divided per pixel — a slide projector's
  // perspective is exact across a triangle. E.g. projector = bias * projection * view of the
  // projector, bias taking x, y in [-1, 1] to u in [0, 1] and v in [1, 0] (glTF's v is down).
  bool projected = false;
  glm::mat4 projector{1.0f};
};

enum class AlphaMode : uint8_t { kOpaque, kMask, kBlend };

struct Material {
  std::string name;
  glm::vec4 base_color{1.0f};  // linear RGBA factor
  TextureRef base_color_texture;
  // Tangent-space normal map (linear RGB; glTF's convention: +x along u, +y up the image).
  // Perturbs Phong shading's normal on primitives with tangents (generateTangents).
  TextureRef normal_texture;
  float normal_scale = 1.0f;    // scales the map's x and y
  // Shininess map (linear data): Phong shading's exponent per pixel,
  //   n = shininess * max(shininess_bias + shininess_scale * texel[shininess_channel], 0)
  // with `shininess` the frame's (PhongParams) and the channel 0..3 = RGBA in [0, 1]. A grey
  // exponent map: bias 0, scale 1. glTF's roughness (GltfLoadOptions::shininess_from_roughness):
  // the metallicRoughness texture's G, bias 1, scale -roughnessFactor.
  TextureRef shininess_texture;
  int shininess_channel = 0;
  float shininess_bias = 0.0f;
  float shininess_scale = 1.0f;
  bool double_sided = false;    // false: back faces are culled (CullMode::kAuto)
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;    // kMask: fragments with alpha < cutoff are discarded
};

// A triangle list. Every attribute array is either empty or has one entry per vertex.
struct Primitive {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;    // empty: generateNormals() fills them (gltf.h does)
  std::vector<glm::vec4> tangents;   // xyz + handedness w (normal maps; see generateTangents)
  std::vector<glm::vec2> uv0, uv1;
  std::vector<glm::vec4> colors;     // linear RGBA vertex colours
  std::vector<uint32_t> indices;     // 3 per triangle
  int material = -1;                 // index into Scene::materials, -1 = default material
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

// One placement of a mesh in the world (a glTF node with a mesh).
struct Instance {
  int mesh = -1;
  glm::mat4 world{1.0f};
};

enum class LightType : uint8_t { kPoint, kDirectional };

struct Light {
  LightType type = LightType::kPoint;
  glm::vec3 position{0.0f};            // kPoint: world position
  glm::vec3 direction{0.0f, 0.0f, 1.0f};  // kDirectional: towards the light (normalised at render)
  glm::vec3 color{1.0f};               // Ip, linear RGB (intensity folded in)
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};  // c1, c2, c3: f_att = min(1, 1/(c1 + c2 d + c3 d^2))
};

struct Camera {
  glm::vec3 eye{0.0f, 0.0f, 3.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_degrees = 45.0f;  // vertical field of view
  float znear = 0.03f;         // 0 < znear < zfar
  float zfar = 30.0f;
  // When true, `view` and `projection` (GL clip space) are used instead of the fields above,
  // which are then ignored; the eye used for lighting is inverse(view)'s translation.
  bool use_matrices = false;
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
};

struct Scene {
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::vector<Instance> instances;  // drawn in this order (submission order)
  std::vector<Light> lights;
  glm::vec3 ambient{1.0f};          // Ia
};

// World-space bounding box of every drawn vertex; false when the scene draws nothing.
TESSERA_API bool sceneBounds(const Scene& scene, glm::vec3* lo, glm::vec3* hi);

// The auto camera of the llvmpipe peer (shared/peer/README.md): bounding sphere of the drawn
// vertices fitted to the vertical fov, looking down -z from +z; near = dist/100, far = dist*10.
TESSERA_API Camera frameScene(const Scene& scene, float fovy_degrees = 45.0f);

// Vertex normals for a primitive that has none: per vertex, the normalised area-weighted sum
// of the incident face normals — but only of faces within crease_degrees of each other, so
// vertices on a hard edge are split (one copy per smooth group). 180 = fully smooth.
// Attributes of split vertices are copied. Degenerate faces contribute nothing.
TESSERA_API void generateNormals(Primitive& prim, float crease_degrees = 60.0f);

// Vertex tangents for normal mapping (Primitive::tangents, replaced) from the texture
// coordinates of set `texcoord` (0: uv0, 1: uv1) and the normals: per vertex, the direction
// in which u grows, orthogonal to the normal, and the handedness of the uv mapping (w = -1
// where it is mirrored). Lengyel's method, not glTF's MikkTSpace: the same frames on smooth,
// unmirrored uv charts. Returns false (tangents untouched) when the primitive lacks normals or
// that uv set. The glTF loader and addMesh / addPrimitive / setPrimitive call it for primitives
// whose material has a normal map and which have no tangents.
TESSERA_API bool generateTangents(Primitive& prim, int texcoord = 0);

// Generated texture coordinates: a position p, taken into the map's frame q = to_map * (p, 1),
// maps to (u, v) (glTF's convention: v grows down the image):
//   kPlanar       u = (q.x + 1) / 2,                v = (1 - q.y) / 2   (the square [-1, 1]^2)
//   kCylindrical  u = atan2(q.x, q.z) / 2pi + 1/2,  v = (1 - q.y) / 2   (around the y axis)
//   kSpherical    u as cylindrical,                 v = polar angle from +y / pi
// The angles are computed without libm (the same bytes on every machine). Around the
// cylinder and sphere the seam (u = 0 = 1, behind: -z) is kept out of the triangles: one
// across it has its small u raised by 1, so sample with REPEAT in u; a corner on the axis
// (a pole) takes the mean u of its triangle's other corners. Vertices whose triangles need
// different uv are copied (their other attributes with them), so indices may change.
// (Projective mapping is per pixel, not per vertex: TextureRef::projected.)
enum class UvMapping : uint8_t { kPlanar, kCylindrical, kSpherical };
// Writes uv set `texcoord` (0: uv0, 1: uv1; replaced) of prim.
TESSERA_API void generateUvs(Primitive& prim, UvMapping mapping, const glm::mat4& to_map, int texcoord = 0);
// A to_map that fits prim's bounding box: centred; planar: each half extent to 1;
// cylindrical: y's half extent to 1 and the larger of x's and z's to 1; spherical: the largest
// half extent to 1 (uniformly).
TESSERA_API glm::mat4 uvMapFitting(const Primitive& prim, UvMapping mapping);

// Built-in scenes (made in code, no files needed).
// The default demo: textured and untextured objects on a ground plane, two lights, hard and
// smooth edges — the course's local illumination pipeline at a glance. *camera (optional)
// receives the view it was composed for.
TESSERA_API Scene makeDemoScene(Camera* camera = nullptr);
// The llvmpipe peer's procedural scenes, vertex for vertex: UV sphere of N x N segments
// (N >= 3) and N x N quad grid (N >= 1), both with the 1024x512 checkerboard texture, whose
// mips are averaged in linear light when srgb_mips (match RenderOptions::srgb).
TESSERA_API Scene makePeerSphere(int n, bool srgb_mips = true);
TESSERA_API Scene makePeerGrid(int n, bool srgb_mips = true);

// Built-in solid textures (volumes of n^3 texels, n clamped to 2..256, sRGB colour; the
// same bytes on every machine): wood, rings of light and dark grain around the volume's y
// axis, and a 3D checkerboard of 8x8x8 cells.
enum class SolidPattern : uint8_t { kWood, kChecker };
TESSERA_API Texture makeSolidTexture(SolidPattern pattern, int n = 64);
// Gives every primitive of `scene` the volume texture `texture` (an index into
// scene.textures) as its base colour texture, read through the map that fits the scene's
// bounding box (sceneBounds) into [0, 1]^3 — a solid texture carved by the surfaces. Each
// material keeps its factor; primitives without one get a white material.
TESSERA_API void applySolidTexture(Scene& scene, int texture);

}  // namespace tessera
