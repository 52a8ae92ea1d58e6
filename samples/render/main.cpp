// tessera-render: renders a glTF 2.0 file, a procedural scene of the llvmpipe peer, or the
// built-in demo scene to a PNG. Flags and defaults follow shared/peer's conventions so that
// the same command line renders the same view in both renderers.
//
// Exit status: 0 success, 1 runtime error (message on stderr), 2 usage error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tessera/gltf.h"
#include "tessera/render.h"

namespace {

const char* kUsage = R"(usage: tessera-render [SCENE.gltf|SCENE.glb | --sphere N | --grid N] [-o OUT.png] [options]

With no scene, renders the built-in demo scene.
  -o, --out FILE.png       write the image (RGBA8 PNG, row 0 at the top)
  --width W --height H     image size (1920 1080)
  --eye x,y,z              camera position (auto: the bounding sphere fits the vertical fov)
  --target x,y,z           look-at point (bounding box centre)
  --up x,y,z               up vector (0,1,0)
  --fovy DEG               vertical field of view (45)
  --near N --far F         clip planes (dist/100, dist*10; dist = |eye - target|)
  --light x,y,z            white point light, repeatable (default: one at the eye for files)
  --dir-light x,y,z        white directional light towards x,y,z, repeatable
  --attenuation c1,c2,c3   point-light attenuation 1/(c1 + c2 d + c3 d^2), clamped to 1 (1,0,0)
  --ka --kd --ks --shininess  Phong terms (0.1 0.8 0.5 32)
  --shading flat|gouraud|phong               (phong)
  --filter nearest|bilinear|trilinear        override every texture's filter (file's own)
  --samplers file|forced   forced = trilinear + REPEAT everywhere, the peer's default (file)
  --cull auto|back|none    auto = per material doubleSided (auto)
  --linear                 no sRGB conversion (texel bytes used as they are)
  --crease DEG             crease angle for generated normals (60; 180 = smooth)
  --path fast|reference    render path: binned SIMD tiles, or the naive scalar oracle (fast)
  --isa NAME               fast path instruction set: best|avx3_dl|avx3|avx2|sse4|ssse3|
                           scalar|emu128 (best); one this CPU or build lacks is an error
  --tile N                 fast path tile size, a power of two in 8..256 (64)
  --threads N              fast path rasterizer threads, 0 = all hardware threads (0);
                           every count gives the same bytes
  --sphere N | --grid N    the llvmpipe peer's procedural scenes
  --depth-out FILE         raw little-endian float32 depth, row-major, top row first
  --frames K               time K frames after 2 warm-up frames, print one JSON line
  --help                   this text
)";

struct UsageError {
  std::string message;
};

struct Options {
  std::string scene_path, out, depth_out;
  int sphere = 0, grid = 0;
  int width = 1920, height = 1080;
  bool has_eye = false, has_target = false, has_near = false, has_far = false;
  glm::vec3 eye{0}, target{0}, up{0, 1, 0};
  float fovy = 45.0f, znear = 0, zfar = 0;
  std::vector<tessera::Light> lights;
  bool has_attenuation = false;
  glm::vec3 attenuation{1, 0, 0};
  float crease = 60.0f;
  int frames = 0;
  tessera::RenderOptions render;
};

std::string availableIsaList() {
  std::string r;
  for (tessera::Isa i : tessera::availableIsas()) r += std::string(r.empty() ? "" : ",") + tessera::isaName(i);
  return r;
}

// A JSON string literal (quotes, backslashes and control characters escaped).
std::string jsonString(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      r += b;
    } else {
      r += c;
    }
  }
  return r + "\"";
}

float parseFloat(const char* s, const char* flag) {
  char* end = nullptr;
  const float v = std::strtof(s, &end);
  if (end == s || *end || !std::isfinite(v)) throw UsageError{std::string(flag) + ": not a number: " + s};
  return v;
}

int parseInt(const char* s, const char* flag, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end || v < lo || v > hi)
    throw UsageError{std::string(flag) + ": expected an integer in " + std::to_string(lo) + ".." +
                     std::to_string(hi) + ", got " + s};
  return int(v);
}

