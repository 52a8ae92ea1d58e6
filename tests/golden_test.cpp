// Golden frames: small scenes rendered by the reference renderer, identified by the FNV-1a 64
// hashes of their colour bytes and depth floats. Any change to a pixel or a depth value of any
// of them fails here, so changes to the output are always deliberate.
//
// Regenerate (after checking the new images are right):
//   TESSERA_PRINT_GOLDEN=1 ./golden_test         prints every table line with current hashes
//   TESSERA_GOLDEN_PNG_DIR=/tmp ./golden_test    also writes <name>.png for inspection
// then paste the printed lines over kGolden below.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/render.h"
#include "tessera/scene.h"

namespace tessera {
namespace {

enum class Kind : uint8_t {
  kDemo,        // makeDemoScene with its own camera
  kPeerSphere,  // makePeerSphere(param), frameScene camera, a light at the eye: llvmpipe defaults
  kPeerGrid,    // makePeerGrid(param)
  kWrapQuad,    // a tilted textured quad, uv in [-1.5, 2.5], wrap modes from param
  kAlpha,       // opaque, masked and blended layers with vertex colours
};

struct Golden {
  const char* name;
  Kind kind;
  int param;
  int width, height;
  Shading shading;
  bool srgb;
  FilterOverride filter;
  uint64_t color_hash;
  uint64_t depth_hash;
};

constexpr Shading kF = Shading::kFlat, kG = Shading::kGouraud, kP = Shading::kPhong;
constexpr FilterOverride kFile = FilterOverride::kFile, kNear = FilterOverride::kNearest,
                         kBil = FilterOverride::kBilinear, kTri = FilterOverride::kTrilinear;

// Wrap-quad params: wrap_s + 3 * wrap_t, with 0 = repeat, 1 = clamp, 2 = mirrored repeat.
// (peer_grid8 at 160x90 happens to sample every texel >= 0.5 texel from a checker edge, so
// its nearest and bilinear frames are identical; at other sizes they differ.)
const Golden kGolden[] = {
    {"demo_flat_srgb", Kind::kDemo, 0, 320, 180, kF, true, kFile, 0x840680385656536full, 0x6daa9c764409c816ull},
    {"demo_flat_linear", Kind::kDemo, 0, 320, 180, kF, false, kFile, 0xc85c3bfeab6070b3ull, 0x6daa9c764409c816ull},
    {"demo_gouraud_srgb", Kind::kDemo, 0, 320, 180, kG, true, kFile, 0x45dcd297f041a1e1ull, 0x6daa9c764409c816ull},
    {"demo_gouraud_linear", Kind::kDemo, 0, 320, 180, kG, false, kFile, 0x7eceb397f347631bull, 0x6daa9c764409c816ull},
    {"demo_phong_srgb", Kind::kDemo, 0, 320, 180, kP, true, kFile, 0xdaf2ffd5013c3396ull, 0x6daa9c764409c816ull},
    {"demo_phong_linear", Kind::kDemo, 0, 320, 180, kP, false, kFile, 0xc7b55a6209b712fbull, 0x6daa9c764409c816ull},
    {"peer_sphere16_file", Kind::kPeerSphere, 16, 160, 90, kP, true, kFile, 0x28570c84f1d138aaull, 0x2fd5efa43a2dd7bdull},
    {"peer_sphere16_nearest", Kind::kPeerSphere, 16, 160, 90, kP, true, kNear, 0x8685114e2285794dull, 0x2fd5efa43a2dd7bdull},
    {"peer_sphere16_bilinear", Kind::kPeerSphere, 16, 160, 90, kP, true, kBil, 0x42e5eecf2d3a9a53ull, 0x2fd5efa43a2dd7bdull},
    {"peer_sphere16_trilinear", Kind::kPeerSphere, 16, 160, 90, kP, true, kTri, 0x28570c84f1d138aaull, 0x2fd5efa43a2dd7bdull},
    {"peer_grid8_file", Kind::kPeerGrid, 8, 160, 90, kP, true, kFile, 0xf141cd2035a47a78ull, 0x3a1fedbd70e4b885ull},
    {"peer_grid8_nearest", Kind::kPeerGrid, 8, 160, 90, kP, true, kNear, 0x0f6efe6041054219ull, 0x3a1fedbd70e4b885ull},
    {"peer_grid8_bilinear", Kind::kPeerGrid, 8, 160, 90, kP, true, kBil, 0x0f6efe6041054219ull, 0x3a1fedbd70e4b885ull},
    {"peer_grid8_trilinear", Kind::kPeerGrid, 8, 160, 90, kP, true, kTri, 0xf141cd2035a47a78ull, 0x3a1fedbd70e4b885ull},
    {"peer_grid8_gouraud_linear", Kind::kPeerGrid, 8, 160, 90, kG, false, kTri, 0x27b21e8cf6ad2feaull, 0x3a1fedbd70e4b885ull},
    {"wrap_repeat", Kind::kWrapQuad, 0, 160, 120, kP, true, kFile, 0x454554794bb9245bull, 0x8396b28843964c93ull},
    {"wrap_clamp", Kind::kWrapQuad, 4, 160, 120, kP, true, kFile, 0x9784e99b9abff1a3ull, 0x8396b28843964c93ull},
    {"wrap_mirror", Kind::kWrapQuad, 8, 160, 120, kP, true, kFile, 0x1c2b6833590cd1beull, 0x8396b28843964c93ull},
    {"wrap_repeat_mirror", Kind::kWrapQuad, 6, 160, 120, kP, true, kFile, 0xbad61bfcd0561dbbull, 0x8396b28843964c93ull},
    {"wrap_mirror_nearest", Kind::kWrapQuad, 8, 160, 120, kP, true, kNear, 0xedf5b22154a800f8ull, 0x8396b28843964c93ull},
    {"alpha_layers", Kind::kAlpha, 0, 128, 96, kP, true, kFile, 0x6fe828a0f66b3edaull, 0xb2daa94b27eb2e44ull},
    {"alpha_layers_flat_linear", Kind::kAlpha, 0, 128, 96, kF, false, kFile, 0xc6e427783a6ea5ddull, 0xb2daa94b27eb2e44ull},
};

// Test names and failure messages show the scene's name, not the struct's bytes.
void PrintTo(const Golden& g, std::ostream* os) { *os << g.name; }

uint64_t fnv1a(const void* data, size_t size, uint64_t h = 0xcbf29ce484222325ull) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

Texture wrapTexture() {
  // 8x8 texels, every one distinct, so each wrap mode gives its own image.
  std::vector<uint8_t> px(8 * 8 * 4);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      uint8_t* t = &px[(y * 8 + x) * 4];
      t[0] = uint8_t(32 * x + 16);
      t[1] = uint8_t(32 * y + 16);
      t[2] = uint8_t(255 - 16 * (x + y));
      t[3] = 255;
    }
  Texture t;
  makeTexture(px.data(), 8, 8, true, true, "wrap", &t);
  return t;
}

std::vector<Light> twoLights() {
  Light p;
  p.position = {-1.5f, 3.0f, 2.0f};
  p.color = {1.0f, 0.9f, 0.8f};
  p.attenuation = {1.0f, 0.05f, 0.02f};
  Light d;
  d.type = LightType::kDirectional;
  d.direction = {0.5f, 1.0f, 0.3f};
  d.color = {0.3f, 0.35f, 0.45f};
  return {p, d};
}

Primitive quadXZ(float x0, float x1, float z0, float z1, float y, glm::vec2 uv0, glm::vec2 uv1) {
  Primitive p;
  p.positions = {{x0, y, z1}, {x1, y, z1}, {x1, y, z0}, {x0, y, z0}};
  p.normals.assign(4, glm::vec3(0, 1, 0));
  p.uv0 = {{uv0.x, uv0.y}, {uv1.x, uv0.y}, {uv1.x, uv1.y}, {uv0.x, uv1.y}};
  p.indices = {0, 1, 2, 0, 2, 3};
  return p;
}

Scene wrapQuadScene(int param, Camera* cam) {
  static const Wrap wraps[3] = {Wrap::kRepeat, Wrap::kClampToEdge, Wrap::kMirroredRepeat};
  Scene s;
  s.textures.push_back(wrapTexture());
  Material m;
  m.base_color_texture.texture = 0;
  m.base_color_texture.sampler.wrap_s = wraps[param % 3];
  m.base_color_texture.sampler.wrap_t = wraps[param / 3];
  s.materials.push_back(m);
  Primitive p = quadXZ(-1.5f, 1.5f, -3.0f, 1.0f, 0.0f, {-1.5f, -1.5f}, {2.5f, 2.5f});
  p.material = 0;
  s.meshes.push_back({"quad", {p}});
  s.instances.push_back({0, glm::mat4(1.0f)});
  s.lights = twoLights();
  s.ambient = glm::vec3(0.8f);
  cam->eye = {0.3f, 1.3f, 2.4f};
  cam->target = {0.0f, 0.0f, -0.7f};
  cam->fovy_degrees = 50.0f;
  cam->znear = 0.1f;
  cam->zfar = 20.0f;
  return s;
}

Scene alphaScene(Camera* cam) {
  Scene s;
  // Texture alpha: a 4x4 checker of 0 / 255 (mask), colour constant.
  std::vector<uint8_t> px(4 * 4 * 4);
  for (int i = 0; i < 16; ++i) {
    px[i * 4] = 250;
    px[i * 4 + 1] = 200;
    px[i * 4 + 2] = 80;
    px[i * 4 + 3] = ((i % 4) + (i / 4)) % 2 ? 255 : 0;
  }
  Texture t;
  makeTexture(px.data(), 4, 4, true, true, "mask", &t);
  s.textures.push_back(t);
  Material ground;  // opaque, vertex-coloured
  Material mask;
  mask.alpha_mode = AlphaMode::kMask;
  mask.alpha_cutoff = 0.5f;
  mask.base_color_texture.texture = 0;
  mask.base_color_texture.sampler.mag_linear = false;
  mask.double_sided = true;
  Material glass_a, glass_b;
  glass_a.alpha_mode = glass_b.alpha_mode = AlphaMode::kBlend;
  glass_a.base_color = {0.2f, 0.5f, 1.0f, 0.5f};
  glass_b.base_color = {1.0f, 0.3f, 0.2f, 0.35f};
  glass_a.double_sided = glass_b.double_sided = true;
  s.materials = {ground, mask, glass_a, glass_b};
  Mesh mesh;
  Primitive g = quadXZ(-2, 2, -3, 1, 0, {0, 0}, {1, 1});
  g.colors = {{1, 0.2f, 0.2f, 1}, {0.2f, 1, 0.2f, 1}, {0.2f, 0.2f, 1, 1}, {1, 1, 0.2f, 1}};
  g.material = 0;
  // Blended layers first in submission order: the renderer must still draw them last.
  Primitive a = quadXZ(-1.2f, 0.6f, -1.5f, 0.3f, 0.6f, {0, 0}, {1, 1});
  a.material = 2;
  Primitive b = quadXZ(-0.4f, 1.4f, -2.0f, -0.2f, 0.9f, {0, 0}, {1, 1});
  b.material = 3;
  Primitive k = quadXZ(-1.6f, 1.6f, -2.6f, -0.4f, 0.3f, {0, 0}, {2, 2});
  k.material = 1;
  mesh.primitives = {a, b, g, k};
  s.meshes.push_back(mesh);
  s.instances.push_back({0, glm::mat4(1.0f)});
  s.lights = twoLights();
  s.ambient = glm::vec3(0.7f);
  cam->eye = {0.5f, 2.5f, 2.5f};
  cam->target = {0.0f, 0.2f, -1.0f};
  cam->fovy_degrees = 55.0f;
  cam->znear = 0.1f;
  cam->zfar = 20.0f;
  return s;
}

struct Rendered {
  std::vector<uint8_t> color;
  std::vector<float> depth;
  uint64_t color_hash = 0, depth_hash = 0;
  Status status;
};

Rendered renderGolden(const Golden& g) {
  Scene scene;
  Camera cam;
  RenderOptions o;
  o.shading = g.shading;
  o.srgb = g.srgb;
  o.filter = g.filter;
  switch (g.kind) {
    case Kind::kDemo:
      scene = makeDemoScene(&cam);
      break;
    case Kind::kPeerSphere:
      scene = makePeerSphere(g.param, g.srgb);
      cam = frameScene(scene);
      o.force_repeat_trilinear = true;
      break;
    case Kind::kPeerGrid:
      scene = makePeerGrid(g.param, g.srgb);
      cam = frameScene(scene);
      o.force_repeat_trilinear = true;
      break;
    case Kind::kWrapQuad:
      scene = wrapQuadScene(g.param, &cam);
      break;
    case Kind::kAlpha:
      scene = alphaScene(&cam);
      break;
  }
  if (g.kind == Kind::kPeerSphere || g.kind == Kind::kPeerGrid) {
    Light eye_light;  // the peer's default: white, at the eye, no attenuation
    eye_light.position = cam.eye;
    scene.lights.push_back(eye_light);
  }
  Rendered r;
  r.color.assign(size_t(g.width) * g.height * 4, 0);
  r.depth.assign(size_t(g.width) * g.height, 0.0f);
  FramebufferView fb;
  fb.color = r.color.data();
  fb.width = g.width;
  fb.height = g.height;
  fb.row_stride = size_t(g.width) * 4;
  fb.depth = r.depth.data();
  fb.depth_row_stride = size_t(g.width) * sizeof(float);
  r.status = render(scene, cam, o, fb);
  r.color_hash = fnv1a(r.color.data(), r.color.size());
  r.depth_hash = fnv1a(r.depth.data(), r.depth.size() * sizeof(float));
  if (const char* dir = std::getenv("TESSERA_GOLDEN_PNG_DIR"))
    writePng((std::string(dir) + "/" + g.name + ".png").c_str(), fb);
  return r;
}

const char* kindName(Kind k) {
  switch (k) {
    case Kind::kDemo: return "Kind::kDemo";
    case Kind::kPeerSphere: return "Kind::kPeerSphere";
    case Kind::kPeerGrid: return "Kind::kPeerGrid";
    case Kind::kWrapQuad: return "Kind::kWrapQuad";
    case Kind::kAlpha: return "Kind::kAlpha";
  }
  return "?";
}
const char* shadingName(Shading s) { return s == kF ? "kF" : s == kG ? "kG" : "kP"; }
const char* filterName(FilterOverride f) {
  return f == kFile ? "kFile" : f == kNear ? "kNear" : f == kBil ? "kBil" : "kTri";
}

class GoldenFrame : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenFrame, MatchesRecordedHashes) {
  const Golden& g = GetParam();
  const Rendered r = renderGolden(g);
  ASSERT_TRUE(r.status.ok()) << r.status.error;
  const char* print = std::getenv("TESSERA_PRINT_GOLDEN");
  if (print && std::strcmp(print, "0") != 0)
    std::printf("    {\"%s\", %s, %d, %d, %d, %s, %s, %s, 0x%016" PRIx64 "ull, 0x%016" PRIx64 "ull},\n",
                g.name, kindName(g.kind), g.param, g.width, g.height, shadingName(g.shading),
                g.srgb ? "true" : "false", filterName(g.filter), r.color_hash, r.depth_hash);
  // A frame that is all clear colour would make a useless golden.
  size_t lit = 0;
  for (size_t i = 0; i < r.color.size(); i += 4) lit += r.color[i] | r.color[i + 1] | r.color[i + 2];
  EXPECT_GT(lit, r.color.size() / 4 / 10) << "fewer than 10% of the pixels drawn";
  EXPECT_EQ(r.color_hash, g.color_hash) << g.name << ": colour changed (see the header to regenerate)";
  EXPECT_EQ(r.depth_hash, g.depth_hash) << g.name << ": depth changed (see the header to regenerate)";
}

// Rendering twice gives the same bytes (no hidden state between frames).
TEST(GoldenDeterminism, SameBytesTwice) {
  const Rendered a = renderGolden(kGolden[0]), b = renderGolden(kGolden[0]);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.depth, b.depth);
}

INSTANTIATE_TEST_SUITE_P(Scenes, GoldenFrame, ::testing::ValuesIn(kGolden),
                         [](const ::testing::TestParamInfo<Golden>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace tessera
