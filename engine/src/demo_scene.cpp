// The built-in demo scene: what `tessera-render` draws when it is given no file.
// A textured ground plane (mip-mapping at grazing angles), a smooth untextured sphere
// (Phong highlight), a textured cube whose normals are generated with a crease angle (hard
// edges), a cylinder with smooth sides and hard caps from the same shared vertices, and a
// vertex-coloured octahedron — lit by a warm point light with attenuation and a cool
// directional light.
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/scene.h"

namespace tessera {
namespace {

constexpr float kPi = 3.14159265f;

Texture patternTexture(int size, bool checker) {
  std::vector<uint8_t> rgba(size_t(size) * size * 4);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      uint8_t* p = &rgba[(size_t(y) * size + x) * 4];
      if (checker) {
        const bool odd = ((x / 32) + (y / 32)) & 1;
        p[0] = odd ? 60 : 225;
        p[1] = odd ? 70 : 225;
        p[2] = odd ? 90 : 215;
      } else {  // tiles with mortar lines and a warm gradient
        const bool mortar = (x % 64) < 4 || (y % 64) < 4;
        p[0] = mortar ? 90 : uint8_t(150 + (x * 100) / size);
        p[1] = mortar ? 90 : uint8_t(80 + (y * 60) / size);
        p[2] = mortar ? 90 : 50;
      }
      p[3] = 255;
    }
  Texture t;
  makeTexture(rgba.data(), size, size, true, true, checker ? "floor" : "tiles", &t);
  return t;
}

Primitive quad(float half, float uv_repeat) {
  Primitive p;
  p.positions = {{-half, 0, half}, {half, 0, half}, {half, 0, -half}, {-half, 0, -half}};
  p.normals.assign(4, glm::vec3(0, 1, 0));
  p.uv0 = {{0, uv_repeat}, {uv_repeat, uv_repeat}, {uv_repeat, 0}, {0, 0}};
  p.indices = {0, 1, 2, 0, 2, 3};
  return p;
}

// 8 shared corners: the crease angle splits them into 24 vertices with face normals.
Primitive cube(float h) {
  Primitive p;
  for (int i = 0; i < 8; ++i)
    p.positions.push_back({(i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h});
  for (const glm::vec3& v : p.positions) p.uv0.push_back({v.x / (2 * h) + 0.5f, 0.5f - v.y / (2 * h) + v.z / (4 * h)});
  p.indices = {0, 2, 3, 0, 3, 1,  4, 5, 7, 4, 7, 6,  0, 1, 5, 0, 5, 4,
               2, 6, 7, 2, 7, 3,  0, 4, 6, 0, 6, 2,  1, 3, 7, 1, 7, 5};
  generateNormals(p, 60.0f);
  return p;
}

Primitive sphere(int n) {
  Primitive p;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const float th = kPi * i / n, ph = 2 * kPi * j / n;
      const glm::vec3 v(std::sin(th) * std::sin(ph), std::cos(th), std::sin(th) * std::cos(ph));
      p.positions.push_back(v);
      p.normals.push_back(v);
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const uint32_t a = i * (n + 1) + j, b = a + n + 1;
      p.indices.insert(p.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  return p;
}

// Side and caps share their rim vertices; the 90-degree rim is a crease, the side is smooth.
Primitive cylinder(int segments, float r, float h) {
  Primitive p;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < segments; ++j) {
      const float a = 2 * kPi * j / segments;
      p.positions.push_back({r * std::sin(a), k ? h : 0.0f, r * std::cos(a)});
    }
  const uint32_t bottom = uint32_t(p.positions.size()), top = bottom + 1;
  p.positions.push_back({0, 0, 0});
  p.positions.push_back({0, h, 0});
  for (uint32_t j = 0; j < uint32_t(segments); ++j) {
    const uint32_t j1 = (j + 1) % segments, s = segments;
    p.indices.insert(p.indices.end(), {j, j1, j1 + s, j, j1 + s, j + s});   // side
    p.indices.insert(p.indices.end(), {bottom, j1, j, top, j + s, j1 + s});  // caps
  }
  generateNormals(p, 60.0f);
  return p;
}

Primitive octahedron(float r) {
  Primitive p;
  const glm::vec3 v[6] = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  const glm::vec4 c[6] = {{1, .2f, .2f, 1}, {.2f, 1, .2f, 1}, {.2f, .2f, 1, 1},
                          {1, 1, .2f, 1}, {1, .2f, 1, 1}, {.2f, 1, 1, 1}};
  const uint32_t f[8][3] = {{4, 0, 2}, {0, 5, 2}, {5, 1, 2}, {1, 4, 2},
                            {0, 4, 3}, {5, 0, 3}, {1, 5, 3}, {4, 1, 3}};
  for (const auto& t : f)
    for (uint32_t i : t) {  // unshared corners: flat faces, colours blend across each face
      p.indices.push_back(uint32_t(p.positions.size()));
      p.positions.push_back(v[i]);
      p.colors.push_back(c[i]);
    }
  generateNormals(p, 60.0f);
  return p;
}

void add(Scene& s, Primitive prim, int material, const glm::mat4& world) {
  prim.material = material;
  Mesh m;
  m.primitives.push_back(std::move(prim));
  s.meshes.push_back(std::move(m));
  s.instances.push_back({int(s.meshes.size()) - 1, world});
}

Material material(const char* name, glm::vec4 color, int texture) {
  Material m;
  m.name = name;
  m.base_color = color;
  m.base_color_texture.texture = texture;
  return m;
}

}  // namespace

Scene makeDemoScene(Camera* camera) {
  Scene s;
  s.textures.push_back(patternTexture(512, true));
  s.textures.push_back(patternTexture(256, false));
  s.materials.push_back(material("floor", glm::vec4(1.0f), 0));
  s.materials.push_back(material("sphere", glm::vec4(0.15f, 0.35f, 0.9f, 1.0f), -1));
  s.materials.push_back(material("tiles", glm::vec4(1.0f), 1));
  s.materials.push_back(material("cylinder", glm::vec4(0.9f, 0.75f, 0.3f, 1.0f), -1));
  s.materials.push_back(material("octahedron", glm::vec4(1.0f), -1));

  const glm::mat4 id(1.0f);
  add(s, quad(6.0f, 4.0f), 0, id);
  add(s, sphere(48), 1, glm::translate(id, glm::vec3(-1.3f, 0.8f, 0.2f)) * glm::scale(id, glm::vec3(0.8f)));
  add(s, cube(0.6f), 2, glm::translate(id, glm::vec3(0.6f, 0.6f, -0.6f)) *
                            glm::rotate(id, 0.6f, glm::vec3(0, 1, 0)));
  add(s, cylinder(40, 0.45f, 1.4f), 3, glm::translate(id, glm::vec3(2.2f, 0.0f, 0.3f)));
  add(s, octahedron(0.45f), 4, glm::translate(id, glm::vec3(0.5f, 0.45f, 1.3f)) *
                                   glm::rotate(id, 0.4f, glm::vec3(0, 1, 0)));

  Light warm;
  warm.position = glm::vec3(-2.5f, 4.0f, 3.5f);
  warm.color = glm::vec3(1.0f, 0.9f, 0.75f);
  warm.attenuation = glm::vec3(1.0f, 0.02f, 0.01f);
  s.lights.push_back(warm);
  Light cool;
  cool.type = LightType::kDirectional;
  cool.direction = glm::vec3(1.0f, 0.8f, 0.4f);
  cool.color = glm::vec3(0.25f, 0.3f, 0.45f);
  s.lights.push_back(cool);
  s.ambient = glm::vec3(0.6f, 0.65f, 0.8f);

  if (camera) {
    camera->eye = glm::vec3(0.6f, 3.2f, 6.8f);
    camera->target = glm::vec3(0.4f, 0.5f, 0.0f);
    camera->up = glm::vec3(0, 1, 0);
    camera->fovy_degrees = 45.0f;
    camera->znear = 0.1f;
    camera->zfar = 100.0f;
  }
  return s;
}

}  // namespace tessera
