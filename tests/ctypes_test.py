#!/usr/bin/env python3
"""The C ABI from Python through ctypes: usage `ctypes_test.py path/to/libtessera.so`.

Builds a scene from Python arrays (a quad under two directional lights, seen through an
orthographic camera), renders it into a ctypes buffer and checks every pixel against the Phong
formula (README "What it computes", linear colour mode: byte = round(255 * I)); then checks the
error path (an invalid index: status code and tessera_last_error()) and the version. The
structs below mirror tessera/tessera.h field for field (its tessera_*_init defaults).
"""
import ctypes as C
import math
import sys

if len(sys.argv) != 2:
    sys.exit("usage: ctypes_test.py libtessera.so")
lib = C.CDLL(sys.argv[1])

OK, INVALID_ARGUMENT = 0, 1
f3 = C.c_float * 3
f4 = C.c_float * 4
f16 = C.c_float * 16


class RendererDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("path", C.c_int32), ("isa", C.c_char_p),
                ("tile_size", C.c_int32), ("threads", C.c_int32), ("allocate", C.c_void_p),
                ("deallocate", C.c_void_p), ("allocator_user", C.c_void_p),
                ("log_callback", C.c_void_p), ("log_user", C.c_void_p)]


class FrameSettings(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("shading", C.c_int32), ("cull", C.c_int32),
                ("filter", C.c_int32), ("force_repeat_trilinear", C.c_int32), ("srgb", C.c_int32),
                ("ka", C.c_float), ("kd", C.c_float), ("ks", C.c_float), ("shininess", C.c_float)]


class Framebuffer(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("color", C.c_void_p), ("width", C.c_int32),
                ("height", C.c_int32), ("row_stride", C.c_size_t), ("format", C.c_int32),
                ("depth", C.c_void_p), ("depth_row_stride", C.c_size_t)]


class Camera(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("eye", f3), ("target", f3), ("up", f3),
                ("fovy_degrees", C.c_float), ("znear", C.c_float), ("zfar", C.c_float),
                ("use_matrices", C.c_int32), ("view", f16), ("projection", f16)]


class Stats(C.Structure):
    _fields_ = [("struct_size", C.c_uint32)] + [(n, C.c_uint64) for n in (
        "triangles_in", "triangles_culled", "triangles_clipped", "triangles_drawn",
        "pixels_shaded", "tiles_touched")] + [(n, C.c_double) for n in (
        "milliseconds", "prepare_ms", "geometry_ms", "setup_ms", "raster_ms", "resolve_ms")] + [
        ("memory_bytes", C.c_uint64), ("path", C.c_int32), ("threads", C.c_int32),
        ("isa", C.c_char_p)]


class MeshDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("vertex_count", C.c_uint32)]
    for _n in ("positions", "normals", "tangents", "uv0", "uv1", "colors"):
        _fields_ += [(_n, C.POINTER(C.c_float)), (_n + "_stride", C.c_size_t)]
    _fields_ += [("indices", C.POINTER(C.c_uint32)), ("index_count", C.c_size_t),
                 ("material", C.c_int32), ("crease_degrees", C.c_float), ("name", C.c_char_p)]


class MaterialDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("base_color", f4), ("base_color_texture", C.c_int32),
                ("texcoord", C.c_int32), ("wrap_s", C.c_int32), ("wrap_t", C.c_int32),
                ("mag_linear", C.c_int32), ("min_linear", C.c_int32), ("mip_filter", C.c_int32),
                ("double_sided", C.c_int32), ("alpha_mode", C.c_int32),
                ("alpha_cutoff", C.c_float), ("name", C.c_char_p)]


class Light(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("type", C.c_int32), ("position", f3),
                ("direction", f3), ("color", f3), ("attenuation", f3)]


def new(cls, **fields):
    s = cls()
    s.struct_size = C.sizeof(cls)
    for k, v in fields.items():
        setattr(s, k, v)
    return s


P = C.c_void_p
for name, res, args in [
    ("tessera_version", C.c_uint32, []),
    ("tessera_version_string", C.c_char_p, []),
    ("tessera_last_error", C.c_char_p, []),
    ("tessera_renderer_create", C.c_int, [P, C.POINTER(P)]),
    ("tessera_renderer_destroy", None, [P]),
    ("tessera_render", C.c_int, [P, P, P, P, P]),
    ("tessera_renderer_last_stats", C.c_int, [P, P]),
    ("tessera_scene_create", C.c_int, [C.POINTER(P)]),
    ("tessera_scene_destroy", None, [P]),
    ("tessera_scene_add_mesh", C.c_int, [P, P, C.POINTER(C.c_int32)]),
    ("tessera_scene_add_instance", C.c_int, [P, C.c_int32, P, C.POINTER(C.c_int32)]),
    ("tessera_scene_add_material", C.c_int, [P, P, C.POINTER(C.c_int32)]),
    ("tessera_scene_add_light", C.c_int, [P, P, C.POINTER(C.c_int32)]),
]:
    fn = getattr(lib, name)
    fn.restype, fn.argtypes = res, args

failures = 0


def check(cond, what):
    global failures
    if not cond:
        failures += 1
        print("FAIL:", what, file=sys.stderr)


