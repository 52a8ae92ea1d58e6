/* The C ABI (tessera/tessera.h) from C11, linked against libtessera.so:
 *  - exact pixels: quads and triangles of known colour under known lights, seen through an
 *    orthographic camera, against the Phong formula of README "What it computes" (linear
 *    colour mode: byte = round(255 * I)); coverage against the analytic triangle; depth;
 *  - descriptors: older (smaller) struct sizes take the defaults, newer (larger) ones are
 *    accepted only with zero unknown fields, too small ones are refused;
 *  - tessera_frame_memory_alloc: zeroed and aligned; a frame in it equals one in plain memory;
 *  - error paths: null pointers, invalid indices and values, unavailable instruction sets,
 *    files, out of memory, a renderer re-entered while rendering — each with its status
 *    code, a message naming the cause (tessera_last_error) and the log callbacks.
 * Exit status 0 when every check passes; each failure prints file:line and the values. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tessera/tessera.h"

static int g_failures = 0;
static int g_checks = 0;

#define CHECK(cond)                                                        \
  do {                                                                     \
    ++g_checks;                                                            \
    if (!(cond)) {                                                         \
      ++g_failures;                                                        \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                      \
  } while (0)

#define CHECK_EQ_INT(a, b)                                                                  \
  do {                                                                                      \
    long long va_ = (long long)(a), vb_ = (long long)(b);                                   \
    ++g_checks;                                                                             \
    if (va_ != vb_) {                                                                       \
      ++g_failures;                                                                         \
      fprintf(stderr, "%s:%d: %s == %s failed: %lld vs %lld\n", __FILE__, __LINE__, #a, #b, \
              va_, vb_);                                                                    \
    }                                                                                       \
  } while (0)

/* A call that must fail with `code` and a last error containing `needle`. */
#define CHECK_FAILS(call, code, needle)                                                       \
  do {                                                                                        \
    tessera_status st_ = (call);                                                              \
    ++g_checks;                                                                               \
    if (st_ != (code) || !strstr(tessera_last_error(), (needle))) {                           \
      ++g_failures;                                                                           \
      fprintf(stderr, "%s:%d: %s: got %s \"%s\", want %s containing \"%s\"\n", __FILE__,      \
              __LINE__, #call, tessera_status_name(st_), tessera_last_error(),                \
              tessera_status_name(code), (needle));                                           \
    }                                                                                         \
  } while (0)

#define CHECK_OK(call)                                                                  \
  do {                                                                                  \
    tessera_status st_ = (call);                                                        \
    ++g_checks;                                                                         \
    if (st_ != TESSERA_OK) {                                                            \
      ++g_failures;                                                                     \
      fprintf(stderr, "%s:%d: %s: %s \"%s\"\n", __FILE__, __LINE__, #call,              \
              tessera_status_name(st_), tessera_last_error());                          \
    }                                                                                   \
  } while (0)

/* ---- log callbacks */

typedef struct {
  int calls;
  tessera_log_level level;
  char last[512];
} LogSink;

static void logTo(void* user, tessera_log_level level, const char* message) {
  LogSink* sink = (LogSink*)user;
  ++sink->calls;
  sink->level = level;
  snprintf(sink->last, sizeof sink->last, "%s", message);
}

/* ---- the frame: 16x16, orthographic camera looking down -z from z = 5 */

enum { W = 16, H = 16, STRIDE = W * 4 + 12 /* padded rows */ };
static uint8_t g_color[H * STRIDE];
static float g_depth[W * H];

static tessera_framebuffer frame(void) {
  tessera_framebuffer fb;
  tessera_framebuffer_init(&fb);
  fb.color = g_color;
  fb.width = W;
  fb.height = H;
  fb.row_stride = STRIDE;
  fb.depth = g_depth;
  fb.depth_row_stride = W * sizeof(float);
  memset(g_color, 0xAB, sizeof g_color);
  for (int i = 0; i < W * H; ++i) g_depth[i] = -3.0f;
  return fb;
}

static tessera_camera orthoCamera(void) {
  /* view = translate(0, 0, -5): the eye at (0, 0, 5). projection = ortho(-1, 1, -1, 1, 1, 9):
   * world z = 0 lands on NDC z = 0, window depth 0.5. Column-major. */
  tessera_camera c;
  tessera_camera_init(&c);
  c.use_matrices = 1;
  c.view[14] = -5.0f;
  c.projection[10] = -2.0f / 8.0f;
  c.projection[14] = -10.0f / 8.0f;
  return c;
}

static const uint8_t* pixel(int x, int y) { return g_color + (size_t)y * STRIDE + (size_t)x * 4; }

/* NDC coordinates of pixel centre (x, y) (row 0 at the top). */
static void centre(int x, int y, double* nx, double* ny) {
  *nx = (x + 0.5) / W * 2.0 - 1.0;
  *ny = 1.0 - (y + 0.5) / H * 2.0;
}

/* Signed distance-like edge test of p against CCW triangle t (x, y pairs): > margin inside,
 * < -margin outside, else on an edge. Returns 1 inside, -1 outside, 0 undecided. */
static int classify(const float* t, double px, double py, double margin) {
  int inside = 1;
  for (int i = 0; i < 3; ++i) {
    const double ax = t[2 * i], ay = t[2 * i + 1];
    const double bx = t[2 * ((i + 1) % 3)], by = t[2 * ((i + 1) % 3) + 1];
    const double len = sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay));
    const double e = ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / len;
    if (e < -margin) return -1;
    if (e <= margin) inside = 0;
  }
  return inside;
}

