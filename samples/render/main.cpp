// tessera-render: renders a glTF 2.0 file, a procedural scene of the llvmpipe peer, or the
// built-in demo scene to a PNG. Flags and defaults follow shared/peer's conventions so that
// the same command line renders the same view in both renderers. Beyond one image: a
// turntable (a numbered PNG sequence orbiting the scene) and batch jobs (one render per line
// of a file, scenes loaded once).
//
// Exit status: 0 success, 1 runtime error (message on stderr), 2 usage error.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tessera/gltf.h"
#include "tessera/render.h"

namespace {

const char* kUsage = R"(usage: tessera-render [SCENE.gltf|SCENE.glb | --sphere N | --grid N] [-o OUT.png] [options]
       tessera-render [default options] --jobs FILE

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
  --normal-maps on|off     Phong shading with the materials' normal maps (on; the peer: off)
  --shininess-map off|roughness
                           glTF files: each material's roughness texture sets the Phong
                           exponent per pixel, shininess x (1 - roughness) (off)
  --solid-texture wood|checker
                           carve every surface out of a built-in volume texture (64^3,
                           fitted to the scene's bounding box) instead of its base colour map
  --crease DEG             crease angle for generated normals (60; 180 = smooth)
  --uv-map planar|cylindrical|spherical
                           replace every primitive's uv0 by generated coordinates fitted
                           to its bounding box (generateUvs); off by default
  --path fast|reference    render path: binned SIMD tiles, or the naive scalar oracle (fast)
  --isa NAME               fast path instruction set: best|avx3_dl|avx3|avx2|sse4|ssse3|
                           scalar|emu128 (best); one this CPU or build lacks is an error
  --tile N                 fast path tile size, a power of two in 8..256 (64)
  --threads N              fast path threads (front end and tiles), 0 = all (0);
                           every count gives the same bytes
  --sphere N | --grid N    the llvmpipe peer's procedural scenes
  --depth-out FILE         raw little-endian float32 depth, row-major, top row first
  --frames K               time K frames after 2 warm-up frames, print one JSON line
  --stats                  print the frame's RenderStats as JSON: a "stats" object in the
                           --frames line, else one JSON line per render ("frame" and
                           "line" keys in turntables and jobs)
  --turntable N            N frames (1..100000) orbiting the target around the up axis at
                           the camera's distance and elevation, frame k at 360*k/N degrees
                           (frame 0 = the plain render); -o OUT.png writes OUT_0000.png,
                           OUT_0001.png, ... (the number goes before the extension, 4 digits
                           or more; --depth-out likewise); the default light at the eye
                           follows the camera, --light lights stay put
  --jobs FILE              batch: one render per line, SCENE [options] -o OUT.png, with the
                           options above; # starts a comment, blank lines are skipped, quote
                           paths with spaces ('...' or "..."); FILE - reads stdin. Options
                           before --jobs are every line's defaults (a line's own win;
                           --light adds up). A scene several lines use is loaded once. A bad
                           line prints FILE:LINE: message and the run goes on; exit 1 if any
                           line failed
  --help                   this text
--turntable and --jobs draw a progress bar on stderr when it is a terminal.
)";

struct UsageError {
  std::string message;
};
// A failure while rendering (unreadable scene, unwritable output): exit status 1.
struct RunError {
  std::string message;
};

