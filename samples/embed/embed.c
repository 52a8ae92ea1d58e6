/* A complete minimal embedding of tessera through its C ABI (tessera/tessera.h): build a
 * scene from the application's arrays, render it into memory the application owns, write a
 * PNG. The same scene as embed.cpp, so the two images are identical.
 * Usage: tessera-embed-c [out.png] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tessera/tessera.h>

#include "scene_data.h"

/* Every call returns a status; on error the message names the cause. */
#define TRY(call)                                                            \
  do {                                                                       \
    if ((call) != TESSERA_OK) {                                              \
      fprintf(stderr, "embed-c: %s: %s\n", #call, tessera_last_error());     \
      return 1;                                                              \
    }                                                                        \
  } while (0)

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "embed-c.png";
  static uint8_t checker[kChecker * kChecker * 4];
  static uint8_t pixels[kHeight][kWidth * 4]; /* our memory: the renderer only writes it */
  makeChecker(checker);

  /* 1. The scene. Each descriptor is initialised by its _init() (size + defaults), then the
   *    fields we need are set; everything is copied in by the call that takes it. */
  tessera_scene* scene = NULL;
  TRY(tessera_scene_create(&scene));
  tessera_texture_desc td;
  tessera_texture_desc_init(&td);
  td.pixels = checker;
  td.width = td.height = kChecker;
  int32_t texture = -1, floor_material = -1, cube_material = -1, mesh = -1;
  TRY(tessera_scene_add_texture(scene, &td, &texture));
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  md.base_color_texture = texture;
  TRY(tessera_scene_add_material(scene, &md, &floor_material));
  tessera_material_desc_init(&md);
  memcpy(md.base_color, kCubeColor, sizeof md.base_color);
  TRY(tessera_scene_add_material(scene, &md, &cube_material));

  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m); /* the floor: interleaved, 32-byte strides */
  m.vertex_count = 4;
  m.positions = kFloor, m.positions_stride = 32;
  m.normals = kFloor + 3, m.normals_stride = 32;
  m.uv0 = kFloor + 6, m.uv0_stride = 32;
  m.indices = kFloorIndices, m.index_count = 6;
  m.material = floor_material;
  TRY(tessera_scene_add_mesh(scene, &m, &mesh));
  TRY(tessera_scene_add_instance(scene, mesh, NULL, NULL)); /* NULL: identity placement */
  tessera_mesh_desc_init(&m); /* the cube: no normals, generated with hard edges */
  m.vertex_count = 8;
  m.positions = kCubePositions;
  m.indices = kCubeIndices, m.index_count = 36;
  m.material = cube_material;
  TRY(tessera_scene_add_mesh(scene, &m, &mesh));
  TRY(tessera_scene_add_instance(scene, mesh, NULL, NULL));

  tessera_light light;
  tessera_light_init(&light); /* white point light, no attenuation */
  memcpy(light.position, kPointLight, sizeof light.position);
  TRY(tessera_scene_add_light(scene, &light, NULL));
  tessera_light_init(&light);
  light.type = TESSERA_LIGHT_DIRECTIONAL;
  memcpy(light.direction, kSunDirection, sizeof light.direction);
  memcpy(light.color, kSunColor, sizeof light.color);
  TRY(tessera_scene_add_light(scene, &light, NULL));

  tessera_camera camera;
  tessera_camera_init(&camera);
  memcpy(camera.eye, kEye, sizeof camera.eye);
  memcpy(camera.target, kTarget, sizeof camera.target);
  camera.znear = 0.1f, camera.zfar = 50.0f;

  /* 2. A renderer (NULL desc: all hardware threads, the best instruction set), 3. a frame. */
  tessera_renderer* renderer = NULL;
  TRY(tessera_renderer_create(NULL, &renderer));
  tessera_framebuffer fb;
  tessera_framebuffer_init(&fb);
  fb.color = &pixels[0][0], fb.width = kWidth, fb.height = kHeight, fb.row_stride = kWidth * 4;
  TRY(tessera_render(renderer, scene, &camera, NULL, &fb)); /* NULL: default frame settings */
  TRY(tessera_write_png(out, &fb));

  tessera_stats stats;
  tessera_stats_init(&stats);
  TRY(tessera_renderer_last_stats(renderer, &stats));
  printf("%s: %llu triangles, %llu pixels shaded, %.2f ms (%s)\n", out,
         (unsigned long long)stats.triangles_in, (unsigned long long)stats.pixels_shaded,
         stats.milliseconds, stats.isa);
  tessera_renderer_destroy(renderer);
  tessera_scene_destroy(scene);
  return 0;
}
