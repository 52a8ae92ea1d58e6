/* tessera/tessera.h — the C ABI of tessera: a CPU rasterizer that draws scenes (built from
 * the application's arrays or loaded from glTF 2.0 files) into memory the application owns,
 * with the same bytes on every instruction set and thread count. Valid C11 and C++; link
 * libtessera.so (or libtessera.a plus its dependencies: `pkg-config --static --libs tessera`).
 * Everything here mirrors the C++ API (renderer.h, scene.h, render.h, gltf.h) call for call.
 *
 * A complete frame (error checks shortened; each call returns a tessera_status):
 *
 *   #include <tessera/tessera.h>
 *
 *   tessera_scene* scene = NULL;
 *   tessera_scene_create(&scene);
 *   const float positions[] = {-1, -1, 0,  1, -1, 0,  0, 1, 0};
 *   tessera_mesh_desc tri;
 *   tessera_mesh_desc_init(&tri);                  // struct_size and defaults
 *   tri.vertex_count = 3;
 *   tri.positions = positions;                     // normals: generated when NULL
 *   int32_t mesh = -1;
 *   tessera_scene_add_mesh(scene, &tri, &mesh);
 *   tessera_scene_add_instance(scene, mesh, NULL, NULL);  // NULL matrix: identity
 *   tessera_light light;
 *   tessera_light_init(&light);                    // white point light...
 *   light.position[2] = 3.0f;                      // ...at (0, 0, 3)
 *   tessera_scene_add_light(scene, &light, NULL);
 *
 *   tessera_renderer* renderer = NULL;
 *   tessera_renderer_create(NULL, &renderer);      // NULL: all threads, best ISA
 *   static uint8_t pixels[480][640 * 4];           // the caller's memory
 *   tessera_framebuffer fb;
 *   tessera_framebuffer_init(&fb);
 *   fb.color = &pixels[0][0]; fb.width = 640; fb.height = 480; fb.row_stride = 640 * 4;
 *   tessera_camera camera;
 *   tessera_scene_frame_camera(scene, 45.0f, &camera);  // or fill one yourself
 *   if (tessera_render(renderer, scene, &camera, NULL, &fb) != TESSERA_OK)
 *     fprintf(stderr, "%s\n", tessera_last_error());
 *   tessera_write_png("frame.png", &fb);
 *   tessera_renderer_destroy(renderer);
 *   tessera_scene_destroy(scene);
 *
 * Conventions (as the C++ API): right-handed world, y up; counter-clockwise triangles are
 * front faces; matrices are 16 floats, column-major (OpenGL / glm); colours linear RGB; the
 * framebuffer's row 0 is the top of the image; depth in [0, 1], cleared to 1.
 *
 * Descriptor structs: every struct starts with `uint32_t struct_size`. Initialise each one
 * with its tessera_*_init() (inline, below: it writes sizeof the struct as this header knows
 * it and the documented defaults), then set the fields you need. The library accepts the
 * struct of an older, smaller header: fields beyond struct_size take their defaults;
 * struct_size must cover at least the fields marked "required" (else
 * TESSERA_ERROR_STRUCT_SIZE). A larger struct from a newer header is accepted when the fields
 * this library does not know are all zero. Output structs are written up to struct_size.
 *
 * Errors: every call returns TESSERA_OK or an error code; on error the message (naming the
 * cause: the argument, the index, the file) is available from tessera_last_error() on the
 * same thread, and is passed to the log callbacks. No call throws or aborts on bad input;
 * out-of-memory is reported as TESSERA_ERROR_OUT_OF_MEMORY. Output arguments are left
 * unchanged on error unless said otherwise. Indices are int32_t, counted from 0 in the
 * order items were added.
 *
 * Ownership and lifetimes: create/destroy pairs own objects; destroy accepts NULL. The
 * library copies every array and string it is given (mesh arrays, pixels, names, paths)
 * before the call returns, except the framebuffer, which it writes only during
 * tessera_render(), and allocator/log user pointers, which must stay valid while used.
 *
 * Memory: scene calls allocate with the C++ heap. A renderer's scratch memory comes from its
 * allocator hooks (or the heap), is reused from frame to frame — steady rendering allocates
 * nothing — and is freed by tessera_renderer_release_memory() or destroy.
 *
 * Thread safety:
 *  - Different renderers may render concurrently in different threads, each into its own
 *    framebuffer, also from the same scene: rendering only reads the scene.
 *  - One renderer renders one frame at a time: a concurrent tessera_render() on a renderer
 *    that is rendering fails with TESSERA_ERROR_BUSY. Other calls on a renderer must not
 *    overlap its tessera_render().
 *  - A scene must not be modified (any tessera_scene_* call that is not const) while it is
 *    being rendered or modified by another thread; const calls may run concurrently.
 *  - tessera_last_error() is per thread; tessera_set_log_callback() may be called anytime.
 */
