// A complete minimal embedding of tessera through its C++ API (tessera/renderer.h): build a
// scene from the application's arrays, render it into memory the application owns, write a
// PNG. Usage: tessera-embed-cpp [out.png]
#include <cstdio>
#include <memory>
#include <vector>

#include <glm/gtc/type_ptr.hpp>  // glm::make_vec3
#include <tessera/renderer.h>

#include "scene_data.h"

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "embed-cpp.png";
  tessera::Status s;

  // 1. The scene: plain data we own. Textures and meshes are copied in from our arrays.
  tessera::Scene scene;
  std::vector<uint8_t> checker(kChecker * kChecker * 4);
  makeChecker(checker.data());
  tessera::TextureImage image;
  image.pixels = checker.data();
  image.width = image.height = kChecker;
  int texture = -1;
  if (s.ok()) s = tessera::addTexture(&scene, image, &texture);

  tessera::Material floor_material;                  // white, textured
  floor_material.base_color_texture.texture = texture;
  tessera::Material cube_material;
  cube_material.base_color = {kCubeColor[0], kCubeColor[1], kCubeColor[2], kCubeColor[3]};
  scene.materials = {floor_material, cube_material};

  tessera::MeshArrays floor;                         // interleaved: strides of 32 bytes
  floor.vertex_count = 4;
  floor.positions = {kFloor, 32};
  floor.normals = {kFloor + 3, 32};
  floor.uv0 = {kFloor + 6, 32};
  floor.indices = kFloorIndices;
  floor.index_count = 6;
  floor.material = 0;
  tessera::MeshArrays cube;                          // no normals: generated, hard edges split
  cube.vertex_count = 8;
  cube.positions.data = kCubePositions;
  cube.indices = kCubeIndices;
  cube.index_count = 36;
  cube.material = 1;
  int mesh = -1;
  for (const tessera::MeshArrays* m : {&floor, &cube}) {
    if (s.ok()) s = tessera::addMesh(&scene, *m, &mesh);
    if (s.ok()) s = tessera::addInstance(&scene, mesh, glm::mat4(1.0f));  // identity placement
  }

  tessera::Light lamp;                               // white point light, no attenuation
  lamp.position = glm::make_vec3(kPointLight);
  tessera::Light sun;
  sun.type = tessera::LightType::kDirectional;
  sun.direction = glm::make_vec3(kSunDirection);
  sun.color = glm::make_vec3(kSunColor);
  scene.lights = {lamp, sun};

  tessera::Camera camera;
  camera.eye = glm::make_vec3(kEye);
  camera.target = glm::make_vec3(kTarget);
  camera.znear = 0.1f;
  camera.zfar = 50.0f;

  // 2. A renderer: all hardware threads, the best instruction set of this CPU.
  std::unique_ptr<tessera::Renderer> renderer;
  if (s.ok()) s = tessera::Renderer::create(tessera::RendererConfig{}, &renderer);

  // 3. Render into our own memory (a window surface or video frame would do as well).
  std::vector<uint8_t> pixels(size_t(kWidth) * kHeight * 4);
  tessera::FramebufferView fb;
  fb.color = pixels.data();
  fb.width = kWidth;
  fb.height = kHeight;
  fb.row_stride = size_t(kWidth) * 4;
  if (s.ok()) s = renderer->render(scene, camera, tessera::FrameSettings{}, fb);
  if (s.ok()) s = tessera::writePng(out, fb);
  if (!s.ok()) {
    std::fprintf(stderr, "embed-cpp: %s\n", s.error.c_str());
    return 1;
  }
  const tessera::RenderStats stats = renderer->lastStats();
  std::printf("%s: %llu triangles, %llu pixels shaded, %.2f ms (%s)\n", out,
              (unsigned long long)stats.triangles_in, (unsigned long long)stats.pixels_shaded,
              stats.milliseconds, tessera::isaName(stats.isa));
  return 0;
}