glm::vec3 parseVec3(const char* s, const char* flag) {
  float v[3];
  const char* p = s;
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtof(p, &end);
    if (end == p || !std::isfinite(v[i]) || (i < 2 && *end != ',') || (i == 2 && *end))
      throw UsageError{std::string(flag) + ": expected x,y,z, got " + s};
    p = end + 1;
  }
  return {v[0], v[1], v[2]};
}

template <class T>
T parseChoice(const char* s, const char* flag, std::initializer_list<std::pair<const char*, T>> choices) {
  std::string names;
  for (const auto& c : choices) {
    if (!std::strcmp(s, c.first)) return c.second;
    names += names.empty() ? c.first : std::string("|") + c.first;
  }
  throw UsageError{std::string(flag) + ": expected " + names + ", got " + s};
}

Options parseArgs(int argc, char** argv) {
  using namespace tessera;
  Options o;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw UsageError{std::string(a) + " needs a value"};
      return argv[++i];
    };
    if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      std::fputs(kUsage, stdout);
      std::printf("\ninstruction sets available here: %s\n", availableIsaList().c_str());
      std::exit(0);
    } else if (!std::strcmp(a, "-o") || !std::strcmp(a, "--out")) o.out = value();
    else if (!std::strcmp(a, "--width")) o.width = parseInt(value(), a, 1, 16384);
    else if (!std::strcmp(a, "--height")) o.height = parseInt(value(), a, 1, 16384);
    else if (!std::strcmp(a, "--eye")) { o.eye = parseVec3(value(), a); o.has_eye = true; }
    else if (!std::strcmp(a, "--target")) { o.target = parseVec3(value(), a); o.has_target = true; }
    else if (!std::strcmp(a, "--up")) o.up = parseVec3(value(), a);
    else if (!std::strcmp(a, "--fovy")) o.fovy = parseFloat(value(), a);
    else if (!std::strcmp(a, "--near")) { o.znear = parseFloat(value(), a); o.has_near = true; }
    else if (!std::strcmp(a, "--far")) { o.zfar = parseFloat(value(), a); o.has_far = true; }
    else if (!std::strcmp(a, "--light") || !std::strcmp(a, "--dir-light")) {
      Light l;
      const glm::vec3 v = parseVec3(value(), a);
      if (a[2] == 'd') {
        l.type = LightType::kDirectional;
        l.direction = v;
        if (!(glm::length(v) > 0)) throw UsageError{"--dir-light: direction must not be zero"};
      } else {
        l.position = v;
      }
      o.lights.push_back(l);
    } else if (!std::strcmp(a, "--attenuation")) {
      o.attenuation = parseVec3(value(), a);
      o.has_attenuation = true;
      if (o.attenuation.x < 0 || o.attenuation.y < 0 || o.attenuation.z < 0 ||
          !(o.attenuation.x + o.attenuation.y + o.attenuation.z > 0))
        throw UsageError{"--attenuation: coefficients must be >= 0, not all zero"};
    } else if (!std::strcmp(a, "--ka")) o.render.phong.ka = parseFloat(value(), a);
    else if (!std::strcmp(a, "--kd")) o.render.phong.kd = parseFloat(value(), a);
    else if (!std::strcmp(a, "--ks")) o.render.phong.ks = parseFloat(value(), a);
    else if (!std::strcmp(a, "--shininess")) {
      o.render.phong.shininess = parseFloat(value(), a);
      if (!(o.render.phong.shininess > 0)) throw UsageError{"--shininess must be > 0"};
    } else if (!std::strcmp(a, "--shading"))
      o.render.shading = parseChoice<Shading>(value(), a, {{"flat", Shading::kFlat}, {"gouraud", Shading::kGouraud}, {"phong", Shading::kPhong}});
    else if (!std::strcmp(a, "--filter"))
      o.render.filter = parseChoice<FilterOverride>(value(), a, {{"nearest", FilterOverride::kNearest}, {"bilinear", FilterOverride::kBilinear}, {"trilinear", FilterOverride::kTrilinear}});
    else if (!std::strcmp(a, "--samplers"))
      o.render.force_repeat_trilinear = parseChoice<bool>(value(), a, {{"file", false}, {"forced", true}});
    else if (!std::strcmp(a, "--cull"))
      o.render.cull = parseChoice<CullMode>(value(), a, {{"auto", CullMode::kAuto}, {"back", CullMode::kBack}, {"none", CullMode::kNone}});
    else if (!std::strcmp(a, "--linear")) o.render.srgb = false;
    else if (!std::strcmp(a, "--crease")) {
      o.crease = parseFloat(value(), a);
      if (o.crease < 0 || o.crease > 180) throw UsageError{"--crease: expected 0..180 degrees"};
    } else if (!std::strcmp(a, "--path"))
      o.render.path = parseChoice<RenderPath>(value(), a, {{"reference", RenderPath::kReference}, {"fast", RenderPath::kFast}});
    else if (!std::strcmp(a, "--isa")) {
      const char* v = value();
      if (!parseIsa(v, &o.render.isa))
        throw UsageError{std::string("--isa: expected best|avx3_dl|avx3|avx2|sse4|ssse3|scalar|emu128, got ") + v};
    } else if (!std::strcmp(a, "--tile")) {
      o.render.tile_size = parseInt(value(), a, 8, 256);
      if (o.render.tile_size & (o.render.tile_size - 1)) throw UsageError{"--tile: expected a power of two in 8..256"};
    } else if (!std::strcmp(a, "--threads")) {
      o.render.threads = parseInt(value(), a, 0, 1024);
    } else if (!std::strcmp(a, "--sphere")) o.sphere = parseInt(value(), a, 3, 8192);
    else if (!std::strcmp(a, "--grid")) o.grid = parseInt(value(), a, 1, 8192);
    else if (!std::strcmp(a, "--depth-out")) o.depth_out = value();
    else if (!std::strcmp(a, "--frames")) o.frames = parseInt(value(), a, 1, 100000);
    else if (a[0] == '-') throw UsageError{std::string("unknown option ") + a};
    else if (!o.scene_path.empty()) throw UsageError{"more than one scene file given"};
    else o.scene_path = a;
  }
  if ((!o.scene_path.empty()) + (o.sphere > 0) + (o.grid > 0) > 1)
    throw UsageError{"give at most one of SCENE, --sphere, --grid"};
  if (o.out.empty() && o.frames == 0 && o.depth_out.empty())
    throw UsageError{"nothing to do: give -o OUT.png, --depth-out or --frames"};
  if (!(o.fovy > 0 && o.fovy < 180)) throw UsageError{"--fovy must be in (0, 180)"};
  return o;
}

