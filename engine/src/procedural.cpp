// The llvmpipe peer's procedural scenes (shared/peer/README.md, "Procedural scenes"), built
// with the same expressions so that both renderers draw the same vertices; the built-in
// solid textures.
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/scene.h"

namespace tessera {
namespace {

// 1024 x 512 texels, 64-texel squares, (230,230,230) and (200,60,40) on odd squares.
Texture checkerTexture(bool srgb_mips) {
  const int w = 1024, h = 512;
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool odd = ((x / 64) + (y / 64)) & 1;
      uint8_t* p = &rgba[(size_t(y) * w + x) * 4];
      p[0] = odd ? 200 : 230;
      p[1] = odd ? 60 : 230;
      p[2] = odd ? 40 : 230;
      p[3] = 255;
    }
  Texture t;
  makeTexture(rgba.data(), w, h, /*srgb=*/true, srgb_mips, "checker", &t);
  return t;
}

Scene singlePrimitiveScene(Primitive prim, bool srgb_mips) {
  Scene s;
  s.textures.push_back(checkerTexture(srgb_mips));
  Material m;
  m.name = "checker";
  m.base_color_texture.texture = 0;
  s.materials.push_back(m);
  prim.material = 0;
  Mesh mesh;
  mesh.primitives.push_back(std::move(prim));
  s.meshes.push_back(std::move(mesh));
  s.instances.push_back({0, glm::mat4(1.0f)});
  return s;
}

}  // namespace

Scene makePeerSphere(int n, bool srgb_mips) {
  Primitive p;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i <= n; ++i) {
    const double th = pi * i / n;
    for (int j = 0; j <= n; ++j) {
      const double ph = 2.0 * pi * j / n;
      const glm::vec3 v(float(std::sin(th) * std::sin(ph)), float(std::cos(th)),
                        float(std::sin(th) * std::cos(ph)));
      p.positions.push_back(v);
      p.normals.push_back(v);
      p.uv0.push_back(glm::vec2(float(j) / n, float(i) / n));
    }
  }
  auto id = [n](int i, int j) { return uint32_t(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (i != 0) p.indices.insert(p.indices.end(), {a, b, d});  // no degenerate pole triangles
      if (i != n - 1) p.indices.insert(p.indices.end(), {d, b, c});
    }
  return singlePrimitiveScene(std::move(p), srgb_mips);
}

Scene makePeerGrid(int n, bool srgb_mips) {
  Primitive p;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      p.positions.push_back(glm::vec3(-1.0f + 2.0f * i / n, -1.0f + 2.0f * j / n, 0.0f));
      p.normals.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
      p.uv0.push_back(glm::vec2(float(i) / n, 2.0f * float(j) / n));
    }
  auto id = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      p.indices.insert(p.indices.end(), {a, b, c, a, c, d});
    }
  return singlePrimitiveScene(std::move(p), srgb_mips);
}

Texture makeSolidTexture(SolidPattern pattern, int n) {
  n = n < 2 ? 2 : n > 256 ? 256 : n;
  std::vector<uint8_t> texels(size_t(n) * n * n * 4);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        uint8_t* t = &texels[((size_t(z) * n + y) * n + x) * 4];
        float f;  // 0: light, 1: dark
        if (pattern == SolidPattern::kChecker) {
          f = float(((x >> 3) + (y >> 3) + (z >> 3)) & 1);
        } else {
          // Rings: distance from the axis (sqrt is correctly rounded: the same bytes
          // everywhere), eight rings across the volume, each light early wood darkening
          // slowly, then a dark band of late wood; a little grain from a hash of the texel.
          const float cx = (float(x) + 0.5f) / float(n) - 0.5f, cz = (float(z) + 0.5f) / float(n) - 0.5f;
          const float r = std::sqrt(cx * cx + cz * cz) * 16.0f + float(y) / float(n);
          const float ring = r - float(int(r));
          const uint32_t h = (uint32_t(x) * 73856093u) ^ (uint32_t(y) * 19349663u) ^ (uint32_t(z) * 83492791u);
          f = (ring < 0.7f ? ring * 0.3f : 1.0f - (ring - 0.7f) * 1.5f) * 0.9f + float(h % 64u) / 640.0f;
        }
        const uint8_t light[3] = {222, 172, 112}, dark[3] = {132, 82, 42};
        for (int c = 0; c < 3; ++c) t[c] = uint8_t(float(light[c]) + (float(dark[c]) - float(light[c])) * f + 0.5f);
        t[3] = 255;
      }
  Texture out;
  const Status s = makeVolumeTexture(texels.data(), n, n, n, /*srgb=*/true,
                                     pattern == SolidPattern::kWood ? "wood" : "checker", &out);
  (void)s;  // n in 2..256 cannot fail
  return out;
}

void applySolidTexture(Scene& scene, int texture) {
  glm::vec3 lo(0.0f), hi(1.0f);
  sceneBounds(scene, &lo, &hi);
  glm::vec3 size = hi - lo;
  for (int i = 0; i < 3; ++i) size[i] = size[i] > 0.0f ? size[i] : 1.0f;
  const glm::mat4 fit = glm::scale(glm::mat4(1.0f), 1.0f / size) * glm::translate(glm::mat4(1.0f), -lo);
  int white = -1;
  for (Mesh& mesh : scene.meshes)
    for (Primitive& p : mesh.primitives)
      if (p.material < 0) {
        if (white < 0) {
          white = int(scene.materials.size());
          scene.materials.emplace_back();
          scene.materials.back().name = "solid";
        }
        p.material = white;
      }
  for (Material& m : scene.materials) {
    m.base_color_texture = TextureRef{};
    m.base_color_texture.texture = texture;
    m.base_color_texture.projector = fit;
  }
}

}  // namespace tessera