#ifndef TESSERA_TESSERA_H_
#define TESSERA_TESSERA_H_

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "tessera/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Version, status codes, errors ------------------------------------------------------ */

/* The loaded library's version, TESSERA_VERSION_ENCODE(major, minor, patch) (export.h), and
 * as the string "major.minor.patch" (static storage). */
TESSERA_API uint32_t tessera_version(void);
TESSERA_API const char* tessera_version_string(void);

typedef enum tessera_status {
  TESSERA_OK = 0,
  TESSERA_ERROR_INVALID_ARGUMENT = 1, /* a null pointer, a value out of range, a bad index */
  TESSERA_ERROR_STRUCT_SIZE = 2,      /* a descriptor's struct_size is not acceptable */
  TESSERA_ERROR_OUT_OF_MEMORY = 3,    /* the heap or the renderer's allocator failed */
  TESSERA_ERROR_UNSUPPORTED = 4,      /* an instruction set this CPU or build lacks */
  TESSERA_ERROR_FILE = 5,             /* a file cannot be read, parsed or written */
  TESSERA_ERROR_BUSY = 6,             /* the renderer is already rendering a frame */
  TESSERA_ERROR_INTERNAL = 7          /* an unexpected failure (please report it) */
} tessera_status;

/* The name of a status code ("TESSERA_OK", ...; "unknown status" for other values). */
TESSERA_API const char* tessera_status_name(tessera_status status);

/* The message of the most recent failed call on the calling thread ("" if none has failed).
 * Successful calls leave it as it is. Valid until the next failing call on this thread. */
TESSERA_API const char* tessera_last_error(void);

typedef enum tessera_log_level {
  TESSERA_LOG_ERROR = 0,   /* a call failed; the message is also tessera_last_error() */
  TESSERA_LOG_WARNING = 1  /* e.g. a glTF feature that was skipped */
} tessera_log_level;

/* A log callback: called on the thread of the call that reports, before it returns;
 * `message` is valid only during the callback. It must not call back into tessera. */
typedef void (*tessera_log_callback)(void* user, tessera_log_level level, const char* message);

/* Process-wide callback: receives every error of every call and every warning (NULL
 * removes it). A renderer's own callback (tessera_renderer_desc) is called as well. */
TESSERA_API void tessera_set_log_callback(tessera_log_callback callback, void* user);

/* The fast path's instruction sets this build has and this CPU runs, best first, as
 * comma-separated names ("avx3_dl,avx3,avx2,sse4,ssse3,scalar"; static storage). */
TESSERA_API const char* tessera_available_isas(void);

/* ---- Enumerations (int32_t fields of the structs below) --------------------------------- */