struct Options {
  std::string scene_path, out, depth_out, jobs;
  int sphere = 0, grid = 0;
  int width = 1920, height = 1080;
  bool has_eye = false, has_target = false, has_near = false, has_far = false;
  glm::vec3 eye{0}, target{0}, up{0, 1, 0};
  float fovy = 45.0f, znear = 0, zfar = 0;
  std::vector<tessera::Light> lights;
  bool has_attenuation = false;
  glm::vec3 attenuation{1, 0, 0};
  float crease = 60.0f;
  bool shininess_from_roughness = false;
  int solid = -1;   // a tessera::SolidPattern, or -1: none
  int uv_map = -1;  // a tessera::UvMapping, or -1: the scene's own uv
  int frames = 0;
  int turntable = 0;
  bool stats = false;
  bool help = false;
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

// Parses `args` on top of *o, so that a jobs line starts from the command line's defaults.
// A scene source (file, --sphere, --grid) given here replaces the defaults' one.
void parseArgs(const std::vector<std::string>& args, bool job_line, Options* out) {
  using namespace tessera;
  Options& o = *out;
  int sources = 0, files = 0;
  auto source = [&](bool file) {
    ++sources;
    files += file;
    if (files > 1) throw UsageError{"more than one scene file given"};
    if (sources > 1) throw UsageError{"give at most one of SCENE, --sphere, --grid"};
    o.scene_path.clear();
    o.sphere = o.grid = 0;
  };
  for (size_t i = 0; i < args.size(); ++i) {
    const char* a = args[i].c_str();
    if (!o.jobs.empty() && !job_line)
      throw UsageError{std::string("--jobs FILE must come last (options before it are every line's defaults), got ") + a};
    auto value = [&]() -> const char* {
      if (i + 1 >= args.size()) throw UsageError{std::string(a) + " needs a value"};
      return args[++i].c_str();
    };
    if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      if (job_line) throw UsageError{std::string(a) + " is not a render option"};
      o.help = true;
    } else if (!std::strcmp(a, "--jobs")) {
      if (job_line) throw UsageError{"--jobs inside a jobs file"};
      o.jobs = value();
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
    else if (!std::strcmp(a, "--normal-maps"))
      o.render.normal_maps = parseChoice<bool>(value(), a, {{"on", true}, {"off", false}});
    else if (!std::strcmp(a, "--shininess-map"))
      o.shininess_from_roughness = parseChoice<bool>(value(), a, {{"roughness", true}, {"off", false}});
    else if (!std::strcmp(a, "--solid-texture"))
      o.solid = parseChoice<int>(value(), a, {{"wood", int(SolidPattern::kWood)}, {"checker", int(SolidPattern::kChecker)}});
    else if (!std::strcmp(a, "--uv-map"))
      o.uv_map = parseChoice<int>(value(), a, {{"planar", int(UvMapping::kPlanar)}, {"cylindrical", int(UvMapping::kCylindrical)}, {"spherical", int(UvMapping::kSpherical)}});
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
    } else if (!std::strcmp(a, "--sphere")) {
      const int n = parseInt(value(), a, 3, 8192);
      source(false);
      o.sphere = n;
    } else if (!std::strcmp(a, "--grid")) {
      const int n = parseInt(value(), a, 1, 8192);
      source(false);
      o.grid = n;
    } else if (!std::strcmp(a, "--depth-out")) o.depth_out = value();
    else if (!std::strcmp(a, "--frames")) o.frames = parseInt(value(), a, 1, 100000);
    else if (!std::strcmp(a, "--turntable")) o.turntable = parseInt(value(), a, 1, 100000);
    else if (!std::strcmp(a, "--stats")) o.stats = true;
    else if (a[0] == '-' && a[1]) throw UsageError{std::string("unknown option ") + a};
    else {
      source(true);
      o.scene_path = a;
    }
  }
}

// What one render (a plain image or a turntable) needs before it can start.
void validate(const Options& o) {
  if (o.turntable && o.frames) throw UsageError{"--turntable and --frames: give one of them"};
  if (o.turntable && o.out.empty() && o.depth_out.empty())
    throw UsageError{"--turntable needs -o OUT.png (frames go to OUT_0000.png, OUT_0001.png, ...)"};
  if (o.out.empty() && o.frames == 0 && o.depth_out.empty() && !o.stats)
    throw UsageError{"nothing to do: give -o OUT.png, --depth-out, --frames or --stats"};
  if (!(o.fovy > 0 && o.fovy < 180)) throw UsageError{"--fovy must be in (0, 180)"};
}