std::string jsonVec(const glm::vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "[%.7g,%.7g,%.7g]", v.x, v.y, v.z);
  return b;
}

int run(const Options& o) {
  using namespace tessera;
  Scene scene;
  Camera camera;
  bool has_scene_camera = false;
  std::string scene_name = "demo";
  if (!o.scene_path.empty()) {
    GltfLoadOptions lo;
    lo.crease_degrees = o.crease;
    lo.srgb = o.render.srgb;
    std::vector<std::string> warnings;
    Status s = loadGltf(o.scene_path, lo, &scene, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "tessera-render: warning: %s\n", w.c_str());
    if (!s.ok()) {
      std::fprintf(stderr, "tessera-render: %s\n", s.error.c_str());
      return 1;
    }
    scene_name = o.scene_path;
  } else if (o.sphere) {
    scene = makePeerSphere(o.sphere, o.render.srgb);
    scene_name = "sphere " + std::to_string(o.sphere);
  } else if (o.grid) {
    scene = makePeerGrid(o.grid, o.render.srgb);
    scene_name = "grid " + std::to_string(o.grid);
  } else {
    scene = makeDemoScene(&camera);
    has_scene_camera = true;
  }

  // Camera: the peer's auto-framing unless given (the demo has its own composition).
  glm::vec3 lo(0), hi(0);
  if (!sceneBounds(scene, &lo, &hi) && !has_scene_camera) {
    std::fprintf(stderr, "tessera-render: %s: the scene draws nothing\n", scene_name.c_str());
    return 1;
  }
  if (!has_scene_camera || o.has_eye || o.has_target) {
    const glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.5f * glm::length(hi - lo);
    if (!(radius > 0)) radius = 1.0f;
    camera.target = o.has_target ? o.target : centre;
    float dist;
    if (o.has_eye) {
      camera.eye = o.eye;
      dist = glm::length(o.eye - camera.target);
      if (!(dist > 0)) { std::fprintf(stderr, "tessera-render: --eye equals the target\n"); return 2; }
    } else {
      dist = radius / std::sin(0.5f * glm::radians(o.fovy));
      camera.eye = camera.target + glm::vec3(0, 0, dist);
    }
    camera.znear = dist / 100.0f;
    camera.zfar = dist * 10.0f;
  }
  camera.up = o.up;
  camera.fovy_degrees = o.fovy;
  if (o.has_near) camera.znear = o.znear;
  if (o.has_far) camera.zfar = o.zfar;
  if (!(camera.znear > 0) || !(camera.zfar > camera.znear)) {
    std::fprintf(stderr, "tessera-render: need 0 < near < far\n");
    return 2;
  }

  // Lights: the command line replaces the scene's; files without lights get one at the eye.
  if (!o.lights.empty()) scene.lights = o.lights;
  else if (scene.lights.empty()) {
    Light l;
    l.position = camera.eye;
    scene.lights.push_back(l);
  }
  if (o.has_attenuation)
    for (Light& l : scene.lights) l.attenuation = o.attenuation;

  std::vector<uint8_t> color(size_t(o.width) * o.height * 4);
  std::vector<float> depth(o.depth_out.empty() ? 0 : size_t(o.width) * o.height);
  FramebufferView fb;
  fb.color = color.data();
  fb.width = o.width;
  fb.height = o.height;
  fb.row_stride = size_t(o.width) * 4;
  fb.depth = depth.empty() ? nullptr : depth.data();
  fb.depth_row_stride = fb.row_stride;

  RenderStats stats;
  const int warmup = o.frames ? 2 : 0;
  std::vector<double> ms;
  for (int f = 0; f < warmup + std::max(1, o.frames); ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    Status s = render(scene, camera, o.render, fb, &stats);
    const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!s.ok()) {
      std::fprintf(stderr, "tessera-render: %s\n", s.error.c_str());
      return 1;
    }
    if (f >= warmup) ms.push_back(t);
  }
  if (!o.out.empty()) {
    Status s = writePng(o.out.c_str(), fb);
    if (!s.ok()) { std::fprintf(stderr, "tessera-render: %s\n", s.error.c_str()); return 1; }
  }
  if (!o.depth_out.empty()) {
    FILE* f = std::fopen(o.depth_out.c_str(), "wb");
    const bool ok = f && std::fwrite(depth.data(), sizeof(float), depth.size(), f) == depth.size();
    if (f) std::fclose(f);
    if (!ok) { std::fprintf(stderr, "tessera-render: cannot write '%s'\n", o.depth_out.c_str()); return 1; }
  }
  if (o.frames) {
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    const char* shading[] = {"flat", "gouraud", "phong"};
    const bool fast = stats.path == RenderPath::kFast;
    std::printf("{\"renderer\":\"tessera\",\"path\":\"%s\",\"isa\":\"%s\",\"isa_available\":\"%s\","
                "\"tile\":%d,\"threads\":%d,\"width\":%d,\"height\":%d,"
                "\"triangles\":%llu,\"frames\":%d,\"ms_per_frame_median\":%.3f,\"ms_per_frame_min\":%.3f,"
                "\"scene\":%s,\"shading\":\"%s\",\"srgb\":%s,\"pixels_shaded\":%llu,"
                "\"camera\":{\"eye\":%s,\"target\":%s,\"up\":%s,\"fovy\":%g,\"near\":%.7g,\"far\":%.7g}}\n",
                fast ? "fast" : "reference", fast ? isaName(stats.isa) : "none", availableIsaList().c_str(),
                o.render.tile_size, stats.threads, o.width, o.height, (unsigned long long)stats.triangles_in, o.frames, median,
                sorted[0], jsonString(scene_name).c_str(), shading[int(o.render.shading)],
                o.render.srgb ? "true" : "false", (unsigned long long)stats.pixels_shaded,
                jsonVec(camera.eye).c_str(), jsonVec(camera.target).c_str(), jsonVec(camera.up).c_str(),
                camera.fovy_degrees, camera.znear, camera.zfar);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parseArgs(argc, argv));
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tessera-render: %s\n(try --help)\n", e.message.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tessera-render: %s\n", e.what());
    return 1;
  }
}