enum { TESSERA_PATH_FAST = 0, TESSERA_PATH_REFERENCE = 1 };
enum { TESSERA_SHADING_FLAT = 0, TESSERA_SHADING_GOURAUD = 1, TESSERA_SHADING_PHONG = 2 };
enum { TESSERA_CULL_AUTO = 0, TESSERA_CULL_BACK = 1, TESSERA_CULL_NONE = 2 };
enum {
  TESSERA_FILTER_FILE = 0, /* each texture's own sampler */
  TESSERA_FILTER_NEAREST = 1,
  TESSERA_FILTER_BILINEAR = 2,
  TESSERA_FILTER_TRILINEAR = 3
};
enum { TESSERA_FORMAT_RGBA8 = 0, TESSERA_FORMAT_BGRA8 = 1 };
enum { TESSERA_LIGHT_POINT = 0, TESSERA_LIGHT_DIRECTIONAL = 1 };
enum { TESSERA_WRAP_REPEAT = 0, TESSERA_WRAP_CLAMP_TO_EDGE = 1, TESSERA_WRAP_MIRRORED_REPEAT = 2 };
enum { TESSERA_MIP_NONE = 0, TESSERA_MIP_NEAREST = 1, TESSERA_MIP_LINEAR = 2 };
enum { TESSERA_ALPHA_OPAQUE = 0, TESSERA_ALPHA_MASK = 1, TESSERA_ALPHA_BLEND = 2 };
/* tessera_mesh_desc.uv0_mapping: uv0 as given, or generated (tessera::generateUvs). */
enum { TESSERA_UV_GIVEN = 0, TESSERA_UV_PLANAR = 1, TESSERA_UV_CYLINDRICAL = 2, TESSERA_UV_SPHERICAL = 3 };

/* ---- Renderer ---------------------------------------------------------------------------- */

typedef struct tessera_renderer tessera_renderer;
typedef struct tessera_scene tessera_scene;

/* Scratch-memory hooks: allocate returns NULL when it cannot (the frame then fails with
 * TESSERA_ERROR_OUT_OF_MEMORY); each block goes back to deallocate with its size and
 * alignment. Called from the threads that render with the renderer, never concurrently for
 * one renderer. */
typedef void* (*tessera_allocate_fn)(void* user, size_t bytes, size_t alignment);
typedef void (*tessera_deallocate_fn)(void* user, void* ptr, size_t bytes, size_t alignment);

typedef struct tessera_renderer_desc {
  uint32_t struct_size;              /* required */
  int32_t path;                      /* TESSERA_PATH_FAST (default) or _REFERENCE (the oracle) */
  const char* isa;                   /* NULL or "best" (default): the best this CPU runs; or
                                        exactly one of tessera_available_isas() */
  int32_t tile_size;                 /* 64: a power of two in 8..256 */
  int32_t threads;                   /* 0 (default) = all hardware threads; 1..1024 */
  tessera_allocate_fn allocate;      /* both NULL (default) = the heap; else both set */
  tessera_deallocate_fn deallocate;
  void* allocator_user;
  tessera_log_callback log_callback; /* this renderer's errors (its creation's too, once this
                                        struct was readable); NULL = none */
  void* log_user;
} tessera_renderer_desc;

/* Per-frame settings (NULL in tessera_render: the defaults). */
typedef struct tessera_frame_settings {
  uint32_t struct_size;           /* required */
  int32_t shading;                /* TESSERA_SHADING_PHONG */
  int32_t cull;                   /* TESSERA_CULL_AUTO: back faces unless double-sided */
  int32_t filter;                 /* TESSERA_FILTER_FILE */
  int32_t force_repeat_trilinear; /* 0; 1: REPEAT + trilinear everywhere (the peer's default) */
  int32_t srgb;                   /* 1: sRGB-correct colour; 0: no conversion at all */
  float ka, kd, ks, shininess;    /* Phong coefficients: 0.1, 0.8, 0.5, 32 */
  int32_t normal_maps;            /* 1: Phong shading applies materials' normal maps; 0: ignored */
} tessera_frame_settings;

