// The llvmpipe peer's procedural scenes (shared/peer/README.md, "Procedural scenes"), built
// with the same expressions so that both renderers draw the same vertices.
#include <cmath>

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

}  // namespace tessera