/* The expected byte of a linear-mode channel intensity, and a self-check that the value is
 * not within 0.02 of a rounding step (so float rounding inside the renderer cannot matter). */
static int expectedByte(double intensity) {
  const double x = 255.0 * (intensity < 0 ? 0 : intensity > 1 ? 1 : intensity);
  const double frac = x - floor(x);
  if (fabs(frac - 0.5) < 0.02) {
    fprintf(stderr, "test design error: 255 * %.6f = %.4f is too close to a rounding step\n", intensity, x);
    ++g_failures;
  }
  return (int)floor(x + 0.5);
}

static tessera_scene* newScene(void) {
  tessera_scene* s = NULL;
  CHECK_OK(tessera_scene_create(&s));
  return s;
}

static int32_t addColouredMesh(tessera_scene* s, const float* pos, uint32_t n, const uint32_t* idx,
                               size_t ni, const float rgba[4]) {
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  memcpy(md.base_color, rgba, 4 * sizeof(float));
  int32_t material = -1;
  CHECK_OK(tessera_scene_add_material(s, &md, &material));
  static const float up[3 * 8] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m);
  m.vertex_count = n;
  m.positions = pos;
  m.normals = up; /* the face normal, +z, given (8 vertices at most) */
  m.indices = idx;
  m.index_count = ni;
  m.material = material;
  int32_t mesh = -1;
  CHECK_OK(tessera_scene_add_mesh(s, &m, &mesh));
  CHECK_OK(tessera_scene_add_instance(s, mesh, NULL, NULL));
  return mesh;
}

static void addDirectional(tessera_scene* s, float x, float y, float z, float intensity) {
  tessera_light l;
  tessera_light_init(&l);
  l.type = TESSERA_LIGHT_DIRECTIONAL;
  l.direction[0] = x;
  l.direction[1] = y;
  l.direction[2] = z;
  l.color[0] = l.color[1] = l.color[2] = intensity;
  CHECK_OK(tessera_scene_add_light(s, &l, NULL));
}

/* ---- 1. A quad of known colour under two directional lights: ambient + diffuse. */
static void testDiffuseQuad(tessera_renderer* r) {
  tessera_scene* s = newScene();
  const float quad[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
  const float albedo[4] = {0.5f, 0.25f, 0.75f, 1.0f};
  addColouredMesh(s, quad, 4, idx, 6, albedo);
  addDirectional(s, 0, 0, 1, 1.0f);    /* N.L = 1 */
  addDirectional(s, 0, 3, 4, 0.5f);    /* N.L = 0.8 after normalisation */
  const double ka = 0.1, kd = 0.8, ia = 1.0;
  const double d = kd * 1.0 * 1.0 + kd * 0.5 * 0.8;
  int want[3];
  for (int c = 0; c < 3; ++c) want[c] = expectedByte(ia * ka * albedo[c] + albedo[c] * d);

  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.srgb = 0;
  fs.ks = 0.0f;
  const tessera_camera cam = orthoCamera();
  for (int shading = TESSERA_SHADING_FLAT; shading <= TESSERA_SHADING_PHONG; ++shading) {
    fs.shading = shading;
    tessera_framebuffer fb = frame();
    CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
    int lit = 0, bad = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint8_t* p = pixel(x, y);
        const int inside = x >= 4 && x < 12 && y >= 4 && y < 12; /* NDC [-0.5, 0.5]^2 */
        if (inside) {
          ++lit;
          if (p[0] != want[0] || p[1] != want[1] || p[2] != want[2] || p[3] != 255 ||
              fabsf(g_depth[y * W + x] - 0.5f) > 1e-6f) {
            if (bad++ < 3)
              fprintf(stderr, "shading %d pixel (%d,%d) = %d %d %d %d depth %.8f, want %d %d %d 255 depth 0.5\n",
                      shading, x, y, p[0], p[1], p[2], p[3], g_depth[y * W + x], want[0], want[1], want[2]);
          }
        } else if (p[0] != 0 || p[1] != 0 || p[2] != 0 || p[3] != 255 || g_depth[y * W + x] != 1.0f) {
          if (bad++ < 3)
            fprintf(stderr, "shading %d background pixel (%d,%d) = %d %d %d %d depth %g\n", shading, x, y,
                    p[0], p[1], p[2], p[3], g_depth[y * W + x]);
        }
      }
    CHECK_EQ_INT(lit, 64);
    CHECK_EQ_INT(bad, 0);
    tessera_stats st;
    tessera_stats_init(&st);
    CHECK_OK(tessera_renderer_last_stats(r, &st));
    CHECK_EQ_INT(st.triangles_in, 2);
    CHECK_EQ_INT(st.triangles_drawn, 2);
    CHECK_EQ_INT(st.pixels_shaded, 64);
    CHECK(st.isa != NULL && strlen(st.isa) > 0);
  }
  printf("diffuse quad: %d %d %d on 64 pixels, every shading mode\n", want[0], want[1], want[2]);
  tessera_scene_destroy(s);
}

/* ---- 2. A triangle with its centroid under the eye, flat shading: ambient + diffuse +
 * specular with R.V = 1 exactly; coverage against the analytic triangle. */