/* A framebuffer in the caller's memory; the renderer writes every pixel of it. */
typedef struct tessera_framebuffer {
  uint32_t struct_size;    /* required */
  uint8_t* color;          /* required: height rows of row_stride bytes */
  int32_t width, height;   /* required: 1..16384 */
  size_t row_stride;       /* required: bytes, >= 4 * width */
  int32_t format;          /* TESSERA_FORMAT_RGBA8 (default) or _BGRA8; alpha is 255 */
  float* depth;            /* NULL (default) or width*height floats (4-byte aligned) */
  size_t depth_row_stride; /* bytes, >= 4 * width when depth is set */
} tessera_framebuffer;

typedef struct tessera_camera {
  uint32_t struct_size;  /* required */
  float eye[3];          /* (0, 0, 3) */
  float target[3];       /* (0, 0, 0) */
  float up[3];           /* (0, 1, 0) */
  float fovy_degrees;    /* 45: vertical field of view, in (0, 180) */
  float znear, zfar;     /* 0.03, 30: 0 < znear < zfar */
  /* 0 (default): the fields above. 1: `view` and `projection` (GL clip space) are used
   * instead; the eye used for lighting is inverse(view)'s translation. */
  int32_t use_matrices;
  float view[16];        /* identity */
  float projection[16];  /* identity */
} tessera_camera;

/* Statistics of a frame. */
typedef struct tessera_stats {
  uint32_t struct_size;       /* required (of the caller's struct; written up to it) */
  uint64_t triangles_in;      /* submitted */
  uint64_t triangles_culled;  /* back-facing, degenerate, non-finite or off-screen */
  uint64_t triangles_clipped; /* crossing the near/far plane or the guard band */
  uint64_t triangles_drawn;   /* after clipping */
  uint64_t pixels_shaded;     /* fragments that passed the depth (and alpha) test */
  uint64_t tiles_touched;     /* fast path */
  double milliseconds;        /* the whole frame, wall clock */
  double prepare_ms, geometry_ms, setup_ms, raster_ms, resolve_ms; /* per stage */
  uint64_t memory_bytes;      /* scratch memory held after the frame */
  int32_t path;               /* TESSERA_PATH_* that ran */
  int32_t threads;            /* threads that ran the frame */
  const char* isa;            /* the instruction set that ran ("best" for the reference
                                 path); static storage */
} tessera_stats;

/* Creates a renderer from `desc` (NULL: the defaults) into *out (set to NULL on error).
 * Errors: INVALID_ARGUMENT for a bad field (the message names it), STRUCT_SIZE,
 * UNSUPPORTED for an instruction set this CPU or build lacks (the message lists those
 * available), OUT_OF_MEMORY. Allocates the renderer only; the first frame allocates its
 * scratch memory and starts its worker threads. */
TESSERA_API tessera_status tessera_renderer_create(const tessera_renderer_desc* desc,
                                                   tessera_renderer** out);
/* Frees the renderer, its scratch memory and its threads. NULL is ignored. */
TESSERA_API void tessera_renderer_destroy(tessera_renderer* renderer);

/* Clears `fb` and draws `scene` seen by `camera` (required) with `settings` (NULL: the
 * defaults). The same bytes as the C++ Renderer::render and tessera::render. Errors
 * (nothing is written): INVALID_ARGUMENT for a bad framebuffer, camera, setting or scene
 * reference (the message names the index), OUT_OF_MEMORY, BUSY. */
TESSERA_API tessera_status tessera_render(tessera_renderer* renderer, const tessera_scene* scene,
                                          const tessera_camera* camera,
                                          const tessera_frame_settings* settings,
                                          const tessera_framebuffer* fb);

/* The statistics of the renderer's last successful frame (zeros before the first). */
TESSERA_API tessera_status tessera_renderer_last_stats(const tessera_renderer* renderer,
                                                       tessera_stats* out);
/* Bytes of scratch memory the renderer holds now. */
TESSERA_API tessera_status tessera_renderer_memory_bytes(const tessera_renderer* renderer,
                                                         uint64_t* out);
/* Frees the scratch memory and worker threads now; the next frame allocates them again. */
TESSERA_API tessera_status tessera_renderer_release_memory(tessera_renderer* renderer);