std::string jsonVec(const glm::vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "[%.7g,%.7g,%.7g]", v.x, v.y, v.z);
  return b;
}

// Every RenderStats field, as the value of a "stats" key.
std::string statsJson(const tessera::RenderStats& s) {
  const bool fast = s.path == tessera::RenderPath::kFast;
  char b[1024];
  std::snprintf(b, sizeof b,
                "{\"triangles_in\":%llu,\"triangles_culled\":%llu,\"triangles_clipped\":%llu,"
                "\"triangles_drawn\":%llu,\"pixels_shaded\":%llu,\"tiles_touched\":%llu,"
                "\"milliseconds\":%.3f,\"stages\":{\"prepare_ms\":%.3f,\"geometry_ms\":%.3f,"
                "\"setup_ms\":%.3f,\"raster_ms\":%.3f,\"resolve_ms\":%.3f},\"memory_bytes\":%zu,"
                "\"threads\":%d,\"path\":\"%s\",\"isa\":\"%s\"}",
                (unsigned long long)s.triangles_in, (unsigned long long)s.triangles_culled,
                (unsigned long long)s.triangles_clipped, (unsigned long long)s.triangles_drawn,
                (unsigned long long)s.pixels_shaded, (unsigned long long)s.tiles_touched, s.milliseconds,
                s.stages.prepare_ms, s.stages.geometry_ms, s.stages.setup_ms, s.stages.raster_ms,
                s.stages.resolve_ms, s.memory_bytes, s.threads, fast ? "fast" : "reference",
                fast ? tessera::isaName(s.isa) : "none");
  return b;
}

// "out.png", frame 7 of 100 -> "out_0007.png": the number goes before the extension of the
// file name (if any), zero-padded to 4 digits or to the digits of N-1 when wider, so the
// names sort in frame order.
std::string numberedPath(const std::string& path, int k, int n) {
  const size_t slash = path.find_last_of('/');
  const size_t base = slash == std::string::npos ? 0 : slash + 1;
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || dot <= base) dot = path.size();
  const size_t digits = std::max<size_t>(4, std::to_string(n - 1).size());
  std::string num = std::to_string(k);
  num.insert(0, digits - std::min(digits, num.size()), '0');
  return path.substr(0, dot) + "_" + num + path.substr(dot);
}

// The camera turned by `degrees` around the up axis through the target: same distance, same
// elevation. 0 degrees returns the camera unchanged, so frame 0 is the plain render exactly.
tessera::Camera orbit(const tessera::Camera& c, double degrees) {
  if (degrees == 0.0) return c;
  const double rad = degrees * 3.14159265358979323846 / 180.0;
  const glm::dvec3 k = glm::normalize(glm::dvec3(c.up));
  const glm::dvec3 v = glm::dvec3(c.eye) - glm::dvec3(c.target);
  // Rodrigues' rotation of v around the unit axis k.
  const glm::dvec3 r = v * std::cos(rad) + glm::cross(k, v) * std::sin(rad) + k * glm::dot(k, v) * (1.0 - std::cos(rad));
  tessera::Camera out = c;
  out.eye = c.target + glm::vec3(r);
  return out;
}

// A scene ready to render, as loaded (jobs share it between lines, so it is never modified
// except for lights, which renderImages() swaps in and restores).
struct LoadedScene {
  tessera::Scene scene;
  std::string name = "demo";
  bool has_own_camera = false;  // the demo scene's composed view
  tessera::Camera own_camera;
  std::string error;            // load failure, reported to every line that uses it
};