static void testSpecularTriangle(tessera_renderer* r) {
  tessera_scene* s = newScene();
  const float tri[] = {-0.6f, -0.5f, 0, 0.6f, -0.5f, 0, 0.0f, 1.0f, 0};
  const float tri2d[] = {-0.6f, -0.5f, 0.6f, -0.5f, 0.0f, 1.0f};
  const float albedo[4] = {0.25f, 0.12f, 0.05f, 1.0f};
  addColouredMesh(s, tri, 3, NULL, 0, albedo);
  addDirectional(s, 0, 0, 1, 1.0f);
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.srgb = 0;
  fs.shading = TESSERA_SHADING_FLAT;
  fs.ka = 0.1f;
  fs.kd = 0.8f;
  fs.ks = 0.5f;
  fs.shininess = 32.0f;
  int want[3];
  for (int c = 0; c < 3; ++c) want[c] = expectedByte(0.1 * albedo[c] + albedo[c] * 0.8 + 0.5 * pow(1.0, 32.0));
  const tessera_camera cam = orthoCamera();
  tessera_framebuffer fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
  int in = 0, out = 0, edge = 0, bad = 0, lit = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double nx, ny;
      centre(x, y, &nx, &ny);
      const int k = classify(tri2d, nx, ny, 0.02);
      const uint8_t* p = pixel(x, y);
      const int is_lit = p[0] == want[0] && p[1] == want[1] && p[2] == want[2] && p[3] == 255;
      const int is_bg = p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 255;
      lit += is_lit;
      if (k > 0) ++in;
      else if (k < 0) ++out;
      else ++edge;
      if ((k > 0 && !is_lit) || (k < 0 && !is_bg) || (k == 0 && !is_lit && !is_bg)) {
        if (bad++ < 3)
          fprintf(stderr, "triangle pixel (%d,%d) class %d = %d %d %d %d, want %d %d %d\n", x, y, k, p[0], p[1],
                  p[2], p[3], want[0], want[1], want[2]);
      }
    }
  CHECK_EQ_INT(bad, 0);
  CHECK(in > 20);
  CHECK(lit >= in && lit <= in + edge);
  printf("specular triangle: %d %d %d on %d pixels (%d strictly inside, %d on edges)\n", want[0], want[1],
         want[2], lit, in, edge);
  tessera_scene_destroy(s);
}

/* ---- 3. Older and newer descriptor sizes. */
static void testStructSizes(tessera_renderer* r) {
  tessera_scene* s = newScene();
  const float quad[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
  const float albedo[4] = {0.3f, 0.6f, 0.9f, 1.0f};
  addColouredMesh(s, quad, 4, idx, 6, albedo);
  addDirectional(s, 0, 1, 1, 1.0f);
  const tessera_camera cam = orthoCamera();

  tessera_framebuffer fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  static uint8_t reference[H * STRIDE];
  memcpy(reference, g_color, sizeof reference);

  /* An older framebuffer struct that ends after row_stride: format RGBA8, no depth. */
  fb = frame();
  fb.format = 99;  /* beyond struct_size: must be ignored */
  fb.struct_size = (uint32_t)offsetof(tessera_framebuffer, format);
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  CHECK(memcmp(reference, g_color, sizeof reference) == 0);
  CHECK(g_depth[0] == -3.0f); /* depth was beyond struct_size: not written */

  /* An older settings struct that ends before the Phong coefficients: they take 0.1 0.8 0.5 32. */
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.ka = fs.kd = fs.ks = 0.0f;
  fs.struct_size = (uint32_t)offsetof(tessera_frame_settings, ka);
  fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
  CHECK(memcmp(reference, g_color, sizeof reference) == 0);

  /* Too small: required fields missing. */
  fb = frame();
  fb.struct_size = (uint32_t)offsetof(tessera_framebuffer, row_stride);
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_STRUCT_SIZE, "framebuffer.struct_size");
  fb.struct_size = 0;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_STRUCT_SIZE, "struct_size 0");
  fb.struct_size = 0xDEADBEEFu;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_STRUCT_SIZE, "not a struct size");

  /* Newer and larger: accepted when the unknown tail is zero. */
  struct {
    tessera_framebuffer fb;
    uint64_t future[2];
  } newer;
  memset(&newer, 0, sizeof newer);
  newer.fb = frame();
  newer.fb.struct_size = (uint32_t)sizeof newer;
  CHECK_OK(tessera_render(r, s, &cam, NULL, &newer.fb));
  CHECK(memcmp(reference, g_color, sizeof reference) == 0);
  newer.future[1] = 1;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &newer.fb), TESSERA_ERROR_STRUCT_SIZE, "not zero");

  /* Output structs are written up to their struct_size. */
  tessera_stats st;
  memset(&st, 0x5A, sizeof st);
  st.struct_size = (uint32_t)offsetof(tessera_stats, triangles_culled);
  CHECK_OK(tessera_renderer_last_stats(r, &st));
  CHECK_EQ_INT(st.triangles_in, 2);
  uint64_t untouched;
  memset(&untouched, 0x5A, sizeof untouched);
  CHECK(memcmp(&st.triangles_culled, &untouched, sizeof untouched) == 0);

  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m);
  m.vertex_count = 3;
  m.positions = quad;
  m.struct_size = (uint32_t)offsetof(tessera_mesh_desc, positions);
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_STRUCT_SIZE, "mesh desc.struct_size");
  tessera_renderer_desc rd;
  tessera_renderer_desc_init(&rd);
  rd.struct_size = 2;
  tessera_renderer* r2 = (tessera_renderer*)&rd; /* must be reset to NULL */
  CHECK_FAILS(tessera_renderer_create(&rd, &r2), TESSERA_ERROR_STRUCT_SIZE, "desc.struct_size 2");
  CHECK(r2 == NULL);
  printf("struct sizes: older, newer and invalid sizes handled\n");
  tessera_scene_destroy(s);
}