/* Memory for a framebuffer (optional: any memory works): zero-filled, 64-byte aligned and, on
 * Linux, on transparent huge pages from 2 MiB up (tessera::FrameMemory of render.h: at
 * 1920x1080 each row of a tile is on its own 4 KiB page). *out = NULL for 0 bytes;
 * OUT_OF_MEMORY when the heap cannot. Free it with tessera_frame_memory_free (NULL is fine). */
TESSERA_API tessera_status tessera_frame_memory_alloc(size_t bytes, uint8_t** out);
TESSERA_API void tessera_frame_memory_free(uint8_t* memory);

/* Writes an RGBA8 (or BGRA8, converted) framebuffer as an 8-bit RGBA PNG file. */
TESSERA_API tessera_status tessera_write_png(const char* path, const tessera_framebuffer* fb);

/* ---- Scenes ------------------------------------------------------------------------------ */

/* A triangle list in the application's memory (copied by the call that takes it). Each
 * attribute is `*_stride` bytes from one vertex to the next (0 = tightly packed), so
 * interleaved vertex buffers work as they are. */
typedef struct tessera_mesh_desc {
  uint32_t struct_size;      /* required */
  uint32_t vertex_count;     /* required: >= 1 */
  const float* positions;    /* required: 3 floats per vertex */
  size_t positions_stride;
  const float* normals;      /* 3 floats; NULL: generated (may split vertices at creases) */
  size_t normals_stride;
  const float* tangents;     /* 4 floats (xyz, handedness); optional */
  size_t tangents_stride;
  const float* uv0;          /* 2 floats; optional */
  size_t uv0_stride;
  const float* uv1;          /* 2 floats; optional */
  size_t uv1_stride;
  const float* colors;       /* 4 floats, linear RGBA; optional */
  size_t colors_stride;
  const uint32_t* indices;   /* 3 per triangle, each < vertex_count; NULL: vertices in order */
  size_t index_count;
  int32_t material;          /* -1 (default material) or an added material */
  float crease_degrees;      /* 60: for generated normals (180 = fully smooth) */
  const char* name;          /* NULL or the mesh's name */
  int32_t uv0_mapping;       /* TESSERA_UV_GIVEN; _PLANAR, _CYLINDRICAL, _SPHERICAL: uv0 (then NULL)
                                generated, fitted to the mesh's bounding box (may copy vertices) */
} tessera_mesh_desc;

typedef struct tessera_material_desc {
  uint32_t struct_size;       /* required */
  float base_color[4];        /* (1, 1, 1, 1): linear RGBA factor */
  int32_t base_color_texture; /* -1 (none) or an added texture */
  int32_t texcoord;           /* 0: uv0, 1: uv1 */
  int32_t wrap_s, wrap_t;     /* TESSERA_WRAP_REPEAT */
  int32_t mag_linear;         /* 1: bilinear magnification; 0: nearest */
  int32_t min_linear;         /* 1: linear within a mip level; 0: nearest */
  int32_t mip_filter;         /* TESSERA_MIP_LINEAR (with min_linear: trilinear) */
  int32_t double_sided;       /* 0: back faces culled (TESSERA_CULL_AUTO) */
  int32_t alpha_mode;         /* TESSERA_ALPHA_OPAQUE */
  float alpha_cutoff;         /* 0.5 (TESSERA_ALPHA_MASK) */
  const char* name;           /* NULL or a name */
  int32_t normal_texture;     /* -1 (none) or an added texture (linear, srgb 0): tangent-space
                                 normal map, read with the sampler fields above; meshes added
                                 later without tangents get generated ones */
  int32_t normal_texcoord;    /* 0: uv0, 1: uv1 */
  float normal_scale;         /* 1: scales the map's x and y */
  int32_t projected;          /* 0; 1: base_color_texture is projected: sampled at (s/q, t/q),
                                 (s, t, r, q) = projector * (world position, 1), per pixel */
  float projector[16];        /* column-major 4x4; identity */
  int32_t shininess_texture;  /* -1 (none) or an added texture (linear, srgb 0), read with the
                                 sampler fields above: Phong shading's exponent per pixel,
                                 n = shininess * max(shininess_bias + shininess_scale * c, 0),
                                 c the texel's channel shininess_channel in [0, 1] */
  int32_t shininess_texcoord; /* 0: uv0, 1: uv1 */
  int32_t shininess_channel;  /* 0..3: R, G, B, A; 0 */
  float shininess_bias;       /* 0 */
  float shininess_scale;      /* 1 */
  int32_t wrap_r;             /* TESSERA_WRAP_REPEAT: a volume texture's third axis */
} tessera_material_desc;