// Scenes that load differently get different keys (crease angle, colour mode, shininess
// maps, generated uv and solid textures matter).
std::string sceneKey(const Options& o) {
  const std::string mode = (o.render.srgb ? ":srgb" : ":linear") + (o.uv_map >= 0 ? ":uv " + std::to_string(o.uv_map) : "") +
                           (o.solid >= 0 ? ":solid " + std::to_string(o.solid) : "");
  if (!o.scene_path.empty())
    return "file:" + o.scene_path + mode + ":crease " + std::to_string(o.crease) +
           (o.shininess_from_roughness ? ":shininess-map" : "");
  if (o.sphere) return "sphere:" + std::to_string(o.sphere) + mode;
  if (o.grid) return "grid:" + std::to_string(o.grid) + mode;
  return "demo" + mode;  // (the demo's textures do not depend on the colour mode)
}

// Loads the scene `o` names; warnings go to stderr after `where` ("tessera-render" or FILE:LINE).
std::unique_ptr<LoadedScene> loadScene(const Options& o, const std::string& where) {
  using namespace tessera;
  auto ls = std::make_unique<LoadedScene>();
  if (!o.scene_path.empty()) {
    GltfLoadOptions lo;
    lo.crease_degrees = o.crease;
    lo.srgb = o.render.srgb;
    lo.shininess_from_roughness = o.shininess_from_roughness;
    std::vector<std::string> warnings;
    Status s = loadGltf(o.scene_path, lo, &ls->scene, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", where.c_str(), w.c_str());
    ls->error = s.error;
    ls->name = o.scene_path;
  } else if (o.sphere) {
    ls->scene = makePeerSphere(o.sphere, o.render.srgb);
    ls->name = "sphere " + std::to_string(o.sphere);
  } else if (o.grid) {
    ls->scene = makePeerGrid(o.grid, o.render.srgb);
    ls->name = "grid " + std::to_string(o.grid);
  } else {
    ls->scene = makeDemoScene(&ls->own_camera);
    ls->has_own_camera = true;
  }
  if (o.solid >= 0) {
    ls->scene.textures.push_back(makeSolidTexture(SolidPattern(o.solid)));
    applySolidTexture(ls->scene, int(ls->scene.textures.size()) - 1);
  }
  if (o.uv_map >= 0) {
    const UvMapping mapping = UvMapping(o.uv_map);
    for (Mesh& mesh : ls->scene.meshes)
      for (Primitive& p : mesh.primitives) {
        generateUvs(p, mapping, uvMapFitting(p, mapping), 0);
        // A normal map read with uv0 needs tangents that follow the new coordinates.
        const int m = p.material;
        if (m >= 0 && ls->scene.materials[size_t(m)].normal_texture.texture >= 0 &&
            ls->scene.materials[size_t(m)].normal_texture.texcoord == 0)
          generateTangents(p, 0);
      }
  }
  return ls;
}

// The camera of the command line: the peer's auto-framing (frameScene) unless given; the
// demo has its own composition.
tessera::Camera makeCamera(const LoadedScene& ls, const Options& o) {
  using namespace tessera;
  Camera camera = ls.own_camera;
  glm::vec3 lo(0), hi(0);
  if (!sceneBounds(ls.scene, &lo, &hi) && !ls.has_own_camera)
    throw RunError{ls.name + ": the scene draws nothing"};
  if (!o.has_eye && !o.has_target && !ls.has_own_camera) {
    camera = frameScene(ls.scene, o.fovy);
  } else if (o.has_eye || o.has_target) {
    const glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.5f * glm::length(hi - lo);
    if (!(radius > 0)) radius = 1.0f;
    camera.target = o.has_target ? o.target : centre;
    float dist;
    if (o.has_eye) {
      camera.eye = o.eye;
      dist = glm::length(o.eye - camera.target);
      if (!(dist > 0)) throw UsageError{"--eye equals the target"};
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
  if (!(camera.znear > 0) || !(camera.zfar > camera.znear)) throw UsageError{"need 0 < near < far"};
  return camera;
}

// A progress bar on stderr, drawn only when stderr is a terminal (logs and pipes stay clean).
class Progress {
 public:
  Progress(int total, const char* what) : total_(total), what_(what), on_(total > 0 && isatty(STDERR_FILENO)) {}
  ~Progress() {
    if (on_ && drawn_) std::fputc('\n', stderr);
  }
  void step(const std::string& label) {
    ++done_;
    label_ = label;
    draw();
  }
  // Prints a message on a line of its own, then redraws the bar below it.
  void message(const std::string& text) {
    if (on_ && drawn_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s\n", text.c_str());
    if (on_ && drawn_) draw();
  }

 private:
  void draw() {
    if (!on_) return;
    const int width = 30, filled = int(int64_t(width) * done_ / total_);
    std::string bar(size_t(filled), '#');
    bar.resize(size_t(width), '.');
    std::string label = label_.size() > 40 ? "..." + label_.substr(label_.size() - 37) : label_;
    std::fprintf(stderr, "\r\033[K[%s] %d/%d %s %s", bar.c_str(), done_, total_, what_, label.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  int total_, done_ = 0;
  const char* what_;
  bool on_, drawn_ = false;
  std::string label_;
};

// Puts the lights of one render into a shared scene and restores the scene's own afterwards.
class LightsSwap {
 public:
  LightsSwap(tessera::Scene& scene, std::vector<tessera::Light> lights) : scene_(scene), saved_(std::move(scene.lights)) {
    scene_.lights = std::move(lights);
  }
  ~LightsSwap() { scene_.lights = std::move(saved_); }

 private:
  tessera::Scene& scene_;
  std::vector<tessera::Light> saved_;
};

void writeDepth(const std::string& path, const tessera::FrameMemory& depth) {
  FILE* f = std::fopen(path.c_str(), "wb");
  const size_t n = depth.size() / sizeof(float);
  bool ok = f && std::fwrite(depth.data(), sizeof(float), n, f) == n;
  if (f) ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw RunError{"cannot write '" + path + "'"};
}

// Renders what `o` (validated) asks of the loaded scene: one image (timed with --frames) or a turntable.
// JSON lines go to stdout, each starting with `json_prefix` (e.g. "\"line\":3,").
void renderImages(const Options& o, LoadedScene& ls, const std::string& json_prefix, Progress* progress) {
  using namespace tessera;
  if (!ls.error.empty()) throw RunError{ls.error};
  const Camera camera = makeCamera(ls, o);

  // Lights: the command line replaces the scene's; files without lights get one at the eye,
  // which a turntable carries along (a headlight).
  std::vector<Light> lights = o.lights.empty() ? ls.scene.lights : o.lights;
  const bool headlight = lights.empty();
  if (headlight) {
    Light l;
    l.position = camera.eye;
    lights.push_back(l);
  }
  if (o.has_attenuation)
    for (Light& l : lights) l.attenuation = o.attenuation;
  LightsSwap swap(ls.scene, lights);

  FrameMemory color(size_t(o.width) * o.height * 4);
  FrameMemory depth(o.depth_out.empty() ? 0 : size_t(o.width) * o.height * sizeof(float));
  FramebufferView fb;
  fb.color = color.data();
  fb.width = o.width;
  fb.height = o.height;
  fb.row_stride = size_t(o.width) * 4;
  fb.depth = reinterpret_cast<float*>(depth.data());
  fb.depth_row_stride = fb.row_stride;

  auto draw = [&](const Camera& cam, RenderStats* stats) {
    if (headlight) ls.scene.lights[0].position = cam.eye;
    Status s = render(ls.scene, cam, o.render, fb, stats);
    if (!s.ok()) throw RunError{s.error};
  };
  auto save = [&](const std::string& png, const std::string& raw) {
    if (!png.empty()) {
      Status s = writePng(png.c_str(), fb);
      if (!s.ok()) throw RunError{s.error};
    }
    if (!raw.empty()) writeDepth(raw, depth);
  };
  auto statsLine = [&](const std::string& extra, const RenderStats& stats) {
    std::printf("{%s%s\"scene\":%s,\"width\":%d,\"height\":%d,\"stats\":%s}\n", json_prefix.c_str(), extra.c_str(),
                jsonString(ls.name).c_str(), o.width, o.height, statsJson(stats).c_str());
    std::fflush(stdout);
  };

  RenderStats stats;
  if (o.turntable) {
    for (int k = 0; k < o.turntable; ++k) {
      const std::string png = o.out.empty() ? "" : numberedPath(o.out, k, o.turntable);
      const std::string raw = o.depth_out.empty() ? "" : numberedPath(o.depth_out, k, o.turntable);
      draw(orbit(camera, 360.0 * k / o.turntable), &stats);
      save(png, raw);
      if (o.stats)
        statsLine("\"frame\":" + std::to_string(k) + ",\"out\":" + jsonString(png.empty() ? raw : png) + ",", stats);
      if (progress) progress->step(png.empty() ? raw : png);
    }
    return;
  }

  const int warmup = o.frames ? 2 : 0;
  std::vector<double> ms;
  for (int f = 0; f < warmup + std::max(1, o.frames); ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    draw(camera, &stats);
    const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (f >= warmup) ms.push_back(t);
  }
  save(o.out, o.depth_out);
  if (o.frames) {
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    const char* shading[] = {"flat", "gouraud", "phong"};
    const bool fast = stats.path == RenderPath::kFast;
    std::printf("{%s\"renderer\":\"tessera\",\"path\":\"%s\",\"isa\":\"%s\",\"isa_available\":\"%s\","
                "\"tile\":%d,\"threads\":%d,\"width\":%d,\"height\":%d,"
                "\"triangles\":%llu,\"frames\":%d,\"ms_per_frame_median\":%.3f,\"ms_per_frame_min\":%.3f,"
                "\"scene\":%s,\"shading\":\"%s\",\"srgb\":%s,\"pixels_shaded\":%llu,"
                "\"camera\":{\"eye\":%s,\"target\":%s,\"up\":%s,\"fovy\":%g,\"near\":%.7g,\"far\":%.7g}%s%s}\n",
                json_prefix.c_str(), fast ? "fast" : "reference", fast ? isaName(stats.isa) : "none",
                availableIsaList().c_str(), o.render.tile_size, stats.threads, o.width, o.height,
                (unsigned long long)stats.triangles_in, o.frames, median, sorted[0], jsonString(ls.name).c_str(),
                shading[int(o.render.shading)], o.render.srgb ? "true" : "false",
                (unsigned long long)stats.pixels_shaded, jsonVec(camera.eye).c_str(), jsonVec(camera.target).c_str(),
                jsonVec(camera.up).c_str(), camera.fovy_degrees, camera.znear, camera.zfar,
                o.stats ? ",\"stats\":" : "", o.stats ? statsJson(stats).c_str() : "");
    std::fflush(stdout);
  } else if (o.stats) {
    statsLine(o.out.empty() ? "" : "\"out\":" + jsonString(o.out) + ",", stats);
  }
}

// Splits a jobs line into arguments like a shell without expansions: blanks separate,
// '...' is literal, "..." and backslash escape, an unquoted # at a word's start ends the line.
std::vector<std::string> splitLine(const std::string& line) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
    } else if (c == '#' && !in_word) {
      break;
    } else if (c == '\'' || c == '"') {
      const size_t close = line.find(c, i + 1);
      if (c == '\'') {
        if (close == std::string::npos) throw UsageError{"unterminated ' quote"};
        w += line.substr(i + 1, close - i - 1);
        i = close;
      } else {
        for (++i; i < line.size() && line[i] != '"'; ++i) {
          if (line[i] == '\\' && i + 1 < line.size() && (line[i + 1] == '"' || line[i + 1] == '\\')) ++i;
          w += line[i];
        }
        if (i >= line.size()) throw UsageError{"unterminated \" quote"};
      }
      in_word = true;
    } else if (c == '\\' && i + 1 < line.size()) {
      w += line[++i];
      in_word = true;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(w);
  return words;
}

// Batch mode: every line of the jobs file is a render on top of `defaults`. Returns the exit
// status: 0, or 1 when any line failed (each failure reported as FILE:LINE: message).
int runJobs(const Options& defaults) {
  if (!defaults.out.empty() || !defaults.depth_out.empty())
    throw UsageError{"--jobs: give -o (and --depth-out) on each line, not before --jobs"};
  if (defaults.turntable && defaults.frames) throw UsageError{"--turntable and --frames: give one of them"};
  const bool from_stdin = defaults.jobs == "-";
  const std::string file = from_stdin ? "<stdin>" : defaults.jobs;
  std::ifstream in;
  if (!from_stdin) {
    in.open(defaults.jobs);
    if (!in) throw RunError{"cannot read jobs file '" + defaults.jobs + "': " + std::strerror(errno)};
  }
  std::istream& src = from_stdin ? std::cin : in;

  // Read and parse every line first: the progress bar needs the count, and a scene can be
  // dropped from the cache after the last line that uses it.
  struct Job {
    int line;
    Options options;
    std::string error;  // usage error of this line
  };
  std::vector<Job> jobs;
  std::string text;
  for (int n = 1; std::getline(src, text); ++n) {
    Job job{n, defaults, ""};
    job.options.jobs.clear();
    try {
      const std::vector<std::string> words = splitLine(text);
      if (words.empty()) continue;
      parseArgs(words, true, &job.options);
      validate(job.options);
    } catch (const UsageError& e) {
      job.error = e.message;
    }
    jobs.push_back(std::move(job));
  }
  if (src.bad()) throw RunError{"error reading jobs file '" + file + "'"};
  std::map<std::string, int> uses;
  for (const Job& j : jobs)
    if (j.error.empty()) ++uses[sceneKey(j.options)];

  std::map<std::string, std::unique_ptr<LoadedScene>> cache;
  Progress progress(int(jobs.size()), "jobs");
  int failed = 0;
  for (const Job& j : jobs) {
    const std::string where = file + ":" + std::to_string(j.line);
    std::string error = j.error;
    if (error.empty()) {
      const std::string key = sceneKey(j.options);
      std::unique_ptr<LoadedScene>& ls = cache[key];
      try {
        if (!ls) ls = loadScene(j.options, where);
        renderImages(j.options, *ls, "\"line\":" + std::to_string(j.line) + ",", nullptr);
      } catch (const UsageError& e) {
        error = e.message;
      } catch (const RunError& e) {
        error = e.message;
      } catch (const std::exception& e) {
        error = e.what();
      }
      if (--uses[key] == 0) cache.erase(key);
    }
    if (!error.empty()) {
      ++failed;
      progress.message(where + ": " + error);
    }
    progress.step(j.options.out);
  }
  if (failed) progress.message("tessera-render: " + std::to_string(failed) + " of " + std::to_string(jobs.size()) + " jobs failed");
  return failed ? 1 : 0;
}

int run(int argc, char** argv) {
  Options o;
  parseArgs(std::vector<std::string>(argv + 1, argv + argc), false, &o);
  if (o.help) {
    std::fputs(kUsage, stdout);
    std::printf("\ninstruction sets available here: %s\n", availableIsaList().c_str());
    return 0;
  }
  if (!o.jobs.empty()) return runJobs(o);
  validate(o);
  std::unique_ptr<LoadedScene> ls = loadScene(o, "tessera-render");
  Progress progress(o.turntable, "frames");
  renderImages(o, *ls, "", &progress);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tessera-render: %s\n(try --help)\n", e.message.c_str());
    return 2;
  } catch (const RunError& e) {
    std::fprintf(stderr, "tessera-render: %s\n", e.message.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tessera-render: %s\n", e.what());
    return 1;
  }
}