/* ---- 4. Error paths. */

typedef struct {
  tessera_renderer* renderer;
  const tessera_scene* scene;
  int fail;
  int reentered;
  tessera_status reentry;
  size_t live;
} TestAllocator;

static void* testAllocate(void* user, size_t bytes, size_t alignment) {
  TestAllocator* a = (TestAllocator*)user;
  if (a->renderer && !a->reentered) {
    a->reentered = 1;
    const tessera_camera cam = orthoCamera();
    static uint8_t px[4 * 4 * 4];
    tessera_framebuffer fb;
    tessera_framebuffer_init(&fb);
    fb.color = px;
    fb.width = fb.height = 4;
    fb.row_stride = 16;
    a->reentry = tessera_render(a->renderer, a->scene, &cam, NULL, &fb);
  }
  if (a->fail) return NULL;
  if (alignment < sizeof(void*)) alignment = sizeof(void*);
  void* p = aligned_alloc(alignment, (bytes + alignment - 1) / alignment * alignment);
  if (p) a->live += bytes;
  return p;
}

static void testDeallocate(void* user, void* p, size_t bytes, size_t alignment) {
  (void)alignment;
  ((TestAllocator*)user)->live -= bytes;
  free(p);
}

static void testErrors(void) {
  LogSink global = {0}, own = {0};
  tessera_set_log_callback(logTo, &global);
  tessera_scene* s = newScene();
  const float tri[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0, 0.5f, 0};
  const float albedo[4] = {1, 1, 1, 1};
  addColouredMesh(s, tri, 3, NULL, 0, albedo);
  const tessera_camera cam = orthoCamera();
  tessera_framebuffer fb = frame();

  /* Renderer creation. */
  tessera_renderer_desc rd;
  tessera_renderer_desc_init(&rd);
  rd.log_callback = logTo;
  rd.log_user = &own;
  tessera_renderer* r = NULL;
  CHECK_FAILS(tessera_renderer_create(&rd, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "out is NULL");
  rd.tile_size = 7;
  CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_INVALID_ARGUMENT, "tile size 7");
  CHECK(r == NULL);
  CHECK_EQ_INT(own.calls, 2);
  CHECK(strstr(own.last, "tile size 7") != NULL);
  CHECK(own.level == TESSERA_LOG_ERROR);
  CHECK(global.calls >= 2);
  rd.tile_size = 64;
  rd.threads = -2;
  CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_INVALID_ARGUMENT, "threads -2");
  rd.threads = 0;
  rd.path = 5;
  CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_INVALID_ARGUMENT, "path 5");
  rd.path = TESSERA_PATH_FAST;
  rd.isa = "avx9";
  CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_INVALID_ARGUMENT, "isa 'avx9'");
  rd.allocate = testAllocate; /* deallocate missing */
  rd.isa = NULL;
  CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_INVALID_ARGUMENT, "allocator");
  rd.allocate = NULL;
  {
    const char* names[] = {"avx3_dl", "avx3", "avx2", "sse4", "ssse3", "scalar", "emu128"};
    const char* have = tessera_available_isas();
    int refused = 0;
    CHECK(strlen(have) > 0);
    for (int i = 0; i < 7; ++i) {
      char padded[64], list[128];
      snprintf(padded, sizeof padded, ",%s,", names[i]);
      snprintf(list, sizeof list, ",%s,", have);
      rd.isa = names[i];
      if (strstr(list, padded)) {
        CHECK_OK(tessera_renderer_create(&rd, &r));
        tessera_renderer_destroy(r);
        r = NULL;
      } else {
        CHECK_FAILS(tessera_renderer_create(&rd, &r), TESSERA_ERROR_UNSUPPORTED, "is not available");
        ++refused;
      }
    }
    if (!refused) printf("note: every instruction set is available here; no refusal to check\n");
    rd.isa = NULL;
  }
  CHECK_OK(tessera_renderer_create(&rd, &r));

  /* Rendering. */
  CHECK_FAILS(tessera_render(NULL, s, &cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "renderer is NULL");
  CHECK_FAILS(tessera_render(r, NULL, &cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "scene is NULL");
  CHECK_FAILS(tessera_render(r, s, NULL, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "camera is NULL");
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "framebuffer is NULL");
  fb.color = NULL;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "framebuffer.color is NULL");
  fb = frame();
  fb.row_stride = 8;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "row_stride");
  fb = frame();
  fb.width = 0;
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "size 0x16");
  fb = frame();
  tessera_camera bad_cam;
  tessera_camera_init(&bad_cam);
  bad_cam.znear = 5.0f;
  bad_cam.zfar = 1.0f;
  own.calls = 0;
  CHECK_FAILS(tessera_render(r, s, &bad_cam, NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "znear");
  CHECK_EQ_INT(own.calls, 1);
  CHECK(strstr(own.last, "znear") != NULL);
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.shading = 7;
  CHECK_FAILS(tessera_render(r, s, &cam, &fs, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "settings.shading 7");
  CHECK(g_color[0] == 0xAB); /* nothing written on error */

  /* Scene building: null pointers and invalid indices. */
  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m);
  m.vertex_count = 3;
  m.positions = tri;
  const uint32_t bad_idx[] = {0, 1, 9};
  m.indices = bad_idx;
  m.index_count = 3;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "index 9 at position 2 is out of range");
  m.index_count = 2;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "not a multiple of 3");
  m.indices = NULL;
  m.material = 4;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "material 4 does not exist");
  m.material = -1;
  m.positions = NULL;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "positions is null");
  m.positions = tri;
  m.positions_stride = 4;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "stride 4");
  m.positions_stride = 0;
  CHECK_FAILS(tessera_scene_add_mesh(NULL, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "scene is NULL");
  CHECK_FAILS(tessera_scene_add_mesh(s, NULL, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "mesh desc is NULL");
  CHECK_FAILS(tessera_scene_set_primitive(s, 0, 3, &m), TESSERA_ERROR_INVALID_ARGUMENT, "mesh 0 has no primitive 3");
  CHECK_FAILS(tessera_scene_set_primitive(s, 8, 0, &m), TESSERA_ERROR_INVALID_ARGUMENT, "mesh 8 does not exist");
  CHECK_FAILS(tessera_scene_add_instance(s, 99, NULL, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "mesh 99 does not exist");
  CHECK_FAILS(tessera_scene_set_instance(s, 5, 0, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "instance 5 does not exist");
  int32_t count = -1;
  CHECK_OK(tessera_scene_primitive_count(s, 0, &count));
  CHECK_EQ_INT(count, 1);
  CHECK_FAILS(tessera_scene_primitive_count(s, 1, &count), TESSERA_ERROR_INVALID_ARGUMENT, "mesh 1 does not exist");

  tessera_material_desc md;
  tessera_material_desc_init(&md);
  md.base_color_texture = 3;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "base_color_texture 3 does not exist");
  md.base_color_texture = -1;
  md.normal_texture = 2;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "normal_texture 2 does not exist");
  md.normal_texture = -1;
  md.normal_texcoord = 2;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "normal_texcoord 2 must be 0 or 1");
  md.normal_texcoord = 0;
  md.projected = 2;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "projected 2 must be 0 or 1");
  md.projected = 0;
  md.alpha_mode = 9;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "alpha_mode 9");
  md.alpha_mode = TESSERA_ALPHA_OPAQUE;
  CHECK_FAILS(tessera_scene_set_material(s, 6, &md), TESSERA_ERROR_INVALID_ARGUMENT, "material 6 does not exist");

  tessera_texture_desc td;
  tessera_texture_desc_init(&td);
  td.width = td.height = 2;
  CHECK_FAILS(tessera_scene_add_texture(s, &td, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "pixels is null");
  const uint8_t px[2 * 2 * 4] = {0};
  td.pixels = px;
  td.row_stride = 4;
  CHECK_FAILS(tessera_scene_add_texture(s, &td, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "row_stride 4 is less than");
  td.row_stride = 0;
  int32_t tex = -1;
  CHECK_OK(tessera_scene_add_texture(s, &td, &tex));
  CHECK_EQ_INT(tex, 0);
  CHECK_FAILS(tessera_scene_set_texture(s, 1, &td), TESSERA_ERROR_INVALID_ARGUMENT, "texture 1 does not exist");

  tessera_light l;
  tessera_light_init(&l);
  l.type = TESSERA_LIGHT_DIRECTIONAL;
  l.direction[2] = 0.0f;
  CHECK_FAILS(tessera_scene_add_light(s, &l, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "zero direction");
  l.type = 3;
  CHECK_FAILS(tessera_scene_add_light(s, &l, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "light type 3");
  tessera_light_init(&l);
  CHECK_FAILS(tessera_scene_set_light(s, 0, &l), TESSERA_ERROR_INVALID_ARGUMENT, "light 0 does not exist");
  CHECK_FAILS(tessera_scene_frame_camera(s, 0.0f, &bad_cam), TESSERA_ERROR_INVALID_ARGUMENT, "fovy");

  /* Files. */
  tessera_scene_info before, after;
  tessera_scene_info_init(&before);
  tessera_scene_info_init(&after);
  CHECK_OK(tessera_scene_get_info(s, &before));
  global.calls = 0;
  CHECK_FAILS(tessera_scene_load_gltf(s, "/nonexistent/model.gltf", NULL), TESSERA_ERROR_FILE, "/nonexistent/model.gltf");
  CHECK_EQ_INT(global.calls, 1);
  CHECK(strstr(global.last, "/nonexistent/model.gltf") != NULL);
  CHECK_OK(tessera_scene_get_info(s, &after));
  CHECK_EQ_INT(after.mesh_count, before.mesh_count); /* unchanged on error */
  CHECK_EQ_INT(after.material_count, before.material_count);
  CHECK_FAILS(tessera_scene_load_gltf(s, NULL, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "path is NULL");
  CHECK_FAILS(tessera_write_png("/nonexistent/dir/x.png", &fb), TESSERA_ERROR_FILE, "/nonexistent/dir/x.png");
  CHECK_FAILS(tessera_write_png(NULL, &fb), TESSERA_ERROR_INVALID_ARGUMENT, "path is NULL");
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  {
    char path[256];
    const char* tmp = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/tessera_c_api_test_%ld_%ld.png", tmp ? tmp : "/tmp", (long)time(NULL),
             (long)clock());
    CHECK_OK(tessera_write_png(path, &fb));
    FILE* f = fopen(path, "rb");
    unsigned char sig[8] = {0};
    CHECK(f != NULL);
    if (f) {
      CHECK(fread(sig, 1, 8, f) == 8);
      fclose(f);
    }
    CHECK(memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
    remove(path);
  }
  tessera_renderer_destroy(r);

  /* Out of memory, and a renderer re-entered from its allocator while rendering. */
  TestAllocator a;
  memset(&a, 0, sizeof a);
  a.fail = 1;
  tessera_renderer_desc_init(&rd);
  rd.allocate = testAllocate;
  rd.deallocate = testDeallocate;
  rd.allocator_user = &a;
  CHECK_OK(tessera_renderer_create(&rd, &r));
  fb = frame();
  CHECK_FAILS(tessera_render(r, s, &cam, NULL, &fb), TESSERA_ERROR_OUT_OF_MEMORY, "out of memory");
  tessera_renderer_destroy(r);
  CHECK_EQ_INT(a.live, 0);
  memset(&a, 0, sizeof a);
  CHECK_OK(tessera_renderer_create(&rd, &r));
  a.renderer = r;
  a.scene = s;
  fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  CHECK(a.reentered);
  CHECK(a.reentry == TESSERA_ERROR_BUSY);
  uint64_t bytes = 0;
  CHECK_OK(tessera_renderer_memory_bytes(r, &bytes));
  CHECK(bytes > 0);
  CHECK(a.live > 0);
  CHECK_OK(tessera_renderer_release_memory(r));
  CHECK_OK(tessera_renderer_memory_bytes(r, &bytes));
  CHECK_EQ_INT(bytes, 0);
  CHECK_EQ_INT(a.live, 0);
  tessera_renderer_destroy(r);
  tessera_renderer_destroy(NULL);
  tessera_scene_destroy(NULL);
  tessera_scene_destroy(s);
  tessera_set_log_callback(NULL, NULL);
  printf("errors: every error path returned its code and a message naming the cause\n");
}

/* tessera_frame_memory_alloc: zeroed, 64-byte aligned; a 1280x720 demo frame rendered into it
 * (written by streaming stores) equals the same frame in malloc'd memory at an odd address. */
static void testFrameMemory(tessera_renderer* r) {
  uint8_t* none = (uint8_t*)1;
  CHECK_OK(tessera_frame_memory_alloc(0, &none));
  CHECK(none == NULL);
  CHECK_FAILS(tessera_frame_memory_alloc(16, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "out is NULL");
  tessera_frame_memory_free(NULL);
  enum { FW = 1280, FH = 720 };
  const size_t bytes = (size_t)FW * FH * 4;
  uint8_t* mem = NULL;
  CHECK_OK(tessera_frame_memory_alloc(bytes, &mem));
  if (!mem) return;
  CHECK((uintptr_t)mem % 64 == 0);
  size_t nonzero = 0;
  for (size_t i = 0; i < bytes; ++i) nonzero += mem[i] != 0;
  CHECK_EQ_INT((int)nonzero, 0);
  uint8_t* plain = (uint8_t*)malloc(bytes + 1);
  tessera_scene* s = newScene();
  tessera_camera cam;
  tessera_camera_init(&cam);
  CHECK_OK(tessera_scene_load_demo(s, &cam));
  tessera_framebuffer fb;
  tessera_framebuffer_init(&fb);
  fb.width = FW;
  fb.height = FH;
  fb.row_stride = (size_t)FW * 4;
  fb.color = mem;
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  fb.color = plain + 1;
  CHECK_OK(tessera_render(r, s, &cam, NULL, &fb));
  CHECK(memcmp(mem, plain + 1, bytes) == 0);
  tessera_scene_destroy(s);
  free(plain);
  tessera_frame_memory_free(mem);
}

static void testVersion(void) {
  CHECK_EQ_INT(tessera_version(), TESSERA_VERSION);
  char want[32];
  snprintf(want, sizeof want, "%d.%d.%d", TESSERA_VERSION_MAJOR, TESSERA_VERSION_MINOR, TESSERA_VERSION_PATCH);
  CHECK(strcmp(tessera_version_string(), want) == 0);
  CHECK(strcmp(tessera_status_name(TESSERA_ERROR_BUSY), "TESSERA_ERROR_BUSY") == 0);
  CHECK(strcmp(tessera_status_name((tessera_status)77), "unknown status") == 0);
}

/* A linear (not sRGB) RGBA8 texture of w x h texels; returns its index. */
static int32_t addLinearTexture(tessera_scene* s, const uint8_t* pixels, int32_t w, int32_t h) {
  tessera_texture_desc td;
  tessera_texture_desc_init(&td);
  td.pixels = pixels;
  td.width = w;
  td.height = h;
  td.srgb = 0;
  td.mips_in_linear_light = 0;
  int32_t tex = -1;
  CHECK_OK(tessera_scene_add_texture(s, &td, &tex));
  return tex;
}

/* The mesh desc of the quad [-0.5, 0.5]^2 at z = 0 (two triangles) with `material`. */
static tessera_mesh_desc quadDesc(int32_t material) {
  static const float quad[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  static const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
  tessera_mesh_desc m;
  tessera_mesh_desc_init(&m);
  m.vertex_count = 4;
  m.positions = quad;
  m.indices = idx;
  m.index_count = 6;
  m.material = material;
  return m;
}

/* Adds material md, the quad with it (uv0 u along +x and v down, normals +z) as one instance,
 * and a directional light along +z. */
static void addMaterialQuad(tessera_scene* s, const tessera_material_desc* md) {
  int32_t material = -1;
  CHECK_OK(tessera_scene_add_material(s, md, &material));
  static const float uv[] = {0, 1, 1, 1, 1, 0, 0, 0};
  static const float up[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  tessera_mesh_desc m = quadDesc(material);
  m.normals = up;
  m.uv0 = uv;
  int32_t mesh = -1;
  CHECK_OK(tessera_scene_add_mesh(s, &m, &mesh));
  CHECK_OK(tessera_scene_add_instance(s, mesh, NULL, NULL));
  addDirectional(s, 0, 0, 1, 1.0f);
}

/* ---- A normal map through the C ABI: a quad with uv (u along +x, v down: the image's up is
 * +y) and no tangents, whose material's 1x1 map tilts the normal along u; one directional
 * light along +z gives N.L = the tilted normal's z. normal_maps = 0 ignores the map. */
static void testNormalMap(tessera_renderer* r) {
  tessera_scene* s = newScene();
  const uint8_t texel[4] = {230, 128, 200, 255};
  const int32_t tex = addLinearTexture(s, texel, 1, 1);
  const float albedo[4] = {0.5f, 0.25f, 0.75f, 1.0f};
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  memcpy(md.base_color, albedo, sizeof albedo);
  md.normal_texture = tex;
  addMaterialQuad(s, &md);
  const double ka = 0.1, kd = 0.8;
  const double x = 230 / 255.0 * 2 - 1, y = 128 / 255.0 * 2 - 1, z = 200 / 255.0 * 2 - 1;
  const double ndotl = z / sqrt(x * x + y * y + z * z);
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.srgb = 0;
  fs.ks = 0.0f;
  const tessera_camera cam = orthoCamera();
  for (int maps = 1; maps >= 0; --maps) {
    fs.normal_maps = maps;
    int want[3];
    for (int c = 0; c < 3; ++c) want[c] = expectedByte(ka * albedo[c] + albedo[c] * kd * (maps ? ndotl : 1.0));
    tessera_framebuffer fb = frame();
    CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
    int bad = 0;
    for (int py = 4; py < 12; ++py)
      for (int px = 4; px < 12; ++px) {
        const uint8_t* p = pixel(px, py);
        if ((p[0] != want[0] || p[1] != want[1] || p[2] != want[2]) && bad++ < 3)
          fprintf(stderr, "normal map %d: pixel (%d,%d) = %d %d %d, want %d %d %d\n", maps, px, py, p[0], p[1], p[2],
                  want[0], want[1], want[2]);
      }
    CHECK_EQ_INT(bad, 0);
  }
  tessera_scene_destroy(s);
}

/* ---- A shininess map through the C ABI: the quad (uv as above) facing the light along +z
 * and the eye at (0, 0, 5), so R = +z and R.V = 5 / |eye - p| at every pixel; a 2x1 map
 * (nearest, clamped) whose G is 255 on the left half and 64 on the right gives the exponent
 * n = 32 * G / 255 there (channel 1, bias 0, scale 1). */
static void testShininessMap(tessera_renderer* r) {
  tessera_scene* s = newScene();
  const uint8_t texels[8] = {0, 255, 0, 255, 0, 64, 0, 255};
  const int32_t tex = addLinearTexture(s, texels, 2, 1);
  const float albedo[4] = {0.3f, 0.2f, 0.1f, 1.0f};
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  memcpy(md.base_color, albedo, sizeof albedo);
  md.shininess_texture = tex;
  md.shininess_channel = 1;
  md.wrap_s = md.wrap_t = TESSERA_WRAP_CLAMP_TO_EDGE;
  md.mag_linear = md.min_linear = 0;
  md.mip_filter = TESSERA_MIP_NONE;
  addMaterialQuad(s, &md);
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.srgb = 0;
  fs.ka = 0.1f;
  fs.kd = 0.2f;
  fs.ks = 0.7f;
  fs.shininess = 32.0f;
  const tessera_camera cam = orthoCamera();
  tessera_framebuffer fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
  int bad = 0, far_from_uniform = 0;
  for (int py = 4; py < 12; ++py)
    for (int px = 4; px < 12; ++px) {
      double x, y;
      centre(px, py, &x, &y);
      const double rdotv = 5.0 / sqrt(x * x + y * y + 25.0), n = px < 8 ? 32.0 : 32.0 * 64.0 / 255.0;
      const uint8_t* p = pixel(px, py);
      for (int c = 0; c < 3; ++c) {
        const double want = 255.0 * (0.1 * albedo[c] + albedo[c] * 0.2 + 0.7 * pow(rdotv, n));
        const double uniform = 255.0 * (0.1 * albedo[c] + albedo[c] * 0.2 + 0.7 * pow(rdotv, 32.0));
        far_from_uniform += fabs(p[c] - uniform) > 3.0;
        if (fabs(p[c] - want) > 0.51 && bad++ < 3)
          fprintf(stderr, "shininess map: pixel (%d,%d) channel %d = %d, want %.3f\n", px, py, c, p[c], want);
      }
    }
  CHECK_EQ_INT(bad, 0);
  CHECK(far_from_uniform >= 24); /* the right half's exponent shows */
  md.shininess_texture = 5;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT,
              "shininess_texture 5 does not exist");
  md.shininess_texture = tex;
  md.shininess_channel = 4;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT,
              "shininess_channel 4 must be 0..3 (RGBA)");
  md.shininess_channel = 0;
  md.shininess_texcoord = 2;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT,
              "shininess_texcoord 2 must be 0 or 1");
  md.shininess_texcoord = 0;
  md.shininess_scale = INFINITY;
  CHECK_FAILS(tessera_scene_add_material(s, &md, NULL), TESSERA_ERROR_INVALID_ARGUMENT,
              "shininess_bias or shininess_scale is not finite");
  tessera_scene_destroy(s);
}

/* Renders s (linear colour, no specular) and counts the pixel channels of the quad's four
 * quarters (top left, top right, bottom left, bottom right: texels[0..3]) that are zero
 * where their texel's is not, or not where it is. */
static int quarterMismatches(tessera_renderer* r, tessera_scene* s, const uint8_t* texels, const char* what) {
  tessera_frame_settings fs;
  tessera_frame_settings_init(&fs);
  fs.srgb = 0;
  fs.ks = 0.0f;
  const tessera_camera cam = orthoCamera();
  tessera_framebuffer fb = frame();
  CHECK_OK(tessera_render(r, s, &cam, &fs, &fb));
  int bad = 0;
  for (int py = 4; py < 12; ++py)
    for (int px = 4; px < 12; ++px) {
      const uint8_t* texel = texels + 4 * ((py >= 8) * 2 + (px >= 8));
      const uint8_t* p = pixel(px, py);
      for (int c = 0; c < 3; ++c)
        if ((p[c] != 0) != (texel[c] != 0) && bad++ < 3)
          fprintf(stderr, "%s: pixel (%d,%d) = %d %d %d, want the texel %d %d %d\n", what, px, py, p[0], p[1], p[2],
                  texel[0], texel[1], texel[2]);
    }
  return bad;
}

/* ---- Generated uv through the C ABI: the quad [-0.5, 0.5]^2 without uv, planar mapping
 * (fitted: x to u, y up the image), a 2x2 texture sampled nearest: each quarter of the quad
 * shows its texel (red, green / blue, white from the top left). Then the same uv from a
 * projector, s = x + 1/2, t = 1/2 - y, q = 1. */
static void testGeneratedUv(tessera_renderer* r, int projected) {
  tessera_scene* s = newScene();
  const uint8_t texels[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  const int32_t tex = addLinearTexture(s, texels, 2, 2);
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  md.base_color_texture = tex;
  md.mag_linear = md.min_linear = 0;
  md.mip_filter = TESSERA_MIP_NONE;
  md.projected = projected;
  md.projector[5] = -1.0f;
  md.projector[12] = md.projector[13] = 0.5f;
  int32_t material = -1;
  CHECK_OK(tessera_scene_add_material(s, &md, &material));
  tessera_mesh_desc m = quadDesc(material);
  m.uv0_mapping = projected ? TESSERA_UV_GIVEN : TESSERA_UV_PLANAR;
  int32_t mesh = -1;
  CHECK_OK(tessera_scene_add_mesh(s, &m, &mesh));
  CHECK_OK(tessera_scene_add_instance(s, mesh, NULL, NULL));
  addDirectional(s, 0, 0, 1, 1.0f);
  CHECK_EQ_INT(quarterMismatches(r, s, texels, projected ? "projected uv" : "generated uv"), 0);
  m.uv0_mapping = 7;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "uv0_mapping 7 is not a TESSERA_UV_*");
  m.uv0_mapping = TESSERA_UV_SPHERICAL;
  const float uv[8] = {0};
  m.uv0 = uv;
  CHECK_FAILS(tessera_scene_add_mesh(s, &m, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "uv0 is given and uv0_mapping generates it");
  tessera_scene_destroy(s);
}

/* ---- A volume texture through the C ABI: 2x2x2 texels, slice 0 black and slice 1 the four
 * colours of testGeneratedUv; the projector reads (s, t, r) = (x + 1/2, 1/2 - y, 3/4): slice 1
 * (nearest), each quarter of the quad its texel. */
static void testVolumeTexture(tessera_renderer* r) {
  tessera_scene* s = newScene();
  uint8_t texels[32] = {0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255,
                        255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  tessera_texture_desc td;
  tessera_texture_desc_init(&td);
  td.pixels = texels;
  td.width = td.height = td.depth = 2;
  td.srgb = 0;
  int32_t tex = -1;
  CHECK_OK(tessera_scene_add_texture(s, &td, &tex));
  tessera_material_desc md;
  tessera_material_desc_init(&md);
  md.base_color_texture = tex;
  md.mag_linear = md.min_linear = 0;
  md.wrap_r = TESSERA_WRAP_CLAMP_TO_EDGE;
  md.projector[12] = md.projector[13] = 0.5f;
  md.projector[5] = -1.0f;
  md.projector[14] = 0.75f;
  addMaterialQuad(s, &md);
  CHECK_EQ_INT(quarterMismatches(r, s, texels + 16, "volume"), 0);
  td.depth = 4096;
  CHECK_FAILS(tessera_scene_add_texture(s, &td, NULL), TESSERA_ERROR_INVALID_ARGUMENT, "depth 4096 is outside 0..2048");
  tessera_scene_destroy(s);
}

int main(void) {
  testVersion();
  const char* paths[] = {"fast", "reference"};
  for (int path = 0; path < 2; ++path) {
    tessera_renderer_desc rd;
    tessera_renderer_desc_init(&rd);
    rd.path = path == 0 ? TESSERA_PATH_FAST : TESSERA_PATH_REFERENCE;
    rd.threads = 2;
    rd.tile_size = 8;
    tessera_renderer* r = NULL;
    CHECK_OK(tessera_renderer_create(&rd, &r));
    if (!r) break;
    printf("-- %s path\n", paths[path]);
    testDiffuseQuad(r);
    testSpecularTriangle(r);
    testNormalMap(r);
    testShininessMap(r);
    testVolumeTexture(r);
    testGeneratedUv(r, 0);
    testGeneratedUv(r, 1);
    testStructSizes(r);
    testFrameMemory(r);
    tessera_renderer_destroy(r);
  }
  testErrors();
  printf("%d checks, %d failures\n", g_checks, g_failures);
  return g_failures ? 1 : 0;
}