typedef struct tessera_texture_desc {
  uint32_t struct_size;          /* required */
  const uint8_t* pixels;         /* required: RGBA8 texels, row 0 = texture v 0 */
  int32_t width, height;         /* required: 1..32768 */
  size_t row_stride;             /* bytes between rows; 0 (default) = 4 * width */
  int32_t srgb;                  /* 1: RGB is sRGB colour (glTF base colour); 0: linear data */
  int32_t mips_in_linear_light;  /* 1: average the mip chain in linear light (match srgb) */
  const char* name;              /* NULL or a name */
  int32_t depth;                 /* 0 or 1: 2D; > 1: a volume (solid texture) of depth slices,
                                    each height rows, slice after slice; sides 1..2048; sampled at
                                    (s, t, r) = xyz of the material's projector * (world position, 1) */
} tessera_texture_desc;

typedef struct tessera_light {
  uint32_t struct_size;  /* required */
  int32_t type;          /* TESSERA_LIGHT_POINT (default) or _DIRECTIONAL */
  float position[3];     /* point: world position; (0, 0, 0) */
  float direction[3];    /* directional: towards the light, non-zero; (0, 0, 1) */
  float color[3];        /* Ip, linear RGB; (1, 1, 1) */
  float attenuation[3];  /* c1, c2, c3: f_att = min(1, 1/(c1 + c2 d + c3 d^2)); (1, 0, 0) */
} tessera_light;

typedef struct tessera_gltf_options {
  uint32_t struct_size;  /* required */
  float crease_degrees;  /* 60: for primitives without normals */
  int32_t srgb;          /* 1: the colour mode the scene will be rendered in */
  int32_t shininess_from_roughness; /* 0; 1: materials' roughness textures become shininess
                                       maps (GltfLoadOptions::shininess_from_roughness) */
} tessera_gltf_options;

typedef struct tessera_scene_info {
  uint32_t struct_size;  /* required (of the caller's struct; written up to it) */
  int32_t mesh_count, material_count, texture_count, instance_count, light_count;
  uint64_t triangle_count;  /* over every instance */
  int32_t has_bounds;       /* 0 when the scene draws nothing */
  float bounds_min[3], bounds_max[3];  /* world space, of every drawn vertex */
} tessera_scene_info;

/* Creates an empty scene (no lights, ambient (1, 1, 1)) into *out (NULL on error). */
TESSERA_API tessera_status tessera_scene_create(tessera_scene** out);
/* Frees a scene. NULL is ignored. It must not be rendering. */
TESSERA_API void tessera_scene_destroy(tessera_scene* scene);

/* Replaces the scene's contents with the glTF 2.0 file `path` (.gltf or .glb; options NULL:
 * the defaults). Warnings go to the log callbacks; what is read and what is not: gltf.h.
 * On error (TESSERA_ERROR_FILE, naming the file and the problem) the scene is unchanged. */
TESSERA_API tessera_status tessera_scene_load_gltf(tessera_scene* scene, const char* path,
                                                   const tessera_gltf_options* options);
/* Replaces the scene's contents with the built-in demo scene; *camera (may be NULL)
 * receives the view it was composed for. */