def ok(status, what):
    check(status == OK, "%s: status %d: %s" % (what, status, lib.tessera_last_error().decode()))


def floats(values):
    return (C.c_float * len(values))(*values)


# Version: encoded major << 22 | minor << 12 | patch, matching the string.
v = lib.tessera_version()
check("%d.%d.%d" % (v >> 22, (v >> 12) & 1023, v & 4095) == lib.tessera_version_string().decode(),
      "version %x vs %s" % (v, lib.tessera_version_string()))

scene = P()
ok(lib.tessera_scene_create(C.byref(scene)), "scene_create")
albedo = (0.5, 0.25, 0.75, 1.0)
material = C.c_int32(-1)
md = new(MaterialDesc, base_color=f4(*albedo), base_color_texture=-1, wrap_s=0, wrap_t=0,
         mag_linear=1, min_linear=1, mip_filter=2, alpha_mode=0, alpha_cutoff=0.5)
ok(lib.tessera_scene_add_material(scene, C.byref(md), C.byref(material)), "add_material")

positions = floats([-0.5, -0.5, 0, 0.5, -0.5, 0, 0.5, 0.5, 0, -0.5, 0.5, 0])
normals = floats([0, 0, 1] * 4)
indices = (C.c_uint32 * 6)(0, 1, 2, 0, 2, 3)
mesh = new(MeshDesc, vertex_count=4, positions=C.cast(positions, C.POINTER(C.c_float)),
           normals=C.cast(normals, C.POINTER(C.c_float)),
           indices=C.cast(indices, C.POINTER(C.c_uint32)), index_count=6,
           material=material.value, crease_degrees=60.0)
mesh_index = C.c_int32(-1)
ok(lib.tessera_scene_add_mesh(scene, C.byref(mesh), C.byref(mesh_index)), "add_mesh")
ok(lib.tessera_scene_add_instance(scene, mesh_index, None, None), "add_instance")
for direction, intensity in (((0, 0, 1), 1.0), ((0, 3, 4), 0.5)):
    light = new(Light, type=1, direction=f3(*direction), color=f3(intensity, intensity, intensity),
                attenuation=f3(1, 0, 0))
    ok(lib.tessera_scene_add_light(scene, C.byref(light), None), "add_light")

# The error path: an index out of range.
bad = (C.c_uint32 * 3)(0, 1, 7)
mesh.indices = C.cast(bad, C.POINTER(C.c_uint32))
mesh.index_count = 3
status = lib.tessera_scene_add_mesh(scene, C.byref(mesh), None)
message = lib.tessera_last_error().decode()
check(status == INVALID_ARGUMENT and "index 7 at position 2 is out of range" in message,
      "bad index: status %d, %r" % (status, message))

renderer = P()
ok(lib.tessera_renderer_create(C.byref(new(RendererDesc, tile_size=64)), C.byref(renderer)),
   "renderer_create")

W = H = 16
pixels = (C.c_uint8 * (W * H * 4))()
C.memset(pixels, 0xAB, len(pixels))
fb = new(Framebuffer, color=C.cast(pixels, P), width=W, height=H, row_stride=W * 4, format=0)
view = f16(*[1.0 if i % 5 == 0 else 0.0 for i in range(16)])
view[14] = -5.0                               # the eye at (0, 0, 5)
proj = f16(*[1.0 if i % 5 == 0 else 0.0 for i in range(16)])
proj[10], proj[14] = -2.0 / 8.0, -10.0 / 8.0  # ortho(-1, 1, -1, 1, 1, 9)
camera = new(Camera, use_matrices=1, view=view, projection=proj, fovy_degrees=45, znear=0.03, zfar=30)
settings = new(FrameSettings, shading=2, cull=0, filter=0, srgb=0, ka=0.1, kd=0.8, ks=0.0,
               shininess=32.0)
ok(lib.tessera_render(renderer, scene, C.byref(camera), C.byref(settings), C.byref(fb)), "render")

# Expected: I = Ia ka albedo + albedo (kd N.L1 Ip1 + kd N.L2 Ip2), N.L1 = 1, N.L2 = 0.8.
d = 0.8 * 1.0 * 1.0 + 0.8 * 0.5 * 0.8
want = [int(math.floor(255 * (0.1 * a + a * d) + 0.5)) for a in albedo[:3]] + [255]
lit = 0
for y in range(H):
    for x in range(W):
        px = list(pixels[(y * W + x) * 4:(y * W + x) * 4 + 4])
        inside = 4 <= x < 12 and 4 <= y < 12
        lit += inside
        check(px == (want if inside else [0, 0, 0, 255]),
              "pixel (%d,%d) = %s, want %s" % (x, y, px, want if inside else [0, 0, 0, 255]))
stats = new(Stats)
ok(lib.tessera_renderer_last_stats(renderer, C.byref(stats)), "last_stats")
check(stats.triangles_in == 2 and stats.pixels_shaded == 64,
      "stats: %d triangles, %d pixels" % (stats.triangles_in, stats.pixels_shaded))

lib.tessera_renderer_destroy(renderer)
lib.tessera_scene_destroy(scene)
print("ctypes: %d lit pixels of colour %s (isa %s), %d failures" %
      (lit, want[:3], stats.isa.decode(), failures))
sys.exit(1 if failures else 0)