TESSERA_API tessera_status tessera_scene_load_demo(tessera_scene* scene, tessera_camera* camera);

/* Appends a mesh with one primitive; *mesh_index (may be NULL) receives its index. Errors
 * name the offending field or index (e.g. an index >= vertex_count, its position). */
TESSERA_API tessera_status tessera_scene_add_mesh(tessera_scene* scene, const tessera_mesh_desc* desc,
                                                  int32_t* mesh_index);
/* Appends a primitive to mesh `mesh`; *primitive_index may be NULL. */
TESSERA_API tessera_status tessera_scene_add_primitive(tessera_scene* scene, int32_t mesh,
                                                       const tessera_mesh_desc* desc,
                                                       int32_t* primitive_index);
/* Replaces primitive `primitive` of mesh `mesh` (vertices, indices, material) with `desc`:
 * how geometry is edited or animated between frames. (desc->name is ignored.) */
TESSERA_API tessera_status tessera_scene_set_primitive(tessera_scene* scene, int32_t mesh,
                                                       int32_t primitive,
                                                       const tessera_mesh_desc* desc);
/* The number of primitives of mesh `mesh` (glTF meshes may have several). */
TESSERA_API tessera_status tessera_scene_primitive_count(const tessera_scene* scene, int32_t mesh,
                                                         int32_t* count);

/* Appends an instance of mesh `mesh` placed by `world` (16 floats, column-major, affine;
 * NULL = identity). Instances are drawn in the order they were added. */
TESSERA_API tessera_status tessera_scene_add_instance(tessera_scene* scene, int32_t mesh,
                                                      const float* world, int32_t* instance_index);
/* Changes instance `instance` to draw mesh `mesh` placed by `world` (NULL = identity). */
TESSERA_API tessera_status tessera_scene_set_instance(tessera_scene* scene, int32_t instance,
                                                      int32_t mesh, const float* world);

/* Appends / replaces a material. base_color_texture must name an added texture (or -1). */
TESSERA_API tessera_status tessera_scene_add_material(tessera_scene* scene,
                                                      const tessera_material_desc* desc,
                                                      int32_t* material_index);
TESSERA_API tessera_status tessera_scene_set_material(tessera_scene* scene, int32_t material,
                                                      const tessera_material_desc* desc);

/* Appends / replaces a texture made from RGBA8 pixels (copied, with its whole mip chain). */
TESSERA_API tessera_status tessera_scene_add_texture(tessera_scene* scene,
                                                     const tessera_texture_desc* desc,
                                                     int32_t* texture_index);
TESSERA_API tessera_status tessera_scene_set_texture(tessera_scene* scene, int32_t texture,
                                                     const tessera_texture_desc* desc);

/* Appends / replaces / removes every light. Light types and directional directions are
 * checked here. */
TESSERA_API tessera_status tessera_scene_add_light(tessera_scene* scene, const tessera_light* light,
                                                   int32_t* light_index);
TESSERA_API tessera_status tessera_scene_set_light(tessera_scene* scene, int32_t light_index,
                                                   const tessera_light* light);
TESSERA_API tessera_status tessera_scene_clear_lights(tessera_scene* scene);

/* Sets the ambient intensity Ia (linear RGB; default (1, 1, 1)). */
TESSERA_API tessera_status tessera_scene_set_ambient(tessera_scene* scene, float r, float g, float b);

/* Counts and bounds of the scene. */
TESSERA_API tessera_status tessera_scene_get_info(const tessera_scene* scene, tessera_scene_info* out);

/* The auto camera (the llvmpipe peer's convention): the bounding sphere of the drawn
 * vertices fitted to the vertical field of view, looking down -z. */
TESSERA_API tessera_status tessera_scene_frame_camera(const tessera_scene* scene, float fovy_degrees,
                                                      tessera_camera* out);

/* ---- Initialisers (inline: they write the struct as this header knows it) --------------- */

static inline void tessera_renderer_desc_init(tessera_renderer_desc* d) {
  memset(d, 0, sizeof *d);
  d->struct_size = (uint32_t)sizeof *d;
  d->path = TESSERA_PATH_FAST;
  d->tile_size = 64;
}

static inline void tessera_frame_settings_init(tessera_frame_settings* s) {
  memset(s, 0, sizeof *s);
  s->struct_size = (uint32_t)sizeof *s;
  s->shading = TESSERA_SHADING_PHONG;
  s->cull = TESSERA_CULL_AUTO;
  s->filter = TESSERA_FILTER_FILE;
  s->srgb = 1;
  s->ka = 0.1f;
  s->kd = 0.8f;
  s->ks = 0.5f;
  s->shininess = 32.0f;
  s->normal_maps = 1;
}

static inline void tessera_framebuffer_init(tessera_framebuffer* fb) {
  memset(fb, 0, sizeof *fb);
  fb->struct_size = (uint32_t)sizeof *fb;
  fb->format = TESSERA_FORMAT_RGBA8;
}

static inline void tessera_camera_init(tessera_camera* c) {
  int i;
  memset(c, 0, sizeof *c);
  c->struct_size = (uint32_t)sizeof *c;
  c->eye[2] = 3.0f;
  c->up[1] = 1.0f;
  c->fovy_degrees = 45.0f;
  c->znear = 0.03f;
  c->zfar = 30.0f;
  for (i = 0; i < 4; ++i) c->view[5 * i] = c->projection[5 * i] = 1.0f;
}

static inline void tessera_stats_init(tessera_stats* s) {
  memset(s, 0, sizeof *s);
  s->struct_size = (uint32_t)sizeof *s;
}

static inline void tessera_mesh_desc_init(tessera_mesh_desc* m) {
  memset(m, 0, sizeof *m);
  m->struct_size = (uint32_t)sizeof *m;
  m->material = -1;
  m->crease_degrees = 60.0f;
}

static inline void tessera_material_desc_init(tessera_material_desc* m) {
  memset(m, 0, sizeof *m);
  m->struct_size = (uint32_t)sizeof *m;
  m->base_color[0] = m->base_color[1] = m->base_color[2] = m->base_color[3] = 1.0f;
  m->base_color_texture = -1;
  m->wrap_s = m->wrap_t = TESSERA_WRAP_REPEAT;
  m->mag_linear = 1;
  m->min_linear = 1;
  m->mip_filter = TESSERA_MIP_LINEAR;
  m->alpha_mode = TESSERA_ALPHA_OPAQUE;
  m->alpha_cutoff = 0.5f;
  m->normal_texture = -1;
  m->normal_scale = 1.0f;
  m->projector[0] = m->projector[5] = m->projector[10] = m->projector[15] = 1.0f;
  m->shininess_texture = -1;
  m->shininess_scale = 1.0f;
}

static inline void tessera_texture_desc_init(tessera_texture_desc* t) {
  memset(t, 0, sizeof *t);
  t->struct_size = (uint32_t)sizeof *t;
  t->srgb = 1;
  t->mips_in_linear_light = 1;
}

static inline void tessera_light_init(tessera_light* l) {
  memset(l, 0, sizeof *l);
  l->struct_size = (uint32_t)sizeof *l;
  l->type = TESSERA_LIGHT_POINT;
  l->direction[2] = 1.0f;
  l->color[0] = l->color[1] = l->color[2] = 1.0f;
  l->attenuation[0] = 1.0f;
}

static inline void tessera_gltf_options_init(tessera_gltf_options* o) {
  memset(o, 0, sizeof *o);
  o->struct_size = (uint32_t)sizeof *o;
  o->crease_degrees = 60.0f;
  o->srgb = 1;
}

static inline void tessera_scene_info_init(tessera_scene_info* i) {
  memset(i, 0, sizeof *i);
  i->struct_size = (uint32_t)sizeof *i;
}

#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif /* TESSERA_TESSERA_H_ */
